"""Robot files (twm_joint.core.robot): the shipped example loads; mistakes name the file and the field."""

import pathlib

import pytest

from twm_joint.core import robot as robot_file

EXAMPLE = pathlib.Path(__file__).resolve().parents[4] / "robots" / "two_joint_arm" / "robot.yaml"
MINIMAL = {"schema": "twm-robot/1", "name": "r",
           "joints": {"j": {"command_interface": "velocity", "gear_ratio": 10, "position_limits": [-1, 1],
                            "velocity_limit": 2.0}}}


def test_the_example_robot_loads_with_its_joints_motors_and_arm():
    robot = robot_file.load(EXAMPLE)
    assert [j.name for j in robot.joints] == ["shoulder", "elbow"] and robot.motors == ["shoulder", "elbow"]
    assert [lk.joint for lk in robot.arm.links] == ["shoulder", "elbow"]
    model, driver = robot.motor_parameters(robot.joint("elbow"))
    assert model == {"preset": "usr60"}
    assert driver["encoder"] is True and driver["speed_loop.encoder_counts_per_rev"] == 16384
    assert driver["frequency.sweep_rate_hz_per_s"] == 8000.0  # the robot's drive settings


def test_defaults_of_a_minimal_robot():
    robot = robot_file.parse(MINIMAL)
    j = robot.joints[0]
    assert (j.motor, j.direction, j.offset, j.speed_mode) == ("j", 1, 0.0, "via_frequency")
    assert robot.bridge.joint_commands_topic == "/robot_joint_commands"  # JointStateTopicSystem's source
    assert robot.bridge.joint_states_topic == "/robot_joint_states"
    assert robot.arm is None


def _joint(**changes):
    return {**MINIMAL, "joints": {"j": {**MINIMAL["joints"]["j"], **changes}}}


@pytest.mark.parametrize(("doc", "where", "text"), [
    ({**MINIMAL, "schema": "x"}, "f.yaml.schema", "twm-robot/1"),
    ({**MINIMAL, "jionts": {}}, "f.yaml", "did you mean 'joints'"),
    (_joint(gear_ratio=0), "f.yaml.joints.j.gear_ratio", "> 0"),
    (_joint(direction=2), "f.yaml.joints.j.direction", "1 or -1"),
    (_joint(command_interface="effort"), "f.yaml.joints.j.command_interface", "position, velocity"),
    (_joint(position_limits=[1, -1]), "f.yaml.joints.j.position_limits", "below"),
    (_joint(offset=3.0), "f.yaml.joints.j.offset", "within the position limits"),
    (_joint(speed_mode="open_loop"), "f.yaml.joints.j.speed_mode", "via_frequency"),
    (_joint(position_loop={"kd": 1}), "f.yaml.joints.j.position_loop", "unknown key 'kd'"),
    (_joint(velocity_limit=float("nan")), "f.yaml.joints.j.velocity_limit", "finite"),
    ({**MINIMAL, "arm": {"links": [{"joint": "k", "length": 1, "mass": 1}]}}, "f.yaml.arm.links", "one link per joint"),
    ({**MINIMAL, "bridge": {"joint_states_topic": "states"}}, "f.yaml.bridge.joint_states_topic", "absolute"),
])
def test_mistakes_are_reported_with_the_file_and_the_field(doc, where, text):
    with pytest.raises(robot_file.RobotError) as exc:
        robot_file.parse(doc, "f.yaml")
    assert str(exc.value).startswith(where + ":") and text in str(exc.value)


def test_two_joints_on_one_motor_are_refused():
    doc = {**MINIMAL, "joints": {"a": {**MINIMAL["joints"]["j"], "motor": "m"},
                                 "b": {**MINIMAL["joints"]["j"], "motor": "m"}}}
    with pytest.raises(robot_file.RobotError, match="motor 'm' drives more than one joint"):
        robot_file.parse(doc, "f.yaml")
