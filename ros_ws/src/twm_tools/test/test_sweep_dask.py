"""``twm sweep`` end to end: the same results serially, on the embedded LocalCluster and on a separate Dask
scheduler with two workers (one of them killed mid-sweep); re-runs skip what is done; Ctrl-C keeps what
finished; a failing run is recorded with its error while the sweep goes on."""

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import pyarrow.parquet
import pytest
import yaml
from distributed import Client

from twm_tools import cli
from twm_tools.sweep import spec

# 3 gains x (2 loads, a load that overpowers the motor from 1 s: the model leaves its envelope and stops):
# 9 runs, 3 of them fail
SPEC = {
    "schema": "twm-sweep/1",
    "name": "dask_check",
    "scenario": {
        "schema": "twm-scenario/1", "name": "dask_check_base", "duration": 3.0,
        "model": {"preset": "usr60", "ambient_temperature": 25.0}, "driver": {"preset": "usr60"},
        "steps": [{"enable": True, "speed": 12.0, "tracking": "amplitude_hold", "speed_mode": "open_loop"},
                  {"at": 1.0, "load": {"constant_torque": 0.1}}],
    },
    "grid": {"driver.tracking.amplitude_gain_hz_per_s": [1000, 3000, 10000]},
    "list": [{"steps[1].load.constant_torque": 0.1}, {"steps[1].load.constant_torque": 0.3},
             {"steps[1].load.constant_torque": 5.0}],
    "metrics": {"window": [2.0, 3.0], "steady": 0.3},  # (the start-up sweep ends near 2 s)
}
RUNS, FAILING = 9, 3
TIMEOUT = 240.0  # [s] wall, for any one sweep on a loaded machine


