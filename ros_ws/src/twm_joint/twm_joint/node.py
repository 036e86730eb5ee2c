"""The ``twm_joint`` node: a robot's joints on the emulated motors, behind ros2_control's topic contract.

A thin rclpy shell around :class:`twm_joint.core.bridge.Bridge`: messages to SI values and back, the tick
assembly and the lockstep wait. It speaks ``joint_state_topic_hardware_interface/JointStateTopicSystem``'s
contract: commands as ``sensor_msgs/JointState`` on the robot file's ``joint_commands_topic`` (joint names
with positions and/or velocities), states as ``sensor_msgs/JointState`` on its ``joint_states_topic``. Run in
namespace /twm beside a ``twm_plant`` of the robot's motors (``twm up ROBOT.yaml`` starts both):

    twm_joint --ros-args -r __ns:=/twm -p robot:=robots/two_joint_arm/robot.yaml

Interfaces (``<m>``: each joint's motor):

* sub ``<m>/joint_states`` (the encoder's shaft and the shaft torque), ``<m>/motor_state`` (ground truth, the
  arm's pose), ``<m>/driver_status``; the commands;
* pub ``<m>/driver_command`` (every tick), ``<m>/shaft_load`` (with an arm); the states;
  ``joints/ground_truth`` (JointState: the model's true joint angles and speeds, effort = the load's torque),
  ``joints/setpoint`` (JointState: position targets, the speeds asked of the drivers), ``joints/status``
  (DiagnosticArray, one status per joint every tick: what a controller can read about each joint),
  ``/diagnostics`` (on changes, refusals and every second);
* srv ``joints/enable`` (std_srvs/SetBool): drives on or off.

Ticks: when every motor's ``joint_states`` and ``motor_state`` of a stamp t have come (in lockstep also its
``driver_status`` of the tick before, for at most 0.5 s) the states stamped t go out. With ``lockstep`` the answer waits for a
command stamped >= t (a controller answering each tick; a refused command answers too; after the first one,
at most ``sync_timeout`` [s, wall] of the robot file, then the last command holds), else it goes out at once
with the newest command. While it waits the states go out again every 0.5 s (for a controller that joined late);
when the plant sends a tick already answered again (an answer sent before discovery matched is lost), the
answer goes out again.
"""

import math
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Header
from std_srvs.srv import SetBool

from twm_joint.core import robot as robot_file
from twm_joint.core.bridge import Bridge
from twm_joint.core.joint import DriveSample
from twm_msgs.msg import DriverCommand, DriverStatus, MotorState, ShaftLoad

SPEED_MODES = {name: getattr(DriverCommand, f"SPEED_{name.upper()}") for name in robot_file.SPEED_MODES}
REPEAT_PERIOD = 0.5  # [s, wall] states of a tick sent again while waiting for its command
STATUS_WAIT = 0.5  # [s, wall] lockstep: how long a tick waits for the drivers' statuses of the tick before


def _ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _stamp(ns):
    return Header(stamp=rclpy.time.Time(nanoseconds=ns).to_msg())


class Motor:
    """What the bridge hears of one motor: the newest message of each topic (by stamp)."""

    def __init__(self):
        self.joint_states = self.motor_state = self.driver_status = None

    def sample(self):
        js, ms, ds = self.joint_states, self.motor_state, self.driver_status
        drive = () if ds is None else (ds.state_name, max(ds.amplitude_a, ds.amplitude_b), tuple(ds.active_faults))
        return DriveSample(js.position[0], js.effort[0] if len(js.effort) else 0.0, ms.position, ms.speed,
                           ms.load_torque, *drive)


