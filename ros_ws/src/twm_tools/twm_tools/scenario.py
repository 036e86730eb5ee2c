"""Scenarios: YAML files of timed steps, compiled to a timeline of events, and the runner that plays them
against the real model and driver nodes (see ``scenario_runner.py``).

A scenario file (``twm_tools/scenarios/<name>.yaml``, or any path)::

    schema: twm-scenario/1
    name: speed_load_step
    description: ...
    duration: 12.0                # [s] of motor time; default: where the last step ends
    model:                        # twm_model parameters at start (README), e.g.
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

Step keys (several may share a step; they apply at the step's time, in the order of
:data:`twm_tools.scenario_keys.STEP`, where each key is declared with its unit and range; the table in
docs/DESIGN.md, "Scenario files", is printed from there). Every value is checked where it is written: a
mistake raises :class:`ScenarioError`, one line naming the file, the step (numbered from 0) and the field,
with the nearest known name for an unknown key. Times are finite and at most 24 h
(:data:`~twm_model.interface.MAX_DURATION`); a key given twice is an error; the presets (model and driver) and
every start parameter are checked against the installed presets and the nodes' declarations before anything
runs.
"""

from __future__ import annotations

import dataclasses
import pathlib
from importlib import resources
from typing import Any

from twm_driver_emu.interface import FAULT_MAGNITUDE
from twm_driver_emu.interface import NODE_PARAMETERS as DRIVER_NODE_PARAMETERS
from twm_driver_emu.runtime import check_parameters as driver_check_parameters
from twm_driver_emu.runtime import node_parameters as driver_start_parameters
from twm_interface import Refused, did_you_mean, unknown_name
from twm_model.interface import LOAD_PARAMETERS, SET_LOAD
from twm_model.interface import PARAMETERS as MODEL_PARAMETERS
from twm_model.interface import check_parameters as model_check_parameters
from twm_model.interface import start_parameters as model_start_parameters
from twm_tools import strict_yaml
from twm_tools.scenario_keys import (
    FAULT,
    FAULTS,
    MAX_FILE_BYTES,
    RESET,
    RUNNER_PARAMETERS,
    SCHEMA,
    SPEED_MODES,
    STEP,
    TOP,
    TRACKING,
)

LOAD_FIELDS = tuple(f.name for f in SET_LOAD)
#: Model parameters holding the load at start, by SetLoad field.
LOAD_PARAMS = {name: param for param, name in LOAD_PARAMETERS.items()}
__all__ = ["FAULTS", "LOAD_FIELDS", "LOAD_PARAMS", "SCHEMA", "SPEED_MODES", "TRACKING", "Event", "Scenario",
           "ScenarioError", "Schedule", "check_overrides", "load", "packaged", "parse", "run_parameters", "start_load"]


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


class _Where:
    """Where the parser is: the file, and the step (None at the top level); makes its errors."""

    def __init__(self, source):
        self.source, self.step = source, None

    def error(self, text):
        at = "" if self.step is None else f"step {self.step}/"
        return ScenarioError(f"{self.source}: {at}{text}")

    def check(self, field, value, path):
        """``value`` checked by ``field``, named ``path`` in the error."""
        try:
            return field.check(value, path)
        except Refused as exc:
            raise self.error(str(exc)) from None

    def keys(self, interface, mapping, prefix=""):
        """Every key of ``mapping`` known to ``interface``, else an error naming the nearest known one."""
        for key in mapping:
            if key not in interface:
                raise self.error(f"{prefix}{key}: {unknown_name(key, [f.name for f in interface])}")

    def values(self, interface, mapping, prefix=""):
        """``mapping``'s values, each checked by its field of ``interface`` (unknown keys are errors)."""
        self.keys(interface, mapping, prefix)
        return {key: self.check(interface[key], value, f"{prefix}{key}") for key, value in mapping.items()}


def _params(where, value, path):
    """A mapping of parameter names to plain values (bool, number, string, list of numbers)."""
    for k, v in value.items():
        if not isinstance(k, str):
            raise where.error(f"{path}: a parameter name must be a string, got {k!r}")
        if not isinstance(v, (bool, int, float, str, list)):
            raise where.error(f"{path}.{k}: a parameter value must be a bool, number, string or list, got {v!r}")
    return dict(value)


