"""How far ``tribodem estimate`` is from the wall time of finished sweep runs (issue 16 item 4).

Every point of a ``tribodem sweep`` carries the estimate it was rendered with
(``sweep.json`` ``points[i].estimate_seconds``: :func:`tribodem.deck.cost.estimate_seconds`
on the sweep's ranks) and, once run, its measured ``run.json`` ``wall_time`` (settling and
rotation). This prints, per sweep folder and over all, the ratio measured / estimated:
median, geometric mean and range, with the machine's load noted by the caller (the
ratio is only as good as the machine was idle).

    python benchmarks/estimate_error.py docs/results/convergence/runs [DIR ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path
from typing import Any


def ratios(root: Path) -> list[dict[str, Any]]:
    """One row per finished point of every ``sweep.json`` under ``root``."""
    rows = []
    for manifest in sorted(root.rglob("sweep.json")):
        sweep = json.loads(manifest.read_text())
        for point in sweep.get("points", []):
            run = manifest.parent / point["dir"] / "run.json"
            est = point.get("estimate_seconds")
            if not run.is_file() or not est:
                continue
            rec = json.loads(run.read_text())
            wall = rec.get("wall_time")
            if not wall:
                continue
            rows.append(
                {
                    "sweep": manifest.parent.name,
                    "point": point["dir"],
                    "estimate_s": float(est),
                    "wall_s": float(wall),
                    "ratio": float(wall) / float(est),
                    "nprocs": rec.get("nprocs", 1),
                    "spheres": rec.get("natoms"),
                    "stiffness_scale": rec.get("stiffness_scale"),
                }
            )
    return rows


def summary(values: list[float]) -> dict[str, float]:
    """Median, geometric mean, min and max of positive ratios."""
    return {
        "n": len(values),
        "median": statistics.median(values),
        "geometric_mean": math.exp(statistics.fmean(math.log(v) for v in values)),
        "min": min(values),
        "max": max(values),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dirs", nargs="+", type=Path, help="folders holding sweep folders")
    p.add_argument("--json", action="store_true", help="print the rows and summaries as JSON")
    a = p.parse_args(argv)
    rows = [r for d in a.dirs for r in ratios(d)]
    if not rows:
        print("estimate_error: no finished sweep point with an estimate found", file=sys.stderr)
        return 1
    by_sweep = {}
    for r in rows:
        by_sweep.setdefault(r["sweep"], []).append(r["ratio"])
    out = {
        "all": summary([r["ratio"] for r in rows]),
        "sweeps": {k: summary(v) for k, v in by_sweep.items()},
    }
    if a.json:
        print(json.dumps({"rows": rows, **out}, indent=1))
        return 0
    head = f"{'sweep':<16} {'n':>3} {'median':>7} {'geo':>6} {'min':>6} {'max':>6}"
    print(f"{head}  (measured / estimated)")
    for k, s in [*out["sweeps"].items(), ("all", out["all"])]:
        print(
            f"{k:<16} {s['n']:>3} {s['median']:>7.2f} {s['geometric_mean']:>6.2f} "
            f"{s['min']:>6.2f} {s['max']:>6.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
