"""The MPI processor grid of the drum deck: a model of atoms and ghosts per subdomain.

LIGGGHTS cuts its box into a uniform Px × Py × Pz grid (``processors``; Debian's LIGGGHTS
3.8 has no ``balance`` or ``fix balance``, so the cuts cannot follow the bed). The bed lies
in the lower part of a cylinder along x, so the grid decides how evenly the spheres are
shared and how many ghosts each rank holds (docs/scaling.md, Communication model).

Model of the bed: the N spheres are spread uniformly along the drum, |x| ≤ L/2, and over a
circular segment of the cross-section (radius R) of area fraction a = φ_fill / φ_bed (the
fill ratio over the bed's solid fraction :data:`BED_SOLID_FRACTION`) whose free surface is
tilted by the dynamic angle of repose :data:`REPOSE_ANGLE` (the drum turns about +x, so the
bed climbs the +y wall). A subdomain Ω = X × Y × Z of the uniform grid over the box owns

    n(Ω) = N · ℓ(X) / L · A(Y × Z) / A_bed,

with ℓ(X) the drum length inside X and A(·) the bed area inside a rectangle of the
cross-section, and holds as ghosts the spheres within the communication cut-off r_c of it:

    g(Ω) = n(Ω ⊕ r_c) − n(Ω),   r_c = 2 r_max + skin

(LIGGGHTS' ``cutneighmax``: the largest contact distance of two primary spheres plus the
neighbour skin; Ω ⊕ r_c is Ω grown by r_c on every side). A rank's work is taken as
n + w g with w = :data:`tribodem.deck.step_cost.GHOST_COST` (a ghost costs about 2.4 owned
spheres, fitted to the measured E(2)); :func:`choose_grid` takes the grid of least
largest work, and of fewer cuts across z, then across y, on a tie.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from tribodem.deck.box import deck_box, deck_skin, largest_radius
from tribodem.deck.step_cost import GHOST_COST

if TYPE_CHECKING:
    from tribodem.case.resolve import ResolvedCase

__all__ = [
    "AUTO",
    "BED_SOLID_FRACTION",
    "DECK_RANKS",
    "REPOSE_ANGLE",
    "BedModel",
    "GridPrediction",
    "bed_model",
    "case_bed",
    "choose_grid",
    "deck_grids",
    "factorizations",
    "parse_processors",
    "predict",
    "subdomain_edges",
]

AUTO = "auto"
"""``run.processors`` value that lets :func:`choose_grid` pick the grid."""
BED_SOLID_FRACTION = 0.6
"""Solid fraction of the bed φ_bed (random loose packing) [-] [choice]."""
REPOSE_ANGLE = math.radians(30.0)
"""Dynamic angle of repose of the rotating bed's surface [rad] [choice]."""
SAMPLES = 512
"""Samples per side of the cross-section's bed-area table."""
DECK_RANKS = tuple(
    sorted(
        set(range(1, 17)) | {k << m for k in (4, 5, 6, 7) for m in range(2, 9) if k << m <= 1024}
    )
)
"""Rank counts the ``auto`` deck carries a grid for: 1-16 and 4-7 × 2^m up to 1,024 (others:
``* * 1``)."""


def parse_processors(text: str) -> tuple[str, str, str] | None:
    """``None`` for ``"auto"``, else the three grid counts of ``"Px Py Pz"`` (digits or ``*``).

    Raises
    ------
    ValueError
        For anything else (the case validator gives the user's message).
    """
    words = text.split()
    if words == [AUTO]:
        return None
    if len(words) != 3 or not all(w == "*" or (w.isdigit() and int(w) > 0) for w in words):
        raise ValueError(f"processors = {text!r}: expected 'auto' or 'Px Py Pz'")
    return words[0], words[1], words[2]


def factorizations(nprocs: int) -> Iterator[tuple[int, int, int]]:
    """Every (Px, Py, Pz) of positive integers with Px Py Pz = ``nprocs``."""
    for px in range(1, nprocs + 1):
        if nprocs % px:
            continue
        rest = nprocs // px
        for py in range(1, rest + 1):
            if rest % py == 0:
                yield px, py, rest // py


@dataclass(frozen=True)
class BedModel:
    """The drum, its box and the bed of :mod:`tribodem.deck.grid` (SI units).

    Attributes
    ----------
    natoms : int
        Primary spheres N.
    length, radius : float
        Drum length L along x and inner radius R [m].
    box : tuple of float
        LIGGGHTS box (xlo, xhi, ylo, yhi, zlo, zhi) [m].
    area_fraction : float
        Bed area over the drum cross-section, a = φ_fill / φ_bed [-].
    tilt : float
        Angle of the bed surface to the horizontal [rad] (> 0: high on the +y side).
    cutoff : float
        Communication cut-off r_c = 2 r_max + skin [m].
    """

    natoms: int
    length: float
    radius: float
    box: tuple[float, float, float, float, float, float]
    area_fraction: float
    tilt: float
    cutoff: float

    def section(self) -> NDArray[np.float64]:
        """Cumulative bed-area table of the box's y-z section (:func:`_section`)."""
        return _section(self.radius, self.box[2:], self.area_fraction, self.tilt)


