"""k_c of the two fixes of paired runs (``benchmarks/two_laws.py``): one row per run.

Each RUN has been analysed (``tribodem analyse RUN``) and so has its view RUN-VIEW
(``tribodem analyse RUN-VIEW``); the row holds the case's spheres per particle, seed,
stiffness scale and timestep, the first fix's and the view's k_c with σ_∞ fixed at the
analytic value [1/s] (``analysis/fit.json``, ``fixed_sigma_inf.k_c``) and their ratio.

usage: python benchmarks/paired_kc.py RUN [RUN ...] --view VIEW [--out FILE.csv]
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sys
from pathlib import Path

from tribodem.run_layout import load_run_json

FIELDS = ("run", "spheres", "seed", "stiffness_scale", "timestep_rayleigh", "k_c", "k_c_view")


def _k_c(run: Path) -> float:
    fit = run / "analysis" / "fit.json"
    if not fit.is_file():
        raise SystemExit(f"{fit}: missing; run `tribodem analyse {run}` first")
    return float(json.loads(fit.read_text())["fixed_sigma_inf"]["k_c"])


def row(run: Path, view: str) -> dict:
    """The table row of RUN and RUN-VIEW."""
    man = load_run_json(run)
    case = (run / "case.toml").read_text()
    spheres = re.search(r"^spheres = (\d+)", case, re.M)
    seed = re.search(r"^seed = (\d+)", case, re.M)
    return {
        "run": str(run),
        "spheres": int(spheres.group(1)) if spheres else None,
        "seed": int(seed.group(1)) if seed else None,
        "stiffness_scale": float(man["stiffness_scale"]),
        "timestep_rayleigh": float(man["timestep"]) / float(man["rayleigh_time"]),
        "k_c": _k_c(run),
        "k_c_view": _k_c(run.parent / f"{run.name}-{view}"),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--view", required=True, help="suffix of the second fix's view (RUN-VIEW)")
    ap.add_argument("--out", type=Path, help="write the table as CSV")
    a = ap.parse_args(argv)
    rows = [row(r, a.view) for r in a.runs]
    print(f"{'run':28s} {'N':>3s} {'seed':>4s} {'E x':>7s} {'k_c':>7s} {a.view:>8s} {'ratio':>6s}")
    for r in rows:
        name = "/".join(Path(r["run"]).parts[-2:])
        print(
            f"{name:28s} {r['spheres']:3d} {r['seed']:4d} {r['stiffness_scale']:7.0e} "
            f"{r['k_c']:7.4f} {r['k_c_view']:8.4f} {r['k_c_view'] / r['k_c']:6.3f}"
        )
    if a.out:
        with open(a.out, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
