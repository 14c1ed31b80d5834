"""What an engine is: its name, the :class:`Engine` protocol and the :class:`EngineRun` it
reports. Shared by the interface that chooses an engine (:mod:`tribodem.engine.interface`,
which re-exports every name here) and by the engines themselves
(:mod:`tribodem.engine.liggghts`, :mod:`tribodem.engine.reference`), so that an engine
imports nothing of the module that imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

__all__ = ["LIGGGHTS", "REFERENCE", "Engine", "EngineRun"]

LIGGGHTS = "liggghts"
"""The LIGGGHTS engine's name (``run.json`` ``engine``, ``--engine``)."""
REFERENCE = "reference"
"""The reference engine's name (``run.json`` ``engine``, ``--engine``)."""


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
