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

What an engine is (its name, :class:`Engine`, :class:`EngineRun`) is
:mod:`tribodem.engine.protocol`'s, re-exported here: the engines import that module, not
this one, which imports them.
"""

from __future__ import annotations

from tribodem.engine.protocol import LIGGGHTS, REFERENCE, Engine, EngineRun
from tribodem.errors import UsageError

__all__ = ["ENGINE_NAMES", "LIGGGHTS", "REFERENCE", "Engine", "EngineRun", "get_engine"]

ENGINE_NAMES = (LIGGGHTS, REFERENCE)
"""Every engine :func:`get_engine` knows, the default first."""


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
