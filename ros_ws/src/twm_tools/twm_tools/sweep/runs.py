"""One run of a sweep: what it is (its content-addressed id), and the task that runs it with the engine.

:func:`execute` is what a Dask worker (or the sweep's own process, run serially) calls: the scenario on the
in-process :class:`~twm_tools.engine.Engine`, the metrics computed from its ticks by an observer. It never
raises for a failed run: the error is the record's, and the sweep goes on.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import pathlib
import tempfile
from dataclasses import dataclass

from twm_tools.engine import Engine
from twm_tools.scenario import Scenario
from twm_tools.sweep import metrics


@dataclass(frozen=True)
class Run:
    """One run of a sweep.

    ``overrides``: its override keys and values (the sweep file's); ``scenario``: the base scenario with its
    step overrides; ``model``, ``driver``: start parameters over the scenario's (as ``twm run --set``);
    ``metrics``: how it is measured, the window resolved.
    """

    id: str
    index: int
    overrides: dict
    scenario: Scenario
    model: dict
    driver: dict
    metrics: metrics.Settings


def run_id(scenario: Scenario, model: dict, driver: dict, settings: metrics.Settings) -> str:
    """A digest (16 hex digits) of what determines a run's result: the scenario's duration, start parameters
    and timeline, the start parameters over them, and the metric settings (not names, descriptions or
    files: the same run in two sweeps has the same id). It addresses the inputs, not the code: after a change
    of twm-emu that changes results, sweep into a new output directory."""
    content = {
        "duration": scenario.duration, "model": scenario.model, "driver": scenario.driver,
        "events": [[e.t, e.kind, e.args] for e in scenario.events], "start": [model, driver],
        "metrics": dataclasses.asdict(settings),
    }
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class ModelFailed(RuntimeError):
    """The run's motor left the model's envelope (twm_model.interface.ENVELOPE) and stopped: the reason."""


def execute(run: Run, keep_bags: bool = False) -> dict:
    """Run ``run`` in this process; returns its record.

    The record: ``run_id``; ``status`` ``"ok"`` or ``"failed"`` (an exception, or the model stopped outside its
    envelope: :class:`ModelFailed`); ``error`` (the exception, for a failed run);
    ``metrics`` (:data:`~twm_tools.sweep.metrics.COLUMNS`, empty for a failed run); ``files``: with
    ``keep_bags``, the run directory's files (``scenario.yaml``, ``run.yaml``, ``bag/...``) as relative path
    -> bytes, so that a worker on another machine needs no shared file system.
    """
    collector = metrics.Collector(run.metrics)
    with tempfile.TemporaryDirectory(prefix="twm-sweep-") as tmp:
        run_dir = pathlib.Path(tmp) / run.id
        try:
            engine = Engine(run.scenario, run_dir=run_dir, model_params=run.model, driver_params=run.driver,
                            record=keep_bags, observers=[collector])
            engine.run()
            if engine.plant.motor.failed:  # left its envelope: the model stopped, its metrics would mislead
                raise ModelFailed(engine.plant.motor.failed)
            values = collector.metrics()
        except Exception as exc:  # noqa: BLE001 - a failed run is recorded with its error; the sweep goes on
            return failed(run.id, exc)
        files = {p.relative_to(run_dir).as_posix(): p.read_bytes() for p in sorted(run_dir.rglob("*"))
                 if p.is_file()} if keep_bags else {}
    return {"run_id": run.id, "status": "ok", "error": "", "metrics": values, "files": files}


def failed(run_id: str, exc: BaseException) -> dict:
    """The result of a run that failed with ``exc`` (:func:`execute`)."""
    return {"run_id": run_id, "status": "failed", "error": f"{type(exc).__name__}: {exc}", "metrics": {}, "files": {}}
