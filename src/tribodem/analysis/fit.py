"""Fit of the charging curve σ_p(t) (Pei et al. 2015 eq. 9; docs/model.md#analyses).

    σ_p(t) = σ_p0 e^(−k_c t) + σ_p∞ (1 − e^(−k_c t))

The model is linear in (σ_p0, σ_p∞) for a given k_c, so a log-spaced scan over k_c with
linear least squares gives a robust start for scipy's ``curve_fit``, whose covariance
gives the standard errors.

When a fit is ``ok`` (anything else is reported with ``ok`` False and the reason in
``message``; the values are kept):

1. at least one point more than parameters, over a time span, and ``curve_fit`` converged;
2. k_c and its standard error are finite, and σ_p(t) is not still a straight line
   (k_c t_span ≥ :data:`IDENTIFIABLE_TIME_CONSTANTS` for the free-σ_∞ fit);
3. the standard error of k_c is at most :data:`MAX_RELATIVE_STDERR` × k_c (a k_c whose
   error is larger than itself is not determined by the data: zero is within one error);
4. σ_p(t) does not change sign more often than eq. 9 can: the model moves monotonically
   from σ_p0 to σ_p∞, so it crosses zero at most once, and only when it starts charged.
   Sign changes are counted among the points with |σ_p| above
   :data:`SIGN_CHANGE_FRACTION` of the largest |σ_p| (noise near zero is ignored); more
   than one change, or one from an uncharged start, is a charge that flipped sign
   (diverging transfers, transfer gain > 2) or noise.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import OptimizeWarning, curve_fit

__all__ = [
    "EXTRAPOLATION_TIME_CONSTANTS",
    "MAX_RELATIVE_STDERR",
    "SIGN_CHANGE_FRACTION",
    "ChargingFit",
    "charging_curve",
    "fit_charging",
    "sign_changes",
]

EXTRAPOLATION_TIME_CONSTANTS = 3.0
"""A series shorter than this many time constants 1/k_c gives an extrapolated k_c."""

IDENTIFIABLE_TIME_CONSTANTS = 0.1
"""Below this many time constants σ_p(t) is a straight line: k_c and σ_∞ are not
separately determined (only their product, the initial slope)."""

MAX_RELATIVE_STDERR = 1.0
"""A k_c whose standard error exceeds this many times its value is not ok."""

SIGN_CHANGE_FRACTION = 0.1
"""Points with |σ_p| below this fraction of the largest |σ_p| do not count as a sign."""


def charging_curve(t: np.ndarray, k_c: float, sigma_0: float, sigma_inf: float) -> np.ndarray:
    """σ_p(t) of Pei et al. (2015) eq. 9 [C/m²] at times ``t`` [s] for k_c [1/s]."""
    e = np.exp(-k_c * np.asarray(t, dtype=np.float64))
    return sigma_0 * e + sigma_inf * (1.0 - e)


@dataclass(frozen=True)
class ChargingFit:
    """Result of :func:`fit_charging` (SI units; NaN where the fit failed).

    Attributes
    ----------
    k_c, k_c_stderr : float
        Charging coefficient and its standard error [1/s].
    sigma_0, sigma_0_stderr, sigma_inf, sigma_inf_stderr : float
        Initial and equilibrium mean surface charge density and standard errors [C/m²]
        (``sigma_inf_stderr`` is 0 when σ_∞ was fixed).
    r2 : float
        Coefficient of determination.
    t_span : float
        Time covered by the data [s].
    n_points : int
    extrapolated : bool
        t_span < 3/k_c: the data do not reach equilibrium, k_c and σ_∞ lean on the model.
    sigma_inf_fixed : bool
        σ_∞ was held at a given value (the analytic cross-check).
    ok : bool
        The fit is sound: the rules of the module docstring (converged, finite and
        determined k_c, no sign flip of σ_p).
    message : str
    """

    k_c: float
    k_c_stderr: float
    sigma_0: float
    sigma_0_stderr: float
    sigma_inf: float
    sigma_inf_stderr: float
    r2: float
    t_span: float
    n_points: int
    extrapolated: bool
    sigma_inf_fixed: bool
    ok: bool
    message: str = ""

    def predict(self, t: np.ndarray) -> np.ndarray:
        """The fitted curve at times ``t`` [s]."""
        return charging_curve(t, self.k_c, self.sigma_0, self.sigma_inf)

    def to_dict(self) -> dict[str, float | int | bool | str | None]:
        """JSON-ready dict (NaN becomes None)."""
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in asdict(self).items()
        }


def _failed(t_span: float, n: int, fixed: bool, message: str) -> ChargingFit:
    nan = float("nan")
    return ChargingFit(nan, nan, nan, nan, nan, nan, nan, t_span, n, True, fixed, False, message)


def sign_changes(sigma: np.ndarray) -> tuple[int, int]:
    """(sign changes of σ_p, changes eq. 9 allows) among the points with |σ_p| above
    :data:`SIGN_CHANGE_FRACTION` of the largest |σ_p|.

    Eq. 9 allows one change when the series starts charged (|σ_p(0)| above that
    fraction), else none.
    """
    y = np.asarray(sigma, dtype=np.float64)
    y = y[np.isfinite(y)]
    if not y.size:
        return 0, 0
    floor = SIGN_CHANGE_FRACTION * float(np.max(np.abs(y)))
    signs = np.sign(y[np.abs(y) > floor])
    changes = int(np.count_nonzero(signs[1:] != signs[:-1]))
    return changes, int(abs(y[0]) > floor)


def _soundness(k: float, k_err: float, y: np.ndarray) -> str:
    """Why a converged fit is not ok (rules 2-4 of the module docstring), or ''."""
    changes, allowed = sign_changes(y)
    if changes > allowed:
        return (
            f"sigma_p changes sign {changes} time(s) (counting |sigma_p| > "
            f"{SIGN_CHANGE_FRACTION:.0%} of its largest value) but eq. 9 allows {allowed}: "
            "the charge flipped sign (diverging transfers, gain > 2?) or is noise"
        )
    if not (math.isfinite(k) and math.isfinite(k_err)):
        return _UNDETERMINED
    if k_err > MAX_RELATIVE_STDERR * k:
        return (
            f"k_c = {k:.3g} ± {k_err:.2g} 1/s: the standard error exceeds "
            f"{MAX_RELATIVE_STDERR:g} × k_c, the data do not determine k_c"
        )
    return ""


_UNDETERMINED = "standard errors undetermined"


def _scan_k(t: np.ndarray, y: np.ndarray, sigma_inf: float | None, t_span: float) -> float:
    """k_c minimising the residual over a log grid (linear LSQ in σ_0, σ_∞ at each k)."""
    best_k, best = 1.0 / t_span, math.inf
    for k in np.geomspace(1e-3 / t_span, 1e3 / t_span, 241):
        e = np.exp(-k * t)
        if sigma_inf is None:
            a = np.column_stack([e, 1.0 - e])
            coef, *_ = np.linalg.lstsq(a, y, rcond=None)
            res = float(np.sum((a @ coef - y) ** 2))
        else:
            rhs = y - sigma_inf * (1.0 - e)
            s0 = float(e @ rhs / (e @ e))
            res = float(np.sum((s0 * e - rhs) ** 2))
        if res < best:
            best_k, best = float(k), res
    return best_k


def fit_charging(t: np.ndarray, sigma: np.ndarray, sigma_inf: float | None = None) -> ChargingFit:
    """Fit σ_p(t) = σ_0 e^(−k_c t) + σ_∞ (1 − e^(−k_c t)) (Pei et al. 2015 eq. 9).

    Parameters
    ----------
    t : (n,) float
        Times since the charge model started [s] (t = 0 at the start of rotation).
    sigma : (n,) float
        Mean surface charge density σ_p [C/m²].
    sigma_inf : float, optional
        Hold σ_∞ at this value [C/m²] and fit only k_c and σ_0 (e.g. the analytic
        equilibrium ε0 ΔW/(ξ z), docs/model.md#condenser-model).

    Returns
    -------
    ChargingFit
        ``ok`` is False (values NaN) with fewer than 4 finite points (3 with σ_∞ fixed),
        no time span, or a fit that does not converge or leaves its errors undetermined;
        ``extrapolated`` is True when t_span < 3/k_c.
    """
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(sigma, dtype=np.float64)
    good = np.isfinite(t) & np.isfinite(y)
    t, y = t[good], y[good]
    fixed = sigma_inf is not None
    n = int(t.size)
    t_span = float(t.max() - t.min()) if n else 0.0
    need = 3 if fixed else 4  # one more point than parameters, for the standard errors
    if n < need or t_span <= 0:
        return _failed(t_span, n, fixed, f"need >= {need} points over a time span, got {n}")
    scale = float(np.max(np.abs(y))) or 1.0
    ys = y / scale
    sinf_s = None if sigma_inf is None else sigma_inf / scale
    k0 = _scan_k(t, ys, sinf_s, t_span)
    e0 = np.exp(-k0 * t)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            if sinf_s is None:
                a = np.column_stack([e0, 1.0 - e0])
                (s0, si), *_ = np.linalg.lstsq(a, ys, rcond=None)
                popt, pcov = curve_fit(
                    charging_curve,
                    t,
                    ys,
                    p0=[k0, s0, si],
                    bounds=([0, -np.inf, -np.inf], np.inf),
                    maxfev=20000,
                )
                k, s0, si = popt
                err = np.sqrt(np.abs(np.diag(pcov)))
                k_err, s0_err, si_err = err
            else:

                def model(tt: np.ndarray, k: float, s0: float) -> np.ndarray:
                    return charging_curve(tt, k, s0, sinf_s)

                rhs = ys - sinf_s * (1.0 - e0)
                s0 = float(e0 @ rhs / (e0 @ e0))
                popt, pcov = curve_fit(
                    model, t, ys, p0=[k0, s0], bounds=([0, -np.inf], np.inf), maxfev=20000
                )
                (k, s0), si = popt, sinf_s
                k_err, s0_err = np.sqrt(np.abs(np.diag(pcov)))
                si_err = 0.0
    except (RuntimeError, ValueError) as exc:
        return _failed(t_span, n, fixed, f"curve_fit failed: {exc}")
    resid = ys - charging_curve(t, k, s0, si)
    ss_tot = float(np.sum((ys - ys.mean()) ** 2))
    r2 = 1.0 - float(resid @ resid) / ss_tot if ss_tot > 0 else float("nan")
    k, k_err = float(k), float(k_err)
    extrapolated = not (k > 0 and t_span >= EXTRAPOLATION_TIME_CONSTANTS / k)
    msg = (
        f"series covers {t_span * k:.2f} time constants (< {EXTRAPOLATION_TIME_CONSTANTS:g}): "
        "k_c and sigma_inf are extrapolated"
        if extrapolated
        else ""
    )
    if not fixed and k * t_span < IDENTIFIABLE_TIME_CONSTANTS:
        # the covariance of a straight-line fit in (k_c, σ_∞) is meaningless
        k_err = s0_err = si_err = float("nan")
        msg = (
            f"series covers only {t_span * k:.3f} time constants: sigma_p(t) is still "
            "linear, k_c and sigma_inf are not determined separately; use the fit with "
            "sigma_inf fixed"
        )
    bad = _soundness(k, k_err, y)
    if not np.isfinite(k_err):
        msg = f"{_UNDETERMINED}; {msg}"
    if bad and bad != _UNDETERMINED:
        msg = f"{bad}; {msg}" if msg else bad
    return ChargingFit(
        k_c=k,
        k_c_stderr=k_err,
        sigma_0=float(s0) * scale,
        sigma_0_stderr=float(s0_err) * scale,
        sigma_inf=float(si) * scale,
        sigma_inf_stderr=float(si_err) * scale,
        r2=r2,
        t_span=t_span,
        n_points=n,
        extrapolated=extrapolated,
        sigma_inf_fixed=fixed,
        ok=not bad,
        message=msg,
    )
