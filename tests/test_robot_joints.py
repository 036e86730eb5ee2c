"""Robot joints end to end: ``twm up ROBOT --sim-time`` (the composed plant and the joint bridge) with a
stand-in of ros2_control's JointStateTopicSystem as the controller, in lockstep.

The example arm (robots/two_joint_arm) follows a point-to-point trajectory on both joints (tracking error and
settling printed with ``-s``), holds under gravity with its drives off, refuses an unknown joint, a NaN and a
position beyond its limits with diagnostics, and runs the same twice, bit for bit; its recording shows every
joint and motor in Rerun. A pendulum too heavy for its motor's friction slips until gravity is within it,
and asked to lift faster than its motor can, says so.
"""

import math
import os
import pathlib
import signal
import subprocess

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from joint_hw_standin import HardwareInfo, StandIn, hardware_info
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool

from twm_driver_emu.driver import load_config
from twm_joint.core import robot as robot_file
from twm_joint.core.arm import PlanarArm
from twm_msgs.msg import DriverStatus, MotorState
from twm_tools.graph import Graph, find_executable

pytestmark = pytest.mark.ros

ROOT = pathlib.Path(__file__).resolve().parents[1]
ARM = ROOT / "robots" / "two_joint_arm"
ROBOT, URDF = ARM / "robot.yaml", ARM / "urdf" / "two_joint_arm.urdf.xacro"
T_MOVE, T_END_MOVE, T_OFF, T_END = 0.5, 3.5, 4.5, 5.5  # [s]: trajectory from, to; drives off; the end
GOAL = {"shoulder": 0.5, "elbow": -0.6}  # [rad] from 0, 0
BAD = {0.2: (["shoulder", "wrist"], [0.0, 0.0]), 0.3: (["shoulder", "elbow"], [math.nan, 0.0]),
       0.4: (["shoulder", "elbow"], [2.0, 0.0])}  # at these ticks the controller sends nonsense
TOLERANCE = 0.005  # [rad] settled: within this of the goal (2.5x the joints' position-loop tolerance)


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _quintic(a, b, s):
    s = min(max(s, 0.0), 1.0)
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def arm_controller(t, positions):
    """The joint trajectory controller's part: a quintic point-to-point move, and three bad commands."""
    for at, (names, values) in BAD.items():
        if abs(t - at) < 1e-6:
            return JointState(name=names, position=values)
    return {j: _quintic(0.0, goal, (t - T_MOVE) / (T_END_MOVE - T_MOVE)) for j, goal in GOAL.items()}


class Run:
    """What a run's controller side saw, by tick stamp [ns] (the first of repeated messages)."""

    def __init__(self, node, motors):
        self.truth, self.status, self.setpoint, self.diagnostics = {}, {}, {}, []
        self.motor_state = {m: {} for m in motors}
        self.driver_status = {m: {} for m in motors}
        subscribe = [(JointState, "/twm/joints/ground_truth", self.truth, None),
                     (JointState, "/twm/joints/setpoint", self.setpoint, None),
                     (DiagnosticArray, "/twm/joints/status", self.status, _statuses)]
        subscribe += [(MotorState, f"/twm/{m}/motor_state", self.motor_state[m], None) for m in motors]
        subscribe += [(DriverStatus, f"/twm/{m}/driver_status", self.driver_status[m], None) for m in motors]
        for cls, topic, store, convert in subscribe:
            node.create_subscription(cls, topic, lambda msg, store=store, convert=convert: store.setdefault(
                _ns(msg.header.stamp), convert(msg) if convert else msg), 1000)
        node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: self.diagnostics.extend(
            (_ns(m.header.stamp), s.level[0], s.name, s.message) for s in m.status), 1000)


def _statuses(msg):
    """{joint: (level, {key: value}, message)} of a /twm/joints/status message."""
    return {s.name: (s.level[0], {kv.key: kv.value for kv in s.values}, s.message) for s in msg.status}


