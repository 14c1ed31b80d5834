"""Atoms and ghosts per rank of processor grids on the drum, and 1 → 2 rank throughput.

For each length factor f of ``--lengths`` (the drum ``f`` times as long with ``f`` times the
particles: the same fill), renders CASE with a short settling and ``--steps`` rotation
steps, runs it once on one rank to a settled restart, then resumes copies of it from
``restart/settled.restart`` (``tribodem simulate RUN --resume``) with each grid of
``--grids`` on each rank count of ``--np``. ``auto`` is the deck as rendered
(``run.processors = "auto"``, tribodem.deck.grid); ``default`` is LIGGGHTS' own choice
(``processors * * *``); any other value is written as ``processors Px Py Pz``. For each run
it reads from LIGGGHTS' log the processor grid, the end-of-run ``Nlocal`` (owned atoms per
rank: mean, max, min) and ``Nghost`` (ghost atoms per rank) and the rotation's ``Loop
time``, and prints one JSON row per run and a summary with the imbalance max/mean of the
owned atoms, next to the prediction of :func:`tribodem.deck.grid.predict` for the same grid
(the resting bed, tilt 0, and the rotating one, tilt REPOSE_ANGLE).

Atom and ghost counts are valid on a loaded machine (``--oversubscribe``); the seconds per
step, the strong efficiency E(2) = t_1 / (2 t_2) at each length and the weak efficiency
t_1(f) / t_2(2f) are valid only on idle cores (the JSON says the load). docs/scaling.md
gives the commands.

    python benchmarks/bench_grid.py [CASE] [--lengths 1,2,4] [--grids "auto;2 1 1;1 2 1"]
        [--np 2] [--steps 2000] [--repeat 1] [--set KEY=VALUE ...] [--oversubscribe]
        [--workdir DIR] [--nice 10]
    python benchmarks/bench_grid.py CASE --project 1,2,64,256,1024 [--set ...]   # model only
    python benchmarks/bench_grid.py --dumps RUN --grids "2 1 1;1 2 1" [--after 0.5]

``--project`` prints the modelled grid, spheres and ghosts per rank and efficiencies
(tribodem estimate at each count; nothing runs); ``--dumps RUN`` counts owned and ghost
atoms per rank of each grid in the dumps of a rotated run (the turning bed), against the
model.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
_LOOP_RE = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_LOCAL_RE = re.compile(r"^Nlocal:\s+(\S+) ave (\S+) max (\S+) min")
_GHOST_RE = re.compile(r"^Nghost:\s+(\S+) ave (\S+) max (\S+) min")
_GRID_RE = re.compile(r"^\s*(\d+) by (\d+) by (\d+) MPI processor grid")
_GRID_BLOCK = re.compile(
    r"^(# MPI processor grid.*\n(?:#.*\n)*)?(variable tribodem_np getenv.*\n)?"
    r"processors .*\n(?:if \"0\$\{tribodem_np\}.*\n)*",
    re.MULTILINE,
)


def _triangles(probe, factor: int) -> int:
    """Drum triangles for a drum ``factor`` × as long with the side quads of the same shape:
    ``factor`` × the rings, the same segments (LIGGGHTS refuses the slivers of a longer
    drum with the same rings: its mesh curvature check)."""
    from tribodem.mesh.drum import make_drum

    d = probe.case.drum
    mesh = make_drum(d.diameter, d.length, d.triangles)
    return 2 * mesh.segments * (factor * mesh.rings + 1)


def _tribodem(*args: str, nice: int = 0) -> list[str]:
    prefix = ["nice", "-n", str(nice)] if nice else []
    return [*prefix, sys.executable, "-m", "tribodem", *args]


def _render_base(
    case: Path, factor: int, steps: int, sets: list[str], work: Path, nice: int
) -> Path:
    """Render ``case`` with the drum ``factor`` × as long (and as many particles), a short
    settling and ``steps`` rotation steps; simulate it on one rank."""
    from tribodem.case import load_case, resolve_case

    probe = resolve_case(load_case(case, overrides=sets), check=False)
    dt = probe.timestep
    every = [
        "run.settle_velocity=5e-3",
        "run.settle_max_time=0.06",
        f"run.duration={steps * dt!r}",
        f"run.dump_interval={steps * dt / 2!r}",
        "run.restart_interval=1.0",
        f"drum.length={probe.case.drum.length * factor!r}",
        f"drum.triangles={_triangles(probe, factor)}",
        f"drum.segments={probe.drum_mesh.segments}",
        *[
            f"particles.{i + 1}.count={k.count * factor}"
            for i, k in enumerate(probe.case.particles)
        ],
        *sets,
    ]
    base = work / f"base-L{factor}"
    if (base / "restart" / "settled.restart").is_file():
        return base
    cmd = _tribodem("deck", str(case), "-o", str(base), "--quiet", "--force", nice=nice)
    for s in every:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    subprocess.run(_tribodem("simulate", str(base), "--quiet", nice=nice), check=True)
    return base


def _copy(base: Path, dest: Path, grid: str) -> Path:
    """A copy of ``base`` to resume from its settled bed, with the processors lines of
    ``grid`` (``auto``: as rendered; ``default``: ``* * *``)."""
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(base, dest)
    (dest / "done.txt").unlink(missing_ok=True)
    for p in (dest / "restart").glob("tribodem.*.restart"):
        p.unlink()
    for p in (dest / "post").glob("dump.*.txt"):
        p.unlink()
    if grid != "auto":
        deck = dest / "in.tribodem"
        text = deck.read_text()
        line = "processors * * *\n" if grid == "default" else f"processors {grid}\n"
        new, n = _GRID_BLOCK.subn(line, text, count=1)
        assert n == 1, "no processors block in the deck"
        deck.write_text(new)
    return dest


def _parse(log_text: str) -> dict[str, Any]:
    """Grid, the last run block's loop time, and its Nlocal / Nghost statistics."""
    grid, loop, local, ghost = None, None, None, None
    for line in log_text.splitlines():
        if m := _GRID_RE.match(line):
            grid = tuple(int(v) for v in m.groups())
        elif m := _LOOP_RE.match(line):
            loop = (float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4)))
            local = ghost = None
        elif m := _LOCAL_RE.match(line):
            local = tuple(float(v) for v in m.groups())
        elif m := _GHOST_RE.match(line):
            ghost = tuple(float(v) for v in m.groups())
    assert grid and loop and local and ghost, "log without grid / loop / Nlocal / Nghost"
    return {
        "grid": " ".join(str(g) for g in grid),
        "nprocs": loop[1],
        "steps": loop[2],
        "atoms": loop[3],
        "loop_time": loop[0],
        "seconds_per_step": loop[0] / loop[2],
        "owned_mean": local[0],
        "owned_max": local[1],
        "owned_min": local[2],
        "imbalance": local[1] / local[0],
        "ghost_mean": ghost[0],
        "ghost_max": ghost[1],
        "ghost_min": ghost[2],
    }


