"""``tribodem simulate RUN``: run a rendered run directory with live progress.

The engine is :func:`tribodem.engine.get_engine`'s (``simulate`` runs LIGGGHTS; ``run``
passes its ``--engine``)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from tribodem.cli.options import add_json_option
from tribodem.engine.interface import LIGGGHTS

if TYPE_CHECKING:
    from tribodem.engine.interface import EngineRun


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


def check_np(nprocs: int, oversubscribe: bool, warn: bool = True, engine: str = LIGGGHTS) -> None:
    """Refuse ``--np`` the engine cannot run (LIGGGHTS: above the available cores without
    ``--oversubscribe``; usage error); with it, print a warning to stderr (when ``warn``)."""
    import sys

    from tribodem.engine import get_engine
    from tribodem.errors import EngineError, TribodemError

    try:
        warning = get_engine(engine).check_ranks(nprocs, oversubscribe)
    except EngineError as exc:
        raise TribodemError(str(exc)) from None
    if warning and warn:
        print(f"tribodem: warning: {warning} (--oversubscribe)", file=sys.stderr)


def run_simulation(
    run: str,
    nprocs: int,
    resume: bool,
    quiet: bool,
    oversubscribe: bool = False,
    engine: str = LIGGGHTS,
) -> EngineRun:
    """Simulate with ``engine``, print progress on stderr and a summary on stdout (shared
    by ``simulate`` and ``run``)."""
    from tribodem.engine import get_engine

    check_np(nprocs, oversubscribe, engine=engine)
    eng = get_engine(engine)
    res = eng.run(
        run, nprocs=nprocs, resume=resume, oversubscribe=oversubscribe, progress=not quiet
    )
    print(eng.summary(res))
    return res


def simulation_record(res: EngineRun) -> dict[str, Any]:
    """The ``--json`` object of ``simulate`` (and the start of ``run``'s): ``run_dir``,
    ``engine`` and ``status`` from ``RUN/run.json``, then ``charge_start_step``,
    ``end_step``, ``wall_time`` [s], ``nprocs`` and ``resumed_from`` (run.json's names)."""
    from tribodem.deck.rundir import read_manifest

    info = read_manifest(res.run_dir)
    return {
        "run_dir": res.run_dir,
        "engine": info.get("engine"),
        "status": info.get("status"),
        "charge_start_step": res.charge_start_step,
        "end_step": res.end_step,
        "wall_time": res.wall_time,
        "nprocs": res.nprocs,
        "resumed_from": res.resumed_from,
    }


def handler(args: argparse.Namespace) -> int:
    from tribodem.cli._common import dump_json, stdout_for_json

    with stdout_for_json(args.json) as stdout:
        res = run_simulation(args.run, args.nprocs, args.resume, args.quiet, args.oversubscribe)
    if args.json:
        print(dump_json(simulation_record(res)), file=stdout)
    return 0
