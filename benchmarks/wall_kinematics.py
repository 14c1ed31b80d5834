"""Wall-contact kinematics of a drum run from its dumps: how fast contact points travel.

For every dump frame after the first, each primary sphere that touches the drum's cylinder
(its centre's distance from the axis plus its radius within 1 µm of the polygon's facet
radius R cos(π/n), and clear of the end caps) gives, with n̂ the unit vector from the
axis towards the sphere's centre (the contact direction) and ω the body's angular
velocity:

- travel over the sphere's own surface, u_s = r |dn̂/dt − ω × n̂| [m/s] (what the
  fresh-area law counts as ΔL/dt for a wall contact, docs/model.md#fresh-area-of-a-step);
- slip, the tangential part of v + ω × r n̂ − Ω × c at the contact point c = x + r n̂
  [m/s] (Ω the drum's angular velocity about +x);
- travel over the wall, |u_s + slip| [m/s] (the contact point in the wall's frame,
  docs/model.md#travel-over-the-wall).

ω comes from the dump's ``omegax omegay omegaz`` where present (single spheres), else
from a least-squares rigid-body fit v_k = V + ω × (x_k − x̄) over each body's spheres
(``mol``). Prints the mean number of touching spheres per frame, their summed rates and
the rates per contact [mm/s].

usage: python benchmarks/wall_kinematics.py RUN [RUN ...] [--out FILE.csv]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths
from tribodem.run_layout import load_run_json


def _rigid_omega(x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """ω of one rigid body from its spheres' positions and velocities (least squares)."""
    d = x - x.mean(axis=0)
    a = np.zeros((3 * len(x), 6))
    for j, (dx, dy, dz) in enumerate(d):
        a[3 * j : 3 * j + 3, :3] = np.eye(3)
        a[3 * j : 3 * j + 3, 3:] = -np.array([[0, -dz, dy], [dz, 0, -dx], [-dy, dx, 0]])
    return np.linalg.lstsq(a, v.reshape(-1), rcond=None)[0][3:]


def frame_rates(cols: list[str], data: np.ndarray, r_facet: float, half: float, om: float):
    """(touching count, Σ u_s, Σ |u_s + slip|, Σ |slip|) of one frame [-, m/s, m/s, m/s];
    None for a frame of single spheres without ``omegax`` (no ω to use)."""
    c = {k: i for i, k in enumerate(cols)}
    x = data[:, [c["x"], c["y"], c["z"]]]
    v = data[:, [c["vx"], c["vy"], c["vz"]]]
    r = data[:, c["radius"]]
    if "omegax" in c:
        w = data[:, [c["omegax"], c["omegay"], c["omegaz"]]]
    else:
        mol = data[:, c["mol"]].astype(int)
        if (mol <= 0).all():  # single spheres (mol -1) without omega columns: no ω known
            return None
        w = np.zeros_like(x)
        for m in np.unique(mol):
            k = mol == m
            w[k] = _rigid_omega(x[k], v[k]) if k.sum() >= 3 else 0.0
    p = x.copy()
    p[:, 0] = 0.0
    rc = np.linalg.norm(p, axis=1)
    touch = (rc + r >= r_facet - 1e-6) & (np.abs(x[:, 0]) < half - r)
    n = p[touch] / rc[touch, None]
    pv = v[touch].copy()
    pv[:, 0] = 0.0
    dn = (pv - n * np.sum(n * pv, axis=1)[:, None]) / rc[touch, None]
    rt = r[touch, None]
    us = rt * (dn - np.cross(w[touch], n))
    cpt = x[touch] + rt * n
    slip = v[touch] + rt * np.cross(w[touch], n) - np.cross([om, 0.0, 0.0], cpt)
    slip -= n * np.sum(n * slip, axis=1)[:, None]
    return (
        int(touch.sum()),
        float(np.linalg.norm(us, axis=1).sum()),
        float(np.linalg.norm(us + slip, axis=1).sum()),
        float(np.linalg.norm(slip, axis=1).sum()),
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, help="also write the table as CSV (rates in m/s)")
    a = ap.parse_args(argv)
    table = []
    print(f"{'run':28s} frames contacts | summed [mm/s]: sphere wall slip | per contact")
    for run in a.runs:
        man = load_run_json(run)
        drum = man["drum"]
        nseg = int(drum["triangles"]) // 4  # 2 n (k + 1) with one ring pair: the deck's drums
        r_facet = 0.5 * float(drum["diameter"]) * math.cos(math.pi / nseg)
        paths = sorted_dump_paths(run.glob(man["dump_glob"]))[1:]
        rows = [
            frame_rates(
                list(f.columns), f.data, r_facet, 0.5 * float(drum["length"]), float(drum["omega"])
            )
            for f in iter_dump_frames(paths)
        ]
        rows = [r for r in rows if r is not None]
        if not rows:
            raise SystemExit(
                f"{run}: no dump frame gives ω (single spheres need omegax omegay omegaz in "
                "the dump: add them to the deck's dump line before the run)"
            )
        m = np.array(rows, dtype=float).mean(axis=0)
        name = "/".join(run.parts[-2:])
        table.append([name, len(rows), *m, *(m[1:] / m[0])])
        print(
            f"{name:28s} {len(rows):6d} {m[0]:8.1f} | {m[1] * 1e3:8.2f} {m[2] * 1e3:8.2f} "
            f"{m[3] * 1e3:8.2f} | {m[1] / m[0] * 1e3:.3f} {m[2] / m[0] * 1e3:.3f} "
            f"{m[3] / m[0] * 1e3:.3f}"
        )
    if a.out:
        head = "run,frames,contacts,sphere_sum,wall_sum,slip_sum,sphere_per_contact,"
        head += "wall_per_contact,slip_per_contact"
        lines = [head] + [",".join(str(v) for v in row) for row in table]
        a.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
