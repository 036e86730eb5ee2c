"""Subcommands of ``twm``: one module per subcommand, each exposing ``register(subparsers)``."""
