"""The sweep file of ``twm sweep``: a base scenario and the overrides of each run, validated and expanded.

A sweep file (e.g. ``sweeps/amplitude_hold_gain.yaml``)::

    schema: twm-sweep/1
    name: gain_vs_load                 # a word: the default output directory is runs/sweeps/<name>
    description: ...
    scenario: speed_load_step          # a shipped scenario, a path (relative to this file), or one inline
    set:                               # overrides of every run
      model.cooling: natural
    grid:                              # every combination of these values
      driver.tracking.amplitude_gain_hz_per_s: [1000, 3000, 10000]
      steps[3].load.constant_torque: [0.2, 0.4]
    list:                              # these runs, each a set of overrides
      - {ambient: 10.0}
      - {ambient: 40.0, model.cooling_air_temperature: 30.0}
    random:                            # samples drawn with a seed, sample by sample, axes in this order
      samples: 20
      seed: 1
      axes:
        model.cooling_air_temperature: {uniform: [10.0, 30.0]}
        driver.output.voltage_peak: {log_uniform: [120.0, 160.0]}
        steps[0].speed: {choice: [5.0, 10.0]}       # or {integers: [lo, hi]}, both ends included
    metrics:                           # the speed-response window (twm_tools.sweep.metrics)
      window: [9.0, 13.0]              # [s] of scenario time; default: the whole run
      band: 0.02                       # settling band, fraction of the speed change (default 0.02)
      steady: 1.0                      # [s] at the window's end averaged into the final value (default 1)
    plot:                              # or `plot: false`
      metrics: [settling_time_s, overshoot_pct, speed_error_rad_s]   # columns of metrics.COLUMNS
      x: driver.tracking.amplitude_gain_hz_per_s   # default: the axes that vary, in order: x, y, facet
      y: steps[3].load.constant_torque
      facet: ambient                   # a column of panels per value (lines: a line per value)

The runs are every combination of the blocks given, grid x list x random samples (a block left out
counts once), each with ``set``. Override keys, each with a boolean, number or string value:

====================  ==================================================================================
``model.NAME``        a start parameter of the model (``twm_model.runtime.PARAMETERS``, docs/DESIGN.md)
``driver.NAME``       a start parameter of the driver: its own (``encoder``, ``command_timeout``, ...) or a
                      setting ``section.key`` of ``twm_driver_emu/config/<preset>.yaml``, e.g.
                      ``driver.tracking.amplitude_gain_hz_per_s``
``load.FIELD``        the load at start: constant_torque, viscous, stiffness, spring_zero, inertia, use_topic
``ambient``           the ambient temperature at start [degC] (``model.ambient_temperature``)
``preset``, ``rotor`` the motor preset, the rotor, of both model and driver
``steps[I].KEY``      KEY of the scenario's step I (0-based, as scenario error messages count), a dotted
                      path into it: ``steps[2].speed``, ``steps[3].load.constant_torque``, ``steps[1].at``,
                      ``steps[4].fault.magnitude``, ``steps[5].driver_params.tracking.amplitude_gain_hz_per_s``
                      (after ``model_params``/``driver_params`` the rest is one parameter name); a key the
                      step lacks is added to it
====================  ==================================================================================

Start parameters apply over the scenario's and over the changes its steps make at t = 0, as ``twm run
--set`` does. Every value is checked where it is written (name, type, range, as the nodes would check it)
and every run's scenario is compiled; mistakes raise :class:`SweepError` naming the file, the field and
the reason.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import itertools
import math
import pathlib
import re
from dataclasses import dataclass
from importlib import resources

import numpy as np
import yaml

from twm_driver_emu.runtime import NODE_PARAMETERS, node_parameters
from twm_model.physics.structure.presets import load_preset
from twm_model.runtime import PARAMETERS
from twm_tools import scenario
from twm_tools.scenario import LOAD_FIELDS, LOAD_PARAMS, ScenarioError, Schedule, run_parameters
from twm_tools.sweep import metrics
from twm_tools.sweep.runs import Run, run_id

SCHEMA = "twm-sweep/1"
TOP_KEYS = ("schema", "name", "description", "scenario", "set", "grid", "list", "random", "metrics", "plot")
DISTRIBUTIONS = ("uniform", "log_uniform", "integers", "choice")
#: Override keys that set more than one parameter, or a parameter under another name.
SHORTCUTS = {"ambient": (("model", "ambient_temperature"),), "preset": (("model", "preset"), ("driver", "preset")),
             "rotor": (("model", "rotor"), ("driver", "rotor"))}
#: Model parameters a run sets itself.
RUNNER_SET = ("mode", "duration", "step_sync")
#: Metrics plotted unless the file names others.
DEFAULT_PLOT = ("settling_time_s", "overshoot_pct", "speed_error_rad_s", "stator_temp_peak_c")
STEP_PATH = re.compile(r"steps\[(\d+)\]\.(.+)")
OVERRIDES = "model.NAME, driver.NAME, load.FIELD, ambient, preset, rotor or steps[I].KEY"


class SweepError(ValueError):
    """A sweep file that is invalid; the message names the file, the field and the reason."""


@dataclass
class Sweep:
    """A validated sweep file, expanded into its runs."""

    name: str
    description: str
    source: str
    runs: list  # [Run], in the file's order
    axes: list  # the override keys the runs vary over (the results' columns), in order
    sampled: set  # the axes drawn at random
    plot: dict | None  # {"metrics": [...], "x", "y", "facet": key or None}; None: no plot


def _err(where, text):
    raise SweepError(f"{where}: {text}")


def _unknown(where, what, key, allowed, hint_only=False):
    hint = difflib.get_close_matches(str(key), allowed, n=1)
    if hint:
        _err(where, f"unknown {what} {key!r} (did you mean {hint[0]!r}?)")
    _err(where, f"unknown {what} {key!r}" + ("" if hint_only else f"; allowed: {', '.join(allowed)}"))


def _mapping(where, value):
    if not isinstance(value, dict):
        _err(where, f"must be a mapping, got {type(value).__name__}")
    return value


def _keys(where, value, allowed):
    for key in _mapping(where, value):
        if key not in allowed:
            _unknown(where, "key", key, allowed)
    return value


def _number(where, value, *, minimum=None, above=None, integer=False):
    if (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)
            or (integer and not float(value).is_integer())):
        _err(where, f"must be {'an integer' if integer else 'a finite number'}, got {value!r}")
    if minimum is not None and value < minimum:
        _err(where, f"must be >= {minimum}, got {value!r}")
    if above is not None and value <= above:
        _err(where, f"must be > {above}, got {value!r}")
    return int(value) if integer else float(value)


def _kind(value):
    """bool, number or str: the kinds of override values (one per key, a column of the results)."""
    return "bool" if isinstance(value, bool) else "number" if isinstance(value, (int, float)) else "str"


def _typed(where, value, default):
    """``value`` checked against the type of a parameter's ``default`` (an integer where a float is due made
    a float)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            _err(where, f"must be true or false, got {value!r}")
        return value
    if isinstance(default, (int, float)):
        return _number(where, value, integer=isinstance(default, int))
    if not isinstance(value, str):
        _err(where, f"must be a string, got {value!r}")
    return value


