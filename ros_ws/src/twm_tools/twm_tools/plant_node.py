"""``twm_plant``: the emulated motor and its driver in one process, behind the driver's interface.

Composed as ROS 2 composition composes nodes (several nodes, one process): ``twm_driver`` and ``twm_model``
keep their names, parameters, services and topics, over one :class:`~twm_tools.engine.Plant` (the nodes' own
ROS-free cores), so the traffic between motor and driver — ElectricalFeedback, DriveCommand, the
temperature and encoder samples, 400 messages a second — never reaches DDS. A third node, ``twm_plant``,
holds the time loop. What the user's stack sees (namespace ``/twm``):

* ``driver_command`` in; ``driver_status`` and ``/diagnostics`` out, every tick (100 Hz);
* the model's topics (``motor_state``, ``joint_states``, ``temperature``, ``electrical_feedback``) and the
  driver's ``drive_command``, only while someone subscribes, at ``output_rate`` at most;
* ``inject_fault`` (driver), ``set_load``, ``reset`` and ``load_torque`` (model), both nodes' parameters;
* ``shaft_load`` (twm_msgs/ShaftLoad, model): a load (torque and inertia) stamped with the time it applies
  from, added to the SetLoad load. The time loop takes it like the DriverCommands (at each tick the newest
  stamp wins), so it acts from the tick on, never from its arrival; ``load_torque`` is taken on arrival.

Time (parameter ``mode`` of ``twm_plant``):

* ``lockstep``: headless, deterministic, as fast as the slowest party. The plant owns ``/clock``; at each tick
  t it publishes its outputs stamped t and ``/clock`` t, then waits for the upstream's DriverCommand stamped
  >= t (a controller answering each tick) — and, for a motor whose model has ``shaft_load_sync``, for its
  ``shaft_load`` stamped >= t — applies them and integrates [t, t + Δ). After ``sync_timeout`` [s, wall]
  without them it goes on with the last ones, and says so.
* ``realtime``: ticks on the wall clock, stamped with it; the newest command taken applies (with its own
  stamp: the driver's command timeout sees a controller that stopped).

``twm up`` starts it (or the separate nodes); ``bench/model_bench.py`` measures it.
"""

from __future__ import annotations

import math
import sys
import threading
import time

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerGuardCondition
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, Temperature
from std_msgs.msg import Float64

from twm_driver_emu.runtime import NODE_PARAMETERS, node_parameters
from twm_interface import Refused, cdr
from twm_model.node import TakenByTheNode
from twm_model.runtime import PARAMETERS as MODEL_PARAMETERS
from twm_msgs.msg import DriveCommand, DriverCommand, DriverStatus, ElectricalFeedback, MotorState, ShaftLoad
from twm_msgs.srv import InjectFault, Reset, SetLoad
from twm_tools.engine import IDLE_COMMAND, TOPICS, Plant
from twm_tools.scenario_runner import RunError

#: Parameters of the time loop (node ``twm_plant``): name -> (default, description).
PLANT_PARAMETERS = {
    "mode": ("lockstep", "'lockstep' (own /clock, wait for a DriverCommand stamped at each tick) or 'realtime'"),
    "sync_timeout": (10.0, "lockstep: wall-clock wait for the tick's DriverCommand [s], then go on with the last"),
    "output_rate": (100.0, "the model's topics and drive_command at most this often [Hz] (subscribed ones only)"),
    "duration": (0.0, "stop after this much motor time [s]; 0: never"),
    "motors": ([""], "the motors, each in the namespace of its name below this node's ('': this namespace)"),
}
#: The model's parameters the plant does not take (its time loop is the plant's).
NOT_PLANT = ("mode", "step_sync", "step_sync_timeout", "peer_timeout", "duration")
#: The plant's own parameter of each model node: (name, default, description).
SHAFT_LOAD_SYNC = ("shaft_load_sync", False, "lockstep: wait at each tick for a shaft_load stamped at it too")
MODEL_TOPICS = {"motor_state": MotorState, "electrical_feedback": ElectricalFeedback, "joint_states": JointState,
                "temperature": Temperature, "drive_command": DriveCommand}


