"""The twm_model node on a real graph: a model process (stepping mode unless a test says otherwise) and a peer
node in this process that answers each ElectricalFeedback with a DriveCommand stamped like it (the lockstep
of docs/DESIGN.md)."""

import math
import os
import signal

import numpy as np
import pytest
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from twm_model.physics.drive import Drive
from twm_model.physics.steady_state import ideal as steady_state
from twm_model.physics.structure.motor import build_motor
from twm_msgs.msg import DriveCommand, ElectricalFeedback, MotorState
from twm_tools.graph import Answer, Graph, GraphError

pytestmark = pytest.mark.ros

NS = "/twm"


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Peer:
    """A stand-in driver answering each feedback with ``command`` (or nothing when ``silent``) through
    ``twm_tools.graph`` (the one harness), recording the model's outputs; ``start(**params)`` starts a model
    process and ``spin_until`` waits for a condition."""

    def __init__(self, graph):
        self.graph = graph
        node = graph.node
        self.answer = Answer(node, f"{NS}/electrical_feedback", ElectricalFeedback, f"{NS}/drive_command",
                             DriveCommand())
        self.states, self.joints, self.diagnostics = [], [], []
        node.create_subscription(MotorState, f"{NS}/motor_state", self.states.append, 100)
        node.create_subscription(JointState, f"{NS}/joint_states", self.joints.append, 100)
        node.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, 100)
        self.create_publisher = node.create_publisher

    command = property(lambda self: self.answer.command, lambda self, c: setattr(self.answer, "command", c))
    silent = property(lambda self: self.answer.silent, lambda self, v: setattr(self.answer, "silent", v))

    @property
    def procs(self):
        return [p.proc for p in self.graph.procs]

    def sim_time(self):
        return _ns(self.states[-1].header.stamp) * 1e-9 if self.states else -1.0

    def start(self, mode="stepping", **params):
        self.graph.start(f"model{len(self.graph.procs)}", "twm_model", "twm_model", {"mode": mode, **params}, NS)

    def spin_until(self, condition, wall_timeout=300.0):
        try:
            self.graph.spin_until(condition, "the condition", wall_timeout, procs=self.graph.procs[-1:])
        except GraphError as exc:
            raise AssertionError(f"{exc} (at sim time {self.sim_time():.3f} s)") from None


@pytest.fixture
def graph(tmp_path):
    """A peer on the suite's domain that starts model processes and spins until a condition holds."""
    g = Graph(tmp_path, domain_id=int(os.environ["ROS_DOMAIN_ID"]), name="model_test_peer")
    yield Peer(g)
    g.close()


def _command(amplitude=150.0, frequency=40.8e3, phase=math.pi / 2, enable=True):
    c = DriveCommand()
    c.enable, c.amplitude_a, c.amplitude_b, c.frequency, c.phase_b = enable, amplitude, amplitude, frequency, phase
    return c


def test_settled_speed_matches_the_steady_state_solver_and_start_up_takes_milliseconds(graph):
    """Settled speed within 1 % of the steady-state solver; start-up of the order of ms."""
    graph.command = _command(150.0, 40.8e3)
    graph.start(ideal_wave=True, ambient_temperature=40.0, cooling="forced_air", cooling_air_temperature=40.0,
                publish_rate=1000.0, duration=0.3)
    graph.spin_until(lambda: graph.sim_time() >= 0.3)
    speeds = np.array([m.speed for m in graph.states])
    times = np.array([_ns(m.header.stamp) * 1e-9 for m in graph.states])
    state = graph.states[-1]
    assert state.solver_status == MotorState.SOLVER_OK
    motor = build_motor("usr60", drive_voltage=150.0, temperature=state.stator_temperature + 273.15,
                        polymer_temperature=state.rotor_temperature + 273.15, ideal=True)
    op = steady_state.operating_point(motor, Drive.symmetric(150.0, 40.8e3), 0.0)
    assert op.converged and op.speed > 0
    assert state.speed == pytest.approx(op.speed, rel=0.01)
    assert np.ptp(speeds[times > 0.2]) < 1e-3 * op.speed  # settled
    rise = times[np.argmax(speeds > 0.9 * state.speed)]
    assert 1e-3 <= rise <= 0.05  # the envelope builds up in milliseconds (modal time constant, contact)
    assert state.input_power > 0 and all(math.isfinite(v) for v in state.stator_modal)


