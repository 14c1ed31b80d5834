"""``tribodem simulate RUN``: run a rendered run directory with live progress."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from tribodem.cli.options import add_json_option

if TYPE_CHECKING:
    from tribodem.deck.simulate import SimulationResult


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
    add_json_option(p, "run_dir, status, charge_start_step, end_step, wall_time ...")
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
) -> SimulationResult:
    """Simulate, print progress on stderr and a summary on stdout (shared by ``simulate``
    and ``run``)."""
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
    return res


def simulation_record(
    run: str,
    charge_start_step: int,
    end_step: int,
    wall_time: float,
    nprocs: int,
    resumed_from: str | None = None,
) -> dict[str, Any]:
    """The ``--json`` object of ``simulate`` (and the start of ``run``'s): ``run_dir``,
    ``engine`` and ``status`` from ``RUN/run.json``, then ``charge_start_step``,
    ``end_step``, ``wall_time`` [s], ``nprocs`` and ``resumed_from`` (run.json's names)."""
    from tribodem.deck.rundir import read_manifest

    info = read_manifest(run)
    return {
        "run_dir": str(run),
        "engine": info.get("engine"),
        "status": info.get("status"),
        "charge_start_step": charge_start_step,
        "end_step": end_step,
        "wall_time": wall_time,
        "nprocs": nprocs,
        "resumed_from": resumed_from,
    }


def handler(args: argparse.Namespace) -> int:
    from tribodem.cli._common import dump_json, stdout_for_json

    with stdout_for_json(args.json) as stdout:
        res = run_simulation(args.run, args.nprocs, args.resume, args.quiet, args.oversubscribe)
    if args.json:
        rec = simulation_record(
            args.run,
            res.charge_start_step,
            res.end_step,
            res.wall_time,
            args.nprocs,
            res.resumed_from,
        )
        print(dump_json(rec), file=stdout)
    return 0
