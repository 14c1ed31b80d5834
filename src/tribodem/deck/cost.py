"""Cost of a run: steps, memory, wall time and core-hours, from costs measured on this machine.

Single rank. With fix tribocharge on, a step costs about ``STEP_OVERHEAD + ATOM_COST · N``
seconds for N primary spheres (the fixed part is mesh and multisphere bookkeeping). These
constants were measured here while other jobs shared the 2-core machine (load 5-8):
2,400 spheres of pei2015-dmax-I, 10,000 rotation steps from the settled bed, 1.08 ms/step
(CPU time); cases/quick.toml, 320 spheres, 637,774 steps in 200 s, 0.31 ms/step. A dense
bed of large spheres (pei2015-sphere) ran at 0.54 ms/step for 300 spheres, twice the
model. They are of the static drum mesh (``[drum] motion = "surface"``); a turning mesh
(``"rotate"``) makes the rotation steps :data:`ROTATING_MESH_FACTOR` times dearer
(docs/fix_tribocharge.md, Drum motion: 1.58-1.72× for 320 spheres, 1.30-1.67× for 2,400,
one bed each). Settling is not known in advance: its simulated time is taken as
:data:`SETTLE_GUESS` (at least the free-fall time, at most ``run.settle_max_time``).
The drum's triangles enter only through :data:`STEP_OVERHEAD` (504 triangles). Split into
two wall meshes (``[drum] end_caps = "separate"``, the fresh-area law's default,
docs/model.md#corners-of-a-mesh) the drum keeps its triangle count; the second mesh adds
its own neighbour list, contact history and ``fix move/mesh``, not measured separately and
taken as free here (a drum of many more triangles would need STEP_OVERHEAD measured again).

Check on a lighter load (0.8-2.5 on the 2 cores), rotating mesh, 2,003 steps from one
settled bed of cases/pei2015-dmax-III.toml (2,400 spheres): 0.97-1.66 ms/step on one rank
(14 runs, median 1.08), against 1.74 ms/step of this model; cases/quick.toml (320
spheres): 0.29-0.48 ms/step against 0.46. The model errs on the slow side, by up to 1.7×
on a quiet machine.

Several ranks. Only the per-sphere part is divided among the P ranks, and every rank also
works on its ghost atoms (copies of its neighbours' spheres within the cut-off)::

    t_P = STEP_OVERHEAD + ATOM_COST · n · (1 + GHOST_COST · g_P(n)),   n = N / P,
    g_P(n) = GHOST_FACE · faces(P) · n^(-1/3),   faces(P) = min(6, log2 P),

g_P is the ghost-shell volume of a subdomain against its bulk (ghosts per owned sphere;
a subdomain of n spheres has side ∝ n^(1/3), and P ranks cut it on ``faces(P)`` faces, 6
for a 3-D grid), and E(P) = t_1 / (P t_P) the parallel efficiency. Measured here with

    python benchmarks/bench_rank_efficiency.py cases/pei2015-dmax-III.toml --steps 2000

(2,003 rotation steps from one settled restart, resumed at 1 and 2 ranks back to back,
LIGGGHTS' ``Loop time``): three pairs run while no other job held a core gave
E(2) = t_1 / (2 t_2) = 0.84 (1.044 / 0.623 ms), 0.67 (1.120 / 0.831) and 0.63 (1.467 /
1.169); the median, **E(2) = 0.67** (speed-up 1.35), is :data:`PARALLEL_EFFICIENCY`. 207
ghost atoms per rank at 1,200 owned (g = 0.173) give :data:`GHOST_FACE`, and
:data:`GHOST_COST` makes the model give that E(2): a ghost costs about 2.4 owned spheres,
standing for all of the communication. The 11 other 2-rank runs, with a third process on
a core, took 2.0-7.3 ms/step (E(2) = 0.07-0.27): two ranks need two free cores. The quick
case (320 spheres, 160 per rank, 34 ghosts) ran slower on two ranks than on one (0.61
against 0.29 ms/step, best of 3; the model says E(2) = 0.52). Beyond 2 ranks the model is
a projection: the undivided STEP_OVERHEAD bounds the speed-up (Amdahl) and the ghost term
grows as n^(-1/3); it assumes a processor grid that spreads the bed evenly (the atom
imbalance of a bed in the lower half of the drum is not in it).

The grid. :func:`estimate` also names the processor grid the ``auto`` deck takes at P ranks
(:func:`tribodem.deck.grid.choose_grid`) with its fullest rank: owned spheres max n_i, the
imbalance max n_i / (N/P) and the ghosts g_i of the bed model in tribodem.deck.grid, and
the efficiency ``grid_efficiency`` = t_1 / (P (STEP_OVERHEAD + ATOM_COST max(n_i +
GHOST_COST g_i))) that this rank paces (docs/scaling.md). The wall time and core-hours
stay those of the uniform model above.

The measured per-step constants (STEP_OVERHEAD, ATOM_COST, PARALLEL_EFFICIENCY,
GHOST_FACE, GHOST_COST) live in :mod:`tribodem.deck.step_cost`, which the grid's work
model takes too; they are re-exported here.

Memory per rank: ``MEMORY_BASE + MEMORY_PER_ATOM · n (1 + g_P(n))`` [bytes], from the
peak resident size (VmHWM) of liggghts-tribo here: 51.0 MB at 2,400 spheres and 46.6 MB
at 320 (one rank), 47.1 and 44.5 MB per rank at two.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from tribodem.case.resolve import ResolvedCase
from tribodem.deck.grid import case_bed, choose_grid
from tribodem.deck.step_cost import (  # measured per-step costs: re-exported, their old home
    ATOM_COST,
    GHOST_COST,
    GHOST_FACE,
    PARALLEL_EFFICIENCY,
    STEP_OVERHEAD,
)

__all__ = [
    "ATOM_COST",
    "GHOST_COST",
    "GHOST_FACE",
    "MEMORY_BASE",
    "MEMORY_PER_ATOM",
    "PARALLEL_EFFICIENCY",
    "ROTATING_MESH_FACTOR",
    "SETTLE_GUESS",
    "STEP_OVERHEAD",
    "CostEstimate",
    "estimate",
    "estimate_seconds",
    "ghost_ratio",
    "grid_step_seconds",
    "step_seconds",
    "useful_ranks",
]

ROTATING_MESH_FACTOR = 1.6
"""Cost of a rotation step with ``fix move/mesh`` relative to the static mesh [-]."""
SETTLE_GUESS = 0.3
"""Simulated settling time assumed by the estimate [s]."""
MEMORY_BASE = 45.9e6
"""Resident size of one liggghts-tribo rank without particles [bytes]."""
MEMORY_PER_ATOM = 2.1e3
"""Resident bytes per owned or ghost sphere (atoms, neighbours, bodies, fix arrays) [bytes]."""


def ghost_ratio(atoms_per_rank: float, nprocs: int) -> float:
    """g_P(n) = GHOST_FACE · min(6, log2 P) · n^(-1/3): ghosts per owned sphere (0 for P = 1)."""
    if nprocs <= 1:
        return 0.0
    faces = min(6.0, math.log2(nprocs))
    return GHOST_FACE * faces / max(atoms_per_rank, 1.0) ** (1.0 / 3.0)


def step_seconds(natoms: int, nprocs: int = 1) -> float:
    """t_P = STEP_OVERHEAD + ATOM_COST · n (1 + GHOST_COST g_P(n)), n = N/P: one static-mesh
    step on ``nprocs`` ranks [s]."""
    n = natoms / nprocs
    return STEP_OVERHEAD + ATOM_COST * n * (1.0 + GHOST_COST * ghost_ratio(n, nprocs))


def useful_ranks(natoms: int, min_efficiency: float = 0.5, limit: int = 2**20) -> int:
    """The largest power of two P ≤ ``limit`` at which ``natoms`` spheres still run with
    E(P) ≥ ``min_efficiency`` (where strong scaling stops in this model; 1 if none)."""
    t1, best, p = step_seconds(natoms, 1), 1, 2
    while p <= limit and t1 / (p * step_seconds(natoms, p)) >= min_efficiency:
        best, p = p, 2 * p
    return best


@dataclass(frozen=True)
class CostEstimate:
    """Estimated cost of one run on ``nprocs`` ranks (SI units; memory in bytes)."""

    nprocs: int
    timestep: float
    """DEM timestep [s]."""
    settle_time: float
    """Simulated settling time assumed (:data:`SETTLE_GUESS`, clipped) [s]."""
    settle_steps: int
    rotate_steps: int
    particles: int
    spheres: int
    atoms_per_rank: float
    ghost_ratio: float
    """Ghost spheres per owned sphere on a rank (:func:`ghost_ratio`) [-]."""
    efficiency: float
    """E(P) = t_1 / (P t_P) [-]."""
    rotating_mesh: bool
    seconds_per_step: float
    """Static-mesh step on ``nprocs`` ranks [s] (rotation steps cost ROTATING_MESH_FACTOR ×)."""
    wall_seconds: float
    core_hours: float
    memory_per_rank: float
    memory_total: float
    useful_ranks: int
    """Most ranks (a power of two) with E ≥ 0.5 (:func:`useful_ranks`)."""
    grid: str = "1 1 1"
    """Processor grid the ``auto`` deck takes at ``nprocs`` (:mod:`tribodem.deck.grid`)."""
    owned_max: float = 0.0
    """Spheres on the fullest rank of that grid (bed model of :mod:`tribodem.deck.grid`)."""
    imbalance: float = 1.0
    """owned_max / (N / P) [-]."""
    ghosts_max: float = 0.0
    """Most ghost spheres on one rank of that grid."""
    grid_efficiency: float = 1.0
    """E(P) with the grid's fullest rank, t_1 / (P (STEP_OVERHEAD + ATOM_COST max(n + w g)))
    (:func:`grid_step_seconds`) [-]."""

    @property
    def steps(self) -> int:
        """Settling plus rotation steps."""
        return self.settle_steps + self.rotate_steps

    def record(self) -> dict[str, Any]:
        """Every field, plus ``steps``, as a JSON-able dict."""
        return {**asdict(self), "steps": self.steps}


def grid_step_seconds(max_work: float) -> float:
    """STEP_OVERHEAD + ATOM_COST · max_i(n_i + GHOST_COST g_i): a static-mesh step paced by
    the rank of most work (``max_work`` of :class:`tribodem.deck.grid.GridPrediction`) [s]."""
    return STEP_OVERHEAD + ATOM_COST * max_work


def estimate(res: ResolvedCase, nprocs: int = 1) -> CostEstimate:
    """Steps, memory, wall time and core-hours of ``res`` on ``nprocs`` ranks.

    wall = (settle_steps + F · rotate_steps) · t_P, F = :data:`ROTATING_MESH_FACTOR` for a
    turning mesh (else 1), t_P from :func:`step_seconds`; core-hours = wall · P / 3600.
    """
    if nprocs < 1:
        raise ValueError(f"nprocs={nprocs}: must be >= 1")
    settle = min(max(SETTLE_GUESS, res.settle_min_time), res.case.run.settle_max_time)
    drum = res.case.drum
    rotating = drum.motion == "rotate" and drum.rpm > 0.0
    turning = ROTATING_MESH_FACTOR if rotating else 1.0
    settle_steps, rotate_steps = res.steps(settle), res.rotate_steps
    n = res.natoms / nprocs
    g = ghost_ratio(n, nprocs)
    t_p = step_seconds(res.natoms, nprocs)
    wall = (settle_steps + turning * rotate_steps) * t_p
    per_rank = MEMORY_BASE + MEMORY_PER_ATOM * n * (1.0 + g)
    grid: dict[str, Any] = {}
    if nprocs > 1:
        pick = choose_grid(case_bed(res), nprocs, GHOST_COST)
        grid = {
            "grid": pick.text(),
            "owned_max": float(pick.owned.max()),
            "imbalance": pick.imbalance,
            "ghosts_max": float(pick.ghosts.max()),
            "grid_efficiency": step_seconds(res.natoms, 1)
            / (nprocs * grid_step_seconds(pick.max_work)),
        }
    else:
        grid = {"owned_max": float(res.natoms)}
    return CostEstimate(
        nprocs=nprocs,
        timestep=res.timestep,
        settle_time=settle,
        settle_steps=settle_steps,
        rotate_steps=rotate_steps,
        particles=sum(k.kind.count for k in res.kinds),
        spheres=res.natoms,
        atoms_per_rank=n,
        ghost_ratio=g,
        efficiency=step_seconds(res.natoms, 1) / (nprocs * t_p),
        rotating_mesh=rotating,
        seconds_per_step=t_p,
        wall_seconds=wall,
        core_hours=wall * nprocs / 3600.0,
        memory_per_rank=per_rank,
        memory_total=per_rank * nprocs,
        useful_ranks=useful_ranks(res.natoms),
        **grid,
    )


def estimate_seconds(res: ResolvedCase, nprocs: int = 1) -> float:
    """Estimated wall time of insertion, settling and rotation [s] (:func:`estimate`)."""
    return estimate(res, nprocs).wall_seconds