def _predicted(base: Path, grid: str) -> dict[str, Any]:
    """tribodem.deck.grid's prediction for ``grid`` (e.g. ``"2 1 1"``), resting and tilted."""
    from tribodem.case import load_case, resolve_case
    from tribodem.deck.cost import GHOST_COST
    from tribodem.deck.grid import REPOSE_ANGLE, bed_model, predict
    from tribodem.deck.render import BOX_MARGIN, SKIN_FACTOR

    res = resolve_case(load_case(base / "case.toml"), check=False)
    d = res.case.drum
    m = BOX_MARGIN * d.diameter
    hx, hr = 0.5 * d.length + m, d.radius + m
    r_max = max(float(k.geometry.spheres[:, 3].max()) for k in res.kinds)
    g = tuple(int(v) for v in grid.split())
    out = {}
    for name, tilt in (("resting", 0.0), ("tilted", REPOSE_ANGLE)):
        bed = bed_model(res, [-hx, hx, -hr, hr, -hr, hr], SKIN_FACTOR * r_max, tilt=tilt)
        rec = predict(bed, g, GHOST_COST).record()  # type: ignore[arg-type]
        out[name] = {k: rec[k] for k in ("owned_max", "imbalance", "ghost_mean", "ghost_max")}
    return out


def count_dump(dump: Path, box: list[float], grid: tuple[int, int, int], cutoff: float):
    """Owned and ghost atoms per rank of ``grid`` from the atom positions of one LIGGGHTS
    dump (``x y z`` columns): owned = centres inside the uniform cell, ghosts = centres
    within ``cutoff`` of it (the cell grown by the cut-off, less the owned ones)."""
    import numpy as np

    lines = dump.read_text().splitlines()
    cols = lines[8].split()[2:]
    xyz = np.array([[float(v) for v in ln.split()] for ln in lines[9:]])[
        :, [cols.index("x"), cols.index("y"), cols.index("z")]
    ]
    owned, ghosts = [], []
    edges = [np.linspace(box[2 * a], box[2 * a + 1], grid[a] + 1) for a in range(3)]
    for i in range(grid[0]):
        for j in range(grid[1]):
            for k in range(grid[2]):
                lo = np.array([edges[0][i], edges[1][j], edges[2][k]])
                hi = np.array([edges[0][i + 1], edges[1][j + 1], edges[2][k + 1]])
                own = np.all((xyz >= lo) & (xyz < hi), axis=1).sum()
                grown = np.all((xyz >= lo - cutoff) & (xyz < hi + cutoff), axis=1).sum()
                owned.append(int(own))
                ghosts.append(int(grown - own))
    return owned, ghosts


