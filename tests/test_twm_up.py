"""``twm up``: what it starts, with which parameters, and the README's first session: the example arm in real
time, driven by the ten-line rclpy controller shown there."""

import os
import pathlib
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

import pytest
import yaml
from joint_hw_standin import hardware_info
from sensor_msgs.msg import JointState

from twm_joint.core import robot as robot_file
from twm_joint.core.robot import RobotError
from twm_tools.commands import up
from twm_tools.graph import Graph, find_executable

ROOT = pathlib.Path(__file__).resolve().parents[1]
ARM = ROOT / "robots" / "two_joint_arm"
ROBOT, URDF = ARM / "robot.yaml", ARM / "urdf" / "two_joint_arm.urdf.xacro"


def _readme_controller():
    """The controller shown in README's "Your own controller" (its python block), run as a user copies it."""
    text = (ROOT / "README.md").read_text().split("## Your own controller", 1)[1]
    return text.split("```python\n", 1)[1].split("```", 1)[0]


def test_a_robot_in_lockstep_gets_its_motors_the_joint_settings_and_the_bridge():
    p = up.plan(ROBOT, sim_time=True)
    assert p.namespaces == ["/twm/shoulder", "/twm/elbow"]
    assert p.plant == {"motors": ["shoulder", "elbow"], "mode": "lockstep", "sync_timeout": up.LOCKSTEP_WAIT}
    assert p.sections["/twm/shoulder/twm_model"] == {"preset": "usr60", "shaft_load_sync": True}
    driver = p.sections["/twm/elbow/twm_driver"]
    assert driver["encoder"] is True and driver["speed_loop.encoder_counts_per_rev"] == 16384
    assert driver["preset"] == "usr60" and driver["frequency.sweep_rate_hz_per_s"] == 8000.0
    assert p.bridge == {"robot": str(ROBOT), "lockstep": True, "use_sim_time": True}
    assert p.maps == {("usr60", "", False)}
    text = up.describe(p, 7, "runs/x")
    assert "/robot_joint_commands" in text and "/robot_joint_states" in text and "ROS domain 7" in text
    assert "twm record -o runs/two_joint_arm --regex '^/twm/|^/diagnostics$|^/robot_joint_states$|" in text
    assert up.plan(ROBOT).sections["/twm/shoulder/twm_model"] == {"preset": "usr60"}  # real time: no load sync


def test_motors_alone_one_in_twm_or_several_each_in_its_namespace():
    one = up.plan()
    assert one.namespaces == ["/twm"] and one.plant == {"motors": [""], "mode": "realtime"} and one.bridge is None
    assert set(one.sections) == {"/twm/twm_model", "/twm/twm_driver"}
    three = up.plan(motors="3", overrides=["driver.encoder=true", "model.ambient_temperature=30"])
    assert three.namespaces == ["/twm/m1", "/twm/m2", "/twm/m3"]
    assert three.sections["/twm/m2/twm_driver"]["encoder"] is True
    assert three.sections["/twm/m3/twm_model"]["ambient_temperature"] == 30
    assert up.plan(motors="left,right").namespaces == ["/twm/left", "/twm/right"]


@pytest.mark.parametrize(("kwargs", "text"), [
    ({"robot_path": ROBOT, "motors": "2"}, "a robot file names its motors"),
    ({"motors": "a,a"}, "distinct names"),
    ({"motors": "0"}, "at least one"),
    ({"overrides": ["plant.x=1"]}, "model.PARAM=VALUE"),
])
def test_bad_arguments_are_refused(kwargs, text):
    with pytest.raises(ValueError, match=text):
        up.plan(**kwargs)


def test_a_bad_robot_file_is_refused_with_its_field(tmp_path):
    bad = tmp_path / "robot.yaml"
    bad.write_text("schema: twm-robot/1\nname: r\njoints: {j: {command_interface: torque}}\n")
    with pytest.raises(RobotError, match=r"robot.yaml.joints.j.gear_ratio: is required"):
        up.plan(bad)


def test_the_example_urdf_and_controllers_match_its_robot_file():
    robot = robot_file.load(ROBOT)
    topic = hardware_info(URDF)
    assert topic.plugin == "joint_state_topic_hardware_interface/JointStateTopicSystem"
    assert topic.params["joint_commands_topic"] == robot.bridge.joint_commands_topic
    assert topic.params["joint_states_topic"] == robot.bridge.joint_states_topic
    assert float(topic.params["trigger_joint_command_threshold"]) < 0  # a command every cycle (lockstep)
    assert topic.joints == [(j.name, [j.command_interface]) for j in robot.joints]
    mock = hardware_info(URDF, mock=True)
    assert mock.plugin == "mock_components/GenericSystem" and mock.joints == topic.joints
    for joint in ET.parse(URDF).getroot().findall("joint"):
        if joint.get("type") == "revolute":
            spec, limit = robot.joint(joint.get("name")), joint.find("limit")
            assert (float(limit.get("lower")), float(limit.get("upper"))) == spec.position_limits
            assert float(limit.get("velocity")) == spec.velocity_limit
    controllers = yaml.safe_load((ARM / "config" / "ros2_controllers.yaml").read_text())
    jtc = controllers["joint_trajectory_controller"]["ros__parameters"]
    assert jtc["joints"] == [j.name for j in robot.joints] and jtc["command_interfaces"] == ["position"]
    assert controllers["controller_manager"]["ros__parameters"]["update_rate"] == 100  # the motors' tick


@pytest.mark.ros
def test_the_readme_controller_drives_the_arm_in_real_time(tmp_path):
    domain = os.environ["ROS_DOMAIN_ID"]
    (tmp_path / "my_controller.py").write_text(_readme_controller())
    out = tmp_path / "up.out"
    with open(out, "w") as fh:
        twm_up = subprocess.Popen([find_executable("twm", "twm_tools"), "up", str(ROBOT), "--domain-id", domain,
                                   "--logs", str(tmp_path / "logs")], stdout=fh, stderr=subprocess.STDOUT)
    with open(tmp_path / "controller.out", "w") as fh:  # (Ctrl-C ends rclpy.spin with a traceback)
        controller = subprocess.Popen([sys.executable, str(tmp_path / "my_controller.py")], stdout=fh,
                                      stderr=subprocess.STDOUT)
    graph = Graph(tmp_path / "watch", domain_id=int(domain), name="readme_watcher")
    states = []
    try:
        graph.node.create_subscription(JointState, "/robot_joint_states", states.append, 10)

        def there():
            assert twm_up.poll() is None and controller.poll() is None, out.read_text()[-3000:]
            return states and all(abs(p - g) < 0.01 for p, g in zip(states[-1].position, (0.5, -0.6), strict=True))

        graph.spin_until(there, "the arm at the README's goal", timeout=120)
        stamp = states[-1].header.stamp.sec + 1e-9 * states[-1].header.stamp.nanosec
        assert abs(stamp - time.time()) < 5.0  # real time: wall-clock stamps
    finally:
        controller.send_signal(signal.SIGINT)
        twm_up.send_signal(signal.SIGINT)  # Ctrl-C
        twm_up.wait(timeout=60)
        controller.wait(timeout=30)
        graph.close()
    assert twm_up.returncode == 0 and "Stopped joint, plant" in out.read_text()
