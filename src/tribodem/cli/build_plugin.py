"""``tribodem build-plugin``: build liggghts-tribo (fix tribocharge) with CMake."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``build-plugin`` subcommand."""
    p = subparsers.add_parser(
        "build-plugin",
        help="build the LIGGGHTS plugin and the liggghts-tribo driver",
        description="Configure (with an ABI check against Debian's LIGGGHTS 3.8) and build "
        "the plugin sources shipped with tribodem ($TRIBODEM_PLUGIN_SOURCE overrides) into "
        "the known build directory ($TRIBODEM_PLUGIN_BUILD, else "
        "$XDG_DATA_HOME/tribodem/plugin-build, default ~/.local/share/tribodem/plugin-build), "
        "where every tribodem command and job.slurm find the driver. Prints the driver path.",
    )
    p.add_argument("--build-dir", default=None, help="build directory (default: the known place)")
    p.add_argument("--jobs", type=int, default=2, help="parallel compile jobs (default 2)")
    p.add_argument("--verbose", action="store_true", help="show the CMake and compiler output")
    p.add_argument(
        "--where",
        action="store_true",
        help="build nothing: print the driver tribodem would run (an error if there is none)",
    )
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Build (or with ``--where`` only find) and print the driver path."""
    from pathlib import Path

    from tribodem.plugin import build_plugin, find_driver

    if args.where:
        print(find_driver())
        return 0
    build_dir = Path(args.build_dir) if args.build_dir else None
    driver = build_plugin(build_dir=build_dir, jobs=args.jobs, quiet=not args.verbose)
    print(driver)
    return 0
