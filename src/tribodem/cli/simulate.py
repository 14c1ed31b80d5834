"""``tribodem simulate RUN``: run a rendered run directory with live progress."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "simulate",
        help="run RUN/in.tribodem with liggghts-tribo (progress, resume)",
        description="Run the deck of a run directory through liggghts-tribo "
        "(under mpirun when --np > 1), printing simulated time, steps/s and ETA. "
        "Records charge_start_step in RUN/run.json. On failure prints LIGGGHTS' "
        "own error and exits non-zero; --resume continues from the last restart.",
    )
    p.add_argument("run", help="run directory written by `tribodem deck`")
    p.add_argument("--np", type=int, default=1, dest="nprocs", metavar="N", help="MPI ranks (1)")
    p.add_argument(
        "--resume", action="store_true", help="continue from the newest file in RUN/restart/"
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=handler)


def run_simulation(run: str, nprocs: int, resume: bool, quiet: bool) -> int:
    """Simulate and print a summary (shared by ``simulate`` and ``run``)."""
    import sys

    from tribodem.deck.simulate import print_progress, simulate
    from tribodem.errors import TribodemError

    if nprocs < 1:
        raise TribodemError(f"--np {nprocs}: must be >= 1")
    every = 1.0 if sys.stderr.isatty() else 15.0  # a redirected log gets fewer lines
    res = simulate(
        run,
        nprocs=nprocs,
        resume=resume,
        report=None if quiet else print_progress,
        report_every=every,
    )
    how = f" (resumed from {res.resumed_from})" if res.resumed_from else ""
    print(
        f"simulated {run}{how}: charge from step {res.charge_start_step} to {res.end_step}, "
        f"{res.wall_time:.1f} s wall time on {nprocs} rank(s)"
    )
    return 0


def handler(args: argparse.Namespace) -> int:
    return run_simulation(args.run, args.nprocs, args.resume, args.quiet)