def test_holds_its_load_unpowered_and_slides_beyond_the_friction_limit(graph):
    """Unpowered, the rotor holds against a load up to μ f_preload r; beyond it, it slides (2.2, 3.3.3)."""
    graph.command = _command(enable=False)
    motor = build_motor("usr60")
    surface = steady_state.contact_surface(motor)
    limit = motor.contact.mu * motor.contact.preload * surface.mean_radius
    graph.start(load_constant_torque=0.6 * limit, publish_rate=200.0, duration=0.2)
    graph.spin_until(lambda: graph.sim_time() >= 0.2)
    held = graph.states[-1]
    assert held.speed == 0.0 and held.position == 0.0
    assert held.interface_torque == pytest.approx(0.6 * limit)
    assert held.solver_status == MotorState.SOLVER_UNPOWERED
    graph.states.clear()
    graph.start(load_constant_torque=1.5 * limit, publish_rate=200.0, duration=0.1)
    graph.spin_until(lambda: graph.sim_time() >= 0.1)
    assert graph.states[-1].speed < -1.0  # the load drags it backward
    assert graph.states[-1].interface_torque == pytest.approx(limit, rel=1e-6)


def test_bad_commands_are_rejected_with_diagnostics_and_stale_ones_drop_the_drive(graph):
    graph.command = _command()
    graph.start(publish_rate=100.0, command_timeout=0.3, step_sync_timeout=0.2, duration=0.9)
    graph.spin_until(lambda: graph.sim_time() >= 0.1)
    for bad in (_command(amplitude=float("nan")), _command(amplitude=-5.0), _command(frequency=10e3),
                _command(phase=float("inf"))):
        graph.command = bad
        t = graph.sim_time()
        graph.spin_until(lambda t=t: graph.sim_time() >= t + 0.03)
    running = graph.states[-1]
    assert running.speed > 1.0  # the last good drive is kept (rejected commands do not reset the timeout)
    graph.silent = True  # no more commands: stale after command_timeout
    texts = lambda: [(s.message, {kv.key: kv.value for kv in s.values}) for d in graph.diagnostics  # noqa: E731
                     for s in d.status if s.name == "twm_model: motor"]
    graph.spin_until(lambda: graph.sim_time() >= 0.9 and any("timed out" in msg for msg, _ in texts()))
    for m in graph.states:
        assert all(math.isfinite(getattr(m, f)) for f in ("speed", "position", "input_power", "stator_amplitude",
                                                          "stator_temperature", "interface_torque"))
    texts = texts()
    assert any("last input refused: drive_command: DriveCommand." in msg for msg, _ in texts)
    assert int(texts[-1][1]["drive_command_refused"]) >= 4
    reasons = " ".join(v["last_refusal"] for _, v in texts)
    assert "amplitude_a" in reasons and "frequency" in reasons
    assert any("timed out" in msg for msg, _ in texts)
    assert graph.states[-1].input_power == 0.0  # drive off


def test_a_disabling_command_switches_the_drive_off_at_its_stamp_without_a_timeout(graph):
    """A valid DriveCommand with enable false turns the output off from its stamp on, and the model does not
    report a command timeout while such commands keep coming (a driver keeps sending them while disabled)."""
    graph.command = _command()
    graph.start(publish_rate=100.0, command_timeout=0.3, duration=1.0)
    graph.spin_until(lambda: graph.sim_time() >= 0.2)
    graph.command = _command(enable=False)
    off_from = graph.sim_time() + 0.01  # the next commanded period is the first one without drive
    graph.spin_until(lambda: graph.sim_time() >= 1.0)
    after = [m for m in graph.states if _ns(m.header.stamp) * 1e-9 > off_from + 0.015]
    assert after and all(m.input_power == 0.0 for m in after)
    messages = [s.message for d in graph.diagnostics for s in d.status if s.name == "twm_model: motor"]
    assert not any("timed out" in m for m in messages)


