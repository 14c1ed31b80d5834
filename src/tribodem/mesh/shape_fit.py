"""Fit a :class:`~tribodem.mesh.shape_family.RadialFamily` member to two shape ratios.

Targets are the scale-free pair ρ = D_max / D_v and ψ (sphericity); the caller
then scales the mesh uniformly to the target volume, which fixes D_max too.

Nested one-dimensional root finding (Brent), robust because each level has a
sign-changing bracket:

- inner: for a roughness t, the elongation s* with ρ(t, s*) = ρ_target to
  ~1e-15. ρ(t, 0) is the roughness-only shape (near 1) and ρ grows with s
  (lumps appear, then the axial stretch adds ~s^(2/3)); a bracket is found by
  stepping from the previous s* (warm start) or from 0.
- outer: the roughness t* with ψ(t*, s*(t*)) = ψ_target. At t = 0 the shape is
  smooth (ψ near the ellipsoid value for that ρ); ψ falls as t grows (dimples,
  facets), so t is stepped until ψ drops below the target, then bisected.

Failures say which way the target lies outside the family's reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from tribodem.mesh.shape_family import RadialFamily
from tribodem.mesh.shape_metrics import shape_ratios

__all__ = ["FamilyFit", "Unreachable", "fit_family"]

ELONGATION_MAX = 4.0
"""Largest elongation s (axial stretch factor), ρ up to ~2.4 [-]."""
ROUGHNESS_STEP = 0.5
ROUGHNESS_MAX = 8.0
"""Roughness scan: step and upper end [-]; facets cut at most 80 % deep there."""
_S_XTOL = 1e-15
_T_XTOL = 1e-7


class Unreachable(Exception):
    """The family cannot meet the target; ``kind`` says which way, ``bound`` how far.

    kind: ``"compact"`` (ρ below that of the smooth sphere grid; ``bound`` is
    that ρ), ``"elongated"`` (ρ too large even at s = ELONGATION_MAX),
    ``"smooth"`` (ψ above the smoothest member at this ρ; ``bound`` is that ψ),
    ``"rough"`` (ψ below the roughest member that still has ρ ≤ target;
    ``bound`` is its ψ), ``"unstable"`` (a jump in the inner solution).
    """

    def __init__(self, kind: str, bound: float = float("nan")) -> None:
        super().__init__(kind)
        self.kind = kind
        self.bound = bound


@dataclass(frozen=True)
class FamilyFit:
    """A fitted member: parameters, achieved ratios and evaluation count."""

    roughness: float
    elongation: float
    rho: float
    psi: float
    evaluations: int


class _Problem:
    """Memoised ρ(t, s) and ψ(t, s) of one family, with an evaluation count."""

    def __init__(self, family: RadialFamily) -> None:
        self.family = family
        self.evaluations = 0
        self._memo: dict[tuple[float, float], tuple[float, float]] = {}

    def ratios(self, t: float, s: float) -> tuple[float, float]:
        key = (float(t), float(s))
        if key not in self._memo:
            self.evaluations += 1
            self._memo[key] = shape_ratios(self.family.vertices(t, s), self.family.faces)
        return self._memo[key]

    def elongation(self, t: float, rho: float, guess: float | None, xtol: float) -> float | None:
        """s* with ρ(t, s*) = rho; None if ρ(t, 0) > rho; inf if ρ stays below rho."""

        def f(s: float) -> float:
            return self.ratios(t, s)[0] - rho

        lo, hi = 0.0, None
        if guess is None or f(guess) < 0.0:
            lo = 0.0 if guess is None else guess
            if guess is None and f(0.0) > 0.0:
                return None
            step = 0.1 if guess is None else 0.02
            while hi is None:
                cand = min(lo + step * max(1.0, lo), ELONGATION_MAX)
                if f(cand) >= 0.0:
                    hi = cand
                elif cand >= ELONGATION_MAX:
                    return float("inf")
                else:
                    lo, step = cand, 1.5 * step
        else:  # f(guess) >= 0: walk down to a point with f < 0
            hi, step = guess, 0.02
            while True:
                lo = max(0.0, hi - step)
                if f(lo) < 0.0:
                    break
                if lo == 0.0:
                    return None
                hi, step = lo, 2.0 * step
        return float(brentq(f, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps))


def fit_family(family: RadialFamily, rho: float, psi: float) -> FamilyFit:
    """Find (t, s) with ρ(t, s) = rho (to ~1e-14) and ψ(t, s) = psi (to ~1e-6).

    Raises
    ------
    Unreachable
        If the family cannot reach the target (see its ``kind``).
    """
    prob = _Problem(family)
    state: dict[str, float | None] = {"s": None}

    def g(t: float) -> float:
        s = prob.elongation(t, rho, state["s"], xtol=1e-12)
        if s is None or not np.isfinite(s):
            raise Unreachable("unstable")
        state["s"] = s
        return prob.ratios(t, s)[1] - psi

    s0 = prob.elongation(0.0, rho, None, xtol=1e-12)
    if s0 is None:
        raise Unreachable("compact", prob.ratios(0.0, 0.0)[0])
    if s0 == float("inf"):
        raise Unreachable("elongated")
    psi0 = prob.ratios(0.0, s0)[1]
    if psi0 < psi:
        raise Unreachable("smooth", psi0)
    state["s"] = s0
    t_lo, last_psi = 0.0, psi0
    while True:
        t_hi = t_lo + ROUGHNESS_STEP
        if t_hi > ROUGHNESS_MAX:
            raise Unreachable("rough", last_psi)
        s = prob.elongation(t_hi, rho, state["s"], xtol=1e-12)
        if s is None or not np.isfinite(s):
            raise Unreachable("rough", last_psi)
        state["s"] = s
        last_psi = prob.ratios(t_hi, s)[1]
        if last_psi < psi:
            break
        t_lo = t_hi
    t = float(brentq(g, t_lo, t_hi, xtol=_T_XTOL))
    s = prob.elongation(t, rho, state["s"], xtol=_S_XTOL)
    if s is None or not np.isfinite(s):
        raise Unreachable("unstable")
    achieved = prob.ratios(t, s)
    return FamilyFit(t, s, achieved[0], achieved[1], prob.evaluations)
