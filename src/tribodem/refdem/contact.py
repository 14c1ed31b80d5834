"""Hertz-Mindlin contact forces as LIGGGHTS 3.8 computes them (SI units).

``pair_style gran model hertz tangential history`` and ``fix wall/gran model
hertz tangential history``, re-derived from LIGGGHTS-PUBLIC's
``normal_model_hertz.h``, ``tangential_model_history.h``,
``surface_model_default.h`` and ``global_properties.cpp``:

- Y* = 1/((1-ν1²)/E1 + (1-ν2²)/E2), G* = 1/(2(2-ν1)(1+ν1)/E1 + 2(2-ν2)(1+ν2)/E2),
  β = ln e / √(ln² e + π²);
- with s = √(R* δ): S_n = 2 Y* s, S_t = 8 G* s, k_n = 4/3 Y* s, k_t = S_t,
  γ_n = -2 √(5/6) β √(S_n m*), γ_t = -2 √(5/6) β √(S_t m*);
- F_n = k_n δ - γ_n v_n (no clamp: ``limitForce off``, the default), along
  the unit normal e_n pointing from j (or the wall) to i;
- tangential spring: ξ += v_t,rel dt, then ξ is projected onto the tangent
  plane; F_t = -k_t ξ; if |F_t| > μ|F_n| it is scaled to μ|F_n| and ξ reset
  to -F_t/k_t (no damping when sliding), else F_t -= γ_t v_t,rel;
- v_t,rel = v_t - (c_i ω_i + c_j ω_j) × e_n with contact radii
  c = r - δ/2; torque on i is -c_i e_n × F_t and on j -c_j e_n × F_t.

m* is the effective mass of the two *bodies* (a multisphere primary sphere
contributes its clump's total mass), and for a wall m* is the body's mass.

The tangential history ξ of a contact lives in its neighbour-list entry; when a list is
rebuilt, :func:`carry_history` hands each surviving contact its ξ (LIGGGHTS' contact
history carried over a neighbour-list build).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tribodem.refdem._vector import cross

__all__ = [
    "ContactForces",
    "beta_from_restitution",
    "carry_history",
    "hertz_mindlin",
    "shear_modulus_eff",
    "youngs_modulus_eff",
]

Array = NDArray[np.float64]

SQRT_FIVE_SIXTHS = math.sqrt(5.0 / 6.0)
"""√(5/6), the factor of the Tsuji-type damping in LIGGGHTS' ``hertz`` model [-]."""


def youngs_modulus_eff(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """Effective modulus Y* [Pa] as ``createYeff``."""
    return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)


def shear_modulus_eff(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """Effective shear modulus G* [Pa] as ``createGeff``: 1/(Σ 2(2-ν)(1+ν)/E)."""
    return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / e1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / e2)


def beta_from_restitution(e: float) -> float:
    """Damping ratio β = ln e / √(ln² e + π²) [-] as ``createBetaEff`` (0 for e = 1)."""
    le = math.log(e)
    return le / math.sqrt(le * le + math.pi * math.pi)


def carry_history(old_keys: NDArray[np.int64], old: Array, keys: NDArray[np.int64]) -> Array:
    """Histories (k, 3) of the contacts ``keys`` (sorted, unique int keys) of a rebuilt list:
    ``old`` (m, 3) of the entries ``old_keys`` (sorted, unique) where the key was there
    before, zero for new contacts."""
    out = np.zeros((keys.size, 3))
    if old_keys.size and keys.size:
        pos = np.minimum(np.searchsorted(old_keys, keys), old_keys.size - 1)
        hit = old_keys[pos] == keys
        out[hit] = old[pos[hit]]
    return out


