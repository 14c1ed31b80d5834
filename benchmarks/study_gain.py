"""Charging-gain sweep: raise k_s until the per-transfer gain g exceeds 1 and 2 (issue 8).

Scene (cases/quick.toml): 40 pei2015-dmax-III particles, 8 primary spheres, E × 1e-4
with the impact area correction, the paper's drum at 30 rpm, ``--duration`` s of
rotation. All points restart from one settled bed (the k_s = 0.02 point), so only the
charge model differs. Per transfer the charge moves the fraction
g = k_s S_m ξ z / (ε0 A_sp) of the way to equilibrium (docs/model.md#condenser-model): g ∝ k_s, so
``f_tribo[5]`` (largest g so far) scales with the factor; g > 1 overshoots, g > 2
diverges.

Measured per point: k_c (free fit and with σ_∞ fixed at ε0 ΔW/(ξ z)), fitted σ_∞, the
final σ_p, the largest g, the number of g > 1 transfers, wall time. While every g < 1,
k_c ∝ k_s and σ_∞ stays at the analytic value; the chart marks where that fails.

    python benchmarks/study_gain.py                 # run + chart (docs/results/gain.*)
    python benchmarks/study_gain.py --plot-only     # redraw from finished runs
"""

from __future__ import annotations

import sys
from pathlib import Path

from study_common import (
    QUICK,
    QUICK_SPHERES,
    Point,
    common_args,
    figure,
    finite,
    machine_note,
    run_or_collect,
    save_figure,
    write_results,
)

from tribodem.advise import KC_TOLERANCE, percent

K_S_PAPER = 0.02
"""The paper's accelerated k_s [C m⁻² V⁻¹]."""
FACTORS = (0.25, 1.0, 2.0, 4.0, 6.0, 8.0, 12.0, 16.0, 32.0)
"""k_s / 0.02 of the points."""
COLUMNS = [
    "point",
    "status",
    "failure",
    "k_s_factor",
    "k_s",
    "max_gain",
    "overshoots",
    "wall_collisions",
    "pair_collisions",
    "k_c",
    "k_c_err",
    "sigma_inf",
    "sigma_inf_err",
    "k_c_fixed",
    "k_c_fixed_err",
    "r2_fixed",
    "sigma_final",
    "sigma_inf_analytic",
    "t_span",
    "duration",
    "natoms",
    "timestep",
    "rotation_wall_s",
    "wall_per_sim_s",
    "sim_cpu_s",
    "machine.cpu",
    "machine.load1",
]


def points(duration: float, factors: tuple[float, ...] = FACTORS) -> list[Point]:
    """A settling point (20 ms of rotation, not charted), then one point per k_s factor,
    each restarted from that settled bed so that every point sees the same bed."""
    common = ["run.dump_interval=0.02", "run.restart_interval=10"]
    pts = [
        Point(
            "settle",
            QUICK,
            [*common, "run.duration=0.02"],
            {"role": "settle"},
            timeout=3600,
            pin_spheres=QUICK_SPHERES,
        )
    ]
    for f in factors:
        pts.append(
            Point(
                f"ks{f:g}",
                QUICK,
                [*common, f"run.duration={duration}", f"charge.k_s={K_S_PAPER * f:.6g}"],
                {"k_s_factor": f},
                settle_from="settle",
                timeout=3600,
            )
        )
    return pts


def failure_points(recs: list[dict]) -> dict[str, float | None]:
    """Smallest k_s factor where each criterion fails.

    ``gain_above_1`` / ``gain_above_2``: largest g over 1 (overshoot) / 2 (divergence);
    ``not_proportional``: k_c (σ_∞ fixed) / k_s more than
    :data:`tribodem.advise.KC_TOLERANCE` (5 %) below that of the smallest k_s (the linear
    regime g ≪ 1); ``bed_overshoot``: σ_p at the end more than that above the analytic σ_∞.
    """
    ok = sorted((r for r in recs if r.get("status") == "ok"), key=lambda r: r["k_s_factor"])

    def first(pred) -> float | None:
        return next((r["k_s_factor"] for r in ok if pred(r)), None)

    lin = next((r for r in ok if finite(r.get("k_c_fixed"))), None)
    slope = lin["k_c_fixed"] / lin["k_s"] if lin else None
    return {
        "gain_above_1": first(lambda r: finite(r.get("max_gain")) and r["max_gain"] > 1),
        "gain_above_2": first(lambda r: finite(r.get("max_gain")) and r["max_gain"] > 2),
        "not_proportional": first(
            lambda r: (
                slope is not None
                and finite(r.get("k_c_fixed"))
                and r["k_c_fixed"] / (slope * r["k_s"]) < 1 - KC_TOLERANCE
            )
        ),
        "bed_overshoot": first(
            lambda r: (
                finite(r.get("sigma_final"))
                and r["sigma_final"] > (1 + KC_TOLERANCE) * r["sigma_inf_analytic"]
            )
        ),
    }


