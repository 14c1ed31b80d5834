"""``tribodem run CASE [-o RUN]``: deck, simulate and analyse in one command (the engine,
``--engine``, is :func:`tribodem.engine.get_engine`'s)."""

from __future__ import annotations

import argparse
from typing import Any

from tribodem.cli.options import add_json_option
from tribodem.engine.interface import ENGINE_NAMES, LIGGGHTS

FIT_KEYS = (
    "k_c",
    "k_c_stderr",
    "sigma_0",
    "sigma_0_stderr",
    "sigma_inf",
    "sigma_inf_stderr",
    "r2",
    "t_span",
    "n_points",
    "extrapolated",
    "sigma_inf_fixed",
    "ok",
    "message",
    "fixed_sigma_inf",
    "data_problems",
)
"""The ``RUN/analysis/fit.json`` keys ``tribodem run --json`` repeats: the eq. 9 fit
(:class:`tribodem.analysis.fit.ChargingFit`), the fit with σ_∞ fixed and the data problems."""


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
        choices=list(ENGINE_NAMES),
        default=LIGGGHTS,
        help="DEM engine: LIGGGHTS + fix tribocharge, or the pure-numpy reference "
        "(tribodem.refdem, one core)",
    )
    add_json_option(p, "run_dir, status, steps, wall_time and the k_c fit keys of fit.json")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    from tribodem.cli._common import dump_json, stdout_for_json

    with stdout_for_json(args.json) as stdout:
        rec, code = _run(args)
    if args.json:
        print(dump_json(rec), file=stdout)
    return code


def _run(args: argparse.Namespace) -> tuple[dict[str, Any], int]:
    """Deck, simulate, analyse; (the ``--json`` record, exit code)."""
    import importlib.util
    import json
    from pathlib import Path

    from tribodem.cli.deck import case_overrides, render_case
    from tribodem.cli.simulate import check_np, run_simulation, simulation_record

    if args.output is None:
        from tribodem.case import load_case

        name = load_case(args.case, overrides=case_overrides(args)).name
        args.output = str(Path("runs") / name)  # created by render_case, parents included
    engine = getattr(args, "engine", LIGGGHTS)
    check_np(args.nprocs, args.oversubscribe, warn=False, engine=engine)  # before rendering
    render_case(args, args.output, max(args.nprocs, 1))
    res = run_simulation(
        args.output,
        args.nprocs,
        resume=False,
        quiet=args.quiet,
        oversubscribe=args.oversubscribe,
        engine=engine,
    )
    rec = simulation_record(res)
    if importlib.util.find_spec("tribodem.cli.analyse") is None:
        print(f"tribodem run: analysis not available; the run is in {args.output}")
        return rec, 0
    from tribodem.cli import build_parser

    argv = ["analyse", args.output] + (["--quiet"] if args.quiet else [])
    sub = build_parser().parse_args(argv)
    code = int(sub.func(sub) or 0)
    fit_json = Path(args.output) / "analysis" / "fit.json"
    if fit_json.is_file():
        fit = json.loads(fit_json.read_text())
        rec.update({k: fit[k] for k in FIT_KEYS if k in fit})
    return rec, code
