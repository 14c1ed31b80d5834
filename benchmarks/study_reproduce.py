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
of each rendered case on one rank.

    # the full reproduction (next session): 5 s, E × 1e-3 as the case files
    python benchmarks/study_reproduce.py --duration 5 --jobs 2
    # what fitted this session: two cases, shortened span, labelled as such
    python benchmarks/study_reproduce.py --cases pei2015-dmax-I,pei2015-sphere \\
        --duration 1 --stiffness 1e-4 --settle-velocity 1e-3 --tag short
    python benchmarks/study_reproduce.py --estimate --duration 5
"""

from __future__ import annotations

import itertools
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

from study_common import (
    REPO,
    Point,
    collect,
    common_args,
    finite,
    machine_note,
    run_points,
    write_csv,
)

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
            )
        }
    )
    man = run_dir / "run.json"
    if man.is_file():
        m = json.loads(man.read_text())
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


def findings(rows: list[dict[str, Any]], sweep: Path, name: Any) -> list[str]:
    """The paper's qualitative findings, evaluated on the finished rows (numbers only)."""
    ok = {r["case"]: r for r in rows if r.get("status") == "ok"}
    kc = {c: r.get("k_c_fixed") for c, r in ok.items() if finite(r.get("k_c_fixed"))}
    out = []
    ratios = {c: wall_to_bed(sweep / name(c)) for c in ok}
    ratios = {c: v for c, v in ratios.items() if v is not None}
    if ratios:
        out.append(
            "charge starts at the wall: mean sphere charge of the outer ring / inner "
            "rings at t ≈ 0.33 s = " + ", ".join(f"{c} {v:.2f}" for c, v in ratios.items())
        )
    dmax = [c for c in CASES[:4] if c in kc]
    if len(dmax) >= 2:
        seq = ", ".join(
            f"{c.split('-')[-1]} (D_32 {ok[c]['d32'] * 1e4:.2f}) {kc[c]:.3f}" for c in dmax
        )
        mono = all(kc[a] < kc[b] for a, b in itertools.pairwise(dmax))
        out.append(
            f"smaller D_32 at equal D_max charges faster: k_c (σ_∞ fixed, 1/s) {seq}: "
            f"{'monotonic' if mono else 'NOT monotonic'} in D_32"
        )
    dv = [c for c in CASES[5:] if c in kc]
    if len(dv) >= 2:
        vals = [kc[c] for c in dv]
        out.append(
            f"equal D_v gives similar k_c: spread (max − min)/mean = "
            f"{(max(vals) - min(vals)) / (sum(vals) / len(vals)):.1%} over {len(dv)} cases "
            f"(paper: {(0.50 - 0.43) / 0.475:.1%})"
        )
    sig = {
        c: (r.get("sigma_inf"), r.get("sigma_inf_err"))
        for c, r in ok.items()
        if finite(r.get("sigma_inf")) and finite(r.get("k_c_err"))
    }
    if not sig and ok:
        out.append(
            "same σ_∞: not measured (the spans cover < 0.1 time constant of the free "
            "fit, so σ_∞ is not determined; k_c is from the fit with σ_∞ fixed)"
        )
    if sig:
        out.append(
            "same σ_∞ (free fit, µC/m²; analytic 6.13): "
            + ", ".join(
                f"{c} {v * 1e6:.2f} ± {e * 1e6 if finite(e) else float('nan'):.2f}"
                for c, (v, e) in sig.items()
            )
        )
    tau = {c: r.get("t_tau_below_5pct") for c, r in ok.items() if c != "pei2015-sphere"}
    if tau:
        out.append(
            "τ below 5 % within 1 s: first time after the peak with τ < 5 %: "
            + ", ".join(
                f"{c} {v:.2f} s" if finite(v) else f"{c} not reached" for c, v in tau.items()
            )
        )
    if "pei2015-sphere" in kc and "pei2015-dmax-I" in kc:
        out.append(
            f"single sphere faster than particle I: k_c {kc['pei2015-sphere']:.3f} vs "
            f"{kc['pei2015-dmax-I']:.3f} 1/s, ratio "
            f"{kc['pei2015-sphere'] / kc['pei2015-dmax-I']:.2f} (paper 1.28/0.29 = 4.41)"
        )
    return out