def _targets(where, key):
    """What an override key sets: ((node, name), ...) with node ``model`` or ``driver``, or
    (("steps", index, (key, ...)),)."""
    if not isinstance(key, str):
        _err(where, f"an override key must be a string ({OVERRIDES}), got {key!r}")
    if key in SHORTCUTS:
        return SHORTCUTS[key]
    step = STEP_PATH.fullmatch(key)
    if step:
        keys = step[2].split(".")
        if keys[0] in ("model_params", "driver_params") and len(keys) > 1:
            keys = [keys[0], ".".join(keys[1:])]
        if not all(keys):
            _err(where, f"empty key in {key!r}")
        return (("steps", int(step[1]), tuple(keys)),)
    node, _, name = key.partition(".")
    if node == "load" and name:
        if name not in LOAD_FIELDS:
            _unknown(where, "load field", name, LOAD_FIELDS)
        return (("model", LOAD_PARAMS[name]),)
    if node in ("model", "driver") and name:
        return ((node, name),)
    hint = difflib.get_close_matches(node, ["model", "driver", "load", *SHORTCUTS], n=1)
    hint = f" (did you mean {'.'.join(filter(None, (hint[0], name)))!r}?)" if hint else ""
    _err(where, f"unknown override {key!r}{hint}; an override is {OVERRIDES}")


