"""``tribodem impact``: N normal impacts of one sphere on a steel plate (calibrates k_s)."""

from __future__ import annotations

import argparse

from tribodem.engine.interface import ENGINE_NAMES, LIGGGHTS


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``impact`` subcommand."""
    p = subparsers.add_parser(
        "impact",
        help="single-sphere impacts on a flat steel plate: charge per impact vs Hertz theory",
        description="Drop one sphere normally onto a flat steel mesh N times (no gravity, same "
        "speed each time) under liggghts-tribo, with the paper's materials and charge "
        "parameters unless overridden. Prints per impact the charge after it [C], the largest "
        "overlap [m] and the charged contact area [m²], the undamped Hertz values of the first "
        "impact, and q_inf [C].",
    )
    p.add_argument("--diameter", type=float, required=True, help="sphere diameter [m]")
    p.add_argument("--velocity", type=float, required=True, help="impact speed [m/s]")
    p.add_argument("--impacts", type=int, default=1, help="number of impacts N (default 1)")
    p.add_argument(
        "--restitution",
        type=float,
        default=1.0,
        help="restitution coefficient (default 1: undamped)",
    )
    p.add_argument(
        "--engine",
        choices=ENGINE_NAMES,
        default=LIGGGHTS,
        help="DEM engine (reference: the pure-numpy tribodem.refdem)",
    )
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        metavar="KEY=VALUE",
        default=[],
        help="override a parameter, e.g. k_s=0.01, youngs_particle=8.7e6, "
        "stiffness_correction=impact (repeatable)",
    )
    p.add_argument("--np", dest="nprocs", type=int, default=1, help="MPI ranks (default 1)")
    p.add_argument("--workdir", default=None, help="keep deck and log in this directory")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    """Run the experiment and print it."""
    from tribodem.cli._common import dump_json
    from tribodem.impact import impact_experiment, parse_overrides
    from tribodem.outpaths import check_output_dir

    if args.workdir is not None:
        check_output_dir(args.workdir, "--workdir")
    params = parse_overrides(args.overrides)
    result = impact_experiment(
        args.diameter,
        args.velocity,
        impacts=args.impacts,
        restitution=args.restitution,
        params=params,
        engine=args.engine,
        workdir=args.workdir,
        nprocs=args.nprocs,
    )
    if args.json:
        print(dump_json(result))
        return 0
    a = result["analytic"]
    print(f"{'impact':>6} {'charge [C]':>14} {'max_overlap [m]':>16} {'max_area [m2]':>14}")
    for k, row in enumerate(result["impacts"], start=1):
        print(
            f"{k:>6d} {row['charge']:>14.6e} {row['max_overlap']:>16.6e} {row['max_area']:>14.6e}"
        )
    print(f"{'Hertz':>6} {a['charge']:>14.6e} {a['max_overlap']:>16.6e} {a['max_area']:>14.6e}")
    print(f"q_inf = {result['q_inf']:.6e} C")
    return 0
