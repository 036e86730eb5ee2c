"""Run a scenario against the real nodes: the model (``twm_model``) and the driver (``twm_driver``) as
subprocesses in namespace ``/twm``, this process as their upstream, everything recorded into a run directory.

Headless stepping (default, docs/DESIGN.md "Time and lockstep"): the model runs ``mode: stepping`` and owns
``/clock``; the driver runs with ``use_sim_time`` and ``command_sync``. On each tick t (``/clock``, or an
ElectricalFeedback stamped t) the runner first makes the synchronous changes due at t (SetLoad, model and
driver parameters, InjectFault, Reset: each call waits for its answer) and then publishes its DriverCommand
stamped t, also when nothing changed (the heartbeat the driver waits for). Changes due at t = 0 are start
parameters of the nodes, and the first command, stamped 0, is sent before the model starts, so nothing
depends on discovery timing: the same scenario gives bit-identical runs. By default a stepping run gets a
private ROS domain (and localhost-only discovery), so runs never see each other or anyone's graph.

Real time (``mode="realtime"``): the model runs ``mode: realtime`` on the wall clock, the driver without
sim time; the same steps are scheduled on the wall clock and the command is re-published at 50 Hz.

The run directory ``runs/<scenario>-<YYYYmmdd-HHMMSS>/`` holds ``bag/`` (rosbag2 MCAP: every twm topic, the
runner's DriverCommands and load torques, and the scenario events on ``/twm/scenario/event``),
``scenario.yaml`` (what ran), ``run.yaml`` (how: mode, parameters, timings) and ``logs/`` (node output).
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
import signal
import sys
import time

import yaml

from twm_tools.graph import NAMESPACE, Graph, GraphError
from twm_tools.scenario import FAULTS, LOAD_FIELDS, Scenario, Schedule, run_parameters, start_load

MODEL_EXECUTABLE = ("twm_model", "twm_model")  # (executable, package)
DRIVER_EXECUTABLE = ("twm_driver", "twm_driver_emu")
MODEL_NODE = f"{NAMESPACE}/twm_model"
DRIVER_NODE = f"{NAMESPACE}/twm_driver"
EVENT_TOPIC = "/twm/scenario/event"

# what the nodes publish and the recorder records (the runner's own publications are written directly)
RECORDED_TOPICS = {
    "/twm/motor_state": "twm_msgs/msg/MotorState",
    "/twm/electrical_feedback": "twm_msgs/msg/ElectricalFeedback",
    "/twm/joint_states": "sensor_msgs/msg/JointState",
    "/twm/temperature": "sensor_msgs/msg/Temperature",
    "/twm/drive_command": "twm_msgs/msg/DriveCommand",
    "/twm/driver_status": "twm_msgs/msg/DriverStatus",
    "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
}
MODEL_OUTPUTS = ["/twm/motor_state", "/twm/electrical_feedback", "/twm/joint_states", "/twm/temperature"]
DRIVER_OUTPUTS = ["/twm/drive_command", "/twm/driver_status"]

SYNC_TIMEOUT = 120.0  # [s, wall] the nodes wait for their upstream in stepping runs


class RunError(RuntimeError):
    """A run that could not be completed; the message says why and where the logs are."""


@dataclasses.dataclass
class RunResult:
    run_dir: pathlib.Path
    bag: pathlib.Path
    scenario: str
    mode: str
    sim_duration: float  # scenario time covered [s]
    wall_time: float  # [s]
    ticks: int
    messages: int
    domain_id: int


def default_run_dir(name: str, root="runs") -> pathlib.Path:
    stamp = time.strftime("%Y%m%d-%H%M%S")
    path = pathlib.Path(root) / f"{name}-{stamp}"
    k = 1
    while path.exists():
        k += 1
        path = pathlib.Path(root) / f"{name}-{stamp}-{k}"
    return path


class NodeRun:
    """A run of fresh model (and driver) processes with this process as their upstream (see the module doc).

    Subclasses say what the upstream does: ``start_parameters()``, ``prime(t_ns)`` (before the model starts:
    changes due at 0 that need the driver, the first command stamped 0) and ``on_tick(t_ns, tau)`` (the
    synchronous changes due at scenario time ``tau``, then the commands stamped ``t_ns``).
    """

    name = "run"
    needs_driver = True
    command_topic = "/twm/driver_command"

    def __init__(
        self,
        *,
        mode: str = "stepping",
        run_dir=None,
        domain_id: int | None = None,
        model_params: dict | None = None,
        driver_params: dict | None = None,
        progress: bool = False,
        start_timeout: float = 1800.0,
        stall_timeout: float = 60.0,
        realtime_rate: float = 50.0,
    ):
        if mode not in ("stepping", "realtime"):
            raise ValueError(f"mode must be 'stepping' or 'realtime', not {mode!r}")
        self.mode = mode
        self.run_dir = pathlib.Path(run_dir) if run_dir else default_run_dir(self.name)
        self.requested_domain = domain_id
        self.extra_model = dict(model_params or {})
        self.extra_driver = dict(driver_params or {})
        self.progress = progress
        self.start_timeout = start_timeout
        self.stall_timeout = stall_timeout
        self.realtime_rate = realtime_rate
        self.ticks = 0
        self.sim_time = 0.0
        self.recorder = None
        self._load = {f: 0.0 for f in LOAD_FIELDS}

    # --- what subclasses provide ----------------------------------------------------------------------
    duration = 0.0

    def describe(self) -> dict:
        return {}

    def scenario_text(self) -> str | None:
        return None

    def start_parameters(self):
        """(model params, driver params) before the mode settings."""
        raise NotImplementedError

    def prime(self, t_ns):
        raise NotImplementedError

    def on_tick(self, t_ns, tau):
        raise NotImplementedError

    # --- parameters ------------------------------------------------------------------------------------
    def node_parameters(self):
        model, driver = run_parameters(*self.start_parameters(), self.extra_model, self.extra_driver)
        if self.mode == "stepping":
            # the model stops after its outputs at the run's last tick (nothing past the end gets recorded)
            model.update(mode="stepping", step_sync=True, duration=float(self.duration))
            driver.update(use_sim_time=True, command_sync=True)
            # a busy machine must not break the lockstep: the nodes' wall-clock waits are long (the runner
            # itself reports a model that stops stepping, after stall_timeout)
            model.setdefault("step_sync_timeout", SYNC_TIMEOUT)
            driver.setdefault("command_sync_timeout", SYNC_TIMEOUT)
        else:
            model.update(mode="realtime")
            driver.update(use_sim_time=False)
        for k in ("load_constant_torque", "load_viscous", "load_stiffness", "load_spring_zero", "load_inertia"):
            if k in model:
                model[k] = float(model[k])
        self._load = start_load(model)
        return model, driver

    # --- running -----------------------------------------------------------------------------------
    def run(self) -> RunResult:
        from rclpy.qos import QoSProfile
        from std_msgs.msg import Float64

        from twm_msgs.msg import DriveCommand, DriverCommand, ElectricalFeedback
        from twm_tools.graph import Ticks
        from twm_tools.recorder import Recorder, drain

        wall_start = time.monotonic()
        run_dir = self.run_dir
        if run_dir.exists() and any(run_dir.iterdir()):
            raise RunError(f"run directory {run_dir} exists and is not empty")
        (run_dir / "logs").mkdir(parents=True, exist_ok=True)
        model_params, driver_params = self.node_parameters()
        text = self.scenario_text()
        if text is not None:
            (run_dir / "scenario.yaml").write_text(text)
        # a stepping run in a private domain (it never sees another graph) unless told; real time in the user's
        domain = self.requested_domain
        if domain is None and self.mode == "realtime":
            import os

            domain = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
        interrupted = []
        previous = {sig: signal.signal(sig, lambda *_: interrupted.append(1)) for sig in (signal.SIGINT, signal.SIGTERM)}
        graph = recorder = None
        codes = {}
        try:
            graph = Graph(run_dir / "logs", domain_id=domain, sim_time=self.mode == "stepping", name="twm_scenario",
                          progress=self.progress)
            self.graph = graph
            run_info = {
                **self.describe(), "mode": self.mode, "runner": "graph", "duration_s": self.duration,
                "ros_domain_id": graph.domain_id, "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
                "model_parameters": model_params, "driver_parameters": driver_params if self.needs_driver else None,
            }
            node = graph.node
            topics = dict(RECORDED_TOPICS)
            if not self.needs_driver:
                topics.pop("/twm/drive_command")  # the runner publishes it and writes it itself
                topics.pop("/twm/driver_status")
            recorder = Recorder(
                node, run_dir / "bag", topic_types=topics,
                time_source="header" if self.mode == "stepping" else "receive", unique=self.mode == "stepping",
                custom_data={
                    **{k: str(v) for k, v in self.describe().items()}, "mode": self.mode, "runner": "graph",
                    "preset": str(model_params.get("preset")), "model_parameters": json.dumps(model_params),
                    "driver_parameters": json.dumps(driver_params if self.needs_driver else None),
                },
            )
            self.recorder = recorder
            cmd_type = DriverCommand if self.command_topic == "/twm/driver_command" else DriveCommand
            self.pub_command = node.create_publisher(cmd_type, self.command_topic, QoSProfile(depth=100))
            self.pub_load_torque = node.create_publisher(Float64, "/twm/load_torque", QoSProfile(depth=10))
            if self.mode == "stepping":
                self.ticks_heard = Ticks(graph, {"/twm/electrical_feedback": ElectricalFeedback})
            self._clients(node)

            # driver first: it only waits for feedback; then what is due at 0; then the model
            if self.needs_driver:
                graph.start("driver", *DRIVER_EXECUTABLE, driver_params)
                self._wait(lambda: self.pub_command.get_subscription_count() > 0,
                           "the driver's driver_command subscription")
                if self.mode == "stepping":
                    self._wait(lambda: self._recorder_matched(DRIVER_OUTPUTS), "the recorder to see the driver")
            graph.start("model", *MODEL_EXECUTABLE, model_params)
            if self.mode == "stepping":
                # the model holds t = 0 until its command stamped 0 (publishing its outputs and diagnostics
                # again every 0.5 s), the driver until ours: what is due at 0 goes out once the recording has
                # the model's t = 0 outputs (before the command, only the model publishes diagnostics), and,
                # without a driver, the model listens to our commands
                self._wait(lambda: self._recorded(MODEL_OUTPUTS + ["/diagnostics"]) and (
                    self.needs_driver or self.pub_command.get_subscription_count() > 0),
                    "the model's first outputs in the recording")
                self.prime(0)
                self._run_stepping(interrupted)
            else:
                outputs = MODEL_OUTPUTS + (DRIVER_OUTPUTS if self.needs_driver else [])
                self._wait(lambda: self._recorder_matched(outputs), "the nodes' topics")
                self.prime(node.get_clock().now().nanoseconds)
                self._run_realtime(interrupted)
            drain(graph.executor, lambda: recorder.message_count, idle_spins=10)  # the last outputs
        except GraphError as exc:
            raise RunError(str(exc)) from None
        finally:
            if graph is not None:
                procs = list(graph.procs)
                codes = {p.name: p.stop() for p in reversed(procs)}
            if recorder is not None:
                recorder.close()
            if graph is not None:
                graph.close()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
        wall = time.monotonic() - wall_start
        run_info.update(wall_time_s=round(wall, 3), ticks=self.ticks, messages=recorder.message_count,
                        exit_codes=codes, finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
        (run_dir / "run.yaml").write_text(yaml.safe_dump(run_info, sort_keys=False))
        return RunResult(run_dir, run_dir / "bag", self.name, self.mode, self.sim_time, wall, self.ticks,
                         recorder.message_count, graph.domain_id)

    # --- helpers -------------------------------------------------------------------------------------
    def _clients(self, node):
        from twm_msgs.srv import InjectFault, Reset, SetLoad

        self.load_client = node.create_client(SetLoad, "/twm/set_load")
        self.reset_client = node.create_client(Reset, "/twm/reset")
        self.fault_client = node.create_client(InjectFault, "/twm/inject_fault")

    def _recorder_matched(self, topics):
        return all(self.recorder._subs[t].get_publisher_count() > 0 for t in topics)

    def _recorded(self, topics):
        return all(t in self.recorder.writer.topics and self.recorder.writer.topics[t].message_count > 0
                   for t in topics)

    def _wait(self, predicate, what, procs=None, timeout=None):
        self.graph.spin_until(predicate, what, timeout or self.start_timeout, procs)

    def _call(self, client, request, what):
        return self.graph.call(client, request, what)

    def _event(self, t_ns, record: dict):
        from std_msgs.msg import String

        self.recorder.write(EVENT_TOPIC, String(data=json.dumps(record)), t_ns)

    def apply(self, kind, args, t_ns, where, t=None, text=None):
        """Make one change happen now (synchronously: service calls wait for their answers); log it."""
        from twm_msgs.srv import InjectFault, Reset, SetLoad

        if kind == "command":
            pass  # the upstream's next DriverCommand carries it
        elif kind == "load":
            self._load.update(args)
            result = self._call(self.load_client, SetLoad.Request(**{k: self._load[k] for k in LOAD_FIELDS}), where)
            if not result.success:
                raise RunError(f"{where}: set_load refused: {result.message}")
        elif kind == "load_torque":
            from std_msgs.msg import Float64

            msg = Float64(data=float(args["value"]))
            self.pub_load_torque.publish(msg)
            self.recorder.write("/twm/load_torque", msg, t_ns)
        elif kind == "model_params":
            self._set_params(MODEL_NODE, args, where)
        elif kind == "driver_params":
            self._set_params(DRIVER_NODE, args, where)
        elif kind == "fault":
            request = InjectFault.Request(fault=FAULTS[args["name"]], active=args["active"],
                                          magnitude=float(args["magnitude"]))
            result = self._call(self.fault_client, request, where)
            if not result.success:
                raise RunError(f"{where}: inject_fault refused: {result.message}")
        elif kind == "reset":
            result = self._call(self.reset_client, Reset.Request(keep_position=args["keep_position"]), where)
            if not result.success:
                raise RunError(f"{where}: reset refused: {result.message}")
        self._event(t_ns, {"t": t, "kind": kind, "args": args, "text": text or f"{kind} {args}"})

    def _set_params(self, node_name, params, where):
        try:
            self.graph.set_parameters(node_name, params, where)
        except GraphError as exc:
            raise RunError(str(exc)) from None

    def publish(self, msg, t_ns):
        """Publish a command (stamped ``t_ns``) on the command topic and write it into the bag."""
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(t_ns), 1_000_000_000)
        self.pub_command.publish(msg)
        self.recorder.write(self.command_topic, msg, t_ns)

    def _bar(self):
        from tqdm import tqdm

        return tqdm(total=round(self.duration, 2), unit="s", disable=not self.progress, file=sys.stderr,
                    desc=f"{self.name} ({self.mode})",
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s motor time [{elapsed}<{remaining}]")

    def _run_stepping(self, interrupted):
        # What is due at 0 went out with prime(0): tick 0 is handled. (A stepping model's
        # clock starts at 0; should it start elsewhere, scenario time counts from its first tick.)
        t0 = None
        handled = 0
        last_progress = time.monotonic()
        self._event(0, {"t": 0.0, "kind": "start", "args": {"mode": self.mode}, "text": f"start: {self.name}"})
        bar = self._bar()
        try:
            while True:
                self.graph.executor.spin_once(timeout_sec=0.05)
                if interrupted:
                    raise KeyboardInterrupt
                tick = self.ticks_heard.latest
                if tick is None or tick <= handled:
                    self.graph.check()
                    waited = time.monotonic() - last_progress
                    if waited > (self.start_timeout if t0 is None else self.stall_timeout):
                        raise RunError(f"the model stopped stepping (no /clock tick for {waited:.0f} s after "
                                       f"t={0 if t0 is None else (handled - t0) / 1e9:.3f} s); logs in "
                                       f"{self.run_dir / 'logs'}")
                    continue
                if t0 is None:
                    t0 = 0 if tick < 1_000_000_000 else tick
                tau = (tick - t0) / 1e9
                self.on_tick(tick, tau)
                handled = tick
                self.ticks += 1
                self.sim_time = tau
                now = time.monotonic()
                if now - last_progress > 0.25 or tau >= self.duration - 1e-9:
                    bar.n = round(min(tau, self.duration), 2)
                    bar.refresh()
                last_progress = now
                if tau >= self.duration - 1e-9:
                    self._event(tick, {"t": tau, "kind": "end", "args": {}, "text": f"end: t={tau:g} s"})
                    last = MODEL_OUTPUTS + (DRIVER_OUTPUTS if self.needs_driver else [])
                    # (the model has stopped after its last outputs; the driver answers them)
                    self._wait(lambda: all(self.recorder.last_stamp.get(t, -1) >= tick for t in last),
                               "the last outputs in the recording",
                               [p for p in self.graph.procs if p.name != "model"], timeout=60.0)
                    break
        finally:
            bar.close()

    def _run_realtime(self, interrupted):
        period = 1.0 / self.realtime_rate
        start = time.monotonic()
        next_cmd = start
        bar = self._bar()
        self._event(self.graph.node.get_clock().now().nanoseconds,
                    {"t": 0.0, "kind": "start", "args": {"mode": self.mode}, "text": f"start: {self.name}"})
        try:
            while True:
                self.graph.executor.spin_once(timeout_sec=max(0.0, min(0.01, next_cmd - time.monotonic())))
                if interrupted:
                    raise KeyboardInterrupt
                self.graph.check()
                tau = time.monotonic() - start
                if time.monotonic() >= next_cmd:
                    self.on_tick(self.graph.node.get_clock().now().nanoseconds, tau)
                    self.ticks += 1
                    next_cmd += period
                    bar.n = round(min(tau, self.duration), 2)
                    bar.refresh()
                self.sim_time = tau
                if tau >= self.duration:
                    self._event(self.graph.node.get_clock().now().nanoseconds,
                                {"t": tau, "kind": "end", "args": {}, "text": f"end: t={tau:g} s"})
                    break
        finally:
            bar.close()


class ScenarioRunner(NodeRun):
    """Plays a scenario: its steps as synchronous changes and DriverCommands. Use ``run()`` once."""

    def __init__(self, scenario: Scenario, **kwargs):
        self.scenario = scenario
        self.schedule = Schedule(scenario)
        self.name = scenario.name
        self.duration = scenario.duration
        super().__init__(**kwargs)

    def describe(self):
        return {"scenario": self.scenario.name, "source": self.scenario.source}

    def scenario_text(self):
        return _scenario_text(self.scenario)

    def start_parameters(self):
        """(model params, driver params) with the changes due at t = 0 folded in."""
        return self.schedule.start_parameters()

    def prime(self, t_ns):
        for e in self.schedule.first():
            self.apply(e.kind, e.args, t_ns, f"scenario step {e.step} at 0 s", e.t, e.describe())
        self._publish_command(t_ns)

    def on_tick(self, t_ns, tau):
        for e in self.schedule.due(tau):
            self.apply(e.kind, e.args, t_ns, f"scenario step {e.step} at {e.t:g} s", e.t, e.describe())
        self._publish_command(t_ns)

    def _publish_command(self, t_ns):
        from twm_msgs.msg import DriverCommand

        msg = DriverCommand()
        for k, v in self.schedule.command.items():
            setattr(msg, k, v)
        self.publish(msg, t_ns)


class Resimulation(NodeRun):
    """Replays a recorded run's commands into fresh nodes (headless stepping: the lockstep upstream) and
    records the new run: ``/twm/driver_command`` into a fresh driver and model (default), or with
    ``drive_commands=True`` ``/twm/drive_command`` into a fresh model alone. The start parameters come
    from the bag's metadata, and the recorded synchronous changes (loads, parameters, faults: the
    ``/twm/scenario/event`` topic) are made again at their times. Same inputs, same code: the same states.
    """

    def __init__(self, bag_path, *, drive_commands: bool = False, **kwargs):
        from twm_tools.bag_reader import Bag

        self.bag_path = pathlib.Path(bag_path)
        with Bag(bag_path) as bag:
            self.custom = bag.custom_data
            self.command_topic = "/twm/drive_command" if drive_commands else "/twm/driver_command"
            if self.command_topic not in bag.topics:
                raise RunError(f"{bag_path} has no {self.command_topic} to replay")
            self._commands = [(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, m)
                              for _, m in bag.decoded([self.command_topic])]
            self._changes = []
            if EVENT_TOPIC in bag.topics:
                for raw, m in bag.decoded([EVENT_TOPIC]):
                    record = json.loads(m.data)
                    if record.get("kind") in ("load", "load_torque", "model_params", "driver_params", "fault", "reset"):
                        self._changes.append((raw.log_time, record))
        self.needs_driver = not drive_commands
        if drive_commands:
            self._changes = [c for c in self._changes if c[1]["kind"] not in ("driver_params", "fault")]
        self.name = f"{self.custom.get('scenario', 'bag')}-resim"
        self.duration = (self._commands[-1][0] / 1e9) if self._commands else 0.0
        super().__init__(**kwargs)
        if self.mode != "stepping":
            raise ValueError("a resimulation runs headless (stepping): it follows the recorded stamps")
        self._next = 0
        self._next_change = 0

    def describe(self):
        return {"scenario": self.name, "source": str(self.bag_path)}

    def start_parameters(self):
        model = json.loads(self.custom.get("model_parameters") or "{}")
        driver = json.loads(self.custom.get("driver_parameters") or "null") or {}
        for key in ("mode", "step_sync", "use_sim_time", "command_sync"):
            model.pop(key, None)
            driver.pop(key, None)
        return model, driver

    def _due(self, t_ns):
        while self._next_change < len(self._changes) and self._changes[self._next_change][0] <= t_ns:
            log_time, rec = self._changes[self._next_change]
            if log_time > 0 or rec["kind"] not in ("load", "model_params", "driver_params"):  # at 0: start params
                self.apply(rec["kind"], rec["args"], t_ns, f"recorded change at {log_time / 1e9:g} s", rec.get("t"),
                           rec.get("text"))
            self._next_change += 1
        while self._next < len(self._commands) and self._commands[self._next][0] <= t_ns:
            stamp, msg = self._commands[self._next]
            self.publish(msg, stamp)
            self._next += 1

    def prime(self, t_ns):
        self._due(t_ns)

    def on_tick(self, t_ns, tau):
        self._due(t_ns)


def _scenario_text(s: Scenario) -> str:
    """The scenario file as run (the original text when it is a file, else the shipped resource)."""
    from importlib import resources

    path = pathlib.Path(s.source)
    if path.is_file():
        return path.read_text()
    resource = resources.files("twm_tools") / "scenarios" / s.source
    return resource.read_text() if resource.is_file() else yaml.safe_dump({"name": s.name})


def run(scenario: Scenario, **kwargs) -> RunResult:
    return ScenarioRunner(scenario, **kwargs).run()
