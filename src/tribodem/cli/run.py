"""``tribodem run CASE [-o RUN]``: deck, simulate and analyse in one command."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    from tribodem.cli.deck import add_case_arguments

    p = sub.add_parser(
        "run",
        help="render, simulate and analyse a case in one go",
        description="`tribodem deck CASE -o RUN`, then `tribodem simulate RUN`, "
        "then `tribodem analyse RUN` (when available). SI units.",
    )
    add_case_arguments(p)
    p.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="RUN",
        help="run directory (default: runs/<case name>)",
    )
    from tribodem.cli.simulate import add_rank_arguments

    add_rank_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress lines and no advice warnings")
    p.add_argument(
        "--engine",
        choices=["liggghts", "reference"],
        default="liggghts",
        help="DEM engine: LIGGGHTS + fix tribocharge, or the pure-numpy reference "
        "(tribodem.refdem, one core)",
    )
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    import importlib.util
    from pathlib import Path

    from tribodem.cli.deck import case_overrides, render_case
    from tribodem.cli.simulate import check_np, run_simulation

    if args.output is None:
        from tribodem.case import load_case

        name = load_case(args.case, overrides=case_overrides(args)).name
        args.output = str(Path("runs") / name)  # created by render_case, parents included
    if getattr(args, "engine", "liggghts") != "reference":
        check_np(args.nprocs, args.oversubscribe, warn=False)  # before rendering anything
    render_case(args, args.output, max(args.nprocs, 1))
    if getattr(args, "engine", "liggghts") == "reference":
        from tribodem.refdem.run import simulate_reference

        r = simulate_reference(args.output, report=None if args.quiet else print)
        print(
            f"simulated {args.output} with the reference engine: charge from step "
            f"{r.charge_start_step} to {r.end_step}, {r.wall_time:.1f} s wall time"
        )
    else:
        run_simulation(
            args.output,
            args.nprocs,
            resume=False,
            quiet=args.quiet,
            oversubscribe=args.oversubscribe,
        )
    if importlib.util.find_spec("tribodem.cli.analyse") is None:
        print(f"tribodem run: analysis not available; the run is in {args.output}")
        return 0
    from tribodem.cli import build_parser

    argv = ["analyse", args.output] + (["--quiet"] if args.quiet else [])
    sub = build_parser().parse_args(argv)
    return int(sub.func(sub) or 0)
