"""Sphere-tree radius floor: IoU and smallest sphere of 8-sphere trees against the floor.

The DEM timestep scales with the smallest primary sphere (Rayleigh time ∝ r), so a floor
on the volume fit's radii (``build_sphere_tree(..., min_radius=f)``, f a fraction of D_v;
case key ``[particles] sphere_min_radius``) buys timestep. This prints, per preset shape
and floor, the smallest radius [µm], r_min / D_v and the union's IoU with the polyhedron
(``fit_report``, independent of the fit), and the CPU seconds of fit + report.

    python benchmarks/bench_sphere_floor.py --shapes pei2015-dv-I,pei2015-dmax-I \
        --floors 0.05,0.2,0.25
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tribodem.mesh.shapes import make_shape
from tribodem.spheretree import build_sphere_tree, fit_report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--shapes", default="pei2015-dv-I,pei2015-dmax-I,pei2015-dmax-IV")
    p.add_argument("--floors", default="0.05,0.2,0.25,0.3", help="fractions of D_v")
    p.add_argument("-n", type=int, default=8, help="spheres per particle")
    p.add_argument("--seed", type=int, default=1, help="shape and fit seed (the cases': 1)")
    a = p.parse_args(argv)
    for shape in a.shapes.split(","):
        mesh = make_shape(shape, seed=a.seed)
        d_v = (6.0 * mesh.volume / np.pi) ** (1.0 / 3.0)
        for f in (float(x) for x in a.floors.split(",")):
            t0 = time.process_time()
            tree = build_sphere_tree(mesh, a.n, rng=a.seed, min_radius=f)
            rep = fit_report(tree, mesh, mc_samples=50_000)
            r = float(tree.radii.min())
            print(
                f"{shape:18s} floor {f:.2f} D_v: r_min {r * 1e6:6.1f} um = {r / d_v:.3f} D_v, "
                f"IoU {rep.iou:.4f}, {time.process_time() - t0:.1f} s CPU",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
