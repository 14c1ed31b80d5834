"""Spheres per particle: N = 1, 2, 4, 8, 16, 32 for one paper shape (issue 8).

Scene (cases/quick.toml): 40 pei2015-dmax-III particles, E × 1e-4 with the impact area
correction, 30 rpm, ``--duration`` s, dt = 0.15 of the Rayleigh time of the smallest
primary sphere (so dt shrinks as the sphere tree refines). N = 1 is one sphere of the
volume-equivalent diameter D_v (what a single-sphere model of the particle would be);
A_sp = A_p / N throughout (docs/model.md#condenser-model).

Measured: the shape error of the sphere union against the polyhedron
(:func:`tribodem.spheretree.report.fit_report`: volume error, IoU, largest outward and
inward deviation relative to D_max), wall time per simulated second, and k_c with σ_∞
fixed. The converged k_c is that of the largest N that ran; the judgement is the rule of
``tribodem advise`` (:func:`tribodem.advise.judge_chart`): the cheapest N is the smallest
whose k_c, and that of every larger N, stays within the tolerance of it (5 %, or twice the
run-to-run scatter of ``noise.json``); a point fails when its k_c leaves the tolerance.

    python benchmarks/study_spheres.py --counts 1,2,4,8,16,32 --duration 1.0
    python benchmarks/study_spheres.py --plot-only
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
from study_common import (
    QUICK,
    Point,
    common_args,
    figure,
    finite,
    kc_tolerance,
    machine_note,
    mark_failures,
    mark_off,
    run_or_collect,
    save_figure,
    write_results,
)

from tribodem.advise import judge_chart
from tribodem.run_layout import load_run_json

COUNTS = (1, 2, 4, 8, 16, 32)
COLUMNS = [
    "point",
    "status",
    "failure",
    "nspheres",
    "volume_error",
    "iou",
    "max_out_rel",
    "max_in_rel",
    "inertia_error",
    "r_min",
    "timestep",
    "natoms",
    "k_c_fixed",
    "k_c_fixed_err",
    "k_c_deviation",
    "k_c",
    "sigma_final",
    "tau_max",
    "tau_final",
    "max_gain",
    "rotate_steps",
    "rotation_wall_s",
    "wall_per_sim_s",
    "sim_cpu_s",
    "machine.cpu",
    "machine.load1",
]


def points(counts: tuple[int, ...], duration: float) -> list[Point]:
    """One point per N (each settles its own bed: the templates differ)."""
    common = [f"run.duration={duration}", "run.dump_interval=0.02", "run.restart_interval=100"]
    return [
        Point(f"n{n}", QUICK, [*common, f"particles.spheres={n}"], {"nspheres": n}, timeout=7200)
        for n in counts
    ]


def shape_error(run_dir: Path) -> dict[str, float]:
    """Fit report of the run's sphere tree against its polyhedron (particles/p1.*)."""
    import trimesh

    from tribodem.mesh.mass import mass_properties
    from tribodem.spheretree.report import fit_report
    from tribodem.spheretree.tree import SphereTree

    m = load_run_json(run_dir)
    kind = m["particle_types"]["1"]
    mesh = trimesh.load_mesh(run_dir / "particles" / "p1.stl", process=True)
    sph = np.loadtxt(run_dir / kind["spheres_file"], ndmin=2)
    mp = mass_properties(mesh.vertices, mesh.faces, 1.0)
    tree = SphereTree(
        centers=sph[:, :3],
        radii=sph[:, 3],
        volume=mp.volume,
        area=float(mesh.area),
        center_of_mass=np.asarray(mp.center_of_mass),
        inertia_per_density=np.asarray(mp.inertia),
        fit="volume",
        n_seeds=0,
        time_s=0.0,
    )
    rep = fit_report(tree, mesh, samples=20000, mc_samples=100_000)
    return {
        "volume_error": rep.volume_error,
        "iou": rep.iou,
        "max_out_rel": rep.max_out_rel,
        "max_in_rel": rep.max_in_rel,
        "inertia_error": rep.inertia_error,
        "r_min": float(sph[:, 3].min()),
    }


def judge(recs: list[dict[str, Any]], tol: float | None = None) -> dict[str, Any]:
    """Converged k_c (largest N that ran) and the cheapest N by the rule of tribodem advise
    (:func:`tribodem.advise.judge_chart`; ``tol`` default :func:`study_common.kc_tolerance`).
    Sets ``k_c_deviation`` and, outside the tolerance, ``judgement`` on the records."""
    tol = kc_tolerance() if tol is None else tol
    pts = [{"n": r["nspheres"], "k_c": r.get("k_c_fixed"), "status": r.get("status")} for r in recs]
    v = judge_chart(pts, "n", tol)
    if v["reference"] is None:
        return {}
    ok = [r for r in recs if r.get("status") == "ok" and finite(r.get("k_c_fixed"))]
    ref = next(r for r in ok if r["nspheres"] == v["reference"])
    for r in ok:
        r["k_c_deviation"] = r["k_c_fixed"] / ref["k_c_fixed"] - 1
        if r["nspheres"] in v["off"]:
            r["judgement"] = f"k_c {r['k_c_deviation']:+.0%}"
    return {"reference_n": v["reference"], "k_c_reference": ref["k_c_fixed"], **v}


