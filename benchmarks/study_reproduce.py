"""Reproduce Pei, Wu & Adams (2015) Tables 4 and 5: the nine paper cases (issue 8 item 1).

Runs ``cases/pei2015-*.toml`` (300 particles, 8 primary spheres, the paper's drum at
30 rpm) with ``--set`` overrides for the settings the study charts allow, analyses each
run (``tribodem analyse``, all figures: charge maps at 0.33, 1.6, 3, 5 s where reached,
σ_p(t) with fits, τ(t)), then writes

- ``OUT/reproduction.csv``: one row per case (ours beside the paper's);
- ``OUT/reproduction.md``: the table in the layout of Tables 4/5, ``not yet run`` where a
  case has no finished run;
- ``OUT/reproduction_compare.png``: ``tribodem compare`` overlay of σ_p(t);
- ``OUT/reproduction/<case>_{charging,tau,charge_maps}.png``: copies of each run's figures.

Cost (``--estimate`` prints it without running): :func:`tribodem.deck.cost.estimate_seconds`
of each rendered case on one rank (× :data:`TWO_LAW_FACTOR` with ``--laws``).

``--laws collision,fresh_area``: each case is rendered with ``charge.law`` = the first law
and the second is added to the same run before it starts (``benchmarks/two_laws.py``:
a second ``fix tribocharge`` and a view ``RUN-<law2>`` that is analysed as its own run), so
both laws charge on one trajectory. One file set per law, each with a ``law`` column:
``reproduction[_TAG]_<law>.{csv,md}``, ``reproduction_compare[_TAG]_<law>.png`` and
``reproduction/<run>-<law1>_*.png`` / ``reproduction/<run>-<law2>_*.png``. Each ``.md``
ends with the findings of docs/results.md §4 judged on that law (:func:`judge`: one
function per finding returning (holds, numbers)).

``--beds N``: beds ``case.seed`` = 1..N of the cases of ``--bed-cases`` (I, IV and the
sphere), runs ``<case>[-TAG]-s<seed>``; the tables add their k_c and σ_∞ mean ± sd.

``--extrapolate SLOPE_RUN...``: the collision law's k_c at the real modulus. The slope
b of log10 k_c in log10 E (:func:`stiffness_slope`, one intercept per case) from analysed
1-s runs of cases I and IV at E × 1e-4, 1e-3, 1e-2, applied to every case's k_c at its
own scale (:func:`extrapolate`) with u = √((se_b · D)² + (se_k/k/ln 10)² + w²), D the
decades and w the 1-s vs 5-s window term (:func:`window_term`); written to
``reproduction[_TAG]_extrapolated.{csv,md,json}`` with, case by case, whether the paper's
value lies inside 1σ or 2σ.

    # the full reproduction (next session): 5 s, E × 1e-3 as the case files
    python benchmarks/study_reproduce.py --duration 5 --jobs 2
    # what fitted this session: two cases, shortened span, labelled as such
    python benchmarks/study_reproduce.py --cases pei2015-dmax-I,pei2015-sphere \\
        --duration 1 --stiffness 1e-4 --settle-velocity 1e-3 --tag short
    python benchmarks/study_reproduce.py --estimate --duration 5
    # both laws on one trajectory per case, 2 beds of I, IV and the sphere, extrapolated
    python benchmarks/study_reproduce.py --laws collision,fresh_area --beds 2 --tag e4 \
        --stiffness 1e-4 --extrapolate RUNS/slope/*
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
from study_common import (
    REPO,
    Point,
    _read_fit,
    collect,
    common_args,
    finite,
    machine_note,
    run_points,
    write_csv,
)

from tribodem.run_layout import load_run_json

CASES = (
    "pei2015-dmax-I",
    "pei2015-dmax-II",
    "pei2015-dmax-III",
    "pei2015-dmax-IV",
    "pei2015-sphere",
    "pei2015-dv-I",
    "pei2015-dv-II",
    "pei2015-dv-III",
    "pei2015-dv-IV",
)
PAPER_FILL = {
    "pei2015-dmax-I": 0.236,
    "pei2015-dmax-II": 0.202,
    "pei2015-dmax-III": 0.156,
    "pei2015-dmax-IV": 0.117,
    "pei2015-sphere": 0.284,
    "pei2015-dv-I": 0.156,
    "pei2015-dv-II": 0.156,
    "pei2015-dv-III": 0.156,
    "pei2015-dv-IV": 0.156,
}
"""Fill ratios of Pei et al. (2015) Tables 1-2 (300 particles)."""
COLUMNS = [
    "case",
    "law",
    "table",
    "label",
    "status",
    "failure",
    "settings",
    "duration",
    "d32",
    "paper_d32",
    "sphericity",
    "paper_sphericity",
    "fill_ratio",
    "paper_fill",
    "k_c",
    "k_c_err",
    "k_c_fixed",
    "k_c_fixed_err",
    "paper_k_c",
    "sigma_inf",
    "sigma_inf_err",
    "sigma_inf_analytic",
    "sigma_final",
    "tau_max",
    "t_tau_below_5pct",
    "rotation_wall_s",
    "wall_per_sim_s",
    "sim_wall_s",
    "estimate_s",
    "stiffness_scale",
    "extrapolated",
    "wall_ratio",
    "beds",
    "k_c_fixed_beds_mean",
    "k_c_fixed_beds_std",
    "sigma_inf_beds_mean",
    "sigma_inf_beds_std",
    "machine.cpu",
]


def overrides(
    duration: float,
    stiffness: float | None,
    settle_velocity: float | None,
    settle_max: float | None,
    dump_interval: float,
    timestep: str | None = None,
) -> list[str]:
    """The ``--set`` strings of one reproduction setting."""
    o = [f"run.duration={duration}", f"run.dump_interval={dump_interval}"]
    if timestep is not None:
        o.append(f"run.timestep={timestep}")
    if stiffness is not None:
        o.append(f"run.stiffness_scale={stiffness:g}")
    if settle_velocity is not None:
        o.append(f"run.settle_velocity={settle_velocity:g}")
    if settle_max is not None:
        o.append(f"run.settle_max_time={settle_max:g}")
    return o


def estimate(case: str, ov: list[str]) -> tuple[float, dict[str, Any]]:
    """Estimated one-rank wall time [s] and a few resolved numbers of a case."""
    from tribodem.case import load_case, resolve_case
    from tribodem.deck.cost import estimate_seconds

    res = resolve_case(load_case(REPO / "cases" / f"{case}.toml", overrides=ov))
    return estimate_seconds(res, 1), {
        "natoms": res.natoms,
        "timestep": res.timestep,
        "rotate_steps": res.rotate_steps,
        "fill_ratio": res.fill_ratio,
    }


def row(
    case: str, rec: dict[str, Any] | None, run_dir: Path, settings: str, est: float | None
) -> dict[str, Any]:
    """The reproduction-table row of one case (paper values always filled)."""
    from tribodem.analysis.paper import PAPER

    p = PAPER[case]
    r: dict[str, Any] = {
        "case": case,
        "table": p.table,
        "label": p.label,
        "paper_d32": p.d32,
        "paper_sphericity": p.sphericity,
        "paper_fill": PAPER_FILL[case],
        "paper_k_c": p.k_c,
        "settings": settings,
        "estimate_s": est,
        "status": "not yet run",
        "failure": "",
    }
    if rec is None:
        return r
    # the run's own timestep and stiffness (one invocation may collect runs of several)
    ov = dict(o.split("=", 1) for o in rec.get("overrides", []) if "=" in o)
    if "run.timestep" in ov or "run.stiffness_scale" in ov:
        r["settings"] = ", ".join(
            part
            for part in (
                f"{ov['run.duration']} s" if "run.duration" in ov else "",
                f"E×{float(ov['run.stiffness_scale']):g}" if "run.stiffness_scale" in ov else "",
                f"dt {ov['run.timestep']}" if "run.timestep" in ov else "",
                *(f"{k}={v}" for k, v in ov.items() if k.startswith("charge.")),
            )
            if part
        )
    r.update(
        {
            k: rec.get(k)
            for k in (
                "status",
                "failure",
                "duration",
                "k_c",
                "k_c_err",
                "k_c_fixed",
                "k_c_fixed_err",
                "sigma_inf",
                "sigma_inf_err",
                "sigma_inf_analytic",
                "sigma_final",
                "tau_max",
                "rotation_wall_s",
                "wall_per_sim_s",
                "sim_wall_s",
                "machine",
                "stiffness_scale",
                "extrapolated",
            )
        }
    )
    man = run_dir / "run.json"
    if man.is_file():
        m = load_run_json(run_dir)
        first = m["particle_types"]["1"]
        r.update(
            d32=first.get("d32"), sphericity=first.get("sphericity"), fill_ratio=m.get("fill_ratio")
        )
    fit = run_dir / "analysis" / "fit.json"
    if fit.is_file():
        r["t_tau_below_5pct"] = json.loads(fit.read_text()).get("t_tau_below_5pct")
    return r


def wall_to_bed(run_dir: Path, t: float = 0.33) -> float | None:
    """Mean primary-sphere charge of the outermost occupied ring over that of the inner
    occupied rings, at the dump frame nearest ``t`` [-] (> 1: charge sits at the wall)."""
    import pandas as pd

    f = run_dir / "analysis" / "radial_profile.csv"
    if not f.is_file():
        return None
    rp = pd.read_csv(f)
    tt = rp["time"].unique()
    near = tt[abs(tt - t).argmin()]
    fr = rp[(rp["time"] == near) & (rp["count"] > 0)].sort_values("ring")
    if len(fr) < 2:
        return None
    outer = fr.iloc[-1]
    inner = fr.iloc[:-1]
    q_in = inner["charge"].sum() / inner["count"].sum()
    return float(outer["charge"] / outer["count"] / q_in) if q_in > 0 else None


PAPER_DV_SPREAD = (0.50 - 0.43) / 0.475
"""(max − min)/mean of the paper's Table 5 k_c (0.50, 0.48, 0.43, 0.49 1/s): 14.7 %."""
DV_SPREAD_LIMIT = 0.20
"""Largest D_v-set spread judged "similar": the paper's 14.7 % plus the 4-5 % run-to-run
scatter (docs/results.md, "Run-to-run scatter")."""
Finding = tuple[bool | None, dict[str, Any]]
"""(holds: True/False, or None when not measured; the numbers it was judged on)."""