def _model_params(where, value, path, start):
    """Model parameters at ``path``, each checked against its declaration (at start: any but the runner's;
    later: the run-time ones only)."""
    params = _params(where, value, path)
    where.keys(MODEL_PARAMETERS, params, f"{path}.")
    for key, v in params.items():
        if key in RUNNER_PARAMETERS:
            raise where.error(f"{path}.{key}: is set by the runner (mode and duration come from the run)")
        where.check(MODEL_PARAMETERS[key], v, f"{path}.{key}")
        if not start and (reason := model_check_parameters({key: v})):
            raise where.error(f"{path}.{key}: {reason}")
    return params


def _start(where, model, driver):
    """Check the start parameters as the nodes will (presets and rotors found, every value in range, the
    settings consistent); returns the driver's configuration. Errors name the top-level section."""
    step, where.step = where.step, None
    model, driver = run_parameters(model, driver)
    try:
        model_start_parameters(model)
    except (ValueError, OSError) as exc:
        raise where.error(f"model (with the changes at t = 0): {exc}") from None
    try:
        config = driver_start_parameters(driver)[1]
    except (ValueError, OSError) as exc:
        raise where.error(f"driver (with the changes at t = 0): {exc}") from None
    where.step = step
    return config


def _optional_map(value):
    return {} if value is None else value


def parse(data: Any, source: str = "<scenario>") -> Scenario:
    """Validate a loaded YAML document and compile it into a timeline of events (module docstring)."""
    where = _Where(source)
    if not isinstance(data, dict):
        raise where.error(f"must be a mapping of {', '.join(f.name for f in TOP)}, got {type(data).__name__}")
    where.keys(TOP, data)
    if "schema" not in data:
        raise where.error(f"schema: missing (must be {SCHEMA!r})")
    where.check(TOP["schema"], data["schema"], "schema")
    name = where.check(TOP["name"], data.get("name"), "name")
    if not name.strip() or any(c in name for c in "/\\ \t\n"):
        raise where.error(f"name = {name!r}: must be a non-empty word (used in run directory names)")
    description = where.check(TOP["description"], data.get("description") or "", "description")
    model = _model_params(where, where.check(TOP["model"], _optional_map(data.get("model")), "model"), "model",
                          start=True)
    driver = _params(where, where.check(TOP["driver"], _optional_map(data.get("driver")), "driver"), "driver")
    steps = where.check(TOP["steps"], data.get("steps"), "steps")
    if not steps:
        raise where.error("steps: must be a non-empty list of steps")
    start_model, start_driver = dict(model), dict(driver)  # with the changes made at t = 0 folded in
    config = None  # the driver's configuration once the start is complete
    t = 0.0
    events: list[Event] = []

    def add(kind, args):
        events.append(Event(t, len(events), kind, args, where.step))

    for i, step in enumerate(steps):
        where.step = i
        if not isinstance(step, dict):
            raise where.error(f"must be a mapping of step keys, got {step!r}")
        value = where.values(STEP, {k: v for k, v in step.items() if not (k == "reset" and v is True)})
        if step.get("reset") is True:
            value["reset"] = {}
        if "at" in value:
            if value["at"] < t - 1e-12:
                raise where.error(f"at = {value['at']:g}: before the current scenario time {t:g} s (steps are in "
                                  "order)")
            t = value["at"]
        if t > 0.0 and config is None:
            config = _start(where, start_model, start_driver)
        command = {}
        if "enable" in value:
            command["enable"] = value["enable"]
        if "speed" in value:
            command["speed_setpoint"] = abs(value["speed"])
            if value["speed"] < 0:
                command["direction"] = -1
        if "direction" in value:
            if command.get("direction", value["direction"]) != value["direction"]:
                raise where.error(f"direction = {value['direction']}: contradicts the sign of speed")
            command["direction"] = value["direction"]
        if "tracking" in value:
            command["tracking_mode"] = TRACKING[value["tracking"]]
        if "speed_mode" in value:
            command["speed_mode"] = SPEED_MODES[value["speed_mode"]]
        if "fixed_frequency" in value:
            band = (config or _start(where, start_model, start_driver)).frequency.band_hz
            command["fixed_frequency"] = where.check(STEP["fixed_frequency"].within(*band), value["fixed_frequency"],
                                                     "fixed_frequency")
        if command:
            add("command", command)
        if "load" in value:
            args = where.values(SET_LOAD, value["load"], "load.")
            if not args:
                raise where.error("load: give at least one of " + ", ".join(LOAD_FIELDS))
            add("load", args)
            if t == 0.0:
                start_model.update({LOAD_PARAMS[k]: v for k, v in args.items()})
        if "load_torque" in value:
            add("load_torque", {"value": value["load_torque"]})
        params = {key: value[short] for short, key in (("ambient", "ambient_temperature"), ("cooling", "cooling"),
                                                         ("cooling_air", "cooling_air_temperature")) if short in value}
        if "model_params" in value:
            params.update(_model_params(where, value["model_params"], "model_params", start=t == 0.0))
        if params:
            add("model_params", params)
            if t == 0.0:
                start_model.update(params)
        if "driver_params" in value:
            args = _params(where, value["driver_params"], "driver_params")
            if t == 0.0:
                start_driver.update(args)
            else:
                if reason := driver_check_parameters(args, config):
                    raise where.error(f"driver_params: {reason}")
                config = config.with_overrides({k: v for k, v in args.items() if k not in DRIVER_NODE_PARAMETERS})
            add("driver_params", args)
        if "fault" in value:
            add("fault", _fault(where, value["fault"]))
        if "reset" in value:
            reset = where.values(RESET, value["reset"], "reset.")
            add("reset", {"keep_position": reset.get("keep_position", False)})
        if "note" in value:
            add("note", {"text": value["note"]})
        if "wait" in value:
            t += value["wait"]
    where.step = None
    if config is None:
        _start(where, start_model, start_driver)
    longest = TOP["duration"].high
    if t > longest:
        raise where.error(f"steps: they end at {t:g} s, after the longest run ({longest:g} s)")
    if "duration" in data:
        duration = where.check(TOP["duration"], data["duration"], "duration")
    elif t > 0.0:
        duration = t
    else:
        raise where.error("duration: the scenario lasts 0 s: give a duration or wait in the steps")
    late = [e for e in events if e.t > duration + 1e-12]
    if late:
        where.step = late[0].step
        raise where.error(f"at {late[0].t:g} s: after the end of the scenario ({duration:g} s)")
    return Scenario(name=name, description=description.strip(), duration=duration, model=model, driver=driver,
                    events=events, source=source)


