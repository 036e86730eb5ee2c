"""``twm replay BAG``: publish a bag's topics into the graph with their recorded timing (or following /clock)."""

import argparse

from twm_tools import replay


def register(subparsers):
    parser = subparsers.add_parser(
        "replay",
        help="publish a bag's topics with their recorded timing (rate, offset, topics, remap, loop, /clock)",
        description=(
            "Publish the messages of BAG into the running graph. By default with their recorded timing "
            "(scaled by --rate); --clock also publishes /clock from the bag so nodes with use_sim_time follow "
            "it. --follow-clock is the headless lockstep mode: a stepping model owns /clock and on each tick t "
            "the messages stamped <= t are published (replaying driver commands into a fresh model this way "
            "reproduces the recorded run exactly)."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    replay.add_arguments(parser)
    parser.set_defaults(func=replay.run)
    return parser
