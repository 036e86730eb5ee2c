"""Sweep results on disk: records written whole, the table (types, nulls, units), Parquet and CSV, plots."""

import json
import math

import matplotlib.image
import pyarrow.csv
import pyarrow.parquet
import pytest

from twm_tools.sweep import plots, results, spec
from twm_tools.sweep.metrics import COLUMNS
from twm_tools.sweep.runs import failed

BASE = {"schema": "twm-scenario/1", "name": "base", "duration": 2.0,
        "steps": [{"enable": True, "speed": 10.0}, {"at": 1.0, "load": {"constant_torque": 0.1}}]}


def make(**fields):
    return spec.parse({"schema": "twm-sweep/1", "name": "t", "scenario": BASE, **fields}, "s.yaml")


def fake_metrics(run):
    """Metric values that identify the run (NaN for one of them, as an undefined metric)."""
    values = {name: (float(run.index) if kind == "float" else run.index if kind == "int" else f"r{run.index}")
              for name, (kind, _) in COLUMNS.items()}
    return values | {"settling_time_s": math.nan if run.index == 1 else 0.5 * run.index}


def finished(out, sweep, failing=()):
    records = {}
    for run in sweep.runs:
        result = (failed(run.id, RuntimeError("boom")) if run.index in failing else
                  {"run_id": run.id, "status": "ok", "error": "", "metrics": fake_metrics(run),
                   "files": {"bag/metadata.yaml": b"m", "run.yaml": b"r"}})
        records[run.id] = results.save(out, run, result)
    return records


def test_records_round_trip_with_their_files_and_the_table_keeps_types_nulls_and_units(tmp_path):
    s = make(grid={"ambient": [10, 20.5], "model.cooling": ["natural", "forced_air"]},
             list=[{"driver.encoder": True}, {"driver.noise_seed": 3}], plot=False)
    records = finished(tmp_path, s, failing={2})
    loaded = {r.id: results.load(tmp_path, r.id) for r in s.runs}
    assert json.dumps(loaded, sort_keys=True) == json.dumps(records, sort_keys=True)  # (NaN != NaN)
    assert results.load(tmp_path, "0123456789abcdef") is None
    assert (results.bag_dir(tmp_path, s.runs[0].id) / "bag" / "metadata.yaml").read_bytes() == b"m"
    assert not list((tmp_path / "runs").glob(".*"))  # no partial files left
    table = results.table(s, {k: v for k, v in records.items() if k != s.runs[5].id})  # one not finished
    assert table.column("run_id").to_pylist() == [r.id for r in s.runs if r.index != 5]
    schema = table.schema
    assert [str(schema.field(a).type) for a in s.axes] == ["double", "string", "bool", "int64"]
    assert table.column("driver.encoder").to_pylist()[:2] == [True, None]  # null where a run does not set it
    row = table.to_pylist()[2]
    assert row["status"] == "failed" and row["error"] == "RuntimeError: boom" and row["overshoot_pct"] is None
    assert math.isnan(table.to_pylist()[1]["settling_time_s"])
    assert schema.field("energy_in_j").metadata[b"description"] == b"electrical energy into the motor terminals [J]"
    files = results.write(table, tmp_path)
    back = pyarrow.parquet.read_table(files["results (Parquet)"]).to_pylist()
    assert [r["run_id"] for r in back] == [r["run_id"] for r in table.to_pylist()]
    assert pyarrow.csv.read_csv(files["results (CSV)"]).num_rows == table.num_rows


def test_a_rerun_replaces_a_run_directory_whole(tmp_path):
    s = make(grid={"ambient": [10.0]}, plot=False)
    run = s.runs[0]
    results.save(tmp_path, run, {"run_id": run.id, "status": "ok", "error": "", "metrics": {},
                                 "files": {"bag/old.mcap": b"old"}})
    results.save(tmp_path, run, {"run_id": run.id, "status": "ok", "error": "", "metrics": {},
                                 "files": {"bag/new.mcap": b"new"}})
    assert sorted(p.name for p in (results.bag_dir(tmp_path, run.id) / "bag").iterdir()) == ["new.mcap"]


@pytest.mark.parametrize("fields, shape", [
    ({"grid": {"ambient": [10.0, 20.0, 30.0], "steps[1].load.constant_torque": [0.1, 0.2]},
      "list": [{"model.cooling": "natural"}, {"model.cooling": "forced_air"}]}, (2, 2)),  # heatmaps, a facet
    ({"grid": {"ambient": [10.0, 20.0, 30.0], "steps[1].load.constant_torque": [0.1, 0.2]}}, (2, 1)),
    ({"random": {"samples": 6, "seed": 1, "axes": {"ambient": {"uniform": [10.0, 30.0]},
                                                   "steps[0].speed": {"uniform": [5.0, 9.0]}}}}, (2, 1)),  # scatter
    ({"grid": {"driver.tracking.amplitude_gain_hz_per_s": [1e2, 1e4], "model.cooling": ["natural", "forced_air"]},
      "plot": {"x": "driver.tracking.amplitude_gain_hz_per_s", "facet": "model.cooling"}}, (2, 1)),  # lines (log x)
])
def test_plots_have_a_row_per_metric_and_a_column_per_facet_value(tmp_path, fields, shape):
    s = make(**{"plot": {"metrics": ["overshoot_pct", "settling_time_s"], **fields.pop("plot", {})}, **fields})
    table = results.table(s, finished(tmp_path, s, failing={0}))
    path = plots.plot(table, s.plot, tmp_path / "plot.png", s.sampled, title="t")
    height, width, _ = matplotlib.image.imread(path).shape
    rows, columns = shape
    assert height == pytest.approx(90 * (0.6 + 2.6 * rows), abs=2) and width == pytest.approx(
        90 * (0.4 + 3.4 * columns), abs=2)
