"""The engines: running a rendered run directory, and the LIGGGHTS driver they need.

:mod:`tribodem.engine.interface` is the interface (:class:`Engine`, :class:`EngineRun`, of
:mod:`tribodem.engine.protocol`) and the one place an engine is chosen
(:func:`get_engine`); its two implementations are
:mod:`tribodem.engine.liggghts` (``liggghts-tribo``: Debian's LIGGGHTS 3.8 with ``fix
tribocharge`` registered, ``liggghts_plugin/``, documented in ``docs/fix_tribocharge.md``)
and :mod:`tribodem.engine.reference` (the pure-numpy :mod:`tribodem.refdem`). Building and
finding the driver is :mod:`tribodem.plugin` (re-exported here: the deck needs it too),
running any deck :mod:`tribodem.engine.run`.
"""

from tribodem.engine.interface import (
    ENGINE_NAMES,
    LIGGGHTS,
    REFERENCE,
    Engine,
    EngineRun,
    get_engine,
)
from tribodem.engine.run import RunResult, liggghts_errors, mpi_launcher, run_deck
from tribodem.plugin import build_plugin, default_build_dir, find_driver, plugin_source_dir

__all__ = [
    "ENGINE_NAMES",
    "LIGGGHTS",
    "REFERENCE",
    "Engine",
    "EngineRun",
    "RunResult",
    "build_plugin",
    "default_build_dir",
    "find_driver",
    "get_engine",
    "liggghts_errors",
    "mpi_launcher",
    "plugin_source_dir",
    "run_deck",
]
