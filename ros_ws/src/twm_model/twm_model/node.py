"""The ``twm_model`` rclpy node: the motor in time on the ROS graph (docs/DESIGN.md, "Model node").

A thin layer over :class:`twm_model.runtime.MotorRuntime` (the time loop, command handling and diagnostics,
ROS-free) and :mod:`twm_model.outputs` (what each output field holds): it declares the parameters, converts
messages to SI values and back, and owns the threads and timers. Messages are converted here and nowhere else.
"""

import signal
import sys
import threading
import time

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
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, Temperature
from std_msgs.msg import Float64

from twm_interface import Refused, cdr, publisher_id, sequence_number
from twm_msgs.msg import DriveCommand, ElectricalFeedback, MotorState
from twm_msgs.srv import Reset, SetLoad

from . import interface, outputs
from .interface import LOAD_PARAMETERS
from .physics.structure.presets import PresetError
from .runtime import from_parameters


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


def _fill(msg, values):
    for name, value in values.items():
        setattr(msg, name, value)
    return msg


class MotorModelNode(Node):
    """The model node; see the module docstring and DESIGN.md for topics, parameters and stepping."""

    def __init__(self, **kwargs):
        super().__init__("twm_model", **kwargs)
        for f in interface.PARAMETERS:
            self.declare_parameter(f.name, f.default, ParameterDescriptor(description=f"{f.text} ({f.allowed()})"))
        self._warned = {}
        p = self.get_parameter
        self.mode = p("mode").value
        preset = p("preset").value
        self.get_logger().info(f"loading the operating-point map of {preset} rotor {p('rotor').value or '(default)'}"
                               " (built from the full model on first use, cached afterwards)")
        started = time.monotonic()
        self.runtime = from_parameters({f.name: p(f.name).value for f in interface.PARAMETERS},
                                       progress=self._map_progress)
        self.get_logger().info(f"map ready in {time.monotonic() - started:.1f} s")
        self.preset = self.runtime.preset
        self.period = self.runtime.period_ns * 1e-9
        self.joint_name = p("joint_name").value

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
        # (publisher, its message, reused: rclpy copies it on publish, and the fields of a snapshot)
        self._outputs = ((self.pub_state, MotorState(), outputs.motor_state),
                         (self.pub_feedback, ElectricalFeedback(), outputs.electrical_feedback),
                         (self.pub_joint, JointState(), lambda s: outputs.joint_state(s, self.joint_name)),
                         (self.pub_temp, Temperature(), outputs.temperature))
        self._outputs[3][1].header.frame_id = outputs.TEMPERATURE_FRAME
        # real time: taken at each period's start by _tick (TakenByTheNode); stepping: by the executor, whose
        # callback wakes the lockstep at once
        self.sub_command = self.create_subscription(
            DriveCommand, "drive_command", self._on_command, 10,
            callback_group=TakenByTheNode() if self.mode == "realtime" else None)
        self.create_subscription(Float64, "load_torque", self._on_load_torque, 10)
        self.create_service(Reset, "reset", self._on_reset)
        self.create_service(SetLoad, "set_load", self._on_set_load)
        self.add_on_set_parameters_callback(self._on_parameters)

        self._last_diagnostic = None  # (stamp ns, its DiagnosticArray CDR bytes) last published
        self._mirroring = False  # SetLoad is setting the load_* parameters it has applied
        self._lock = threading.RLock()
        self._sync = threading.Condition(self._lock)
        self.sim_ns = 0  # stepping: the time reached
        if self.mode == "stepping":
            self.pub_clock = pub(Clock, "/clock")
            self.paced = False
        else:
            # on /clock an executor timer follows it; on the wall clock run_paced() sleeps in its own thread,
            # which spares the executor a wake-up per period (a Python executor's wake-up costs ~0.5 ms)
            self.paced = not self.get_parameter("use_sim_time").value
            if not self.paced:
                self.create_timer(self.period, self._tick)

    @property
    def counters(self):
        return self.runtime.counters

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

    def _now_ns(self):
        return self.get_clock().now().nanoseconds

    def _on_command(self, msg, info):
        with self._sync:
            self.runtime.inputs.sequence("drive_command", publisher_id(info), sequence_number(info))
            harmonics = {name: getattr(msg, name) for name in
                         ("harmonic_orders", "harmonic_amplitude_a", "harmonic_phase_a", "harmonic_amplitude_b",
                          "harmonic_phase_b")} if len(msg.harmonic_orders) or len(msg.harmonic_amplitude_a) else None
            refused = self.runtime.command(_stamp_to_ns(msg.header.stamp), self._now_ns(), msg.enable,
                                           msg.amplitude_a, msg.amplitude_b, msg.frequency, msg.phase_b, harmonics)
            if refused:
                self._refused(refused)
            self._sync.notify_all()

    def _take_commands(self):
        """Real time: run :meth:`_on_command` on each DriveCommand received since the last period (the
        subscription's history, 10, bounds how many: the ones it dropped are counted lost; the last one
        decides the drive)."""
        sub = self.sub_command
        with sub.handle:
            while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                self._on_command(*taken)

    def _on_load_torque(self, msg, info):
        with self._lock:
            self.runtime.inputs.sequence("load_torque", publisher_id(info), sequence_number(info))
            refused = self.runtime.load_torque(msg.data)
            if refused:
                self._refused(refused)

    def _refused(self, text):
        """A refused input: warned (rate-limited) and reported at once on /diagnostics, naming field, value
        and range; the previous drive and load are kept."""
        self._warn(f"refused, keeping the last good state: {text}")
        self._publish_diagnostic(self._event_ns(), force=True)

    def _on_parameters(self, params):
        if self._mirroring:
            return SetParametersResult(successful=True)
        values = {prm.name: prm.value for prm in params if prm.name in interface.PARAMETERS}
        reason = self.runtime.check_parameters(values)
        if reason:
            return SetParametersResult(successful=False, reason=reason)
        current = {n: self.get_parameter(n).value for n in LOAD_PARAMETERS}
        with self._lock:
            self.runtime.set_parameters(values, current)
        return SetParametersResult(successful=True)

    def _on_reset(self, request, response):
        with self._lock:
            self.runtime.reset(keep_position=request.keep_position)
        response.success, response.message = True, "motor at rest, temperatures at ambient"
        return response

    def _on_set_load(self, request, response):
        fields = {name: getattr(request, name) for name in LOAD_PARAMETERS.values()}
        try:
            with self._lock:
                self.runtime.set_load(**fields)
        except Refused as exc:
            response.success, response.message = False, str(exc)
            return response
        self._mirroring = True
        try:
            self.set_parameters([Parameter(param, value=fields[name]) for param, name in LOAD_PARAMETERS.items()])
        finally:
            self._mirroring = False
        response.success, response.message = True, "load set"
        return response

    # ---- stepping -------------------------------------------------------------------------------------
    def _tick(self):
        """Real-time (or /clock) mode: catch the physics up with the node's clock, then publish."""
        now = self._now_ns()
        self._take_commands()
        with self._lock:
            failed = self.runtime.failed
            stepped, timed_out = self.runtime.catch_up(now)
            if timed_out:
                self._on_timeout(now)
            if self.runtime.failed and not failed:
                self._on_failure(now)
            if stepped:
                self._publish(now)

    def run_paced(self):
        """Real time on the wall clock: sleep to the next period, then :meth:`_tick` (callbacks run in the
        executor's thread, see :func:`main`)."""
        period_ns = int(round(self.period * 1e9))
        deadline = self._now_ns()
        while rclpy.ok():
            deadline += period_ns
            now = self._now_ns()
            if deadline > now:
                time.sleep((deadline - now) * 1e-9)
            elif now - deadline > period_ns:  # fell behind (a stalled process): no burst of outputs
                deadline = now
            self._tick()

    def _on_timeout(self, ns):
        self.get_logger().warn(f"no DriveCommand for {self.runtime.command_timeout:.3g} s: drive off")
        self._publish_diagnostic(ns, force=True)

    def _on_failure(self, ns):
        self.get_logger().error(f"motor failed: {self.runtime.failed}; holding the last good state until a Reset")
        self._publish_diagnostic(ns)

    def run_stepping(self):
        """Stepping mode: own the clock, advance in publish periods, lockstep on DriveCommand stamps.

        An executor spins in another thread (see :func:`main`); this loop only publishes, waits for the
        command stamped at the present time (when ``step_sync``) and integrates.
        """
        p = self.get_parameter
        duration = p("duration").value
        sync = p("step_sync").value
        sync_timeout = p("step_sync_timeout").value
        period_ns = self.runtime.period_ns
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
                    while self.runtime.latest_stamp_ns < t and rclpy.ok():
                        left = deadline - time.monotonic()
                        if left <= 0:
                            self.counters["sync_timeouts"] += 1
                            self._warn(f"no DriveCommand stamped at t = {t * 1e-9:.3f} s within {sync_timeout:.3g}"
                                       " s: continuing with the last one")
                            break
                        if not self._sync.wait(min(left, 0.5)):  # a late peer may have missed the outputs
                            self._publish(t, periodic=False)
            with self._lock:
                failed = self.runtime.failed
                if self.runtime.advance(t):
                    self._on_timeout(t)
                self.sim_ns = t + period_ns
                if self.runtime.failed and not failed:
                    self._on_failure(t)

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
    def _event_ns(self):
        return self.sim_ns if self.mode == "stepping" else self._now_ns()

    def _publish(self, ns, periodic=True):
        """Publish the outputs at time ``ns`` (in stepping mode /clock first) to the topics that have
        subscribers; ``periodic``: with the 1 Hz diagnostics when due."""
        stamp = Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))
        if self.mode == "stepping" and self.pub_clock.get_subscription_count() > 0:
            self.pub_clock.publish(Clock(clock=stamp))
        snapshot = None
        for pub, msg, fields in self._outputs:
            if pub.get_subscription_count() > 0:  # converting a message for no subscriber costs tens of µs
                snapshot = snapshot or self.runtime.snapshot()
                msg.header.stamp = stamp
                pub.publish(_fill(msg, fields(snapshot)))
        if periodic and (diag := self.runtime.due_diagnostic(ns)) is not None:
            self._send_diagnostic(ns, diag)
        elif not periodic and self._last_diagnostic is not None and self._last_diagnostic[0] == ns:
            self.pub_diag.publish(self._last_diagnostic[1])  # a repeat of step ns: its diagnostics too

    def _publish_diagnostic(self, ns, force=False):
        self._send_diagnostic(ns, self.runtime.event_diagnostic(ns, force=force))

    def _send_diagnostic(self, ns, diag):
        values = outputs.diagnostic_status(diag)
        status = DiagnosticStatus(level=values["level"], name=values["name"], message=values["message"],
                                  hardware_id=values["hardware_id"],
                                  values=[KeyValue(key=k, value=v) for k, v in values["values"]])
        arr = DiagnosticArray(status=[status])
        arr.header.stamp = Time(sec=int(ns // 1_000_000_000), nanosec=int(ns % 1_000_000_000))
        data = cdr.message_bytes(arr)  # zero padding: rclpy's serialisation leaves it uninitialised
        self.pub_diag.publish(data)
        self._last_diagnostic = (ns, data)


def main(argv=None):
    """Console script ``twm_model``.

    SIGINT and SIGTERM raise KeyboardInterrupt in the main thread (Python's handling: rclpy's handler shuts
    the context down from its own thread, while the time loop or the executor may be inside rcl). The main
    thread then stops, in order: the executor's thread (it spins in short waits, so it sees the stop within
    0.1 s), the executor, the node, ROS. (``Executor.shutdown`` does not wait for a thread still spinning: it
    destroys the guard condition that thread is waiting on.)
    """
    # also while the map may be built (minutes): Ctrl-C stops the build
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)
    node = executor = spinner = None
    stop = threading.Event()
    code = 0
    try:
        node = MotorModelNode()
        executor = rclpy.executors.SingleThreadedExecutor()
        executor.add_node(node)
        if node.mode == "stepping" or node.paced:  # callbacks in a thread, the time loop here
            spinner = threading.Thread(target=_spin, args=(executor, stop), daemon=True)
            spinner.start()
            if node.mode == "stepping":
                node.run_stepping()
            else:
                node.run_paced()
        else:
            _spin(executor, stop)
    except (PresetError, ValueError, FileNotFoundError) as exc:
        if node is not None:
            raise
        print(f"twm_model: {exc}", file=sys.stderr)
        code = 2
    except KeyboardInterrupt:
        code = 0 if node is not None else 130
    finally:
        _ignore_signals()
        stop.set()
        if spinner is not None:
            spinner.join()
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def _ignore_signals():
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)


def _interrupt(signum, frame):
    """SIGINT, SIGTERM: KeyboardInterrupt in the main thread, once; later signals must not cut the clean-up
    short."""
    _ignore_signals()
    raise KeyboardInterrupt


def _spin(executor, stop):
    """Run the executor's callbacks until ``stop`` is set (checked every 0.1 s)."""
    while not stop.is_set():
        executor.spin_once(timeout_sec=0.1)


if __name__ == "__main__":
    sys.exit(main())