def run_robot(tmp, robot_path, info, controller, until, *, pause=None, record=False):
    """``twm up ROBOT --sim-time`` and the stand-in as its controller until tick ``until`` [s]. ``pause``:
    (t, action(graph)) made before the command of tick t. Returns (stand-in, Run, bag or None, twm up's output)."""
    domain = int(os.environ["ROS_DOMAIN_ID"])
    out_path = tmp / "up.out"
    with open(out_path, "w") as out:
        up = subprocess.Popen([find_executable("twm", "twm_tools"), "up", str(robot_path), "--sim-time",
                               "--domain-id", str(domain), "--logs", str(tmp / "logs")], stdout=out,
                              stderr=subprocess.STDOUT)
    graph = Graph(tmp / "controller", domain_id=domain, name="ros2_control_standin")
    recorder = None
    try:
        robot = robot_file.load(robot_path)
        run = Run(graph.node, robot.motors)
        if record:
            from twm_tools.recorder import Recorder

            recorder = Recorder(graph.node, tmp / "bag", regex=r"^/twm/|^/diagnostics$|^/robot_joint_",
                                time_source="header", unique=True)
        # the plant sends tick 0 again while nobody answers: the run's subscriptions are matched once it came
        graph.spin_until(lambda: all(0 in states for states in run.motor_state.values()), "the plant's tick 0",
                         timeout=300.0)
        standin = StandIn(graph.node, info, controller, pause_at=pause[0] if pause else None)
        end = round(until * 1e9)

        def reached():
            if up.poll() is not None:
                raise AssertionError(f"twm up exited ({up.returncode}):\n{out_path.read_text()[-3000:]}")
            return standin.paused is not None or end in standin.cycles

        while True:
            graph.spin_until(reached, f"the stand-in at t = {until} s", timeout=300.0)
            if standin.paused is None:
                break
            pause[1](graph)
            standin.resume()
        topics = (run.truth, run.status, *run.motor_state.values(), *run.driver_status.values())
        graph.spin_until(lambda: all(end in d for d in topics), "the last tick's outputs", timeout=60)
    finally:
        if recorder is not None:
            recorder.close()
        up.send_signal(signal.SIGINT)  # Ctrl-C
        try:
            up.wait(timeout=60)
        finally:
            graph.close()
    assert up.returncode == 0, out_path.read_text()
    return standin, run, (tmp / "bag" if record else None), out_path.read_text()


def drives_off(graph):
    client = graph.node.create_client(SetBool, "/twm/joints/enable")
    assert graph.call(client, SetBool.Request(data=False)).success


T_AGAIN = 2.0  # [s] the second run: as far as the refusals, the start-up and half the move


@pytest.fixture(scope="module")
def arm_runs(tmp_path_factory):
    """The example arm's run (recorded), and again up to ``T_AGAIN``."""
    info = hardware_info(URDF)
    return [run_robot(tmp_path_factory.mktemp("arm"), ROBOT, info, arm_controller, T_END, pause=(T_OFF, drives_off),
                      record=True),
            run_robot(tmp_path_factory.mktemp("again"), ROBOT, info, arm_controller, T_AGAIN)]


def _ticks(standin, t0, t1):
    return [c for ns, c in sorted(standin.cycles.items()) if t0 - 1e-9 <= ns * 1e-9 <= t1 + 1e-9]


