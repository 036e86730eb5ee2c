"""The composed plant (``twm_plant``: motor and driver in one process behind the driver's interface) on a real
graph: in lockstep with a controller answering each tick it steps exactly as the in-process engine does,
for one motor and for two in their own namespaces; in real time it follows the wall clock."""

import os
import time

import pytest
from sensor_msgs.msg import JointState

from twm_msgs.msg import DriverCommand, DriverStatus, MotorState
from twm_tools.engine import Session
from twm_tools.graph import Answer, Graph

pytestmark = pytest.mark.ros


def _command(speed):
    return DriverCommand(enable=True, direction=1 if speed > 0 else -1, speed_setpoint=abs(speed))


def _engine(speed, until):
    s = Session()
    s.set_command(enable=True, direction=1 if speed > 0 else -1, speed_setpoint=abs(speed))
    s.run(until)
    return {round(x.t * 1e9): x for x in s.series()}


@pytest.fixture
def graph(tmp_path):
    g = Graph(tmp_path, domain_id=int(os.environ["ROS_DOMAIN_ID"]), name="plant_test_controller")
    yield g
    g.close()


def _listen(graph, namespace):
    statuses, states = {}, {}
    stamp = lambda m: m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec  # noqa: E731
    graph.node.create_subscription(DriverStatus, f"{namespace}/driver_status",
                                   lambda m: statuses.__setitem__(stamp(m), m), 500)
    graph.node.create_subscription(MotorState, f"{namespace}/motor_state", lambda m: states.__setitem__(stamp(m), m),
                                   500)
    return statuses, states


def _same(expected, statuses, states):
    """Every tick's DriverStatus and MotorState equal the engine's, field by field (floats exactly)."""
    assert sorted(statuses) == sorted(expected) and sorted(states) == sorted(expected)
    for t, sample in expected.items():
        for name, value in vars(sample.status).items():
            if name != "header":
                got = getattr(statuses[t], name)
                assert got == value or (got != got and value != value), (t, name, got, value)
        for name in ("speed", "position", "input_power", "stator_temperature", "drive_frequency"):
            assert getattr(states[t], name) == getattr(sample.state, name), (t, name)


def test_in_lockstep_the_plant_steps_as_the_engine(graph):
    duration = 3.0  # the start-up sweep ends at 2.05 s
    statuses, states = _listen(graph, "/twm")
    controller = Answer(graph.node, "/twm/joint_states", JointState, "/twm/driver_command", _command(10.0))
    plant = graph.start("plant", "twm_plant", "twm_tools", {"duration": duration, "sync_timeout": 60.0})
    graph.spin_until(lambda: not plant.alive() and len(statuses) >= 301 and len(states) >= 301, "the plant's 3 s",
                     300, procs=[])
    assert controller.heard == 301 and plant.proc.returncode == 0
    _same(_engine(10.0, duration), statuses, states)
    assert statuses[round(duration * 1e9)].state == DriverStatus.STATE_TRACKING


def test_two_motors_in_one_plant_each_in_its_namespace(graph):
    duration = 1.0
    out = {ns: _listen(graph, f"/twm/{ns}") for ns in ("a", "b")}
    for ns, speed in (("a", 8.0), ("b", -12.0)):
        Answer(graph.node, f"/twm/{ns}/joint_states", JointState, f"/twm/{ns}/driver_command", _command(speed))
    plant = graph.start("plant", "twm_plant", "twm_tools", {"duration": duration, "motors": ["a", "b"]})
    graph.spin_until(lambda: not plant.alive() and all(len(s) >= 101 and len(m) >= 101 for s, m in out.values()),
                     "both motors", 60, procs=[])
    _same(_engine(8.0, duration), *out["a"])
    _same(_engine(-12.0, duration), *out["b"])


def test_in_real_time_the_plant_follows_the_wall_clock_and_the_newest_command(graph):
    statuses, states = _listen(graph, "/twm")
    pub = graph.node.create_publisher(DriverCommand, "/twm/driver_command", 10)
    graph.start("plant", "twm_plant", "twm_tools", {"mode": "realtime"})
    graph.spin_until(lambda: pub.get_subscription_count() > 0 and states, "the plant on the graph", 300)
    command = _command(10.0)

    def running():
        command.header.stamp = graph.node.get_clock().now().to_msg()
        pub.publish(command)
        return any(s.state == DriverStatus.STATE_TRACKING for s in statuses.values())

    graph.spin_until(running, "the driver tracking", 60)
    stamps = sorted(states)
    span = (stamps[-1] - stamps[0]) * 1e-9
    wall_now = graph.node.get_clock().now().nanoseconds
    assert abs(wall_now - stamps[-1]) < 2e9  # stamped with the wall clock
    # 100 Hz on the period grid; a plant more than 10 periods behind skips ahead, as a loaded machine may make it
    assert all((b - a) % 10_000_000 == 0 for a, b in zip(stamps, stamps[1:], strict=False))
    assert len(stamps) >= 0.5 * span * 100



