"""The condenser model of contact electrification (docs/model.md#condenser-model; Pei et al. 2015
eqs. 1-8), with the names, argument order and floating-point operations of the plugin's
``liggghts_plugin/src/tribocharge_kernel.h`` (compared on random inputs through ctypes in
``tests/plugin/test_tribocharge_kernel_parity.py``).

Per collision of a primary sphere i with a surface j, sphere i gains
``Δq = k_s · S_m · ΔV`` and j loses it. All functions are pure and vectorise
over numpy arrays. Units: C, m², V, C m⁻² V⁻¹.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tribodem.constants import EPSILON_0

__all__ = [
    "AREA_EXPONENT_IMPACT",
    "AREA_EXPONENT_QUASISTATIC",
    "area_correction",
    "area_exponent",
    "equilibrium_charge_density",
    "gain_cap_scale",
    "pair_gain",
    "pair_transfer",
    "renewal_length",
    "surface_travel",
    "transfer_gain",
    "wall_gain",
    "wall_transfer",
]

CorrectionMode = Literal["none", "impact", "quasistatic"]

AREA_EXPONENT_IMPACT = 0.4
"""Exponent p of S ∝ E*^(-p) for a binary impact (δ_max ∝ E*^(-2/5)) [-]."""
AREA_EXPONENT_QUASISTATIC = 2.0 / 3.0
"""Exponent p of S ∝ E*^(-p) for an enduring contact at a given force [-]."""

_CORRECTION_EXPONENT = {
    "none": 0.0,
    "impact": AREA_EXPONENT_IMPACT,
    "quasistatic": AREA_EXPONENT_QUASISTATIC,
}


def equilibrium_charge_density(dphi: ArrayLike, gap: float, image_factor: float = 2.0):
    """Surface charge density at which wall contacts stop charging [C/m²].

    σ_∞ = ε0 ΔW / (ξ z) (ΔV = 0 in docs/model.md#condenser-model); 6.13e-6 C/m² for the paper
    (ΔW = 0.18 V, ξ = 2, z = 130 nm).
    """
    return EPSILON_0 * np.asarray(dphi, dtype=float) / (image_factor * gap)


def wall_gain(k_s: float, area: ArrayLike, gap: float, image_factor: float, a_sp: ArrayLike):
    """Fraction g of the way to equilibrium moved in one wall transfer [-].

    g = k_s S_m ξ z / (ε0 A_sp). After a transfer q_eq - q' = (1 - g)(q_eq - q):
    g > 1 overshoots, g > 2 diverges.
    """
    return k_s * np.asarray(area) * image_factor * gap / (EPSILON_0 * np.asarray(a_sp))


transfer_gain = wall_gain
"""Former name of :func:`wall_gain`, kept for the callers that still use it."""


def pair_gain(k_s: float, area: ArrayLike, gap: float, a_i: ArrayLike, a_j: ArrayLike):
    """Fraction of the charge-density difference closed by one pair transfer [-].

    g = k_s S_m z (1/A_i + 1/A_j)/ε0, from the sphere-sphere ΔV of
    docs/model.md#condenser-model (symmetric in i, j).
    """
    return (
        k_s * np.asarray(area) * gap * (1.0 / np.asarray(a_i) + 1.0 / np.asarray(a_j)) / EPSILON_0
    )


def wall_transfer(q, a_sp, area, k_s: float, dphi, gap: float, image_factor: float = 2.0):
    """Charge a primary sphere gains from one wall collision [C].

    Δq = k_s S_m [ (φ_wall − φ_p) − ξ z/ε0 · q/A_sp ] (docs/model.md#condenser-model, Eq. 4),
    with ``dphi`` = φ_wall − φ_particle [V], ``q`` the sphere's charge before [C],
    ``a_sp`` its share of the particle surface [m²], ``area`` = S_m [m²].
    """
    q = np.asarray(q, dtype=float)
    return k_s * np.asarray(area) * (dphi - image_factor * gap / EPSILON_0 * (q / np.asarray(a_sp)))


def pair_transfer(q_i, a_i, phi_i, q_j, a_j, phi_j, area, k_s: float, gap: float):
    """Charge sphere i gains from sphere j in one collision [C] (j loses it).

    Δq_i = k_s S_m [ (φ_j − φ_i) − z/ε0 (q_i/A_i − q_j/A_j) ] (docs/model.md#condenser-model),
    work functions φ [V], charges q [C], charged areas A [m²], ``area`` = S_m [m²], gap z [m];
    no image factor between particles. Swapping i and j negates the result exactly.
    """
    sigma_i = np.asarray(q_i, dtype=float) / np.asarray(a_i)
    sigma_j = np.asarray(q_j, dtype=float) / np.asarray(a_j)
    dphi = np.asarray(phi_j, dtype=float) - np.asarray(phi_i, dtype=float)
    return (k_s * np.asarray(area)) * (dphi - (gap / EPSILON_0) * (sigma_i - sigma_j))


def area_exponent(mode: str) -> float:
    """Exponent p of the area correction of ``mode``: ``none`` 0, ``impact`` 2/5,
    ``quasistatic`` 2/3 [-]."""
    try:
        return _CORRECTION_EXPONENT[mode]
    except KeyError:
        raise ValueError(
            f"mode must be one of {sorted(_CORRECTION_EXPONENT)}, got {mode!r}"
        ) from None


def area_correction(estar_real, estar_sim, exponent: float):
    """Factor turning the area simulated with modulus E*_sim into the real one [-].

    (E*_real / E*_sim)^(-p): a DEM run at reduced stiffness (E*_sim < E*_real)
    over-predicts S_m; for a binary impact δ_max ∝ E*^(-2/5), p =
    :data:`AREA_EXPONENT_IMPACT`; for a quasi-static contact at a given force
    a² ∝ E*^(-2/3), p = :data:`AREA_EXPONENT_QUASISTATIC` (:func:`area_exponent`).
    """
    return np.power(np.asarray(estar_real, dtype=float) / estar_sim, -exponent)


def gain_cap_scale(gain, cap: float):
    """Scale of a transfer under the gain guard: cap/g where a cap > 0 is set and g
    exceeds it, else 1 [-]."""
    g = np.asarray(gain, dtype=float)
    if cap <= 0.0:
        return np.ones_like(g)
    return np.where(g > cap, cap / np.where(g > 0.0, g, 1.0), 1.0)


def surface_travel(r, dn, dt: float, omega, n) -> NDArray[np.float64]:
    """Surface of a sphere passing through an enduring contact in one step [m].

    travel = R |dn − dt (ω × n)| (docs/fix_tribocharge.md, rolling renewal): ``r`` (k,)
    radius [m], ``dn`` (k, 3) change of the unit contact normal over the step [-], ``dt``
    the step [s], ``omega`` (k, 3) angular velocity [rad/s], ``n`` (k, 3) the normal now
    (from the sphere towards the contact) [-].
    """
    dn, omega, n = (np.asarray(v, dtype=float) for v in (dn, omega, n))
    ex = dn[..., 0] - dt * (omega[..., 1] * n[..., 2] - omega[..., 2] * n[..., 1])
    ey = dn[..., 1] - dt * (omega[..., 2] * n[..., 0] - omega[..., 0] * n[..., 2])
    ez = dn[..., 2] - dt * (omega[..., 0] * n[..., 1] - omega[..., 1] * n[..., 0])
    return np.asarray(r, dtype=float) * np.sqrt(ex * ex + ey * ey + ez * ez)


def renewal_length(factor: float, area):
    """Rolled length after which an enduring contact counts as a new collision, F 2a with
    a = √(S/π) the contact radius of the current area S [m²] [m]."""
    return factor * 2.0 * np.sqrt(np.asarray(area, dtype=float) / math.pi)
