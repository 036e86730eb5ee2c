"""``twm bag``: look into a bag (``info``) and repair/re-index one whose recorder was killed (``repair``)."""

import sys

from twm_tools.bag_reader import Bag, BagError
from twm_tools.bag_writer import repair


def register(subparsers):
    parser = subparsers.add_parser(
        "bag",
        help="bag utilities: info, repair (re-index a bag cut short by a killed recorder)",
        description="Bag utilities for rosbag2 MCAP bags (directories with metadata.yaml and an .mcap file).",
    )
    sub = parser.add_subparsers(dest="bag_command", metavar="ACTION", title="actions")
    info = sub.add_parser("info", help="topics, types, message counts, duration", description="Summarise a bag.")
    info.add_argument("bag", help="bag directory or .mcap file")
    info.set_defaults(func=run_info)
    rep = sub.add_parser(
        "repair",
        help="rebuild the summary, indexes and metadata.yaml from the readable chunks",
        description=(
            "Rebuild a bag's .mcap from every complete chunk (a recorder killed with SIGKILL leaves a file "
            "without summary or footer, possibly ending in a half-written chunk) and rewrite metadata.yaml. "
            "The original file is kept as <file>.orig unless --no-backup."
        ),
    )
    rep.add_argument("bag", help="bag directory or .mcap file")
    rep.add_argument("--no-backup", action="store_true", help="do not keep the original file")
    rep.set_defaults(func=run_repair)
    parser.set_defaults(func=lambda args: _no_action(parser))
    return parser


def _no_action(parser):
    parser.print_usage(sys.stderr)
    sys.stderr.write("twm bag: choose an action: info or repair (twm bag --help)\n")
    return 2


def run_info(args):
    """Print the summary; exit 1 with what is wrong when the bag cannot be read or its data is damaged."""
    try:
        with Bag(args.bag) as bag:
            print(bag.info())
            problems = bag.verify()
    except BagError as exc:
        sys.stderr.write(f"twm bag info: {exc}\n")
        return 1
    for problem in problems:
        sys.stderr.write(f"twm bag info: {problem}\n")
    return 1 if problems else 0


def run_repair(args):
    try:
        report = repair(args.bag, backup=not args.no_backup)
    except (FileNotFoundError, ValueError) as exc:
        sys.stderr.write(f"twm bag repair: {exc}\n")
        return 1
    print(report)
    if report.lost != 0:  # written without them: say so in the exit status too
        lost = "messages" if report.lost is None else f"{report.lost} messages"
        sys.stderr.write(f"twm bag repair: {report.mcap}: {lost} in damaged bytes could not be recovered\n")
        return 1
    return 0
