"""Polar charge maps of the drum cross-section for every frame (Pei et al. 2015 Figs 10-12)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from tribodem.analysis.base import AnalysisBase, RunData, SphereFrame
from tribodem.analysis.polar import PolarGrid, polar_charge_map

__all__ = ["PolarChargeMaps", "default_grid"]


def default_grid(
    run: RunData, n_radial: int = 5, n_angular: int = 20, radius: float | None = None
) -> PolarGrid:
    """The paper's grid: disc of the drum radius (run.json ``drum.diameter``/2, else 1.5 mm)."""
    if radius is None:
        diameter = run.manifest.section("drum").get("diameter")
        radius = float(diameter) / 2 if isinstance(diameter, (int, float)) else 1.5e-3
    return PolarGrid(radius=radius, n_radial=n_radial, n_angular=n_angular)


class PolarChargeMaps(AnalysisBase):
    """σ_g per polar cell and the radial profile for every frame.

    Parameters
    ----------
    run : RunData
    grid : PolarGrid, optional
        Defaults to :func:`default_grid` (5 × 20 cells over the drum radius).

    Results
    -------
    grid : PolarGrid
    time, step : (n_frames,)
    charge : (n_frames, n_radial, n_angular)
        Σ q_s per cell [C].
    count : (n_frames, n_radial, n_angular) int
        Primary-sphere centres per cell.
    sigma : (n_frames, n_radial, n_angular)
        σ_g = Σq / A_g [C/m²] (paper eq. 8).
    radial_sigma : (n_frames, n_radial)
        Σq per ring / ring area [C/m²].
    radial_mean_charge : (n_frames, n_radial)
        Mean charge per primary sphere in each ring [C].
    charge_outside : (n_frames,)
        Charge of spheres whose centre lies outside the disc [C].
    """

    def __init__(self, run: RunData, grid: PolarGrid | None = None) -> None:
        super().__init__(run)
        self.grid = grid if grid is not None else default_grid(run)
        if not isinstance(self.grid, PolarGrid):
            raise TypeError(f"grid must be a PolarGrid, got {type(grid).__name__}")

    def _prepare(self) -> None:
        self._maps: list = []
        self._t: list[tuple[float, int]] = []

    def _single_frame(self, f: SphereFrame) -> None:
        self._maps.append(polar_charge_map(self.grid, f.y, f.z, f.q))
        self._t.append((f.time, f.step))

    def _conclude(self) -> None:
        r, g = self.results, self.grid
        r.grid = g
        r.time = np.array([t for t, _ in self._t], dtype=np.float64)
        r.step = np.array([s for _, s in self._t], dtype=np.int64)
        shape = (len(self._maps), g.n_radial, g.n_angular)
        r.charge = np.array([m.charge for m in self._maps]).reshape(shape)
        r.count = np.array([m.count for m in self._maps], dtype=np.int64).reshape(shape)
        r.sigma = r.charge / g.cell_areas
        r.radial_sigma = r.charge.sum(axis=2) / g.ring_areas
        n = r.count.sum(axis=2)
        with np.errstate(invalid="ignore", divide="ignore"):
            r.radial_mean_charge = np.where(n > 0, r.charge.sum(axis=2) / np.maximum(n, 1), np.nan)
        r.charge_outside = np.array([m.charge_outside for m in self._maps])

    def grid_table(self) -> pd.DataFrame:
        """One row per cell: ring, sector, radii [m], angles [rad], area [m²].

        Written as ``polar_grid.csv``.
        """
        g = self.grid
        ir, it = (
            a.ravel()
            for a in np.meshgrid(np.arange(g.n_radial), np.arange(g.n_angular), indexing="ij")
        )
        return pd.DataFrame(
            {
                "ring": ir,
                "sector": it,
                "r_inner": g.r_edges[ir],
                "r_outer": g.r_edges[ir + 1],
                "theta_start": g.theta_edges[it],
                "theta_end": g.theta_edges[it + 1],
                "area": g.cell_areas.ravel(),
            }
        )

    def cells_table(self) -> pd.DataFrame:
        """Long table, one row per frame and cell (``polar_maps.csv``); the cell geometry
        is in :meth:`grid_table`."""
        r, g = self.results, self.grid
        nf, ncell = r.time.size, g.n_radial * g.n_angular
        ir, it = (
            a.ravel()
            for a in np.meshgrid(np.arange(g.n_radial), np.arange(g.n_angular), indexing="ij")
        )
        return pd.DataFrame(
            {
                "time": np.repeat(r.time, ncell),
                "step": np.repeat(r.step, ncell),
                "ring": np.tile(ir, nf),
                "sector": np.tile(it, nf),
                "count": r.count.reshape(nf, -1).ravel(),
                "charge": r.charge.reshape(nf, -1).ravel(),
                "sigma_g": r.sigma.reshape(nf, -1).ravel(),
            }
        )

    def radial_table(self) -> pd.DataFrame:
        """Long table, one row per frame and ring (``radial_profile.csv``)."""
        r, g = self.results, self.grid
        nf, nr = r.time.size, g.n_radial
        return pd.DataFrame(
            {
                "time": np.repeat(r.time, nr),
                "step": np.repeat(r.step, nr),
                "ring": np.tile(np.arange(nr), nf),
                "r_inner": np.tile(g.r_edges[:-1], nf),
                "r_outer": np.tile(g.r_edges[1:], nf),
                "count": r.count.sum(axis=2).ravel(),
                "charge": r.charge.sum(axis=2).ravel(),
                "sigma": r.radial_sigma.ravel(),
                "mean_sphere_charge": r.radial_mean_charge.ravel(),
            }
        )
