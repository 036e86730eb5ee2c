"""Scenarios: YAML files of timed steps, compiled to a timeline of events, and the runner that plays them
against the real model and driver nodes (see ``scenario_runner.py``).

A scenario file (``twm_tools/scenarios/<name>.yaml``, or any path)::

    schema: twm-scenario/1
    name: speed_load_step
    description: ...
    duration: 12.0                # [s] of motor time; default: where the last step ends
    model:                        # twm_model parameters at start (docs/DESIGN.md), e.g.
      preset: usr60
      ambient_temperature: 22.0
    driver:                       # twm_driver parameters at start
      preset: usr60
    steps:                        # in order; each at the current scenario time, which `at`/`wait` move
      - {enable: true, speed: 8.0}          # DriverCommand fields
      - {wait: 3.0}
      - {load: {constant_torque: 0.2}}      # SetLoad (fields not given keep their current value)
      - {at: 9.0, ambient: 30.0, cooling: forced_air}
      - {fault: {inject: supply_sag, magnitude: 0.3}, wait: 1.0}
      - {fault: {clear: supply_sag}}

Step keys (several may share a step; they apply at the step's time, in the order listed below):

=====================  ====================================================================================
``at``                 absolute scenario time [s] of the step (not earlier than the current time)
``enable``             DriverCommand.enable (bool)
``direction``          +1 / -1
``speed``              speed setpoint [rad/s]; a negative value also sets direction -1
``tracking``           amplitude_hold | phase_lock | fixed_frequency
``speed_mode``         open_loop | via_frequency | via_phase | via_amplitude
``fixed_frequency``    [Hz] for tracking fixed_frequency
``load``               {constant_torque, viscous, stiffness, spring_zero, use_topic, inertia}: SetLoad service
``load_torque``        [N m] published on /twm/load_torque (used when load.use_topic is true)
``ambient``            model parameter ambient_temperature [degC]
``cooling``            natural | forced_air (model parameter cooling)
``cooling_air``        model parameter cooling_air_temperature [degC]
``fault``              {inject: NAME, magnitude: x} or {clear: NAME}; NAME: sensor_disconnected,
                       sensor_noisy, supply_sag, phase_lost, amplifier_fault (InjectFault service)
``reset``              {keep_position: bool} or true: Reset service
``model_params``       {name: value}: any other model parameters
``driver_params``      {name: value}: driver parameters
``note``               text written to the run's event log
``wait``               advance the scenario time by this many seconds after the step
=====================  ====================================================================================
"""

from __future__ import annotations

import dataclasses
import difflib
import pathlib
from importlib import resources
from typing import Any

import yaml

from twm_driver_emu.driver.constants import Injection, SpeedMode, TrackingMode

SCHEMA = "twm-scenario/1"

#: Scenario names of DriverCommand's tracking and speed modes and InjectFault's faults -> their codes.
TRACKING = {mode.name.lower(): int(mode) for mode in TrackingMode}
SPEED_MODES = {mode.name.lower(): int(mode) for mode in SpeedMode}
FAULTS = {fault.name.lower(): int(fault) for fault in Injection}
COOLING = ("natural", "forced_air")
LOAD_FIELDS = ("constant_torque", "viscous", "stiffness", "spring_zero", "use_topic", "inertia")
# model parameters holding the load at start, by SetLoad field
LOAD_PARAMS = {
    "constant_torque": "load_constant_torque", "viscous": "load_viscous", "stiffness": "load_stiffness",
    "spring_zero": "load_spring_zero", "use_topic": "load_use_topic", "inertia": "load_inertia",
}
STEP_KEYS = (
    "at", "enable", "direction", "speed", "tracking", "speed_mode", "fixed_frequency", "load", "load_torque",
    "ambient", "cooling", "cooling_air", "fault", "reset", "model_params", "driver_params", "note", "wait",
)
TOP_KEYS = ("schema", "name", "description", "duration", "model", "driver", "record", "steps")


class ScenarioError(ValueError):
    """A scenario file that is invalid; the message names the file, step and field."""


