"""``tribodem build-plugin``: build liggghts-tribo (fix tribocharge) with CMake."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``build-plugin`` subcommand."""
    p = subparsers.add_parser(
        "build-plugin",
        help="build the LIGGGHTS plugin and the liggghts-tribo driver",
        description="Configure (with an ABI check against Debian's LIGGGHTS 3.8) and build "
        "liggghts_plugin/ into the known build directory (default liggghts_plugin/build, or "
        "$TRIBODEM_PLUGIN_BUILD), where tribodem finds the driver.",
    )
    p.add_argument("--build-dir", default=None, help="build directory (default: the known place)")
    p.add_argument("--jobs", type=int, default=2, help="parallel compile jobs (default 2)")
    p.add_argument("--verbose", action="store_true", help="show the CMake and compiler output")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Build and print the driver path."""
    from pathlib import Path

    from tribodem.engine import build_plugin

    build_dir = Path(args.build_dir) if args.build_dir else None
    driver = build_plugin(build_dir=build_dir, jobs=args.jobs, quiet=not args.verbose)
    print(driver)
    return 0
