"""Polar charge map of the drum cross-section (Pei et al. 2015 Fig. 10, eq. 8;
docs/model.md#analyses).

Primary-sphere centres are projected along the drum axis x onto the y-z plane; a disc of
radius R about ``centre`` is split into ``n_radial`` rings of equal width and
``n_angular`` equal sectors (θ = atan2(z − z_c, y − y_c), 0 at +y, counter-clockwise
towards +z). In each cell σ_g = Σ q_s in cell / A_g, with A_g = ½ Δθ (r_o² − r_i²).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["PolarGrid", "PolarMap", "polar_charge_map"]


@dataclass(frozen=True)
class PolarGrid:
    """A polar grid over a disc in the y-z plane.

    Attributes
    ----------
    radius : float
        Disc radius R [m] (paper: 1.5e-3, the drum radius).
    n_radial, n_angular : int
        Number of rings (equal width R/n_radial) and sectors (paper: 5 × 20).
    centre : (float, float)
        Disc centre (y_c, z_c) [m]; the drum axis.
    """

    radius: float = 1.5e-3
    n_radial: int = 5
    n_angular: int = 20
    centre: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not self.radius > 0:
            raise ValueError(f"PolarGrid radius = {self.radius} m must be > 0")
        if self.n_radial < 1 or self.n_angular < 1:
            raise ValueError(
                f"PolarGrid needs n_radial, n_angular >= 1, got {self.n_radial} x {self.n_angular}"
            )

    @cached_property
    def r_edges(self) -> np.ndarray:
        """(n_radial+1,) ring edges [m]."""
        return np.linspace(0.0, self.radius, self.n_radial + 1)

    @cached_property
    def theta_edges(self) -> np.ndarray:
        """(n_angular+1,) sector edges [rad], 0 … 2π."""
        return np.linspace(0.0, 2.0 * np.pi, self.n_angular + 1)

    @cached_property
    def cell_areas(self) -> np.ndarray:
        """(n_radial, n_angular) cell areas A_g = ½ Δθ (r_o² − r_i²) [m²]; they sum to πR²."""
        ring = np.diff(self.r_edges**2)
        return 0.5 * np.outer(ring, np.diff(self.theta_edges))

    @cached_property
    def ring_areas(self) -> np.ndarray:
        """(n_radial,) ring areas π (r_o² − r_i²) [m²]."""
        return np.pi * np.diff(self.r_edges**2)

    def cell_of(self, y: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cell indices of points.

        Returns
        -------
        ir, it : (n,) int64
            Ring and sector index (valid where ``inside``).
        inside : (n,) bool
            Point lies in the disc (r < R; a point exactly on r = R counts as inside).
        """
        dy = np.asarray(y, dtype=np.float64) - self.centre[0]
        dz = np.asarray(z, dtype=np.float64) - self.centre[1]
        r = np.hypot(dy, dz)
        theta = np.mod(np.arctan2(dz, dy), 2.0 * np.pi)
        ir = np.minimum((r / self.radius * self.n_radial).astype(np.int64), self.n_radial - 1)
        it = np.minimum(
            (theta / (2.0 * np.pi) * self.n_angular).astype(np.int64), self.n_angular - 1
        )
        return ir, it, r <= self.radius


@dataclass(frozen=True)
class PolarMap:
    """Charge binned on a :class:`PolarGrid` for one frame.

    Attributes
    ----------
    charge : (n_radial, n_angular) float
        Σ q_s per cell [C].
    count : (n_radial, n_angular) int
        Number of primary-sphere centres per cell.
    charge_outside : float
        Charge of spheres whose centre lies outside the disc [C].
    """

    grid: PolarGrid
    charge: np.ndarray
    count: np.ndarray
    charge_outside: float

    @property
    def sigma(self) -> np.ndarray:
        """σ_g = Σq / A_g per cell [C/m²] (Pei et al. 2015 eq. 8)."""
        return self.charge / self.grid.cell_areas

    @property
    def radial_sigma(self) -> np.ndarray:
        """(n_radial,) Σq per ring / ring area [C/m²] (near-wall vs centre)."""
        return self.charge.sum(axis=1) / self.grid.ring_areas

    @property
    def radial_mean_charge(self) -> np.ndarray:
        """(n_radial,) mean charge per primary sphere in each ring [C] (NaN if empty)."""
        n = self.count.sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n > 0, self.charge.sum(axis=1) / np.maximum(n, 1), np.nan)


def polar_charge_map(grid: PolarGrid, y: np.ndarray, z: np.ndarray, q: np.ndarray) -> PolarMap:
    """Bin primary-sphere charges ``q`` [C] at centres (``y``, ``z``) [m] on ``grid``."""
    q = np.asarray(q, dtype=np.float64)
    ir, it, inside = grid.cell_of(y, z)
    flat = ir[inside] * grid.n_angular + it[inside]
    size = grid.n_radial * grid.n_angular
    charge = np.bincount(flat, weights=q[inside], minlength=size).reshape(grid.n_radial, -1)
    count = np.bincount(flat, minlength=size).reshape(grid.n_radial, -1)
    return PolarMap(grid=grid, charge=charge, count=count, charge_outside=float(q[~inside].sum()))