def _surface_offset(area_fraction: float) -> float:
    """Distance d/R of the bed surface below the axis, from the area fraction a of the disk
    part {u < −d} (u: the unit disk's coordinate along the surface normal),
    a = (acos d − d√(1−d²))/π; solved by bisection."""
    a = min(max(area_fraction, 0.0), 1.0)
    lo, hi = -1.0, 1.0  # u_surface = -d: d = 1 empty bed, d = -1 full disk

    def frac(d: float) -> float:
        return (math.acos(d) - d * math.sqrt(max(0.0, 1.0 - d * d))) / math.pi

    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if frac(mid) > a:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@lru_cache(maxsize=16)
def _section(
    radius: float, yz_box: tuple[float, ...], area_fraction: float, tilt: float
) -> NDArray[np.float64]:
    """(SAMPLES+1)² table S[i, j]: the bed's share of its area in y < y_i, z < z_j over the box
    section (sample cells of the box; a cell is bed when its centre is in the disk and below
    the tilted surface n·p < −d R, n = (−sin θ, cos θ))."""
    ylo, yhi, zlo, zhi = yz_box
    d = _surface_offset(area_fraction)
    yc = ylo + (np.arange(SAMPLES) + 0.5) * (yhi - ylo) / SAMPLES
    zc = zlo + (np.arange(SAMPLES) + 0.5) * (zhi - zlo) / SAMPLES
    y, z = np.meshgrid(yc, zc, indexing="ij")
    inside = (y * y + z * z <= radius * radius) & (
        -math.sin(tilt) * y + math.cos(tilt) * z < -d * radius
    )
    table = np.zeros((SAMPLES + 1, SAMPLES + 1))
    table[1:, 1:] = np.cumsum(np.cumsum(inside, axis=0), axis=1)
    return table / max(table[-1, -1], 1.0)


def _bed_share(table: NDArray[np.float64], yz_box: Sequence[float], y, z) -> NDArray[np.float64]:
    """Bilinear look-up of the cumulative table at (y, z) (arrays, clipped to the box)."""
    ylo, yhi, zlo, zhi = yz_box
    u = np.clip((np.asarray(y) - ylo) / (yhi - ylo) * SAMPLES, 0.0, SAMPLES)
    v = np.clip((np.asarray(z) - zlo) / (zhi - zlo) * SAMPLES, 0.0, SAMPLES)
    i = np.minimum(np.floor(u).astype(int), SAMPLES - 1)
    j = np.minimum(np.floor(v).astype(int), SAMPLES - 1)
    fu, fv = u - i, v - j
    return (
        table[i, j] * (1 - fu) * (1 - fv)
        + table[i + 1, j] * fu * (1 - fv)
        + table[i, j + 1] * (1 - fu) * fv
        + table[i + 1, j + 1] * fu * fv
    )


def _rect_share(table, yz_box, y0, y1, z0, z1) -> NDArray[np.float64]:
    """Bed share inside the rectangles [y0, y1] × [z0, z1] (broadcast arrays)."""
    return (
        _bed_share(table, yz_box, y1, z1)
        - _bed_share(table, yz_box, y0, z1)
        - _bed_share(table, yz_box, y1, z0)
        + _bed_share(table, yz_box, y0, z0)
    )


def _length_share(length: float, x0, x1) -> NDArray[np.float64]:
    """ℓ([x0, x1]) / L: the drum's share of its length inside [x0, x1]."""
    half = 0.5 * length
    return np.clip(np.minimum(x1, half) - np.maximum(x0, -half), 0.0, None) / length


@dataclass(frozen=True)
class GridPrediction:
    """Modelled spheres per rank of one grid (:func:`predict`)."""

    grid: tuple[int, int, int]
    owned: NDArray[np.float64]
    """Spheres owned by each rank, shape (Px, Py, Pz)."""
    ghosts: NDArray[np.float64]
    """Ghost spheres of each rank, shape (Px, Py, Pz)."""
    ghost_weight: float

    @property
    def nprocs(self) -> int:
        """Px Py Pz."""
        return self.grid[0] * self.grid[1] * self.grid[2]

    @property
    def imbalance(self) -> float:
        """Largest over mean owned spheres, max n / (N / P) [-]."""
        return float(self.owned.max() / self.owned.mean())

    @property
    def work(self) -> NDArray[np.float64]:
        """n + w g per rank [spheres]."""
        return self.owned + self.ghost_weight * self.ghosts

    @property
    def max_work(self) -> float:
        """The largest n + w g [spheres]: the rank every step waits for."""
        return float(self.work.max())

    def text(self) -> str:
        """``"Px Py Pz"`` as the deck writes it."""
        return " ".join(str(p) for p in self.grid)

    def record(self) -> dict[str, float | str]:
        """Summary figures (owned mean/max/min, ghosts mean/max, imbalance)."""
        return {
            "grid": self.text(),
            "owned_mean": float(self.owned.mean()),
            "owned_max": float(self.owned.max()),
            "owned_min": float(self.owned.min()),
            "ghost_mean": float(self.ghosts.mean()),
            "ghost_max": float(self.ghosts.max()),
            "imbalance": self.imbalance,
            "max_work": self.max_work,
        }