class Motor:
    """One motor and its driver in namespace ``namespace``: the ``twm_model`` and ``twm_driver`` nodes'
    interfaces over one :class:`Plant`."""

    def __init__(self, namespace, output_every, context=None, cli_args=None):
        kw = {"namespace": namespace, **({"context": context} if context is not None else {})}
        if cli_args is not None:  # not the process's namespace remap: its parameters only
            kw.update(use_global_arguments=False, cli_args=cli_args)
        self.namespace = namespace
        self.model_node = Node("twm_model", **kw)
        self.driver_node = Node("twm_driver", **kw)
        for name, (default, text) in MODEL_PARAMETERS.items():
            if name not in NOT_PLANT:
                self.model_node.declare_parameter(name, default, ParameterDescriptor(description=text))
        name, default, text = SHAFT_LOAD_SYNC
        self.load_sync = self.model_node.declare_parameter(name, default, ParameterDescriptor(description=text,
                                                                                             read_only=True)).value
        for name, (default, text, read_only) in NODE_PARAMETERS.items():
            self.driver_node.declare_parameter(name, default, ParameterDescriptor(description=text,
                                                                                  read_only=read_only))
        node_values = {name: self.driver_node.get_parameter(name).value for name in NODE_PARAMETERS}
        _, base = node_parameters(node_values)
        for key, default in base.flat().items():
            self.driver_node.declare_parameter(key, default, ParameterDescriptor(description=f"driver setting {key}"))
        model = {name: self.model_node.get_parameter(name).value for name in MODEL_PARAMETERS if name not in NOT_PLANT}
        driver = {**node_values, **{k: self.driver_node.get_parameter(k).value for k in base.flat()}}
        self.plant = Plant(model, driver)
        self.output_every = output_every
        self.lock = threading.Lock()
        self.pubs = {"/twm/driver_status": self.driver_node.create_publisher(DriverStatus, "driver_status", 10),
                     "/diagnostics": self.driver_node.create_publisher(DiagnosticArray, "/diagnostics", 10)}
        self.model_pubs = {f"/twm/{name}": (self.driver_node if name == "drive_command" else self.model_node)
                           .create_publisher(cls, name, 10) for name, cls in MODEL_TOPICS.items()}
        self.encoders = {topic: cdr.encoder(type_name) for topic, type_name in TOPICS.items()}
        self.sub_command = self.driver_node.create_subscription(DriverCommand, "driver_command", lambda m: None, 100,
                                                                callback_group=TakenByTheNode())
        self.model_node.create_subscription(Float64, "load_torque", self._on_load_torque, 10)
        self.sub_load = self.model_node.create_subscription(ShaftLoad, "shaft_load", lambda m: None, 100,
                                                            callback_group=TakenByTheNode())
        self.driver_node.create_service(InjectFault, "inject_fault", self._on_inject_fault)
        self.model_node.create_service(SetLoad, "set_load", self._on_set_load)
        self.model_node.create_service(Reset, "reset", self._on_reset)
        self.model_node.add_on_set_parameters_callback(self._on_model_parameters)
        self.driver_node.add_on_set_parameters_callback(self._on_driver_parameters)
        self.command = dict(IDLE_COMMAND)  # the newest DriverCommand's fields
        self.command_ns = -1  # its stamp
        self.shaft_load = None  # the newest ShaftLoad's (torque [N m], inertia [kg m^2])
        self.shaft_load_ns = -1  # its stamp

    @property
    def nodes(self):
        return (self.model_node, self.driver_node)

    # ---- the upstream's synchronous changes (executor thread) ------------------------------------------------
    def _refuse(self, call, *args):
        try:
            with self.lock:
                call(*args)
        except RunError as exc:
            return str(exc)
        return None

    def _on_model_parameters(self, params):
        reason = self._refuse(self.plant.set_model_parameters, {prm.name: prm.value for prm in params}, "twm_model")
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _on_driver_parameters(self, params):
        reason = self._refuse(self.plant.set_driver_parameters, {prm.name: prm.value for prm in params}, "twm_driver")
        return SetParametersResult(successful=reason is None, reason=reason or "")

    def _on_inject_fault(self, request, response):
        reason = self._refuse(self.plant.inject, request.fault, request.active, request.magnitude)
        response.success, response.message = reason is None, reason or "done"
        return response

    def _on_set_load(self, request, response):
        reason = self._refuse(lambda: self.plant.set_load(
            "set_load", constant_torque=request.constant_torque, viscous=request.viscous, stiffness=request.stiffness,
            spring_zero=request.spring_zero, use_topic=request.use_topic, inertia=request.inertia))
        response.success, response.message = reason is None, reason or "load set"
        return response

    def _on_reset(self, request, response):
        with self.lock:
            self.plant.reset(request.keep_position)
        response.success, response.message = True, "motor at rest, temperatures at ambient"
        return response

    def _on_load_torque(self, msg):
        with self.lock:
            self.plant.load_torque(msg.data)

    # ---- one tick ------------------------------------------------------------------------------------------
    def take_commands(self):
        """Take every DriverCommand and ShaftLoad received; of each the newest stamp wins."""
        for msg, stamp in _take(self.sub_command):
            if stamp >= self.command_ns:
                self.command_ns = stamp
                self.command = {k: getattr(msg, k) for k in IDLE_COMMAND}
        for msg, stamp in _take(self.sub_load):
            if stamp >= self.shaft_load_ns:
                self.shaft_load_ns = stamp  # a refused one answers its tick too
                if math.isfinite(msg.torque) and math.isfinite(msg.inertia) and msg.inertia >= 0.0:
                    self.shaft_load = (msg.torque, msg.inertia)
                else:
                    self.model_node.get_logger().warn(
                        f"shaft_load refused (torque {msg.torque} N m, inertia {msg.inertia} kg m^2): the last "
                        "one holds", throttle_duration_sec=5.0)

    def answered(self, t_ns):
        """Lockstep: whether the upstream has answered tick ``t_ns`` (its DriverCommand, and its ShaftLoad with
        ``shaft_load_sync``)."""
        return self.command_ns >= t_ns and (not self.load_sync or self.shaft_load_ns >= t_ns)

    def begin(self, t_ns, k):
        """The motor's outputs at t, published, and into the driver."""
        with self.lock:
            self.tick = self.plant.outputs(t_ns)
            self.plant.feed(self.tick)
        self._outputs_end = len(self.tick.messages)
        self._publish(k, 0, self._outputs_end)

    def repeat(self, k):
        """Publish the outputs of the present tick again."""
        self._publish(k, 0, self._outputs_end)

    def finish(self, k):
        """The newest command into the driver, its answer published, the motor's period."""
        tick = self.tick
        with self.lock:
            n = len(tick.messages)
            self.plant.upstream(tick, dict(self.command), self.command_ns if self.command_ns >= 0 else None)
            self.plant.answer(tick)
            self._apply_shaft_load()
            self.plant.advance(tick)
        self._publish(k, n, None)

    def _apply_shaft_load(self):
        """The newest ShaftLoad on top of the SetLoad load, for the period ahead."""
        if self.shaft_load is not None:
            torque, inertia = self.shaft_load
            load = self.plant.load  # SetLoad's fields
            try:
                self.plant.motor.set_period_load(**{**load, "constant_torque": load["constant_torque"] + torque,
                                                    "inertia": load["inertia"] + inertia})
            except Refused as exc:  # beyond what the model takes: the last load holds
                self.model_node.get_logger().warn(f"shaft_load + SetLoad refused ({exc}): the last load holds",
                                                  throttle_duration_sec=5.0)

    def _publish(self, k, start, upto):
        """Publish the tick's messages (as CDR bytes: rclpy's conversion of a message costs more than the
        rest of the tick) to the topics with subscribers, the model's at ``output_every`` ticks."""
        decimated = k % self.output_every == 0
        for topic, values in self.tick.messages[start:upto]:
            pub = self.model_pubs.get(topic)
            if pub is None:
                pub = self.pubs.get(topic)
            elif not decimated:
                continue
            if pub is not None and pub.get_subscription_count() > 0:
                pub.publish(self.encoders[topic](values))


