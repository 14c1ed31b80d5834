"""The measured cost of one step on one rank, and of a ghost sphere against an owned one.

The numbers both cost models take: the run's estimate (:mod:`tribodem.deck.cost`, whose
docstring tells how and where they were measured, and which re-exports them) and the
processor grid's work n + w g per rank (:mod:`tribodem.deck.grid`, w = :data:`GHOST_COST`).
They live here, importing neither, because the estimate names the grid it predicts.
"""

from __future__ import annotations

__all__ = ["ATOM_COST", "GHOST_COST", "GHOST_FACE", "PARALLEL_EFFICIENCY", "STEP_OVERHEAD"]

STEP_OVERHEAD = 1.5e-4
"""Fixed cost of one step on one rank [s] (504-triangle drum, fix multisphere)."""
ATOM_COST = 3.9e-7
"""Cost per primary sphere per step on one rank [s]."""
PARALLEL_EFFICIENCY = 0.67
"""Measured E(2) = t_1 / (2 t_2) of the 300-particle paper case (2,400 spheres), median [-]."""
GHOST_FACE = 0.1725 * 1200.0 ** (1.0 / 3.0)
"""Ghosts per owned sphere across one cut face, times n^(1/3): 207 ghosts at 1,200 owned [-]."""
GHOST_COST = (
    ((STEP_OVERHEAD + ATOM_COST * 2400) / (2.0 * PARALLEL_EFFICIENCY) - STEP_OVERHEAD)
    / (ATOM_COST * 1200)
    - 1.0
) / 0.1725
"""Cost of a ghost sphere relative to an owned one, fitted to the measured E(2) [-]."""
