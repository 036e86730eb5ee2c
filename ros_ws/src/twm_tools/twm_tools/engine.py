"""The in-process engine: a scenario's steps, the driver logic and the motor simulator in one process, in lockstep.

What a headless ``twm run`` on the graph does with three processes and DDS (docs/DESIGN.md, "Time and
lockstep"), done here with plain calls, tick by tick, with no middleware: at each publish period t the
motor's outputs stamped t (:class:`twm_model.runtime.MotorRuntime`), the scenario steps due at t and the
upstream's DriverCommand stamped t (:class:`twm_tools.scenario.Schedule`), the driver's control update on
them (the driver node's logic), its DriveCommand stamped t into the motor, which then integrates [t, t + Δ).
The node packages' own ROS-free cores run here, in the order the graph imposes, so the states are the same
as on the graph bit for bit; the bag has the same topics, types and stamps (its CDR from
:mod:`twm_tools.cdr`), and the run directory the same layout.
"""

from __future__ import annotations

import json
import pathlib
import sys
import time

import yaml

from twm_driver_emu.driver import Command, Driver, Feedback, load_config
from twm_driver_emu.lockstep import LockstepGate
from twm_driver_emu.node import NODE_PARAMETERS, _value_text
from twm_model import outputs
from twm_model.runtime import PARAMETERS, check_parameters, from_parameters
from twm_tools import cdr
from twm_tools.bag_writer import BagWriter
from twm_tools.scenario import FAULTS, LOAD_FIELDS, Scenario, Schedule, run_parameters, start_load
from twm_tools.scenario_runner import (
    EVENT_TOPIC,
    RECORDED_TOPICS,
    RunError,
    RunResult,
    _scenario_text,
    default_run_dir,
)

TOPICS = {**RECORDED_TOPICS, "/twm/driver_command": "twm_msgs/msg/DriverCommand",
          "/twm/load_torque": "std_msgs/msg/Float64", EVENT_TOPIC: "std_msgs/msg/String"}
DRIVER_NODE_NAME = "twm_driver"


