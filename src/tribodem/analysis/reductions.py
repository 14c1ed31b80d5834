"""Per-frame reductions on primary-sphere arrays (pure functions, SI units).

Implements the quantities of docs/model.md#analyses: total charge, mean surface charge density
σ_p = Σq / ΣA_p, charge-to-mass ratio, charge per particle, and the relative
intra-particle charge deviation τ (Pei et al. 2015, eq. 10).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from tribodem.analysis.manifest import ParticleType
from tribodem.errors import DumpError

__all__ = [
    "intra_particle_deviation",
    "particle_labels",
    "particle_sums",
    "particle_totals",
    "primary_index",
]


def particle_labels(ids: np.ndarray, mols: np.ndarray | None) -> np.ndarray:
    """Particle label of each primary sphere.

    Parameters
    ----------
    ids, mols : (n,) int arrays
        Atom ids and multisphere body ids (dump ``mol``). ``mols`` may be None, and
        atoms with ``mol <= 0`` (plain spheres, not in a multisphere body) are each
        their own particle.

    Returns
    -------
    (n,) int64
        ``mol`` where it is positive, else ``-id`` (unique, never clashes with a mol).
    """
    ids = np.asarray(ids, dtype=np.int64)
    if mols is None:
        return -ids
    mols = np.asarray(mols, dtype=np.int64)
    return np.where(mols > 0, mols, -ids)


def primary_index(ids: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Primary-sphere index: the rank (0-based) of ``id`` within its particle.

    Atom ids of one multisphere body are consecutive in template order (run directory
    contract), so the rank of the id is the template sphere index.

    Parameters
    ----------
    ids : (n,) int
        Atom ids.
    labels : (n,) int
        Particle labels (:func:`particle_labels`).

    Returns
    -------
    (n,) int64
    """
    ids = np.asarray(ids, dtype=np.int64)
    labels = np.asarray(labels, dtype=np.int64)
    order = np.lexsort((ids, labels))
    lab = labels[order]
    start = np.ones(lab.size, dtype=bool)
    start[1:] = lab[1:] != lab[:-1]
    first = np.maximum.accumulate(np.where(start, np.arange(lab.size), 0))
    rank = np.empty(lab.size, dtype=np.int64)
    rank[order] = np.arange(lab.size) - first
    return rank


def particle_sums(labels: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sum ``values`` per particle.

    Returns
    -------
    unique_labels : (m,) int64
        Sorted particle labels.
    sums : (m,) float64
        Sum of ``values`` over each particle's primary spheres.
    """
    uniq, inv = np.unique(np.asarray(labels, dtype=np.int64), return_inverse=True)
    return uniq, np.bincount(inv, weights=np.asarray(values, dtype=np.float64), minlength=uniq.size)


def particle_totals(
    labels: np.ndarray, types: np.ndarray, ptypes: Mapping[int, ParticleType], source: str = "dump"
) -> tuple[int, float, float]:
    """Number of particles and their summed surface area ΣA_p [m²] and mass Σm [kg].

    Raises
    ------
    DumpError
        If an atom type is missing from ``ptypes`` (run.json ``particle_types``).
    """
    uniq, first = np.unique(np.asarray(labels), return_index=True)
    ptype = np.asarray(types, dtype=np.int64)[first]
    area = mass = 0.0
    for t, count in zip(*np.unique(ptype, return_counts=True), strict=True):
        if int(t) not in ptypes:
            raise DumpError(
                f"{source}: atom type {int(t)} is not in run.json particle_types "
                f"(has {sorted(ptypes)}); regenerate run.json"
            )
        area += count * ptypes[int(t)].area
        mass += count * ptypes[int(t)].mass
    return int(uniq.size), area, mass


def intra_particle_deviation(q: np.ndarray, index: np.ndarray) -> tuple[float, np.ndarray]:
    """Relative intra-particle charge deviation τ (Pei et al. 2015 eq. 10; docs/model.md#analyses).

    τ = sqrt( (1/n_sp) Σ_i (q̄_si − q̄_s)² ) / |q̄_s|, where q̄_si is the mean charge of
    the primary spheres with index i over all particles and q̄_s the mean over all
    primary spheres. The absolute value keeps τ positive for negatively charged beds.

    Parameters
    ----------
    q : (n,) float
        Primary-sphere charges [C].
    index : (n,) int
        Primary-sphere index within its particle (:func:`primary_index`).

    Returns
    -------
    tau : float
        τ (dimensionless). 0 when every q̄_si equals q̄_s (e.g. an uncharged bed);
        NaN when q̄_s = 0 but the q̄_si differ, or there are no spheres.
    q_by_index : (n_sp,) float
        q̄_si [C] for i = 0 … n_sp−1 (NaN for an index no particle has).
    """
    q = np.asarray(q, dtype=np.float64)
    index = np.asarray(index, dtype=np.int64)
    if q.size == 0:
        return float("nan"), np.empty(0)
    n_sp = int(index.max()) + 1
    counts = np.bincount(index, minlength=n_sp)
    sums = np.bincount(index, weights=q, minlength=n_sp)
    with np.errstate(invalid="ignore", divide="ignore"):
        q_i = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    present = counts > 0
    if present.sum() == 1:  # single-sphere particles: q̄_s0 is q̄_s by definition
        return 0.0, q_i
    q_s = float(q.mean())
    dev = float(np.sqrt(np.mean((q_i[present] - q_s) ** 2)))
    if dev == 0.0:
        return 0.0, q_i
    if q_s == 0.0:
        return float("nan"), q_i
    return dev / abs(q_s), q_i
