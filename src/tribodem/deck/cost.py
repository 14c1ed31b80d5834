"""Rough wall-time estimate of a run, from the costs measured on this machine.

LIGGGHTS-NOTES (cost, measured here): 300 eight-sphere particles at E/1000 ran
7.0-7.4e6 atom-steps/s on one rank and 9.9e6 on two; the first charge-fix prototype
added 41 %. :data:`ATOM_STEPS_PER_S` is that one-rank rate with the fix, and
:data:`PARALLEL_EFFICIENCY` the measured two-rank efficiency (9.9 / (2 × 7.2)).
Settling is not known in advance; :data:`SETTLE_GUESS` [s] of simulated time is assumed.
"""

from __future__ import annotations

from tribodem.case.resolve import ResolvedCase

__all__ = ["ATOM_STEPS_PER_S", "PARALLEL_EFFICIENCY", "SETTLE_GUESS", "estimate_seconds"]

ATOM_STEPS_PER_S = 7.2e6 / 1.41
"""Primary-sphere steps per second on one rank with fix tribocharge [1/s]."""
PARALLEL_EFFICIENCY = 0.69
"""Speed-up per added rank relative to ideal, measured at two ranks [-]."""
SETTLE_GUESS = 0.3
"""Simulated settling time assumed by the estimate [s]."""


def estimate_seconds(res: ResolvedCase, nprocs: int = 1) -> float:
    """Estimated wall time of insertion, settling and rotation [s]."""
    steps = res.rotate_steps + res.steps(max(SETTLE_GUESS, res.settle_min_time))
    rate = ATOM_STEPS_PER_S * (1.0 if nprocs == 1 else nprocs * PARALLEL_EFFICIENCY)
    return res.natoms * steps / rate
