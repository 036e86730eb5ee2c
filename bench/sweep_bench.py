"""Throughput of ``twm sweep`` on the embedded LocalCluster with 1 and 2 workers.

A 64-run sweep (8 amplitude-hold tracking gains x 8 load steps) of the 10 s scenario of
``sweeps/amplitude_hold_gain.yaml``, run as a user runs it (``twm sweep SPEC --workers N``, a fresh output
directory each time, so nothing is skipped): the wall time of the whole command (start-up, the cluster, the
workers' first imports and map loads, the runs, the results and plot), and from it runs per second.
1-worker and 2-worker sweeps alternate, ``--repeats`` times each; the results of every sweep must be the same
table. Prints each sweep, the medians and ranges, and ends with one JSON line.
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "sweeps" / "amplitude_hold_gain.yaml"
GAINS = [300.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0, 15000.0, 30000.0]  # [Hz/s]
LOADS = [0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14]  # [N m]


def sweep_file(folder):
    example = yaml.safe_load(EXAMPLE.read_text())
    assert example["scenario"]["duration"] == 10.0
    spec = {"schema": "twm-sweep/1", "name": "sweep_bench", "scenario": example["scenario"],
            "grid": {"driver.tracking.amplitude_gain_hz_per_s": GAINS, "steps[1].load.constant_torque": LOADS},
            "metrics": example["metrics"]}
    path = folder / "sweep_bench.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def timed_sweep(twm, spec, out, workers):
    """Wall time [s] of ``twm sweep`` with ``workers`` workers, and its results table (CSV text)."""
    start = time.monotonic()
    subprocess.run([twm, "sweep", str(spec), "--workers", str(workers), "-o", str(out), "--no-progress"], check=True,
                   stdout=subprocess.DEVNULL)
    return time.monotonic() - start, (out / "results.csv").read_text()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="sweeps per worker count (default 3)")
    args = parser.parse_args()
    twm = str(pathlib.Path(sys.executable).with_name("twm"))
    walls, tables = {1: [], 2: []}, set()
    with tempfile.TemporaryDirectory(prefix="twm-sweep-bench-") as tmp:
        spec = sweep_file(pathlib.Path(tmp))
        runs = len(GAINS) * len(LOADS)
        print(f"{runs} runs of 10 s, load average before: {os.getloadavg()[0]:.2f}")
        for k in range(args.repeats):
            for workers in (1, 2):
                wall, table = timed_sweep(twm, spec, pathlib.Path(tmp) / f"out-{workers}-{k}", workers)
                walls[workers].append(wall)
                tables.add(table)
                print(f"  {workers} worker(s): {wall:6.1f} s wall, {runs / wall:5.2f} runs/s")
        print(f"load average after: {os.getloadavg()[0]:.2f}; results identical in every sweep: {len(tables) == 1}")
    figures = {"runs": runs, "scenario_s": 10.0}
    for workers, label in ((1, "1_worker"), (2, "2_workers")):
        median = statistics.median(walls[workers])
        print(f"{workers} worker(s): median {median:.1f} s ({min(walls[workers]):.1f}-{max(walls[workers]):.1f}), "
              f"{runs / median:.2f} runs/s")
        figures[f"wall_s_{label}"] = round(median, 1)
        figures[f"runs_per_s_{label}"] = round(runs / median, 3)
    figures["scaling_2_workers"] = round(statistics.median(walls[1]) / statistics.median(walls[2]), 2)
    figures["results_identical"] = len(tables) == 1
    print(f"scaling with 2 workers: {figures['scaling_2_workers']:.2f}x")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
