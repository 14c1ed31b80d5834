"""Where the fresh-area law's wall supply comes from: the drum's end caps against its middle.

Each RUN is a rendered and simulated drum run whose second ``fix tribocharge`` (added by
``benchmarks/two_laws.py prepare RUN --set charge.gap_wall=1e-15 --set
charge.gap_particle=1e-15 --name nosat``) charges the same trajectory without saturation:
with both gaps ~0 every wall contact moves k_s ΔS_fresh Δφ (docs/model.md#charge-of-a-step),
so the second fix's particle charge is the wall's fresh-area supply in coulombs, and pairs
move nothing. Per run this prints and writes (``--out`` stem: .csv and .json):

- ``k_c``: the first fix's k_c with σ_∞ fixed at the analytic value [1/s] (analysis/fit.json);
- ``q_sat`` and ``q_nosat``: particle charge at the end of the run, with and without
  saturation [C] (thermo), and their ratio;
- ``wall_episodes``, ``pair_episodes``: new contact episodes of the run (thermo);
- ``q_nosat_ends`` and ``n_ends``: the part of q_nosat held at the end by spheres within
  ``--end-zone`` of an end cap (|x| ≥ L/2 − zone), and their count (the view's last dump);
- ``meshes``: the number of wall meshes of ``fix tribo`` (2: cylinder and caps apart).

usage: python benchmarks/wall_supply.py RUN [RUN ...] [--view nosat] [--end-zone 5e-4]
       [--out docs/results/fresh_area_supply]
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sys
from pathlib import Path

import numpy as np

from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths
from tribodem.analysis.thermo import read_thermo
from tribodem.run_layout import load_run_json

FIELDS = (
    "run",
    "stiffness_scale",
    "timestep_rayleigh",
    "seed",
    "meshes",
    "duration",
    "k_c",
    "q_sat",
    "q_nosat",
    "sat_over_nosat",
    "wall_episodes",
    "pair_episodes",
    "q_nosat_ends",
    "n_ends",
    "ends_share",
)


def _thermo_last(run: Path, keyword: str) -> float:
    """Last value of the thermo keyword (e.g. ``f_tribo_b[2]``) in the run's last thermo
    block (columns matched through the echoed ``thermo_style`` keywords)."""
    block = read_thermo(run / "log.liggghts").blocks[-1]
    k = block.index(keyword)
    if k is None:
        raise SystemExit(f"{run}/log.liggghts: no thermo column {keyword}; was the view prepared?")
    return float(block.data[-1, k])


def measure(run: Path, view: str, zone: float) -> dict:
    """One row of the table for RUN and its view RUN-VIEW."""
    man = load_run_json(run)
    vman = load_run_json(run.parent / f"{run.name}-{view}")
    fit = run / "analysis" / "fit.json"
    if not fit.is_file():
        raise SystemExit(f"{fit}: missing; run `tribodem analyse {run}` first")
    fix = json.loads(fit.read_text())
    tc, vtc = man["thermo_columns"], vman["thermo_columns"]
    q_sat = _thermo_last(run, tc["particle_charge"])
    q_nosat = _thermo_last(run, vtc["particle_charge"])
    deck = (run / "in.tribodem").read_text()
    meshes = int(re.search(r"n_meshes (\d+) meshes", deck.split("fix tribo all")[1]).group(1))
    half = 0.5 * float(man["drum"]["length"])
    frame = list(iter_dump_frames(sorted_dump_paths(run.glob(vman["dump_glob"]))[-1:]))[-1]
    cols = list(frame.columns)
    x = frame.data[:, cols.index("x")]
    q = frame.data[:, cols.index(vman["dump_columns"]["charge"])]
    ends = np.abs(x) >= half - zone
    seed = re.search(r"^seed = (\d+)", (run / "case.toml").read_text(), re.M)
    return {
        "run": str(run),
        "stiffness_scale": float(man["stiffness_scale"]),
        "timestep_rayleigh": float(man["timestep"]) / float(man["rayleigh_time"]),
        "seed": int(seed.group(1)) if seed else None,
        "meshes": meshes,
        "duration": float(man["duration"]),
        "k_c": float(fix["fixed_sigma_inf"]["k_c"]),
        "q_sat": q_sat,
        "q_nosat": q_nosat,
        "sat_over_nosat": q_sat / q_nosat,
        "wall_episodes": _thermo_last(run, tc["wall_collisions"]),
        "pair_episodes": _thermo_last(run, tc["pair_collisions"]),
        "q_nosat_ends": float(q[ends].sum()),
        "n_ends": int(ends.sum()),
        "ends_share": float(q[ends].sum() / q.sum()),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--view", default="nosat", help="suffix of the unsaturated view (RUN-VIEW)")
    ap.add_argument("--end-zone", type=float, default=5e-4, help="end-cap zone [m]")
    ap.add_argument("--out", type=Path, help="write OUT.csv and OUT.json")
    a = ap.parse_args(argv)
    rows = [measure(r, a.view, a.end_zone) for r in a.runs]
    print(
        f"{'run':32s} {'E x':>7s} {'dt/tR':>5s} {'mesh':>4s} {'k_c':>6s} {'q_sat pC':>9s} "
        f"{'q_nosat pC':>10s} {'sat/no':>6s} {'wall ep':>8s} {'ends':>5s}"
    )
    for r in rows:
        name = "/".join(Path(r["run"]).parts[-2:])
        print(
            f"{name:32s} {r['stiffness_scale']:7.0e} {r['timestep_rayleigh']:5.2f} "
            f"{r['meshes']:4d} {r['k_c']:6.3f} {r['q_sat'] * 1e12:9.1f} "
            f"{r['q_nosat'] * 1e12:10.1f} "
            f"{r['sat_over_nosat']:6.3f} {r['wall_episodes']:8.0f} {r['ends_share']:5.0%}"
        )
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        with open(a.out.with_suffix(".csv"), "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(rows)
        a.out.with_suffix(".json").write_text(
            json.dumps({"end_zone": a.end_zone, "view": a.view, "rows": rows}, indent=1) + "\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