def dumps_main(run: Path, grids: list[str], after: float) -> int:
    """Per-grid owned/ghost atoms counted in the dumps of a rotating run (``--dumps RUN``),
    from ``after`` s of rotation on, against :func:`tribodem.deck.grid.predict`."""
    import numpy as np

    from tribodem.case import load_case, resolve_case
    from tribodem.deck.cost import GHOST_COST
    from tribodem.deck.grid import REPOSE_ANGLE, case_bed, predict

    res = resolve_case(load_case(run / "case.toml"), check=False)
    start = int((run / "charge_start.txt").read_text().split()[0])
    dt = res.timestep
    dumps = sorted(
        (p for p in (run / "post").glob("dump.*.txt") if p.stem.split(".")[1].isdigit()),
        key=lambda p: int(p.stem.split(".")[1]),
    )
    dumps = [p for p in dumps if (int(p.stem.split(".")[1]) - start) * dt >= after]
    bed = case_bed(res, tilt=0.0)
    out = []
    for grid in grids:
        g = tuple(int(v) for v in grid.split())
        imb, gh = [], []
        for dump in dumps:
            owned, ghosts = count_dump(dump, list(bed.box), g, bed.cutoff)  # type: ignore[arg-type]
            imb.append(max(owned) / np.mean(owned))
            gh.append(np.mean(ghosts))
        model = {
            name: predict(case_bed(res, tilt=t), g, GHOST_COST).record()  # type: ignore[arg-type]
            for name, t in (("resting", 0.0), ("tilted", REPOSE_ANGLE))
        }
        out.append(
            {
                "grid": grid,
                "dumps": len(dumps),
                "imbalance_mean": float(np.mean(imb)),
                "imbalance_range": [float(min(imb)), float(max(imb))],
                "ghost_mean": float(np.mean(gh)),
                "model_imbalance": {k: v["imbalance"] for k, v in model.items()},
                "model_ghost_mean": {k: v["ghost_mean"] for k, v in model.items()},
            }
        )
    print(json.dumps({"run": str(run), "natoms": res.natoms, "grids": out}, indent=2))
    return 0


