"""Cost table of finished runs (issue 15 item 5): steps, wall, ranks, core-hours; on a cluster.

Reads every run directory (a folder with ``run.json``) under the folders given (default the
committed records ``docs/results/convergence/runs``); nothing is run or written into them.
Per run (:func:`run_cost`): the case (``case_name``), the charge law (``charge.law``, with
``+ rolling renewal`` when ``charge.rolling_renewal`` > 0), E_DEM / E, N (the smallest
primary-sphere count over kinds), the rotation span, the ranks P, the steps (``end_step``:
``charge_start_step`` of insertion and settling plus the rotation), the wall time
(``wall_time``: that of the last ``tribodem simulate`` call, so a resumed run counts its
resumed part only) and core-hours = wall × P / 3600.

On a cluster (:func:`cluster_cost`): the parallel efficiency E(P) = t_1 / (P t_P) of
:func:`tribodem.deck.cost.step_seconds`, the model on which ``tribodem estimate`` rests its
wall time and core-hours (fitted to the measured E(2) = 0.67 of the paper case,
docs/scaling.md), at P = :func:`tribodem.deck.cost.useful_ranks` (the most ranks, a power of
two, that keep E ≥ 0.5) or ``--cluster-ranks``. A run's single-rank work is W = wall ×
P_run × E(P_run) core-seconds; on P ranks it takes W / (P E(P)) wall seconds and W / E(P)
core-seconds. The base is the wall time measured here, on a shared machine, so the
cluster figures are upper bounds for cores like these.

Rows: one per case, law, stiffness scale, N and span (:func:`group`), with the runs
counted, the mean steps, the wall time per run (mean and range) and the core-hours per run
and in all. Writes ``OUT/costs.md`` and ``OUT/costs.csv``.

    python benchmarks/study_costs.py                             # the committed records
    python benchmarks/study_costs.py /work/runs/i15 --out /tmp/costs --cluster-ranks 4
"""

from __future__ import annotations

import argparse
import json
import shlex
import statistics
import sys
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from study_common import DEFAULT_OUT, finite, machine_note
from study_common import write_csv as _write_csv

from tribodem.deck.cost import step_seconds, useful_ranks

DEFAULT_RUNS = DEFAULT_OUT / "convergence" / "runs"
"""The committed run records of docs/results.md §2g."""
COLUMNS = [
    "case",
    "law",
    "stiffness_scale",
    "nspheres",
    "natoms",
    "duration",
    "runs",
    "ranks",
    "steps",
    "settle_steps",
    "rotate_steps",
    "wall_s",
    "wall_s_min",
    "wall_s_max",
    "core_hours",
    "core_hours_total",
    "cluster_ranks",
    "cluster_efficiency",
    "cluster_wall_s",
    "cluster_core_hours",
]


def efficiency(natoms: int, nprocs: int) -> float:
    """E(P) = t_1 / (P t_P) with t_P of :func:`tribodem.deck.cost.step_seconds` [-]."""
    return step_seconds(natoms, 1) / (nprocs * step_seconds(natoms, nprocs))


def cluster_cost(natoms: int, wall: float, nprocs: int, ranks: int) -> dict[str, float]:
    """A run of ``wall`` seconds on ``nprocs`` ranks moved to ``ranks`` ranks.

    W = wall · P_run · E(P_run) core-seconds of single-rank work; on P = ``ranks``:
    wall_P = W / (P E(P)) [s], core-hours_P = W / (E(P) · 3600).
    """
    work = wall * nprocs * efficiency(natoms, nprocs)
    e = efficiency(natoms, ranks)
    return {
        "cluster_ranks": ranks,
        "cluster_efficiency": e,
        "cluster_wall_s": work / (ranks * e),
        "cluster_core_hours": work / (e * 3600.0),
    }


