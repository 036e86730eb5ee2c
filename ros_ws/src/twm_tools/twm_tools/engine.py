"""The in-process engine: the driver logic, the motor simulator and an upstream in one process, in lockstep.

What a headless run on the ROS graph does with three processes and DDS (docs/DESIGN.md, "Time and
lockstep"), done here with plain calls, tick by tick: at each publish period t, the motor's outputs stamped
t (:class:`twm_model.runtime.MotorRuntime`) go to the driver; the upstream makes its changes due at t and
sends its DriverCommand stamped t; the driver's control update on them (the driver node's logic) answers
with its DriveCommand stamped t, and the motor integrates [t, t + Δ). The node packages' own ROS-free cores
run here in the order the graph imposes, so the states are the ones the nodes compute, bit for bit.

* :class:`Plant`: the motor and its driver, one tick at a time, each tick's messages as field mappings;
* :class:`Engine`: a :class:`~twm_tools.scenario.Scenario` on a plant, recorded into a run directory like a
  graph run's (the bag has the same topics, types and stamps; its CDR from :mod:`twm_interface.cdr`);
* :class:`Session`: a plant stepped by a script or a test, with the API of the graph harness.
"""

from __future__ import annotations

import json
import pathlib
import sys
import time
from dataclasses import dataclass, field
from types import SimpleNamespace

import yaml

from twm_driver_emu import outputs as driver_outputs
from twm_driver_emu.driver import Command, Feedback
from twm_driver_emu.interface import NODE_PARAMETERS as DRIVER_NODE_PARAMETERS
from twm_driver_emu.runtime import AUX_INPUTS
from twm_driver_emu.runtime import from_parameters as driver_runtime
from twm_interface import cdr
from twm_model import outputs
from twm_model.interface import LOAD_PARAMETERS
from twm_model.runtime import PARAMETERS
from twm_model.runtime import from_parameters as motor_runtime
from twm_tools.bag_writer import BagWriter
from twm_tools.scenario import (
    FAULTS,
    IDLE_COMMAND,
    LOAD_FIELDS,
    Scenario,
    Schedule,
    run_parameters,
    start_load,
)
from twm_tools.scenario_runner import EVENT_TOPIC, RECORDED_TOPICS, RunError, RunResult, _scenario_text, default_run_dir

#: Every topic an engine run records, with its type.
TOPICS = {**RECORDED_TOPICS, "/twm/driver_command": "twm_msgs/msg/DriverCommand",
          "/twm/load_torque": "std_msgs/msg/Float64", EVENT_TOPIC: "std_msgs/msg/String"}
DRIVER_NODE_NAME = "twm_driver"
NO_HARMONICS = {"harmonic_orders": [], "harmonic_amplitude_a": [], "harmonic_phase_a": [], "harmonic_amplitude_b": [],
                "harmonic_phase_b": []}


