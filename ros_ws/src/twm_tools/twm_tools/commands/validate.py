"""``twm validate``: predicted vs measured performance (Table 4.1) and the thesis's qualitative checks."""

from twm_model.reports import validation


def register(subparsers):
    parser = subparsers.add_parser("validate", help="model vs Table 4.1: Markdown, CSV and PNGs",
                                   description=validation.__doc__)
    validation.add_arguments(parser)
    parser.set_defaults(func=validation.run_from_args)
    return parser
