"""The twm_driver_emu node: the emulated drive electronics on the ROS graph.

A thin rclpy shell around :class:`twm_driver_emu.runtime.DriverRuntime` (which runs
:class:`twm_driver_emu.driver.Driver`): it converts messages to SI values at its edge and the runtime's
updates back to messages (one DriveCommand and DriverStatus per ElectricalFeedback sample, stamped with that
sample's stamp, and diagnostics), declares and checks the parameters, and keeps the two watchdogs' clocks.
Run it in namespace /twm (relative names):

    twm_driver --ros-args -r __ns:=/twm -p preset:=usr60

Interfaces (see the package README for the whole list of parameters):

* sub ``driver_command`` (twm_msgs/DriverCommand), ``electrical_feedback`` (twm_msgs/ElectricalFeedback),
  ``joint_states`` (sensor_msgs/JointState; the encoder input when ``encoder`` is true: position only),
  ``temperature`` (sensor_msgs/Temperature; the motor's temperature sensor for derating);
* pub ``drive_command`` (twm_msgs/DriveCommand), ``driver_status`` (twm_msgs/DriverStatus),
  ``/diagnostics`` (diagnostic_msgs/DiagnosticArray);
* srv ``inject_fault`` (twm_msgs/InjectFault).
"""


import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import JointState, Temperature

from twm_driver_emu import interface, outputs
from twm_driver_emu.driver import Command, Feedback
from twm_driver_emu.driver.settings import SETTINGS
from twm_driver_emu.runtime import from_parameters, node_parameters
from twm_driver_emu.runtime import stamp_seconds as runtime_stamp_seconds
from twm_interface import cdr, publisher_id, sequence_number
from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback
from twm_msgs.srv import InjectFault


def stamp_seconds(stamp):
    return runtime_stamp_seconds(stamp.sec, stamp.nanosec)


