"""Hertz contact formulas used for analytic checks and timestep limits (SI units).

References
----------
.. [1] K. L. Johnson, *Contact Mechanics*, CUP 1985, §4.2 and §11.4.
.. [2] C. Thornton, *Granular Dynamics, Contact Mechanics and Particle System
   Simulations*, Springer 2015, §2.3 (impact duration).
"""

from __future__ import annotations

import math

from scipy.special import gamma

__all__ = [
    "effective_mass",
    "effective_modulus",
    "effective_radius",
    "hertz_contact_area",
    "hertz_contact_time",
    "hertz_max_overlap",
    "rayleigh_time",
]


def effective_modulus(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """Effective modulus E* [Pa]: 1/E* = (1-ν1²)/E1 + (1-ν2²)/E2."""
    return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)


def effective_radius(r1: float, r2: float = math.inf) -> float:
    """Effective radius R* [m]: 1/R* = 1/R1 + 1/R2 (R2 = inf for a flat wall)."""
    return 1.0 / (1.0 / r1 + (0.0 if math.isinf(r2) else 1.0 / r2))


def effective_mass(m1: float, m2: float = math.inf) -> float:
    """Effective mass m* [kg]: 1/m* = 1/m1 + 1/m2 (m2 = inf for a fixed wall)."""
    return 1.0 / (1.0 / m1 + (0.0 if math.isinf(m2) else 1.0 / m2))


def hertz_max_overlap(m_eff: float, v: float, e_eff: float, r_eff: float) -> float:
    """Largest overlap of an undamped Hertz impact [m].

    δ_max = (15 m* v² / (16 E* √R*))^(2/5), from energy conservation with the
    Hertz force F = (4/3) E* √R* δ^(3/2) (Johnson 1985 §11.4).
    """
    return (15.0 * m_eff * v * v / (16.0 * e_eff * math.sqrt(r_eff))) ** 0.4


def hertz_contact_area(r_eff: float, overlap: float) -> float:
    """Hertz contact area S = π a² with a² = R* δ [m²]."""
    return math.pi * r_eff * overlap


#: t_c = C δ_max / v for an undamped Hertz impact:
#: C = 2 ∫₀¹ (1 - x^(5/2))^(-1/2) dx = (4/5) √π Γ(2/5) / Γ(9/10) ≈ 2.9432.
_CONTACT_TIME_FACTOR = 0.8 * math.sqrt(math.pi) * gamma(0.4) / gamma(0.9)


def hertz_contact_time(m_eff: float, v: float, e_eff: float, r_eff: float) -> float:
    """Duration of an undamped Hertz impact [s]: t_c = 2.9432 δ_max / v."""
    return _CONTACT_TIME_FACTOR * hertz_max_overlap(m_eff, v, e_eff, r_eff) / v


def rayleigh_time(radius: float, density: float, youngs_modulus: float, poisson: float) -> float:
    """Rayleigh wave period across a sphere [s], the usual DEM timestep scale.

    t_R = π R √(ρ/G) / (0.1631 ν + 0.8766), G = E / (2(1+ν)) (Thornton 2015 eq. 2.55).
    """
    shear = youngs_modulus / (2.0 * (1.0 + poisson))
    return math.pi * radius * math.sqrt(density / shear) / (0.1631 * poisson + 0.8766)
