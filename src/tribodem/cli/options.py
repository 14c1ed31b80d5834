"""Command-line options shared by several subcommands (no heavy imports: ``--help`` stays fast)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["add_deprecated_alias", "add_json_option", "add_set_option"]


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


def add_json_option(parser: argparse.ArgumentParser, what: str) -> None:
    """Add ``--json``: print one JSON object (``what``) on stdout at the end, nothing else
    on stdout (progress and notes go to stderr)."""
    parser.add_argument(
        "--json",
        action="store_true",
        help=f"print one JSON object on stdout at the end ({what}); progress on stderr",
    )


class _DeprecatedAlias(argparse.Action):
    """Store like the option ``self.new`` and print a one-line deprecation note on stderr."""

    def __init__(self, option_strings: list[str], dest: str, new: str, **kwargs: Any) -> None:
        self.new = new
        super().__init__(option_strings, dest, **kwargs)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        print(
            f"{parser.prog}: warning: {option_string} is deprecated; use {self.new}",
            file=sys.stderr,
        )
        setattr(namespace, self.dest, values)


def add_deprecated_alias(
    parser: argparse.ArgumentParser, old: str, new: str, dest: str, type: Any = None
) -> None:
    """Accept ``old`` as a hidden alias of ``new`` (same ``dest``): it still works and
    prints ``PROG: warning: OLD is deprecated; use NEW`` on stderr."""
    parser.add_argument(
        old, dest=dest, type=type, action=_DeprecatedAlias, new=new, help=argparse.SUPPRESS
    )