@dataclasses.dataclass(frozen=True)
class Event:
    """One action of a scenario at scenario time ``t`` [s]; ``index`` keeps the file order for equal times."""

    t: float
    index: int
    kind: str  # command | load | load_torque | model_params | driver_params | fault | reset | note
    args: dict
    step: int  # 0-based step number in the file

    def describe(self) -> str:
        if self.kind == "command":
            return "command " + ", ".join(f"{k}={v}" for k, v in self.args.items())
        if self.kind == "fault":
            verb = "inject" if self.args["active"] else "clear"
            mag = f" magnitude {self.args['magnitude']:g}" if self.args["active"] else ""
            return f"fault {verb} {self.args['name']}{mag}"
        if self.kind == "note":
            return f"note: {self.args['text']}"
        return f"{self.kind} " + ", ".join(f"{k}={v}" for k, v in self.args.items())


@dataclasses.dataclass
class Scenario:
    name: str
    description: str
    duration: float
    model: dict
    driver: dict
    record: dict
    events: list
    source: str  # file path or package resource name

    def events_between(self, t0: float, t1: float):
        """Events with t0 < t <= t1 (file order for equal times)."""
        return [e for e in self.events if t0 < e.t <= t1]

    def summary(self) -> str:
        lines = [f"{self.name}: {self.description}".rstrip(": "), f"  duration {self.duration:g} s"]
        lines += [f"  t={e.t:8.3f} s  {e.describe()}" for e in self.events]
        return "\n".join(lines)


#: DriverCommand fields before the first command step.
IDLE_COMMAND = {"enable": False, "direction": 1, "speed_setpoint": 0.0, "tracking_mode": 0, "speed_mode": 0,
                "fixed_frequency": 0.0}


class Schedule:
    """What a scenario does, and when, for any runner (the nodes on a graph, or the in-process engine).

    Changes due at t = 0 become start parameters (:meth:`start_parameters`), except faults, notes and load
    torques, which :meth:`first` returns for the first tick; :meth:`due` returns, tick by tick, the steps due
    up to scenario time ``tau``. Command steps update :attr:`command`, the DriverCommand the upstream sends
    every tick.
    """

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.command = dict(IDLE_COMMAND)
        self._first = []
        self._later = [e for e in scenario.events if e.t > 0.0]

    def start_parameters(self):
        """(model parameters, driver parameters) at start: the scenario's, with the changes due at t = 0."""
        model, driver = dict(self.scenario.model), dict(self.scenario.driver)
        self.command = dict(IDLE_COMMAND)
        self._first = []
        for e in self.scenario.events:
            if e.t > 0.0:
                break
            if e.kind == "command":
                self.command.update(e.args)
            elif e.kind == "load":
                model.update({LOAD_PARAMS[k]: v for k, v in e.args.items()})
            elif e.kind == "model_params":
                model.update(e.args)
            elif e.kind == "driver_params":
                driver.update(e.args)
            elif e.kind in ("fault", "note", "load_torque"):
                self._first.append(e)  # (a reset at 0 is a no-op: the model starts at rest)
        return model, driver

    def first(self):
        """The changes of t = 0 that are not start parameters (faults, notes, load torques), in file order."""
        return list(self._first)

    def due(self, tau):
        """The steps due at scenario time ``tau`` [s] not returned before, in order."""
        out = []
        while self._later and self._later[0].t <= tau + 1e-9:
            e = self._later.pop(0)
            if e.kind == "command":
                self.command.update(e.args)
            out.append(e)
        return out


def run_parameters(model, driver, model_extra=None, driver_extra=None):
    """Start parameters of a run: the preset defaults (usr60; the driver's follows the model's), the given
    ones, then the extra ones (``twm run --set``)."""
    model = {"preset": "usr60", **model, **(model_extra or {})}
    return model, {"preset": model["preset"], **driver, **(driver_extra or {})}


def start_load(model_params):
    """The SetLoad request the model's start parameters amount to (a load step changes some of its fields)."""
    return {f: model_params.get(p, False if f == "use_topic" else 0.0) for f, p in LOAD_PARAMS.items()}


def _err(where: str, text: str):
    raise ScenarioError(f"{where}: {text}")


def _unknown(where, key, allowed):
    hint = difflib.get_close_matches(str(key), allowed, n=1)
    _err(where, f"unknown key {key!r}" + (f" (did you mean {hint[0]!r}?)" if hint else f"; allowed: {', '.join(allowed)}"))


