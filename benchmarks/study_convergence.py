"""Convergence charts of k_c against the stiffness scale and against N (issue 14 item 4).

Reads finished ``tribodem sweep`` folders (read only: nothing is written into them) and,
for every analysed point (``RUN/analysis/fit.json`` present), collects the case name
(the scene), the charge law, the stiffness scale, N (primary spheres per particle, the
smallest over kinds), the seed (the resolved ``case.seed`` of ``RUN/case.toml``), the
rotation span, k_c of both fits of ``tribodem analyse`` (free and with σ_∞ fixed at the
analytic ε0 ΔW/(ξ z), docs/model.md#analyses) with their standard errors, and the wall
time of ``run.json``. Every run is then refitted over a common span (default: the
shortest span among the runs of a series) with the project's own fit
(:func:`tribodem.analysis.fit.fit_charging` through ``study_common.refit``, σ_∞ fixed),
so that 0.2-s stiff runs compare with 1-s soft ones. A fit that is not ``ok`` (the rules
of :mod:`tribodem.analysis.fit`: e.g. a standard error above k_c) is kept in the run
records (``*_raw``) but enters no mean, ratio or judgement.

Charts: ``stiffness`` (k_c against E_DEM / E, N held) and ``spheres`` (k_c against N,
the stiffness scale held). A series is one scene × law (× the held value, the drum motion,
the area correction and rolling renewal) with at least two values of the varied key. Per
value: the bed mean of k_c, the bed scatter (sample standard deviation), the number of
beds, and the ratio to the series' reference (softest scale, smallest N) paired by seed,
mean ± sem over the seeds both share (the ratio of the means when none is shared).

Judgement (the rule of ``tribodem advise``, :func:`tribodem.advise.judge_chart` on the
paired ratios): the tolerance is 5 % (:data:`tribodem.advise.KC_TOLERANCE`) or twice the
measured scatter when that is larger (issue 14: "within 5 % (or 2 × the measured
scatter)"); a value fails when it or any more expensive one leaves the tolerance of the
most expensive value (stiffest scale, largest N). The scatter (``--scatter``) is by
default that of the paired comparison, the largest relative sem of the paired ratios of
the series (:func:`paired_scatter`; the beds' own scatter cancels in a ratio of the same
bed); ``--scatter beds`` takes the relative bed standard deviation of the reference
instead (a 17 % bed scatter then accepts a 34 % shift). Over the common span, and again
over each run's own span (``full``) among the values run as long as the reference.
Failures are marked ✗ on the plots.

Writes ``OUT/convergence_{stiffness,spheres}.{csv,json,png}`` and
``OUT/convergence_runs.csv`` (one row per run).

    python benchmarks/study_convergence.py /work/runs/s4
    python benchmarks/study_convergence.py /work/runs/s4/fa-soft /work/runs/s4/fa-e1 --span 0.2
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import statistics
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from study_common import DEFAULT_OUT, figure, finite, machine_note, mark_off, refit, save_figure
from study_common import write_csv as _write_csv

from tribodem.advise import KC_TOLERANCE, effective_tolerance, judge_chart, percent
from tribodem.run_layout import load_run_json
from tribodem.sweep import SWEEP_JSON, load_sweep, point_status

CHARTS = {
    "stiffness": ("stiffness_scale", "scale", ("nspheres",)),
    "spheres": ("nspheres", "n", ("stiffness_scale",)),
}
"""chart → (varied run key, key of the advise table, held run keys)."""
SERIES_KEYS = ("scene", "law", "area_share", "motion", "correction", "rolling_renewal")
"""Run keys that must agree within one series (besides the held key)."""
RUN_COLUMNS = [
    "sweep",
    "point",
    "status",
    "scene",
    "law",
    "area_share",
    "stiffness_scale",
    "nspheres",
    "seed",
    "bed",
    "bed_key",
    "motion",
    "correction",
    "rolling_renewal",
    "duration",
    "t_span",
    "k_c",
    "k_c_err",
    "k_c_fixed",
    "k_c_fixed_err",
    "k_c_fixed_ok",
    "k_c_fixed_raw",
    "fit_message",
    "wall_time",
    "overrides",
]
RUN_KEYS = (
    "point",
    "seed",
    "bed_key",
    "duration",
    "k_c_fixed",
    "k_c_fixed_err",
    "k_c_common",
    "k_c_common_err",
    "k_c_common_ok",
    "k_c_common_raw",
    "k_c_common_t_span",
    "wall_time",
)
"""Per-run values kept in the JSON of a chart."""
CHART_COLUMNS = [
    "chart",
    "series",
    "scene",
    "law",
    "stiffness_scale",
    "nspheres",
    "beds",
    "seeds",
    "duration",
    "common_span",
    "k_c_common",
    "k_c_common_sd",
    "k_c_common_rel_sd",
    "ratio_common",
    "ratio_common_sem",
    "pairs_common",
    "deviation_common",
    "judgement_common",
    "duration_full",
    "k_c_full",
    "k_c_full_sd",
    "k_c_full_rel_sd",
    "ratio_full",
    "ratio_full_sem",
    "pairs_full",
    "deviation_full",
    "judgement_full",
    "tolerance_common",
    "tolerance_full",
    "wall_time",
]


def find_sweeps(paths: Sequence[Path]) -> list[Path]:
    """Sweep folders among ``paths``: a folder with ``sweep.json``, or the sweep folders
    directly inside a folder (other files are ignored)."""
    out: list[Path] = []
    for p in paths:
        if (p / SWEEP_JSON).is_file():
            out.append(p)
        elif p.is_dir():
            out += sorted(q for q in p.iterdir() if (q / SWEEP_JSON).is_file())
    return out


def _num(x: Any) -> float | None:
    return float(x) if finite(x) else None


def run_record(sweep: Path, pt: dict[str, Any]) -> dict[str, Any]:
    """The collected values of one sweep point (``status`` as :func:`point_status`)."""
    run = sweep / pt["dir"]
    rec: dict[str, Any] = {
        "sweep": sweep.name,
        "point": pt["dir"],
        "run_dir": str(run),
        "status": point_status(run),
        "bed": pt.get("bed", 0),
    }
    if rec["status"] != "analysed":
        return rec
    man = load_run_json(run)
    case = tomllib.loads((run / "case.toml").read_text())
    fit = json.loads((run / "analysis" / "fit.json").read_text())
    fixed = fit.get("fixed_sigma_inf") or {}
    kinds = list((man.get("particle_types") or {}).values())
    charge = man.get("charge") or {}
    rec.update(
        scene=man.get("case_name"),
        law=charge.get("law", "collision"),
        area_share=charge.get("area_share", "equal"),
        stiffness_scale=float(man["stiffness_scale"]),
        nspheres=min(int(k["nspheres"]) for k in kinds),
        sphere_shape=all(k.get("shape") == "sphere" for k in kinds),
        seed=case.get("case", {}).get("seed"),
        motion=case.get("drum", {}).get("motion", "surface"),
        correction=charge.get("stiffness_correction"),
        rolling_renewal=float(charge.get("rolling_renewal", 0.0)),
        duration=float(man["duration"]),
        t_span=_num(fixed.get("t_span", fit.get("t_span"))),
        k_c=_num(fit.get("k_c")),
        k_c_err=_num(fit.get("k_c_stderr")),
        # a fit that is not ok (tribodem.analysis.fit rules) does not enter the charts
        k_c_fixed=_num(fixed.get("k_c")) if fixed.get("ok") else None,
        k_c_fixed_raw=_num(fixed.get("k_c")),
        k_c_fixed_err=_num(fixed.get("k_c_stderr")),
        k_c_fixed_ok=bool(fixed.get("ok")),
        fit_message=str(fixed.get("message") or ""),
        sigma_inf_analytic=_num(fixed.get("sigma_inf_analytic")),
        wall_time=_num(man.get("wall_time")),
        overrides=" ".join(man.get("overrides") or []),
    )
    # the bed: the seed and the settling overrides (another settle_max_time settles another
    # bed from the same seed); runs are paired by it
    settle = sorted(o for o in man.get("overrides") or [] if o.startswith("run.settle"))
    rec["bed_key"] = " ".join([f"seed={rec['seed']}", *settle])
    return rec


def two_law_views(sweep: Path, pt: dict[str, Any]) -> list[dict[str, Any]]:
    """Sweep-point entries for the views beside a point (``benchmarks/two_laws.py``: the
    second fix of the same trajectory, ``<dir>-<law>`` or ``<dir>-equal``)."""
    out = []
    for view in sorted(sweep.glob(f"{pt['dir']}-*")):
        man = view / "run.json"
        if man.is_file() and "two_laws" in load_run_json(view):
            out.append({**pt, "dir": view.name})
    return out


def collect(sweeps: Sequence[Path]) -> list[dict[str, Any]]:
    """One record per point of every sweep (analysed or not), and per two-laws view."""
    return [
        run_record(s, q)
        for s in sweeps
        for pt in load_sweep(s)["points"]
        for q in (pt, *two_law_views(s, pt))
    ]


def series_of(runs: list[dict[str, Any]], chart: str) -> dict[str, list[dict[str, Any]]]:
    """The analysed runs of ``chart`` grouped into series with ≥ 2 values of the varied key
    (the ``spheres`` chart leaves out spheres: N does not apply)."""
    vary, _, held = CHARTS[chart]
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for r in runs:
        if r["status"] != "analysed" or (chart == "spheres" and r.get("sphere_shape")):
            continue
        # a copy: one run can be in both charts, each with its own common span
        groups.setdefault(tuple(r.get(k) for k in (*SERIES_KEYS, *held)), []).append(dict(r))
    out = {}
    for key, rs in groups.items():
        if len({r[vary] for r in rs}) < 2:
            continue
        vals = dict(zip((*SERIES_KEYS, *held), key, strict=True))
        share = " exposed" if vals.get("area_share") == "exposed" else ""
        name = f"{vals['scene']} {vals['law']}{share} " + " ".join(
            f"{k}={vals[k]:g}" for k in held if isinstance(vals[k], (int, float))
        )
        out[name.strip()] = rs
    return out


def add_common(runs: list[dict[str, Any]], span: float | None) -> float | None:
    """Refit each run over ``span`` (default: the shortest run span among ``runs``), σ_∞
    fixed at the analytic value; store ``k_c_common`` etc. in the records."""
    ok = [r for r in runs if finite(r.get("t_span"))]
    if not ok:
        return None
    common = span if span is not None else min(r["t_span"] for r in ok)
    for r in ok:
        # frames sit at whole dump steps: within a few timesteps (≪ 1e-3 span) of k × interval
        f = refit(Path(r["run_dir"]), common * (1 + 1e-3), r.get("sigma_inf_analytic"))
        r.update(
            common_span=common,
            k_c_common=_num(f["k_c"]) if f["ok"] else None,
            k_c_common_raw=_num(f["k_c"]),
            k_c_common_err=_num(f["k_c_err"]),
            k_c_common_ok=bool(f["ok"]),
            k_c_common_t_span=_num(f["t_span"]),
        )
    return common


def _stats(values: list[float]) -> tuple[float | None, float | None]:
    """(mean, sample standard deviation; None for one value)."""
    if not values:
        return None, None
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else None)


def paired_ratio(
    point: list[dict[str, Any]], ref: list[dict[str, Any]], col: str
) -> tuple[float | None, float | None, int]:
    """k_c(point) / k_c(reference) paired by bed (``bed_key``: seed and settling overrides):
    (mean, sem, pairs); with no shared bed
    the ratio of the means, its sem from the beds' standard errors of the means
    (pairs 0)."""
    a = {r.get("bed_key", r["seed"]): r[col] for r in point if finite(r.get(col))}
    b = {r.get("bed_key", r["seed"]): r[col] for r in ref if finite(r.get(col)) and r[col] != 0}
    seeds = sorted(set(a) & set(b))
    if seeds:
        q = [a[s] / b[s] for s in seeds]
        sem = statistics.stdev(q) / math.sqrt(len(q)) if len(q) > 1 else None
        return statistics.fmean(q), sem, len(seeds)
    (ma, sa), (mb, sb) = _stats(list(a.values())), _stats(list(b.values()))
    if ma is None or mb is None or mb == 0:
        return None, None, 0
    ratio = ma / mb
    if sa is None or sb is None:
        return ratio, None, 0
    rel = math.hypot(sa / (ma * math.sqrt(len(a))), sb / (mb * math.sqrt(len(b))))
    return ratio, abs(ratio) * rel, 0


def paired_scatter(points: list[dict[str, Any]], fit: str) -> float | None:
    """The largest relative sem of the paired ratios ``ratio_<fit>`` of a series (values
    with ≥ 2 shared seeds, the reference itself left out: its ratio is 1 exactly); None
    when there is none."""
    rel = [
        p[f"ratio_{fit}_sem"] / abs(p[f"ratio_{fit}"])
        for p in points[1:]
        if finite(p.get(f"ratio_{fit}_sem")) and p.get(f"ratio_{fit}")
    ]
    return max(rel) if rel else None


def summarise(
    chart: str, name: str, runs: list[dict[str, Any]], scatter: str = "paired"
) -> dict[str, Any]:
    """Per value of the varied key: mean, scatter, beds, paired ratio and the judgement."""
    vary, key, held = CHARTS[chart]
    by: dict[float, list[dict[str, Any]]] = {}
    for r in runs:
        by.setdefault(r[vary], []).append(r)
    values = sorted(by)
    ref = by[values[0]]  # the cheap end: softest scale, smallest N
    first = runs[0]
    points = []
    for v in values:
        rs = sorted(by[v], key=lambda r: r["seed"] if r["seed"] is not None else -1)
        row: dict[str, Any] = {
            "chart": chart,
            "series": name,
            "scene": first["scene"],
            "law": first["law"],
            "stiffness_scale": rs[0]["stiffness_scale"],
            "nspheres": rs[0]["nspheres"],
            "beds": len(rs),
            "seeds": " ".join(str(r["seed"]) for r in rs),
            "duration": " ".join(sorted({f"{r['duration']:g}" for r in rs})),
            "common_span": rs[0].get("common_span"),
            "wall_time": _stats([r["wall_time"] for r in rs if finite(r.get("wall_time"))])[0],
            "runs": [{k: r.get(k) for k in RUN_KEYS} for r in rs],
        }
        # own-span fits: only the runs of the longest span of the value (one span per mean),
        # compared with the reference's runs of the same span
        longest = max(r["duration"] for r in rs)
        own = [r for r in rs if r["duration"] == longest]
        ref_own = [r for r in ref if r["duration"] == longest]
        row["duration_full"] = longest
        for fit, col, use, against in (
            ("common", "k_c_common", rs, ref),
            ("full", "k_c_fixed", own, ref_own),
        ):
            m, sd = _stats([r[col] for r in use if finite(r.get(col))])
            row[f"k_c_{fit}"], row[f"k_c_{fit}_sd"] = m, sd
            row[f"k_c_{fit}_rel_sd"] = sd / m if m and sd is not None else None
            q, sem, n = paired_ratio(use, against, col) if against else (None, None, 0)
            row[f"ratio_{fit}"], row[f"ratio_{fit}_sem"] = q, sem
            row[f"pairs_{fit}"] = n
        points.append(row)
    verdicts = {}
    for fit in ("common", "full"):
        beds = points[0][f"k_c_{fit}_rel_sd"]
        spread = paired_scatter(points, fit) if scatter == "paired" else beds
        if spread is None:  # no value shares two seeds with the reference: the beds' scatter
            spread = beds
        tol = effective_tolerance(KC_TOLERANCE, spread)
        pts = [
            {key: p[vary], "k_c": p[f"ratio_{fit}"]}
            for p in points
            if p[f"ratio_{fit}"] is not None
        ]
        v = judge_chart(pts, key, tol)
        strict = judge_chart(pts, key, KC_TOLERANCE)
        ref_q = next((p["k_c"] for p in pts if p[key] == v["reference"]), None)
        for p in points:
            p[f"tolerance_{fit}"] = tol
            q = p[f"ratio_{fit}"]
            if q is None or not ref_q:
                continue
            p[f"deviation_{fit}"] = q / ref_q - 1
            p[f"judgement_{fit}"] = "off" if p[vary] in v["off"] else "ok"
        verdicts[fit] = {**v, "scatter": spread, "within_5pct": strict}
    return {
        "name": name,
        "scene": first["scene"],
        "law": first["law"],
        "area_share": first.get("area_share", "equal"),
        "sphere_shape": bool(first.get("sphere_shape")),
        "held": {k: first[k] for k in held},
        "motion": first.get("motion"),
        "correction": first.get("correction"),
        "rolling_renewal": first.get("rolling_renewal"),
        "span": first.get("common_span"),
        "reference": values[0],
        "scatter": verdicts["common"]["scatter"],
        "scatter_kind": scatter,
        "bed_scatter": points[0]["k_c_common_rel_sd"],
        "bed_scatter_full": points[0]["k_c_full_rel_sd"],
        "verdict": verdicts["common"],
        "verdict_full": verdicts["full"],
        "points": points,
    }


def plot(
    chart: str, series: list[dict[str, Any]], out: Path, command: str, scatter: str = "paired"
) -> None:
    """k_c (bed mean, error bars = bed sd) and the paired ratio against the varied key:
    common-span fits solid, each run's own span dashed; ✗ where the judgement fails."""
    vary, _, _ = CHARTS[chart]
    fig, axs = figure(2, (12, 4.6))
    for i, s in enumerate(series):
        colour = f"C{i}"
        for fit, fmt, label in (
            ("common", "o-", f"first {s['span']:.3g} s"),
            ("full", "s--", "own span"),
        ):
            pts = [p for p in s["points"] if p[f"k_c_{fit}"] is not None]
            x = [p[vary] * (1.06 if fit == "full" else 1.0) for p in pts]
            axs[0].errorbar(
                x,
                [p[f"k_c_{fit}"] for p in pts],
                yerr=[p[f"k_c_{fit}_sd"] or 0.0 for p in pts],
                fmt=fmt,
                color=colour,
                mfc=colour if fit == "common" else "none",
                capsize=3,
                label=f"{s['name']}, {label}",
            )
            rp = [p for p in pts if p[f"ratio_{fit}"] is not None]
            axs[1].errorbar(
                [p[vary] * (1.06 if fit == "full" else 1.0) for p in rp],
                [p[f"ratio_{fit}"] for p in rp],
                yerr=[p[f"ratio_{fit}_sem"] or 0.0 for p in rp],
                fmt=fmt,
                color=colour,
                mfc=colour if fit == "common" else "none",
                capsize=3,
                label=f"{s['name']}, {label}",
            )
            for p in pts:
                if p.get(f"judgement_{fit}") == "off":
                    mark_off(axs[0], p[vary] * (1.06 if fit == "full" else 1.0), p[f"k_c_{fit}"])
                    mark_off(axs[1], p[vary] * (1.06 if fit == "full" else 1.0), p[f"ratio_{fit}"])
        v = s["verdict"]
        ref_q = next((p["ratio_common"] for p in s["points"] if p[vary] == v["reference"]), None)
        if ref_q:
            tol = v["tolerance"]
            axs[1].axhspan(
                ref_q * (1 - tol),
                ref_q * (1 + tol),
                color=colour,
                alpha=0.12,
                label=f"±{tol:.0%} of {v['reference']:g} (first {s['span']:.3g} s)",
            )
        for p in s["points"]:
            if p["beds"] < 3:
                axs[0].annotate(
                    f"{p['beds']} bed{'s' if p['beds'] > 1 else ''}",
                    (p[vary], p["k_c_common"] or 0.0),
                    textcoords="offset points",
                    xytext=(4, -12),
                    fontsize=7,
                    color=colour,
                )
    axs[1].axhline(1.0, color="0.5", lw=0.8)
    xlabel = "stiffness scale E_DEM / E" if chart == "stiffness" else "spheres per particle N"
    ref = "softest scale" if chart == "stiffness" else "smallest N"
    scatter_text = (
        "largest sem of the paired ratios" if scatter == "paired" else f"bed scatter of the {ref}"
    )
    axs[0].set(
        xscale="log", xlabel=xlabel, ylabel="k_c [1/s], σ_∞ fixed", title="k_c (bed mean ± sd)"
    )
    axs[1].set(
        xscale="log",
        xlabel=xlabel,
        ylabel=f"k_c / k_c({ref}), paired by seed",
        title="paired ratio (± sem); ✗ outside the tolerance",
    )
    if chart == "spheres":
        for a in axs:
            a.set_xticks([4, 8, 16, 32], ["4", "8", "16", "32"])
    for a in axs:
        a.legend(fontsize=6.5)
    save_figure(
        fig,
        out,
        f"k_c against {'the stiffness scale' if chart == 'stiffness' else 'N'} "
        f"(issue 14); tolerance max({percent(KC_TOLERANCE)}, 2 × {scatter_text}); "
        f"{machine_note().get('cpu')}",
        footnote=f"made by: {command}",
    )


