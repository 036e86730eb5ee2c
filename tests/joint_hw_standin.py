"""A stand-in for ros2_control's joint_state_topic_hardware_interface/JointStateTopicSystem (not a test itself).

ros2_control is not on PyPI; its contract is, and this follows it as the plugin's source does, reading the
robot's URDF (its ``<ros2_control>`` block, the JointStateTopicSystem branch): each controller-manager cycle
``read()`` copies the newest JointState of ``joint_states_topic`` (SensorDataQoS) into the joints' states by
name, the controller computes the commands, and ``write()`` publishes one JointState on
``joint_commands_topic`` (QoS depth 1) naming every joint with the values of its command interfaces (position
and/or velocity), unless the positions are within ``trigger_joint_command_threshold`` of the states. The
header stamp is the node's time, here the tick's (what ``now()`` gives a controller manager on the sim clock).

One cycle per state received: at 100 Hz, the emulator's tick, so in lockstep it answers every tick.
``pause_at`` holds the cycle of the first tick at or after that time (``paused``) until ``resume()``: a test
makes its synchronous changes (a service call) there, before that tick's command, as a scenario does.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import JointState

XACRO = "{http://www.ros.org/wiki/xacro}"


@dataclass
class HardwareInfo:
    """The JointStateTopicSystem part of a URDF's <ros2_control>: joints with their command interfaces, and
    the hardware parameters."""

    joints: list  # [(name, [command interfaces])]
    params: dict
    plugin: str


def hardware_info(urdf_path, mock=False) -> HardwareInfo:
    """The <ros2_control> block of a URDF or xacro file (the ``mock_hardware`` branch if ``mock``)."""
    root = ET.parse(urdf_path).getroot()
    control = root.find("ros2_control")
    hardware = control.find("hardware")
    branch = hardware.find(f"{XACRO}if" if mock else f"{XACRO}unless")
    branch = hardware if branch is None else branch
    params = {p.get("name"): p.text.strip() for p in branch.findall("param")}
    joints = [(j.get("name"), [c.get("name") for c in j.findall("command_interface")]) for j in control.findall("joint")]
    return HardwareInfo(joints, params, branch.find("plugin").text.strip())


@dataclass
class Cycle:
    """One controller-manager cycle: the tick's stamp [s], the joints' states as read, the command written
    (None when the threshold held it back)."""

    t: float
    position: list
    velocity: list
    effort: list
    command: JointState | None = None


@dataclass
class StandIn:
    """The hardware interface and a controller on ``node`` (see the module docstring). ``controller(t,
    positions)`` returns {joint: value} for the command interfaces, or a JointState to send as it is."""

    node: object
    info: HardwareInfo
    controller: object
    cycles: dict = field(default_factory=dict)  # stamp [ns] -> Cycle
    pause_at: float | None = None
    paused: JointState | None = None

    def __post_init__(self):
        names = [name for name, _ in self.info.joints]
        self.states = {k: [0.0] * len(names) for k in ("position", "velocity", "effort")}
        self.threshold = float(self.info.params.get("trigger_joint_command_threshold", 1e-5))
        self.pub = self.node.create_publisher(JointState, self.info.params.get("joint_commands_topic",
                                                                               "/robot_joint_commands"),
                                              QoSProfile(depth=1))
        self.node.create_subscription(JointState, self.info.params.get("joint_states_topic", "/robot_joint_states"),
                                      self._on_state, qos_profile_sensor_data)

    def _on_state(self, msg):
        ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        if self.pause_at is not None and ns * 1e-9 >= self.pause_at - 1e-9:
            self.pause_at, self.paused = None, msg
            return
        if self.paused is None:
            self.cycle(msg)

    def resume(self):
        msg, self.paused = self.paused, None
        self.cycle(msg)

    def cycle(self, msg):
        """read(), the controller, write()."""
        names = [name for name, _ in self.info.joints]
        for i, name in enumerate(msg.name):  # read(): by name, as the plugin does
            if name in names:
                j = names.index(name)
                self.states["position"][j] = msg.position[i]
                if len(msg.velocity):
                    self.states["velocity"][j] = msg.velocity[i]
                if len(msg.effort):
                    self.states["effort"][j] = msg.effort[i]
        ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        cycle = Cycle(ns * 1e-9, *(list(self.states[k]) for k in ("position", "velocity", "effort")))
        out = self.controller(cycle.t, cycle.position)
        if not isinstance(out, JointState):
            commands = [out.get(name, math.nan) for name in names]
            # the plugin's position commands: a joint without that interface keeps its initial 0
            positions = [commands[j] if "position" in ifs else 0.0 for j, (_, ifs) in enumerate(self.info.joints)]
            if sum(abs(s - c) for s, c in zip(cycle.position, positions, strict=True)) <= self.threshold:
                self.cycles.setdefault(ns, cycle)  # write(): nothing to send
                return
            out = JointState(name=names)
            for j, (_, ifs) in enumerate(self.info.joints):
                if "position" in ifs:
                    out.position.append(commands[j])
                if "velocity" in ifs:
                    out.velocity.append(commands[j])
        out.header = msg.header
        cycle.command = out
        self.cycles.setdefault(ns, cycle)  # a repeated state is answered again, and recorded once
        self.pub.publish(out)