class JointBridgeNode(Node):
    """The joint bridge (node name ``twm_joint``)."""

    def __init__(self, **kwargs):
        super().__init__("twm_joint", **kwargs)
        path = self.declare_parameter("robot", "", ParameterDescriptor(
            description="robot file (schema twm-robot/1)", read_only=True)).value
        self.lockstep = self.declare_parameter("lockstep", False, ParameterDescriptor(
            description="answer each tick only after a command stamped at it", read_only=True)).value
        self.robot = robot_file.load(path)
        self.bridge = Bridge(self.robot)
        self.names = [j.name for j in self.robot.joints]
        spec = self.robot.bridge
        self.motors = {j.motor: Motor() for j in self.robot.joints}
        self.commands, self.loads = {}, {}
        for m, motor in self.motors.items():
            for topic, cls in (("joint_states", JointState), ("motor_state", MotorState),
                               ("driver_status", DriverStatus)):
                self.create_subscription(cls, f"{m}/{topic}", lambda msg, mo=motor, k=topic: self._on_motor(mo, k, msg),
                                         100)
            self.commands[m] = self.create_publisher(DriverCommand, f"{m}/driver_command", 100)
            if self.robot.arm is not None:
                self.loads[m] = self.create_publisher(ShaftLoad, f"{m}/shaft_load", 100)
        self.create_subscription(JointState, spec.joint_commands_topic, self._on_command, 100)
        self.pub_states = self.create_publisher(JointState, spec.joint_states_topic, 10)
        self.pub_truth = self.create_publisher(JointState, "joints/ground_truth", 10)
        self.pub_setpoint = self.create_publisher(JointState, "joints/setpoint", 10)
        self.pub_status = self.create_publisher(DiagnosticArray, "joints/status", 10)
        self.pub_diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_service(SetBool, "joints/enable", self._on_enable)
        self.sensed_ns = -1  # the newest tick sensed
        self.pending = None  # the tick sensed and not yet answered, and its states message
        self.command_ns = -1  # the newest command's stamp
        self.waiting_since = self.repeated_at = 0.0
        self.status_wait = None  # (tick, since [s, wall]): waiting for the drivers' statuses
        self.last_answer, self.answered_at = None, 0.0  # the last answer: (tick, [(publisher, message)]), when sent
        self.create_timer(0.05, self._on_timer, clock=Clock(clock_type=ClockType.STEADY_TIME))  # wall, even on sim time
        how = "in lockstep (each tick waits for a command stamped at it)" if self.lockstep else "in real time"
        self.get_logger().info(f"{self.robot.name}: joints {', '.join(self.names)} on motors "
                               f"{', '.join(self.motors)}, {how}; commands on {spec.joint_commands_topic}, states "
                               f"on {spec.joint_states_topic}")

    # ---- inputs -----------------------------------------------------------------------------------------
    def _on_motor(self, motor, topic, msg):
        old = getattr(motor, topic)
        stamp = _ns(msg.header.stamp)
        if old is None or stamp >= _ns(old.header.stamp):
            setattr(motor, topic, msg)
        if self.last_answer is not None and stamp == self.last_answer[0] and self.pending is None:
            self._repeat_answer()
        self._sense()

    def _repeat_answer(self):
        """The plant sent the tick last answered again (it waits for an answer it did not get, e.g. sent before
        discovery matched): the same answer again, at most every 0.2 s."""
        now = time.monotonic()
        if now - self.answered_at >= 0.2:
            self.answered_at = now
            for pub, msg in self.last_answer[1]:
                pub.publish(msg)

    def _on_command(self, msg):
        stamp = _ns(msg.header.stamp) or self.get_clock().now().nanoseconds
        if self.lockstep and stamp <= self.command_ns:
            return  # a repeat of a tick's answer
        self.command_ns = max(self.command_ns, stamp)
        reason = self.bridge.command(stamp * 1e-9, list(msg.name), list(msg.position), list(msg.velocity))
        if reason is not None:
            self.get_logger().warn(f"command refused: {reason}", throttle_duration_sec=1.0)
        self._answer()

    def _on_enable(self, request, response):
        self.bridge.set_enabled(request.data)
        response.success, response.message = True, "drives on" if request.data else "drives off"
        return response

    # ---- ticks ------------------------------------------------------------------------------------------
    def _complete(self):
        """The stamp of the next tick every motor has reported, or None. In lockstep the drivers' statuses of
        the tick before are awaited too (for at most ``STATUS_WAIT``: the commands do not depend on them, the
        joints' statuses do)."""
        stamps = set()
        for motor in self.motors.values():
            if motor.joint_states is None or motor.motor_state is None:
                return None
            stamps |= {_ns(motor.joint_states.header.stamp), _ns(motor.motor_state.header.stamp)}
        t = stamps.pop() if len(stamps) == 1 else None
        if t is None or t <= self.sensed_ns:
            return None
        stale = [m for m in self.motors.values() if m.driver_status is None
                 or _ns(m.driver_status.header.stamp) < self.sensed_ns]
        if self.lockstep and self.sensed_ns >= 0 and stale:
            if self.status_wait is None or self.status_wait[0] != t:
                self.status_wait = (t, time.monotonic())
            if time.monotonic() - self.status_wait[1] < STATUS_WAIT:
                return None
            self.get_logger().warn("a driver status of the last tick did not come: the joints' statuses use an "
                                   "older one", throttle_duration_sec=5.0)
        return t

    def _sense(self):
        if self.pending is not None:
            return
        t = self._complete()
        if t is None:
            return
        sensed = self.bridge.sense(t * 1e-9, [self.motors[j.motor].sample() for j in self.robot.joints])
        self.sensed_ns = t
        header = _stamp(t)
        states = _joint_state(header, self.names, sensed.states)
        self.pub_states.publish(states)
        self.pub_truth.publish(_joint_state(header, self.names, sensed.truth))
        self.pending = (t, states)
        self.waiting_since = self.repeated_at = time.monotonic()
        self._answer()

    def _answer(self, late=False):
        if self.pending is None:
            return
        t, _ = self.pending
        if self.lockstep and self.command_ns < t and not late:
            return
        self.pending = None
        out = self.bridge.answer()
        header = _stamp(t)
        sent = [(self.commands[motor], DriverCommand(
            header=header, enable=fields["enable"], direction=fields["direction"],
            speed_setpoint=float(fields["speed_setpoint"]), speed_mode=SPEED_MODES[fields["speed_mode"]],
            tracking_mode=DriverCommand.TRACK_AMPLITUDE_HOLD)) for motor, fields in out.commands.items()]
        sent += [(self.loads[motor], ShaftLoad(header=header, torque=float(torque), inertia=float(inertia)))
                 for motor, (torque, inertia) in out.loads.items()]
        for pub, msg in sent:
            pub.publish(msg)
        self.last_answer, self.answered_at = (t, sent), time.monotonic()
        self.pub_setpoint.publish(JointState(header=header, name=self.names,
                                             position=[float(p) for p, _ in out.targets],
                                             velocity=[float(v) for _, v in out.targets]))
        self.pub_status.publish(DiagnosticArray(header=header, status=[
            _status(s.level, j.name, s.message, {"state": s.state, **s.values}, j.motor)
            for j, s in zip(self.robot.joints, out.statuses, strict=True)]))
        if out.diagnostics:
            self.pub_diagnostics.publish(DiagnosticArray(header=header, status=[
                _status(level, name, message, values, self.robot.name) for level, name, message, values
                in out.diagnostics]))
        self._sense()  # the next tick may be complete already (real time)

    def _on_timer(self):
        """Lockstep: the states again for a late controller; the last command after ``sync_timeout``; a tick
        that waited long enough for the drivers' statuses."""
        if self.pending is None:
            self._sense()
            return
        now = time.monotonic()
        timeout = self.robot.bridge.sync_timeout
        if self.command_ns >= 0 and now - self.waiting_since > timeout:
            self.get_logger().warn(f"no command stamped at t = {self.pending[0] * 1e-9:.3f} s within {timeout:g} s: "
                                   "going on with the last one", throttle_duration_sec=5.0)
            self._answer(late=True)
        elif now - self.repeated_at > REPEAT_PERIOD:
            self.repeated_at = now
            self.pub_states.publish(self.pending[1])
            if self.command_ns < 0:
                self.get_logger().info(f"waiting for the first command on {self.robot.bridge.joint_commands_topic}",
                                       throttle_duration_sec=10.0)


def _joint_state(header, names, values):
    return JointState(header=header, name=names, position=[float(p) for p, _, _ in values],
                      velocity=[float(v) for _, v, _ in values], effort=[float(e) for _, _, e in values])


def _status(level, name, message, values, hardware_id):
    return DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=v if isinstance(v, str) else _text(v))
                                    for k, v in values.items()])


def _text(value):
    return f"{value:.6g}" if isinstance(value, float) and math.isfinite(value) else str(value)


def main(argv=None):
    """Console script ``twm_joint``."""
    rclpy.init(args=argv)
    try:
        node = JointBridgeNode()
    except (robot_file.RobotError, ValueError) as exc:
        print(f"twm_joint: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
