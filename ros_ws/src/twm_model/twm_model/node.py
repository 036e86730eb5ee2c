"""The ``twm_model`` rclpy node: the motor in time on the ROS graph (docs/DESIGN.md, "Model node").

A thin layer over :class:`twm_model.physics.realtime.transient.MotorSimulator`: it validates and applies
``DriveCommand``s, integrates the physics, and publishes ``MotorState`` (ground truth), ``ElectricalFeedback``
(what a driver can measure), ``JointState``, ``Temperature`` and diagnostics. Messages are converted to SI
values here and nowhere else.
"""

import math
import sys
import threading
import time

import numpy as np
import rclpy
import rclpy.executors
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.callback_groups import CallbackGroup
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions, install_signal_handlers
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, Temperature
from std_msgs.msg import Float64

from twm_msgs.msg import DriveCommand, ElectricalFeedback, MotorState
from twm_msgs.srv import Reset, SetLoad

from .physics.drive import Drive
from .physics.realtime import opmap, transient
from .physics.realtime.thermal import load_parameters
from .physics.structure.presets import PresetError, load_preset

KELVIN = 273.15
#: Largest drive amplitude accepted [V peak] (the Shinsei driver's ~150 V_p with margin; Table 5.1 ends at 200).
MAX_AMPLITUDE = 400.0


class TakenByTheNode(CallbackGroup):
    """Callback group of the entities the node takes itself, in its time loop: never run by an executor.

    An rclpy executor rebuilds its wait set in Python on every wake-up, and wakes twice per message (~1 ms
    of CPU per DriveCommand here, docs/DESIGN.md); a command only takes effect at the next publish period
    anyway, so in real time the node takes it there.
    """

    def can_execute(self, entity):
        return False

    def beginning_execution(self, entity):
        return False

    def ending_execution(self, entity):
        pass


def _stamp_to_ns(stamp):
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def validate_command(msg, band):
    """The Drive a DriveCommand asks for, or None for output off; raises ValueError naming the bad field."""
    fields = {"amplitude_a": msg.amplitude_a, "amplitude_b": msg.amplitude_b, "frequency": msg.frequency,
              "phase_b": msg.phase_b}
    for name, value in fields.items():
        if not math.isfinite(value):
            raise ValueError(f"{name} is {value}")
    if not msg.enable:
        return None
    for name in ("amplitude_a", "amplitude_b"):
        if not 0.0 <= fields[name] <= MAX_AMPLITUDE:
            raise ValueError(f"{name} = {fields[name]:.6g} V outside [0, {MAX_AMPLITUDE:.0f}] V")
    if not band[0] <= msg.frequency <= band[1]:
        raise ValueError(f"frequency = {msg.frequency:.6g} Hz outside the preset's band "
                         f"[{band[0]:.0f}, {band[1]:.0f}] Hz")
    return Drive(msg.amplitude_a, msg.amplitude_b, msg.frequency, math.remainder(msg.phase_b, 2.0 * math.pi))