def _stamp(t_ns):
    return {"sec": t_ns // 1_000_000_000, "nanosec": t_ns % 1_000_000_000}


class _DriverSide:
    """The driver node's logic between its messages, as the node runs it in a lockstep run."""

    def __init__(self, params):
        params = dict(params)
        node = {name: params.pop(name, default) for name, (default, _, _) in NODE_PARAMETERS.items()}
        base = load_config(node["preset"], node["rotor"])
        unknown = sorted(set(params) - set(base.flat()) - {"use_sim_time", "command_sync"})
        if unknown:
            raise RunError(f"unknown driver parameter(s) {', '.join(unknown)}")
        self.config = base.with_overrides({k: v for k, v in params.items() if k in base.flat()})
        self.node = node
        self.driver = Driver(self.config, encoder=node["encoder"], command_timeout=node["command_timeout"],
                             seed=node["noise_seed"])
        self.gate = LockstepGate(True, aux_names=("encoder", "temperature"))
        self.encoder_buffer, self.temperature_buffer = [], []
        self.last_output = None
        self.last_diag = None

    def set_parameters(self, values, where):
        keys = set(self.config.flat())
        try:
            self.config = self.config.with_overrides({k: v for k, v in values.items() if k in keys})
        except (KeyError, TypeError, ValueError) as exc:
            raise RunError(f"{where}: rejected: {exc}") from None
        self.driver.apply_config(self.config)
        for name, value in values.items():
            if name in keys:
                continue
            if name not in NODE_PARAMETERS or NODE_PARAMETERS[name][2]:
                raise RunError(f"{where}: rejected: {name} is not a settable driver parameter")
            self.node[name] = value
            if name == "encoder":
                self.driver.encoder_enabled = bool(value)
            elif name == "command_timeout":
                self.driver.command_timeout = float(value)

    def command(self, t, fields):
        self.driver.command(Command(t=t, **fields))
        return self._process(self.gate.offer_command(t))

    def temperature(self, t, celsius):
        self.temperature_buffer.append((t, celsius))
        return self._process(self.gate.offer_aux("temperature", t))

    def encoder(self, t, position):
        if not self.driver.encoder_enabled:
            return []
        self.encoder_buffer.append((t, position))
        return self._process(self.gate.offer_aux("encoder", t))

    def feedback(self, t, terminals):
        if self.gate.last_t is None:
            self.gate.expect(["temperature"] + (["encoder"] if self.driver.encoder_enabled else []))
        return self._process(self.gate.offer_feedback(t, (t, terminals)))

    def _process(self, ready):
        return [self._update(*payload) for payload in ready]

    def _update(self, t, terminals):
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
        applied, status = self.driver.update(Feedback(t=t, **terminals))
        key = (status.state, status.fault_flags, status.level, tuple(n.split(":")[0] for n in status.notes))
        period = self.node["diagnostics_period"]
        due = (self.last_diag is None or key != self.last_diag[0]
               or (period > 0.0 and status.t - self.last_diag[1] >= period - 1e-9))
        if due:
            self.last_diag = (key, status.t)
        return applied, status, due


class Engine:
    """Runs a :class:`~twm_tools.scenario.Scenario` in this process and records it (module docstring).

    Parameters
    ----------
    scenario : Scenario
    run_dir : path, optional
        Run directory (default ``runs/<name>-<stamp>``); must not exist or be empty.
    model_params, driver_params : dict, optional
        Extra start parameters (``twm run --set``), over the scenario's.
    progress : bool
        A progress bar on stderr.
    """

    mode = "stepping"  # headless lockstep, as a stepping run on the graph

    def __init__(self, scenario: Scenario, *, run_dir=None, model_params=None, driver_params=None, progress=False):
        self.scenario = scenario
        self.schedule = Schedule(scenario)
        self.run_dir = pathlib.Path(run_dir) if run_dir else default_run_dir(scenario.name)
        self.model_params, self.driver_params = run_parameters(*self.schedule.start_parameters(), model_params,
                                                               driver_params)
        self.progress = progress
        self.timings = {"driver": 0.0, "physics": 0.0, "recording": 0.0}

    # ---- the run ----------------------------------------------------------------------------------------
    def run(self) -> RunResult:
        wall_start = time.monotonic()
        if self.run_dir.exists() and any(self.run_dir.iterdir()):
            raise RunError(f"run directory {self.run_dir} exists and is not empty")
        (self.run_dir / "logs").mkdir(parents=True, exist_ok=True)
        (self.run_dir / "scenario.yaml").write_text(_scenario_text(self.scenario))
        model_params = {k: v for k, v in self.model_params.items() if k not in ("mode", "step_sync")}
        try:
            self.motor = from_parameters({**model_params, "mode": "stepping"})
        except ValueError as exc:
            raise RunError(f"{self.scenario.source}: model: {exc}") from None
        self.driver = _DriverSide({k: v for k, v in self.driver_params.items() if k not in ("use_sim_time",
                                                                                          "command_sync")})
        self.parameters = {name: self.model_params.get(name, default) for name, (default, _) in PARAMETERS.items()}
        self.load = start_load(self.model_params)
        info = {"scenario": self.scenario.name, "source": self.scenario.source, "mode": self.mode, "runner": "engine",
                "duration_s": self.scenario.duration, "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
                "model_parameters": self.model_params, "driver_parameters": self.driver_params}
        self.bag = BagWriter(self.run_dir / "bag", custom_data={
            "scenario": self.scenario.name, "source": self.scenario.source, "mode": self.mode, "runner": "engine",
            "preset": str(self.model_params.get("preset")), "model_parameters": json.dumps(self.model_params),
            "driver_parameters": json.dumps(self.driver_params)})
        self.encoders = {}
        for topic, type_name in TOPICS.items():
            self.bag.add_topic(topic, type_name)
            self.encoders[topic] = cdr.encoder(type_name)
        ticks = 0
        try:
            ticks = self._loop()
        finally:
            self.bag.close()
        wall = time.monotonic() - wall_start
        info.update(wall_time_s=round(wall, 3), ticks=ticks, messages=self.bag.message_count,
                    timings_s={k: round(v, 3) for k, v in self.timings.items()},
                    finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
        (self.run_dir / "run.yaml").write_text(yaml.safe_dump(info, sort_keys=False))
        return RunResult(self.run_dir, self.run_dir / "bag", self.scenario.name, self.mode,
                         ticks and (ticks - 1) * self.motor.period_ns * 1e-9, wall, ticks, self.bag.message_count, -1)

    def _loop(self):
        motor, driver, schedule = self.motor, self.driver, self.schedule
        period_ns = motor.period_ns
        n = int(round(self.scenario.duration * 1e9 / period_ns))
        clock = time.thread_time  # CPU time of this thread: the split stays meaningful on a busy machine
        bar = self._bar()
        try:
            for k in range(n + 1):
                t_ns = k * period_ns
                t = t_ns // 1_000_000_000 + 1e-9 * (t_ns % 1_000_000_000)  # the driver node's stamp_seconds
                tau = t_ns / 1e9
                c0 = clock()
                snapshot = motor.sim.snapshot()
                c1 = clock()
                header = {"stamp": _stamp(t_ns), "frame_id": ""}
                terminals = outputs.electrical_feedback(snapshot)
                temperature = outputs.temperature(snapshot)
                self._write("/twm/motor_state", t_ns, {"header": header, **outputs.motor_state(snapshot)})
                self._write("/twm/electrical_feedback", t_ns, {"header": header, **terminals})
                self._write("/twm/joint_states", t_ns,
                            {"header": header, **outputs.joint_state(snapshot, self.parameters["joint_name"])})
                self._write("/twm/temperature", t_ns, {"header": {"stamp": header["stamp"], "frame_id":
                                                                  outputs.TEMPERATURE_FRAME}, **temperature})
                diag = motor.due_diagnostic(t_ns)
                if diag is not None:
                    self._model_diagnostic(t_ns, diag)
                c2 = clock()
                updates = driver.feedback(t, terminals)
                updates += driver.temperature(t, temperature["temperature"])
                updates += driver.encoder(t, snapshot.position)
                c3 = clock()
                for e in (schedule.first() if k == 0 else schedule.due(tau)):
                    self._apply(e, t_ns, f"scenario step {e.step} at {e.t:g} s")
                if k == 0:  # after the changes of t = 0, as on the graph
                    self._event(0, {"t": 0.0, "kind": "start", "args": {"mode": self.mode},
                                    "text": f"start: {self.scenario.name}"})
                command = dict(schedule.command)
                self._write("/twm/driver_command", t_ns, {"header": header, **command})
                c4 = clock()
                updates += driver.command(t, command)
                c5 = clock()
                for applied, status, diag_due in updates:
                    self._driver_outputs(t_ns, header, applied, status, diag_due)
                c6 = clock()
                self.timings["physics"] += c1 - c0
                self.timings["recording"] += (c2 - c1) + (c4 - c3) + (c6 - c5)
                self.timings["driver"] += (c3 - c2) + (c5 - c4)
                if k == n:
                    break
                c7 = clock()
                if motor.advance(t_ns):
                    self._model_diagnostic(t_ns, motor.event_diagnostic(t_ns, force=True))
                self.timings["physics"] += clock() - c7
                if k % 100 == 0:
                    bar.n = round(tau, 2)
                    bar.refresh()
            self._event(n * period_ns, {"t": n * period_ns / 1e9, "kind": "end", "args": {},
                                        "text": f"end: t={n * period_ns / 1e9:g} s"})
        finally:
            bar.n = round(self.scenario.duration, 2)
            bar.close()
        return n + 1

    # ---- what the upstream does -----------------------------------------------------------------------------
    def _apply(self, e, t_ns, where):
        kind, args, motor = e.kind, e.args, self.motor
        if kind == "load":
            self.load.update(args)
            request = {k: self.load[k] for k in LOAD_FIELDS}
            try:
                motor.set_load(constant=request["constant_torque"], viscous=request["viscous"],
                               stiffness=request["stiffness"], spring_zero=request["spring_zero"],
                               use_external=request["use_topic"], inertia=request["inertia"])
            except ValueError as exc:
                raise RunError(f"{where}: set_load refused: {exc}") from None
            self._set_model({"load_constant_torque": float(request["constant_torque"]),
                             "load_viscous": float(request["viscous"]), "load_stiffness": float(request["stiffness"]),
                             "load_spring_zero": float(request["spring_zero"]),
                             "load_use_topic": bool(request["use_topic"]), "load_inertia": float(request["inertia"])},
                            where)
        elif kind == "load_torque":
            motor.load_torque(float(args["value"]))
            self._write("/twm/load_torque", t_ns, {"data": float(args["value"])})
        elif kind == "model_params":
            self._set_model(args, where)
        elif kind == "driver_params":
            self.driver.set_parameters(args, where)
        elif kind == "fault":
            ok, message = self.driver.driver.inject(FAULTS[args["name"]], args["active"], float(args["magnitude"]))
            if not ok:
                raise RunError(f"{where}: inject_fault refused: {message}")
        elif kind == "reset":
            motor.reset(keep_position=args["keep_position"])
        self._event(t_ns, {"t": e.t, "kind": kind, "args": args, "text": e.describe()})

    def _set_model(self, values, where):
        unknown = [k for k in values if k not in self.parameters]
        reason = f"parameter {unknown[0]} is not declared" if unknown else check_parameters(values)
        if reason:
            raise RunError(f"{where}: rejected: {reason}")
        self.motor.set_parameters(values, self.parameters)
        self.parameters.update(values)

    # ---- recording --------------------------------------------------------------------------------------
    def _write(self, topic, t_ns, values):
        self.bag.write(topic, self.encoders[topic](values), t_ns)

    def _event(self, t_ns, record):
        self._write(EVENT_TOPIC, t_ns, {"data": json.dumps(record)})

    def _model_diagnostic(self, t_ns, diag):
        values = outputs.diagnostic_status(diag)
        values["values"] = [{"key": k, "value": v} for k, v in values["values"]]
        self._write("/diagnostics", t_ns, {"header": {"stamp": _stamp(t_ns), "frame_id": ""}, "status": [values]})

    def _driver_outputs(self, t_ns, header, applied, status, diag_due):
        self._write("/twm/drive_command", t_ns, {
            "header": header, "enable": bool(applied.enable), "amplitude_a": float(applied.amplitude_a),
            "amplitude_b": float(applied.amplitude_b), "frequency": float(applied.frequency),
            "phase_b": float(applied.phase_b), "harmonic_orders": [], "harmonic_amplitude_a": [],
            "harmonic_phase_a": [], "harmonic_amplitude_b": [], "harmonic_phase_b": []})
        self._write("/twm/driver_status", t_ns, {
            "header": header, "state": int(status.state), "state_name": status.state_name,
            "tracking_mode": int(status.tracking_mode), "speed_mode": int(status.speed_mode),
            **{name: float(getattr(status, name)) for name in (
                "frequency", "amplitude_a", "amplitude_b", "phase_b", "speed_setpoint", "speed_measured",
                "sensor_amplitude_target", "sensor_amplitude", "sensor_phase", "resonance_estimate",
                "frequency_floor", "supply_voltage", "supply_current", "motor_temperature")},
            "fault_flags": int(status.fault_flags), "active_faults": list(status.active_faults)})
        enabled = applied.enable
        self.motor.command(t_ns, t_ns, enabled, float(applied.amplitude_a), float(applied.amplitude_b),
                           float(applied.frequency), float(applied.phase_b))
        if diag_due:
            values = {
                "state": status.state_name, "frequency": status.frequency, "amplitude_a": status.amplitude_a,
                "amplitude_b": status.amplitude_b, "phase_b": status.phase_b, "frequency_floor": status.frequency_floor,
                "resonance_estimate": status.resonance_estimate, "sensor_amplitude": status.sensor_amplitude,
                "sensor_amplitude_target": status.sensor_amplitude_target, "supply_voltage": status.supply_voltage,
                "supply_current": status.supply_current, "motor_temperature": status.motor_temperature,
                "active_faults": ",".join(status.active_faults), **status.values,
            }
            self._write("/diagnostics", t_ns, {"header": header, "status": [{
                "level": bytes([status.level]), "name": f"{DRIVER_NODE_NAME}: driver", "message": status.message,
                "hardware_id": f"{self.driver.config.preset}-driver-emu",
                "values": [{"key": k, "value": _value_text(v)} for k, v in values.items()]}]})

    def _bar(self):
        from tqdm import tqdm

        return tqdm(total=round(self.scenario.duration, 2), unit="s", disable=not self.progress, file=sys.stderr,
                    desc=f"{self.scenario.name} (engine)",
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s motor time [{elapsed}<{remaining}]")


def run(scenario: Scenario, **kwargs) -> RunResult:
    return Engine(scenario, **kwargs).run()

