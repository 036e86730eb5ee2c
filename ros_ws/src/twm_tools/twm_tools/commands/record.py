"""``twm record``: record topics of a running graph into a rosbag2 MCAP bag (the twm_recorder node)."""

import argparse

from twm_tools import recorder


def register(subparsers):
    parser = subparsers.add_parser(
        "record",
        help="record topics of a running graph to a rosbag2 MCAP bag (default: twm's topics)",
        description=(
            "Record topics to a bag directory (metadata.yaml + .mcap, rosbag2 format 9). Stop with Ctrl-C, "
            "SIGTERM or --duration: everything received is written. A recorder killed with SIGKILL loses at "
            "most the open chunk (--chunk-interval); repair such a bag with `twm bag repair BAG`."
        ),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    recorder.add_arguments(parser)
    parser.set_defaults(func=recorder.run)
    return parser
