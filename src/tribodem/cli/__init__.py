"""The ``tribodem`` command line: ``main(argv) -> int``.

Each subcommand lives in its own module ``tribodem.cli.<name>`` that defines
``add_parser(subparsers)``; the parser it adds sets ``func`` to a handler
``handler(args) -> int``. To add a subcommand, write the module and append its
name to :data:`COMMANDS`. Heavy imports (numpy, trimesh, matplotlib) stay inside
handlers so ``tribodem --help`` is fast.

Only this module catches :class:`tribodem.errors.TribodemError`: it prints the
one-line message to stderr and returns the error's exit code (no traceback): 1 for a
command that ran and failed, 2 for a wrong command line (:mod:`tribodem.errors`).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

from tribodem import __version__
from tribodem.errors import EXIT_USAGE, TribodemError

COMMANDS: list[str] = [
    "describe",
    "shape",
    "drum",
    "analyse",
    "compare",
    "build_plugin",
    "impact",
    "deck",
    "simulate",
    "run",
    "spheres",
    "advise",
    "estimate",
    "sweep",
]
"""Subcommand modules, in the order ``--help`` lists them."""


def _format_warning(message, category, filename, lineno, line=None):
    return f"tribodem: warning: {message}\n"


@contextmanager
def cli_warning_format() -> Iterator[None]:
    """Print warnings as one ``tribodem: warning: MESSAGE`` line while the block runs, then
    restore the previous ``warnings.formatwarning`` (also on an exception), so a program
    that calls :func:`main` keeps its own format. Filters and ``showwarning`` are untouched
    (``pytest.warns`` and ``warnings.catch_warnings(record=True)`` still see the warnings)."""
    previous = warnings.formatwarning
    warnings.formatwarning = _format_warning
    try:
        yield
    finally:
        warnings.formatwarning = previous


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every subcommand in :data:`COMMANDS` added."""
    parser = argparse.ArgumentParser(
        prog="tribodem",
        description="Contact electrification of non-spherical particles in DEM "
        "(LIGGGHTS 3.8 + fix tribocharge). SI units throughout.",
    )
    parser.add_argument("--version", action="version", version=f"tribodem {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"tribodem.cli.{name}")
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    try:
        with cli_warning_format():  # the one-line format only while the command runs
            return int(args.func(args) or 0)
    except TribodemError as exc:
        print(f"tribodem {args.command}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"tribodem {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
