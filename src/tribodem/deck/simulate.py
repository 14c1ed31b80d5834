"""Shim: the old import path of :mod:`tribodem.engine.liggghts` (running a LIGGGHTS run
directory moved to the engine; issue 17 item 4).

Kept only for the names tests (``tests/deck/test_liggghts.py``, ``test_ranks.py``,
``test_cli_deck.py``, ``test_drum_motion_liggghts.py``,
``tests/refdem/test_drum_vs_liggghts.py``) and ``benchmarks/bench_engines.py`` import from
it; new code imports :mod:`tribodem.engine.liggghts`.
"""

from tribodem.engine.liggghts import _engine_signal, resume_command, simulate

__all__ = ["_engine_signal", "resume_command", "simulate"]