def test_in_real_time_the_node_takes_each_period_s_commands_and_rejects_bad_ones(graph):
    """Real time on the wall clock, where the node takes the commands in its time loop (docs/DESIGN.md)."""
    graph.command = _command()
    graph.start(mode="realtime", command_timeout=0.3)
    graph.spin_until(lambda: graph.states and graph.states[-1].speed > 1.0)
    assert graph.states[-1].drive_frequency == 40.8e3
    graph.command = _command(frequency=10e3)
    n = len(graph.diagnostics)
    rejected = lambda: [s for d in graph.diagnostics[n:] for s in d.status if "refused" in s.message]  # noqa: E731
    graph.spin_until(rejected)
    assert "frequency" in {kv.key: kv.value for kv in rejected()[0].values}["last_refusal"]
    assert graph.states[-1].speed > 1.0 and graph.states[-1].drive_frequency == 40.8e3  # the last good drive
    graph.silent = True  # stale after command_timeout (rejected commands never refreshed it)
    timed_out = lambda: any("timed out" in s.message for d in graph.diagnostics[n:] for s in d.status)  # noqa: E731
    graph.spin_until(lambda: timed_out() and graph.states[-1].input_power == 0.0)  # diagnostics come at 1 Hz


def test_with_use_sim_time_the_node_follows_clock_and_takes_the_commands(graph):
    """Real time on /clock: an executor timer runs the period, which takes the commands as on the wall clock."""
    clock = graph.create_publisher(Clock, "/clock", 10)
    graph.command = _command()
    graph.start(mode="realtime", use_sim_time=True)
    now_ns = 0

    def advance():  # 10 ms of ROS time per spin of the peer
        nonlocal now_ns
        now_ns += 10_000_000
        clock.publish(Clock(clock=Time(sec=now_ns // 1_000_000_000, nanosec=now_ns % 1_000_000_000)))
        return bool(graph.states) and graph.states[-1].speed > 1.0

    graph.spin_until(advance)
    assert 0.0 < graph.sim_time() <= now_ns * 1e-9  # stamped on /clock's time, not the wall clock's
    assert graph.states[-1].drive_frequency == 40.8e3


def test_joint_state_velocity_is_the_derivative_of_position(graph):
    graph.command = _command(150.0, 41.0e3)
    graph.start(publish_rate=200.0, duration=0.15)
    graph.spin_until(lambda: graph.joints and _ns(graph.joints[-1].header.stamp) >= 0.15e9)
    joints = [j for j in graph.joints if _ns(j.header.stamp) > 0.05e9]
    assert all(j.name == ["twm_shaft"] for j in joints)
    t = np.array([_ns(j.header.stamp) * 1e-9 for j in joints])
    pos = np.array([j.position[0] for j in joints])
    vel = np.array([j.velocity[0] for j in joints])
    mid = 0.5 * (vel[1:] + vel[:-1])
    assert np.allclose(np.diff(pos) / np.diff(t), mid, rtol=1e-3, atol=1e-6)
    assert vel[-1] > 1.0


def test_ctrl_c_stops_a_stepping_model_cleanly_every_time(graph):
    """SIGINT (once, or twice in a row) while the time loop publishes and the executor's thread takes this
    peer's commands: exit status 0 and no traceback, fifteen times over (the stop used to crash, or end in a
    KeyboardInterrupt traceback, about one time in ten)."""
    graph.command = _command()
    for k in range(15):
        joint = f"shaft{k}"  # this process's outputs, not a late one of the last
        graph.start(duration=1000.0, joint_name=joint)
        seen = lambda joint=joint: [j for j in graph.joints if j.name == [joint]]  # noqa: E731
        graph.spin_until(lambda: len(seen()) > 3 * (k % 5))  # stop at different points of the run
        proc = graph.graph.procs[-1]
        if k % 3 == 0:  # Ctrl-C twice
            proc.proc.send_signal(signal.SIGINT)
        code = proc.stop(timeout=20.0)  # SIGINT
        log = proc.log_path.read_text()
        assert code == 0 and "Traceback" not in log and "Fatal Python error" not in log, (k, code, proc.tail())
