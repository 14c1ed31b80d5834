"""``tribodem estimate CASE [--np N]``: steps, spheres, memory, wall time and core-hours."""

from __future__ import annotations

import argparse

from tribodem.cli.options import add_set_option


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "estimate",
        help="estimate steps, memory, wall time and core-hours of a case on N ranks",
        description="Resolve CASE (geometry, timestep) and print its settling and rotation "
        "steps, primary spheres, memory per rank and in total, wall time and core-hours "
        "on N MPI ranks, from the single-rank cost and the parallel efficiency measured "
        "on this machine (model and figures: tribodem.deck.cost). Nothing is written.",
    )
    p.add_argument("case", help="case file (.toml), e.g. cases/pei2015-dmax-III.toml")
    add_set_option(
        p,
        "override one case value (repeatable), as for tribodem deck",
    )
    p.add_argument("--np", type=int, default=1, dest="nprocs", metavar="N", help="MPI ranks (1)")
    p.add_argument("--json", action="store_true", help="print the estimate as JSON")
    p.set_defaults(func=handler)


def _bytes(n: float) -> str:
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    if seconds < 172800:
        return f"{seconds / 3600:.3g} h"
    return f"{seconds / 86400:.3g} days"


def format_estimate(name: str, e) -> str:
    """The text report of a :class:`tribodem.deck.cost.CostEstimate` of case ``name``."""
    mesh = "turning mesh" if e.rotating_mesh else "static mesh"
    return "\n".join(
        [
            f"case {name}: {e.particles} particles, {e.spheres} primary spheres, "
            f"timestep {e.timestep:.4g} s",
            f"  steps        {e.steps:,} = {e.settle_steps:,} settling ({e.settle_time:.3g} s "
            f"assumed) + {e.rotate_steps:,} rotation ({mesh})",
            f"  ranks        {e.nprocs}: {e.atoms_per_rank:,.0f} spheres per rank, "
            f"{e.ghost_ratio:.2f} ghosts per sphere, efficiency {e.efficiency:.2f}",
            f"  step         {e.seconds_per_step * 1e3:.3g} ms on {e.nprocs} rank(s)",
            *(
                [
                    f"  grid         {e.grid} (tribodem.deck.grid): fullest rank "
                    f"{e.owned_max:,.0f} spheres (imbalance {e.imbalance:.2f}), up to "
                    f"{e.ghosts_max:,.0f} ghosts; with them efficiency {e.grid_efficiency:.2f}"
                ]
                if e.nprocs > 1
                else []
            ),
            f"  wall time    {_duration(e.wall_seconds)}",
            f"  core-hours   {e.core_hours:.3g}",
            f"  memory       {_bytes(e.memory_per_rank)} per rank, {_bytes(e.memory_total)} "
            "in total",
            f"  scaling      efficiency stays >= 0.5 up to {e.useful_ranks} ranks (model)",
            "  (costs measured on a shared 2-core machine; model and its error: "
            "tribodem.deck.cost)",
        ]
    )


def handler(args: argparse.Namespace) -> int:
    import sys

    from tribodem.case import load_case, resolve_case
    from tribodem.cli._common import dump_json
    from tribodem.deck.cost import estimate
    from tribodem.errors import UsageError

    if args.nprocs < 1:
        raise UsageError(f"--np {args.nprocs}: must be >= 1")
    case = load_case(args.case, overrides=args.overrides)
    res = resolve_case(case, check=False)
    e = estimate(res, args.nprocs)
    if args.json:
        print(dump_json({"case_name": case.name, **e.record()}))
    else:
        print(format_estimate(case.name, e))
    if res.timestep > res.timestep_limit and not case.run.force_timestep:
        print(
            f"tribodem: warning: timestep {res.timestep:.3g} s is above the stable limit "
            f"{res.timestep_limit:.3g} s; tribodem deck refuses it without --force-timestep",
            file=sys.stderr,
        )
    return 0
