"""The engine interface: running a rendered run directory, and the one place an engine is
chosen by name (``tribodem run --engine``, ``tribodem simulate``).

Rendering is the deck's (:mod:`tribodem.deck`: ``in.tribodem``, ``case.toml``,
``run.json``, ...); running is the engine's. An engine reads the run directory and writes
the files of :mod:`tribodem.run_layout` (``log.liggghts``, ``post/dump.<step>.txt``,
``charge_start.txt``, ``done.txt``) and the run's own ``run.json`` keys (``engine``,
``status`` ending in :data:`~tribodem.run_layout.STATUS_COMPLETE`, ``charge_start_step``,
``end_step``). Two implementations:

- ``liggghts`` (:class:`tribodem.engine.liggghts.LiggghtsEngine`): ``liggghts-tribo``
  (LIGGGHTS 3.8 + ``fix tribocharge``), MPI ranks, resume from ``restart/``;
- ``reference`` (:class:`tribodem.engine.reference.ReferenceEngine`): the pure-numpy DEM
  of :mod:`tribodem.refdem`, one core, no resume.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from tribodem.errors import UsageError

__all__ = ["ENGINE_NAMES", "LIGGGHTS", "REFERENCE", "Engine", "EngineRun", "get_engine"]

LIGGGHTS = "liggghts"
"""The LIGGGHTS engine's name (``run.json`` ``engine``, ``--engine``)."""
REFERENCE = "reference"
"""The reference engine's name (``run.json`` ``engine``, ``--engine``)."""
ENGINE_NAMES = (LIGGGHTS, REFERENCE)
"""Every engine :func:`get_engine` knows, the default first."""


@dataclass(frozen=True)
class EngineRun:
    """What an engine reports after running a run directory to its end.

    ``run_dir`` is the directory as the caller named it; ``wall_time`` [s] is the wall
    clock of the whole run; ``nprocs`` the MPI ranks (1 for the reference engine);
    ``resumed_from`` the restart file a resumed run started from (None otherwise).
    """

    run_dir: str
    engine: str
    charge_start_step: int
    end_step: int
    wall_time: float
    nprocs: int
    resumed_from: str | None = None


class Engine(Protocol):
    """A DEM engine that runs a rendered run directory."""

    name: str

    def check_ranks(self, nprocs: int, oversubscribe: bool = False) -> str | None:
        """Refuse ``nprocs`` this engine cannot run (UsageError); return a warning or None."""
        ...

    def run(
        self,
        run_dir: str | Path,
        nprocs: int = 1,
        resume: bool = False,
        oversubscribe: bool = False,
        progress: bool = True,
    ) -> EngineRun:
        """Run ``run_dir`` to the end of its deck; progress lines on stderr if ``progress``.

        Raises EngineError (or its subclass SimulationInterrupted) when the run fails.
        """
        ...

    def summary(self, result: EngineRun) -> str:
        """The one line ``tribodem simulate``/``run`` print for ``result``."""
        ...


def get_engine(name: str) -> Engine:
    """The engine called ``name`` (one of :data:`ENGINE_NAMES`).

    Raises
    ------
    UsageError
        ``name`` is no engine.
    """
    if name == LIGGGHTS:
        from tribodem.engine.liggghts import LiggghtsEngine

        return LiggghtsEngine()
    if name == REFERENCE:
        from tribodem.engine.reference import ReferenceEngine

        return ReferenceEngine()
    raise UsageError(f"--engine {name!r}: no such engine; choose one of {', '.join(ENGINE_NAMES)}")