def _overlaps(a, b):
    if a[0] == b[0] == "steps":
        n = min(len(a[2]), len(b[2]))
        return a[1] == b[1] and a[2][:n] == b[2][:n]
    return a == b


def _scenario_document(where, ref, base_dir):
    """(YAML document, source) of the base scenario: inline, a file (relative to ``base_dir``) or shipped."""
    if isinstance(ref, dict):
        return ref, where
    if not isinstance(ref, str) or not ref:
        _err(where, f"must name a shipped scenario or a file, or be a scenario, got {ref!r}")
    if ref.endswith((".yaml", ".yml")) or "/" in ref:
        path = base_dir / ref
        if not path.is_file():
            _err(where, f"no such scenario file {path}")
        text, source = path.read_text(), str(path)
    else:
        if ref not in scenario.packaged():
            _err(where, f"no shipped scenario {ref!r}; shipped: {', '.join(scenario.packaged())} (or give a path)")
        text, source = (resources.files("twm_tools") / "scenarios" / f"{ref}.yaml").read_text(), f"{ref}.yaml"
    try:
        return yaml.safe_load(text), source
    except yaml.YAMLError as exc:
        _err(source, f"not valid YAML: {exc}")


class _Values:
    """Checks override values where they are written, against the base scenario (its preset's driver
    settings, its steps)."""

    def __init__(self, document, source):
        self.document, self.source = document, source
        try:
            self.base = scenario.parse(copy.deepcopy(document), source)
        except ScenarioError as exc:
            raise SweepError(str(exc)) from None
        _, driver = run_parameters(*Schedule(self.base).start_parameters())
        self.config = _driver_config(source, driver["preset"], driver.get("rotor", ""))
        self.steps = len(document["steps"])
        self.checked = {}

    def __call__(self, where, key, value):
        """``value`` for override ``key``, checked (and an integer made a float where the parameter is one)."""
        if not isinstance(value, (bool, int, float, str)):
            _err(where, f"an override value must be a boolean, number or string, got {value!r}")
        memo = (key, type(value), value)
        if memo not in self.checked:  # (the targets of a shortcut take the same value)
            self.checked[memo] = [self._one(where, target, value) for target in _targets(where, key)][0]
        return self.checked[memo]

    def _one(self, where, target, value):
        if target[0] == "steps":
            if target[1] >= self.steps:
                _err(where, f"the scenario has {self.steps} steps (steps[0] to steps[{self.steps - 1}])")
            doc = copy.deepcopy(self.document)
            set_step(doc, target, value)
            try:
                scenario.parse(doc, self.source)
            except ScenarioError as exc:
                _err(where, str(exc))
            return value
        node, name = target
        if node == "model":
            if name not in PARAMETERS or name in RUNNER_SET:
                _unknown(where, "model parameter", name, [n for n in PARAMETERS if n not in RUNNER_SET])
            value = _typed(where, value, PARAMETERS[name][0])
        else:
            settings = self.config.flat()
            if name not in NODE_PARAMETERS and name not in settings:
                _unknown(where, "driver parameter", name, [*NODE_PARAMETERS, *settings], hint_only=True)
            value = _typed(where, value, NODE_PARAMETERS[name][0] if name in NODE_PARAMETERS else settings[name])
        extra = {name: value}
        try:  # as twm run --set checks it: the nodes' declarations, the presets, the settings' relations
            scenario.check_overrides(self.base, extra if node == "model" else {}, extra if node == "driver" else {})
        except ScenarioError as exc:
            _err(where, str(exc).removeprefix("--set: "))
        return value


