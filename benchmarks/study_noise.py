"""Run-to-run scatter of k_c: the same scene from different settled beds (issue 8, 5 % rule).

Every sweep changes the trajectory of the bed (a granular flow is chaotic), so part of
any k_c difference between two points is the scatter of k_c over equivalent beds. This
driver measures it: cases/quick.toml (40 pei2015-dmax-III particles, 8 spheres, E × 1e-4,
0.15 t_R, 30 rpm, ``--duration`` s) with the same particles and settings but
``run.settle_min_time`` = 0.20, 0.22, 0.24 … s (the bed reaches the 1e-3 m/s criterion
at ~0.19 s and keeps creeping), so the rotation starts from a different, equivalent
bed. The result is the standard deviation of k_c (σ_∞ fixed) over the beds,
relative to the mean: differences below about twice this cannot be told from chance.

    python benchmarks/study_noise.py --beds 4 --duration 1.0
"""

from __future__ import annotations

import statistics
import sys

from study_common import (
    QUICK,
    QUICK_SPHERES,
    Point,
    common_args,
    finite,
    run_or_collect,
    write_results,
)

COLUMNS = [
    "point",
    "status",
    "failure",
    "bed",
    "k_c_fixed",
    "k_c_fixed_err",
    "k_c",
    "sigma_final",
    "max_gain",
    "wall_collisions",
    "pair_collisions",
    "rotation_wall_s",
    "wall_per_sim_s",
    "machine.cpu",
    "machine.load1",
]


def points(beds: int, duration: float) -> list[Point]:
    """One point per bed (each settles its own)."""
    common = [f"run.duration={duration}", "run.dump_interval=0.02", "run.restart_interval=100"]
    return [
        Point(
            f"bed{i}",
            QUICK,
            [*common, f"run.settle_min_time={0.2 + 0.02 * i:g}"],
            {"bed": i},
            timeout=3600,
            pin_spheres=QUICK_SPHERES,
        )
        for i in range(beds)
    ]


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--beds", type=int, default=4)
    p.add_argument("--duration", type=float, default=1.0)
    a = p.parse_args(argv)
    pts = points(a.beds, a.duration)
    sweep = a.runs / "noise"
    recs = run_or_collect(a, pts, sweep)
    if recs is None:
        return 0
    # two settings can end settling at the same check and give the same bed: count it once
    kc = sorted(
        {r["k_c_fixed"] for r in recs if r.get("status") == "ok" and finite(r.get("k_c_fixed"))}
    )
    summary = {
        "scene": "cases/quick.toml",
        "duration": a.duration,
        "n": len(kc),
        "k_c": kc,
        "mean": statistics.fmean(kc) if kc else None,
        "relative_std": (statistics.stdev(kc) / statistics.fmean(kc) if len(kc) > 1 else None),
    }
    write_results(a.out, "noise", recs, COLUMNS, summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
