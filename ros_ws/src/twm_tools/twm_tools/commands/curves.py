"""``twm curves``: speed-torque curves of a motor preset to PNG and CSV."""

from twm_model.reports import curves


def register(subparsers):
    parser = subparsers.add_parser("curves", help="speed-torque curves of a preset (PNG + CSV)",
                                   description=curves.__doc__)
    curves.add_arguments(parser)
    parser.set_defaults(func=curves.run_from_args)
    return parser
