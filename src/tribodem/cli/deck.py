"""``tribodem deck CASE -o RUN``: render a case into a run directory (no simulation)."""

from __future__ import annotations

import argparse


def add_case_arguments(p: argparse.ArgumentParser) -> None:
    """CASE, ``--set`` and ``--force`` (shared by deck and run)."""
    p.add_argument("case", help="case file (.toml), e.g. cases/quick.toml")
    p.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="TABLE.KEY=VALUE",
        help="override one case value before validation (repeatable), e.g. "
        "--set drum.rpm=20 --set particles.count=50; recorded in RUN/case.toml and "
        "run.json",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing run directory; also accept a timestep above the stable limit",
    )


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "deck",
        help="render a case into a run directory (deck, templates, drum, run.json, job.slurm)",
        description="Validate CASE, build the particle geometry (shape, sphere "
        "tree, mass properties) and write RUN/{in.tribodem, particles/, drum.stl, "
        "case.toml, run.json, job.slurm}. Run it with `tribodem simulate RUN` or "
        "`sbatch RUN/job.slurm`. SI units.",
    )
    add_case_arguments(p)
    p.add_argument("-o", "--output", required=True, metavar="RUN", help="run directory to write")
    p.add_argument(
        "--slurm-tasks",
        type=int,
        default=4,
        metavar="N",
        help="MPI ranks the SLURM script requests (4)",
    )
    p.set_defaults(func=handler)


def render_case(args: argparse.Namespace, run_dir: str, nprocs: int) -> object:
    """Load, resolve and write the case of ``args`` into ``run_dir``; print a summary."""
    import dataclasses
    import sys

    from tribodem.case import load_case, resolve_case
    from tribodem.deck.cost import estimate_seconds
    from tribodem.deck.rundir import check_run_dir, write_run_dir

    case = load_case(args.case, overrides=args.overrides)
    check_run_dir(run_dir, args.force)  # before the (slow) geometry
    if args.force and not case.run.force_timestep:
        case = dataclasses.replace(case, run=dataclasses.replace(case.run, force_timestep=True))
    print(
        f"tribodem: building the geometry of {case.name} ({len(case.particles)} particle "
        "kind(s); a new sphere-tree fit takes up to a minute, then it is cached)",
        file=sys.stderr,
    )
    res = resolve_case(case)
    deck = write_run_dir(res, run_dir, force=args.force, nprocs=nprocs)
    if res.timestep > res.timestep_limit:
        print(
            f"tribodem: warning: timestep {res.timestep:.3g} s is above the stable limit "
            f"{res.timestep_limit:.3g} s (forced)",
            file=sys.stderr,
        )
    nparticles = sum(k.kind.count for k in res.kinds)
    print(
        f"wrote {deck.parent}: {res.natoms} primary spheres in {nparticles} particles, "
        f"fill ratio {res.fill_ratio:.3f}, timestep {res.timestep:.3g} s "
        f"({res.timestep / res.rayleigh_time:.2f} of the Rayleigh time), {res.rotate_steps} "
        f"rotation steps; estimated {estimate_seconds(res, 1) / 60:.1f} min on one rank"
    )
    return res


def handler(args: argparse.Namespace) -> int:
    render_case(args, args.output, args.slurm_tasks)
    return 0