@dataclass
class ContactForces:
    """Per-contact results of :func:`hertz_mindlin` (n contacts)."""

    force_i: Array
    """(n, 3) total force on i [N] (j gets the opposite)."""
    torque_i: Array
    """(n, 3) torque on sphere i about its centre [N m]."""
    torque_j: Array
    """(n, 3) torque on sphere j about its centre [N m] (zero for walls)."""
    shear: Array
    """(n, 3) updated tangential spring displacement ξ [m]."""
    normal_force: Array
    """(n,) signed normal force F_n [N]."""


def hertz_mindlin(
    en: Array,
    deltan: Array,
    vrel: Array,
    omega_i: Array,
    omega_j: Array | None,
    rad_i: Array,
    rad_j: Array | None,
    meff: Array,
    y_eff: Array,
    g_eff: Array,
    beta: Array,
    mu: Array,
    shear: Array,
    dt: float,
    update_history: bool = True,
) -> ContactForces:
    """Hertz normal + Mindlin (history) tangential force of n contacts.

    Parameters
    ----------
    en : (n, 3) float
        Unit normal from j (or the wall contact point) to i [-].
    deltan : (n,) float
        Overlap δ > 0 [m].
    vrel : (n, 3) float
        v_i - v_j of the sphere centres (v_j: wall velocity at the contact) [m/s].
    omega_i, omega_j : (n, 3) float
        Angular velocities [rad/s]; ``omega_j`` None for a wall.
    rad_i, rad_j : (n,) float
        Sphere radii [m]; ``rad_j`` None for a wall (then R* = r_i).
    meff : (n,) float
        Effective body mass m* [kg].
    y_eff, g_eff, beta, mu : (n,) float
        Y* [Pa], G* [Pa], β [-] and friction coefficient [-] of the type pair.
    shear : (n, 3) float
        Tangential displacement ξ before this step [m].
    dt : float
        Timestep [s].
    update_history : bool
        False during setup (LIGGGHTS' ``shearupdate`` = 0): ξ is not advanced.
    """
    vn = np.einsum("ij,ij->i", vrel, en)
    vt = vrel - vn[:, None] * en
    c_i = rad_i - 0.5 * deltan
    if rad_j is None:
        reff = rad_i
        wr = c_i[:, None] * omega_i
        c_j = None
    else:
        assert omega_j is not None
        reff = rad_i * rad_j / (rad_i + rad_j)
        c_j = rad_j - 0.5 * deltan
        wr = c_i[:, None] * omega_i + c_j[:, None] * omega_j
    vtr = vt - cross(wr, en)

    sqrtval = np.sqrt(reff * deltan)
    sn = 2.0 * y_eff * sqrtval
    kt = 8.0 * g_eff * sqrtval
    kn = (4.0 / 3.0) * y_eff * sqrtval
    gamman = -2.0 * SQRT_FIVE_SIXTHS * beta * np.sqrt(sn * meff)
    gammat = -2.0 * SQRT_FIVE_SIXTHS * beta * np.sqrt(kt * meff)
    fn = kn * deltan - gamman * vn

    if update_history:
        shear = shear + vtr * dt
        shear = shear - np.einsum("ij,ij->i", shear, en)[:, None] * en
    ft = -kt[:, None] * shear
    ft_shear = kt * np.sqrt(np.einsum("ij,ij->i", shear, shear))
    ft_friction = mu * np.abs(fn)
    slide = ft_shear > ft_friction
    if np.any(slide):
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(ft_shear > 0.0, ft_friction / ft_shear, 0.0)
        ft = np.where(slide[:, None], ft * ratio[:, None], ft - gammat[:, None] * vtr)
        if update_history:
            shear = np.where(slide[:, None], -ft / kt[:, None], shear)
    else:
        ft = ft - gammat[:, None] * vtr
    tor = cross(en, ft)
    torque_i = -c_i[:, None] * tor
    torque_j = np.zeros_like(tor) if c_j is None else -c_j[:, None] * tor
    return ContactForces(
        force_i=fn[:, None] * en + ft,
        torque_i=torque_i,
        torque_j=torque_j,
        shear=shear,
        normal_force=fn,
    )
