"""``twm sweep SPEC``: a scenario over many parameter values, a Dask task per run, one table of results."""

import argparse
import contextlib
import pathlib
import shutil
import sys
import time

SWEEP_HELP = """\
Run every run of the sweep file SPEC (a base scenario and the overrides of each run: model and driver
parameters, load, ambient, preset and rotor, scenario step values, as a grid, a list or random samples; the
format is described in twm_tools/sweep/spec.py) on the in-process engine, each run a Dask task: on an
embedded LocalCluster of one single-threaded worker process per core by default, or on the Dask cluster of
--scheduler ADDRESS. Each finished run is recorded under OUTPUT/runs/ at once, so Ctrl-C keeps what finished
and the same command again runs only the runs not done (runs are addressed by their inputs, not by the
code: after updating twm-emu, use a new OUTPUT). A failed run
is recorded with its error and the sweep goes on. At the end: OUTPUT/results.parquet and results.csv (a row
per run: its overrides and metrics, defined in twm_tools/sweep/metrics.py) and plot.png. Exit status 0 when
every run succeeded, 1 when some failed, 2 for a bad sweep file, 130 when interrupted."""


def register(subparsers):
    parser = subparsers.add_parser(
        "sweep",
        help="run a scenario over a grid/list/random sample of parameters on Dask: a table of metrics, plots",
        description=SWEEP_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("spec", help="the sweep file (YAML)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="run on the Dask cluster of this scheduler, e.g. "
                                                              "tcp://10.0.0.5:8786 (default: an embedded LocalCluster)")
    where.add_argument("--workers", type=int, metavar="N", help="worker processes of the LocalCluster (default: one "
                                                                "per usable core)")
    where.add_argument("--serial", action="store_true", help="run in this process, one run after the other (no Dask)")
    parser.add_argument("-o", "--output", help="output directory (default: runs/sweeps/<name>)")
    parser.add_argument("--keep-bags", action="store_true", help="also record every run's bag, in OUTPUT/runs/<id>/")
    parser.add_argument("--show", action="store_true", help="list the runs (id and overrides) and exit")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
    return parser


def _describe(run):
    return ", ".join(f"{k}={v!r}" for k, v in run.overrides.items()) or "the base scenario"


@contextlib.contextmanager
def _executor(args):
    """(a function (runs, keep_bags) -> iterator of (run, result) as they finish, where they run in words)."""
    if args.serial:
        from twm_tools.sweep.runs import execute

        yield (lambda runs, keep_bags: ((run, execute(run, keep_bags)) for run in runs)), "in this process, serially"
        return
    from twm_tools.sweep import cluster

    with cluster.connect(args.scheduler, args.workers) as client:
        where = f"the Dask cluster at {args.scheduler}" if args.scheduler else "a LocalCluster"
        yield (lambda runs, keep_bags: cluster.results(client, runs, keep_bags)), f"on {where} ({cluster.describe(client)})"


def _run_all(args, sweep, todo, out, records):
    """Run ``todo``, saving each run's record into ``records`` as it finishes; True if interrupted (Ctrl-C)."""
    from tqdm import tqdm

    from twm_tools.sweep import results

    ran, failures, interrupted, started = 0, 0, False, time.monotonic()
    bar = tqdm(total=len(todo), unit="run", desc=sweep.name, disable=args.no_progress, file=sys.stderr,
               dynamic_ncols=True, postfix={"failed": 0})
    try:
        with _executor(args) as (execute_all, where):
            bar.write(f"Running {len(todo)} runs {where}", file=sys.stdout)
            for r, result in execute_all(todo, args.keep_bags):
                records[r.id] = results.save(out, r, result)
                ran += 1
                if result["status"] != "ok":
                    failures += 1
                    bar.write(f"twm sweep: run {r.id} ({_describe(r)}) failed: {result['error']}", file=sys.stderr)
                bar.set_postfix(failed=failures, refresh=False)
                bar.update()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
    wall = time.monotonic() - started
    print(f"Ran {ran} runs in {wall:.1f} s ({ran / wall:.2f} runs/s), {failures} failed", flush=True)
    return interrupted


def run(args):
    from twm_tools.sweep import plots, results, spec

    if args.workers is not None and args.workers < 1:
        sys.stderr.write("twm sweep: --workers must be at least 1\n")
        return 2
    try:
        sweep = spec.load(args.spec)
    except spec.SweepError as exc:
        sys.stderr.write(f"twm sweep: {exc}\n")
        return 2
    if args.show:
        for r in sweep.runs:
            print(f"{r.index:5d}  {r.id}  {_describe(r)}")
        return 0
    out = pathlib.Path(args.output or pathlib.Path("runs") / "sweeps" / sweep.name)
    out.mkdir(parents=True, exist_ok=True)
    if not (out / "sweep.yaml").exists() or not (out / "sweep.yaml").samefile(args.spec):
        shutil.copyfile(args.spec, out / "sweep.yaml")
    records = {r.id: record for r in sweep.runs if (record := results.load(out, r.id))}
    todo = [r for r in sweep.runs if r.id not in records or records[r.id]["status"] != "ok"
            or (args.keep_bags and not results.bag_dir(out, r.id).is_dir())]
    scenario = sweep.runs[0].scenario
    print(f"Sweep {sweep.name}: {len(sweep.runs)} runs of {scenario.name} ({scenario.duration:g} s of motor time "
          f"each), {len(sweep.runs) - len(todo)} done before, {len(todo)} to run; output in {out}", flush=True)
    try:
        interrupted = bool(todo) and _run_all(args, sweep, todo, out, records)
    except OSError as exc:  # no scheduler at that address, a full disk
        sys.stderr.write(f"twm sweep: {exc}\n")
        return 1
    table = results.table(sweep, records)
    files = results.write(table, out)
    if sweep.plot and table.num_rows:
        files["plot"] = plots.plot(table, sweep.plot, out / "plot.png", sweep.sampled,
                                   title=": ".join(filter(None, (sweep.name, sweep.description))))
    files["run records"] = out / "runs"
    width = max(len(k) for k in files)
    for label, path in files.items():
        print(f"  {label:<{width}}  {path}")
    if interrupted:
        sys.stderr.write(f"twm sweep: interrupted; {table.num_rows} of {len(sweep.runs)} runs finished (kept in "
                         f"{out}); the same command runs the rest\n")
        return 130
    failed = table.column("status").to_pylist().count("failed")
    if failed:
        sys.stderr.write(f"twm sweep: {failed} of {len(sweep.runs)} runs failed (their errors: the error column of "
                         f"{files['results (CSV)']})\n")
        return 1
    return 0