def check_overrides(scenario: Scenario, model_extra: dict, driver_extra: dict):
    """Check start parameters given over a scenario's (``twm run --set``) as :func:`parse` checks the file's;
    raises :class:`ScenarioError` (``--set: ...``)."""
    where = _Where("--set")
    _model_params(where, model_extra, "model", start=True)
    _params(where, driver_extra, "driver")
    model, driver = Schedule(scenario).start_parameters()
    _start(where, {**model, **model_extra}, {**driver, **driver_extra})


def _fault(where, fault):
    """The fault event's arguments of a step's ``fault`` mapping."""
    where.keys(FAULT, fault, "fault.")
    if set(fault) == {"clear"}:
        return {"name": where.check(FAULT["clear"], fault["clear"], "fault.clear"), "active": False,
                "magnitude": 0.0}
    if "inject" not in fault or "clear" in fault:
        raise where.error("fault: must be {inject: NAME, magnitude: x} or {clear: NAME}")
    name = where.check(FAULT["inject"], fault["inject"], "fault.inject")
    field = FAULT_MAGNITUDE[FAULTS[name]]
    magnitude = where.check(field, fault.get("magnitude", 0.0), f"fault.magnitude ({name}: {field.text})")
    return {"name": name, "active": True, "magnitude": float(magnitude)}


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
        source = str(path)
        try:
            text = strict_yaml.read_text(path, MAX_FILE_BYTES)
        except strict_yaml.FileError as exc:
            raise ScenarioError(f"{source}: {exc}") from None
    else:
        resource = resources.files("twm_tools") / "scenarios" / f"{name_or_path}.yaml"
        if not resource.is_file():
            raise ScenarioError(f"no scenario named {str(name_or_path)!r}{did_you_mean(name_or_path, packaged())}; "
                                f"shipped: {', '.join(packaged())} (or give a path)")
        text, source = resource.read_text(), f"{name_or_path}.yaml"
    try:
        data = strict_yaml.load(text)
    except strict_yaml.FileError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    return parse(data, source)
