"""Command-line options shared by several subcommands (no heavy imports: ``--help`` stays fast)."""

from __future__ import annotations

import argparse

__all__ = ["add_set_option"]


def add_set_option(
    parser: argparse.ArgumentParser | argparse._ArgumentGroup,
    help: str = "override one case value (repeatable)",
) -> None:
    """Add the case override ``--set TABLE.KEY=VALUE`` (repeatable) as ``args.overrides``."""
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="TABLE.KEY=VALUE",
        help=help,
    )