def _stamp(t_ns):
    return {"sec": t_ns // 1_000_000_000, "nanosec": t_ns % 1_000_000_000}


@dataclass
class Tick:
    """One publish period of a :class:`Plant`: its stamp, the motor's snapshot at it, and every message sent
    at it, in order, as (topic, fields) with the fields of the message types of :data:`TOPICS`."""

    t_ns: int
    t: float  # the stamp in seconds, as the driver node reads it (sec + 1e-9 nanosec)
    snapshot: object
    messages: list = field(default_factory=list)
    updates: list = field(default_factory=list)


class Plant:
    """The motor and its driver in this process, one tick at a time (module docstring).

    ``model_params``, ``driver_params``: the nodes' start parameters (names and meanings as on the nodes; the
    model always steps). Per tick: :meth:`outputs` (the motor's outputs at t), :meth:`feed` (the driver's
    inputs from them), the upstream's changes (:meth:`set_load`, :meth:`set_model_parameters`, ..., each
    raising RunError if refused, as a node's answer would), :meth:`upstream` (its DriverCommand),
    :meth:`answer` (the driver's updates into the motor), then :meth:`advance`.
    """

    def __init__(self, model_params, driver_params):
        model_params = {k: v for k, v in model_params.items() if k not in ("mode", "step_sync")}
        try:
            self.motor = motor_runtime({**model_params, "mode": "stepping"})
        except (ValueError, OSError) as exc:
            raise RunError(f"model: {exc}") from None
        try:
            self.driver, self.config = driver_runtime({k: v for k, v in driver_params.items() if k != "use_sim_time"})
        except (ValueError, OSError) as exc:
            raise RunError(f"driver: {exc}") from None
        self.parameters = {name: model_params.get(name, default) for name, (default, _) in PARAMETERS.items()}
        self.load = start_load(model_params)
        self.period_ns = self.motor.period_ns

    # ---- one tick ---------------------------------------------------------------------------------------
    def begin(self, t_ns):
        """:meth:`outputs` then :meth:`feed`."""
        tick = self.outputs(t_ns)
        self.feed(tick)
        return tick

    def outputs(self, t_ns):
        """A :class:`Tick` with the motor's outputs stamped ``t_ns`` (what the model node publishes)."""
        snapshot = self.motor.snapshot()
        tick = Tick(t_ns, t_ns // 1_000_000_000 + 1e-9 * (t_ns % 1_000_000_000), snapshot)
        header = {"stamp": _stamp(t_ns), "frame_id": ""}
        state, feedback = outputs.motor_state(snapshot), outputs.electrical_feedback(snapshot)
        joint, temperature = outputs.joint_state(snapshot, self.parameters["joint_name"]), outputs.temperature(snapshot)
        state["header"] = feedback["header"] = joint["header"] = header
        temperature["header"] = {"stamp": header["stamp"], "frame_id": outputs.TEMPERATURE_FRAME}
        tick.messages += [("/twm/motor_state", state), ("/twm/electrical_feedback", feedback),
                          ("/twm/joint_states", joint), ("/twm/temperature", temperature)]
        diag = self.motor.due_diagnostic(t_ns)
        if diag is not None:
            self._model_diagnostic(tick, diag)
        return tick

    def feed(self, tick):
        """The driver's inputs from the motor's outputs at the tick (feedback, temperature, encoder)."""
        feedback, temperature = tick.messages[1][1], tick.messages[3][1]
        fb = Feedback(t=tick.t, **{k: v for k, v in feedback.items() if k != "header"})
        tick.updates += self.driver.feedback(fb, expect_aux=AUX_INPUTS)  # the model publishes both
        tick.updates += self.driver.temperature(tick.t, temperature["temperature"])
        tick.updates += self.driver.encoder(tick.t, tick.snapshot.position)

    def upstream(self, tick, command, stamp_ns=None):
        """The upstream's DriverCommand (``command``: its fields but the header), stamped at the tick or at
        ``stamp_ns`` (an older command held over: the driver's command timeout sees its age)."""
        stamp_ns = tick.t_ns if stamp_ns is None else stamp_ns
        tick.messages.append(("/twm/driver_command", {"header": {"stamp": _stamp(stamp_ns), "frame_id": ""},
                                                      **command}))
        t = tick.t if stamp_ns == tick.t_ns else stamp_ns // 1_000_000_000 + 1e-9 * (stamp_ns % 1_000_000_000)
        tick.updates += self.driver.command(Command(t=t, **command))

    def finish(self, tick):
        """:meth:`answer` then :meth:`advance`."""
        self.answer(tick)
        self.advance(tick)

    def answer(self, tick):
        """The driver's updates at the tick (its DriveCommand, DriverStatus, diagnostics) into the motor."""
        header = {"stamp": _stamp(tick.t_ns), "frame_id": ""}
        for update in tick.updates:
            drive = {"header": header, **driver_outputs.drive_command(update.applied), **NO_HARMONICS}
            tick.messages.append(("/twm/drive_command", drive))
            tick.messages.append(("/twm/driver_status", {"header": header,
                                                         **driver_outputs.driver_status(update.status)}))
            if update.diagnostics:
                d = driver_outputs.diagnostic_status(update.status, DRIVER_NODE_NAME, self.config.preset)
                d["values"] = [{"key": k, "value": v} for k, v in d["values"]]
                tick.messages.append(("/diagnostics", {"header": header, "status": [d]}))
            refused = self.motor.command(tick.t_ns, tick.t_ns, drive["enable"], drive["amplitude_a"],
                                         drive["amplitude_b"], drive["frequency"], drive["phase_b"])
            if refused:
                self._model_diagnostic(tick, self.motor.event_diagnostic(tick.t_ns, force=True))
        refusals = self.driver.refusal_diagnostics(f"{self.config.preset}-driver-emu", DRIVER_NODE_NAME)
        if refusals:
            for d in refusals:
                d["values"] = [{"key": k, "value": v} for k, v in d["values"]]
            tick.messages.append(("/diagnostics", {"header": header, "status": refusals}))

    def advance(self, tick):
        """The motor's period from the tick on (with the newest drive command stamped at or before it)."""
        failed = self.motor.failed
        if self.motor.advance(tick.t_ns):
            self._model_diagnostic(tick, self.motor.event_diagnostic(tick.t_ns, force=True))
        if self.motor.failed and not failed:
            self._model_diagnostic(tick, self.motor.event_diagnostic(tick.t_ns))

    # ---- the upstream's synchronous changes ----------------------------------------------------------------
    def set_load(self, where="set_load", **fields):
        """SetLoad with the fields given (constant_torque, viscous, stiffness, spring_zero, use_topic, inertia);
        the others keep their value."""
        request = {k: self.load[k] for k in LOAD_FIELDS} | fields
        try:
            self.motor.set_load(**request)
        except ValueError as exc:
            raise RunError(f"{where}: set_load refused: {exc}") from None
        self.load = request
        # as the node: SetLoad also sets the load_* parameters (already applied)
        self.parameters.update({param: request[name] for param, name in LOAD_PARAMETERS.items()})

    def load_torque(self, value, where="load_torque"):
        refused = self.motor.load_torque(value)
        if refused:
            raise RunError(f"{where}: refused: {refused}")

    def set_model_parameters(self, values, where="model parameters"):
        reason = self.motor.check_parameters(values)
        if reason:
            raise RunError(f"{where}: rejected: {reason}")
        self.motor.set_parameters(values, self.parameters)
        self.parameters.update(values)

    def set_driver_parameters(self, values, where="driver parameters"):
        reason = self.driver.check_parameters(values)
        if reason:
            raise RunError(f"{where}: rejected: {reason}")
        settings = {k: v for k, v in values.items() if k not in DRIVER_NODE_PARAMETERS}
        if settings:
            self.config = self.config.with_overrides(settings)
            self.driver.set_config(self.config)
        self.driver.set_parameters(values)

    def inject(self, kind, active, magnitude=0.0, where="inject_fault"):
        ok, message = self.driver.inject(kind, active, magnitude)
        if not ok:
            raise RunError(f"{where}: inject_fault refused: {message}")

    def reset(self, keep_position=False):
        self.motor.reset(keep_position=keep_position)

    # ---- diagnostics ------------------------------------------------------------------------------------
    def _model_diagnostic(self, tick, diag):
        values = outputs.diagnostic_status(diag)
        values["values"] = [{"key": k, "value": v} for k, v in values["values"]]
        tick.messages.append(("/diagnostics", {"header": {"stamp": _stamp(tick.t_ns), "frame_id": ""},
                                               "status": [values]}))


class Engine:
    """Runs a :class:`~twm_tools.scenario.Scenario` on a :class:`Plant` and records it (module docstring).

    Parameters
    ----------
    scenario : Scenario
    run_dir : path, optional
        Run directory (default ``runs/<name>-<stamp>``); must not exist or be empty.
    model_params, driver_params : dict, optional
        Extra start parameters (``twm run --set``), over the scenario's.
    progress : bool
        A progress bar on stderr.
    record : bool
        Write the bag (else the run directory holds scenario.yaml and run.yaml only).
    observers : sequence of callables, optional
        Each is called with every :class:`Tick` once complete (its messages as field mappings), in order.
    """

    mode = "stepping"  # headless lockstep, as a stepping run on the graph

    def __init__(self, scenario: Scenario, *, run_dir=None, model_params=None, driver_params=None, progress=False,
                 record=True, observers=()):
        self.record = record
        self.observers = tuple(observers)
        self.scenario = scenario
        self.schedule = Schedule(scenario)
        self.run_dir = pathlib.Path(run_dir) if run_dir else default_run_dir(scenario.name)
        self.model_params, self.driver_params = run_parameters(*self.schedule.start_parameters(), model_params,
                                                               driver_params)
        self.progress = progress
        self.timings = {"driver": 0.0, "physics": 0.0, "recording": 0.0}

    def run(self) -> RunResult:
        wall_start = time.monotonic()
        if self.run_dir.exists() and any(self.run_dir.iterdir()):
            raise RunError(f"run directory {self.run_dir} exists and is not empty")
        (self.run_dir / "logs").mkdir(parents=True, exist_ok=True)
        (self.run_dir / "scenario.yaml").write_text(_scenario_text(self.scenario))
        try:
            self.plant = Plant(self.model_params, self.driver_params)
        except RunError as exc:
            raise RunError(f"{self.scenario.source}: {exc}") from None
        info = {"scenario": self.scenario.name, "source": self.scenario.source, "mode": self.mode, "runner": "engine",
                "duration_s": self.scenario.duration, "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
                "model_parameters": self.model_params, "driver_parameters": self.driver_params}
        self.bag = None
        if self.record:
            self.bag = BagWriter(self.run_dir / "bag", custom_data={
                "scenario": self.scenario.name, "source": self.scenario.source, "mode": self.mode,
                "runner": "engine", "preset": str(self.model_params.get("preset")),
                "model_parameters": json.dumps(self.model_params), "driver_parameters": json.dumps(self.driver_params)})
            self.encoders = {topic: cdr.encoder(type_name) for topic, type_name in TOPICS.items()}
        ticks = 0
        try:
            ticks = self._loop()
        finally:
            if self.bag is not None:
                self.bag.close()
        wall = time.monotonic() - wall_start
        messages = self.bag.message_count if self.bag is not None else 0
        info.update(wall_time_s=round(wall, 3), ticks=ticks, messages=messages,
                    timings_s={k: round(v, 3) for k, v in self.timings.items()},
                    finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
        (self.run_dir / "run.yaml").write_text(yaml.safe_dump(info, sort_keys=False))
        return RunResult(self.run_dir, self.run_dir / "bag" if self.record else None, self.scenario.name, self.mode,
                         ticks and (ticks - 1) * self.plant.period_ns * 1e-9, wall, ticks, messages, -1)

    def _loop(self):
        plant, schedule = self.plant, self.schedule
        n = int(round(self.scenario.duration * 1e9 / plant.period_ns))
        clock = time.perf_counter  # 0.2 us a call (thread_time is a 3.5 us system call here, 4 a tick)
        bar = self._bar()
        try:
            for k in range(n + 1):
                t_ns = k * plant.period_ns
                c0 = clock()
                tick = plant.outputs(t_ns)
                c1 = clock()
                plant.feed(tick)
                for e in (schedule.first() if k == 0 else schedule.due(t_ns / 1e9)):
                    self._apply(tick, e, f"scenario step {e.step} at {e.t:g} s")
                if k == 0:  # after the changes of t = 0, as on the graph
                    self._event(tick, {"t": 0.0, "kind": "start", "args": {"mode": self.mode},
                                       "text": f"start: {self.scenario.name}"})
                plant.upstream(tick, dict(schedule.command))
                plant.answer(tick)
                c2 = clock()
                if k < n:
                    plant.advance(tick)
                c3 = clock()
                if self.bag is not None:
                    for topic, values in tick.messages:
                        if topic not in self.bag.topics:  # as a recorder, a topic with its first message
                            self.bag.add_topic(topic, TOPICS[topic])
                        self.bag.write(topic, self.encoders[topic](values), t_ns)
                for observe in self.observers:
                    observe(tick)
                c4 = clock()
                self.timings["physics"] += c1 - c0 + c3 - c2
                self.timings["driver"] += c2 - c1
                self.timings["recording"] += c4 - c3
                if k % 100 == 0:
                    bar.n = round(t_ns / 1e9, 2)
                    bar.refresh()
            end = n * plant.period_ns
            if self.bag is not None:
                self.bag.write(EVENT_TOPIC, self.encoders[EVENT_TOPIC]({"data": json.dumps(
                    {"t": end / 1e9, "kind": "end", "args": {}, "text": f"end: t={end / 1e9:g} s"})}), end)
        finally:
            bar.n = round(self.scenario.duration, 2)
            bar.close()
        return n + 1

    def _apply(self, tick, e, where):
        kind, args, plant = e.kind, e.args, self.plant
        if kind == "load":
            plant.set_load(where, **args)
        elif kind == "load_torque":
            plant.load_torque(args["value"], where)
            tick.messages.append(("/twm/load_torque", {"data": float(args["value"])}))
        elif kind == "model_params":
            plant.set_model_parameters(args, where)
        elif kind == "driver_params":
            plant.set_driver_parameters(args, where)
        elif kind == "fault":
            plant.inject(FAULTS[args["name"]], args["active"], args["magnitude"], where)
        elif kind == "reset":
            plant.reset(keep_position=args["keep_position"])
        self._event(tick, {"t": e.t, "kind": kind, "args": args, "text": e.describe()})

    def _event(self, tick, record):
        tick.messages.append((EVENT_TOPIC, {"data": json.dumps(record)}))

    def _bar(self):
        from tqdm import tqdm

        return tqdm(total=round(self.scenario.duration, 2), unit="s", disable=not self.progress, file=sys.stderr,
                    desc=f"{self.scenario.name} (engine)",
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s motor time [{elapsed}<{remaining}]")


@dataclass
class Sample:
    """What was sent at one tick t [s]: the messages as namespaces with their fields (``state``: MotorState,
    ``feedback``: ElectricalFeedback, ``status``: DriverStatus, ``drive``: DriveCommand)."""

    t: float
    state: SimpleNamespace = None
    feedback: SimpleNamespace = None
    status: SimpleNamespace = None
    drive: SimpleNamespace = None


SAMPLE_FIELDS = {"/twm/motor_state": "state", "/twm/electrical_feedback": "feedback", "/twm/driver_status": "status",
                 "/twm/drive_command": "drive"}


class Session:
    """A :class:`Plant` stepped by a script or a test: the upstream here is the caller.

    The API is that of the graph harness (``tests/driver_model_graph.py``): :meth:`set_command` sets fields of
    the DriverCommand sent every tick, :meth:`run` steps to a time with actions due on the way, the
    synchronous changes are methods, and :meth:`series` returns what was sent, tick by tick.
    """

    def __init__(self, model_params=None, driver_params=None):
        model, driver = run_parameters(model_params or {}, driver_params or {})
        self.plant = Plant(model, driver)
        self.command = SimpleNamespace(**IDLE_COMMAND)
        self.samples = {}  # stamp ns -> Sample
        self.next_ns = 0
        self.diagnostics = []  # (t [s], DiagnosticStatus fields)

    def set_command(self, **fields):
        for k, v in fields.items():
            setattr(self.command, k, v)

    def run(self, until, actions=()):
        """Step to simulated time ``until`` [s]; ``actions``: [(t, callable(session))], each made at the first
        tick at or after t, before that tick's command."""
        actions = sorted(actions, key=lambda a: a[0])
        plant = self.plant
        while True:
            t_ns = self.next_ns
            tick = plant.begin(t_ns)
            while actions and actions[0][0] <= t_ns * 1e-9 + 1e-9:
                actions.pop(0)[1](self)
            plant.upstream(tick, dict(vars(self.command)))
            last = t_ns * 1e-9 >= until - 1e-9
            plant.finish(tick)  # the graph's model has integrated past ``until`` too when run() returns
            self._keep(tick)
            self.next_ns = t_ns + plant.period_ns
            if last:
                break

    def _keep(self, tick):
        s = self.samples.setdefault(tick.t_ns, Sample(tick.t_ns * 1e-9))
        for topic, values in tick.messages:
            if topic in SAMPLE_FIELDS:
                setattr(s, SAMPLE_FIELDS[topic], SimpleNamespace(**values))
            elif topic == "/diagnostics":
                self.diagnostics += [(tick.t_ns * 1e-9, status) for status in values["status"]]

    def series(self, t0=-float("inf"), t1=float("inf")):
        """Samples with motor state, feedback and driver status, in time order, t0 <= t <= t1."""
        return [s for _, s in sorted(self.samples.items())
                if t0 - 1e-9 <= s.t <= t1 + 1e-9 and s.state is not None and s.status is not None
                and s.feedback is not None]

    # synchronous changes, as the graph harness's (each fails loudly if refused)
    def inject_fault(self, fault, active=True, magnitude=0.0):
        self.plant.inject(fault, active, magnitude)

    def set_model_parameters(self, **params):
        self.plant.set_model_parameters(params)

    def set_driver_parameters(self, **params):
        self.plant.set_driver_parameters(params)

    def set_load(self, **fields):
        self.plant.set_load(**fields)

    def reset(self, keep_position=False):
        self.plant.reset(keep_position)

    def close(self):
        pass


def run(scenario: Scenario, **kwargs) -> RunResult:
    return Engine(scenario, **kwargs).run()