class DriverNode(Node):
    """Emulated Shinsei-style driver (node name ``twm_driver``)."""

    def __init__(self, node_name="twm_driver", **kwargs):
        super().__init__(node_name, **kwargs)
        for f in interface.NODE_PARAMETERS:
            self.declare_parameter(f.name, f.default, ParameterDescriptor(
                description=f"{f.text} ({f.allowed()})", read_only=f.name in interface.READ_ONLY))
        preset = self.get_parameter("preset").value
        p = {f.name: self.get_parameter(f.name).value for f in interface.NODE_PARAMETERS}
        _, base = node_parameters(p)
        self._config_keys = list(base.flat())
        for key, default in base.flat().items():
            f = SETTINGS[key]
            self.declare_parameter(key, default, ParameterDescriptor(description=f"{f.text} ({f.allowed()})"))
        self.sim_time = bool(self.get_parameter("use_sim_time").value)
        self.runtime, self.config = from_parameters(
            {**p, **{k: self.get_parameter(k).value for k in self._config_keys}}, sim_time=self.sim_time)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self.last_feedback_time = None  # node-clock time of the last control update [s]
        self.pending_since = None  # steady-clock time the waiting update started waiting
        # header stamps of the feedback samples still to be answered, by their float stamp: the answers carry
        # the very stamp (a float of wall-clock seconds resolves only ~0.2 us)
        self._feedback_stamps = {}
        self._warned = set()

        self.pub_drive = self.create_publisher(DriveCommand, "drive_command", 10)
        self.pub_status = self.create_publisher(DriverStatus, "driver_status", 10)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(DriverCommand, "driver_command", self._on_command, 10)
        self.create_subscription(ElectricalFeedback, "electrical_feedback", self._on_feedback, 10)
        self.sub_joint = self.create_subscription(JointState, "joint_states", self._on_joint_states, 10)
        self.sub_temperature = self.create_subscription(Temperature, "temperature", self._on_temperature, 10)
        self.create_service(InjectFault, "inject_fault", self._on_inject_fault)
        self.create_timer(0.05, self._feedback_watchdog)
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(0.05, self._sync_watchdog, clock=self.steady)
        self.get_logger().info(
            f"driver for preset {preset!r} rotor {self.config.rotor!r}: start {self.config.frequency.start_hz:.0f} Hz, "
            f"{self.config.output.voltage_peak:.0f} V peak, encoder {'on' if p['encoder'] else 'off'}, "
            f"lockstep {'on' if self.runtime.gate.sync else 'off'}")

    # -- parameters -----------------------------------------------------------------------------------------

    def _check_parameters(self, params):
        reason = self.runtime.check_parameters({pr.name: pr.value for pr in params})
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _apply_parameters(self, params):
        overrides = {pr.name: pr.value for pr in params if pr.name in self._config_keys}
        if overrides:
            self.config = self.config.with_overrides(overrides)
            self.runtime.set_config(self.config)
        self.runtime.set_parameters({pr.name: pr.value for pr in params}, sim_time=self.sim_time)

    # -- inputs ---------------------------------------------------------------------------------------------

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg, info):
        self.runtime.inputs.sequence("driver_command", publisher_id(info), sequence_number(info))
        now = self._now()
        t = stamp_seconds(msg.header.stamp) or now  # unstamped: its arrival time
        self._run(self.runtime.command, Command(
            t=t, enable=msg.enable, direction=msg.direction, speed_setpoint=msg.speed_setpoint,
            tracking_mode=msg.tracking_mode, speed_mode=msg.speed_mode, fixed_frequency=msg.fixed_frequency), now)

    def _on_joint_states(self, msg, info):
        self.runtime.inputs.sequence("joint_states", publisher_id(info), sequence_number(info))
        if not self.runtime.driver.encoder_enabled:
            return
        name = self.get_parameter("joint_name").value
        names = list(msg.name)
        if name:
            if name not in names:
                self._warn_once("joint", f"joint_states has no joint {name!r} (has {names}): encoder ignored")
                return
            i = names.index(name)
        else:
            i = 0
        if len(msg.position) <= i:
            return
        self._run(self.runtime.encoder, stamp_seconds(msg.header.stamp) or self._now(), float(msg.position[i]))

    def _on_temperature(self, msg, info):
        self.runtime.inputs.sequence("temperature", publisher_id(info), sequence_number(info))
        self._run(self.runtime.temperature, stamp_seconds(msg.header.stamp) or self._now(), msg.temperature)

    def _on_feedback(self, msg, info):
        self.runtime.inputs.sequence("electrical_feedback", publisher_id(info), sequence_number(info))
        t = stamp_seconds(msg.header.stamp)
        self._feedback_stamps[t] = msg.header.stamp
        fb = Feedback(t=t, sensor_available=bool(msg.sensor_available), sensor_amplitude=float(msg.sensor_amplitude),
                      sensor_phase=float(msg.sensor_phase), current_amplitude_a=float(msg.current_amplitude_a),
                      current_phase_a=float(msg.current_phase_a), current_amplitude_b=float(msg.current_amplitude_b),
                      current_phase_b=float(msg.current_phase_b), input_power=float(msg.input_power))
        expect = []
        if self.runtime.gate.last_t is None:  # the first step: which inputs will also deliver its sample
            expect = [name for name, sub in (("temperature", self.sub_temperature), ("encoder", self.sub_joint))
                      if self.count_publishers(sub.topic_name) > 0]
        self._run(self.runtime.feedback, fb, expect)

    def _on_inject_fault(self, request, response):
        ok, message = self.runtime.inject(request.fault, request.active, request.magnitude)
        response.success, response.message = ok, message
        if ok:
            self.get_logger().info(f"inject_fault: {message}")
        else:
            self.get_logger().warning(f"inject_fault refused: {message}")
        return response

    # -- outputs --------------------------------------------------------------------------------------------

    def _run(self, call, *args):
        """Give the runtime an input, publish the updates it made due, keep the watchdogs' clocks."""
        lost = self.runtime.lost
        updates = call(*args)
        for update in updates:
            self._publish(update, self._feedback_stamp(update.t))
        if any(not update.repeat for update in updates):
            self.last_feedback_time = self._now()
        if lost and not self.runtime.lost:
            self.get_logger().info("electrical feedback is back")
        if self.runtime.gate.pending is None:
            self.pending_since = None
        elif self.pending_since is None:
            self.pending_since = self.steady.now()
        self._publish_refusals()

    def _publish_refusals(self):
        """Each input refused since the last call, at once on /diagnostics (field, value, allowed range)."""
        statuses = self.runtime.refusal_diagnostics(f"{self.config.preset}-driver-emu", self.get_name())
        if statuses:
            self._warn_once("refused", f"refused input, keeping the last good one: {statuses[0]['message']} "
                            "(every refusal is on /diagnostics)")
            arr = DiagnosticArray(status=[DiagnosticStatus(
                level=d["level"], name=d["name"], message=d["message"], hardware_id=d["hardware_id"],
                values=[KeyValue(key=k, value=v) for k, v in d["values"]]) for d in statuses])
            arr.header.stamp = self.get_clock().now().to_msg()
            self.pub_diag.publish(cdr.message_bytes(arr))

    def _feedback_stamp(self, t):
        """The header stamp of the feedback sample stamped ``t`` [s]; forgets the older ones."""
        for old in [k for k in self._feedback_stamps if k < t]:
            del self._feedback_stamps[old]
        return self._feedback_stamps[t]

    def _publish(self, update, stamp):
        cmd = DriveCommand(**outputs.drive_command(update.applied))
        cmd.header.stamp = stamp
        self.pub_drive.publish(cmd)
        st = DriverStatus(**outputs.driver_status(update.status))
        st.header.stamp = stamp
        # strings and diagnostics serialised with zero padding (rclpy leaves it uninitialised): the same
        # status gives the same bytes every run
        self.pub_status.publish(cdr.message_bytes(st))
        if update.diagnostics:
            d = outputs.diagnostic_status(update.status, self.get_name(), self.config.preset)
            ds = DiagnosticStatus(level=d["level"], name=d["name"], message=d["message"], hardware_id=d["hardware_id"],
                                  values=[KeyValue(key=k, value=v) for k, v in d["values"]])
            arr = DiagnosticArray(status=[ds])
            arr.header.stamp = stamp
            self.pub_diag.publish(cdr.message_bytes(arr))

    # -- watchdogs --------------------------------------------------------------------------------------------

    def _feedback_watchdog(self):
        timeout = self.get_parameter("feedback_timeout").value
        if timeout <= 0.0 or self.last_feedback_time is None or self.runtime.lost:
            return
        now = self.get_clock().now()
        silence = now.nanoseconds * 1e-9 - self.last_feedback_time
        if silence > timeout:
            reason = f"no electrical feedback for {silence:.2f} s"
            self.get_logger().warning(f"{reason}: output off")
            self._publish(self.runtime.feedback_lost(now.nanoseconds * 1e-9, reason), now.to_msg())

    def _sync_watchdog(self):
        gate = self.runtime.gate
        if self.pending_since is None or gate.pending is None:
            return
        waited = (self.steady.now() - self.pending_since).nanoseconds * 1e-9
        if waited > self.get_parameter("command_sync_timeout").value:
            self.get_logger().warning(f"waited {waited:.1f} s for {gate.waiting_for()} at t={gate.pending[0]:.3f}: "
                                      "running the update without them (command_sync_timeout); not waiting for "
                                      "commands again until one arrives")
            self._run(self.runtime.expire)

    def _warn_once(self, key, text):
        if key not in self._warned:
            self._warned.add(key)
            self.get_logger().warning(text)


def main(args=None):
    rclpy.init(args=args)
    node = None
    try:
        node = DriverNode()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
        # SIGINT/SIGTERM shut the context down while a callback was publishing: a clean stop
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()