def run_cost(man: Mapping[str, Any], case: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The cost record of one run from its ``run.json`` (and resolved ``case.toml``).

    ``status`` is run.json's; ``wall_s`` and ``core_hours`` are None unless the run has a
    wall time and its step counts.
    """
    charge = man.get("charge") or {}
    law = str(charge.get("law", "collision"))
    if float(charge.get("rolling_renewal") or 0.0) > 0.0:
        law += " + rolling renewal"
    kinds = list((man.get("particle_types") or {}).values())
    nprocs = int(man.get("nprocs") or 1)
    start, end = man.get("charge_start_step"), man.get("end_step")
    wall = man.get("wall_time")
    rec: dict[str, Any] = {
        "case": man.get("case_name"),
        "law": law,
        "stiffness_scale": man.get("stiffness_scale"),
        "nspheres": min((int(k["nspheres"]) for k in kinds), default=None),
        "natoms": man.get("natoms"),
        "duration": man.get("duration"),
        "status": man.get("status"),
        "ranks": nprocs,
        "motion": ((case or {}).get("drum") or {}).get("motion"),
        "steps": None,
        "settle_steps": None,
        "rotate_steps": None,
        "wall_s": None,
        "core_hours": None,
    }
    if isinstance(start, int) and isinstance(end, int) and end >= start:
        rec.update(steps=end, settle_steps=start, rotate_steps=end - start)
    if isinstance(wall, (int, float)) and finite(wall) and rec["steps"] is not None:
        rec.update(wall_s=float(wall), core_hours=float(wall) * nprocs / 3600.0)
    return rec


def find_runs(paths: Sequence[Path]) -> list[Path]:
    """Run directories (with ``run.json``) at or under ``paths``."""
    out: set[Path] = set()
    for p in paths:
        if (p / "run.json").is_file():
            out.add(p)
        elif p.is_dir():
            out.update(f.parent for f in p.rglob("run.json"))
    return sorted(out)


def collect(paths: Sequence[Path]) -> list[dict[str, Any]]:
    """:func:`run_cost` of every run directory under ``paths`` (``run_dir`` added)."""
    recs = []
    for run in find_runs(paths):
        man = json.loads((run / "run.json").read_text())
        case_file = run / "case.toml"
        case = tomllib.loads(case_file.read_text()) if case_file.is_file() else None
        recs.append({**run_cost(man, case), "run_dir": str(run)})
    return recs


def _fmean(xs: list[float]) -> float:
    return statistics.fmean(xs)


def _order(key: tuple[Any, ...]) -> tuple[Any, ...]:
    """Sort key of a group: case, law, then scale, N and span (None first)."""
    return (str(key[0]), str(key[1]), *(-1.0 if x is None else float(x) for x in key[2:]))


def group(recs: Sequence[Mapping[str, Any]], ranks: int | None = None) -> list[dict[str, Any]]:
    """One row per (case, law, stiffness scale, N, span) of the runs with a wall time:
    runs, ranks, mean steps, wall per run (mean, min, max), core-hours per run (mean) and in
    all, and the mean of :func:`cluster_cost` per run at ``ranks`` (default
    :func:`tribodem.deck.cost.useful_ranks` of the run's spheres)."""
    groups: dict[tuple[Any, ...], list[Mapping[str, Any]]] = {}
    for r in recs:
        if r.get("wall_s") is None:
            continue
        key = (r["case"], r["law"], r["stiffness_scale"], r["nspheres"], r["duration"])
        groups.setdefault(key, []).append(r)
    rows = []
    for key in sorted(groups, key=_order):
        rs = groups[key]
        natoms = int(rs[0]["natoms"])
        p = ranks or useful_ranks(natoms)
        cl = [cluster_cost(natoms, r["wall_s"], r["ranks"], p) for r in rs]
        walls = [float(r["wall_s"]) for r in rs]
        rows.append(
            {
                "case": key[0],
                "law": key[1],
                "stiffness_scale": key[2],
                "nspheres": key[3],
                "natoms": natoms,
                "duration": key[4],
                "runs": len(rs),
                "ranks": " ".join(str(x) for x in sorted({r["ranks"] for r in rs})),
                "steps": _fmean([r["steps"] for r in rs]),
                "settle_steps": _fmean([r["settle_steps"] for r in rs]),
                "rotate_steps": _fmean([r["rotate_steps"] for r in rs]),
                "wall_s": _fmean(walls),
                "wall_s_min": min(walls),
                "wall_s_max": max(walls),
                "core_hours": _fmean([r["core_hours"] for r in rs]),
                "core_hours_total": sum(r["core_hours"] for r in rs),
                "cluster_ranks": p,
                "cluster_efficiency": _fmean([c["cluster_efficiency"] for c in cl]),
                "cluster_wall_s": _fmean([c["cluster_wall_s"] for c in cl]),
                "cluster_core_hours": _fmean([c["cluster_core_hours"] for c in cl]),
            }
        )
    return rows


def _duration(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.2f} h"


def markdown(rows: Sequence[Mapping[str, Any]], command: str, skipped: list[str]) -> str:
    """The cost table as Markdown (one line per row of :func:`group`)."""
    head = [
        "case",
        "law",
        "E_DEM / E",
        "N",
        "rotation (s)",
        "runs",
        "ranks",
        "steps per run (settling + rotation)",
        "wall per run, here (mean; range)",
        "core-hours per run (all runs)",
        "cluster: ranks, E(P)",
        "cluster: wall per run",
        "cluster: core-hours per run",
    ]
    lines = [
        "## Cost per run: steps, wall time, ranks, core-hours, and on a cluster",
        "",
        f"Made by `{command}` from `run.json` of each run (no simulation). Wall times are "
        f"those measured here ({machine_note().get('cpu')}, shared, so upper bounds); "
        "cluster: the single-rank work moved to P ranks at the efficiency E(P) of "
        "`tribodem.deck.cost` (docs/scaling.md). A run's wall time is that of its last "
        "`tribodem simulate` call: a resumed run counts its resumed part only.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for r in rows:
        lines.append(
            "| "
            + " | ".join(
                [
                    str(r["case"]),
                    str(r["law"]),
                    f"{r['stiffness_scale']:g}",
                    str(r["nspheres"]),
                    f"{r['duration']:g}",
                    str(r["runs"]),
                    str(r["ranks"]),
                    f"{r['steps']:,.0f} ({r['settle_steps']:,.0f} + {r['rotate_steps']:,.0f})",
                    f"{_duration(r['wall_s'])} ({_duration(r['wall_s_min'])}-"
                    f"{_duration(r['wall_s_max'])})",
                    f"{r['core_hours']:.3g} ({r['core_hours_total']:.3g})",
                    f"{r['cluster_ranks']}, {r['cluster_efficiency']:.2f}",
                    _duration(r["cluster_wall_s"]),
                    f"{r['cluster_core_hours']:.3g}",
                ]
            )
            + " |"
        )
    total = sum(r["core_hours_total"] for r in rows)
    lines += ["", f"In all: {sum(r['runs'] for r in rows)} runs, {total:.3g} core-hours here."]
    if skipped:
        lines += ["", f"Not counted (no wall time or steps): {', '.join(skipped)}."]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "runs",
        nargs="*",
        type=Path,
        default=[DEFAULT_RUNS],
        help="run directories or folders of them (default docs/results/convergence/runs)",
    )
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="where costs.{md,csv} go")
    p.add_argument(
        "--cluster-ranks",
        type=int,
        default=None,
        metavar="P",
        help="ranks of the cluster projection (default: tribodem.deck.cost.useful_ranks)",
    )
    a = p.parse_args(argv)
    if a.cluster_ranks is not None and a.cluster_ranks < 1:
        print(f"error: --cluster-ranks {a.cluster_ranks}: must be >= 1", file=sys.stderr)
        return 2
    command = " ".join(
        ["python benchmarks/study_costs.py", shlex.join(sys.argv[1:] if argv is None else argv)]
    ).strip()
    recs = collect(a.runs)
    if not recs:
        print(f"error: no run.json under {' '.join(map(str, a.runs))}", file=sys.stderr)
        return 1
    skipped = [f"{Path(r['run_dir']).name} ({r['status']})" for r in recs if r["wall_s"] is None]
    rows = group(recs, a.cluster_ranks)
    a.out.mkdir(parents=True, exist_ok=True)
    _write_csv(rows, a.out / "costs.csv", COLUMNS)
    (a.out / "costs.md").write_text(markdown(rows, command, skipped))
    print(
        f"wrote {a.out}/costs.{{md,csv}}: {len(rows)} rows from {len(recs) - len(skipped)} runs"
        f" ({len(skipped)} not counted)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