def subdomain_edges(
    box: Sequence[float], grid: tuple[int, int, int]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Cut planes of LIGGGHTS' uniform grid: x_i = xlo + i (xhi − xlo) / Px, i = 0..Px (and
    y, z alike) [m]; rank (i, j, k) owns [x_i, x_i+1) × [y_j, y_j+1) × [z_k, z_k+1)."""
    return tuple(  # type: ignore[return-value]
        np.linspace(box[2 * a], box[2 * a + 1], grid[a] + 1) for a in range(3)
    )


@lru_cache(maxsize=4096)
def _section_shares(
    bed: BedModel, py: int, pz: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Bed shares A(Y×Z)/A_bed of the Py × Pz section cells, and of the cells grown by r_c."""
    ylo, yhi, zlo, zhi = yz = bed.box[2:]
    table, rc = bed.section(), bed.cutoff
    ye = np.linspace(ylo, yhi, py + 1)
    ze = np.linspace(zlo, zhi, pz + 1)
    y0, z0 = np.meshgrid(ye[:-1], ze[:-1], indexing="ij")
    y1, z1 = np.meshgrid(ye[1:], ze[1:], indexing="ij")
    return (
        _rect_share(table, yz, y0, y1, z0, z1),
        _rect_share(table, yz, y0 - rc, y1 + rc, z0 - rc, z1 + rc),
    )


def predict(bed: BedModel, grid: tuple[int, int, int], ghost_weight: float) -> GridPrediction:
    """Owned and ghost spheres of every rank of the uniform ``grid`` over ``bed.box``.

    n(Ω) = N ℓ(X)/L A(Y×Z)/A_bed and g(Ω) = n(Ω ⊕ r_c) − n(Ω) (module docstring).
    """
    _, py, pz = grid
    rc = bed.cutoff
    xe = subdomain_edges(bed.box, grid)[0]
    fx = _length_share(bed.length, xe[:-1], xe[1:])
    fx_ext = _length_share(bed.length, xe[:-1] - rc, xe[1:] + rc)
    fyz, fyz_ext = _section_shares(bed, py, pz)
    owned = bed.natoms * fx[:, None, None] * fyz[None, :, :]
    grown = bed.natoms * fx_ext[:, None, None] * fyz_ext[None, :, :]
    return GridPrediction(
        grid=grid, owned=owned, ghosts=np.maximum(grown - owned, 0.0), ghost_weight=ghost_weight
    )


def choose_grid(bed: BedModel, nprocs: int, ghost_weight: float | None = None) -> GridPrediction:
    """The grid of ``nprocs`` ranks with the least largest work n + w g (ties: fewer cuts
    across z, then y); w defaults to :data:`tribodem.deck.step_cost.GHOST_COST`."""
    if nprocs < 1:
        raise ValueError(f"nprocs={nprocs}: must be >= 1")
    if ghost_weight is None:
        ghost_weight = GHOST_COST
    best: GridPrediction | None = None
    best_key: tuple[float, int, int] | None = None
    for grid in factorizations(nprocs):
        p = predict(bed, grid, ghost_weight)
        key = (round(p.max_work, 6), grid[2], grid[1])
        if best_key is None or key < best_key:
            best, best_key = p, key
    assert best is not None
    return best


def bed_model(
    res: ResolvedCase, box: Sequence[float], skin: float, tilt: float = REPOSE_ANGLE
) -> BedModel:
    """The :class:`BedModel` of a resolved case in the deck's ``box`` with neighbour ``skin``."""
    r_max = largest_radius(res)
    x0, x1, y0, y1, z0, z1 = (float(v) for v in box)
    return BedModel(
        natoms=res.natoms,
        length=res.case.drum.length,
        radius=res.case.drum.radius,
        box=(x0, x1, y0, y1, z0, z1),
        area_fraction=min(res.fill_ratio / BED_SOLID_FRACTION, 1.0),
        tilt=tilt,
        cutoff=2.0 * r_max + skin,
    )


def case_bed(res: ResolvedCase, tilt: float = REPOSE_ANGLE) -> BedModel:
    """:func:`bed_model` in the box and with the skin the deck has (:mod:`tribodem.deck.box`:
    the drum grown by BOX_MARGIN × D on every side, skin = SKIN_FACTOR × r_max)."""
    return bed_model(res, deck_box(res), deck_skin(res), tilt=tilt)


def deck_grids(bed: BedModel, ranks: Sequence[int] = DECK_RANKS) -> list[tuple[int, str]]:
    """(P, ``"Px Py Pz"``) of :func:`choose_grid` for each P > 1 of ``ranks`` whose grid is
    not what the deck's fallback ``* * 1`` leaves to LIGGGHTS (every P is listed: LIGGGHTS'
    own pick depends on its box-surface rule, not on the bed)."""
    return [(p, choose_grid(bed, p).text()) for p in ranks if p > 1]
