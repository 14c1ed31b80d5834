"""Accuracy against cost of multi-sphere fits: tribodem vs clump-python vs multisphere.

For every paper-shape preset (``tribodem.mesh.shapes.PRESETS``) and N = 1, 2, 4,
8, 16, 32 this fits N spheres with

- tribodem ``volume`` (default) and ``cover`` fits (``build_sphere_tree``),
- clump-python 0.3: Euclidean distance transform (EDT), Favier, and
  Ferellec-McDowell (FM; no N parameter: a sweep of its ``dmin``, fed in mm),
- multisphere 1.1 (MSS, ``multisphere_from_mesh(max_spheres=N)``),

and scores every result with the same independent ``fit_report`` (exact boolean
union volume, IoU, coverage, deviations, inertia). Peers get the mesh centred on
its bounding box, and their sphere sets are then shifted by the translation that
maximises their sampled IoU (their outputs live in voxel-grid frames): a
favourable treatment. Writes ``OUT/bench_spheretree.csv`` and two PNG charts
(IoU against N, IoU against build time). One core (OPENBLAS_NUM_THREADS=1).

Usage::

    pip install -e '.[bench]'
    python benchmarks/bench_spheretree.py --out docs/spheretree [--presets a,b] [--n 1,2,4,8]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import contextlib
import csv
import io
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.optimize import minimize
from study_common import figure, save_figure

from tribodem.mesh.mass import mass_properties
from tribodem.mesh.shapes import PRESETS, make_shape
from tribodem.spheretree import SphereTree, build_sphere_tree, fit_report
from tribodem.spheretree._geometry import inside_mesh, sphere_union_depth

TITLE = "multi-sphere fits of the paper shapes: tribodem vs clump-python vs multisphere"
"""Title of the two charts."""
FIELDS = [
    "preset",
    "method",
    "n_requested",
    "n",
    "iou",
    "volume_error",
    "coverage",
    "max_out_rel",
    "max_in_rel",
    "inertia_error",
    "time_s",
    "cpu_s",
]


def tree_from(mesh, centers, radii, label, wall, cpu) -> SphereTree:
    mp = mass_properties(mesh.vertices, mesh.faces)
    return SphereTree(
        np.asarray(centers, float).reshape(-1, 3) - mp.center_of_mass,
        np.asarray(radii, float).ravel(),
        mp.volume,
        float(mesh.area),
        mp.center_of_mass,
        mp.inertia,
        label,
        0,
        wall,
        {"cpu_s": cpu},
    )


def align(mesh, centers, radii, rng) -> np.ndarray:
    """Translation of the sphere set that maximises its sampled IoU with the mesh."""
    lo, hi = mesh.bounds
    x = lo + rng.random((20000, 3)) * (hi - lo)
    in_p = inside_mesh(x, mesh.triangles)

    def neg_iou(t):
        in_u = sphere_union_depth(x, centers + t, radii) >= 0
        return -(in_u & in_p).sum() / max(1, (in_u | in_p).sum())

    scale = float(np.ptp(mesh.vertices, axis=0).max())
    res = minimize(
        neg_iou,
        np.zeros(3),
        method="Nelder-Mead",
        options={
            "initial_simplex": np.vstack([np.zeros(3), 0.05 * scale * np.eye(3)]),
            "xatol": 1e-4 * scale,
            "maxiter": 200,
        },
    )
    return centers + (res.x if res.fun < neg_iou(np.zeros(3)) else 0.0)


def run_peer(name, mesh, stl_m, stl_mm, n):
    """(centers [m], radii [m]) from one peer method (its own frame; NaN radii dropped)."""
    quiet = contextlib.redirect_stdout(io.StringIO())
    with warnings.catch_warnings(), quiet:
        warnings.simplefilter("ignore")
        if name == "clump-EDT":
            from CLUMP import GenerateClump_Euclidean_3D

            _, c = GenerateClump_Euclidean_3D(inputGeom=stl_mm, N=n, rMin=0, div=60, overlap=0.6)
            pos, rad = np.asarray(c.positions) * 1e-3, np.asarray(c.radii).ravel() * 1e-3
        elif name == "clump-Favier":
            from CLUMP import GenerateClump_Favier

            _, c = GenerateClump_Favier(inputGeom=stl_mm, N=n, chooseDistance="min")
            pos, rad = np.asarray(c.positions) * 1e-3, np.asarray(c.radii).ravel() * 1e-3
        elif name.startswith("clump-FM"):
            from CLUMP import GenerateClump_Ferellec_McDowell

            dmin = float(name.split("=")[1])  # mm: millimetre input avoids NaN radii
            _, c = GenerateClump_Ferellec_McDowell(
                inputGeom=stl_mm, dmin=dmin, rmin=0.005, rstep=0.002, pmax=1.0, seed=5
            )
            pos, rad = np.asarray(c.positions) * 1e-3, np.asarray(c.radii).ravel() * 1e-3
        elif name == "multisphere-MSS":
            import multisphere

            sp = multisphere.multisphere_from_mesh(
                mesh.copy().apply_scale(1e3), div=60, max_spheres=n
            )
            pos, rad = np.asarray(sp.centers) * 1e-3, np.asarray(sp.radii) * 1e-3
        else:
            raise KeyError(name)
    good = np.isfinite(rad) & (rad > 0) & np.all(np.isfinite(pos), axis=1)
    return pos[good], rad[good]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="benchmarks/out")
    # pei2015-dv-III is pei2015-dmax-III (the same particle): skipped by default
    ap.add_argument("--presets", default=",".join(p for p in PRESETS if p != "pei2015-dv-III"))
    ap.add_argument("--n", default="1,2,4,8,16,32")
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--from-csv", help="only redraw the charts and print the tables of this CSV")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.from_csv:
        rows = read_csv(Path(args.from_csv))
        plot(rows, out)
        print(tables(rows))
        return
    ns = [int(v) for v in args.n.split(",")]
    rng = np.random.default_rng(7)
    rows = []
    csv_path = out / "bench_spheretree.csv"
    tmp = Path(tempfile.mkdtemp())
    for preset in args.presets.split(","):
        mesh = make_shape(preset, seed=0)
        mesh.apply_translation(-mesh.bounds.mean(axis=0))
        stl_m, stl_mm = tmp / f"{preset}.stl", tmp / f"{preset}_mm.stl"
        mesh.export(stl_m)
        mesh.copy().apply_scale(1e3).export(stl_mm)
        jobs = [(m, n) for n in ns for m in ("tribodem-volume", "tribodem-cover")]
        if not args.no_peers:
            jobs += [(m, n) for n in ns for m in ("clump-EDT", "clump-Favier", "multisphere-MSS")]
            jobs += [(f"clump-FM dmin={d}", 0) for d in (0.12, 0.06, 0.03)]
        for method, n in jobs:
            w0, c0 = time.perf_counter(), time.process_time()
            try:
                if method.startswith("tribodem"):
                    tree = build_sphere_tree(mesh, n, fit=method.split("-")[1])
                else:
                    pos, rad = run_peer(method, mesh, str(stl_m), str(stl_mm), n)
                    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
                    if len(rad) == 0:
                        raise RuntimeError("no valid sphere")
                    tree = tree_from(mesh, align(mesh, pos, rad, rng), rad, method, wall, cpu)
                cpu = tree.params.get("cpu_s", time.process_time() - c0)
                rep = fit_report(tree, mesh, samples=6000, mc_samples=10000)
            except Exception as exc:  # a peer failing is a result, not a crash
                print(f"{preset:16s} {method:20s} n={n:2d} FAILED: {exc}", flush=True)
                continue
            row = {
                "preset": preset,
                "method": method.split(" ")[0],
                "n_requested": n,
                "n": tree.nspheres,
                "iou": rep.iou,
                "volume_error": rep.volume_error,
                "coverage": rep.coverage,
                "max_out_rel": rep.max_out_rel,
                "max_in_rel": rep.max_in_rel,
                "inertia_error": rep.inertia_error,
                "time_s": tree.time_s,
                "cpu_s": cpu,
            }
            rows.append(row)
            print(
                f"{preset:16s} {method:20s} n={tree.nspheres:2d} iou={rep.iou:.4f} "
                f"dV={rep.volume_error:+.4f} dI={rep.inertia_error:.4f} "
                f"t={tree.time_s:.2f}s cpu={cpu:.2f}s",
                flush=True,
            )
            with csv_path.open("w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=FIELDS)
                w.writeheader()
                w.writerows(
                    {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()}
                    for r in rows
                )
    plot(rows, out)
    print(tables(rows))
    print(f"wrote {csv_path}")


def read_csv(path: Path) -> list[dict]:
    """Rows of a CSV this script wrote, numbers as numbers."""
    with path.open() as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in FIELDS[2:]:
            r[k] = float(r[k]) if k not in ("n_requested", "n") else int(r[k])
    return rows


def tables(rows: list[dict]) -> str:
    """Markdown tables: per preset at N = 8 asked, and means over presets per (method, N asked)."""
    lines = [
        "| preset | method | N obtained | IoU | volume error | inertia error | max_out/D_v | "
        "max_in/D_v | CPU s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["n_requested"] == 8:
            lines.append(
                f"| {r['preset']} | {r['method']} | {r['n']} | {r['iou']:.3f} | "
                f"{r['volume_error']:+.3f} | {r['inertia_error']:.3f} | "
                f"{r['max_out_rel']:.3f} | {r['max_in_rel']:.3f} | {r['cpu_s']:.2f} |"
            )
    lines += [
        "",
        "| method | N asked | runs | mean N obtained | mean IoU | min IoU | "
        "mean abs volume error | mean inertia error | mean CPU s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for m in sorted({r["method"] for r in rows}):
        for n in sorted({_n(r) for r in rows if r["method"] == m}):
            sel = [r for r in rows if r["method"] == m and _n(r) == n]
            lines.append(
                f"| {m} | {n} | {len(sel)} | {np.mean([r['n'] for r in sel]):.1f} | "
                f"{np.mean([r['iou'] for r in sel]):.3f} | "
                f"{min(r['iou'] for r in sel):.3f} | "
                f"{np.mean([abs(r['volume_error']) for r in sel]):.3f} | "
                f"{np.mean([r['inertia_error'] for r in sel]):.3f} | "
                f"{np.mean([r['cpu_s'] for r in sel]):.2f} |"
            )
    return "\n".join(lines)


def _n(r: dict) -> int:
    """N asked for (FM takes none: the N it produced)."""
    return int(r["n_requested"]) or int(r["n"])


def plot(rows, out: Path) -> None:
    """The two charts, drawn as the studies' are (study_common.figure: a figure with its own
    Agg canvas, no matplotlib.use, no pyplot; written by study_common.save_figure)."""
    methods = sorted({r["method"] for r in rows})
    fig, axes = figure(2, (11, 4.2))
    for m in methods:
        sel = [r for r in rows if r["method"] == m]
        ns = sorted({_n(r) for r in sel})
        iou = [np.mean([r["iou"] for r in sel if _n(r) == n]) for n in ns]
        t = [np.mean([r["cpu_s"] for r in sel if _n(r) == n]) for n in ns]
        style = "-o" if m.startswith("tribodem") else "--s"
        axes[0].plot(ns, iou, style, label=m, ms=4)
        axes[1].plot(t, iou, style, label=m, ms=4)
    axes[0].set(
        xscale="log",
        xlabel="spheres asked N (FM: obtained)",
        ylabel="IoU (mean over presets)",
        title="accuracy against N",
    )
    axes[1].set(
        xscale="log",
        xlabel="build CPU time [s]",
        ylabel="IoU (mean over presets)",
        title="accuracy against cost",
    )
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    save_figure(fig, out / "bench_spheretree_iou.png", TITLE)
    fig, ax = figure(1, (5.5, 4.2))
    for m in methods:
        sel = [r for r in rows if r["method"] == m]
        ns = sorted({_n(r) for r in sel})
        err = [np.mean([abs(r["volume_error"]) for r in sel if _n(r) == n]) for n in ns]
        ax.plot(ns, err, "-o" if m.startswith("tribodem") else "--s", label=m, ms=4)
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="number of spheres N",
        ylabel="|volume error| (mean over presets)",
        title="volume error against N",
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save_figure(fig, out / "bench_spheretree_volume.png", TITLE)


if __name__ == "__main__":
    main()