def twm(*args, **kwargs):
    """The installed ``twm`` script (next to this Python) as a subprocess."""
    return subprocess.Popen([str(pathlib.Path(sys.executable).with_name("twm")), *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def finish(proc):
    out, err = proc.communicate(timeout=TIMEOUT)
    return proc.returncode, out, err


def records(out_dir):
    return sorted((out_dir / "runs").glob("*.json"))


def wait_for(condition, what, timeout=TIMEOUT, proc=None):
    """Poll ``condition()`` until true; fail after ``timeout`` [s] or when ``proc`` ends first."""
    deadline = time.monotonic() + timeout
    while not condition():
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"the sweep ended before {what}: {proc.communicate()}")
        if time.monotonic() > deadline:
            pytest.fail(f"timed out waiting for {what}")
        time.sleep(0.02)


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "dask_check.yaml"
    path.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def serial(sweep_file, tmp_path_factory):
    """The sweep run serially in this process: its output directory."""
    out = tmp_path_factory.mktemp("serial")
    assert cli.main(["sweep", str(sweep_file), "--serial", "-o", str(out), "--keep-bags", "--no-progress"]) == 1
    return out


def test_serial_sweep_records_every_run_and_the_failures_with_their_error(serial, sweep_file):
    table = pyarrow.parquet.read_table(serial / "results.parquet").to_pylist()
    assert [r["run_id"] for r in table] == [r.id for r in spec.load(sweep_file).runs]
    bad = [r for r in table if r["status"] != "ok"]
    assert len(table) == RUNS and len(bad) == FAILING
    for r in bad:
        assert r["steps[1].load.constant_torque"] == 5.0
        assert r["error"].startswith("ModelFailed: rotor speed") and "outside the model's envelope" in r["error"]
        assert r["settling_time_s"] is None
    for r in table:
        if r["status"] == "ok":
            assert sum(v for k, v in r.items() if k.startswith("time_")) == pytest.approx(3.0)  # the duration
            assert r["time_sweeping_s"] > 0.5 and r["time_tracking_s"] > 0.0
            assert r["energy_in_j"] > max(r["energy_out_j"], 0.0)  # (0.3 N m during the sweep backdrives it)
    for r in table:  # --keep-bags: the run directory of each run that finished
        assert (serial / "runs" / r["run_id"] / "bag" / "metadata.yaml").is_file() == (r["status"] == "ok")
    assert (serial / "plot.png").stat().st_size > 0
    assert (serial / "results.csv").read_text().count("\n") == RUNS + 1


def test_local_cluster_gives_the_serial_results_and_a_rerun_skips_what_is_done(serial, sweep_file, tmp_path, capsys):
    out = tmp_path / "local"
    rc, stdout, stderr = finish(twm("sweep", sweep_file, "--workers", 2, "-o", out, "--no-progress"))
    assert rc == 1, stderr
    assert "on a LocalCluster (2 workers, 2 threads)" in stdout
    assert (out / "results.csv").read_text() == (serial / "results.csv").read_text()
    done = {p: p.stat().st_mtime_ns for p in records(out) if json.loads(p.read_text())["status"] == "ok"}
    assert len(done) == RUNS - FAILING

    assert cli.main(["sweep", str(sweep_file), "--serial", "-o", str(out), "--no-progress"]) == 1
    assert f"{RUNS - FAILING} done before, {FAILING} to run" in capsys.readouterr().out  # failed runs are retried
    assert {p: p.stat().st_mtime_ns for p in done} == done
    assert (out / "results.csv").read_text() == (serial / "results.csv").read_text()


@pytest.fixture
def dask_cluster(tmp_path):
    """A ``dask scheduler`` and two ``dask worker`` processes (no nanny: a killed worker stays dead) on
    localhost: (scheduler address, {worker name: process})."""
    logs, procs = tmp_path / "dask-logs", []
    logs.mkdir()

    def start(name, *args):
        with open(logs / f"{name}.log", "w") as log:
            procs.append(subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=log, stderr=log))
        return procs[-1]

    scheduler_file = tmp_path / "scheduler.json"
    try:
        start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
              "--scheduler-file", scheduler_file)
        wait_for(lambda: scheduler_file.is_file() and scheduler_file.stat().st_size > 0, "the scheduler", timeout=60)
        address = json.loads(scheduler_file.read_text())["address"]
        workers = {name: start(name, "worker", address, "--name", name, "--nthreads", "1", "--no-nanny",
                               "--no-dashboard", "--host", "127.0.0.1") for name in ("w1", "w2")}
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
        yield address, workers
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_scheduler_and_workers_give_the_serial_results_with_a_worker_killed_mid_sweep(serial, sweep_file, tmp_path,
                                                                                     dask_cluster):
    address, workers = dask_cluster
    out = tmp_path / "remote"
    with Client(address, timeout=60) as client:
        names = {addr: w["name"] for addr, w in client.scheduler_info(n_workers=-1)["workers"].items()}
        sweep = twm("sweep", sweep_file, "--scheduler", address, "-o", out, "--no-progress")
        running = {}

        def a_worker_runs_a_run():
            running.update((addr, keys) for addr, keys in client.processing().items()
                           if any(k.startswith("twm-run-") for k in keys))
            return running

        wait_for(a_worker_runs_a_run, "a worker running a run of the sweep", proc=sweep)
        addr, lost = next(iter(running.items()))
        workers[names[addr]].kill()
        finished_before = len(records(out))
        rc, stdout, stderr = finish(sweep)
        # each time one of the killed worker's tasks went to a worker (the scheduler's transition log)
        story = client.run_on_scheduler(lambda dask_scheduler: [t[0] for t in dask_scheduler.story(*lost)
                                                                if t[2] == "processing"])
    assert finished_before < RUNS, "the sweep was over before the worker was killed"
    assert rc == 1, stderr
    assert any(story.count(k) >= 2 for k in lost), f"no task of the killed worker ran again: {lost}, {story}"
    table = pyarrow.parquet.read_table(out / "results.parquet").column("run_id").to_pylist()
    assert table == [r.id for r in spec.load(sweep_file).runs]  # each run once, none lost
    assert (out / "results.csv").read_text() == (serial / "results.csv").read_text()  # (serial: with bags)


def test_ctrl_c_stops_the_local_cluster_cleanly_and_keeps_the_runs_that_finished(serial, sweep_file, tmp_path):
    out = tmp_path / "interrupted"
    sweep = twm("sweep", sweep_file, "--workers", 1, "-o", out, start_new_session=True)
    wait_for(lambda: records(out), "a first finished run", proc=sweep)
    os.killpg(sweep.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    rc, stdout, stderr = finish(sweep)
    kept = records(out)
    assert rc == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr, stderr
    assert 1 <= len(kept) < RUNS
    rows = pyarrow.parquet.read_table(out / "results.parquet").column("run_id").to_pylist()
    assert sorted(rows) == sorted(p.stem for p in kept)

    ok = {p: p.stat().st_mtime_ns for p in kept if json.loads(p.read_text())["status"] == "ok"}
    assert cli.main(["sweep", str(sweep_file), "--serial", "-o", str(out), "--no-progress"]) == 1
    assert (out / "results.csv").read_text() == (serial / "results.csv").read_text()
    assert {p: p.stat().st_mtime_ns for p in ok} == ok  # not run again