def _ok(recs: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    return {r["case"]: r for r in recs if r.get("status") == "ok"}


def _kc(recs: list[dict[str, Any]]) -> dict[str, float]:
    """k_c with σ_∞ fixed [1/s] of the finished cases (the number compared)."""
    return {c: r["k_c_fixed"] for c, r in _ok(recs).items() if finite(r.get("k_c_fixed"))}


def finding_wall(recs: list[dict[str, Any]]) -> Finding:
    """Charge starts at the wall: ``wall_ratio`` (outer ring / inner rings at 0.33 s,
    :func:`wall_to_bed`) > 1 for every case that has one."""
    ratios = {c: r["wall_ratio"] for c, r in _ok(recs).items() if finite(r.get("wall_ratio"))}
    if not ratios:
        return None, {}
    return all(v > 1 for v in ratios.values()), {"wall_ratio": ratios}


def finding_d32(recs: list[dict[str, Any]], tol: float = 0.0) -> Finding:
    """Smaller D_32 at equal D_max charges faster (Table 4, I-IV): k_c rises at every step
    to a smaller D_32 (a fall of at most ``tol`` relative counts as a tie, not a violation)."""
    from tribodem.analysis.paper import PAPER

    kc, ok = _kc(recs), _ok(recs)
    cases = [c for c in CASES[:4] if c in kc]
    if len(cases) < 2:
        return None, {}
    d32: dict[str, float] = {
        c: ok[c]["d32"] if finite(ok[c].get("d32")) else float(PAPER[c].d32) for c in cases
    }
    cases.sort(key=lambda c: -d32[c])
    steps = [kc[b] / kc[a] - 1 for a, b in itertools.pairwise(cases)]
    ref = cases[0]
    nums = {
        "order": cases,
        "d32": d32,
        "k_c": {c: kc[c] for c in cases},
        "ratio_to_first": {c: kc[c] / kc[ref] for c in cases},
        "paper_ratio_to_first": {c: PAPER[c].k_c / PAPER[ref].k_c for c in cases},
        "steps": steps,
    }
    return all(s > -tol for s in steps), nums


def finding_dv(recs: list[dict[str, Any]], limit: float = DV_SPREAD_LIMIT) -> Finding:
    """Equal D_v gives similar k_c (Table 5): (max − min)/mean of k_c ≤ ``limit``."""
    kc = _kc(recs)
    cases = [c for c in CASES[5:] if c in kc]
    if len(cases) < 2:
        return None, {}
    v = [kc[c] for c in cases]
    spread = (max(v) - min(v)) / (sum(v) / len(v))
    nums = {"k_c": {c: kc[c] for c in cases}, "spread": spread, "paper_spread": PAPER_DV_SPREAD}
    return spread <= limit, nums


def finding_sigma(recs: list[dict[str, Any]], n_se: float = 2.0) -> Finding:
    """The same σ_∞ for all shapes: every determined free-fit σ_∞ (not extrapolated) within
    ``n_se`` of its standard error of the inverse-variance weighted mean [C/m²]."""
    sig = {
        c: (r["sigma_inf"], r["sigma_inf_err"])
        for c, r in _ok(recs).items()
        if finite(r.get("sigma_inf"))
        and finite(r.get("sigma_inf_err"))
        and r["sigma_inf_err"] > 0
        and not r.get("extrapolated")
    }
    analytic = next(
        (r["sigma_inf_analytic"] for r in recs if finite(r.get("sigma_inf_analytic"))), None
    )
    if len(sig) < 2:
        return None, {"determined": sig, "sigma_inf_analytic": analytic}
    w = {c: 1 / e**2 for c, (_, e) in sig.items()}
    mean = sum(w[c] * v for c, (v, _) in sig.items()) / sum(w.values())
    dev = {c: (v - mean) / e for c, (v, e) in sig.items()}
    nums = {"sigma_inf": sig, "mean": mean, "deviation_se": dev, "sigma_inf_analytic": analytic}
    return all(abs(d) <= n_se for d in dev.values()), nums


def finding_tau(recs: list[dict[str, Any]], within: float = 1.0) -> Finding:
    """τ < 5 % within 1 s: the first time after the peak with τ < 5 % is ≤ ``within`` [s]
    for every multi-sphere case (not reached counts as not within)."""
    tau = {c: r.get("t_tau_below_5pct") for c, r in _ok(recs).items() if c != "pei2015-sphere"}
    if not tau:
        return None, {}
    nums = {"t_tau_below_5pct": {c: v if finite(v) else None for c, v in tau.items()}}
    return all(finite(v) and float(v) <= within for v in tau.values()), nums  # type: ignore[arg-type]


def finding_sphere(recs: list[dict[str, Any]]) -> Finding:
    """The single sphere charges faster than particle I (paper 1.28 vs 0.29 1/s)."""
    kc = _kc(recs)
    if "pei2015-sphere" not in kc or "pei2015-dmax-I" not in kc:
        return None, {}
    s, i = kc["pei2015-sphere"], kc["pei2015-dmax-I"]
    return s > i, {"sphere": s, "I": i, "ratio": s / i, "paper_ratio": 1.28 / 0.29}


FINDINGS = (
    ("charge starts at the wall", finding_wall),
    ("smaller D_32 at equal D_max charges faster", finding_d32),
    ("equal D_v gives similar k_c", finding_dv),
    ("the same σ_∞ for all shapes", finding_sigma),
    ("τ < 5 % within 1 s", finding_tau),
    ("the single sphere faster than particle I", finding_sphere),
)


def _short(c: str) -> str:
    return "sphere" if c == "pei2015-sphere" else c.removeprefix("pei2015-")


def _describe(name: str, nums: dict[str, Any]) -> str:
    """The numbers of one finding as one line."""
    if not nums:
        return "not measured"
    if name.startswith("charge starts"):
        return "outer ring / inner rings at 0.33 s: " + ", ".join(
            f"{_short(c)} {v:.2f}" for c, v in nums["wall_ratio"].items()
        )
    if name.startswith("smaller D_32"):
        return (
            "k_c (σ_∞ fixed, 1/s) "
            + ", ".join(
                f"{_short(c)} (D_32 {nums['d32'][c] * 1e4:.2f}e-4 m) {nums['k_c'][c]:.3f}"
                for c in nums["order"]
            )
            + "; ratios to the first "
            + " / ".join(f"{nums['ratio_to_first'][c]:.2f}" for c in nums["order"][1:])
            + " (paper "
            + " / ".join(f"{nums['paper_ratio_to_first'][c]:.2f}" for c in nums["order"][1:])
            + ")"
        )
    if name.startswith("equal D_v"):
        return (
            "k_c "
            + ", ".join(f"{_short(c)} {v:.3f}" for c, v in nums["k_c"].items())
            + f"; spread (max − min)/mean {nums['spread']:.1%} (paper {nums['paper_spread']:.1%}"
            f", limit {DV_SPREAD_LIMIT:.0%})"
        )
    if name.startswith("the same σ_∞"):
        an: Any = nums.get("sigma_inf_analytic")
        tail = f" (analytic {an * 1e6:.2f})" if finite(an) else ""
        if "mean" not in nums:
            return (
                "free-fit σ_∞ determined (not extrapolated) for "
                f"{len(nums['determined'])} case(s): not judged{tail}"
            )
        return (
            "free-fit σ_∞ (µC/m²) "
            + ", ".join(
                f"{_short(c)} {v * 1e6:.2f} ± {e * 1e6:.2f}"
                for c, (v, e) in nums["sigma_inf"].items()
            )
            + f"; weighted mean {nums['mean'] * 1e6:.2f}{tail}; largest deviation "
            f"{max(abs(d) for d in nums['deviation_se'].values()):.1f} se"
        )
    if name.startswith("τ"):
        return "first time after the peak with τ < 5 %: " + ", ".join(
            f"{_short(c)} {v:.2f} s" if v is not None else f"{_short(c)} not reached"
            for c, v in nums["t_tau_below_5pct"].items()
        )
    return (
        f"k_c {nums['sphere']:.3f} vs {nums['I']:.3f} 1/s, ratio {nums['ratio']:.2f} "
        f"(paper {nums['paper_ratio']:.2f})"
    )


def judge(recs: list[dict[str, Any]]) -> list[tuple[str, bool | None, dict[str, Any]]]:
    """Every finding of docs/results.md §4 on the per-case records of one law."""
    return [(name, *fn(recs)) for name, fn in FINDINGS]


def findings(recs: list[dict[str, Any]]) -> list[str]:
    """The findings as Markdown list lines: verdict, then the numbers."""
    word = {True: "holds", False: "does not hold", None: "not judged"}
    return [f"{name}: **{word[h]}**; {_describe(name, n)}" for name, h, n in judge(recs)]


# -- the collision law at the real modulus (issue 15 item 1) ---------------------------------


def slope_record(run_dir: Path) -> dict[str, Any]:
    """Case, stiffness scale, span [s] and k_c (σ_∞ fixed) ± se [1/s] of a finished run
    (``run.json`` and ``analysis/fit.json``)."""
    man_path, fit_path = run_dir / "run.json", run_dir / "analysis" / "fit.json"
    if not man_path.is_file() or not fit_path.is_file():
        raise ValueError(f"{run_dir}: no run.json or analysis/fit.json; analyse the run first")
    man = load_run_json(run_dir)
    fixed = json.loads(fit_path.read_text()).get("fixed_sigma_inf") or {}
    rec = {
        "run": str(run_dir),
        "case": man.get("case_name"),
        "stiffness_scale": man.get("stiffness_scale"),
        "duration": man.get("duration"),
        "law": man.get("charge", {}).get("law", "collision"),
        "k_c_fixed": fixed.get("k_c"),
        "k_c_fixed_err": fixed.get("k_c_stderr"),
    }
    if not finite(rec["k_c_fixed"]) or not finite(rec["stiffness_scale"]):
        raise ValueError(f"{run_dir}: no k_c (fixed_sigma_inf) or stiffness_scale")
    return rec


def stiffness_slope(points: list[dict[str, Any]]) -> dict[str, Any]:
    """Per-decade slope b of log10 k_c = a_case + b log10(E scale), one intercept per case,
    by least squares; its standard error from the residuals, s² (XᵀX)⁻¹, s² = SSR/(n − p)."""
    cases = sorted({p["case"] for p in points})
    n, k = len(points), len(cases) + 1
    if n <= k:
        raise ValueError(
            f"slope fit: {n} runs for {len(cases)} case(s); need more than {k} "
            "(≥ 2 stiffness scales per case and a residual)"
        )
    if len({p["stiffness_scale"] for p in points}) < 2:
        raise ValueError("slope fit: all runs at one stiffness scale; need at least 2")
    x = np.zeros((n, k))
    y = np.empty(n)
    for i, p in enumerate(points):
        x[i, cases.index(p["case"])] = 1.0
        x[i, -1] = math.log10(p["stiffness_scale"])
        y[i] = math.log10(p["k_c_fixed"])
    beta, *_ = np.linalg.lstsq(x, y, rcond=None)
    res = y - x @ beta
    s2 = float(res @ res) / (n - k)
    cov = s2 * np.linalg.inv(x.T @ x)
    return {
        "slope": float(beta[-1]),
        "slope_err": math.sqrt(float(cov[-1, -1])),
        "intercepts": {c: float(beta[i]) for i, c in enumerate(cases)},
        "n_runs": n,
        "dof": n - k,
        "cases": cases,
    }


def window_term(points: list[dict[str, Any]], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The 1-s vs 5-s fit-window difference in log10 k_c: for every case with a slope run at
    the stiffness scale of its reproduction row, d = log10(k_c(slope run) / k_c(row));
    the term is the root mean square of d (None when no case has both)."""
    by_case = {r["case"]: r for r in rows if r.get("status") == "ok" and finite(r.get("k_c_fixed"))}
    d = {}
    for p in points:
        r = by_case.get(p["case"])
        if r is None or not finite(r.get("stiffness_scale")):
            continue
        if math.isclose(p["stiffness_scale"], r["stiffness_scale"], rel_tol=1e-9):
            d[p["case"]] = math.log10(p["k_c_fixed"] / r["k_c_fixed"])
    term = math.sqrt(sum(v * v for v in d.values()) / len(d)) if d else None
    return {"log10_difference": d, "term": term}


def extrapolate(
    rows: list[dict[str, Any]],
    slope: float,
    slope_err: float,
    window: float | None,
    target: float = 1.0,
) -> list[dict[str, Any]]:
    """Every finished row's k_c (σ_∞ fixed) carried from its stiffness scale E to ``target``:

    k = k_c · 10^(b · D), D = log10(target / E) decades; the log10 uncertainty is the
    quadrature sum of b's error × D, the row's own relative error / ln 10 and the window
    term; the 1σ (2σ) interval is k · 10^(±u) (k · 10^(±2u))."""
    out = []
    for r in rows:
        kc: Any = r.get("k_c_fixed")
        err: Any = r.get("k_c_fixed_err")
        e: Any = r.get("stiffness_scale")
        if r.get("status") != "ok" or not finite(kc) or not finite(e) or kc <= 0:
            continue
        dec = math.log10(target / e)
        u_slope = slope_err * abs(dec)
        u_own = (err / kc) / math.log(10) if finite(err) else 0.0
        u_win = window or 0.0
        u = math.sqrt(u_slope**2 + u_own**2 + u_win**2)
        k = kc * 10 ** (slope * dec)
        paper: Any = r.get("paper_k_c")
        inside = None
        if finite(paper):
            z = abs(math.log10(paper / k)) / u if u > 0 else math.inf
            inside = "1σ" if z <= 1 else "2σ" if z <= 2 else "no"
        out.append(
            {
                "case": r["case"],
                "label": r.get("label"),
                "table": r.get("table"),
                "stiffness_scale": e,
                "decades": dec,
                "k_c": kc,
                "k_c_err": err,
                "k_c_real": k,
                "u_log10": u,
                "u_slope": u_slope,
                "u_own": u_own,
                "u_window": u_win,
                "lo_1s": k * 10**-u,
                "hi_1s": k * 10**u,
                "lo_2s": k * 10 ** (-2 * u),
                "hi_2s": k * 10 ** (2 * u),
                "paper_k_c": paper,
                "paper_inside": inside,
            }
        )
    return out


EXTRAPOLATION_COLUMNS = [
    "case",
    "label",
    "table",
    "stiffness_scale",
    "decades",
    "k_c",
    "k_c_err",
    "k_c_real",
    "u_log10",
    "u_slope",
    "u_own",
    "u_window",
    "lo_1s",
    "hi_1s",
    "lo_2s",
    "hi_2s",
    "paper_k_c",
    "paper_inside",
]


def extrapolation_markdown(
    ext: list[dict[str, Any]], fit: dict[str, Any], win: dict[str, Any]
) -> str:
    """The extrapolated k_c table with the slope and the window term it used."""
    wt = win["term"]
    out = [
        "### The collision law's k_c at the real modulus (extrapolated)",
        "",
        f"Per-decade slope of log10 k_c (σ_∞ fixed) in log10 E: b = {fit['slope']:.3f} ± "
        f"{fit['slope_err']:.3f} ({fit['n_runs']} runs of {', '.join(map(_short, fit['cases']))}"
        f", {fit['dof']} dof). Window term (1-s vs 5-s fit, rms log10 difference): "
        + (
            f"{wt:.3f} ("
            + ", ".join(f"{_short(c)} {v:+.3f}" for c, v in win["log10_difference"].items())
            + ")"
            if wt is not None
            else "not measured (no case with both)"
        )
        + ". Uncertainty u (log10) = √((se_b · D)² + (se_k/k/ln 10)² + window²).",
        "",
        "| particle | table | E scale | decades D | k_c there (1/s) | k_c real (1/s) | u (log10):"
        " slope / own / window | 1σ interval | 2σ interval | paper | paper inside |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    word = {"1σ": "yes (1σ)", "2σ": "yes (2σ only)", "no": "**no**", None: "—"}
    for e in ext:
        out.append(
            f"| {e['label']} | {e['table']} | {e['stiffness_scale']:g} | {e['decades']:.1f} | "
            f"{e['k_c']:.3f} ± {_fmt(e['k_c_err'], fmt='.4f')} | {e['k_c_real']:.3f} | "
            f"{e['u_log10']:.3f}: {e['u_slope']:.3f} / {e['u_own']:.4f} / {e['u_window']:.3f} | "
            f"{e['lo_1s']:.3f}-{e['hi_1s']:.3f} | {e['lo_2s']:.3f}-{e['hi_2s']:.3f} | "
            f"{_fmt(e['paper_k_c'], fmt='.2f')} | {word[e['paper_inside']]} |"
        )
    return "\n".join(out) + "\n"


def _fmt(x: Any, scale: float = 1.0, fmt: str = ".3f") -> str:
    return format(x * scale, fmt) if finite(x) else "—"


def _beds(r: dict[str, Any]) -> str:
    """The bed-scatter cell of a row: n beds, k_c and σ_∞ mean ± sample sd."""
    if (r.get("beds") or 0) < 2:
        return "—"
    return (
        f"{r['beds']}: {_fmt(r.get('k_c_fixed_beds_mean'))} ± "
        f"{_fmt(r.get('k_c_fixed_beds_std'), fmt='.4f')}; "
        f"{_fmt(r.get('sigma_inf_beds_mean'), 1e6, '.2f')} ± "
        f"{_fmt(r.get('sigma_inf_beds_std'), 1e6, '.2f')}"
    )


def markdown(rows: list[dict[str, Any]], title: str) -> str:
    """Tables 4 and 5 layout; our value / paper value per column."""
    out = [f"### {title}", ""]
    scatter = any((r.get("beds") or 0) >= 2 for r in rows)
    for table, name in (
        (4, "Table 4 (same D_max = 0.4 mm, and the sphere)"),
        (5, "Table 5 (same D_v = 3.27e-4 m)"),
    ):
        out += [
            f"**{name}**",
            "",
            "| particle | D_32 (1e-4 m) ours / paper | sphericity ours / paper | fill ratio "
            "ours / paper | k_c (1/s) free fit ± se | k_c (1/s) σ_∞ fixed ± se | paper "
            "k_c | σ_∞ (µC/m²) fit ± se | σ_∞ analytic | "
            + ("beds: k_c σ_∞ fixed mean ± sd; σ_∞ fit mean ± sd | " if scatter else "")
            + "status |",
            "|---|---|---|---|---|---|---|---|---|---|" + ("---|" if scatter else ""),
        ]
        for r in rows:
            if r["table"] != table:
                continue
            status = r["status"]
            if status == "ok":
                status = f"ok, {r.get('duration')} s ({r['settings']})"
            elif status != "not yet run":
                status = f"failed: {r.get('failure')}"
            free = finite(r.get("k_c_err"))  # the free fit is undetermined on short spans
            kc_free = (
                f"{_fmt(r.get('k_c'))} ± {_fmt(r.get('k_c_err'))}"
                if free
                else "not determined"
                if r["status"] == "ok"
                else "—"
            )
            s_free = (
                f"{_fmt(r.get('sigma_inf'), 1e6)} ± {_fmt(r.get('sigma_inf_err'), 1e6)}"
                if free
                else "not determined"
                if r["status"] == "ok"
                else "—"
            )
            out.append(
                f"| {r['label']} | {_fmt(r.get('d32'), 1e4)} / {_fmt(r['paper_d32'], 1e4, '.2f')}"
                f" | {_fmt(r.get('sphericity'))} / {_fmt(r['paper_sphericity'])}"
                f" | {_fmt(r.get('fill_ratio'))} / {_fmt(r['paper_fill'])}"
                f" | {kc_free}"
                f" | {_fmt(r.get('k_c_fixed'))} ± {_fmt(r.get('k_c_fixed_err'), fmt='.4f')}"
                f" | {r['paper_k_c']:.2f}"
                f" | {s_free}"
                f" | {_fmt(r.get('sigma_inf_analytic'), 1e6, '.2f')} | "
                + (f"{_beds(r)} | " if scatter else "")
                + f"{status} |"
            )
        out.append("")
    return "\n".join(out)


TWO_LAW_FACTOR = 1.15
"""Cost of a run with a second ``fix tribocharge`` over one without (benchmarks/two_laws.py:
the second fix's share of the step, ~10-15 %; the upper end is used)."""
BED_CASES = ("pei2015-dmax-I", "pei2015-dmax-IV", "pei2015-sphere")
"""Cases that get ``--beds`` beds (issue 15 item 2: the scatter of I, IV and the sphere)."""


def _add_second_law(run_dir: Path, law: str) -> None:
    """After rendering: add ``fix tribo_b`` with ``law`` (two_laws.prepare), replacing a
    stale view of an earlier rendering of this run."""
    import two_laws

    view = run_dir.with_name(f"{run_dir.name}-{law}")
    man = view / "run.json"
    if man.is_file():
        rec = load_run_json(view).get("two_laws") or {}
        if rec.get("trajectory") == str(Path("..") / run_dir.name):
            shutil.rmtree(view)
    two_laws.prepare(run_dir, law)


def bed_scatter(recs: list[dict[str, Any]]) -> dict[str, Any]:
    """Beds, mean and sample standard deviation of k_c (σ_∞ fixed) and of the free-fit σ_∞
    over the finished beds of one case (None where fewer than 2)."""
    ok = [r for r in recs if r and r.get("status") == "ok"]
    out: dict[str, Any] = {"beds": len(ok)}
    for key, name in (("k_c_fixed", "k_c_fixed_beds"), ("sigma_inf", "sigma_inf_beds")):
        v = [r[key] for r in ok if finite(r.get(key))]
        out[f"{name}_mean"] = float(np.mean(v)) if len(v) >= 2 else None
        out[f"{name}_std"] = float(np.std(v, ddof=1)) if len(v) >= 2 else None
    return out


def _law_of(run_dir: Path) -> str:
    man = run_dir / "run.json"
    if man.is_file():
        return str(load_run_json(run_dir).get("charge", {}).get("law", "collision"))
    return "collision"


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--cases", default=",".join(CASES), help="comma-separated case names")
    p.add_argument("--duration", type=float, default=5.0, help="rotation span [s] (5)")
    p.add_argument(
        "--stiffness",
        type=float,
        default=None,
        help="run.stiffness_scale (default: the case file's, 1e-3)",
    )
    p.add_argument(
        "--settle-velocity",
        type=float,
        default=None,
        help="run.settle_velocity [m/s] (default: the case file's, 1e-6)",
    )
    p.add_argument("--settle-max", type=float, default=None, help="run.settle_max_time [s]")
    p.add_argument(
        "--timestep",
        default=None,
        help="run.timestep, e.g. '0.3 rayleigh' (default: the case file's, 0.15 rayleigh)",
    )
    p.add_argument("--dump-interval", type=float, default=0.05)
    p.add_argument("--tag", default="", help="suffix of the run names (e.g. short)")
    p.add_argument("--estimate", action="store_true", help="print estimated run times only")
    p.add_argument(
        "--timeout",
        type=float,
        default=6 * 3600,
        help="wall seconds after which a run is stopped and recorded as failed",
    )
    p.add_argument(
        "--laws",
        default="",
        help="two charge laws, e.g. collision,fresh_area: each case runs with the first and "
        "the second is added to the same run (benchmarks/two_laws.py); one table per law",
    )
    p.add_argument(
        "--beds",
        type=int,
        default=1,
        help=f"beds (case.seed 1..N) of the cases of --bed-cases (default {len(BED_CASES)} "
        "cases: I, IV and the sphere); their scatter goes into the tables",
    )
    p.add_argument("--bed-cases", default=",".join(BED_CASES), help="cases that get --beds")
    p.add_argument(
        "--extrapolate",
        nargs="+",
        type=Path,
        default=None,
        metavar="SLOPE_RUN",
        help="analysed runs of cases I and IV over 1 s at several stiffness scales: the "
        "collision law's k_c of every case carried to the real modulus from their slope",
    )
    a = p.parse_args(argv)
    cases = [c for c in a.cases.split(",") if c]
    laws = [x for x in a.laws.split(",") if x]
    if laws:
        from two_laws import LAWS

        if len(laws) != 2 or laws[0] == laws[1] or any(x not in LAWS for x in laws):
            p.error(f"--laws {a.laws}: give two different laws of {', '.join(LAWS)}")
    ov = overrides(
        a.duration, a.stiffness, a.settle_velocity, a.settle_max, a.dump_interval, a.timestep
    )
    ov = [*ov, *([f"charge.law={laws[0]}"] if laws else []), *a.extra]
    settings = (
        f"{a.duration:g} s, E×{a.stiffness if a.stiffness is not None else 1e-3:g}, "
        f"dt {a.timestep or '0.15 rayleigh'}, "
        f"settle to {a.settle_velocity if a.settle_velocity is not None else 1e-6:g} m/s"
    )
    bed_cases = {c for c in a.bed_cases.split(",") if c}

    def seeds(c: str) -> list[int]:
        return list(range(1, a.beds + 1)) if c in bed_cases and a.beds > 1 else [1]

    if a.estimate or a.dry_run:
        total = 0.0
        factor = TWO_LAW_FACTOR if laws else 1.0
        for c in cases:
            est, info = estimate(c, ov)
            n = len(seeds(c))
            total += est * factor * n
            two = f", {est * factor / 60:6.1f} min with both laws" if laws else ""
            print(
                f"{c:<18} {info['natoms']:>5} spheres, dt {info['timestep']:.3g} s, "
                f"{info['rotate_steps']:>8} rotation steps, fill {info['fill_ratio']:.3f}: "
                f"estimated {est / 60:6.1f} min on one rank{two}"
                + (f", × {n} beds" if n > 1 else "")
            )
        lw = f", laws {' + '.join(laws)} on one trajectory (× {factor:g})" if laws else ""
        print(f"total {total / 3600:.2f} core-hours ({settings}{lw})")
        return 0

    def name(c: str, seed: int = 1) -> str:
        base = f"{c}-{a.tag}" if a.tag else c
        return base if seed == 1 else f"{base}-s{seed}"

    pts = []
    for c in cases:
        for s in seeds(c):
            pts.append(
                Point(
                    name(c, s),
                    REPO / "cases" / f"{c}.toml",
                    [*ov, *([f"case.seed={s}"] if s != 1 else [])],
                    {"case": c, "seed": s},
                    timeout=a.timeout,
                    after_render=(
                        functools.partial(_add_second_law, law=laws[1]) if laws else None
                    ),
                )
            )
    sweep = a.runs / "reproduce"
    if a.plot_only:
        pts = [q for q in pts if (sweep / q.name / "study.json").is_file()]
        done = collect(pts, sweep)
    else:
        done = run_points(pts, sweep, a.engine, a.jobs, a.force)
    recs = {r["point"]: r for r in done}
    a.out.mkdir(parents=True, exist_ok=True)
    figdir = a.out / "reproduction"
    figdir.mkdir(exist_ok=True)
    suffix = f"_{a.tag}" if a.tag else ""
    # per law: point name -> (run or view directory, record)
    law_keys = laws or [None]
    by_law: dict[str | None, dict[str, tuple[Path, dict[str, Any] | None]]] = {
        k: {} for k in law_keys
    }
    for c in CASES:
        for s in seeds(c) if c in cases else [1]:
            rd = sweep / name(c, s)
            rec = recs.get(name(c, s))
            if rec is None and (rd / "study.json").is_file():
                rec = json.loads((rd / "study.json").read_text())
            by_law[law_keys[0]][name(c, s)] = (rd, rec)
            if laws:
                by_law[laws[1]][name(c, s)] = _second_law(rd, rec, laws[1])
    rows_by_law: dict[str | None, list[dict[str, Any]]] = {}
    for law in law_keys:
        tail = f"_{law}" if law else ""
        finished = []
        for q in pts:
            rd, rec = by_law[law][q.name]
            if rec and rec.get("status") == "ok":
                if law is None or law == law_keys[0]:
                    subprocess.run(
                        [sys.executable, "-m", "tribodem", "analyse", str(rd), "--quiet"],
                        check=False,
                    )
                for fig in ("charging", "tau", "charge_maps"):
                    src = rd / "analysis" / f"{fig}.png"
                    fname = f"{rd.name}-{law}" if law and law == law_keys[0] else rd.name
                    if src.is_file():
                        shutil.copy2(src, figdir / f"{fname}_{fig}.png")
                finished.append(str(rd))
        if finished:
            res = subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "tribodem",
                    "compare",
                    *finished,
                    "-o",
                    str(a.out / f"reproduction_compare{suffix}{tail}.png"),
                    "--force",
                ],
                capture_output=True,
                text=True,
            )
            (a.out / f"reproduction_compare{suffix}{tail}.txt").write_text(res.stdout + res.stderr)
            print(res.stdout)
        rows = []
        for c in CASES:
            rd, rec = by_law[law][name(c)]
            cost: float | None = None
            if c in cases:
                try:
                    cost = estimate(c, ov)[0] * (TWO_LAW_FACTOR if laws else 1.0)
                except Exception:
                    cost = None
            r = row(c, rec, rd, settings, cost)
            r["law"] = law or (_law_of(rd) if rec else None)
            r["wall_ratio"] = wall_to_bed(rd) if r["status"] == "ok" else None
            beds = [by_law[law][name(c, s)][1] for s in seeds(c)] if c in cases else [rec]
            beds_ok = [b for b in beds if b is not None]
            r.update(bed_scatter(beds_ok))
            rows.append(r)
        rows_by_law[law] = rows
        write_csv(rows, a.out / f"reproduction{suffix}{tail}.csv", COLUMNS)
        title = (
            f"Reproduction{', law ' + law if law else ''} ({settings}"
            f"{', ' + a.tag if a.tag else ''}); {machine_note()['cpu']}"
        )
        text = markdown(rows, title) + "\n" + "\n".join(f"- {x}" for x in findings(rows)) + "\n"
        (a.out / f"reproduction{suffix}{tail}.md").write_text(text)
        print(text)
    if a.extrapolate:
        coll = rows_by_law.get("collision") or rows_by_law.get(None) or []
        if laws and "collision" not in laws:
            p.error("--extrapolate: the collision law is not among --laws")
        try:
            slope_pts = [slope_record(rd) for rd in a.extrapolate]
            fit = stiffness_slope(slope_pts)
        except ValueError as exc:
            print(f"study_reproduce: error: --extrapolate: {exc}", file=sys.stderr)
            return 2
        win = window_term(slope_pts, coll)
        ext = extrapolate(coll, fit["slope"], fit["slope_err"], win["term"])
        write_csv(ext, a.out / f"reproduction{suffix}_extrapolated.csv", EXTRAPOLATION_COLUMNS)
        (a.out / f"reproduction{suffix}_extrapolated.json").write_text(
            json.dumps({"slope_fit": fit, "window": win, "slope_runs": slope_pts}, indent=2) + "\n"
        )
        text = extrapolation_markdown(ext, fit, win)
        (a.out / f"reproduction{suffix}_extrapolated.md").write_text(text)
        print(text)
    return 0


def _second_law(
    rd: Path, rec: dict[str, Any] | None, law: str
) -> tuple[Path, dict[str, Any] | None]:
    """The view of ``rd`` for the second law and its record: refreshed (two_laws.views),
    analysed with figures and fitted (``VIEW/study.json``) when ``rd`` finished."""
    import two_laws

    view = rd.with_name(f"{rd.name}-{law}")
    if rec is None or rec.get("status") != "ok" or not (view / "run.json").is_file():
        old = view / "study.json"
        return view, json.loads(old.read_text()) if old.is_file() else None
    two_laws.views(rd)
    log = rd.with_name(f"{view.name}.log")
    with open(log, "w") as fh:
        subprocess.run(
            [sys.executable, "-m", "tribodem", "analyse", str(view), "--quiet"],
            stdout=fh,
            stderr=subprocess.STDOUT,
            check=False,
        )
    vrec = {k: v for k, v in rec.items() if k not in ("status", "failure", "finished")}
    ov = [o for o in vrec.get("overrides", []) if not o.startswith("charge.law=")]
    vrec.update(point=view.name, law=law, trajectory=rd.name, overrides=[*ov, f"charge.law={law}"])
    return view, _read_fit(vrec, view / "study.json", view, log)


if __name__ == "__main__":
    sys.exit(main())
