"""The bridge's logic without ROS (twm_joint.core.joint, .bridge): gear, direction, offset and encoder; the
command contract (unknown joints, NaN, limits refused whole); the position loop; reversals from standstill;
what each joint's status says; the drives' timeout; the arm's load on each motor."""

import math

import pytest

from twm_joint.core import robot as robot_file
from twm_joint.core.arm import Link, PlanarArm
from twm_joint.core.bridge import Bridge
from twm_joint.core.joint import DriveSample

DT = 0.01
CPR = 1000


def robot(arm=False, **joint_b):
    joints = {
        "a": {"command_interface": "position", "gear_ratio": 10.0, "position_limits": [-1.0, 1.0],
              "velocity_limit": 0.5, "encoder_counts_per_rev": CPR, "position_loop": {"kp": 2.0, "tolerance": 0.01},
              "velocity_filter": 0.0},
        "b": {"command_interface": "velocity", "gear_ratio": 5.0, "direction": -1, "offset": 0.5,
              "position_limits": [-2.0, 2.0], "velocity_limit": 1.0, "encoder_counts_per_rev": CPR,
              "velocity_filter": 0.0, "status": {"persistence": 0.05}, **joint_b},
    }
    doc = {"schema": "twm-robot/1", "name": "r", "joints": joints, "bridge": {"command_timeout": 0.5}}
    if arm:
        doc["arm"] = {"links": [{"joint": "a", "length": 0.3, "mass": 1.0}, {"joint": "b", "length": 0.2, "mass": 0.5}]}
    return robot_file.parse(doc)


def sample(theta=0.0, effort=0.0, speed=0.0, load=0.0, state="tracking", output=150.0, faults=()):
    return DriveSample(theta, effort, theta, speed, load, state, output, faults)


def step(bridge, t, samples, command=None):
    sensed = bridge.sense(t, samples)
    if command is not None:
        bridge.command(t, *command)
    return sensed, bridge.answer()


def test_states_come_through_the_gear_direction_offset_and_the_encoder():
    bridge = Bridge(robot())
    count = 2 * math.pi / CPR
    theta_a, theta_b = 10.4 * count, -3.7 * count  # floored to 10 and -4 counts
    sensed, _ = step(bridge, 0.0, [sample(theta_a, effort=0.2), sample(theta_b, effort=0.1)])
    (pa, va, ea), (pb, vb, eb) = sensed.states
    assert pa == pytest.approx(10 * count / 10.0) and ea == pytest.approx(0.2 * 10.0)
    assert pb == pytest.approx(-(-4 * count) / 5.0 + 0.5) and eb == pytest.approx(-0.1 * 5.0)
    assert sensed.truth[1][0] == pytest.approx(-theta_b / 5.0 + 0.5)  # ground truth: not quantised
    sensed, _ = step(bridge, DT, [sample(theta_a + 5 * count), sample(theta_b)])
    assert sensed.states[0][1] == pytest.approx(5 * count / 10.0 / DT)  # encoder speed, unfiltered here


@pytest.mark.parametrize(("names", "positions", "velocities", "reason"), [
    (["a", "c"], [0.1, 0.0], [], "'c' is not a joint of r"),
    (["a"], [float("nan")], [], "position is nan"),
    (["a"], [1.5], [], "outside its limits"),
    (["b"], [], [1.5], "beyond its limit 1 rad/s"),
    (["b"], [], [float("inf")], "velocity is inf"),
    (["b"], [0.0], [], "no velocity (its command interface)"),
    (["a", "b"], [0.1], [0.2, 0.2], "1 positions for 2 joint names"),
    (["a", "a"], [0.1, 0.1], [], "named twice"),
])
def test_a_bad_command_is_refused_whole_and_the_last_one_stays(names, positions, velocities, reason):
    bridge = Bridge(robot())
    assert bridge.command(0.0, ["a", "b"], [0.2, 0.0], [0.0, 0.3]) is None
    got = bridge.command(0.01, names, positions, velocities)
    assert got is not None and reason in got
    _, out = step(bridge, 0.01, [sample(), sample()])
    assert bridge.joints[0].target == 0.2 and bridge.joints[1].velocity == 0.3
    assert bridge.counts == {"commands": 1, "refused": 1}
    refusals = [d for d in out.diagnostics if d[1] == "twm_joint: commands" and d[2].startswith("refused")]
    assert refusals and reason in refusals[0][2] and refusals[0][0] == 1  # WARN


def test_the_position_loop_drives_to_the_target_and_idles_within_its_tolerance():
    bridge = Bridge(robot())
    joint = bridge.joints[0]
    _, out = step(bridge, 0.0, [sample(), sample()], (["a"], [0.1], []))
    assert out.targets[0] == (0.1, pytest.approx(2.0 * 0.1))  # kp e
    assert out.commands["a"]["speed_setpoint"] == pytest.approx(10.0 * 0.2) and out.commands["a"]["enable"]
    at = 0.095 / 10 * 10  # within the tolerance 0.01 of the target: [motor rad] = joint x gear
    _, out = step(bridge, DT, [sample(at * 10), sample()])
    assert joint.holding and out.commands["a"]["speed_setpoint"] == 0.0  # the driver idles; friction holds
    _, out = step(bridge, 2 * DT, [sample(0.085 * 10), sample()])
    assert out.commands["a"]["speed_setpoint"] == 0.0  # inside twice the tolerance: still holding
    _, out = step(bridge, 3 * DT, [sample(0.075 * 10), sample()])
    assert out.commands["a"]["speed_setpoint"] > 0.0  # beyond it: moves again


