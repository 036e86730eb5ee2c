"""The twm_driver_emu node: the emulated drive electronics on the ROS graph.

A thin rclpy shell around :class:`twm_driver_emu.driver.Driver`: it converts messages to SI values at its
edge, runs one control update per ElectricalFeedback sample (stamping the DriveCommand with that sample's
stamp), and publishes DriverStatus and diagnostics. Run it in namespace /twm (relative names):

    twm_driver --ros-args -r __ns:=/twm -p preset:=usr60

Interfaces (see the package README for the whole list of parameters):

* sub ``driver_command`` (twm_msgs/DriverCommand), ``electrical_feedback`` (twm_msgs/ElectricalFeedback),
  ``joint_states`` (sensor_msgs/JointState; the encoder input when ``encoder`` is true: position only),
  ``temperature`` (sensor_msgs/Temperature; the motor's temperature sensor for derating);
* pub ``drive_command`` (twm_msgs/DriveCommand), ``driver_status`` (twm_msgs/DriverStatus),
  ``/diagnostics`` (diagnostic_msgs/DiagnosticArray);
* srv ``inject_fault`` (twm_msgs/InjectFault).
"""

import math

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import JointState, Temperature

from twm_driver_emu.driver import Command, Driver, Feedback, load_config
from twm_driver_emu.lockstep import LockstepGate
from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback
from twm_msgs.srv import InjectFault

NODE_PARAMETERS = {
    # name: (default, description, read_only)
    "preset": ("usr60", "motor preset: selects twm_driver_emu/config/<preset>.yaml", True),
    "rotor": ("", "rotor of the preset (lowest stable frequency, calibration); empty: the file's default", True),
    "encoder": (False, "use the encoder input (joint_states position): speed loops, encoder stall detection", False),
    "joint_name": ("", "joint of joint_states that is the encoder shaft; empty: the first joint", False),
    "command_timeout": (0.5, "output off (TIMEOUT) without a DriverCommand for this long [s]; 0: no watchdog", False),
    "command_sync": (True, "with use_sim_time: wait for a DriverCommand stamped >= t before each update", False),
    "command_sync_timeout": (5.0, "stop waiting for the upstream after this long [s, wall clock]", False),
    "feedback_timeout": (0.5, "output off and FAULT without ElectricalFeedback for this long [s]", False),
    "noise_seed": (0, "seed of the injected sensor noise", True),
    "diagnostics_period": (1.0, "period of /diagnostics between events [s of feedback time]", False),
}


def stamp_seconds(stamp):
    return stamp.sec + 1e-9 * stamp.nanosec


def _value_text(v):
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