def test_the_arm_tracks_a_point_to_point_trajectory_on_both_joints(arm_runs):
    standin, run, _, output = arm_runs[0]
    assert "Your controller" in output and "/robot_joint_commands" in output and "twm record" in output
    names = [n for n, _ in standin.info.joints]
    figures = {}
    for j, name in enumerate(names):
        moving = _ticks(standin, T_MOVE, T_END_MOVE)
        errors = [c.command.position[j] - c.position[j] for c in moving]
        after = _ticks(standin, T_END_MOVE, T_OFF)
        late = [c.t for c in after if abs(GOAL[name] - c.position[j]) > TOLERANCE]
        settling = (late[-1] + 0.01 - T_END_MOVE) if late else 0.0
        rms = math.sqrt(sum(e * e for e in errors) / len(errors))
        figures[name] = (rms, max(abs(e) for e in errors), settling)
        print(f"\n{name}: tracking error RMS {rms * 1e3:.1f} mrad, max {figures[name][1] * 1e3:.1f} mrad over "
              f"the {T_END_MOVE - T_MOVE:g} s move; settled within {TOLERANCE * 1e3:g} mrad {settling:.2f} s after it")
        assert late == [] or late[-1] < T_OFF - 0.2, f"{name} still off its goal at {late[-1]:.2f} s"
        assert rms < 0.05 and figures[name][1] < 0.15 and settling < 1.0, (name, figures[name])
    assert all(c.command is not None for c in standin.cycles.values())  # threshold -1: every cycle writes


def test_the_arm_loads_its_motors_with_gravity_that_changes_with_the_pose(arm_runs):
    standin, run, _, _ = arm_runs[0]
    robot = robot_file.load(ROBOT)
    arm = PlanarArm.of(robot.arm)
    loads = {}
    for t in (0.15, T_END - 0.1):  # at rest: the load is the gravity of the pose
        ns = round(t * 1e9)
        truth = run.truth[ns - 10_000_000]  # the pose the load of this period was computed from
        gravity = arm.torques(list(truth.position), [0.0, 0.0], [0.0, 0.0])
        for j, spec in enumerate(robot.joints):
            got = run.motor_state[spec.motor][ns].load_torque
            assert got == pytest.approx(spec.direction * gravity[j] / spec.gear_ratio, rel=1e-9, abs=1e-12)
            loads[(spec.name, t)] = got
    assert abs(loads[("shoulder", 0.15)] - loads[("shoulder", T_END - 0.1)]) > 1e-3  # moved with the pose


def test_with_the_drives_off_the_arm_holds_under_gravity_by_friction(arm_runs):
    from twm_model.physics.realtime import opmap

    capacity = opmap.load_or_build("usr60").constants["friction_torque"]
    standin, run, _, _ = arm_runs[0]
    t0 = round((T_OFF + 0.2) * 1e9)  # the drive outputs are off (ramped down) by then
    for motor, states in run.motor_state.items():
        held = [s for ns, s in sorted(states.items()) if ns >= t0]
        assert len(held) >= 70 and all(s.position == held[0].position and s.speed == 0.0 for s in held), motor
        assert 0.0 < abs(held[0].load_torque) < capacity, motor  # gravity, within the friction's hold
        off = [d for ns, d in run.driver_status[motor].items() if ns >= t0]
        assert off and all(d.amplitude_a == 0.0 and d.amplitude_b == 0.0 for d in off), motor
    last = run.status[round(T_END * 1e9)]
    assert {name: s[1]["state"] for name, s in last.items()} == {"shoulder": "off", "elbow": "off"}
    print(f"\nhold, drives off under gravity: {len(held)} ticks, drift 0 rad (shoulder load "
          f"{run.motor_state['shoulder'][t0].load_torque:.4f} N m of {capacity:.3f} N m friction at the motor)")


def test_an_unknown_joint_a_nan_and_a_limit_are_refused_with_diagnostics(arm_runs):
    standin, run, _, _ = arm_runs[0]
    refused = [(ns, msg) for ns, level, name, msg in run.diagnostics if name == "twm_joint: commands"
               and msg.startswith("refused")]
    texts = " | ".join(m for _, m in refused)
    assert "'wrist' is not a joint of two_joint_arm" in texts
    assert "'shoulder': position is nan" in texts
    assert "'shoulder': position 2 rad outside its limits [-1.6, 1.6] rad" in texts
    assert sorted(round(ns * 1e-9, 2) for ns, _ in refused) == sorted(BAD)  # each at its tick
    for at in BAD:  # the hold command before them stays in force
        assert list(run.setpoint[round(at * 1e9)].position) == [0.0, 0.0]
    assert all(level == 1 for ns, level, name, msg in run.diagnostics if msg.startswith("refused"))