class PlantProcess:
    """The composed plant: the motors of parameter ``motors`` (namespaces below this node's: ``[""]`` is
    one motor in this node's namespace) and the one time loop of them all (module docstring)."""

    def __init__(self, context=None, namespace="/twm", argv=None):
        kw = {"namespace": namespace, **({"context": context} if context is not None else {})}
        self.node = Node("twm_plant", **kw)
        namespace = self.node.get_namespace()  # as remapped (``-r __ns:=...``)
        for name, (default, text) in PLANT_PARAMETERS.items():
            self.node.declare_parameter(name, default, ParameterDescriptor(description=text))
        p = self.node.get_parameter
        self.mode, self.sync_timeout, self.duration = p("mode").value, p("sync_timeout").value, p("duration").value
        if self.mode not in ("lockstep", "realtime"):
            raise ValueError(f"parameter mode must be 'lockstep' or 'realtime', got {self.mode!r}")
        names = list(p("motors").value)
        if not names or len(set(names)) != len(names):
            raise ValueError(f"parameter motors must name distinct motors, got {names}")
        self.motors = []
        for name in names:
            motor_ns = namespace.rstrip("/") + ("/" + name if name else "")
            first = self.motors[0].plant.period_ns if self.motors else None
            rate = p("output_rate").value
            period = first or int(1e9 / MODEL_PARAMETERS["publish_rate"][0])
            every = max(1, int(round(1e9 / (rate * period)))) if rate > 0 else 1
            motor = Motor(motor_ns or "/", every, context, cli_args=_parameter_args(argv) if name else None)
            if first is not None and motor.plant.period_ns != first:
                raise ValueError("every motor of a plant needs the same publish_rate")
            self.motors.append(motor)
        self.period_ns = self.motors[0].plant.period_ns
        self.pub_clock = self.node.create_publisher(Clock, "/clock", 10)
        context = self.node.context
        self._wait_set = _rclpy.WaitSet(2 * len(self.motors), 1, 0, 0, 0, 0, context.handle)
        self._interrupt = SignalHandlerGuardCondition(context=context)

    @property
    def nodes(self):
        return (self.node, *(n for m in self.motors for n in m.nodes))

    def _wait_for_commands(self, t_ns, k):
        """Lockstep: take commands until every motor's upstream has answered ``t_ns`` (False after
        ``sync_timeout``). Every 0.5 s of waiting the tick's outputs go out again, for a controller that joined
        late (the first tick's can go out before discovery has matched it)."""
        deadline = time.monotonic() + self.sync_timeout
        while True:
            for m in self.motors:
                m.take_commands()
            waiting = [m for m in self.motors if not m.answered(t_ns)]
            if not waiting:
                return True
            left = deadline - time.monotonic()
            if left <= 0 or not rclpy.ok(context=self.node.context):
                return False
            ws = self._wait_set
            ws.clear_entities()
            for m in waiting:
                ws.add_subscription(m.sub_command.handle)
                ws.add_subscription(m.sub_load.handle)
            ws.add_guard_condition(self._interrupt.handle)
            ws.wait(int(min(left, 0.5) * 1e9))
            if not ws.get_ready_entities("subscription"):
                for m in waiting:
                    m.repeat(k)

    def tick(self, t_ns, k):
        for m in self.motors:
            m.begin(t_ns, k)
        if self.mode == "lockstep":
            if self.pub_clock.get_subscription_count() > 0:
                self.pub_clock.publish(Clock(clock=Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)))
            if not self._wait_for_commands(t_ns, k):
                self.node.get_logger().warn(
                    f"no DriverCommand stamped at t = {t_ns * 1e-9:.3f} s within {self.sync_timeout:g} s on "
                    f"{[m.namespace for m in self.motors if not m.answered(t_ns)]}: going on with the last one",
                    throttle_duration_sec=5.0)
        else:
            for m in self.motors:
                m.take_commands()
        for m in self.motors:
            m.finish(k)

    def run_lockstep(self):
        k = 0
        while rclpy.ok(context=self.node.context):
            t_ns = k * self.period_ns
            self.tick(t_ns, k)
            if self.duration and t_ns * 1e-9 >= self.duration - 1e-12:
                return
            k += 1

    def run_realtime(self):
        """Ticks on the ROS clock (wall time), stamped with it; after a stall, it goes on from now."""
        clock = self.node.get_clock()
        start = clock.now().nanoseconds
        k = 0
        while rclpy.ok(context=self.node.context):
            t_ns = start + k * self.period_ns
            left = (t_ns - clock.now().nanoseconds) * 1e-9
            if left > 0:
                time.sleep(left)
            elif -left > 10 * self.period_ns * 1e-9:  # fell behind (a stalled process): no burst of ticks
                k = (clock.now().nanoseconds - start) // self.period_ns
                t_ns = start + k * self.period_ns
            self.tick(t_ns, k)
            if self.duration and (t_ns - start) * 1e-9 >= self.duration - 1e-12:
                return
            k += 1


