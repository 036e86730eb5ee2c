"""A sweep's results on disk: one record per finished run, and the table of all of them.

Output directory layout::

    sweep.yaml            the sweep file as given
    runs/<id>.json        one record per finished run: its overrides, status, error and metrics
    runs/<id>/            with --keep-bags: the run directory (scenario.yaml, run.yaml, bag/)
    results.parquet       one row per run of the sweep, in the file's order (runs/ holds their records)
    results.csv           the same table
    plot.png              the metrics over the swept axes (twm_tools.sweep.plots)

A record is written when its run has finished (its bag first, then the record, atomically), so an
interrupted sweep keeps every run that finished and a re-run finds them.
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil

import pyarrow as pa
import pyarrow.csv
import pyarrow.parquet

from twm_tools.sweep.metrics import COLUMNS

ARROW_TYPES = {"float": pa.float64(), "int": pa.int64(), "str": pa.string(), "bool": pa.bool_()}


def record_path(out_dir, run_id) -> pathlib.Path:
    return pathlib.Path(out_dir) / "runs" / f"{run_id}.json"


def bag_dir(out_dir, run_id) -> pathlib.Path:
    return pathlib.Path(out_dir) / "runs" / run_id


def _replace(tmp, final):
    if final.is_dir():
        shutil.rmtree(final)
    os.replace(tmp, final)


def save(out_dir, run, result) -> dict:
    """Write a finished run (``result`` from :func:`~twm_tools.sweep.runs.execute`): its files, then its
    record. Returns the record."""
    runs_dir = pathlib.Path(out_dir) / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    if result["files"]:
        tmp = runs_dir / f".{run.id}.partial"
        shutil.rmtree(tmp, ignore_errors=True)
        for rel, data in result["files"].items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_bytes(data)
        _replace(tmp, bag_dir(out_dir, run.id))
    record = {"run_id": run.id, "overrides": run.overrides, "status": result["status"], "error": result["error"],
              "metrics": result["metrics"]}
    tmp = runs_dir / f".{run.id}.json.partial"
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    os.replace(tmp, record_path(out_dir, run.id))
    return record


def load(out_dir, run_id) -> dict | None:
    """The record of a run, or None if it has not finished here."""
    path = record_path(out_dir, run_id)
    return json.loads(path.read_text()) if path.is_file() else None


def _axis_type(values):
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.bool_()
    if present and all(isinstance(v, str) for v in present):
        return pa.string()
    return pa.int64() if all(isinstance(v, int) for v in present) else pa.float64()


def table(sweep, records) -> pa.Table:
    """The results table: a row per run with a record (``records``: run id -> record), in the sweep's order.

    Columns: ``run_id``; the swept axes (override keys, null where a run does not set one); ``status``
    (ok/failed) and ``error``; the metrics of :data:`~twm_tools.sweep.metrics.COLUMNS` (null for a failed
    run), each with its description and unit in the field metadata.
    """
    rows = [records[run.id] for run in sweep.runs if run.id in records]
    columns, fields = {}, []
    columns["run_id"] = [r["run_id"] for r in rows]
    fields.append(pa.field("run_id", pa.string()))
    for axis in sweep.axes:
        columns[axis] = [r["overrides"].get(axis) for r in rows]
        fields.append(pa.field(axis, _axis_type([run.overrides.get(axis) for run in sweep.runs]),
                               metadata={"description": "override"}))
    for name in ("status", "error"):
        columns[name] = [r[name] for r in rows]
        fields.append(pa.field(name, pa.string()))
    for name, (kind, description) in COLUMNS.items():
        columns[name] = [r["metrics"].get(name) for r in rows]
        fields.append(pa.field(name, ARROW_TYPES[kind], metadata={"description": description}))
    schema = pa.schema(fields, metadata={"sweep": sweep.name, "source": sweep.source})
    return pa.table(columns, schema=schema)


def write(results: pa.Table, out_dir) -> dict:
    """``results.parquet`` and ``results.csv`` in ``out_dir``; returns {label: path}."""
    out_dir = pathlib.Path(out_dir)
    parquet, csv = out_dir / "results.parquet", out_dir / "results.csv"
    pyarrow.parquet.write_table(results, parquet)
    pyarrow.csv.write_csv(results, csv)
    return {"results (Parquet)": parquet, "results (CSV)": csv}
