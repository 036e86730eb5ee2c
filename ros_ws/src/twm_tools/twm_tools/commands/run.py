"""``twm run SCENARIO``: run a scenario against the model and driver nodes, recording everything."""

import argparse
import pathlib
import sys
import time

RUN_HELP = """\
Run SCENARIO (a shipped name, see --list, or a YAML file) and record every twm topic to
runs/<scenario>-<timestamp>/bag/. Headless by default: the in-process engine runs the driver logic, the motor
and the scenario in lockstep in this process (deterministic, as fast as the physics allows). --graph runs the
same headless lockstep with fresh twm_model and twm_driver nodes over ROS 2 (in a private domain): the same
states, bit for bit, slower. --realtime runs the nodes on the wall clock in your ROS domain, so other tools
(twm view --live, twm record) can watch it. The scenario format is described in twm_tools/scenario.py and the
README."""


def register(subparsers):
    parser = subparsers.add_parser(
        "run",
        help="run a scenario (headless stepping or --realtime), recording it under runs/",
        description=RUN_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("scenario", nargs="?", help="shipped scenario name or path to a scenario YAML file")
    parser.add_argument("--list", action="store_true", help="list the shipped scenarios and exit")
    parser.add_argument("--show", action="store_true", help="print the scenario's timeline and exit")
    how = parser.add_mutually_exclusive_group()
    how.add_argument("--graph", action="store_true", help="headless lockstep with the real nodes over ROS 2")
    how.add_argument("--realtime", action="store_true", help="the real nodes on the wall clock (model mode realtime)")
    parser.add_argument("-o", "--output", help="run directory (default: runs/<scenario>-<timestamp>)")
    parser.add_argument("--domain-id", type=int, help="ROS domain (default: private for stepping, yours for realtime)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE",
                        help="override a start parameter, e.g. model.ambient_temperature=30 or driver.encoder=true")
    parser.add_argument("--rrd", action="store_true", help="also convert the bag to run.rrd for Rerun")
    parser.add_argument("--summary", action="store_true", help="also save summary.png")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
    return parser


def make_runner(scenario, *, graph=False, realtime=False, domain_id=None, **kwargs):
    """The runner of a scenario: the in-process engine (default), or the nodes on a graph in headless
    lockstep (``graph``) or on the wall clock (``realtime``). ``run()`` returns a RunResult."""
    if graph or realtime:
        from twm_tools.scenario_runner import ScenarioRunner

        return ScenarioRunner(scenario, mode="realtime" if realtime else "stepping", domain_id=domain_id, **kwargs)
    from twm_tools.engine import Engine

    return Engine(scenario, **kwargs)


def parse_overrides(items):
    import yaml

    model, driver = {}, {}
    for item in items:
        key, sep, value = item.partition("=")
        node, dot, name = key.partition(".")
        if not sep or not dot or node not in ("model", "driver") or not name:
            raise ValueError(f"--set {item!r}: expected model.PARAM=VALUE or driver.PARAM=VALUE")
        parsed = yaml.safe_load(value) if value else ""
        if not isinstance(parsed, (bool, int, float, str)):
            parsed = value
        (model if node == "model" else driver)[name] = parsed
    return model, driver


def outputs(result, *, rrd=False, summary=False, screenshot=False, progress=True, screenshot_at=None):
    """Convert/plot a finished run; returns {label: path} of what exists."""
    files = {"run directory": result.run_dir, "bag (rosbag2 MCAP)": result.bag}
    if rrd:
        from tqdm import tqdm

        from twm_tools.rerun_view import convert

        rrd_path = result.run_dir / "run.rrd"
        bar = tqdm(total=0, unit="msg", desc="converting to .rrd", file=sys.stderr, leave=False, disable=not progress)

        def on_progress(done, total):
            bar.total = total
            bar.n = done
            bar.refresh()

        convert(result.bag, rrd_path, progress=on_progress)
        bar.close()
        files["Rerun recording"] = rrd_path
        if screenshot:
            from twm_tools.rerun_view import screenshot as take

            try:
                files["Rerun screenshot"] = pathlib.Path(take(rrd_path, result.run_dir / "rerun.png", at=screenshot_at))
            except Exception as exc:  # noqa: BLE001 - the screenshot is a bonus; say why it is missing
                sys.stderr.write(f"(no Rerun screenshot: {str(exc).splitlines()[0]})\n")
    if summary:
        from twm_tools.summary import plot

        files["summary figure"] = pathlib.Path(plot(result.bag, result.run_dir / "summary.png",
                                                    title=f"{result.scenario} ({result.mode})"))
    return files


def print_outputs(files, elapsed=None):
    width = max(len(k) for k in files)
    for label, path in files.items():
        print(f"  {label:<{width}}  {path}")
    print("Open them with:")
    if "Rerun recording" in files:
        print(f"  rerun {files['Rerun recording']}          # the Rerun viewer (pip package rerun-sdk, in .venv/bin)")
    print(f"  twm view {files['run directory']}        # the same, converting the bag first if needed")
    print(f"  twm bag info {files['bag (rosbag2 MCAP)']}")
    print(f"  twm replay {files['bag (rosbag2 MCAP)']}     # publish it again into a graph")
    if "summary figure" in files:
        print(f"  xdg-open {files['summary figure']}")


def run(args):
    from twm_tools import scenario as scenarios

    if args.list:
        for name in scenarios.packaged():
            s = scenarios.load(name)
            print(f"{name:<20} {s.duration:>7g} s  {s.description}")
        return 0
    if not args.scenario:
        sys.stderr.write("twm run: name a scenario (twm run --list shows the shipped ones)\n")
        return 2
    try:
        scenario = scenarios.load(args.scenario)
        model, driver = parse_overrides(args.set)
        scenarios.check_overrides(scenario, model, driver)
    except (scenarios.ScenarioError, ValueError) as exc:
        sys.stderr.write(f"twm run: {exc}\n")
        return 2
    if args.show:
        print(scenario.summary())
        return 0
    from twm_tools.scenario_runner import RunError

    runner = make_runner(scenario, graph=args.graph, realtime=args.realtime, run_dir=args.output,
                         domain_id=args.domain_id, model_params=model, driver_params=driver,
                         progress=not args.no_progress)
    started = time.monotonic()
    how = "in-process engine" if not (args.graph or args.realtime) else f"{runner.mode} on the ROS graph"
    print(f"Running {scenario.name} ({how}, {scenario.duration:g} s of motor time) into {runner.run_dir}", flush=True)
    try:
        result = runner.run()
    except RunError as exc:
        sys.stderr.write(f"twm run: {exc}\n")
        return 1
    except KeyboardInterrupt:
        sys.stderr.write(f"twm run: interrupted; what was recorded is in {runner.run_dir}\n")
        return 130
    print(f"Ran {result.sim_duration:.2f} s of {scenario.name} in {result.wall_time:.1f} s wall time "
          f"({result.ticks} steps, {result.messages} messages recorded)")
    files = outputs(result, rrd=args.rrd, summary=args.summary, progress=not args.no_progress)
    print_outputs(files, time.monotonic() - started)
    return 0