@functools.lru_cache(maxsize=None)
def _preset(node, preset, rotor):
    """(the driver configuration or None, the reason the model or driver has no such preset and rotor)."""
    try:
        if node == "model":
            load_preset(preset, rotor or None)
            return None, None
        return node_parameters({"preset": preset, "rotor": rotor})[1], None
    except (KeyError, ValueError, OSError) as exc:
        return None, f"{node}: {exc.args[0] if exc.args else exc}"


def _driver_config(where, preset, rotor):
    config, reason = _preset("driver", preset, rotor)
    if reason:
        _err(where, reason)
    return config


def _motor_preset(where, preset, rotor):
    reason = _preset("model", preset, rotor)[1]
    if reason:
        _err(where, reason)


def set_step(document, target, value):
    """Set ``value`` at ``target`` (("steps", index, keys)) of a scenario document, adding keys it lacks."""
    node = document["steps"][target[1]]
    for key in target[2][:-1]:
        if not isinstance(node.get(key), dict):
            node[key] = {}
        node = node[key]
    node[target[2][-1]] = value


def _overrides(where, mapping, check):
    return {key: check(f"{where}[{key}]", key, value) for key, value in _mapping(where, mapping).items()}


def _grid(where, mapping, check):
    axes = {}
    for key, values in _mapping(where, mapping).items():
        if not isinstance(values, list) or not values:
            _err(f"{where}[{key}]", f"must be a non-empty list of values, got {values!r}")
        checked = [check(f"{where}[{key}][{k}]", key, v) for k, v in enumerate(values)]
        for k, v in enumerate(checked):
            if any(_kind(u) == _kind(v) and u == v for u in checked[:k]):
                _err(f"{where}[{key}][{k}]", f"{v!r} is listed twice")
        axes[key] = checked
    return [dict(zip(axes, combo, strict=True)) for combo in itertools.product(*axes.values())]


def _draw(where, rng, dist):
    _keys(where, dist, DISTRIBUTIONS)
    if len(dist) != 1:
        _err(where, f"must be one of {{{': ..., '.join(DISTRIBUTIONS)}: ...}}, got {dist!r}")
    (name, args), = dist.items()
    if name == "choice":
        if not isinstance(args, list) or not args:
            _err(f"{where}.choice", f"must be a non-empty list of values, got {args!r}")
        return args[int(rng.integers(len(args)))]
    if not isinstance(args, list) or len(args) != 2:
        _err(f"{where}.{name}", f"must be [low, high], got {args!r}")
    lo, hi = (_number(f"{where}.{name}", v, integer=name == "integers", above=0.0 if name == "log_uniform" else None)
              for v in args)
    if not (lo <= hi if name == "integers" else lo < hi):
        _err(f"{where}.{name}", f"low must be below high, got {args!r}")
    if name == "integers":
        return int(rng.integers(lo, hi, endpoint=True))
    if name == "log_uniform":
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    return float(rng.uniform(lo, hi))


def _random(where, block, check):
    _keys(where, block, ("samples", "seed", "axes"))
    for key in ("samples", "seed", "axes"):
        if key not in block:
            _err(f"{where}.{key}", "is required")
    samples = _number(f"{where}.samples", block["samples"], minimum=1, integer=True)
    rng = np.random.default_rng(_number(f"{where}.seed", block["seed"], minimum=0, integer=True))
    axes = _mapping(f"{where}.axes", block["axes"])
    if not axes:
        _err(f"{where}.axes", "give at least one axis")
    return [{key: check(f"{where}.axes[{key}]", key, _draw(f"{where}.axes[{key}]", rng, dist))
             for key, dist in axes.items()} for _ in range(samples)]