def plot(recs: list[dict[str, Any]], out: Path) -> None:
    """Shape error, cost and k_c against N."""
    rows = sorted(recs, key=lambda r: r["nspheres"])
    ok = [r for r in rows if r.get("status") == "ok"]
    fig, axs = figure(3)
    n = [r["nspheres"] for r in rows if finite(r.get("volume_error"))]
    axs[0].plot(
        n,
        [abs(r["volume_error"]) for r in rows if finite(r.get("volume_error"))],
        "o-",
        label="|V_union − V_p| / V_p",
    )
    axs[0].plot(n, [1 - r["iou"] for r in rows if finite(r.get("iou"))], "s--", label="1 − IoU")
    axs[0].plot(
        n,
        [r["max_in_rel"] for r in rows if finite(r.get("max_in_rel"))],
        "^:",
        label="largest inward deviation / D_max",
    )
    axs[0].plot(
        n,
        [r["max_out_rel"] for r in rows if finite(r.get("max_out_rel"))],
        "v:",
        label="largest outward deviation / D_max",
    )
    axs[0].set(
        xscale="log",
        yscale="log",
        xlabel="spheres per particle N",
        ylabel="shape error [-]",
        title="sphere union vs polyhedron",
    )
    axs[1].plot(
        [r["nspheres"] for r in ok],
        [r.get("wall_per_sim_s") for r in ok],
        "o-",
        label="wall s per simulated s (one rank)",
    )
    axs[1].set(xscale="log", yscale="log", xlabel="N", title="cost")
    kc = [r for r in ok if finite(r.get("k_c_fixed"))]
    axs[2].errorbar(
        [r["nspheres"] for r in kc],
        [r["k_c_fixed"] for r in kc],
        yerr=[r.get("k_c_fixed_err") or 0 for r in kc],
        fmt="o-",
        label="k_c (σ_∞ fixed)",
    )
    v = judge(recs, kc_tolerance(out.parent))
    if v:
        k0, tol = v["k_c_reference"], v["tolerance"]
        axs[2].axhspan(
            k0 * (1 - tol),
            k0 * (1 + tol),
            color="0.9",
            label=f"±{tol:.0%} of N = {v['reference_n']}",
        )
    for r in kc:
        if r.get("judgement"):
            mark_off(axs[2], r["nspheres"], r["k_c_fixed"])
    failed = [r for r in rows if r.get("status") != "ok"]
    for a in axs[:2]:
        for r in failed:
            a.axvline(r["nspheres"], color="tab:red", ls=":", lw=0.8)
    mark_failures(
        axs[2], [r["nspheres"] for r in failed], 0.97, [str(r.get("failure")) for r in failed]
    )
    axs[2].set(xscale="log", xlabel="N", ylabel="k_c [1/s]", title="charging rate")
    for a in axs:
        a.legend(fontsize=7)
    m = (recs or [{}])[0].get("machine", machine_note())
    dur = ok[0]["duration"] if ok else "?"
    save_figure(
        fig,
        out,
        f"spheres per particle (40 × pei2015-dmax-III, E×1e-4 + impact correction, "
        f"{dur} s at 30 rpm, dt = 0.15 t_R); {m.get('cpu')}",
    )


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--counts", default=",".join(str(n) for n in COUNTS))
    p.add_argument("--duration", type=float, default=1.0, help="rotation span [s] (1.0)")
    a = p.parse_args(argv)
    pts = points(tuple(int(x) for x in a.counts.split(",")), a.duration)
    sweep = a.runs / "spheres"
    recs = run_or_collect(a, pts, sweep, every=True)
    if recs is None:
        return 0
    for r in recs:
        if not finite(r.get("volume_error")) and (sweep / r["point"] / "run.json").is_file():
            try:
                r.update(shape_error(sweep / r["point"]))
                (sweep / r["point"] / "study.json").write_text(json.dumps(r, indent=2, default=str))
            except Exception as exc:
                r["shape_error_failure"] = str(exc)
    recs.sort(key=lambda r: r["nspheres"])
    verdict = judge(recs, kc_tolerance(a.out))
    write_results(a.out, "spheres", recs, COLUMNS, {"scene": "cases/quick.toml", **verdict}, plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
