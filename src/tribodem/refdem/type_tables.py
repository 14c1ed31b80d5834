"""Per atom-type-pair contact constants of a reference scene (SI units).

For atom types a, b (indices into (nt, nt) tables, nt = largest type + 1):

- Y*, G* and β as LIGGGHTS' ``createYeff``, ``createGeff``, ``createBetaEff``
  (:mod:`tribodem.refdem.contact`), μ the friction coefficient;
- the contact-area factor of ``stiffness_correction`` (docs/model.md#stiffness-correction):
  (Y*_real/Y*_sim)^(-p) with p = 2/5 (``impact``), 2/3 (``quasistatic``), 0 (``none``);
  under ``hybrid`` the area stays uncorrected (factor 1) and the tracker scales each
  transfer by the impact or quasi-static table (docs/model.md#hybrid-correction);
- the fresh-area law's radius factor (Y*_real/Y*_sim)^(-1/3): a = √(R* δ) times it is the
  elastic Hertz force's contact radius at the real modulus (docs/model.md#inputs-per-step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tribodem.errors import EngineError
from tribodem.refdem.contact import (
    beta_from_restitution,
    shear_modulus_eff,
    youngs_modulus_eff,
)
from tribodem.refdem.scene import Scene

__all__ = ["TypeTables", "type_tables"]

Array = NDArray[np.float64]

_AREA_EXPONENT = {"none": 0.0, "impact": 0.4, "quasistatic": 2.0 / 3.0}


@dataclass
class TypeTables:
    """(nt, nt) tables indexed by the two atom types of a contact."""

    y_eff: Array
    """Effective Young's modulus Y* [Pa]."""
    g_eff: Array
    """Effective shear modulus G* [Pa]."""
    beta: Array
    """Damping ratio β [-] (0 where the pair has no restitution)."""
    mu: Array
    """Friction coefficient [-]."""
    area_factor: Array
    """Contact-area factor of ``stiffness_correction`` [-] (1 under ``none``, ``hybrid``)."""
    area_factor_impact: Array
    """Impact-corrected area factor under ``hybrid`` [-] (1 otherwise)."""
    area_factor_quasi: Array
    """Quasi-static area factor under ``hybrid`` [-] (1 otherwise)."""
    radius_factor: Array
    """Fresh-area contact-radius factor (Y*_real/Y*_sim)^(-1/3) [-]."""


def type_tables(scene: Scene) -> TypeTables:
    """The contact constants of every pair of ``scene``'s atom types.

    Raises
    ------
    EngineError
        If a restitution is outside (0, 1], or a stiffness correction lacks
        ``youngs_real`` for a type.
    """
    nt = max(scene.materials) + 1
    t = TypeTables(*(np.zeros((nt, nt)) for _ in range(4)), *(np.ones((nt, nt)) for _ in range(4)))
    ch = scene.charge
    hybrid = ch is not None and ch.stiffness_correction == "hybrid"
    for a, ma in scene.materials.items():
        for b, mb in scene.materials.items():
            e_, n_ = (ma.youngs_modulus, ma.poisson_ratio), (mb.youngs_modulus, mb.poisson_ratio)
            t.y_eff[a, b] = youngs_modulus_eff(*e_, *n_)
            t.g_eff[a, b] = shear_modulus_eff(*e_, *n_)
            rest = scene.restitution.get((a, b), scene.restitution.get((b, a)))
            fric = scene.friction.get((a, b), scene.friction.get((b, a)))
            if rest is None or fric is None:
                continue
            if not 0.0 < rest <= 1.0:
                raise EngineError(
                    f"reference scene: restitution {rest} for types ({a}, {b}) must be in (0, 1]"
                )
            t.beta[a, b] = beta_from_restitution(rest)
            t.mu[a, b] = fric
            if ch is None or ch.stiffness_correction == "none":
                continue
            if ch.youngs_real is None or a not in ch.youngs_real or b not in ch.youngs_real:
                raise EngineError(
                    "reference scene: stiffness_correction needs "
                    "'youngs_real' for every atom type, walls included"
                )
            real = youngs_modulus_eff(
                ch.youngs_real[a], ma.poisson_ratio, ch.youngs_real[b], mb.poisson_ratio
            )
            ratio = real / t.y_eff[a, b]
            t.radius_factor[a, b] = ratio ** (-1.0 / 3.0)
            if hybrid:
                t.area_factor_impact[a, b] = ratio ** (-0.4)
                t.area_factor_quasi[a, b] = ratio ** (-2.0 / 3.0)
            else:
                t.area_factor[a, b] = ratio ** (-_AREA_EXPONENT[ch.stiffness_correction])
    return t