def _fmt(x: Any, scale: float = 1.0, fmt: str = ".3f") -> str:
    return format(x * scale, fmt) if finite(x) else "—"


def markdown(rows: list[dict[str, Any]], title: str) -> str:
    """Tables 4 and 5 layout; our value / paper value per column."""
    out = [f"### {title}", ""]
    for table, name in (
        (4, "Table 4 (same D_max = 0.4 mm, and the sphere)"),
        (5, "Table 5 (same D_v = 3.27e-4 m)"),
    ):
        out += [
            f"**{name}**",
            "",
            "| particle | D_32 (1e-4 m) ours / paper | sphericity ours / paper | fill ratio "
            "ours / paper | k_c (1/s) free fit ± se | k_c (1/s) σ_∞ fixed ± se | paper "
            "k_c | σ_∞ (µC/m²) fit ± se | σ_∞ analytic | status |",
            "|---|---|---|---|---|---|---|---|---|---|",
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
                f" | {_fmt(r.get('sigma_inf_analytic'), 1e6, '.2f')} | {status} |"
            )
        out.append("")
    return "\n".join(out)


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
    a = p.parse_args(argv)
    cases = [c for c in a.cases.split(",") if c]
    ov = overrides(
        a.duration, a.stiffness, a.settle_velocity, a.settle_max, a.dump_interval, a.timestep
    )
    ov = [*ov, *a.extra]
    settings = (
        f"{a.duration:g} s, E×{a.stiffness if a.stiffness is not None else 1e-3:g}, "
        f"dt {a.timestep or '0.15 rayleigh'}, "
        f"settle to {a.settle_velocity if a.settle_velocity is not None else 1e-6:g} m/s"
    )
    if a.estimate or a.dry_run:
        total = 0.0
        for c in cases:
            est, info = estimate(c, ov)
            total += est
            print(
                f"{c:<18} {info['natoms']:>5} spheres, dt {info['timestep']:.3g} s, "
                f"{info['rotate_steps']:>8} rotation steps, fill {info['fill_ratio']:.3f}: "
                f"estimated {est / 60:6.1f} min on one rank"
            )
        print(f"total {total / 3600:.2f} core-hours ({settings})")
        return 0

    def name(c: str) -> str:
        return f"{c}-{a.tag}" if a.tag else c

    pts = [
        Point(name(c), REPO / "cases" / f"{c}.toml", ov, {"case": c}, timeout=a.timeout)
        for c in cases
    ]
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
    finished = []
    for q in pts:
        rd = sweep / q.name
        rec = recs.get(q.name)
        if rec and rec.get("status") == "ok":
            subprocess.run(
                [sys.executable, "-m", "tribodem", "analyse", str(rd), "--quiet"], check=False
            )
            for fig in ("charging", "tau", "charge_maps"):
                src = rd / "analysis" / f"{fig}.png"
                if src.is_file():
                    shutil.copy2(src, figdir / f"{q.name}_{fig}.png")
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
                str(a.out / f"reproduction_compare{'_' + a.tag if a.tag else ''}.png"),
                "--force",
            ],
            capture_output=True,
            text=True,
        )
        (a.out / f"reproduction_compare{'_' + a.tag if a.tag else ''}.txt").write_text(
            res.stdout + res.stderr
        )
        print(res.stdout)
    rows = []
    for c in CASES:
        rd = sweep / name(c)
        rec = recs.get(name(c))
        if rec is None and (rd / "study.json").is_file():
            rec = json.loads((rd / "study.json").read_text())
        est = None
        if c in cases:
            try:
                est = estimate(c, ov)[0]
            except Exception:
                est = None
        rows.append(row(c, rec, rd, settings, est))
    suffix = f"_{a.tag}" if a.tag else ""
    write_csv(rows, a.out / f"reproduction{suffix}.csv", COLUMNS)
    title = f"Reproduction ({settings}{', ' + a.tag if a.tag else ''}); {machine_note()['cpu']}"
    found = findings(rows, sweep, name)
    text = markdown(rows, title) + "\n" + "\n".join(f"- {x}" for x in found) + "\n"
    (a.out / f"reproduction{suffix}.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
