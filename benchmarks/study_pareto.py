"""Speed against accuracy in one picture (issue 15 item 6): every measured setting as a point.

No run: it reads the committed records of docs/results/ (docs/results.md §2):

- ``stiffness.csv`` (§2c), ``renewal_stiffness.csv`` (§2e), ``spheres.csv`` (§2d) and
  ``timestep.csv`` (§2b, drum scene; the energy scene enters the judgement only): the
  quick scene on the static drum (``surface``), collision law, one bed per point;
- ``convergence_stiffness.json`` and ``convergence_spheres.json`` (§2g, both laws, the
  turning drum, ≥ 3 beds) with the run records of ``convergence/runs/*/*/run.json`` for
  the steps and the ranks of each run.

One point per (scene, law, setting), where the law is ``collision``, ``collision + rolling
renewal`` or ``fresh_area`` and the setting one value of N, the stiffness scale (per area
correction) or the timestep fraction of one chart (one drum motion):

- x = cost in core-seconds per simulated second of rotation. The session 1-2 charts hold
  the rotation block's own wall time (LIGGGHTS' ``Loop time``, settling excluded), one
  rank: x = ``rotation_wall_s`` / duration. The convergence runs hold the whole run's
  wall time (insertion, settling, rotation); the settling share is taken out by steps,
  x = wall × P / duration × F n_rot / (n_settle + F n_rot), with n_settle =
  ``charge_start_step``, n_rot = ``end_step`` − n_settle and F =
  ``tribodem.deck.cost.ROTATING_MESH_FACTOR`` for a turning mesh (1 for a static one):
  a rotation step costs F settling steps (:func:`rotation_cost`).
- y = |k_c / k_c,ref − 1|, k_c,ref the reference of the point's chart as ``tribodem
  advise`` judges it (largest N, stiffest scale, smallest timestep fraction; the
  convergence charts compare paired-by-bed ratios over their common span, as the advise
  table does). The reference itself has y = 0 by definition and is drawn on the floor of
  the axis; it is not itself shown converged (docs/results.md §2g).
- error bar = the bed scatter, propagated: (k_c / k_c,ref) √(s² + s_ref²), s the relative
  bed standard deviation of k_c (one-bed charts: the run-to-run scatter of ``noise.json``,
  §"Run-to-run scatter"; a one-bed value of a convergence chart: the bed scatter of the
  series' cheap end); the paired-ratio error is in the CSV too.
- failed: outside the chart's tolerance or past a failure point, by advise's own functions
  (:func:`tribodem.advise.cheapest_spheres`, :func:`~tribodem.advise.softest_stiffness`,
  :func:`~tribodem.advise.largest_timestep`, :func:`~tribodem.advise.judge_chart`, the
  tolerance :func:`~tribodem.advise.effective_tolerance` of
  :data:`~tribodem.advise.KC_TOLERANCE`), marked ✗.
- the Pareto front per scene and law (:func:`pareto_front`): the cheapest point for each
  accuracy, over the points that ran soundly (a run lost atoms or the energy scene failed
  at that timestep: not on the front); the references are not on it (no measured error).
- ★: what ``tribodem advise`` picks for the paper's nine cases (``cases/pei2015-*.toml``,
  both laws), through its API (:func:`tribodem.advise.advise` on
  :func:`~tribodem.advise.settings_from_case`).

Not points: the k_s chart (§2a: k_s is physics, not a numerical shortcut), the noise runs
(their scatter is the error bar) and the paper cases of §1 (no converged value beside them).

Writes ``OUT/pareto.{png,csv,json}``.

    python benchmarks/study_pareto.py                 # ~1 min here (resolves 9 cases × 2 laws)
    python benchmarks/study_pareto.py --no-advise     # the points only, a few seconds
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import statistics
import sys
import textwrap
import time
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from study_common import (
    DEFAULT_OUT,
    REPO,
    figure,
    finite,
    machine_note,
    mark_off,
    save_figure,
)
from study_common import write_csv as _write_csv

from tribodem.advise import (
    KC_TOLERANCE,
    cheapest_spheres,
    effective_tolerance,
    judge_chart,
    largest_timestep,
    softest_stiffness,
)
from tribodem.deck.cost import ROTATING_MESH_FACTOR

LOAD_NOTES = {
    "study": "session 1-2 charts (static drum): load 1-5, wall times up to 2-2.5x the "
    "quiet-machine model (docs/results.md, Machine)",
    "convergence": "convergence runs (turning drum): five helpers beside them, wall times "
    "1.2-2.5x an idle machine's (docs/results.md §2g)",
}
"""How loaded the machine was when each record was measured (x is an upper bound)."""
PANELS = [
    ("quick", "collision"),
    ("quick", "collision + rolling renewal"),
    ("quick", "fresh_area"),
    ("pei2015-sphere", "collision"),
    ("pei2015-sphere", "fresh_area"),
]
"""The (scene, law) panels of the figure, in order."""
COLUMNS = [
    "scene",
    "law",
    "series",
    "chart",
    "key",
    "value",
    "motion",
    "correction",
    "source",
    "beds",
    "cost",
    "cost_total",
    "settle_share",
    "nprocs",
    "k_c",
    "k_c_ref",
    "reference_value",
    "error",
    "error_err",
    "error_err_paired",
    "tolerance",
    "judgement",
    "reason",
    "on_front",
    "advise",
]


@dataclass
class Setting:
    """One measured setting: a point of the picture (SI units; cost in core-s per s).

    ``judgement``: ``reference`` (the chart's reference, y = 0 by definition), ``ok``
    (within the tolerance), ``off`` (outside it) or ``failed`` (the run or its energy
    scene failed; ``reason``).
    """

    scene: str
    law: str
    series: str
    chart: str
    key: str
    value: float
    motion: str
    source: str
    correction: str | None = None
    beds: int = 1
    cost: float | None = None
    """Core-seconds per simulated second of rotation (settling excluded)."""
    cost_total: float | None = None
    """Core-seconds per simulated second of rotation, settling included (where known)."""
    settle_share: float | None = None
    nprocs: int = 1
    k_c: float | None = None
    k_c_ref: float | None = None
    reference_value: float | None = None
    error: float | None = None
    """|k_c / k_c,ref − 1| [-]."""
    error_err: float | None = None
    """Bed scatter of ``error`` [-]."""
    error_err_paired: float | None = None
    """Paired-ratio standard error of ``error`` (convergence charts) [-]."""
    tolerance: float | None = None
    judgement: str = "ok"
    reason: str = ""
    on_front: bool = False
    advise: list[str] = field(default_factory=list)

    def row(self) -> dict[str, Any]:
        """CSV/JSON record."""
        d = asdict(self)
        d["advise"] = " ".join(self.advise)
        return d


def pareto_front(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the Pareto front of (cost, error) points, cheapest first.

    A point is on the front when every point at most as dear is more wrong: no other
    point has cost ≤ and error ≤ with one of them strictly smaller (of identical points
    the first). Points with a non-finite coordinate are left out.
    """
    order = sorted(
        (i for i, (x, y) in enumerate(points) if finite(x) and finite(y)),
        key=lambda i: (points[i][0], points[i][1]),
    )
    front: list[int] = []
    best = math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def relative_error(k: float, k_ref: float) -> float:
    """|k / k_ref − 1| [-]."""
    return abs(k / k_ref - 1.0)


def error_bar(k: float, k_ref: float, rel: float | None, rel_ref: float | None) -> float | None:
    """Scatter of |k / k_ref − 1| from the relative scatters of k and k_ref:
    (k / k_ref) √(rel² + rel_ref²) [-] (None when both are unknown)."""
    if rel is None and rel_ref is None:
        return None
    return abs(k / k_ref) * math.hypot(rel or 0.0, rel_ref or 0.0)


def rotation_cost(man: Mapping[str, Any], motion: str) -> dict[str, float | None]:
    """Core-seconds per simulated second of rotation of one ``run.json``.

    total = wall × P / duration; rotation = total × F n_rot / (n_settle + F n_rot) with
    n_settle = ``charge_start_step`` (insertion and settling), n_rot = ``end_step`` −
    n_settle, F = ROTATING_MESH_FACTOR for ``motion`` ``rotate`` (else 1). Without the
    step counts the rotation cost is None.
    """
    wall, dur = _f(man.get("wall_time")), _f(man.get("duration"))
    nprocs = int(man.get("nprocs") or 1)
    if wall is None or not dur:
        return {"cost": None, "cost_total": None, "settle_share": None, "nprocs": nprocs}
    total = wall * nprocs / dur
    start, end = _f(man.get("charge_start_step")), _f(man.get("end_step"))
    if start is None or end is None or end <= start:
        return {"cost": None, "cost_total": total, "settle_share": None, "nprocs": nprocs}
    f = ROTATING_MESH_FACTOR if motion == "rotate" else 1.0
    n_rot = end - start
    share = f * n_rot / (start + f * n_rot)
    return {
        "cost": total * share,
        "cost_total": total,
        "settle_share": 1.0 - share,
        "nprocs": nprocs,
    }


# --- the session 1-2 charts (static drum, one bed per point) ------------------------------


def _f(x: Any) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _rows(path: Path) -> list[dict[str, str]]:
    if not path.is_file():
        return []
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _chart_points(
    rows: list[dict[str, str]], key: str, col: str, vcol: str
) -> list[dict[str, Any]]:
    """Advise-table points ``{key, k_c, status, failure, cost}`` of CSV rows."""
    return [
        {
            key: float(r[vcol]),
            "k_c": _f(r.get(col)),
            "status": r.get("status", "ok"),
            "failure": r.get("failure", ""),
            "cost": _f(r.get("wall_per_sim_s")),
        }
        for r in rows
    ]


def _one_bed_settings(
    pts: list[dict[str, Any]],
    key: str,
    ref: float | None,
    failing: Sequence[float],
    tol: float,
    scatter: float,
    base: dict[str, Any],
    failed: Mapping[float, str] | None = None,
) -> list[Setting]:
    """Settings of a one-bed chart: error against the point at ``ref``; ``failing`` off
    (or ``failed`` with its reason)."""
    failed = failed or {}
    kref = next((p["k_c"] for p in pts if ref is not None and p[key] == ref), None)
    out = []
    for p in sorted(pts, key=lambda p: p[key]):
        v = float(p[key])
        s = Setting(**base, value=v, beds=1, cost=p["cost"], cost_total=None, k_c=p["k_c"])
        s.k_c_ref, s.reference_value, s.tolerance = kref, ref, tol
        if p["status"] != "ok" or p["k_c"] is None:
            s.judgement, s.reason = "failed", p.get("failure") or "no k_c"
        elif v in failed:
            s.judgement, s.reason = "failed", failed[v]
        elif v == ref:
            s.judgement = "reference"
        elif any(math.isclose(v, x) for x in failing):
            s.judgement, s.reason = "off", f"outside ±{tol:.0%} of {key} = {ref:g}"
        if kref and p["k_c"] is not None:
            s.error = relative_error(p["k_c"], kref) if v != ref else 0.0
            if v != ref:
                s.error_err = error_bar(p["k_c"], kref, scatter, scatter)
        out.append(s)
    return out


def study_settings(results: Path, tol: float, scatter: float) -> list[Setting]:
    """Settings of stiffness.csv, renewal_stiffness.csv, spheres.csv and timestep.csv."""
    out: list[Setting] = []
    common = {"scene": "quick", "motion": "surface", "key": "scale", "chart": "stiffness"}
    for name, law in (
        ("stiffness.csv", "collision"),
        ("renewal_stiffness.csv", "collision + rolling renewal"),
    ):
        rows = _rows(results / name)
        for corr in sorted({r["correction"] for r in rows}):
            pts = _chart_points(
                [r for r in rows if r["correction"] == corr],
                "scale",
                "k_c_common",
                "stiffness_scale",
            )
            _pick, ref, failing = softest_stiffness(pts, tol)
            base = {
                **common,
                "law": law,
                "series": f"stiffness, {corr} correction (static drum, 1 bed)",
                "source": name,
                "correction": corr,
            }
            out += _one_bed_settings(pts, "scale", ref, failing, tol, scatter, base)
    rows = _rows(results / "spheres.csv")
    if rows:
        pts = _chart_points(rows, "n", "k_c_fixed", "nspheres")
        _pick, ref_n, failing_n = cheapest_spheres(pts, tol)
        base = {
            **common,
            "law": "collision",
            "series": "N (static drum, 1 bed)",
            "source": "spheres.csv",
            "chart": "spheres",
            "key": "n",
            "correction": "impact",
        }
        out += _one_bed_settings(pts, "n", ref_n, failing_n, tol, scatter, base)
    rows = _rows(results / "timestep.csv")
    if rows:
        drum = _chart_points(
            [r for r in rows if r["scene"] == "drum"], "fraction", "k_c_fixed", "fraction"
        )
        energy = [
            {
                "fraction": float(r["fraction"]),
                "drift_per_s": _f(r.get("energy_drift_per_s")),
                "status": r.get("status", "ok"),
                "failure": r.get("failure", ""),
            }
            for r in rows
            if r["scene"] == "energy"
        ]
        meta = results / "timestep.json"
        limit = (
            json.loads(meta.read_text()).get("drift_limit_per_s", 0.25) if meta.is_file() else 0.25
        )
        _best, first_fail, why = largest_timestep(drum, energy, tol, float(limit))
        ref_f = min(
            (p["fraction"] for p in drum if p["status"] == "ok" and p["k_c"] is not None),
            default=None,
        )
        failed: dict[float, str] = {}
        if first_fail is not None:
            for p in drum:
                if p["fraction"] >= first_fail * (1 - 1e-9):
                    failed[p["fraction"]] = why if p["fraction"] == first_fail else f"past {why}"
        base = {
            **common,
            "law": "collision",
            "series": "timestep dt / t_R (static drum, 1 bed)",
            "source": "timestep.csv",
            "chart": "timestep",
            "key": "fraction",
            "correction": "impact",
        }
        # judged as advise does: off when k_c leaves the tolerance, failed past a failure
        out += _one_bed_settings(drum, "fraction", ref_f, [], tol, scatter, base, failed)
    return out


# --- the convergence charts (turning drum, ≥ 3 beds, paired ratios) -----------------------


def run_index(runs: Path) -> dict[tuple[str, float], tuple[dict[str, Any], str]]:
    """(point directory name, wall time rounded to 1 µs) → (run.json, drum motion) of every
    run record under ``runs``."""
    idx: dict[tuple[str, float], tuple[dict[str, Any], str]] = {}
    if not runs.is_dir():
        return idx
    for f in sorted(runs.rglob("run.json")):
        man = json.loads(f.read_text())
        case = f.parent / "case.toml"
        motion = "surface"
        if case.is_file():
            motion = tomllib.loads(case.read_text()).get("drum", {}).get("motion", "surface")
        if finite(man.get("wall_time")):
            idx[(f.parent.name, round(float(man["wall_time"]), 6))] = (man, motion)
    return idx


def _mean(xs: list[float | None]) -> float | None:
    v = [float(x) for x in xs if x is not None and finite(x)]
    return statistics.fmean(v) if v else None


def convergence_settings(path: Path, index: Mapping[tuple[str, float], Any]) -> list[Setting]:
    """Settings of one ``convergence_<chart>.json``: per series, the paired ratios over the
    common span judged by :func:`tribodem.advise.judge_chart` with the series' tolerance."""
    if not path.is_file():
        return []
    doc = json.loads(path.read_text())
    chart = doc["chart"]
    key, vary = ("scale", "stiffness_scale") if chart == "stiffness" else ("n", "nspheres")
    what = "stiffness" if chart == "stiffness" else "N"
    out: list[Setting] = []
    for s in doc.get("series", []):
        law = s["law"] + (" + rolling renewal" if (s.get("rolling_renewal") or 0) > 0 else "")
        tol = effective_tolerance(KC_TOLERANCE, s.get("scatter"))
        pts = [p for p in s["points"] if p.get("ratio_common") is not None]
        v = judge_chart([{key: p[vary], "k_c": p["ratio_common"]} for p in pts], key, tol)
        ref = v["reference"]
        pref = next((p for p in pts if p[vary] == ref), None)
        q_ref = pref["ratio_common"] if pref else None
        rel_ref = (pref or {}).get("k_c_common_rel_sd") or s.get("bed_scatter")
        sem_ref = (pref or {}).get("ratio_common_sem")
        motion = s.get("motion") or "surface"
        beds = sorted({int(p["beds"]) for p in s["points"]})
        bed_text = f"{beds[0]}-{beds[-1]}" if len(beds) > 1 else f"{beds[0]}" if beds else "0"
        for p in s["points"]:
            costs = []
            for r in p.get("runs", []):
                found = index.get((r["point"], round(float(r["wall_time"]), 6)))
                if found is not None:
                    costs.append(rotation_cost(found[0], found[1]))
                elif finite(r.get("wall_time")) and r.get("duration"):
                    costs.append(
                        {
                            "cost": None,
                            "cost_total": r["wall_time"] / r["duration"],
                            "settle_share": None,
                            "nprocs": 1,
                        }
                    )
            st = Setting(
                scene=s["scene"],
                law=law,
                series=f"{what} ({'turning' if motion == 'rotate' else 'static'} drum, "
                f"{bed_text} beds, first {s['span']:.2g} s)",
                chart=chart,
                key=key,
                value=float(p[vary]),
                motion=motion,
                source=path.name,
                correction=s.get("correction"),
                beds=int(p["beds"]),
                cost=_mean([c["cost"] for c in costs]),
                cost_total=_mean([c["cost_total"] for c in costs]),
                settle_share=_mean([c["settle_share"] for c in costs]),
                nprocs=max((int(c["nprocs"] or 1) for c in costs), default=1),
                k_c=p.get("k_c_common"),
                k_c_ref=(pref or {}).get("k_c_common"),
                reference_value=ref,
                tolerance=tol,
            )
            q = p.get("ratio_common")
            if q is None or not q_ref:
                st.judgement, st.reason = "failed", "no paired ratio"
            else:
                if p[vary] == ref:
                    st.judgement, st.error = "reference", 0.0
                else:
                    st.error = relative_error(q, q_ref)
                    rel = p.get("k_c_common_rel_sd") or s.get("bed_scatter")
                    st.error_err = error_bar(q, q_ref, rel, rel_ref)
                    sem = p.get("ratio_common_sem")
                    st.error_err_paired = error_bar(
                        q,
                        q_ref,
                        (sem or 0.0) / q if sem else None,
                        (sem_ref or 0.0) / q_ref if sem_ref else None,
                    )
                    if any(math.isclose(float(p[vary]), float(x)) for x in v["off"]):
                        st.judgement = "off"
                        st.reason = f"outside ±{tol:.0%} of {key} = {ref:g} (paired ratios)"
            out.append(st)
    return out


# --- what tribodem advise picks for the paper cases ---------------------------------------


def advise_picks(cases: Sequence[Path], laws: Sequence[str]) -> list[dict[str, Any]]:
    """``tribodem advise`` on each case under each law: the picked N, scale and fraction
    and the charts they come from (``detail`` of :class:`tribodem.advise.Advice`)."""
    from tribodem.advise import advise, load_table, settings_from_case
    from tribodem.case import load_case, resolve_case

    table = load_table()
    out = []
    for path in cases:
        for law in laws:
            res = resolve_case(load_case(path, overrides=[f"charge.law={law}"]), check=False)
            case = settings_from_case(res)
            adv = advise(case, table)
            out.append(
                {
                    "case": case.name,
                    "law": law,
                    "sphere_shape": case.sphere_shape,
                    "correction": case.correction,
                    "rolling_renewal": case.rolling_renewal,
                    "nspheres": adv.nspheres,
                    "stiffness_scale": adv.stiffness_scale,
                    "dt_fraction": adv.dt_fraction,
                    "nspheres_chart": adv.detail.get("nspheres_chart"),
                    "stiffness_chart": adv.detail.get("stiffness_chart"),
                }
            )
    return out


def _chart_scene(chart: str | None) -> str | None:
    """``quick`` of ``convergence.fresh_area.stiffness (quick)``."""
    if not chart or "(" not in chart:
        return None
    return chart.rsplit("(", 1)[1].rstrip(")")


def mark_picks(settings: list[Setting], picks: Sequence[Mapping[str, Any]]) -> list[str]:
    """Add ``case:law`` to ``advise`` of the setting each pick lands on; return the picks
    that land on no measured point."""
    missed = []
    for pk in picks:
        tag = f"{pk['case']}:{pk['law']}"
        wanted: list[tuple[str, float | None]] = [("timestep", pk["dt_fraction"])]
        if not pk["sphere_shape"]:
            wanted.append(("spheres", pk["nspheres"]))
        wanted.append(("stiffness", pk["stiffness_scale"]))
        for chart, value in wanted:
            if value is None:
                continue
            hits = [s for s in settings if s.chart == chart and math.isclose(s.value, float(value))]
            if pk["law"] == "fresh_area" and chart != "timestep":
                scene = _chart_scene(
                    pk[f"{'nspheres' if chart == 'spheres' else 'stiffness'}_chart"]
                )
                hits = [s for s in hits if s.law == "fresh_area" and s.scene == scene]
            elif chart == "timestep":
                hits = [s for s in hits if s.source == "timestep.csv"]
            elif chart == "spheres":
                hits = [s for s in hits if s.source == "spheres.csv"]
            else:
                src = "renewal_stiffness.csv" if pk["rolling_renewal"] > 0 else "stiffness.csv"
                hits = [s for s in hits if s.source == src and s.correction == pk["correction"]]
            for s in hits:
                s.advise.append(tag)
            if not hits:
                missed.append(f"{tag} {chart}={value:g}")
    return missed


# --- the picture ---------------------------------------------------------------------------


def fronts(settings: list[Setting]) -> dict[tuple[str, str], list[Setting]]:
    """The Pareto front of each (scene, law) over its sound measured points (ok or off,
    cost and error known; references left out); sets ``on_front``."""
    out = {}
    for panel in sorted({(s.scene, s.law) for s in settings}):
        cand = [
            s
            for s in settings
            if (s.scene, s.law) == panel
            and s.judgement in ("ok", "off")
            and finite(s.cost)
            and finite(s.error)
        ]
        idx = pareto_front([(float(s.cost or 0.0), float(s.error or 0.0)) for s in cand])
        for i in idx:
            cand[i].on_front = True
        out[panel] = [cand[i] for i in idx]
    return out


def _label(pick_tags: list[str]) -> str:
    """Short text of the advise tags of one point."""
    laws = sorted({t.split(":")[1] for t in pick_tags})
    cases = sorted({t.split(":")[0] for t in pick_tags})
    if len(cases) > 2:
        who = f"{len(cases)} paper cases"
    else:
        who = ", ".join(c.replace("pei2015-", "") for c in cases)
    return f"advise: {who} ({', '.join(laws)})"


def plot(settings: list[Setting]) -> Any:
    """One log-log panel per (scene, law): error against cost, bed-scatter bars, ✗ off or
    failed, the Pareto front (black steps), references on the floor (▼), advise picks (★).
    Returns the figure (saved by :func:`study_common.save_figure`)."""
    from matplotlib.ticker import NullFormatter

    fig, axs = figure(3, (17, 13), nrows=2)
    flat = list(axs.flat)
    for ax, (scene, law) in zip(flat, PANELS, strict=False):
        mine = [s for s in settings if s.scene == scene and s.law == law and finite(s.cost)]
        errs = [float(s.error) for s in mine if s.error is not None and s.error > 0]
        if not mine or not errs:
            ax.set_visible(False)
            continue
        floor = 10.0 ** math.floor(math.log10(min(errs)) - 0.3)
        series = sorted({s.series for s in mine})
        for j, name in enumerate(series):
            colour = f"C{j}"
            pts = sorted((s for s in mine if s.series == name), key=lambda s: s.value)
            marker = "o" if pts[0].motion == "rotate" else "s"
            tol = pts[0].tolerance
            meas = [s for s in pts if s.judgement != "reference" and finite(s.error)]
            xs = [s.cost for s in meas]
            ys = [max(float(s.error or 0.0), floor) for s in meas]
            lo = [min(s.error_err or 0.0, y - floor) for s, y in zip(meas, ys, strict=True)]
            hi = [s.error_err or 0.0 for s in meas]
            ax.errorbar(
                xs,
                ys,
                yerr=[lo, hi],
                fmt=marker,
                color=colour,
                mfc="none" if pts[0].motion != "rotate" else colour,
                capsize=2,
                ms=5,
                lw=0.8,
                label=f"{name}; tol ±{tol:.0%}" if tol else name,
            )
            for s, y in zip(meas, ys, strict=True):
                ax.annotate(
                    f"{s.value:g}",
                    (s.cost, y),
                    textcoords="offset points",
                    xytext=(4, 3),
                    fontsize=6,
                    color=colour,
                )
                if s.judgement in ("off", "failed"):
                    mark_off(ax, float(s.cost or 0.0), y)
            refs = [s for s in pts if s.judgement == "reference"]
            for s in refs:
                ax.plot([s.cost], [floor], "v", color=colour, ms=8, mec="k", mew=0.5)
                ax.annotate(
                    f"ref {s.value:g}",
                    (s.cost, floor),
                    textcoords="offset points",
                    xytext=(4, 6),
                    fontsize=6,
                    color=colour,
                )
            for s in pts:
                if s.advise and finite(s.cost):
                    y = floor if s.judgement == "reference" else max(s.error or 0.0, floor)
                    ax.plot([s.cost], [y], "*", ms=15, mfc="gold", mec="k", mew=0.7, zorder=5)
                    ax.annotate(
                        _label(s.advise),
                        (s.cost, y),
                        textcoords="offset points",
                        xytext=(7, 6),
                        fontsize=6,
                        color="0.2",
                    )
        front = sorted((s for s in mine if s.on_front), key=lambda s: float(s.cost or 0.0))
        if front:
            fx = [s.cost for s in front]
            fy = [max(float(s.error or 0.0), floor) for s in front]
            ax.step(
                fx, fy, where="post", color="k", lw=1.2, alpha=0.7, label="Pareto front", zorder=1
            )
        ax.axhline(floor, color="0.6", lw=0.8, ls="--")
        ax.plot(
            [],
            [],
            "v",
            color="0.5",
            mec="k",
            mew=0.5,
            label="on the dashed floor: chart reference (error 0 by definition, "
            "not itself shown converged, §2g)",
        )
        if any(s.advise for s in mine):
            ax.plot([], [], "*", ms=10, mfc="gold", mec="k", label="tribodem advise's pick")
        ax.set(
            xscale="log",
            yscale="log",
            xlabel="cost [core-s per simulated s of rotation]",
            ylabel="|k_c / k_c,ref − 1|",
            title=f"{scene} · {law}",
        )
        ax.set_ylim(bottom=floor / 2.5)
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_minor_formatter(NullFormatter())
        ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(0.0, -0.13), frameon=False)
    for ax in flat[len(PANELS) :]:
        ax.axis("off")
        ax.text(
            0.0,
            1.0,
            "\n".join(
                [
                    "Each point: one setting of one chart (value labelled).",
                    "x: core-seconds per simulated second of rotation,",
                    "   settling excluded (session 1-2: the rotation block's",
                    "   Loop time; convergence runs: the run's wall time less",
                    "   the settling steps, a turning-mesh step costing",
                    f"   {ROTATING_MESH_FACTOR:g} settling steps).",
                    "y: |k_c / k_c,ref − 1|, k_c,ref the chart's reference as",
                    "   tribodem advise judges (largest N, stiffest scale,",
                    "   smallest dt); bars: bed scatter (one-bed charts: the",
                    "   run-to-run scatter of noise.json).",
                    "✗: outside the chart's tolerance or past a failure point",
                    "   (tribodem.advise's rule). ★: tribodem advise's pick",
                    "   for the paper cases. Black steps: Pareto front.",
                    "Open squares: static drum (session 1-2, 1 bed);",
                    "filled circles: turning drum (§2g, 1-6 beds; y from",
                    "   the paired-by-bed ratios over the common span).",
                    "",
                    "Loaded machine (x is an upper bound):",
                    *textwrap.wrap(
                        f"{LOAD_NOTES['study']}; {LOAD_NOTES['convergence']}.",
                        58,
                        initial_indent="  ",
                        subsequent_indent="  ",
                    ),
                ]
            ),
            va="top",
            fontsize=7.5,
            family="monospace",
            transform=ax.transAxes,
        )
    return fig


