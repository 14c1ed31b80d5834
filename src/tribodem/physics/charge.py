"""The condenser model of contact electrification (docs/model.md#condenser-model; Pei et al. 2015
eqs. 1-8).

Per collision of a primary sphere i with a surface j, sphere i gains
``Δq = k_s · S_m · ΔV`` and j loses it. All functions are pure and vectorise
over numpy arrays. Units: C, m², V, C m⁻² V⁻¹.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from tribodem.constants import EPSILON_0

__all__ = [
    "area_correction",
    "equilibrium_charge_density",
    "pair_gain",
    "pair_transfer",
    "transfer_gain",
    "wall_transfer",
]

CorrectionMode = Literal["none", "impact", "quasistatic"]

#: Exponent n in S_real = S_sim (E*_sim / E*_real)^n, per correction mode.
_CORRECTION_EXPONENT = {"none": 0.0, "impact": 0.4, "quasistatic": 2.0 / 3.0}


def equilibrium_charge_density(dphi: ArrayLike, gap: float, image_factor: float = 2.0):
    """Surface charge density at which wall contacts stop charging [C/m²].

    σ_∞ = ε0 ΔW / (ξ z) (ΔV = 0 in docs/model.md#condenser-model); 6.13e-6 C/m² for the paper
    (ΔW = 0.18 V, ξ = 2, z = 130 nm).
    """
    return EPSILON_0 * np.asarray(dphi, dtype=float) / (image_factor * gap)


def transfer_gain(k_s: float, area: ArrayLike, gap: float, image_factor: float, a_sp: ArrayLike):
    """Fraction g of the way to equilibrium moved in one wall transfer [-].

    g = k_s S_m ξ z / (ε0 A_sp). After a transfer q_eq - q' = (1 - g)(q_eq - q):
    g > 1 overshoots, g > 2 diverges.
    """
    return k_s * np.asarray(area) * image_factor * gap / (EPSILON_0 * np.asarray(a_sp))


def pair_gain(k_s: float, area: ArrayLike, gap: float, a_i: ArrayLike, a_j: ArrayLike):
    """Fraction of the charge-density difference closed by one pair transfer [-].

    g = k_s S_m z/ε0 (1/A_i + 1/A_j), from the sphere-sphere ΔV of docs/model.md#condenser-model.
    """
    return (
        k_s * np.asarray(area) * gap / EPSILON_0 * (1.0 / np.asarray(a_i) + 1.0 / np.asarray(a_j))
    )


def wall_transfer(q, a_sp, area, k_s: float, dphi: float, gap: float, image_factor: float = 2.0):
    """Charge a primary sphere gains from one wall collision [C].

    Δq = k_s S_m [ (φ_wall − φ_p) − ξ z/ε0 · q/A_sp ] (docs/model.md#condenser-model), with
    ``dphi`` = φ_wall − φ_particle [V], ``q`` the sphere's charge before [C],
    ``a_sp`` its share of the particle surface [m²], ``area`` = S_m [m²].
    """
    q = np.asarray(q, dtype=float)
    return k_s * np.asarray(area) * (dphi - image_factor * gap / EPSILON_0 * q / np.asarray(a_sp))


def pair_transfer(q_i, a_i, q_j, a_j, area, k_s: float, dphi: float = 0.0, gap: float = 260e-9):
    """Charge sphere i gains from sphere j in one collision [C] (j loses it).

    Δq_i = k_s S_m [ (φ_j − φ_i) − z/ε0 (q_i/A_i − q_j/A_j) ] (docs/model.md#condenser-model), with
    ``dphi`` = φ_j − φ_i [V]; no image factor between particles.
    """
    sigma_i = np.asarray(q_i, dtype=float) / np.asarray(a_i)
    sigma_j = np.asarray(q_j, dtype=float) / np.asarray(a_j)
    return k_s * np.asarray(area) * (dphi - gap / EPSILON_0 * (sigma_i - sigma_j))


def area_correction(area, e_sim: float, e_real: float, mode: CorrectionMode = "impact"):
    """Contact area the real material would have, from the simulated one [m²].

    A DEM run at reduced stiffness (E*_sim < E*_real) over-predicts S_m. For a
    binary impact δ_max ∝ E*^(-2/5), so S_real = S_sim (E*_sim/E*_real)^(2/5)
    (``"impact"``); for a quasi-static contact at a given force a² ∝ E*^(-2/3)
    (``"quasistatic"``); ``"none"`` returns the area unchanged.
    """
    try:
        n = _CORRECTION_EXPONENT[mode]
    except KeyError:
        raise ValueError(
            f"mode must be one of {sorted(_CORRECTION_EXPONENT)}, got {mode!r}"
        ) from None
    return np.asarray(area) * (e_sim / e_real) ** n
