"""``twm preset``: draw a preset's cross-sections and B0,N mode shapes (as Figures 5.3/5.4) to PNG."""

from twm_model.reports import plots


def register(subparsers):
    parser = subparsers.add_parser("preset", help="plot a preset's cross-sections and mode shapes (PNG)",
                                   description=__doc__)
    parser.add_argument("preset", help="preset name (usr60, mock_shinsei, one_sided, two_sided) or YAML path")
    parser.add_argument("--rotor", help="rotor key of the preset's array (default: the preset's selection)")
    parser.add_argument("-o", "--output", default="modes.png", help="PNG file to write (default modes.png)")
    parser.set_defaults(func=_run)
    return parser


def _run(args):
    argv = [args.preset, "-o", args.output] + (["--rotor", args.rotor] if args.rotor else [])
    return plots.main(argv)