class MotorModelNode(Node):
    """The model node; see the module docstring and DESIGN.md for topics, parameters and stepping."""

    def __init__(self, **kwargs):
        super().__init__("twm_model", **kwargs)
        d = ParameterDescriptor
        self.declare_parameter("preset", "usr60", d(description="motor preset name or YAML path"))
        self.declare_parameter("rotor", "", d(description="rotor key of the preset's array ('' = default)"))
        self.declare_parameter("ideal_wave", False, d(description="degenerate, aligned modes (no Δf, Δθ)"))
        self.declare_parameter("ambient_temperature", 22.0, d(description="ambient [degC]"))
        self.declare_parameter("cooling", "natural", d(description="'natural' or 'forced_air'"))
        self.declare_parameter("cooling_air_temperature", 15.0, d(description="forced-air inlet [degC]"))
        for name, default, text in (("load_constant_torque", 0.0, "[N m]"), ("load_viscous", 0.0, "[N m s/rad]"),
                                    ("load_stiffness", 0.0, "[N m/rad]"), ("load_spring_zero", 0.0, "[rad]"),
                                    ("load_inertia", 0.0, "[kg m^2]")):
            self.declare_parameter(name, default, d(description=f"shaft load {text}"))
        self.declare_parameter("load_use_topic", False, d(description="add the load_torque topic's torque"))
        self.declare_parameter("physics_rate", 1000.0, d(description="physics steps per second [Hz]"))
        self.declare_parameter("publish_rate", 100.0, d(description="output rate [Hz]"))
        self.declare_parameter("joint_name", "twm_shaft", d(description="JointState joint name"))
        self.declare_parameter("command_timeout", 0.5, d(description="drive off after this long without a "
                                                                     "command [s]; 0 disables"))
        self.declare_parameter("mode", "realtime", d(description="'realtime' or 'stepping'"))
        self.declare_parameter("step_sync", True, d(description="stepping: wait for a DriveCommand stamped "
                                                                "at the current time"))
        self.declare_parameter("step_sync_timeout", 10.0, d(description="stepping: wall-clock wait [s]"))
        self.declare_parameter("peer_timeout", 30.0, d(description="stepping with step_sync: wall-clock wait at "
                                                                  "t = 0 for the commanding peer [s]"))
        self.declare_parameter("duration", 0.0, d(description="stepping: stop after this long [s]; 0: never"))

        self._warned = {}
        p = self.get_parameter
        self.mode = p("mode").value
        if self.mode not in ("realtime", "stepping"):
            raise ValueError(f"parameter mode must be 'realtime' or 'stepping', got {self.mode!r}")
        preset_name, rotor = p("preset").value, p("rotor").value or None
        self.preset = load_preset(preset_name, rotor)
        self.band = tuple(self.preset.drive_band)
        self.get_logger().info(f"loading the operating-point map of {self.preset.name} rotor {self.preset.rotor.key}"
                               " (built from the full model on first use, cached afterwards)")
        started = time.monotonic()
        self.map = opmap.load_or_build(preset_name, self.preset.rotor.key, ideal=p("ideal_wave").value,
                                       progress=self._map_progress)
        self.get_logger().info(f"map ready in {time.monotonic() - started:.1f} s")
        physics_rate = p("physics_rate").value
        publish_rate = p("publish_rate").value
        if not (physics_rate > 0 and publish_rate > 0 and physics_rate >= publish_rate):
            raise ValueError("need physics_rate >= publish_rate > 0")
        self.steps_per_period = max(1, int(round(physics_rate / publish_rate)))
        self.period = self.steps_per_period / physics_rate
        ambient = p("ambient_temperature").value + KELVIN
        self.sim = transient.MotorSimulator(self.map, load_parameters(self.preset), dt=1.0 / physics_rate,
                                            ambient=ambient, forced_air=p("cooling").value == "forced_air",
                                            air_temperature=p("cooling_air_temperature").value + KELVIN)
        self._apply_load_parameters()
        self.joint_name = p("joint_name").value
        self.command_timeout = p("command_timeout").value

        # no publisher-side QoS event handlers: each is one more entity the executor walks on every wake-up
        # (twice per lockstep command in stepping); a subscriber asking for incompatible QoS is warned on its
        # own side
        pub = lambda kind, topic: self.create_publisher(  # noqa: E731
            kind, topic, 10, event_callbacks=PublisherEventCallbacks(use_default_callbacks=False))
        self.pub_state = pub(MotorState, "motor_state")
        self.pub_feedback = pub(ElectricalFeedback, "electrical_feedback")
        self.pub_joint = pub(JointState, "joint_states")
        self.pub_temp = pub(Temperature, "temperature")
        self.pub_diag = pub(DiagnosticArray, "/diagnostics")
        # (publisher, its message, reused: rclpy copies it on publish, and what fills it)
        self._outputs = ((self.pub_state, MotorState(), self._fill_state),
                         (self.pub_feedback, ElectricalFeedback(), self._fill_feedback),
                         (self.pub_joint, JointState(), self._fill_joint),
                         (self.pub_temp, Temperature(), self._fill_temperature))
        self._outputs[3][1].header.frame_id = "stator_hub"
        self._lam_r_mean = self.map.lam_r.real.mean(axis=1)  # rotor eigenvalue, mean of the pair, per temperature
        # real time: taken at each period's start by _tick (TakenByTheNode); stepping: by the executor, whose
        # callback wakes the lockstep at once
        self.sub_command = self.create_subscription(
            DriveCommand, "drive_command", self._on_command, 10,
            callback_group=TakenByTheNode() if self.mode == "realtime" else None)
        self.create_subscription(Float64, "load_torque", self._on_load_torque, 10)
        self.create_service(Reset, "reset", self._on_reset)
        self.create_service(SetLoad, "set_load", self._on_set_load)
        self.add_on_set_parameters_callback(self._on_parameters)

        self._lock = threading.RLock()
        self._sync = threading.Condition(self._lock)
        self._pending = []  # (stamp_ns, Drive or None) in stepping mode
        self._last_command_ns = None
        self._latest_stamp_ns = -1
        self.counters = {"commands": 0, "rejected": 0, "timeouts": 0, "sync_timeouts": 0}
        self.last_rejection = ""
        self._timed_out = False
        self._next_diag_ns = 0
        if self.mode == "stepping":
            self.pub_clock = pub(Clock, "/clock")
            self.sim_ns = 0
            self.paced = False
        else:
            self._last_tick_ns = self.get_clock().now().nanoseconds
            # on /clock an executor timer follows it; on the wall clock run_paced() sleeps in its own thread,
            # which spares the executor a wake-up per period (a Python executor's wake-up costs ~0.5 ms)
            self.paced = not self.get_parameter("use_sim_time").value
            if not self.paced:
                self.create_timer(self.period, self._tick)

    # ---- inputs ---------------------------------------------------------------------------------------
    def _warn(self, text, every=1.0):
        """Warn, at most once per ``every`` wall seconds per message kind (its first word pair)."""
        kind = " ".join(text.split()[:2])
        now = time.monotonic()
        if now >= self._warned.get(kind, 0.0):
            self.get_logger().warn(text)
            self._warned[kind] = now + every

    def _map_progress(self, done, total):
        self.get_logger().info(f"building map: slice {done}/{total}")

    def _on_command(self, msg):
        stamp = _stamp_to_ns(msg.header.stamp)
        try:
            drive = validate_command(msg, self.band)
        except ValueError as exc:
            drive = None
            self.counters["rejected"] += 1
            self.last_rejection = str(exc)
            self._warn(f"DriveCommand rejected, keeping the previous drive: {exc}")
            self._publish_diagnostics(force=True)
        else:
            self.counters["commands"] += 1
        with self._sync:
            if self.mode != "stepping":
                if drive is not None:
                    self._apply_drive(drive)
                    self._last_command_ns = self.get_clock().now().nanoseconds
                return
            if drive is not None:
                self._pending.append((stamp, drive))
            # a rejected command still answers the lockstep for its time; pending and stamp change together
            self._latest_stamp_ns = max(self._latest_stamp_ns, stamp)
            self._sync.notify_all()

    def _take_commands(self):
        """Real time: run :meth:`_on_command` on each DriveCommand received since the last period (the
        subscription's history, 10, bounds how many; the last one decides the drive)."""
        sub = self.sub_command
        with sub.handle:
            while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                self._on_command(taken[0])

    def _apply_drive(self, drive):
        self.sim.set_drive(drive)
        self._timed_out = False

    def _on_load_torque(self, msg):
        if not math.isfinite(msg.data):
            self.counters["rejected"] += 1
            self.last_rejection = f"load_torque is {msg.data}"
            self._warn(f"load torque rejected: {msg.data}")
            return
        with self._lock:
            self.sim.load.external = float(msg.data)

    def _apply_load_parameters(self):
        g = lambda n: self.get_parameter(n).value  # noqa: E731
        self.sim.set_load(transient.Load(
            constant=g("load_constant_torque"), viscous=g("load_viscous"), stiffness=g("load_stiffness"),
            spring_zero=g("load_spring_zero"), use_external=g("load_use_topic"), inertia=g("load_inertia"),
            external=self.sim.load.external))

    def _on_parameters(self, params):
        numeric = {"ambient_temperature", "cooling_air_temperature", "load_constant_torque", "load_viscous",
                   "load_stiffness", "load_spring_zero", "load_inertia", "command_timeout"}
        for prm in params:
            if prm.name in numeric and prm.type_ in (Parameter.Type.DOUBLE, Parameter.Type.INTEGER):
                if not math.isfinite(prm.value):
                    return SetParametersResult(successful=False, reason=f"{prm.name} must be finite")
                if prm.name in ("load_viscous", "load_stiffness", "load_inertia", "command_timeout") and prm.value < 0:
                    return SetParametersResult(successful=False, reason=f"{prm.name} must be >= 0")
            if prm.name == "cooling" and prm.value not in ("natural", "forced_air"):
                return SetParametersResult(successful=False, reason="cooling must be 'natural' or 'forced_air'")
            if prm.name in ("preset", "rotor", "ideal_wave", "physics_rate", "publish_rate", "mode"):
                return SetParametersResult(successful=False, reason=f"{prm.name} is fixed at start-up")
        values = {prm.name: prm.value for prm in params}
        with self._lock:
            thermal = self.sim.thermal
            thermal.set_boundary(
                ambient=values["ambient_temperature"] + KELVIN if "ambient_temperature" in values else None,
                forced_air=(values["cooling"] == "forced_air") if "cooling" in values else None,
                air_temperature=values["cooling_air_temperature"] + KELVIN
                if "cooling_air_temperature" in values else None)
            if "command_timeout" in values:
                self.command_timeout = float(values["command_timeout"])
            if any(k.startswith("load_") for k in values):
                current = {n: self.get_parameter(n).value for n in (
                    "load_constant_torque", "load_viscous", "load_stiffness", "load_spring_zero", "load_inertia",
                    "load_use_topic")}
                current.update({k: v for k, v in values.items() if k in current})
                self.sim.set_load(transient.Load(
                    constant=float(current["load_constant_torque"]), viscous=float(current["load_viscous"]),
                    stiffness=float(current["load_stiffness"]), spring_zero=float(current["load_spring_zero"]),
                    use_external=bool(current["load_use_topic"]), inertia=float(current["load_inertia"]),
                    external=self.sim.load.external))
        return SetParametersResult(successful=True)

    def _on_reset(self, request, response):
        with self._lock:
            self.sim.reset(keep_position=request.keep_position)
        response.success, response.message = True, "motor at rest, temperatures at ambient"
        return response

    def _on_set_load(self, request, response):
        try:
            load = transient.Load(constant=request.constant_torque, viscous=request.viscous,
                                  stiffness=request.stiffness, spring_zero=request.spring_zero,
                                  use_external=request.use_topic, inertia=request.inertia,
                                  external=self.sim.load.external)
        except ValueError as exc:
            response.success, response.message = False, str(exc)
            return response
        with self._lock:
            self.sim.set_load(load)
        self.set_parameters([Parameter("load_constant_torque", value=float(request.constant_torque)),
                             Parameter("load_viscous", value=float(request.viscous)),
                             Parameter("load_stiffness", value=float(request.stiffness)),
                             Parameter("load_spring_zero", value=float(request.spring_zero)),
                             Parameter("load_use_topic", value=bool(request.use_topic)),
                             Parameter("load_inertia", value=float(request.inertia))])
        response.success, response.message = True, "load set"
        return response

    # ---- stepping -------------------------------------------------------------------------------------
    def _tick(self):
        """Real-time (or /clock) mode: catch the physics up with the node's clock, then publish."""
        now = self.get_clock().now().nanoseconds
        elapsed = (now - self._last_tick_ns) * 1e-9
        n = int(round(elapsed / self.sim.dt))
        if n <= 0:
            return
        self._last_tick_ns += int(n * self.sim.dt * 1e9)
        self._take_commands()
        with self._lock:
            if (self.command_timeout > 0 and self._last_command_ns is not None and self.sim.drive is not None
                    and (now - self._last_command_ns) * 1e-9 > self.command_timeout):
                self._timeout()
            self.sim.step(min(n, 10 * self.steps_per_period))  # after a stall of the process, do not run away
            self._publish(now)

    def run_paced(self):
        """Real time on the wall clock: sleep to the next period, then :meth:`_tick` (callbacks run in the
        executor's thread, see :func:`main`)."""
        period_ns = int(round(self.period * 1e9))
        deadline = self.get_clock().now().nanoseconds
        while rclpy.ok():
            deadline += period_ns
            now = self.get_clock().now().nanoseconds
            if deadline > now:
                time.sleep((deadline - now) * 1e-9)
            elif now - deadline > period_ns:  # fell behind (a stalled process): no burst of outputs
                deadline = now
            self._tick()

    def _timeout(self):
        self.sim.set_drive(None)
        self._timed_out = True
        self.counters["timeouts"] += 1
        self.get_logger().warn(f"no DriveCommand for {self.command_timeout:.3g} s: drive off")
        self._publish_diagnostics(force=True)

    def run_stepping(self):
        """Stepping mode: own the clock, advance in publish periods, lockstep on DriveCommand stamps.

        An executor spins in another thread (see :func:`main`); this loop only publishes, waits for the
        command stamped at the present time (when ``step_sync``) and integrates.
        """
        p = self.get_parameter
        duration = p("duration").value
        sync = p("step_sync").value
        sync_timeout = p("step_sync_timeout").value
        period_ns = int(round(self.period * 1e9))
        last_applied_ns = None
        if sync:
            self._wait_for_peer(p("peer_timeout").value)
        while rclpy.ok():
            t = self.sim_ns
            with self._lock:
                self._publish(t)
            if duration and t * 1e-9 >= duration - 1e-12:
                self._flush()
                break
            if sync:
                deadline = time.monotonic() + sync_timeout
                with self._sync:
                    while self._latest_stamp_ns < t and rclpy.ok():
                        left = deadline - time.monotonic()
                        if left <= 0:
                            self.counters["sync_timeouts"] += 1
                            self._warn(f"no DriveCommand stamped at t = {t * 1e-9:.3f} s within {sync_timeout:.3g}"
                                       " s: continuing with the last one")
                            break
                        if not self._sync.wait(min(left, 0.5)):  # a late peer may have missed the outputs
                            self._publish(t)
            with self._lock:
                due = [c for c in self._pending if c[0] <= t]
                self._pending = [c for c in self._pending if c[0] > t]
                if due:
                    stamp, drive = max(due, key=lambda c: c[0])
                    self._apply_drive(drive)
                    last_applied_ns = stamp
                if (self.command_timeout > 0 and last_applied_ns is not None and self.sim.drive is not None
                        and (t - last_applied_ns) * 1e-9 > self.command_timeout):
                    self._timeout()
                self.sim.step(self.steps_per_period)
            self.sim_ns = t + period_ns

    def _flush(self, timeout=5.0):
        """Before a stepping run ends: wait up to ``timeout`` [s] per topic until the subscribers have
        acknowledged the last outputs, so that exiting right after them loses none."""
        for pub in (self.pub_clock, self.pub_state, self.pub_feedback, self.pub_joint, self.pub_temp,
                    self.pub_diag):
            pub.wait_for_all_acked(Duration(seconds=timeout))

    def _wait_for_peer(self, timeout):
        """Hold t = 0 until a DriveCommand publisher and an ElectricalFeedback subscriber are matched.

        Without this the first outputs go out before discovery has finished and the lockstep starts with
        timeouts on a busy machine. After ``timeout`` [s] of wall-clock time it warns and starts anyway.
        """
        deadline = time.monotonic() + timeout
        while rclpy.ok():
            if (self.pub_feedback.get_subscription_count() > 0
                    and self.count_publishers(self.sub_command.topic_name) > 0):
                return
            if time.monotonic() > deadline:
                self.get_logger().warn(f"no commanding peer on {self.sub_command.topic_name} after {timeout:.3g} s:"
                                       " stepping without one")
                return
            time.sleep(0.01)

    # ---- outputs --------------------------------------------------------------------------------------
    def _time_msg(self, ns):
        return Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))

    def _status(self):
        o = self.sim.out
        if self.sim.drive is None or o[transient.O_AMP] < transient.NO_WAVE * self.map.amplitude[-1]:
            return MotorState.SOLVER_UNPOWERED
        if o[transient.O_CLAMPED] > 0 or o[transient.O_CONVERGED] < 0.999:
            return MotorState.SOLVER_DEGRADED
        if abs(o[transient.O_SRATIO]) < 0.02 and abs(o[transient.O_LOAD]) > 0:
            return MotorState.SOLVER_STALLED
        return MotorState.SOLVER_OK

    def _publish(self, ns):
        """Publish the outputs at time ``ns`` (in stepping mode /clock first) to the topics that have
        subscribers."""
        stamp = self._time_msg(ns)
        if self.mode == "stepping" and self.pub_clock.get_subscription_count() > 0:
            self.pub_clock.publish(Clock(clock=stamp))
        for pub, msg, fill in self._outputs:
            if pub.get_subscription_count() > 0:  # converting a message for no subscriber costs tens of µs
                msg.header.stamp = stamp
                fill(msg)
                pub.publish(msg)
        if ns >= self._next_diag_ns:
            self._publish_diagnostics(ns=ns)

    def _fill_state(self, msg):
        sim = self.sim
        o, e, losses, st = sim.out, sim.electrical(), sim.losses(), sim.state
        speed, load = float(st[transient.SPEED]), float(o[transient.O_LOAD])
        z, zr = sim.stator_modal, sim.rotor_modal()
        c = self.map.constants
        plus, minus = abs(0.5 * (z[0] + 1j * z[1])), abs(0.5 * (z[0] - 1j * z[1]))
        rp, rm = abs(0.5 * (zr[0] + 1j * zr[1])), abs(0.5 * (zr[0] - 1j * zr[1]))
        temps = sim.thermal.temperatures
        p_in, p_out = float(e["input_power"]), load * speed
        msg.speed, msg.position, msg.load_torque = speed, float(st[transient.ANGLE]), load
        msg.interface_torque = float(o[transient.O_TORQUE])
        msg.input_power, msg.output_power = p_in, p_out
        msg.efficiency = p_out / p_in if p_in > 0 and p_out > 0 else 0.0
        msg.loss_dielectric, msg.loss_piezoelectric = float(losses.dielectric), float(losses.piezoelectric)
        msg.loss_stator, msg.loss_rotor = float(losses.stator), float(losses.rotor)
        msg.loss_polymer_normal, msg.loss_polymer_shear = float(losses.polymer_normal), float(losses.polymer_shear)
        msg.loss_friction = float(losses.friction)
        msg.stator_amplitude = float(abs(c["w_s_mean"]) * (plus + minus))
        msg.rotor_amplitude = float(abs(c["w_r_mean"]) * (rp + rm))
        msg.standing_wave_ratio = float(min(plus, minus) / max(plus, minus, 1e-300))
        msg.stator_modal = [float(z[0].real), float(z[0].imag), float(z[1].real), float(z[1].imag)]
        msg.rotor_modal = [float(zr[0].real), float(zr[0].imag), float(zr[1].real), float(zr[1].imag)]
        msg.rotor_height = float(o[transient.O_HEIGHT])
        msg.contact_fraction, msg.stick_fraction = float(o[transient.O_CONTACT]), float(o[transient.O_STICK])
        msg.drive_frequency = float(sim.frequency)
        lam_s = e["lam"]
        msg.stator_resonance = math.sqrt(0.5 * float(lam_s[0].real + lam_s[1].real)) / (2 * math.pi)
        msg.rotor_resonance = math.sqrt(float(np.interp(temps[1], self.map.temperature, self._lam_r_mean))) / (
            2 * math.pi)
        msg.stator_temperature, msg.rotor_temperature, msg.housing_temperature = (float(t - KELVIN) for t in temps)
        msg.ambient_temperature = float(sim.thermal.ambient - KELVIN)
        msg.solver_status = self._status()

    def _fill_feedback(self, msg):
        for name, value in self.sim.terminals().items():
            setattr(msg, name, value)

    def _fill_joint(self, msg):
        st = self.sim.state
        msg.name = [self.joint_name]
        msg.position, msg.velocity = [float(st[transient.ANGLE])], [float(st[transient.SPEED])]
        msg.effort = [float(self.sim.out[transient.O_TORQUE])]

    def _fill_temperature(self, msg):
        msg.temperature, msg.variance = float(self.sim.thermal.temperatures[0] - KELVIN), 0.0

    def _publish_diagnostics(self, ns=None, status=None, force=False):
        if ns is None:
            ns = self.sim_ns if self.mode == "stepping" else self.get_clock().now().nanoseconds
        if status is None:
            status = self._status()
        names = {MotorState.SOLVER_OK: "ok", MotorState.SOLVER_STALLED: "stalled",
                 MotorState.SOLVER_UNPOWERED: "unpowered", MotorState.SOLVER_DEGRADED: "degraded (outside the map)",
                 MotorState.SOLVER_FAILED: "failed"}
        level = DiagnosticStatus.OK
        message = names[status]
        if status in (MotorState.SOLVER_DEGRADED, MotorState.SOLVER_STALLED) or self._timed_out:
            level = DiagnosticStatus.WARN
        if self._timed_out:
            message += "; drive command timed out, drive off"
        if force and self.last_rejection:
            level = DiagnosticStatus.WARN
            message += f"; last command rejected: {self.last_rejection}"
        s = DiagnosticStatus(level=level, name="twm_model: motor", message=message, hardware_id=self.preset.name)
        s.values = [KeyValue(key=k, value=str(v)) for k, v in (
            ("preset", f"{self.preset.name} rotor {self.preset.rotor.key}"), ("mode", self.mode),
            ("commands", self.counters["commands"]), ("rejected_commands", self.counters["rejected"]),
            ("last_rejection", self.last_rejection), ("timeouts", self.counters["timeouts"]),
            ("step_sync_timeouts", self.counters["sync_timeouts"]),
            ("stator_temperature_degC", f"{self.sim.thermal.temperatures[0] - KELVIN:.2f}"))]
        arr = DiagnosticArray(status=[s])
        arr.header.stamp = self._time_msg(ns)
        self.pub_diag.publish(arr)
        self._next_diag_ns = ns + 1_000_000_000


def main(argv=None):
    """Console script ``twm_model``."""
    # Python's own SIGINT handling while the map may be built (minutes): Ctrl-C stops the build; rclpy's
    # handlers (a clean shutdown of the spinning node) from then on
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = MotorModelNode()
    except (PresetError, ValueError, FileNotFoundError) as exc:
        print(f"twm_model: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except KeyboardInterrupt:
        rclpy.try_shutdown()
        return 130
    install_signal_handlers(SignalHandlerOptions.ALL)
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    spinner = None
    try:
        if node.mode == "stepping" or node.paced:  # callbacks in a thread, the time loop here
            spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
            spinner.start()
            if node.mode == "stepping":
                node.run_stepping()
            else:
                node.run_paced()
        else:
            executor.spin()
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
        # SIGINT/SIGTERM shut the context down while the time loop was publishing: a clean stop
    finally:
        executor.shutdown()
        if spinner is not None:
            spinner.join(5.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _spin(executor):
    try:
        executor.spin()
    except rclpy.executors.ExternalShutdownException:  # SIGINT/SIGTERM: the stepping loop ends too
        pass


if __name__ == "__main__":
    sys.exit(main())