def project_main(case: Path, ranks: list[int], sets: list[str]) -> int:
    """The modelled grid, spheres and ghosts per rank and efficiencies of ``case`` at each
    rank count (``--project``; nothing is run): tribodem.deck.grid and tribodem.deck.cost."""
    from tribodem.case import load_case, resolve_case
    from tribodem.deck.cost import estimate

    res = resolve_case(load_case(case, overrides=sets), check=False)
    rows = []
    for p in ranks:
        e = estimate(res, p)
        rows.append(
            {
                "nprocs": p,
                "grid": e.grid,
                "spheres_per_rank": e.atoms_per_rank,
                "owned_max": e.owned_max,
                "imbalance": e.imbalance,
                "ghosts_max": e.ghosts_max,
                "efficiency_uniform": e.efficiency,
                "efficiency_grid": e.grid_efficiency,
                "memory_per_rank": e.memory_per_rank,
                "wall_seconds": e.wall_seconds,
                "core_hours": e.core_hours,
            }
        )
    print(json.dumps({"case": str(case), "spheres": res.natoms, "rows": rows}, indent=2))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("case", nargs="?", default=str(REPO / "cases" / "pei2015-dmax-I.toml"))
    ap.add_argument("--lengths", default="1", help="drum length factors, e.g. 1,2,4 (same fill)")
    ap.add_argument(
        "--grids", default="auto;default", help="';'-separated grids: auto, default, 'Px Py Pz'"
    )
    ap.add_argument("--np", default="2", help="rank counts, e.g. 1,2")
    ap.add_argument("--steps", type=int, default=2000, help="rotation steps per run")
    ap.add_argument("--repeat", type=int, default=1, help="runs per grid and rank count")
    ap.add_argument("--set", action="append", default=[], dest="sets", metavar="KEY=VALUE")
    ap.add_argument("--oversubscribe", action="store_true", help="allow more ranks than cores")
    ap.add_argument("--workdir", type=Path, default=None, help="where the runs go (a temp dir)")
    ap.add_argument("--nice", type=int, default=10, help="nice level of every run (0: none)")
    ap.add_argument(
        "--dumps",
        type=Path,
        default=None,
        metavar="RUN",
        help="count atoms per rank of --grids in the dumps of a rotated run instead of running",
    )
    ap.add_argument(
        "--after", type=float, default=0.5, help="with --dumps: from this rotation time [s]"
    )
    ap.add_argument(
        "--project",
        default=None,
        metavar="P1,P2,...",
        help="print the modelled grid and efficiency at these rank counts instead of running",
    )
    args = ap.parse_args(argv)
    if args.project is not None:
        return project_main(Path(args.case), [int(v) for v in args.project.split(",")], args.sets)
    if args.dumps is not None:
        return dumps_main(args.dumps, [g for g in args.grids.split(";") if g.strip()], args.after)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="tribodem-grid-"))
    work.mkdir(parents=True, exist_ok=True)
    ranks = [int(v) for v in args.np.split(",")]
    grids = [g.strip() for g in args.grids.split(";") if g.strip()]
    rows = []
    for factor in (int(v) for v in args.lengths.split(",")):
        base = _render_base(Path(args.case), factor, args.steps, args.sets, work, args.nice)
        for nprocs in ranks:
            for grid in grids:
                for i in range(args.repeat):
                    tag = grid.replace(" ", "x").replace("*", "s")
                    run = _copy(base, work / f"L{factor}-np{nprocs}-{tag}-{i}", grid)
                    log = run / "log.liggghts"
                    skip = len(log.read_text(errors="replace")) if log.is_file() else 0
                    cmd = _tribodem(
                        "simulate",
                        str(run),
                        "--resume",
                        "--quiet",
                        "--np",
                        str(nprocs),
                        nice=args.nice,
                    )
                    if args.oversubscribe:
                        cmd.append("--oversubscribe")
                    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                    row = {
                        "length_factor": factor,
                        "requested": grid,
                        **_parse(log.read_text(errors="replace")[skip:]),
                        "load1": round(os.getloadavg()[0], 2),
                    }
                    row["model"] = _predicted(base, row["grid"])
                    rows.append(row)
                    print(json.dumps(row), file=sys.stderr)
    summary: dict[str, Any] = {"case": str(args.case), "workdir": str(work), "runs": rows}
    best = {}
    for r in rows:
        key = (r["length_factor"], r["nprocs"])
        if r["requested"] == "auto" and (key not in best or r["seconds_per_step"] < best[key]):
            best[key] = r["seconds_per_step"]
    strong = {
        f"L{f}": best[(f, 1)] / (2.0 * best[(f, 2)]) for f, p in best if p == 2 and (f, 1) in best
    }
    weak = {
        f"L{f}->L{2 * f}": best[(f, 1)] / best[(2 * f, 2)]
        for f, p in best
        if p == 1 and (2 * f, 2) in best
    }
    summary["seconds_per_step_auto"] = {f"L{f}-np{p}": t for (f, p), t in sorted(best.items())}
    summary["strong_efficiency_2"] = strong
    summary["weak_efficiency_2"] = weak
    summary["note"] = "seconds per step and efficiencies are valid only on idle cores"
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
