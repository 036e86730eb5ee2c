"""``twm demo``: the main job. Run the default scenario headless, record it, convert it for Rerun, summarise."""

import argparse
import sys
import time

PLAN = """\
twm demo:
  1. runs the default scenario `demo` headless in the in-process engine (deterministic; --graph: the same with
     the real nodes over ROS 2): the USR60 motor model driven by the Shinsei-style driver emulation -
     start-up sweep, speed steps, a load step, a warm-up segment;
  2. records every topic to a rosbag2 MCAP bag under runs/demo-<timestamp>/bag/;
  3. converts the bag to a Rerun recording runs/demo-<timestamp>/run.rrd (and takes a headless screenshot
     of it, rerun.png, when the machine can render);
  4. saves a summary PNG of the run, runs/demo-<timestamp>/summary.png;
  5. prints where each file is and how to open it.
"""


def register(subparsers):
    parser = subparsers.add_parser(
        "demo",
        help="run the default USR60 + Shinsei-driver scenario headless, record, convert for Rerun, summarise",
        description=PLAN,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--scenario", default="demo", help="scenario to run instead of `demo`")
    parser.add_argument("-o", "--output", help="run directory (default: runs/<scenario>-<timestamp>)")
    parser.add_argument("--graph", action="store_true", help="run the real nodes over ROS 2 (headless lockstep)")
    parser.add_argument("--no-screenshot", action="store_true", help="skip the headless Rerun screenshot")
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    parser.set_defaults(func=run)
    return parser


def run(args):
    from twm_tools import scenario as scenarios
    from twm_tools.commands.run import make_runner, outputs, print_outputs
    from twm_tools.scenario_runner import RunError
    from twm_tools.summary import numbers

    started = time.monotonic()
    try:
        scenario = scenarios.load(args.scenario)
    except scenarios.ScenarioError as exc:
        sys.stderr.write(f"twm demo: {exc}\n")
        return 2
    runner = make_runner(scenario, graph=args.graph, run_dir=args.output, progress=not args.no_progress)
    print(f"twm demo: {scenario.description}", flush=True)
    print(f"  running {scenario.duration:g} s of motor time headless into {runner.run_dir}", flush=True)
    try:
        result = runner.run()
    except RunError as exc:
        sys.stderr.write(f"twm demo: {exc}\n")
        return 1
    except KeyboardInterrupt:
        sys.stderr.write(f"twm demo: interrupted; what was recorded is in {runner.run_dir}\n")
        return 130
    print(f"  ran {result.sim_duration:.2f} s in {result.wall_time:.1f} s ({result.ticks} steps, "
          f"{result.messages} messages)", flush=True)
    files = outputs(result, rrd=True, summary=True, screenshot=not args.no_screenshot, progress=not args.no_progress)
    n = numbers(result.bag)
    print(f"  max speed {n['max_speed_rad_s']:.2f} rad/s, max output power {n['max_output_power_w']:.2f} W, "
          f"max efficiency {100 * n['max_efficiency']:.1f} %, final stator temperature "
          f"{n['final_stator_temperature_c']:.2f} degC")
    print(f"  driver states: {' -> '.join(n['driver_states'])}")
    print(f"twm demo: done in {time.monotonic() - started:.0f} s. Files:")
    print_outputs(files)
    return 0