def plot(recs: list[dict], out: Path) -> None:
    """Three panels against k_s: k_c (with the k_c ∝ k_s line), σ, largest gain."""
    ok = sorted((r for r in recs if r.get("status") == "ok"), key=lambda r: r["k_s"])
    bad = [r for r in recs if r.get("status") != "ok"]
    if not ok:
        print("gain: no finished point to plot")
        return
    fig, axs = figure(3)
    ks = [r["k_s"] for r in ok]
    base = next((r for r in ok if r["k_s_factor"] == 1.0), None)
    ax = axs[0]
    ax.errorbar(
        ks,
        [r.get("k_c_fixed") for r in ok],
        yerr=[r.get("k_c_fixed_err") or 0 for r in ok],
        fmt="o-",
        label="k_c, σ_∞ fixed at ε0ΔW/(ξz)",
    )
    free = [r for r in ok if r.get("fit_ok") and finite(r.get("k_c"))]
    ax.errorbar(
        [r["k_s"] for r in free],
        [r["k_c"] for r in free],
        yerr=[r.get("k_c_err") or 0 for r in free],
        fmt="s--",
        label="k_c, free fit",
    )
    lin = next((r for r in ok if finite(r.get("k_c_fixed"))), None)
    if lin:
        xs = [min(ks), max(ks)]
        ax.plot(
            xs,
            [lin["k_c_fixed"] * x / lin["k_s"] for x in xs],
            "k:",
            lw=1,
            label=f"k_c ∝ k_s (through k_s = {lin['k_s']:g})",
        )
    del base
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="k_s [C m⁻² V⁻¹]",
        ylabel="k_c [1/s]",
        title="charging rate",
    )
    ax = axs[1]
    s_an = next(
        (r["sigma_inf_analytic"] for r in ok if finite(r.get("sigma_inf_analytic"))), 6.13e-6
    )
    ax.plot(ks, [r["sigma_final"] / s_an for r in ok], "o-", label="σ_p at the end / σ_∞ analytic")
    ax.errorbar(
        [r["k_s"] for r in free],
        [r["sigma_inf"] / s_an for r in free],
        yerr=[(r.get("sigma_inf_err") or 0) / s_an for r in free],
        fmt="s--",
        label="fitted σ_∞ / analytic",
    )
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhspan(0.95, 1.05, color="0.9")
    ax.set(xscale="log", xlabel="k_s [C m⁻² V⁻¹]", ylabel="ratio [-]", title="equilibrium density")
    ax = axs[2]
    ax.plot(ks, [r.get("max_gain") for r in ok], "o-", label="largest g (f_tribo[5])")
    ax.axhline(1, color="tab:orange", ls="--", lw=1, label="g = 1: overshoot")
    ax.axhline(2, color="tab:red", ls="--", lw=1, label="g = 2: divergence")
    ax2 = ax.twinx()
    frac = [
        (r.get("overshoots") or 0)
        / max(1.0, (r.get("wall_collisions") or 0) + (r.get("pair_collisions") or 0))
        for r in ok
    ]
    ax2.plot(ks, frac, "x:", color="tab:purple")
    ax2.set_ylabel("transfers with g > 1 / collisions", color="tab:purple")
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="k_s [C m⁻² V⁻¹]",
        ylabel="largest g [-]",
        title="per-transfer gain",
    )
    fails = failure_points(recs)
    for a in axs:
        for key, color, txt in (
            ("gain_above_1", "tab:orange", "g>1"),
            ("gain_above_2", "tab:red", "g>2"),
            ("not_proportional", "tab:green", f"k_c ∝ k_s −{percent(KC_TOLERANCE)}"),
        ):
            f = fails.get(key)
            if f is not None:
                a.axvline(K_S_PAPER * f, color=color, lw=0.8, ls=":")
                a.annotate(
                    f"fails: {txt}",
                    xy=(K_S_PAPER * f, 0.02),
                    xycoords=("data", "axes fraction"),
                    rotation=90,
                    fontsize=7,
                    color=color,
                    ha="right",
                    va="bottom",
                )
        for r in bad:
            a.axvline(r.get("k_s") or K_S_PAPER * r.get("k_s_factor", 1), color="tab:red", lw=1.5)
        a.legend(fontsize=7, loc="best")
    m = (ok or recs or [{}])[0].get("machine", machine_note())
    save_figure(
        fig,
        out,
        f"k_s sweep: 40 × pei2015-dmax-III (8 spheres), E×1e-4 + impact area "
        f"correction, {ok[0]['duration'] if ok else '?'} s at 30 rpm; {m.get('cpu')}",
    )


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1.0, help="rotation span [s] (1.0)")
    p.add_argument(
        "--factors",
        type=str,
        default=",".join(f"{f:g}" for f in FACTORS),
        help="k_s / 0.02 values, comma separated",
    )
    a = p.parse_args(argv)
    factors = tuple(float(x) for x in a.factors.split(","))
    pts = points(a.duration, factors)
    sweep = a.runs / "gain"
    recs = run_or_collect(a, pts, sweep)
    if recs is None:
        return 0
    recs = [r for r in recs if r.get("role") != "settle"]
    summary = {
        "scene": "cases/quick.toml",
        "duration": a.duration,
        "k_s_paper": K_S_PAPER,
        "failure_factor": failure_points(recs),
        "max_gain_per_k_s": _gain_slope(recs),
    }
    write_results(a.out, "gain", recs, COLUMNS, summary, plot)
    return 0


def _gain_slope(recs: list[dict]) -> float | None:
    """Median of largest-g / k_s over the finished points [1/(C m⁻² V⁻¹)]."""
    vals = sorted(
        r["max_gain"] / r["k_s"]
        for r in recs
        if r.get("status") == "ok" and finite(r.get("max_gain")) and r.get("k_s")
    )
    return vals[len(vals) // 2] if vals else None


if __name__ == "__main__":
    sys.exit(main())
