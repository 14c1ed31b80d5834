"""Model no more than a scene needs: pick N, stiffness scale and timestep from measured charts.

The study (``benchmarks/study_*.py``, ``docs/results.md``) measured, for one small scene,
how the charging rate k_c moves with each shortcut. Its results are a small JSON table
(``tribodem/data/advise_table.json``, written by ``benchmarks/study_summary.py``):

```
{"tolerance": 0.05, "noise_relative_std": 0.04,
 "spheres":   [{"n": 1, "k_c": ..., "status": "ok", "wall_per_sim_s": ...}, ...],
 "stiffness": {"impact": [{"scale": 1e-4, "k_c": ..., "status": "ok"}, ...], "none": [...]},
 "timestep":  {"drum":   [{"fraction": 0.05, "k_c": ..., "status": "ok"}, ...],
               "energy": [{"fraction": 0.05, "drift_per_s": ..., "status": "ok"}, ...],
               "drift_limit_per_s": 0.01},
 "gain":      {"calibration": ..., "scene_k_s": 0.02}}
```

Per charge law, the convergence charts of ``benchmarks/study_convergence.py`` (the
``convergence_{stiffness,spheres}.json`` files of ``docs/results/``) add one list of series
per chart, one series per measured scene; each point holds the bed mean of k_c over the
chart's common span, its bed scatter and ``ratio``, the paired-by-seed ratio of k_c to the
series' cheap reference (softest scale, smallest N):

```
 "convergence": {"fresh_area": {
     "stiffness": [{"scene": "quick", "sphere_shape": false, "scatter": 0.03, "span": 0.2,
                    "points": [{"scale": 1e-4, "k_c": ..., "ratio": 1.0, "beds": 3,
                                "status": "ok"}, ...]}],
     "spheres":   [{"scene": "quick", ..., "points": [{"n": 4, "ratio": ...}, ...]}]},
   "collision": {...}}
```

The rule (:func:`advise`), each part independent. The tolerance is ``tolerance``
(:data:`KC_TOLERANCE`, 5 %), or twice the measured run-to-run scatter of k_c
(``noise_relative_std``) when that is larger, since smaller differences cannot be told
from chance (:func:`effective_tolerance`):

- **spheres N**: the reference is the largest N that ran; walking down from it, N is
  sound while every N from it up to the reference has |k_c / k_c,ref − 1| ≤ tolerance.
  The advice is the smallest sound N.
- **stiffness scale** (per area correction): the reference is the stiffest scale that
  ran; the advice is the softest scale such that it and every stiffer measured scale keep
  k_c within the tolerance.
- **charge law fresh_area** (``[charge] law``): N and the stiffness scale come from the
  fresh-area convergence charts instead (the series of the case's kind: spheres or
  multi-sphere particles), by the same two rules applied to the paired ratios, with the
  tolerance widened to twice the series' measured scatter (``scatter``: by default the
  largest relative standard error of its paired ratios,
  ``benchmarks/study_convergence.py``). A missing chart gives no advice and a note; a
  chart with no cheaper point within the tolerance is noted as not converged. The
  timestep advice stays the one of the timestep chart (collision law).
  The collision law keeps the charts above.
- **timestep fraction** dt / t_R: the reference is the smallest fraction; a fraction is
  sound while every fraction up to it has k_c within the tolerance (drum scene) and an
  energy drift ≤ ``drift_limit_per_s`` (conservative scene), and no run failed (lost
  atoms). The advice is the largest sound fraction.
- **gain**: the largest per-transfer gain of a case is predicted as
  ``calibration × g_Hertz`` with g_Hertz = k_s S_m ξ z / (ε0 A_sp) (docs/model.md#condenser-model)
  for a wall
  impact of the whole particle at the characteristic speed max(ω D/2, √(2 g D)) on its
  largest primary sphere, S_m the Hertz area after the case's stiffness correction, and
  ``calibration`` the measured largest g over g_Hertz of the study scene. g > 1
  overshoots equilibrium, g > 2 diverges (Matsusaka et al. 2000). ``charge.gain_cap`` G
  (> 0) limits the applied gain to G: the gain that matters is min(g, G).
  :func:`gain_problem` turns an applied gain above 2 into a refusal of ``tribodem deck`` and
  ``tribodem run`` (``--force-gain`` overrides it): such a run diverges and flips the sign of
  the charge, so its k_c is meaningless.

Warnings name every setting of the case that is past a failure point: N, scale or
fraction outside the sound range, a fraction above the first failing one, a predicted
g above 1 or 2. The charts come from a 40-particle scene; applying them to another
scene is an extrapolation, which the advice says.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tribodem import resources
from tribodem.case.resolve import RAYLEIGH_LIMIT  # the deck's limit: above it, force_timestep
from tribodem.errors import CaseError

__all__ = [
    "DEFAULT_TABLE",
    "KC_TOLERANCE",
    "Advice",
    "CaseSettings",
    "advise",
    "case_warnings",
    "cheapest_spheres",
    "convergence_series",
    "effective_tolerance",
    "gain_problem",
    "judge_chart",
    "largest_timestep",
    "load_table",
    "percent",
    "predicted_gain",
    "settings_from_case",
    "softest_stiffness",
    "tolerance_text",
    "wall_gain_hertz",
]

DEFAULT_TABLE = resources.advise_table()
"""The measured table shipped with tribodem (``tribodem/data/advise_table.json``, written by
``benchmarks/study_summary.py``)."""
KC_TOLERANCE = 0.05
"""Accepted relative deviation of k_c from the converged value [-] (issue 8: 5 %); the one
definition, imported by the study drivers of ``benchmarks/``."""
TOLERANCE_PARTS = {"nspheres": "N", "stiffness": "stiffness", "dt": "timestep"}
"""The parts of the advice that each judge with their own tolerance (``detail`` keys
``<part>_tolerance``), with the word :func:`tolerance_text` names them by."""
GAIN_OVERSHOOT = 1.0
"""Per-transfer gain above which a transfer overshoots equilibrium [-]
(docs/model.md#condenser-model)."""
GAIN_DIVERGE = 2.0
"""Per-transfer gain above which repeated transfers diverge [-] (docs/model.md#condenser-model)."""


@dataclass(frozen=True)
class CaseSettings:
    """What the rule needs to know about a case (SI units).

    Attributes
    ----------
    name : str
    nspheres : int
        Primary spheres per particle (the smallest over kinds).
    stiffness_scale : float
        E_DEM / E.
    correction : str
        Area correction actually applied: ``impact``, ``quasistatic``, ``hybrid`` or ``none``.
    dt_fraction : float
        Timestep / Rayleigh time of the smallest primary sphere at the DEM modulus.
    wall_gain : float
        g_Hertz of :func:`wall_gain_hertz` (largest over kinds) [-].
    sphere_shape : bool
        Whether every kind is a sphere.
    rolling_renewal : float
        ``[charge] rolling_renewal`` F (0: the collision law); with F > 0 the stiffness advice
        comes from the chart measured with renewal (``stiffness_renewal``).
    gain_cap : float
        ``[charge] gain_cap`` G: the fix applies at most the gain G per transfer (0: no cap).
    law : str
        ``[charge] law``: ``collision`` or ``fresh_area`` (N and stiffness advice from the
        fresh-area convergence charts).
    """

    name: str
    nspheres: int
    stiffness_scale: float
    correction: str
    dt_fraction: float
    wall_gain: float
    sphere_shape: bool = False
    rolling_renewal: float = 0.0
    gain_cap: float = 0.0
    law: str = "collision"


@dataclass(frozen=True)
class Advice:
    """Cheapest sound settings and the warnings for a case (None: no measurement)."""

    case: CaseSettings
    nspheres: int | None
    stiffness_scale: float | None
    dt_fraction: float | None
    predicted_gain: float | None
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    detail: dict[str, Any] = field(default_factory=dict)

    def overrides(self) -> list[str]:
        """``--set`` strings applying the advice."""
        out = []
        if (
            self.nspheres is not None
            and self.nspheres != self.case.nspheres
            and not self.case.sphere_shape
        ):
            out.append(f"particles.spheres={self.nspheres}")
        if self.stiffness_scale is not None and not math.isclose(
            self.stiffness_scale, self.case.stiffness_scale
        ):
            out.append(f"run.stiffness_scale={self.stiffness_scale:g}")
        if self.dt_fraction is not None and not math.isclose(
            self.dt_fraction, self.case.dt_fraction, rel_tol=1e-3
        ):
            out.append(f"run.timestep={self.dt_fraction:g} rayleigh")
            if self.dt_fraction > RAYLEIGH_LIMIT:
                out.append("run.force_timestep=true")
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record."""
        return {
            "case": self.case.__dict__,
            "nspheres": self.nspheres,
            "stiffness_scale": self.stiffness_scale,
            "dt_fraction": self.dt_fraction,
            "predicted_gain": self.predicted_gain,
            "warnings": list(self.warnings),
            "notes": list(self.notes),
            "overrides": self.overrides(),
            **self.detail,
        }


def percent(tol: float) -> str:
    """A tolerance as every advice line prints it: two significant digits, ``9.3%``."""
    return f"{100.0 * tol:.2g}%"


def tolerance_text(detail: Mapping[str, Any]) -> str:
    """The tolerances an :class:`Advice` judged with (its ``detail``): ``9.3%`` when every
    part used the same, else ``32% (N), 46% (stiffness), 9.3% (timestep)``."""
    tols = {
        word: float(detail.get(f"{part}_tolerance", detail["tolerance"]))
        for part, word in TOLERANCE_PARTS.items()
    }
    if len({percent(t) for t in tols.values()}) == 1:
        return percent(next(iter(tols.values())))
    return ", ".join(f"{percent(t)} ({word})" for word, t in tols.items())


def _ok(p: Mapping[str, Any], key: str = "k_c") -> bool:
    v = p.get(key)
    return p.get("status", "ok") == "ok" and isinstance(v, (int, float)) and math.isfinite(v)


def _within(k: float, ref: float, tol: float) -> bool:
    return ref != 0 and abs(k / ref - 1.0) <= tol


def cheapest_spheres(
    points: Sequence[Mapping[str, Any]], tol: float
) -> tuple[int | None, int | None, list[int]]:
    """Smallest N whose k_c, and that of every larger measured N, is within ``tol`` of
    the largest N's.

    Returns
    -------
    (n, n_reference, failing)
        ``failing``: measured N outside the tolerance or failed runs.
    """
    ok = sorted((p for p in points if _ok(p)), key=lambda p: p["n"])
    failing = sorted(int(p["n"]) for p in points if not _ok(p))
    if not ok:
        return None, None, failing
    ref = ok[-1]
    best = int(ref["n"])
    for p in reversed(ok):
        if not _within(p["k_c"], ref["k_c"], tol):
            break
        best = int(p["n"])
    failing += [int(p["n"]) for p in ok if not _within(p["k_c"], ref["k_c"], tol)]
    return best, int(ref["n"]), sorted(set(failing))


def softest_stiffness(
    points: Sequence[Mapping[str, Any]], tol: float
) -> tuple[float | None, float | None, list[float]]:
    """Softest scale whose k_c, and that of every stiffer measured scale, is within
    ``tol`` of the stiffest scale's.

    Returns
    -------
    (scale, scale_reference, failing)
    """
    ok = sorted((p for p in points if _ok(p)), key=lambda p: -p["scale"])
    failing = [float(p["scale"]) for p in points if not _ok(p)]
    if not ok:
        return None, None, sorted(failing)
    ref = ok[0]
    best = float(ref["scale"])
    for p in ok:
        if not _within(p["k_c"], ref["k_c"], tol):
            break
        best = float(p["scale"])
    failing += [float(p["scale"]) for p in ok if not _within(p["k_c"], ref["k_c"], tol)]
    return best, float(ref["scale"]), sorted(set(failing))


def effective_tolerance(tol: float, scatter: Any) -> float:
    """max(``tol``, 2 × ``scatter``): differences below twice the measured relative
    run-to-run scatter of k_c cannot be told from chance [-] (``scatter`` None or not
    finite: ``tol``)."""
    if isinstance(scatter, (int, float)) and math.isfinite(scatter) and 2.0 * scatter > tol:
        return 2.0 * float(scatter)
    return float(tol)


def judge_chart(points: Sequence[Mapping[str, Any]], key: str, tol: float) -> dict[str, Any]:
    """The rule of :func:`cheapest_spheres` (``key`` ``n``) or :func:`softest_stiffness`
    (``key`` ``scale``) on one chart, as a record.

    Returns
    -------
    dict
        ``pick`` (the cheapest sound value), ``reference`` (largest N, stiffest scale),
        ``failing`` (values outside ``tol`` of the reference, or failed), ``off`` (finished
        values outside ``tol``), ``converged`` (finished values exist and none is off),
        ``tolerance``.
    """
    pick: float | None
    ref: float | None
    failing: list[Any]
    if key == "n":
        pick, ref, failing = cheapest_spheres(points, tol)
    elif key == "scale":
        pick, ref, failing = softest_stiffness(points, tol)
    else:
        raise ValueError(f"judge_chart: key {key!r}; use 'n' or 'scale'")
    bad = {float(p[key]) for p in points if not _ok(p)}
    off = [x for x in failing if float(x) not in bad]
    return {
        "pick": pick,
        "reference": ref,
        "failing": failing,
        "off": off,
        "converged": pick is not None and not off,
        "tolerance": tol,
    }


def convergence_series(
    table: Mapping[str, Any], law: str, chart: str, sphere_shape: bool
) -> dict[str, Any] | None:
    """The series of ``table["convergence"][law][chart]`` for a case's kind of particle
    (the series whose ``sphere_shape`` matches, else the first one; None: no chart)."""
    series = ((table.get("convergence") or {}).get(law) or {}).get(chart) or []
    if not series:
        return None
    same = [x for x in series if bool(x.get("sphere_shape")) == sphere_shape]
    return dict((same or series)[0])


def _ratio_points(series: Mapping[str, Any], key: str) -> list[dict[str, Any]]:
    """The points of a convergence series with ``k_c`` = the paired ratio (what is compared)."""
    return [
        {key: p[key], "k_c": p.get("ratio"), "status": p.get("status", "ok")}
        for p in series.get("points", [])
    ]


def largest_timestep(
    drum: Sequence[Mapping[str, Any]],
    energy: Sequence[Mapping[str, Any]],
    tol: float,
    drift_limit: float,
) -> tuple[float | None, float | None, str]:
    """Largest dt / t_R such that every measured fraction up to it is sound.

    Sound: the run finished, k_c within ``tol`` of the smallest fraction's (drum scene),
    |energy drift| per second ≤ ``drift_limit`` (energy scene).

    Returns
    -------
    (fraction, first_failing_fraction, reason)
    """
    fr = sorted({float(p["fraction"]) for p in [*drum, *energy]})
    dmap = {float(p["fraction"]): p for p in drum}
    emap = {float(p["fraction"]): p for p in energy}
    ref = next((dmap[f] for f in fr if f in dmap and _ok(dmap[f])), None)
    best = None
    for f in fr:
        reason = ""
        if f in dmap:
            p = dmap[f]
            if not _ok(p):
                reason = f"drum run at {f:g} t_R: {p.get('failure') or 'no k_c'}"
            elif ref is not None and not _within(p["k_c"], ref["k_c"], tol):
                reason = (
                    f"k_c at {f:g} t_R is {p['k_c'] / ref['k_c'] - 1:+.1%} off the "
                    f"{float(ref['fraction']):g} t_R value"
                )
        if not reason and f in emap:
            p = emap[f]
            if not _ok(p, "drift_per_s"):
                reason = f"energy run at {f:g} t_R: {p.get('failure') or 'no drift'}"
            elif abs(p["drift_per_s"]) > drift_limit:
                reason = (
                    f"energy drift {p['drift_per_s']:.2g}/s at {f:g} t_R exceeds {drift_limit:g}/s"
                )
        if reason:
            return best, f, reason
        best = f
    return best, None, ""


def wall_gain_hertz(
    k_s: float,
    a_sp: float,
    r_sphere: float,
    mass: float,
    speed: float,
    e_real: float,
    nu: float,
    e_wall_real: float,
    nu_wall: float,
    stiffness_scale: float,
    correction: str,
    gap: float,
    image_factor: float,
) -> float:
    """Per-transfer gain g = k_s S_m ξ z / (ε0 A_sp) of one Hertz wall impact [-].

    S_m = π R δ_max, δ_max = (15 m v² / (16 E* √R))^(2/5) (docs/model.md#condenser-model) at the
    DEM modulus
    E × ``stiffness_scale``, then multiplied by the fix's area correction
    (``impact``: (E*_sim/E*_real)^(2/5), ``quasistatic``: ^(2/3), ``none``: 1;
    ``hybrid`` as ``impact``: the largest g is a plain collision's).
    """
    from tribodem.physics.charge import area_correction, area_exponent, wall_gain
    from tribodem.physics.hertz import effective_modulus, hertz_contact_area, hertz_max_overlap

    e_sim = effective_modulus(e_real * stiffness_scale, nu, e_wall_real * stiffness_scale, nu_wall)
    e_re = effective_modulus(e_real, nu, e_wall_real, nu_wall)
    area = hertz_contact_area(r_sphere, hertz_max_overlap(mass, speed, e_sim, r_sphere))
    if correction == "hybrid":
        correction = "impact"  # an impact is a plain collision: the impact factor
    if correction in ("impact", "quasistatic") and stiffness_scale != 1.0:
        area = area * float(area_correction(e_re, e_sim, area_exponent(correction)))
    return float(wall_gain(k_s, area, gap, image_factor, a_sp))


def _gain_a_sp(geometry: Any, rule: str) -> float:
    """A_sp of the largest gain of a kind [m²]: A_p/N (``area_share = "equal"``) or the
    smallest A_sp,i of ``"exposed"`` (docs/model.md#area-share-of-a-primary-sphere)."""
    if rule == "equal":
        return float(geometry.a_sp)
    return float(geometry.a_sp_spheres(rule).min())


def case_wall_gain(res: Any, correction: str | None = None) -> float:
    """g_Hertz of :func:`wall_gain_hertz` for a resolved case, largest over kinds [-]
    (``correction``: the case's area correction unless given; A_sp the smallest of a kind's
    spheres under ``area_share = "exposed"``)."""
    c = res.case
    g = 0.0
    for k in res.kinds:
        g = max(
            g,
            wall_gain_hertz(
                c.charge.k_s,
                _gain_a_sp(k.geometry, c.charge.area_share),
                float(k.geometry.spheres[:, 3].max()),
                k.mass,
                res.impact_speed,
                k.kind.youngs_modulus,
                k.kind.poisson_ratio,
                c.drum.youngs_modulus,
                c.drum.poisson_ratio,
                c.run.stiffness_scale,
                c.area_correction if correction is None else correction,
                c.charge.gap_wall,
                c.charge.image_factor,
            ),
        )
    return g


def settings_from_case(res: Any) -> CaseSettings:
    """:class:`CaseSettings` of a :class:`tribodem.case.resolve.ResolvedCase`."""
    c = res.case
    g = case_wall_gain(res)
    return CaseSettings(
        name=c.name,
        nspheres=min(k.geometry.nspheres for k in res.kinds),
        stiffness_scale=c.run.stiffness_scale,
        correction=c.area_correction,
        dt_fraction=res.timestep / res.rayleigh_time,
        wall_gain=g,
        sphere_shape=all(k.kind.shape == "sphere" for k in res.kinds),
        rolling_renewal=c.charge.rolling_renewal,
        gain_cap=c.charge.gain_cap,
        law=c.charge.law,
    )


def predicted_gain(case: CaseSettings, table: Mapping[str, Any]) -> float | None:
    """Largest per-transfer gain expected: calibration × g_Hertz (None without a calibration)."""
    cal = (table.get("gain") or {}).get("calibration")
    if not isinstance(cal, (int, float)) or not math.isfinite(cal):
        return None
    return float(cal) * case.wall_gain


def applied_gain(gain: float, gain_cap: float) -> float:
    """The gain a transfer applies: min(g, G) with ``charge.gain_cap`` G > 0, else g [-]."""
    return min(gain, gain_cap) if gain_cap > 0 else gain


def gain_problem(res: Any, table: str | Path | None = None) -> str | None:
    """One line refusing a case whose predicted applied gain exceeds 2, or None.

    The gain is :func:`predicted_gain` (the measured calibration × g_Hertz), after
    ``charge.gain_cap``. Above 2 repeated wall transfers diverge: the charge grows each
    collision and flips sign (Matsusaka et al. 2000). The line names the case file, the gain,
    the setting that drives it — the soft DEM contact area (``run.stiffness_scale`` with
    ``charge.stiffness_correction = 'none'``) when the real-modulus area would bring g to 2
    or below, else ``charge.k_s`` — and the fix. None without a readable table (no
    calibration) or when the gain is at most 2.
    """
    p = Path(table) if table is not None else DEFAULT_TABLE
    if not p.is_file():
        return None
    try:
        data = load_table(p)
    except CaseError:
        return None
    case = settings_from_case(res)
    g = predicted_gain(case, data)
    if g is None or not applied_gain(g, case.gain_cap) > GAIN_DIVERGE:
        return None
    c = res.case
    where = f"{c.source or '<case>'}: predicted largest transfer gain g ≈ {g:.3g} > 2"
    effect = "repeated wall transfers diverge and flip the sign of the charge"
    scale = c.run.stiffness_scale
    if c.area_correction == "none" and scale < 1.0:
        cal = g / case.wall_gain if case.wall_gain > 0 else 0.0
        g_real = cal * case_wall_gain(res, "impact")
        if g_real <= GAIN_DIVERGE:
            return (
                f"{where} with run.stiffness_scale = {scale:g} and "
                f"charge.stiffness_correction = 'none' (the soft DEM contact area): {effect}; "
                f"set charge.stiffness_correction = 'impact' (g ≈ {g_real:.2g} with the real "
                "modulus' area)"
            )
    k_s = c.charge.k_s
    return (
        f"{where} with charge.k_s = {k_s:g} C m⁻² V⁻¹: {effect}; lower charge.k_s to at "
        f"most {k_s / g:.2g} (g ≤ 1) or set charge.gain_cap = 1"
    )


def load_table(path: str | Path | None = None) -> dict[str, Any]:
    """Read the measured table (default :data:`DEFAULT_TABLE`).

    Raises
    ------
    CaseError
        If the file is missing or not JSON.
    """
    p = Path(path) if path is not None else DEFAULT_TABLE
    try:
        return json.loads(p.read_text())
    except FileNotFoundError:
        raise CaseError(
            f"--table {p}: no such file; run benchmarks/study_summary.py to write it "
            "from the study results, or pass --table FILE"
        ) from None
    except json.JSONDecodeError as exc:
        raise CaseError(
            f"--table {p}: not valid JSON ({exc}); regenerate it with benchmarks/study_summary.py"
        ) from None
    except UnicodeDecodeError as exc:
        raise CaseError(
            f"--table {p}: not UTF-8 text (byte offset {exc.start}); regenerate it with "
            "benchmarks/study_summary.py"
        ) from None


def advise(case: CaseSettings, table: Mapping[str, Any]) -> Advice:
    """Apply the rule of the module docstring to ``case``."""
    base = float(table.get("tolerance", KC_TOLERANCE))
    warn: list[str] = []
    notes: list[str] = [
        f"charts measured on {table.get('scene', 'the study scene')}; for "
        "another scene they are an extrapolation"
    ]
    noise = table.get("noise_relative_std")
    tol = effective_tolerance(base, noise)
    if tol > base:
        notes.append(
            f"run-to-run scatter of k_c is {noise:.1%}: differences below 2 × that "
            f"({percent(tol)}) are not resolved, so that is the tolerance used "
            f"instead of {percent(base)}"
        )
    detail: dict[str, Any] = {
        "tolerance": tol,
        "nspheres_tolerance": tol,
        "stiffness_tolerance": tol,
        "dt_tolerance": tol,
    }
    if case.law == "fresh_area":
        n, s = _fresh_area(case, table, base, detail, warn, notes)
    else:
        n = _spheres_collision(case, table, tol, detail, warn, notes)
        s = _stiffness_collision(case, table, tol, detail, warn, notes)

    ts = table.get("timestep", {})
    f, f_fail, why = largest_timestep(
        ts.get("drum", []), ts.get("energy", []), tol, float(ts.get("drift_limit_per_s", 0.01))
    )
    detail.update(dt_first_failure=f_fail, dt_failure_reason=why)
    if case.law == "fresh_area" and (ts.get("drum") or ts.get("energy")):
        notes.append("timestep advice from the timestep chart, measured with the collision law")
    if f_fail is not None and case.dt_fraction >= f_fail * (1 - 1e-9):
        warn.append(
            f"run.timestep = {case.dt_fraction:.3g} t_R: at or past the failure point "
            f"{f_fail:g} t_R ({why})"
        )
    elif f is not None and case.dt_fraction > f * (1 + 1e-9):
        warn.append(
            f"run.timestep = {case.dt_fraction:.3g} t_R: above {f:g} t_R, the largest "
            "measured sound fraction (untested in between)"
        )

    g = predicted_gain(case, table)
    applied = None if g is None else applied_gain(g, case.gain_cap)
    if g is not None and applied is not None and applied > GAIN_DIVERGE:
        warn.append(
            f"charge.k_s: predicted largest gain g ≈ {g:.2g} > 2: repeated transfers "
            "diverge; lower k_s or set charge.gain_cap = 1 (tribodem deck and run refuse "
            "it without --force-gain)"
        )
    elif g is not None and applied is not None and applied > GAIN_OVERSHOOT:
        capped = f", capped at charge.gain_cap = {case.gain_cap:g}" if applied < g else ""
        warn.append(
            f"charge.k_s: predicted largest gain g ≈ {g:.2g}{capped} > 1: transfers "
            "overshoot the equilibrium; lower k_s or set charge.gain_cap = 1"
        )
    return Advice(
        case=case,
        nspheres=n,
        stiffness_scale=s,
        dt_fraction=f,
        predicted_gain=g,
        warnings=tuple(warn),
        notes=tuple(notes),
        detail=detail,
    )


def _spheres_warning(
    case: CaseSettings, n: int | None, n_ref: int | None, tol: float, warn: list[str]
) -> None:
    if n is not None and not case.sphere_shape and case.nspheres < n:
        warn.append(
            f"particles.spheres = {case.nspheres}: below N = {n}, the fewest spheres "
            f"whose k_c stays within {percent(tol)} of N = {n_ref}"
        )


def _stiffness_warning(
    case: CaseSettings, s: float | None, s_ref: float | None, tol: float, warn: list[str]
) -> None:
    if s is not None and case.stiffness_scale < s * (1 - 1e-9):
        warn.append(
            f"run.stiffness_scale = {case.stiffness_scale:g} with correction "
            f"{case.correction!r}: softer than {s:g}, the softest scale measured to keep "
            f"k_c within {percent(tol)} of E × {s_ref:g}"
        )


def _spheres_collision(
    case: CaseSettings,
    table: Mapping[str, Any],
    tol: float,
    detail: dict[str, Any],
    warn: list[str],
    notes: list[str],
) -> int | None:
    """N advice from the ``spheres`` chart (collision law)."""
    n, n_ref, n_fail = cheapest_spheres(table.get("spheres", []), tol)
    detail.update(nspheres_reference=n_ref, nspheres_failing=n_fail)
    if n is not None and n == n_ref and not case.sphere_shape:
        notes.append(
            f"k_c is not converged in N: no measured N below {n_ref} is within "
            f"{percent(tol)} of N = {n_ref}, so N = {n_ref} itself may not be converged"
        )
    if case.sphere_shape:
        notes.append("the particles are spheres: one primary sphere is exact, N does not apply")
    _spheres_warning(case, n, n_ref, tol, warn)
    return n


def _stiffness_collision(
    case: CaseSettings,
    table: Mapping[str, Any],
    tol: float,
    detail: dict[str, Any],
    warn: list[str],
    notes: list[str],
) -> float | None:
    """Stiffness advice from the ``stiffness`` (or ``stiffness_renewal``) chart."""
    # the stiffness dependence differs in kind with rolling renewal (docs/results.md §2e)
    chart = "stiffness_renewal" if case.rolling_renewal > 0 else "stiffness"
    stiff = table.get(chart, {}).get(case.correction, [])
    s, s_ref, s_fail = softest_stiffness(stiff, tol)
    detail.update(stiffness_reference=s_ref, stiffness_failing=s_fail, stiffness_chart=chart)
    if case.rolling_renewal > 0:
        notes.append(
            f"charge.rolling_renewal = {case.rolling_renewal:g}: stiffness advice from the "
            "chart measured with rolling renewal (F = 1)"
        )
    if s is None:
        notes.append(f"no stiffness measurement with correction {case.correction!r}")
    elif s == s_ref and len([p for p in stiff if _ok(p)]) > 1:
        notes.append(
            f"k_c is not converged in stiffness: no measured scale softer than "
            f"{s_ref:g} is within {percent(tol)} of it (correction {case.correction!r})"
        )
    _stiffness_warning(case, s, s_ref, tol, warn)
    return s


def _fresh_area(
    case: CaseSettings,
    table: Mapping[str, Any],
    base: float,
    detail: dict[str, Any],
    warn: list[str],
    notes: list[str],
) -> tuple[int | None, float | None]:
    """N and stiffness advice from the fresh-area convergence charts."""
    law = "fresh_area"
    n: int | None = None
    if case.sphere_shape:
        notes.append("the particles are spheres: one primary sphere is exact, N does not apply")
        detail.update(nspheres_reference=None, nspheres_failing=[])
    else:
        sp = convergence_series(table, law, "spheres", False)
        if sp is None:
            notes.append(
                "no fresh-area chart of N in the table (benchmarks/study_convergence.py): "
                "no N advice under charge.law = fresh_area"
            )
            detail.update(nspheres_reference=None, nspheres_failing=[])
        else:
            tol_n = effective_tolerance(base, sp.get("scatter"))
            v = judge_chart(_ratio_points(sp, "n"), "n", tol_n)
            n, n_ref = v["pick"], v["reference"]
            detail.update(
                nspheres_reference=n_ref,
                nspheres_failing=v["failing"],
                nspheres_tolerance=tol_n,
                nspheres_chart=f"convergence.{law}.spheres ({sp.get('scene')})",
            )
            if n is not None and n == n_ref:
                notes.append(
                    f"fresh-area k_c is not converged in N: no measured N below {n_ref} is "
                    f"within {percent(tol_n)} of N = {n_ref} (paired by bed)"
                )
            _spheres_warning(case, n, n_ref, tol_n, warn)
    st = convergence_series(table, law, "stiffness", case.sphere_shape)
    if st is None:
        notes.append(
            "no fresh-area chart of the stiffness scale in the table "
            "(benchmarks/study_convergence.py): no stiffness advice under charge.law = fresh_area"
        )
        detail.update(stiffness_reference=None, stiffness_failing=[], stiffness_chart=None)
        return n, None
    tol_s = effective_tolerance(base, st.get("scatter"))
    pts = _ratio_points(st, "scale")
    v = judge_chart(pts, "scale", tol_s)
    s, s_ref = v["pick"], v["reference"]
    detail.update(
        stiffness_reference=s_ref,
        stiffness_failing=v["failing"],
        stiffness_tolerance=tol_s,
        stiffness_chart=f"convergence.{law}.stiffness ({st.get('scene')})",
    )
    if bool(st.get("sphere_shape")) != case.sphere_shape:
        kind = "spheres" if st.get("sphere_shape") else "multi-sphere particles"
        notes.append(f"fresh-area stiffness chart measured on {kind} only ({st.get('scene')})")
    if tol_s > base:
        notes.append(
            f"measured scatter of the fresh-area k_c ratios is {st.get('scatter'):.1%} "
            f"({st.get('scene')}, first {st.get('span', float('nan')):.3g} s): stiffness "
            f"tolerance {percent(tol_s)}"
        )
    if s is not None and s == s_ref and len([p for p in pts if _ok(p)]) > 1:
        notes.append(
            f"fresh-area k_c is not converged in stiffness: no measured scale softer than "
            f"{s_ref:g} is within {percent(tol_s)} of it (paired by bed)"
        )
    _stiffness_warning(case, s, s_ref, tol_s, warn)
    return n, s


def case_warnings(res: Any, table: str | Path | None = None) -> tuple[str, ...]:
    """The warnings of :func:`advise` for a resolved case, for ``tribodem deck|run``.

    Parameters
    ----------
    res : ResolvedCase
    table : path, optional
        Measured table (default :data:`DEFAULT_TABLE`).

    Returns
    -------
    tuple of str
        Empty when the table does not exist (a checkout without study results); one
        warning saying so when it exists but cannot be read. Never raises CaseError.
    """
    p = Path(table) if table is not None else DEFAULT_TABLE
    if not p.is_file():
        return ()
    try:
        data = load_table(p)
    except CaseError as exc:
        return (f"advice skipped: {exc}",)
    return advise(settings_from_case(res), data).warnings