def _number(where, value, *, minimum=None, integer=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _err(where, f"must be a number, got {value!r}")
    if integer and int(value) != value:
        _err(where, f"must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        _err(where, f"must be >= {minimum}, got {value!r}")
    return int(value) if integer else float(value)


def _bool(where, value):
    if not isinstance(value, bool):
        _err(where, f"must be true or false, got {value!r}")
    return value


def _choice(where, value, choices):
    if value not in choices:
        _err(where, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def _mapping(where, value):
    if not isinstance(value, dict):
        _err(where, f"must be a mapping, got {type(value).__name__}")
    return value


def _params(where, value):
    value = _mapping(where, value)
    for k, v in value.items():
        if not isinstance(k, str) or not isinstance(v, (bool, int, float, str)):
            _err(f"{where}.{k}", f"a parameter value must be a bool, number or string, got {v!r}")
    return dict(value)


def parse(data: Any, source: str = "<scenario>") -> Scenario:
    """Validate a loaded YAML document and compile it into a timeline of events."""
    top = _mapping(source, data)
    for key in top:
        if key not in TOP_KEYS:
            _unknown(source, key, TOP_KEYS)
    if top.get("schema") != SCHEMA:
        _err(f"{source}.schema", f"must be {SCHEMA!r}, got {top.get('schema')!r}")
    name = top.get("name")
    if not isinstance(name, str) or not name.strip() or any(c in name for c in "/\\ "):
        _err(f"{source}.name", f"must be a non-empty word (used in run directory names), got {name!r}")
    model = _params(f"{source}.model", top.get("model") or {})
    driver = _params(f"{source}.driver", top.get("driver") or {})
    record = _mapping(f"{source}.record", top.get("record") or {})
    steps = top.get("steps")
    if not isinstance(steps, list) or not steps:
        _err(f"{source}.steps", "must be a non-empty list of steps")
    t = 0.0
    events: list[Event] = []

    def add(kind, args, step):
        events.append(Event(t, len(events), kind, args, step))

    for i, raw in enumerate(steps):
        where = f"{source}.steps[{i}]"
        step = _mapping(where, raw)
        for key in step:
            if key not in STEP_KEYS:
                _unknown(where, key, STEP_KEYS)
        if "at" in step:
            at = _number(f"{where}.at", step["at"], minimum=0.0)
            if at < t - 1e-12:
                _err(f"{where}.at", f"{at:g} s is before the current scenario time {t:g} s (steps are in order)")
            t = at
        command = {}
        if "enable" in step:
            command["enable"] = _bool(f"{where}.enable", step["enable"])
        if "speed" in step:
            speed = _number(f"{where}.speed", step["speed"])
            command["speed_setpoint"] = abs(speed)
            if speed < 0:
                command["direction"] = -1
        if "direction" in step:
            direction = _number(f"{where}.direction", step["direction"], integer=True)
            if direction not in (-1, 1):
                _err(f"{where}.direction", f"must be 1 or -1, got {direction}")
            if command.get("direction", direction) != direction:
                _err(f"{where}.direction", "contradicts the sign of speed")
            command["direction"] = direction
        if "tracking" in step:
            command["tracking_mode"] = TRACKING[_choice(f"{where}.tracking", step["tracking"], list(TRACKING))]
        if "speed_mode" in step:
            command["speed_mode"] = SPEED_MODES[_choice(f"{where}.speed_mode", step["speed_mode"], list(SPEED_MODES))]
        if "fixed_frequency" in step:
            command["fixed_frequency"] = _number(f"{where}.fixed_frequency", step["fixed_frequency"], minimum=0.0)
        if command:
            add("command", command, i)
        if "load" in step:
            load = _mapping(f"{where}.load", step["load"])
            args = {}
            for key, value in load.items():
                if key not in LOAD_FIELDS:
                    _unknown(f"{where}.load", key, LOAD_FIELDS)
                if key == "use_topic":
                    args[key] = _bool(f"{where}.load.use_topic", value)
                else:
                    minimum = 0.0 if key in ("viscous", "stiffness", "inertia") else None
                    args[key] = _number(f"{where}.load.{key}", value, minimum=minimum)
            if not args:
                _err(f"{where}.load", "give at least one of " + ", ".join(LOAD_FIELDS))
            add("load", args, i)
        if "load_torque" in step:
            add("load_torque", {"value": _number(f"{where}.load_torque", step["load_torque"])}, i)
        params = {}
        if "ambient" in step:
            params["ambient_temperature"] = _number(f"{where}.ambient", step["ambient"], minimum=-273.15)
        if "cooling" in step:
            params["cooling"] = _choice(f"{where}.cooling", step["cooling"], COOLING)
        if "cooling_air" in step:
            params["cooling_air_temperature"] = _number(f"{where}.cooling_air", step["cooling_air"], minimum=-273.15)
        if "model_params" in step:
            params.update(_params(f"{where}.model_params", step["model_params"]))
        if params:
            add("model_params", params, i)
        if "driver_params" in step:
            add("driver_params", _params(f"{where}.driver_params", step["driver_params"]), i)
        if "fault" in step:
            fault = _mapping(f"{where}.fault", step["fault"])
            keys = set(fault)
            if keys == {"clear"}:
                add("fault", {"name": _choice(f"{where}.fault.clear", fault["clear"], list(FAULTS)), "active": False,
                              "magnitude": 0.0}, i)
            elif "inject" in keys and keys <= {"inject", "magnitude"}:
                fname = _choice(f"{where}.fault.inject", fault["inject"], list(FAULTS))
                magnitude = _number(f"{where}.fault.magnitude", fault.get("magnitude", 0.0))
                if fname == "supply_sag" and not 0.0 <= magnitude <= 1.0:
                    _err(f"{where}.fault.magnitude", "a supply sag is the fraction lost, 0..1")
                if fname == "phase_lost" and magnitude not in (0.0, 1.0):
                    _err(f"{where}.fault.magnitude", "phase_lost: 0 for phase A, 1 for phase B")
                add("fault", {"name": fname, "active": True, "magnitude": magnitude}, i)
            else:
                _err(f"{where}.fault", "must be {inject: NAME, magnitude: x} or {clear: NAME}")
        if "reset" in step:
            value = step["reset"]
            if value is True:
                value = {}
            reset = _mapping(f"{where}.reset", value)
            if set(reset) - {"keep_position"}:
                _unknown(f"{where}.reset", next(iter(set(reset) - {"keep_position"})), ["keep_position"])
            add("reset", {"keep_position": _bool(f"{where}.reset.keep_position", reset.get("keep_position", False))}, i)
        if "note" in step:
            add("note", {"text": str(step["note"])}, i)
        if "wait" in step:
            t += _number(f"{where}.wait", step["wait"], minimum=0.0)
    end = t
    duration = top.get("duration")
    if duration is None:
        duration = end
    duration = _number(f"{source}.duration", duration, minimum=0.0)
    if duration <= 0.0:
        _err(f"{source}.duration", "the scenario lasts 0 s: give a duration or wait in the steps")
    late = [e for e in events if e.t > duration + 1e-12]
    if late:
        _err(f"{source}.steps[{late[0].step}]", f"at {late[0].t:g} s, after the end of the scenario ({duration:g} s)")
    for key in model:
        if key in ("mode", "duration", "step_sync"):
            _err(f"{source}.model.{key}", "is set by the runner (mode and duration come from the run)")
    return Scenario(
        name=name, description=str(top.get("description") or "").strip(), duration=duration, model=model,
        driver=driver, record=dict(record), events=events, source=source,
    )


def packaged() -> list[str]:
    """Names of the scenarios shipped in twm_tools/scenarios/."""
    folder = resources.files("twm_tools") / "scenarios"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load(name_or_path) -> Scenario:
    """A shipped scenario by name (``twm_tools/scenarios/<name>.yaml``) or a YAML file by path."""
    path = pathlib.Path(str(name_or_path))
    if path.suffix in (".yaml", ".yml") or path.exists():
        if not path.is_file():
            raise ScenarioError(f"{path}: no such scenario file")
        text, source = path.read_text(), str(path)
    else:
        resource = resources.files("twm_tools") / "scenarios" / f"{name_or_path}.yaml"
        if not resource.is_file():
            raise ScenarioError(f"no scenario named {name_or_path!r}; shipped: {', '.join(packaged())} (or give a path)")
        text, source = resource.read_text(), f"{name_or_path}.yaml"
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{source}: not valid YAML: {exc}") from None
    return parse(data, source)