def process_seconds(t0: float) -> float:
    """Wall seconds since this process started (Linux ``/proc``; else since ``t0``)."""
    try:
        ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return uptime - ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return time.monotonic() - t0


def main(argv: list[str] | None = None) -> int:
    t0 = time.monotonic()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", type=Path, default=DEFAULT_OUT, help="folder of the study records")
    p.add_argument(
        "--runs",
        type=Path,
        default=None,
        help="run records of the convergence charts (default RESULTS/convergence/runs)",
    )
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="where pareto.* go")
    p.add_argument(
        "--cases",
        nargs="*",
        type=Path,
        default=None,
        help="cases whose advise pick is marked (default cases/pei2015-*.toml)",
    )
    p.add_argument("--no-advise", action="store_true", help="do not resolve cases for advise")
    a = p.parse_args(argv)
    command = " ".join(
        ["python benchmarks/study_pareto.py", shlex.join(sys.argv[1:] if argv is None else argv)]
    ).strip()
    noise = a.results / "noise.json"
    scatter = json.loads(noise.read_text()).get("relative_std") if noise.is_file() else None
    tol = effective_tolerance(KC_TOLERANCE, scatter)
    settings = study_settings(a.results, tol, scatter or 0.0)
    index = run_index(a.runs or a.results / "convergence" / "runs")
    for chart in ("stiffness", "spheres"):
        settings += convergence_settings(a.results / f"convergence_{chart}.json", index)
    picks: list[dict[str, Any]] = []
    missed: list[str] = []
    if not a.no_advise:
        cases = a.cases if a.cases is not None else sorted((REPO / "cases").glob("pei2015-*.toml"))
        picks = advise_picks(cases, ("collision", "fresh_area"))
        missed = mark_picks(settings, picks)
    front = fronts(settings)
    a.out.mkdir(parents=True, exist_ok=True)
    _write_csv([s.row() for s in settings], a.out / "pareto.csv", COLUMNS)
    doc: dict[str, Any] = {
        "command": command,
        "x": "core-seconds per simulated second of rotation, settling excluded",
        "y": "|k_c / k_c,ref - 1|, k_c,ref the chart's reference as tribodem advise judges",
        "tolerance_one_bed": tol,
        "noise_relative_std": scatter,
        "rotating_mesh_factor": ROTATING_MESH_FACTOR,
        "load": LOAD_NOTES,
        "fronts": {
            f"{sc} | {law}": [
                {
                    "series": s.series,
                    "value": s.value,
                    "cost": s.cost,
                    "error": s.error,
                    "judgement": s.judgement,
                }
                for s in pts
            ]
            for (sc, law), pts in front.items()
        },
        "advise_picks": picks,
        "picks_not_on_a_point": missed,
        "settings": [s.row() for s in settings],
        "machine": machine_note(),
    }
    fig = plot(settings)
    doc["run_time_s"] = round(process_seconds(t0), 1)
    doc["cpu_time_s"] = round(time.process_time(), 1)
    save_figure(
        fig,
        a.out / "pareto.png",
        "Speed against accuracy (issue 15 item 6): k_c error against cost, every measured "
        f"setting; {machine_note().get('cpu')}, "
        f"{'/'.join(str(n) for n in sorted({s.nprocs for s in settings}))} rank(s) per run",
        footnote=f"made by: {command} ({doc['run_time_s']:.0f} s here, {doc['cpu_time_s']:.0f} s "
        "CPU; no simulation: the records of docs/results/)",
    )
    (a.out / "pareto.json").write_text(json.dumps(doc, indent=1, default=str) + "\n")
    n_front = sum(len(v) for v in front.values())
    print(
        f"wrote {a.out}/pareto.{{png,csv,json}}: {len(settings)} settings, {n_front} on the "
        f"fronts, {len(picks)} advise picks ({len(missed)} on no point), {doc['run_time_s']} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