def write(
    chart: str,
    series: list[dict[str, Any]],
    runs: list[dict[str, Any]],
    out: Path,
    command: str,
    pending: list[str],
    scatter: str = "paired",
) -> None:
    """``OUT/convergence_<chart>.{csv,json,png}``."""
    rows = [p for s in series for p in s["points"]]
    _write_csv(rows, out / f"convergence_{chart}.csv", CHART_COLUMNS)
    doc = {
        "chart": chart,
        "command": command,
        "k_c": "k_c with sigma_inf fixed at the analytic value [1/s] (tribodem analyse)",
        "tolerance_rule": "max(KC_TOLERANCE, 2 x scatter); scatter "
        + (
            "= largest relative sem of the paired ratios of the series"
            if scatter == "paired"
            else "= relative bed sd of the reference"
        )
        + "; tribodem.advise.judge_chart on the paired ratios",
        "k_c_tolerance": KC_TOLERANCE,
        "series": series,
        "runs_not_analysed": pending,
        "machine": machine_note(),
    }
    (out / f"convergence_{chart}.json").write_text(json.dumps(doc, indent=1, default=str) + "\n")
    if series:
        plot(chart, series, out / f"convergence_{chart}.png", command, scatter)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("sweeps", nargs="+", type=Path, help="sweep folders, or folders of them")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder (docs/results)")
    p.add_argument(
        "--span",
        type=float,
        default=None,
        help="common refit span [s] (default: the shortest run span of each series)",
    )
    p.add_argument(
        "--scatter",
        choices=["paired", "beds"],
        default="paired",
        help=f"scatter of the tolerance max({percent(KC_TOLERANCE)}%, 2 × scatter): the "
        "largest relative sem of "
        "the paired ratios (default) or the relative bed sd of the reference",
    )
    a = p.parse_args(argv)
    command = "python benchmarks/study_convergence.py " + shlex.join(
        sys.argv[1:] if argv is None else argv
    )
    sweeps = find_sweeps(a.sweeps)
    if not sweeps:
        print(f"error: no sweep folder (with {SWEEP_JSON}) in {' '.join(map(str, a.sweeps))}")
        return 2
    runs = collect(sweeps)
    pending = [
        f"{r['sweep']}/{r['point']}: {r['status']}" for r in runs if r["status"] != "analysed"
    ]
    a.out.mkdir(parents=True, exist_ok=True)
    for chart in CHARTS:
        groups = series_of(runs, chart)
        for rs in groups.values():  # each series over its own shortest span
            add_common(rs, a.span)
        series = [summarise(chart, name, rs, a.scatter) for name, rs in sorted(groups.items())]
        write(chart, series, runs, a.out, command, pending, a.scatter)
        for s in series:
            v = s["verdict"]
            print(
                f"{chart}: {s['name']} (first {s['span']:.3g} s): pick {v['pick']}, reference "
                f"{v['reference']}, off {v['off']}, tolerance {v['tolerance']:.1%}"
            )
    _write_csv(runs, a.out / "convergence_runs.csv", RUN_COLUMNS)
    done = sum(r["status"] == "analysed" for r in runs)
    print(
        f"wrote {a.out}/convergence_*: {done} analysed runs of {len(runs)} in {len(sweeps)} sweeps"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
