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
        "own error and exits non-zero; --resume continues from the last restart. "
        "Ctrl-C or SIGTERM stops the engine, sets run.json status 'interrupted' and "
        "exits 130 / 143.",
    )
    p.add_argument("run", help="run directory written by `tribodem deck`")
    add_rank_arguments(p)
    p.add_argument(
        "--resume", action="store_true", help="continue from the newest file in RUN/restart/"
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=handler)


def add_rank_arguments(p: argparse.ArgumentParser) -> None:
    """``--np N`` and ``--oversubscribe`` (shared by ``simulate`` and ``run``)."""
    p.add_argument("--np", type=int, default=1, dest="nprocs", metavar="N", help="MPI ranks (1)")
    p.add_argument(
        "--oversubscribe",
        action="store_true",
        help="allow --np above the cores this process may use (mpirun --oversubscribe; slower)",
    )


def check_np(nprocs: int, oversubscribe: bool, warn: bool = True) -> None:
    """Refuse ``--np`` above the available cores without ``--oversubscribe`` (usage error);
    with it, print a warning to stderr (when ``warn``)."""
    import sys

    from tribodem.engine.run import check_ranks
    from tribodem.errors import EngineError, TribodemError

    try:
        warning = check_ranks(nprocs, oversubscribe, hint="lower --np or pass --oversubscribe")
    except EngineError as exc:
        raise TribodemError(str(exc)) from None
    if warning and warn:
        print(f"tribodem: warning: {warning} (--oversubscribe)", file=sys.stderr)


def run_simulation(
    run: str, nprocs: int, resume: bool, quiet: bool, oversubscribe: bool = False
) -> int:
    """Simulate and print a summary (shared by ``simulate`` and ``run``)."""
    import sys

    from tribodem.deck.simulate import print_progress, simulate

    check_np(nprocs, oversubscribe)
    every = 1.0 if sys.stderr.isatty() else 15.0  # a redirected log gets fewer lines
    res = simulate(
        run,
        nprocs=nprocs,
        resume=resume,
        report=None if quiet else print_progress,
        report_every=every,
        oversubscribe=oversubscribe,
    )
    how = f" (resumed from {res.resumed_from})" if res.resumed_from else ""
    print(
        f"simulated {run}{how}: charge from step {res.charge_start_step} to {res.end_step}, "
        f"{res.wall_time:.1f} s wall time on {nprocs} rank(s)"
    )
    return 0


def handler(args: argparse.Namespace) -> int:
    return run_simulation(args.run, args.nprocs, args.resume, args.quiet, args.oversubscribe)
