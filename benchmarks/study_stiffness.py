"""Stiffness sweep: E × 1 … 1e-4, with and without the real-modulus area correction (issue 8).

Scene (cases/quick.toml): 40 pei2015-dmax-III particles, 8 primary spheres, the paper's
drum at 30 rpm, dt = 0.15 of the Rayleigh time at the DEM modulus (so the cost per
simulated second grows as scale^(-1/2)). For each stiffness scale the bed is settled
once (``stiffness_correction = impact``) and the other corrections restart from it
(charging plays no part in settling). A bed settled soft cannot be restarted stiffer
(docs/liggghts.md), so every scale settles its own bed.

Corrections (docs/fix_tribocharge.md): ``none`` (the simulated contact area, inflated as
scale^(-2/5) for an impact, scale^(-2/3) for an enduring contact), ``impact``
(× scale^(2/5)) and ``quasistatic`` (× scale^(2/3)).

Measured: k_c with σ_∞ fixed, over the full span and refitted over a common span
(``--common-span``) so that the short stiff runs compare with the long soft ones; σ_p at
the end; wall time per simulated second. The judgement is the rule of ``tribodem advise``
(:func:`tribodem.advise.judge_chart`): per correction, the softest scale whose k_c, and
that of every stiffer scale, stays within the tolerance (5 %, or twice the run-to-run
scatter of ``noise.json``) of the stiffest point that ran (the converged value); a point
fails when its k_c leaves the tolerance.

    python benchmarks/study_stiffness.py --scales 1e-4,1e-3,1e-2 --duration 1.0
    python benchmarks/study_stiffness.py --scales 1e-1 --duration 0.1   # short stiff point
    python benchmarks/study_stiffness.py --plot-only
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from study_common import (
    QUICK,
    QUICK_SPHERES,
    Point,
    add_extra,
    common_args,
    figure,
    finite,
    kc_tolerance,
    machine_note,
    mark_off,
    refit,
    run_or_collect,
    save_figure,
    write_results,
)

from tribodem.advise import judge_chart

SCALES = (1e-4, 1e-3, 1e-2, 1e-1, 1.0)
CORRECTIONS = ("impact", "none", "quasistatic", "hybrid")
COLUMNS = [
    "point",
    "status",
    "failure",
    "stiffness_scale",
    "correction",
    "duration",
    "timestep",
    "k_c_fixed",
    "k_c_fixed_err",
    "k_c_common",
    "k_c_common_err",
    "common_span",
    "k_c",
    "k_c_err",
    "sigma_inf",
    "sigma_inf_err",
    "sigma_final",
    "max_gain",
    "overshoots",
    "wall_collisions",
    "pair_collisions",
    "rotate_steps",
    "rotation_wall_s",
    "wall_per_sim_s",
    "sim_cpu_s",
    "machine.cpu",
    "machine.load1",
]


def points(
    scales: tuple[float, ...],
    duration: float,
    corrections: tuple[str, ...] = CORRECTIONS,
    durations: dict[float, float] | None = None,
) -> list[Point]:
    """One settled bed per scale (impact); the other corrections restart from it."""
    pts = []
    for s in scales:
        span = (durations or {}).get(s, duration)
        base = f"s{s:g}_impact"
        common = [
            f"run.stiffness_scale={s:g}",
            f"run.duration={span}",
            f"run.dump_interval={min(0.02, span / 10):g}",
            "run.restart_interval=100",
        ]
        for c in ("impact", *[c for c in corrections if c != "impact"]):
            pts.append(
                Point(
                    f"s{s:g}_{c}",
                    QUICK,
                    [*common, f"charge.stiffness_correction={c}"],
                    {"stiffness_scale": s, "correction": c},
                    settle_from=None if c == "impact" else base,
                    timeout=7200,
                    pin_spheres=QUICK_SPHERES,
                )
            )
    return pts


def add_common(recs: list[dict[str, Any]], runs: Path, span: float | None) -> float | None:
    """Refit every finished point over the shortest span of them all (or ``span``)."""
    ok = [r for r in recs if r.get("status") == "ok" and finite(r.get("t_span"))]
    if not ok:
        return None
    common = span or min(r["t_span"] for r in ok)
    for r in ok:
        f = refit(runs / r["point"], common, r.get("sigma_inf_analytic"))
        r["k_c_common"], r["k_c_common_err"], r["common_span"] = f["k_c"], f["k_c_err"], common
    return common


def judge(recs: list[dict[str, Any]], tol: float | None = None) -> dict[str, Any]:
    """Per correction: the reference (stiffest finished) k_c over the common span and the
    softest sound scale by the rule of tribodem advise (:func:`tribodem.advise.judge_chart`;
    ``tol`` default :func:`study_common.kc_tolerance`). Sets ``k_c_deviation`` and, outside
    the tolerance, ``judgement`` on the records."""
    tol = kc_tolerance() if tol is None else tol
    out: dict[str, Any] = {}
    for c in CORRECTIONS:
        rows = [
            r
            for r in recs
            if r.get("correction") == c and r.get("status") == "ok" and finite(r.get("k_c_common"))
        ]
        if not rows:
            continue
        pts = [{"scale": r["stiffness_scale"], "k_c": r["k_c_common"]} for r in rows]
        v = judge_chart(pts, "scale", tol)
        ref = next(r for r in rows if r["stiffness_scale"] == v["reference"])
        for r in rows:
            r["k_c_deviation"] = dev = r["k_c_common"] / ref["k_c_common"] - 1
            if r["stiffness_scale"] in v["off"]:
                r["judgement"] = f"k_c {dev:+.0%} vs E×{ref['stiffness_scale']:g}"
        out[c] = {"reference_scale": v["reference"], "k_c_reference": ref["k_c_common"], **v}
    return out


def plot(recs: list[dict[str, Any]], out: Path) -> None:
    """k_c (common span), collision counts, cost and largest gain against the scale."""
    fig, axs = figure(3)
    styles = {"impact": "o-", "none": "s--", "quasistatic": "^:", "hybrid": "d-."}
    for c in CORRECTIONS:
        rows = sorted(
            (r for r in recs if r.get("correction") == c and r.get("status") == "ok"),
            key=lambda r: r["stiffness_scale"],
        )
        if not rows:
            continue
        x = [r["stiffness_scale"] for r in rows]
        axs[0].errorbar(
            x,
            [r.get("k_c_common") for r in rows],
            yerr=[r.get("k_c_common_err") or 0 for r in rows],
            fmt=styles[c],
            label=f"correction {c}",
        )
        axs[2].plot(x, [r.get("max_gain") for r in rows], styles[c], label=f"largest g, {c}")
        if c == "impact":
            n = [(r.get("natoms") or 320) * r["duration"] for r in rows]
            axs[1].plot(
                x,
                [r.get("wall_collisions", 0) / m for r, m in zip(rows, n, strict=True)],
                "o-",
                label="sphere-wall collisions per sphere per s",
            )
            axs[1].plot(
                x,
                [r.get("pair_collisions", 0) / m for r, m in zip(rows, n, strict=True)],
                "s--",
                label="sphere-sphere collisions per sphere per s",
            )
            ax2 = axs[1].twinx()
            ax2.plot(x, [r.get("wall_per_sim_s") for r in rows], "k^:", label="wall s / sim s")
            ax2.set_yscale("log")
            ax2.set_ylabel("wall s per simulated s (one rank)")
        for r in rows:
            if r.get("judgement"):
                mark_off(axs[0], r["stiffness_scale"], r["k_c_common"])
    span = next((r.get("common_span") for r in recs if r.get("common_span")), None)
    axs[0].set(
        xscale="log",
        yscale="log",
        xlabel="stiffness scale E_DEM / E",
        ylabel="k_c [1/s]",
        title=f"k_c, σ_∞ fixed, first {span:.3g} s" if span else "k_c",
    )
    axs[1].set(
        xscale="log",
        xlabel="stiffness scale",
        ylabel="collisions per sphere per s",
        title="collision counts (impact runs)",
    )
    axs[2].axhline(1, color="tab:orange", lw=0.8, ls="--")
    axs[2].axhline(2, color="tab:red", lw=0.8, ls="--")
    axs[2].set(
        xscale="log",
        yscale="log",
        xlabel="stiffness scale",
        ylabel="largest g",
        title="per-transfer gain (g > 1, 2 dashed)",
    )
    for r in recs:
        if r.get("status") != "ok":
            for a in axs:
                a.axvline(r["stiffness_scale"], color="tab:red", lw=0.8, ls=":")
    for a in axs:
        a.legend(fontsize=7)
    m = (recs or [{}])[0].get("machine", machine_note())
    extra = (recs or [{}])[0].get("extra")
    save_figure(
        fig,
        out,
        "stiffness sweep (40 × pei2015-dmax-III, 8 spheres, 30 rpm, dt = 0.15 t_R"
        f"{'; ' + extra if extra else ''}; ✗: "
        f"k_c off by > {kc_tolerance(out.parent):.0%} of the stiffest run); {m.get('cpu')}",
    )


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--scales", default="1e-4,1e-3,1e-2", help="stiffness scales, comma separated")
    p.add_argument(
        "--corrections",
        default="impact,none,quasistatic",
        help="area corrections, comma separated (also: hybrid, meaningful with rolling renewal)",
    )
    p.add_argument("--duration", type=float, default=1.0, help="rotation span [s] (1.0)")
    p.add_argument(
        "--common-span",
        type=float,
        default=None,
        help="span of the common refit [s] (default: shortest finished run)",
    )
    a = p.parse_args(argv)
    scales = tuple(float(s) for s in a.scales.split(","))
    corr = tuple(a.corrections.split(","))
    pts = add_extra(points(scales, a.duration, corr), a.extra)
    sweep = a.runs / "stiffness"
    # every finished point of the sweep (other scales/durations from earlier calls too)
    recs = run_or_collect(a, pts, sweep, every=True)
    if recs is None:
        return 0
    recs.sort(key=lambda r: (r.get("correction", ""), r.get("stiffness_scale", 0)))
    common = add_common(recs, sweep, a.common_span)
    verdict = judge(recs, kc_tolerance(a.out))
    summary = {"scene": "cases/quick.toml", "common_span": common, "verdict": verdict}
    write_results(a.out, "stiffness", recs, COLUMNS, summary, plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