def test_two_runs_are_bit_identical(arm_runs):
    (a, run_a, _, _), (b, run_b, _, _) = arm_runs
    end = round(T_AGAIN * 1e9)
    assert sorted(ns for ns in a.cycles if ns <= end) == sorted(b.cycles) and len(b.cycles) == 201
    for ns, d in b.cycles.items():
        c = a.cycles[ns]
        assert (c.position, c.velocity, c.effort) == (d.position, d.velocity, d.effort), ns
    for motor in run_b.motor_state:  # (a tick past the end may arrive before the runs stop)
        common = {ns for ns in run_a.motor_state[motor].keys() & run_b.motor_state[motor].keys() if ns <= end}
        assert len(common) == len(b.cycles), motor
        for ns in common:
            s, t = run_a.motor_state[motor][ns], run_b.motor_state[motor][ns]
            assert (s.position, s.speed, s.load_torque, s.stator_temperature) == (
                t.position, t.speed, t.load_torque, t.stator_temperature), (motor, ns)


def test_the_recording_and_the_rerun_view_show_every_joint_and_motor(arm_runs, tmp_path):
    from twm_tools.bag_reader import Bag
    from twm_tools.rerun_view import convert, read_rrd

    standin, run, bag, _ = arm_runs[0]
    with Bag(bag) as b:
        topics = set(b.topics)
    for motor in ("shoulder", "elbow"):
        assert {f"/twm/{motor}/motor_state", f"/twm/{motor}/driver_status", f"/twm/{motor}/shaft_load"} <= topics
    assert {"/robot_joint_states", "/robot_joint_commands", "/twm/joints/status", "/twm/joints/ground_truth"} <= topics
    rows = read_rrd(convert(bag, tmp_path / "run.rrd") and tmp_path / "run.rrd")
    ticks = len(standin.cycles)
    for joint in ("shoulder", "elbow"):
        for field in ("position", "velocity", "effort"):
            for topic in ("robot_joint_states", "ground_truth"):
                assert rows[f"/joints/{joint}/{field}/{topic}"] >= 0.9 * ticks, (joint, field, topic)
        assert rows[f"/joints/{joint}/position/robot_joint_commands"] >= 0.9 * (ticks - len(BAD))
        assert rows[f"/joints/{joint}/status"] >= 2  # holding, starting, tracking, ... off
        assert rows[f"/motors/{joint}/speed/motor"] >= 0.9 * ticks and rows[f"/motors/{joint}/torque/shaft_load"] > 0


PENDULUM = {
    "schema": "twm-robot/1", "name": "pendulum", "driver": {"preset": "usr60", "frequency.sweep_rate_hz_per_s": 8000.0},
    "joints": {"pivot": {"command_interface": "velocity", "gear_ratio": 10.0, "position_limits": [-2.0, 2.0],
                         "velocity_limit": 5.0}},
    "arm": {"links": [{"joint": "pivot", "length": 0.3, "mass": 0.5, "payload": 2.5}]},
}
T_LIFT, T_SLOW, T_PENDULUM_END = 1.2, 2.2, 3.4  # [s]: asked to lift, then to go down slowly, the end
#: [rad/s] at the joint: far beyond the motor; and down at 40 % of the lowest speed the driver's table holds
#: (its first point: 0.236 rad/s at the motor, 10:1), below which it cannot run
LIFT = 3.0
SLOW = -0.4 * load_config("usr60").tracking.calibration_speed_rad_s[1] / PENDULUM["joints"]["pivot"]["gear_ratio"]


def pendulum_controller(t, positions):
    return {"pivot": 0.0 if t < T_LIFT - 1e-9 else LIFT if t < T_SLOW - 1e-9 else SLOW}


