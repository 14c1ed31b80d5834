"""Single-rank throughput and 1 → 2 rank parallel efficiency of a rendered case.

Renders CASE (default the 300-particle paper case ``cases/pei2015-dmax-III.toml``) with a
short settling (``run.settle_velocity = 5e-3``, ``run.settle_max_time = 0.08``) and a
rotation of ``--steps`` steps, runs it once to get one settled restart, then resumes copies
of that run from ``restart/settled.restart`` (``tribodem simulate RUN --resume``) at 1 and
2 ranks, alternately, ``--repeat`` times each. For each resumed run it reads LIGGGHTS'
``Loop time`` of the rotation block, the mean and largest ghost atoms per rank
(``Nghost``) and the largest resident memory of one process (``ru_maxrss``), and prints
one JSON document: seconds per step at 1 and 2 ranks, the speed-up and the efficiency
E(2) = t1 / (2 t2), with the machine's load (the figures quoted in
:mod:`tribodem.deck.cost` come from this script).

    python benchmarks/bench_rank_efficiency.py [CASE] [--steps 2000] [--repeat 2]
        [--workdir DIR] [--base RUN]

``--base RUN`` reuses a run of this script (rendered and simulated) instead of a new one.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
_LOOP_RE = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_GHOST_RE = re.compile(r"^Nghost:\s+(\S+) ave (\S+) max")


def _tribodem(*args: str) -> list[str]:
    return [sys.executable, "-m", "tribodem", *args]


def _render_base(case: Path, steps: int, work: Path) -> Path:
    """Render ``case`` with a short settling and ``steps`` rotation steps; simulate it."""
    from tribodem.case import load_case, resolve_case

    probe = resolve_case(load_case(case), check=False)
    dt = probe.timestep
    base = work / "base"
    sets = [
        "run.settle_velocity=5e-3",
        "run.settle_max_time=0.08",
        f"run.duration={steps * dt!r}",
        f"run.dump_interval={steps * dt / 2!r}",
        "run.restart_interval=1.0",
    ]
    cmd = _tribodem("deck", str(case), "-o", str(base), "--quiet")
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    subprocess.run(_tribodem("simulate", str(base), "--quiet"), check=True)
    return base


def _fresh_copy(base: Path, dest: Path) -> Path:
    """A copy of ``base`` that ``simulate --resume`` restarts from its settled bed."""
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(base, dest)
    (dest / "done.txt").unlink(missing_ok=True)
    for p in (dest / "restart").glob("tribodem.*.restart"):
        p.unlink()
    return dest


def _measure(run: Path, nprocs: int) -> dict[str, float]:
    """Resume ``run`` on ``nprocs`` ranks; the rotation's loop time, ghosts and memory."""
    log = run / "log.stdout"
    skip = len(log.read_text(errors="replace").splitlines()) if log.is_file() else 0
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    cmd = _tribodem("simulate", str(run), "--resume", "--quiet", "--np", str(nprocs))
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    loops, ghosts = [], []
    for line in log.read_text(errors="replace").splitlines()[skip:]:  # this resume only
        if m := _LOOP_RE.match(line):
            loops.append((float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))))
        elif m := _GHOST_RE.match(line):
            ghosts.append((float(m.group(1)), float(m.group(2))))
    loop, procs, steps, atoms = max(loops, key=lambda r: r[2])  # the rotation block
    assert procs == nprocs, (procs, nprocs)
    return {
        "nprocs": nprocs,
        "steps": steps,
        "atoms": atoms,
        "loop_time": loop,
        "seconds_per_step": loop / steps,
        "command_wall": wall,
        "ghost_mean": ghosts[-1][0] if ghosts else float("nan"),
        "ghost_max": ghosts[-1][1] if ghosts else float("nan"),
        "maxrss_mb": after.ru_maxrss / 1024.0,
        "cpu_seconds": (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("case", nargs="?", default=str(REPO / "cases" / "pei2015-dmax-III.toml"))
    ap.add_argument("--steps", type=int, default=2000, help="rotation steps per measurement")
    ap.add_argument("--repeat", type=int, default=2, help="measurements per rank count")
    ap.add_argument("--workdir", type=Path, default=None, help="where the runs go (a temp dir)")
    ap.add_argument("--base", type=Path, default=None, help="reuse this settled run")
    args = ap.parse_args(argv)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="tribodem-ranks-"))
    work.mkdir(parents=True, exist_ok=True)
    base = args.base or _render_base(Path(args.case), args.steps, work)
    rows = []
    for i in range(args.repeat):
        for n in (1, 2):
            run = _fresh_copy(base, work / f"np{n}-{i}")
            rows.append({**_measure(run, n), "load1": round(os.getloadavg()[0], 2)})
            print(json.dumps(rows[-1]), file=sys.stderr)
    t1 = min(r["seconds_per_step"] for r in rows if r["nprocs"] == 1)
    t2 = min(r["seconds_per_step"] for r in rows if r["nprocs"] == 2)
    out = {
        "case": str(args.case),
        "base": str(base),
        "seconds_per_step_1": t1,
        "seconds_per_step_2": t2,
        "speedup_2": t1 / t2,
        "efficiency_2": t1 / (2.0 * t2),
        "runs": rows,
    }
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