def _take(sub):
    """(message, stamp [ns]) of each message waiting on ``sub`` (a subscription the time loop takes itself)."""
    with sub.handle:
        while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
            msg = taken[0]
            yield msg, msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _parameter_args(argv):
    """The parameter arguments (``--params-file F``, ``-p name:=value``) among the ROS arguments of ``argv``
    (default: this process's), without its remappings: for nodes placed below the process's namespace."""
    args = list(sys.argv if argv is None else argv)
    out, ros = ["--ros-args"], False
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--ros-args":
            ros = True
        elif a == "--":
            ros = False
        elif ros and a in ("--params-file", "-p", "--param") and i + 1 < len(args):
            out += [a, args[i + 1]]
            i += 1
        i += 1
    return out


def main(argv=None):
    """Console script ``twm_plant``."""
    rclpy.init(args=argv)
    try:
        nodes = PlantProcess(argv=argv)
    except (RunError, ValueError, KeyError, FileNotFoundError) as exc:
        print(f"twm_plant: {exc}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    for node in nodes.nodes:
        executor.add_node(node)
    spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
    spinner.start()
    try:
        nodes.run_lockstep() if nodes.mode == "lockstep" else nodes.run_realtime()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
    finally:
        executor.shutdown()
        spinner.join(5.0)
        for node in nodes.nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _spin(executor):
    try:
        executor.spin()
    except ExternalShutdownException:
        pass


if __name__ == "__main__":
    sys.exit(main())