class DriverNode(Node):
    """Emulated Shinsei-style driver (node name ``twm_driver``)."""

    def __init__(self, node_name="twm_driver", **kwargs):
        super().__init__(node_name, **kwargs)
        for name, (default, text, read_only) in NODE_PARAMETERS.items():
            self.declare_parameter(name, default, ParameterDescriptor(description=text, read_only=read_only))
        preset = self.get_parameter("preset").value
        rotor = self.get_parameter("rotor").value
        base = load_config(preset, rotor)
        self._config_keys = list(base.flat())
        for key, default in base.flat().items():
            self.declare_parameter(key, default, ParameterDescriptor(description=f"driver setting {key}"))
        overrides = {k: self.get_parameter(k).value for k in self._config_keys}
        self.config = base.with_overrides(overrides)
        p = {name: self.get_parameter(name).value for name in NODE_PARAMETERS}
        self.driver = Driver(self.config, encoder=p["encoder"], command_timeout=p["command_timeout"],
                             seed=p["noise_seed"])
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self.sim_time = bool(self.get_parameter("use_sim_time").value)
        self.gate = LockstepGate(self.sim_time and p["command_sync"], aux_names=("encoder", "temperature"))
        self.encoder_buffer = []  # (t, position) not yet given to the driver
        self.temperature_buffer = []  # (t, degC)
        self.last_feedback_time = None  # node-clock time of the last processed feedback
        self.feedback_lost = False
        self.pending_since = None  # steady-clock time the pending sample started waiting
        self.last_diag = None  # (state, flags, level, message-less key) and feedback time of the last diagnostics
        self.last_output = None  # (feedback stamp [s], DriveCommand, DriverStatus) of the last control update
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
            f"lockstep {'on' if self.gate.sync else 'off'}")

    # -- parameters -----------------------------------------------------------------------------------------

    def _check_parameters(self, params):
        overrides = {pr.name: pr.value for pr in params if pr.name in self._config_keys}
        try:
            if overrides:
                self.config.with_overrides(overrides)
        except (KeyError, TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        for pr in params:
            if pr.name in ("command_timeout", "command_sync_timeout", "feedback_timeout", "diagnostics_period"):
                if not (isinstance(pr.value, float) and math.isfinite(pr.value) and pr.value >= 0.0):
                    return SetParametersResult(successful=False, reason=f"{pr.name} must be a float >= 0")
        return SetParametersResult(successful=True)

    def _apply_parameters(self, params):
        overrides = {pr.name: pr.value for pr in params if pr.name in self._config_keys}
        if overrides:
            self.config = self.config.with_overrides(overrides)
            self.driver.apply_config(self.config)
        for pr in params:
            if pr.name == "encoder":
                self.driver.encoder_enabled = bool(pr.value)
            elif pr.name == "command_timeout":
                self.driver.command_timeout = float(pr.value)
            elif pr.name == "command_sync":
                self.gate.sync = self.sim_time and bool(pr.value)

    # -- inputs ---------------------------------------------------------------------------------------------

    def _now(self):
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_command(self, msg):
        t = stamp_seconds(msg.header.stamp)
        if t == 0.0:
            t = self._now()  # unstamped: its arrival time
        self.driver.command(Command(t=t, enable=bool(msg.enable), direction=int(msg.direction),
                                    speed_setpoint=float(msg.speed_setpoint), tracking_mode=int(msg.tracking_mode),
                                    speed_mode=int(msg.speed_mode), fixed_frequency=float(msg.fixed_frequency)))
        self._process(self.gate.offer_command(t))

    def _on_joint_states(self, msg):
        if not self.driver.encoder_enabled:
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
        t = stamp_seconds(msg.header.stamp) or self._now()
        self.encoder_buffer.append((t, float(msg.position[i])))
        self._process(self.gate.offer_aux("encoder", t))

    def _on_temperature(self, msg):
        t = stamp_seconds(msg.header.stamp) or self._now()
        self.temperature_buffer.append((t, float(msg.temperature)))
        self._process(self.gate.offer_aux("temperature", t))

    def _on_feedback(self, msg):
        t = stamp_seconds(msg.header.stamp)
        if self.last_output is not None and t <= self.last_output[0]:
            # a model that re-publishes its outputs while waiting (a late peer may have missed them): answer the
            # step already computed again, never run it twice
            if t == self.last_output[0]:
                self.pub_drive.publish(self.last_output[1])
                self.pub_status.publish(self.last_output[2])
            return
        if self.gate.last_t is None:  # the first step: which inputs will also deliver its sample
            self.gate.expect([name for name, sub, used in (("temperature", self.sub_temperature, True),
                                                           ("encoder", self.sub_joint, self.driver.encoder_enabled))
                              if used and self.count_publishers(sub.topic_name) > 0])
        ready = self.gate.offer_feedback(t, msg)
        if self.gate.pending is not None and self.pending_since is None:
            self.pending_since = self.steady.now()
        self._process(ready)

    def _on_inject_fault(self, request, response):
        ok, message = self.driver.inject(request.fault, bool(request.active), float(request.magnitude))
        response.success, response.message = ok, message
        if ok:
            self.get_logger().info(f"inject_fault: {message}")
        else:
            self.get_logger().warning(f"inject_fault refused: {message}")
        return response

    # -- control update --------------------------------------------------------------------------------------

    def _process(self, messages):
        for msg in messages:
            self._update(msg)
        if self.gate.pending is None:
            self.pending_since = None

    def _update(self, msg):
        t = stamp_seconds(msg.header.stamp)
        keep = []
        for ts, pos in self.encoder_buffer:
            if ts <= t:
                self.driver.encoder_sample(ts, pos)
            else:
                keep.append((ts, pos))
        self.encoder_buffer = keep
        older = [s for s in self.temperature_buffer if s[0] <= t]
        if older:
            self.driver.temperature_sample(*older[-1])
        self.temperature_buffer = [s for s in self.temperature_buffer if s[0] > t]
        fb = Feedback(t=t, sensor_available=bool(msg.sensor_available), sensor_amplitude=float(msg.sensor_amplitude),
                      sensor_phase=float(msg.sensor_phase), current_amplitude_a=float(msg.current_amplitude_a),
                      current_phase_a=float(msg.current_phase_a), current_amplitude_b=float(msg.current_amplitude_b),
                      current_phase_b=float(msg.current_phase_b), input_power=float(msg.input_power))
        out, status = self.driver.update(fb)
        self.last_feedback_time = self._now()
        if self.feedback_lost:
            self.get_logger().info("electrical feedback is back")
            self.feedback_lost = False
        cmd, st = self._publish(msg.header.stamp, out, status)
        self.last_output = (t, cmd, st)

    def _publish(self, stamp, out, status):
        cmd = DriveCommand()
        cmd.header.stamp = stamp
        cmd.enable = bool(out.enable)
        cmd.amplitude_a, cmd.amplitude_b = float(out.amplitude_a), float(out.amplitude_b)
        cmd.frequency, cmd.phase_b = float(out.frequency), float(out.phase_b)
        self.pub_drive.publish(cmd)
        st = DriverStatus()
        st.header.stamp = stamp
        for name in ("state", "tracking_mode", "speed_mode"):
            setattr(st, name, int(getattr(status, name)))
        st.state_name = status.state_name
        for name in ("frequency", "amplitude_a", "amplitude_b", "phase_b", "speed_setpoint", "speed_measured",
                     "sensor_amplitude_target", "sensor_amplitude", "sensor_phase", "resonance_estimate",
                     "frequency_floor", "supply_voltage", "supply_current", "motor_temperature"):
            setattr(st, name, float(getattr(status, name)))
        st.fault_flags = int(status.fault_flags)
        st.active_faults = list(status.active_faults)
        self.pub_status.publish(st)
        self._maybe_diagnostics(stamp, status)
        return cmd, st

    def _maybe_diagnostics(self, stamp, status):
        key = (status.state, status.fault_flags, status.level, tuple(n.split(":")[0] for n in status.notes))
        period = self.get_parameter("diagnostics_period").value
        due = (self.last_diag is None or key != self.last_diag[0]
               or (period > 0.0 and status.t - self.last_diag[1] >= period - 1e-9))
        if not due:
            return
        self.last_diag = (key, status.t)
        ds = DiagnosticStatus()
        ds.level = bytes([status.level])
        ds.name = f"{self.get_name()}: driver"
        ds.message = status.message
        ds.hardware_id = f"{self.config.preset}-driver-emu"
        values = {
            "state": status.state_name, "frequency": status.frequency, "amplitude_a": status.amplitude_a,
            "amplitude_b": status.amplitude_b, "phase_b": status.phase_b, "frequency_floor": status.frequency_floor,
            "resonance_estimate": status.resonance_estimate, "sensor_amplitude": status.sensor_amplitude,
            "sensor_amplitude_target": status.sensor_amplitude_target, "supply_voltage": status.supply_voltage,
            "supply_current": status.supply_current, "motor_temperature": status.motor_temperature,
            "active_faults": ",".join(status.active_faults), **status.values,
        }
        ds.values = [KeyValue(key=k, value=_value_text(v)) for k, v in values.items()]
        arr = DiagnosticArray()
        arr.header.stamp = stamp
        arr.status = [ds]
        self.pub_diag.publish(arr)

    # -- timeouts ---------------------------------------------------------------------------------------------

    def _feedback_watchdog(self):
        timeout = self.get_parameter("feedback_timeout").value
        if timeout <= 0.0 or self.last_feedback_time is None or self.feedback_lost:
            return
        now = self._now()
        if now - self.last_feedback_time > timeout:
            self.feedback_lost = True
            reason = f"no electrical feedback for {now - self.last_feedback_time:.2f} s"
            self.get_logger().warning(f"{reason}: output off")
            out, status = self.driver.off(now, reason)
            self._publish(self.get_clock().now().to_msg(), out, status)

    def _sync_watchdog(self):
        if self.pending_since is None or self.gate.pending is None:
            return
        waited = (self.steady.now() - self.pending_since).nanoseconds * 1e-9
        if waited > self.get_parameter("command_sync_timeout").value:
            missing = self.gate.waiting_for()
            self.get_logger().warning(f"waited {waited:.1f} s for {missing} at t={self.gate.pending[0]:.3f}: running "
                                      "the update without them (command_sync_timeout); not waiting for commands "
                                      "again until one arrives")
            payload = self.gate.expire(timed_out=True)
            self.pending_since = None
            if payload is not None:
                self._update(payload)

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

