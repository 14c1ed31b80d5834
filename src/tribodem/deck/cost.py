"""Rough wall-time estimate of a run, from costs measured on this (shared, 2-core) machine.

One rank, fix tribocharge on, a step costs about ``STEP_OVERHEAD + ATOM_COST · N`` seconds
for N primary spheres (the fixed part is mesh and multisphere bookkeeping). Measured here
while other jobs shared the machine (load 5-8 on 2 cores): 2,400 spheres of
pei2015-dmax-I, 10,000 rotation steps from the settled bed, 1.08 ms/step (CPU time);
cases/quick.toml, 320 spheres, 637,774 steps in 200 s, 0.31 ms/step. On a quiet machine
LIGGGHTS-NOTES has 0.47 ms/step at 2,400 spheres (with the first fix prototype), about
half. A dense bed of large spheres (pei2015-sphere) ran at 0.54 ms/step for 300 spheres,
twice the model. Two ranks were 1.4× faster at 2,400 spheres on a quiet machine
(LIGGGHTS-NOTES) but slower than one on the shared machine, so extra ranks only divide the
per-sphere part, with that efficiency. Settling is not known in advance: its simulated time
is taken as :data:`SETTLE_GUESS` (at most ``run.settle_max_time``). Those costs are of the
static drum mesh (``[drum] motion = "surface"``); a turning mesh (``"rotate"``) makes the
rotation steps :data:`ROTATING_MESH_FACTOR` times dearer (docs/fix_tribocharge.md, Drum
motion: 1.58-1.72× for 320 spheres, 1.30-1.67× for 2,400, one bed each).
"""

from __future__ import annotations

from tribodem.case.resolve import ResolvedCase

__all__ = [
    "ATOM_COST",
    "PARALLEL_EFFICIENCY",
    "ROTATING_MESH_FACTOR",
    "SETTLE_GUESS",
    "STEP_OVERHEAD",
    "estimate_seconds",
]

STEP_OVERHEAD = 1.5e-4
"""Fixed cost of one step on one rank [s] (504-triangle drum, fix multisphere)."""
ATOM_COST = 3.9e-7
"""Cost per primary sphere per step on one rank [s]."""
PARALLEL_EFFICIENCY = 0.7
"""Speed-up of the per-sphere part per rank relative to ideal (1.4× at two ranks) [-]."""
SETTLE_GUESS = 0.3
"""Simulated settling time assumed by the estimate [s]."""
ROTATING_MESH_FACTOR = 1.6
"""Cost of a rotation step with ``fix move/mesh`` relative to the static mesh [-]."""


def estimate_seconds(res: ResolvedCase, nprocs: int = 1) -> float:
    """Estimated wall time of insertion, settling and rotation [s]."""
    settle = min(max(SETTLE_GUESS, res.settle_min_time), res.case.run.settle_max_time)
    drum = res.case.drum
    turning = ROTATING_MESH_FACTOR if drum.motion == "rotate" and drum.rpm > 0.0 else 1.0
    steps = turning * res.rotate_steps + res.steps(settle)
    per_atom = ATOM_COST * res.natoms
    if nprocs > 1:
        per_atom /= PARALLEL_EFFICIENCY * nprocs
    return steps * (STEP_OVERHEAD + per_atom)
