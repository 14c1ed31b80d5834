"""Charge time series of a run: Σq, wall charge, σ_p, q/m, τ, charge per particle
(docs/model.md#analyses)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from tribodem.analysis.base import AnalysisBase, RunData, SphereFrame
from tribodem.analysis.reductions import (
    intra_particle_deviation,
    particle_sums,
    particle_totals,
)

__all__ = ["TIMESERIES_COLUMNS", "ChargeTimeSeries"]

TIMESERIES_COLUMNS = (
    "time",
    "particle_charge",
    "wall_charge",
    "sigma_mean",
    "charge_to_mass",
    "tau",
)
"""Leading columns of ``analysis/timeseries.csv`` (issue 6 contract)."""


class ChargeTimeSeries(AnalysisBase):
    """Per-frame charge reductions.

    Results
    -------
    time, step : (n_frames,)
        t [s] since the charge start, and the LIGGGHTS step.
    particle_charge : (n_frames,)
        Σ q over all primary spheres [C].
    wall_charge : (n_frames,)
        Drum charge from the thermo log (``thermo_columns.wall_charge``), linearly
        interpolated to the dump steps [C]; NaN without a log.
    particle_charge_log : (n_frames,)
        Σ q as the fix reports it in the log (cross-check) [C].
    sigma_mean : (n_frames,)
        σ_p = Σq / ΣA_p [C/m²], A_p from run.json per atom type.
    charge_to_mass : (n_frames,)
        Σq / Σm [C/kg].
    tau : (n_frames,)
        Relative intra-particle charge deviation τ (Pei et al. 2015 eq. 10).
    n_particles, n_spheres : (n_frames,) int
    q_by_index : (n_frames, n_sp)
        q̄_si, mean charge per primary-sphere index [C].
    particle_labels : (m,) int
        Particle labels (mol) seen in any frame.
    particle_charges : (n_frames, m)
        Charge of each particle [C] (NaN where absent).
    table : pandas.DataFrame
        The ``timeseries.csv`` table.
    """

    def __init__(self, run: RunData) -> None:
        super().__init__(run)

    def _prepare(self) -> None:
        self._rows: list[tuple] = []
        self._qidx: list[np.ndarray] = []
        self._particles: list[tuple[np.ndarray, np.ndarray]] = []

    def _single_frame(self, f: SphereFrame) -> None:
        ptypes = self._run.manifest.particle_types
        n_part, area, mass = particle_totals(f.labels, f.types, ptypes, f.source)
        qsum = float(f.q.sum())
        tau, q_i = intra_particle_deviation(f.q, f.index)
        with np.errstate(invalid="ignore", divide="ignore"):
            sigma = qsum / area if area else np.nan
            qm = qsum / mass if mass else np.nan
        self._rows.append((f.time, f.step, qsum, sigma, qm, tau, n_part, f.q.size))
        self._qidx.append(q_i)
        self._particles.append(particle_sums(f.labels, f.q))

    def _conclude(self) -> None:
        r = self.results
        cols = (
            "time",
            "step",
            "particle_charge",
            "sigma_mean",
            "charge_to_mass",
            "tau",
            "n_particles",
            "n_spheres",
        )
        arr = list(zip(*self._rows, strict=True)) if self._rows else [()] * len(cols)
        for name, values in zip(cols, arr, strict=True):
            dtype = np.int64 if name in ("step", "n_particles", "n_spheres") else np.float64
            r[name] = np.asarray(values, dtype=dtype)
        r.wall_charge = self._run.thermo_at("wall_charge", r.step)
        r.particle_charge_log = self._run.thermo_at("particle_charge", r.step)
        n_sp = max((q.size for q in self._qidx), default=0)
        r.q_by_index = np.full((len(self._qidx), n_sp), np.nan)
        for i, q in enumerate(self._qidx):
            r.q_by_index[i, : q.size] = q
        labels = (
            np.unique(np.concatenate([p[0] for p in self._particles]))
            if self._particles
            else np.empty(0, dtype=np.int64)
        )
        r.particle_labels = labels
        r.particle_charges = np.full((len(self._particles), labels.size), np.nan)
        for i, (lab, q) in enumerate(self._particles):
            r.particle_charges[i, np.searchsorted(labels, lab)] = q
        table = pd.DataFrame({c: r[c] for c in TIMESERIES_COLUMNS})
        table["step"] = r.step
        table["particle_charge_log"] = r.particle_charge_log
        table["n_particles"] = r.n_particles
        r.table = table