@pytest.fixture(scope="module")
def pendulum_run(tmp_path_factory):
    import yaml

    tmp = tmp_path_factory.mktemp("pendulum")
    (tmp / "robot.yaml").write_text(yaml.safe_dump(PENDULUM))
    info = HardwareInfo([("pivot", ["velocity"])], {"trigger_joint_command_threshold": "-1"},
                        "joint_state_topic_hardware_interface/JointStateTopicSystem")
    return run_robot(tmp, tmp / "robot.yaml", info, pendulum_controller, T_PENDULUM_END)


def test_a_load_beyond_the_holding_torque_slips_until_gravity_is_within_it(pendulum_run):
    from twm_model.physics.realtime import opmap

    capacity = opmap.load_or_build("usr60").constants["friction_torque"]  # [N m] at the motor
    standin, run, _, _ = pendulum_run
    robot = robot_file.parse(PENDULUM)
    arm = PlanarArm.of(robot.arm)
    n = robot.joints[0].gear_ratio
    assert arm.torques([0.0], [0.0], [0.0])[0] / n > capacity  # the premise: horizontal, it cannot hold
    states = [s["pivot"][1]["state"] for ns, s in sorted(run.status.items()) if ns * 1e-9 < T_LIFT]
    assert "slipping" in states and states[-1] == "holding"
    rest = [t for ns, t in sorted(run.truth.items()) if T_LIFT - 0.3 <= ns * 1e-9 < T_LIFT]
    q = rest[0].position[0]
    assert all(t.position[0] == q and t.velocity[0] == 0.0 for t in rest)  # came to rest, held
    assert q < -0.1 and abs(arm.torques([q], [0.0], [0.0])[0]) / n <= capacity  # fell until friction holds it
    print(f"\nslip: from horizontal ({arm.torques([0.0], [0.0], [0.0])[0] / n:.3f} N m at the motor, friction "
          f"{capacity:.3f} N m) the pendulum slipped to {q:.3f} rad and held "
          f"({abs(arm.torques([q], [0.0], [0.0])[0]) / n:.3f} N m)")


def _late(run, t_end):
    return [s["pivot"] for ns, s in sorted(run.status.items()) if t_end - 0.3 <= ns * 1e-9 < t_end - 1e-9]


def test_a_joint_asked_for_more_than_its_motor_can_do_says_so(pendulum_run):
    standin, run, _, _ = pendulum_run
    late = _late(run, T_SLOW)
    assert all(s[1]["state"] == "saturated" and s[0] == 1 for s in late), late[-1]
    assert "cannot reach 3 rad/s" in late[-1][2]
    assert any(name == "twm_joint: pivot" and "cannot reach" in msg and level == 1
               for ns, level, name, msg in run.diagnostics)
    speeds = [c.velocity[0] for c in _ticks(standin, T_LIFT, T_SLOW - 0.01)]
    assert max(speeds) < 0.5 * LIFT  # far from it
    print(f"\nasked for {LIFT:g} rad/s up, the pendulum moved at {min(speeds):.3f} to {max(speeds):.3f} rad/s: "
          f"{late[-1][2]}")


def test_a_joint_asked_for_less_speed_than_its_motor_runs_at_says_so(pendulum_run):
    standin, run, _, _ = pendulum_run
    late = _late(run, T_PENDULUM_END)
    assert all(s[1]["state"] == "dead_zone" and s[0] == 1 for s in late), late[-1]
    speeds = [c.velocity[0] for c in _ticks(standin, T_PENDULUM_END - 0.3, T_PENDULUM_END)]
    assert all(v < 2.0 * SLOW for v in speeds)  # the way asked, but more than twice as fast
    print(f"\nasked for {SLOW:g} rad/s, the pendulum ran at {max(speeds):.3f} to {min(speeds):.3f} rad/s: "
          f"{late[-1][2]}")
