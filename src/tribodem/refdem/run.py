"""Shim: the old import path of :mod:`tribodem.engine.reference` (running a run directory
with the reference DEM moved to the engine; issue 17 item 4).

Kept only for the name tests (``tests/refdem/test_run_dir.py``,
``test_drum_vs_liggghts.py``), ``benchmarks/bench_engines.py`` and docs/refdem.md import
from it; new code imports :mod:`tribodem.engine.reference` (and a test that replaces the
engine patches ``tribodem.engine.reference.simulate_reference``, not this name).
"""

from tribodem.engine.reference import simulate_reference

__all__ = ["simulate_reference"]