def _metric_settings(where, block):
    _keys(where, block, ("window", "band", "steady"))
    window = block.get("window")
    if window is not None:
        if not isinstance(window, list) or len(window) != 2:
            _err(f"{where}.window", f"must be [t0, t1] in seconds, got {window!r}")
        window = tuple(_number(f"{where}.window", t, minimum=0.0) for t in window)
        if window[0] >= window[1]:
            _err(f"{where}.window", f"t0 must be before t1, got {list(window)}")
    band = _number(f"{where}.band", block.get("band", 0.02), above=0.0)
    steady = _number(f"{where}.steady", block.get("steady", 1.0), above=0.0)
    return metrics.Settings(window, band, steady)


def _describe(overrides):
    return ", ".join(f"{k}={v!r}" for k, v in overrides.items()) or "the base scenario"


def _plot(where, block, axes, varying):
    if block is False or not varying:
        return None
    block = _keys(where, {} if block is None else block, ("metrics", "x", "y", "facet"))
    names = block.get("metrics", list(DEFAULT_PLOT))
    numeric = [n for n, (kind, _) in metrics.COLUMNS.items() if kind != "str"]
    if not isinstance(names, list) or not names:
        _err(f"{where}.metrics", "must be a non-empty list of metric columns")
    for k, name in enumerate(names):
        if name not in numeric:
            _unknown(f"{where}.metrics[{k}]", "metric", name, numeric)
    chosen = {role: block.get(role) for role in ("x", "y", "facet")}
    for role, key in chosen.items():
        if key is not None and key not in axes:
            _err(f"{where}.{role}", f"{key!r} is not a swept axis (axes: {', '.join(axes)})")
    if not any(chosen.values()):
        if len(varying) > 3:
            _err(where, f"{len(varying)} axes vary ({', '.join(varying)}); a plot shows three (x, y, facet): "
                        "choose them, or plot: false")
        chosen = dict(zip(("x", "y", "facet"), [*varying, None, None][:3], strict=True))
    if chosen["x"] is None:
        _err(f"{where}.x", "give x (the horizontal axis) with y or facet")
    left = [a for a in varying if a not in chosen.values()]
    if left:
        _err(where, f"{', '.join(left)} vary but are not plotted: give them as x, y or facet, or plot: false")
    return {"metrics": names, **chosen}


