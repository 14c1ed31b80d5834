"""Spheres per particle: N = 1, 2, 4, 8, 16, 32 for one paper shape (issue 8).

Scene (cases/quick.toml): 40 pei2015-dmax-III particles, E × 1e-4 with the impact area
correction, 30 rpm, ``--duration`` s, dt = 0.15 of the Rayleigh time of the smallest
primary sphere (so dt shrinks as the sphere tree refines). N = 1 is one sphere of the
volume-equivalent diameter D_v (what a single-sphere model of the particle would be);
A_sp = A_p / N throughout (docs/model.md#condenser-model).

Measured: the shape error of the sphere union against the polyhedron
(:func:`tribodem.spheretree.report.fit_report`: volume error, IoU, largest outward and
inward deviation relative to D_max), wall time per simulated second, and k_c with σ_∞
fixed. The converged k_c is that of the largest N that ran; a point fails when its k_c
leaves ±5 % of it.

    python benchmarks/study_spheres.py --counts 1,2,4,8,16,32 --duration 1.0
    python benchmarks/study_spheres.py --plot-only
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from study_common import (
    QUICK,
    Point,
    common_args,
    finite,
    machine_note,
    mark_failures,
    mark_off,
    run_points,
    write_csv,
)

COUNTS = (1, 2, 4, 8, 16, 32)
KC_TOLERANCE = 0.05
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

    m = json.loads((run_dir / "run.json").read_text())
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


def judge(recs: list[dict[str, Any]]) -> dict[str, Any]:
    """Converged k_c (largest N that ran) and the N within ±5 % of it."""
    ok = sorted(
        (r for r in recs if r.get("status") == "ok" and finite(r.get("k_c_fixed"))),
        key=lambda r: r["nspheres"],
    )
    if not ok:
        return {}
    ref = ok[-1]
    good = []
    for r in ok:
        r["k_c_deviation"] = r["k_c_fixed"] / ref["k_c_fixed"] - 1
        if abs(r["k_c_deviation"]) <= KC_TOLERANCE:
            good.append(r["nspheres"])
        else:
            r["judgement"] = f"k_c {r['k_c_deviation']:+.0%}"
    return {
        "reference_n": ref["nspheres"],
        "k_c_reference": ref["k_c_fixed"],
        "within_5pct": good,
        "cheapest_within_5pct": min(good) if good else None,
    }


def plot(recs: list[dict[str, Any]], out: Path) -> None:
    """Shape error, cost and k_c against N."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sorted(recs, key=lambda r: r["nspheres"])
    ok = [r for r in rows if r.get("status") == "ok"]
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.2))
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
    v = judge(recs)
    if v:
        k0 = v["k_c_reference"]
        axs[2].axhspan(
            k0 * (1 - KC_TOLERANCE),
            k0 * (1 + KC_TOLERANCE),
            color="0.9",
            label=f"±5 % of N = {v['reference_n']}",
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
    fig.suptitle(
        f"spheres per particle (40 × pei2015-dmax-III, E×1e-4 + impact correction, "
        f"{dur} s at 30 rpm, dt = 0.15 t_R); {m.get('cpu')}",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--counts", default=",".join(str(n) for n in COUNTS))
    p.add_argument("--duration", type=float, default=1.0, help="rotation span [s] (1.0)")
    a = p.parse_args(argv)
    pts = points(tuple(int(x) for x in a.counts.split(",")), a.duration)
    sweep = a.runs / "spheres"
    if a.dry_run:
        for q in pts:
            print(q.name, q.overrides)
        return 0
    recs = [] if a.plot_only else run_points(pts, sweep, a.engine, a.jobs, a.force)
    seen = {r["point"] for r in recs}
    for d in sorted(sweep.glob("*/study.json")) if sweep.is_dir() else []:
        r = json.loads(d.read_text())
        if r["point"] not in seen:
            recs.append(r)
    for r in recs:
        if not finite(r.get("volume_error")) and (sweep / r["point"] / "run.json").is_file():
            try:
                r.update(shape_error(sweep / r["point"]))
                (sweep / r["point"] / "study.json").write_text(json.dumps(r, indent=2, default=str))
            except Exception as exc:
                r["shape_error_failure"] = str(exc)
    verdict = judge(recs)
    a.out.mkdir(parents=True, exist_ok=True)
    write_csv(sorted(recs, key=lambda r: r["nspheres"]), a.out / "spheres.csv", COLUMNS)
    (a.out / "spheres.json").write_text(
        json.dumps(
            {
                "scene": "cases/quick.toml",
                **verdict,
                "k_c_tolerance": KC_TOLERANCE,
                "machine": machine_note(),
            },
            indent=2,
        )
        + "\n"
    )
    plot(recs, a.out / "spheres.png")
    print(f"wrote {a.out}/spheres.csv, spheres.png, spheres.json: {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