def test_a_stamped_shaft_load_acts_from_its_tick_with_its_inertia(graph):
    """Two motors held by friction, drives off; from t1 each gets a ShaftLoad beyond the friction capacity, b
    with twice a's inertia (and the rotor's again): both slip from t1 on, not from when the load arrived (it is
    sent 20 ms of wall time after the tick's DriverCommand, and the plant waits for it), b at half a's rate."""
    from std_msgs.msg import Header

    from twm_model.physics.realtime import opmap
    from twm_msgs.msg import ShaftLoad

    constants = opmap.load_or_build("usr60").constants
    torque, rotor = 1.2 * constants["friction_torque"], constants["rotor_inertia"]
    inertia = {"a": 100.0 * rotor, "b": 201.0 * rotor}  # with the rotor's: 101 and 202 times it
    duration, t1, n = 0.4, 0.2, 41
    out = {ns: _listen(graph, f"/twm/{ns}") for ns in ("a", "b")}
    pubs = {ns: graph.node.create_publisher(ShaftLoad, f"/twm/{ns}/shaft_load", 100) for ns in ("a", "b")}
    late = []  # (wall time heard, motor, stamp)

    def send_late():
        while late and time.monotonic() - late[0][0] >= 0.02:
            _, ns, stamp = late.pop(0)
            on = stamp.sec + 1e-9 * stamp.nanosec >= t1 - 1e-9
            pubs[ns].publish(ShaftLoad(header=Header(stamp=stamp), torque=torque if on else 0.0,
                                       inertia=inertia[ns] if on else 0.0))

    for ns in ("a", "b"):
        command = graph.node.create_publisher(DriverCommand, f"/twm/{ns}/driver_command", 100)

        def on_state(msg, ns=ns, command=command):
            command.publish(DriverCommand(header=msg.header))  # drive off
            late.append((time.monotonic(), ns, msg.header.stamp))

        graph.node.create_subscription(JointState, f"/twm/{ns}/joint_states", on_state, 100)
    graph.node.create_timer(0.005, send_late)
    sync = {"shaft_load_sync": True}
    plant = graph.start("plant", "twm_plant", "twm_tools", {"duration": duration, "motors": ["a", "b"]},
                        sections={"/twm/a/twm_model": sync, "/twm/b/twm_model": sync})
    graph.spin_until(lambda: not plant.alive() and all(len(s) >= n for _, s in out.values()), "both motors", 60,
                     procs=[])
    assert plant.proc.returncode == 0
    k1 = round(t1 * 100)
    for ns in ("a", "b"):
        states = [out[ns][1][k * 10_000_000] for k in range(n)]
        assert all(s.position == 0.0 and s.speed == 0.0 for s in states[: k1 + 1]), ns  # held up to t1
        assert states[k1 + 1].speed < 0.0, ns  # slipping from t1 on, the way the load pushes
        assert all(s.load_torque == torque for s in states[k1 + 1:]), ns
    a, b = (out[ns][1][(n - 1) * 10_000_000].speed for ns in ("a", "b"))
    assert b / a == pytest.approx(0.5, rel=0.02)  # (torque - friction) / (rotor + load inertia)


def test_a_shaft_load_beyond_what_the_model_takes_is_refused_and_the_plant_runs_on(graph):
    """A ShaftLoad that, on top of the SetLoad load, is outside SetLoad's declared range (10 N m): refused with
    a warning, the last load holds, the plant runs to its end (it used to die of the uncaught refusal)."""
    from std_msgs.msg import Header

    from twm_msgs.msg import ShaftLoad

    _, states = _listen(graph, "/twm")
    loads = graph.node.create_publisher(ShaftLoad, "/twm/shaft_load", 100)
    commands = graph.node.create_publisher(DriverCommand, "/twm/driver_command", 100)

    def on_state(msg):
        commands.publish(DriverCommand(header=msg.header))  # drive off
        loads.publish(ShaftLoad(header=Header(stamp=msg.header.stamp), torque=10.0, inertia=0.0))

    graph.node.create_subscription(JointState, "/twm/joint_states", on_state, 100)
    plant = graph.start("plant", "twm_plant", "twm_tools", {"duration": 0.3},
                        sections={"/twm/twm_model": {"shaft_load_sync": True}})
    graph.spin_until(lambda: not plant.alive() and len(states) >= 31, "the plant's 0.3 s", 120, procs=[])
    assert plant.proc.returncode == 0
    assert len(states) == 31 and all(s.load_torque == 0.0 and s.speed == 0.0 for s in states.values())