def parse(data, source="<sweep>", base_dir=".") -> Sweep:
    """Validate a loaded sweep document and expand it into its runs (relative scenario paths from
    ``base_dir``)."""
    top = _keys(source, data, TOP_KEYS)
    if top.get("schema") != SCHEMA:
        _err(f"{source}.schema", f"must be {SCHEMA!r}, got {top.get('schema')!r}")
    name = top.get("name")
    if not isinstance(name, str) or not name.strip() or any(c in name for c in "/\\ "):
        _err(f"{source}.name", f"must be a non-empty word (the default output directory), got {name!r}")
    if "scenario" not in top:
        _err(f"{source}.scenario", "is required: a shipped scenario, a file, or a scenario inline")
    document, scenario_source = _scenario_document(f"{source}.scenario", top["scenario"], pathlib.Path(base_dir))
    check = _Values(document, scenario_source)
    common = _overrides(f"{source}.set", top.get("set") or {}, check)
    blocks = {}
    if "grid" in top:
        blocks["grid"] = _grid(f"{source}.grid", top["grid"], check)
    if "list" in top:
        entries = top["list"]
        if not isinstance(entries, list) or not entries:
            _err(f"{source}.list", "must be a non-empty list of overrides")
        blocks["list"] = [_overrides(f"{source}.list[{k}]", e, check) for k, e in enumerate(entries)]
    if "random" in top:
        blocks["random"] = _random(f"{source}.random", top["random"], check)
    settings = _metric_settings(f"{source}.metrics", _mapping(f"{source}.metrics", top.get("metrics") or {}))

    axes = list(dict.fromkeys(k for runs in blocks.values() for overrides in runs for k in overrides))
    for key in axes:
        kinds = {_kind(o[key]) for runs in blocks.values() for o in runs if key in o}
        if len(kinds) > 1:
            _err(f"{source}: {key}", f"mixes values of kinds {', '.join(sorted(kinds))} (one column of the results)")
    shapes = [{tuple(o) for o in runs} for runs in blocks.values()]
    for parts in {sum(combo, tuple(common)) for combo in itertools.product(*shapes)}:
        targets = [(k, t) for k in parts for t in _targets(source, k)]
        for (k1, t1), (k2, t2) in itertools.combinations(targets, 2):
            if k1 == k2 and t1 == t2:
                _err(source, f"{k1} is given in two places (set, grid, list, random)")
            if k1 != k2 and _overlaps(t1, t2):
                _err(source, f"{k1} and {k2} set the same thing")

    runs, seen = [], {}
    for index, combo in enumerate(itertools.product(*blocks.values())):
        overrides = dict(common)
        for part in combo:
            overrides.update(part)
        run = _run(f"{source}: run {index} ({_describe(overrides)})", index, overrides, document, scenario_source,
                   settings)
        if run.id in seen:
            _err(source, f"runs {seen[run.id]} and {index} are the same run ({_describe(overrides)})")
        seen[run.id] = index
        runs.append(run)
    varying = [a for a in axes if len({(_kind(r.overrides.get(a)), r.overrides.get(a)) for r in runs}) > 1]
    plot = _plot(f"{source}.plot", top.get("plot", {}), axes, varying)
    return Sweep(name=name, description=str(top.get("description") or "").strip(), source=source, runs=runs,
                 axes=axes, sampled=set(blocks["random"][0]) if "random" in blocks else set(), plot=plot)


def _run(where, index, overrides, document, source, settings):
    doc, start = copy.deepcopy(document), {"model": {}, "driver": {}}
    for key, value in overrides.items():
        for target in _targets(where, key):
            if target[0] == "steps":
                set_step(doc, target, value)
            else:
                start[target[0]][target[1]] = value
    try:
        compiled = scenario.parse(doc, source)
    except ScenarioError as exc:
        raise SweepError(f"{where}: {exc}") from None
    model, driver = run_parameters(*Schedule(compiled).start_parameters(), start["model"], start["driver"])
    _motor_preset(where, model["preset"], model.get("rotor", ""))
    _driver_config(where, driver["preset"], driver.get("rotor", ""))
    t0, t1 = settings.window or (0.0, compiled.duration)
    if t1 > compiled.duration + 1e-9:
        _err(where, f"the metrics window ends at {t1:g} s, after the scenario ({compiled.duration:g} s)")
    if settings.steady > t1 - t0 + 1e-9:
        _err(where, f"metrics.steady ({settings.steady:g} s) is longer than the window ({t1 - t0:g} s)")
    resolved = dataclasses.replace(settings, window=(t0, t1))
    return Run(id=run_id(compiled, start["model"], start["driver"], resolved), index=index, overrides=overrides,
               scenario=compiled, model=start["model"], driver=start["driver"], metrics=resolved)


def load(path) -> Sweep:
    """A sweep file, validated and expanded (:func:`parse`)."""
    path = pathlib.Path(path)
    if not path.is_file():
        raise SweepError(f"{path}: no such sweep file")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise SweepError(f"{path}: not valid YAML: {exc}") from None
    return parse(data, str(path), path.parent)
