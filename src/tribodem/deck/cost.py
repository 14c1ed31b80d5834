"""Rough wall-time estimate of a run, from costs measured on this (shared, 2-core) machine.

One rank, fix tribocharge on, a step costs about ``STEP_OVERHEAD + ATOM_COST · N`` seconds
for N primary spheres: the fixed part is mesh and multisphere bookkeeping. Measured:
320 spheres (cases/quick.toml, E/1e4): 20,000 steps in 3.83 s on one rank, i.e.
1.9e-4 s/step, while the machine was shared; LIGGGHTS-NOTES: 2,400 spheres, 3.3 s per 10k
steps without the fix, +41 % with the first fix prototype, i.e. 4.65e-4 s/step. Two ranks
were slower than one at 320 spheres and 1.4× faster at 2,400, so extra ranks only divide
the per-sphere part, with the measured efficiency. Settling is not known in advance: its
simulated time is taken as :data:`SETTLE_GUESS` (at most ``run.settle_max_time``).
"""

from __future__ import annotations

from tribodem.case.resolve import ResolvedCase

__all__ = ["ATOM_COST", "PARALLEL_EFFICIENCY", "SETTLE_GUESS", "STEP_OVERHEAD", "estimate_seconds"]

STEP_OVERHEAD = 1.5e-4
"""Fixed cost of one step on one rank [s] (504-triangle drum, fix multisphere)."""
ATOM_COST = 1.3e-7
"""Cost per primary sphere per step on one rank [s]."""
PARALLEL_EFFICIENCY = 0.7
"""Speed-up of the per-sphere part per rank relative to ideal (1.4× at two ranks) [-]."""
SETTLE_GUESS = 0.3
"""Simulated settling time assumed by the estimate [s]."""


def estimate_seconds(res: ResolvedCase, nprocs: int = 1) -> float:
    """Estimated wall time of insertion, settling and rotation [s]."""
    settle = min(max(SETTLE_GUESS, res.settle_min_time), res.case.run.settle_max_time)
    steps = res.rotate_steps + res.steps(settle)
    per_atom = ATOM_COST * res.natoms
    if nprocs > 1:
        per_atom /= PARALLEL_EFFICIENCY * nprocs
    return steps * (STEP_OVERHEAD + per_atom)
