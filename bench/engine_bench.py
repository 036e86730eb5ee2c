"""The in-process engine (``twm run``): shipped scenarios end to end, recording included.

For ``demo`` (60 s) and ``fig3_41_uncooled`` (600 s): motor time over wall time of ``Engine.run()`` (start-up —
preset, cached map, numba code — the run and the bag closed), and the wall time of one 10 ms period split into
driver (its inputs, update and outputs), physics (the motor's outputs and its period) and recording (CDR and the
bag). Each scenario runs ``--runs`` times (default 3); figures are medians, ranges in brackets. Also the whole
``twm run demo`` command once per run (interpreter start, imports, the run), for what a user waits.

Ends with one JSON line: ``demo_realtime_factor``, ``fig3_41_realtime_factor`` and the per-period split.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from twm_tools import scenario
from twm_tools.engine import Engine

SCENARIOS = {"demo": "demo_realtime_factor", "fig3_41_uncooled": "fig3_41_realtime_factor"}


def once(name, tmp):
    s = scenario.load(name)
    engine = Engine(s, run_dir=os.path.join(tmp, f"{name}-{time.monotonic_ns()}"))
    result = engine.run()
    per_period = {k: 1e6 * v / result.ticks for k, v in engine.timings.items()}
    return s.duration / result.wall_time, per_period


def cli_once(tmp):
    twm = os.path.join(os.path.dirname(sys.executable), "twm")
    started = time.monotonic()
    subprocess.run([twm, "run", "demo", "-o", os.path.join(tmp, f"cli-{time.monotonic_ns()}"), "--no-progress"],
                   check=True, stdout=subprocess.DEVNULL)
    return 60.0 / (time.monotonic() - started)


def fmt(values):
    return f"{statistics.median(values):7.1f} ({min(values):.1f}-{max(values):.1f})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    figures = {}
    with tempfile.TemporaryDirectory(prefix="twm-engine-bench-") as tmp:
        once("example", tmp)  # load the map and the compiled code once before timing anything
        for name, key in SCENARIOS.items():
            factors, splits = [], []
            for _ in range(args.runs):
                factor, split = once(name, tmp)
                factors.append(factor)
                splits.append(split)
            figures[key] = round(statistics.median(factors), 1)
            split = {k: [s[k] for s in splits] for k in splits[0]}
            print(f"{name:18s} {fmt(factors)} x real time; per 10 ms period: "
                  + ", ".join(f"{k} {fmt(v)} us" for k, v in split.items()))
            for k, v in split.items():
                figures[f"{name}_{k}_us_per_period"] = round(statistics.median(v), 1)
        cli = [cli_once(tmp) for _ in range(args.runs)]
    figures["twm_run_demo_command_realtime_factor"] = round(statistics.median(cli), 1)
    print(f"`twm run demo` command end to end (interpreter, imports, run): {fmt(cli)} x real time")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
