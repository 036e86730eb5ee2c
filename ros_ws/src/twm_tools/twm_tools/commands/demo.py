"""``twm demo``: the main job (not implemented yet; a later issue makes it real)."""

import argparse
import sys

PLAN = """\
twm demo will:
  1. run the default scenario headless: the USR60 motor model driven by the Shinsei-style driver emulation;
  2. record every topic to a rosbag2 MCAP bag under runs/<timestamp>/;
  3. convert the bag to a Rerun recording (.rrd) next to it;
  4. save a summary PNG of the run next to it.
"""

NOT_IMPLEMENTED_STATUS = 2


def register(subparsers):
    parser = subparsers.add_parser(
        "demo",
        help="run the default USR60 + Shinsei-driver scenario, record, convert and summarise (not implemented yet)",
        description=PLAN,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.set_defaults(func=run)
    return parser


def run(args):
    sys.stdout.write(PLAN)
    sys.stderr.write("twm demo: not implemented yet (a later issue makes it real).\n")
    return NOT_IMPLEMENTED_STATUS