def test_successive_positions_give_a_feedforward_speed_clamped_at_the_limit():
    bridge = Bridge(robot())
    step(bridge, 0.0, [sample(), sample()], (["a"], [0.0], []))
    _, out = step(bridge, DT, [sample(), sample()], (["a"], [0.002], []))
    assert out.targets[0][1] == pytest.approx(0.2 + 2.0 * 0.002)  # 0.002 rad in 10 ms + kp e
    _, out = step(bridge, 2 * DT, [sample(), sample()], (["a"], [0.5], []))
    assert out.targets[0][1] == 0.5  # a step: clamped at the velocity limit


def test_a_reversal_waits_for_standstill():
    bridge = Bridge(robot())
    count = 2 * math.pi / CPR
    step(bridge, 0.0, [sample(), sample(0.0)], (["b"], [], [0.4]))  # b: direction -1, so the motor turns -
    _, out = step(bridge, DT, [sample(), sample(-20 * count)], (["b"], [], [-0.4]))
    assert out.commands["b"]["speed_setpoint"] == 0.0 and out.commands["b"]["direction"] == -1  # still turning
    _, out = step(bridge, 2 * DT, [sample(), sample(-20 * count)])
    assert out.commands["b"] == {"enable": True, "direction": 1, "speed_setpoint": pytest.approx(2.0),
                                 "speed_mode": "via_frequency"}


def status_after(bridge, samples, command=None, ticks=1):
    """Joint b's status after ``ticks`` ticks of ``samples(t)`` (``command`` at the first)."""
    out = None
    for k in range(ticks):
        _, out = step(bridge, k * DT, samples(k * DT), command if k == 0 else None)
    return out.statuses[1]


def test_what_the_status_says():
    count = 2 * math.pi / CPR
    cases = {
        "holding": (lambda t: [sample(), sample(output=0.0, state="idle")], None),
        "slipping": (lambda t: [sample(), sample(-t * 100 * count, output=0.0, state="idle")], None),
        "fault": (lambda t: [sample(), sample(state="fault", output=0.0, faults=("stall",))], None),
        "derated": (lambda t: [sample(), sample(state="derated")], None),
        "starting": (lambda t: [sample(), sample(state="sweeping")], None),
        # b asked for -0.5 rad/s (motor +2.5 rad/s): the encoder shows it slower, or faster
        "saturated": (lambda t: [sample(), sample(t * 1.0)], (["b"], [], [-0.5])),
        "dead_zone": (lambda t: [sample(), sample(t * 5.0)], (["b"], [], [-0.5])),
        "tracking": (lambda t: [sample(), sample(t * 2.5)], (["b"], [], [-0.5])),
    }
    for state, (samples, command) in cases.items():
        status = status_after(Bridge(robot()), samples, command, ticks=8)
        assert status.state == state, (state, status)
    fault = status_after(Bridge(robot()), cases["fault"][0])
    assert fault.level == 2 and "stall" in fault.message


def test_a_velocity_joint_stops_at_its_position_limit():
    bridge = Bridge(robot())
    theta = -(2.0 - 0.5) * 5.0  # b at its upper limit 2 rad
    status = status_after(bridge, lambda t: [sample(), sample(theta)], (["b"], [], [0.5]))
    assert status.state == "at_limit" and bridge.joints[1].setpoint == 0.0


def test_without_commands_for_the_timeout_the_drives_go_off_and_a_command_brings_them_back():
    bridge = Bridge(robot())
    step(bridge, 0.0, [sample(), sample()], (["b"], [], [0.5]))
    _, out = step(bridge, 0.5, [sample(), sample()])
    assert out.commands["b"]["enable"]
    _, out = step(bridge, 0.51, [sample(), sample()])
    assert not out.commands["b"]["enable"] and any("no command for 0.5 s" in d[2] for d in out.diagnostics)
    _, out = step(bridge, 0.52, [sample(), sample()], (["b"], [], [0.5]))
    assert out.commands["b"]["enable"]
    bridge.set_enabled(False)
    _, out = step(bridge, 0.53, [sample(), sample()], (["b"], [], [0.5]))
    assert not out.commands["b"]["enable"]


def test_the_arm_loads_each_motor_with_its_own_inertia_and_the_rest_of_its_torque():
    bridge = Bridge(robot(arm=True))
    arm = PlanarArm([Link.rod(0.3, 1.0), Link.rod(0.2, 0.5)])
    theta = (0.2 * 10.0, -(0.3 - 0.5) * 5.0)  # joint angles 0.2 and 0.3 rad
    _, out = step(bridge, 0.0, [sample(theta[0]), sample(theta[1])])
    (i_a, rest_a), (i_b, rest_b) = arm.loads([0.2, 0.3], [0.0, 0.0], [0.0, 0.0])
    assert out.loads["a"] == (pytest.approx(rest_a / 10.0), pytest.approx(i_a / 100.0))
    assert out.loads["b"] == (pytest.approx(-rest_b / 5.0), pytest.approx(i_b / 25.0))  # direction -1
