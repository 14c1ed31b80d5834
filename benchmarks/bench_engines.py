"""Throughput of the two engines on the same small drum: sphere-steps per second.

Renders one case twice (``tribodem deck``), runs it with LIGGGHTS (one rank) and with
the reference engine (``tribodem.refdem``), and reads each run's rotation phase from
its ``log.liggghts`` ("Loop time of T on 1 procs for N steps with M atoms"):
throughput = N M / T. Settling is not timed (LIGGGHTS' ``insert/pack`` and the
reference's random insertion start from different beds; both then settle).

Usage::

    python benchmarks/bench_engines.py [--particles 300] [--duration 0.005] [--keep DIR]

Defaults follow docs/liggghts.md's cost measurement: cases/quick.toml's
pei2015-dmax-III particles, 8 spheres each, E × 1e-3, dt = 0.15 Rayleigh times.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
_LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)


def rotation_throughput(run_dir: Path) -> tuple[float, int, int, float, float]:
    """(seconds, steps, atoms, sphere-steps/s, share of all loop time) of the last run
    block of ``log.liggghts``."""
    loops = _LOOP.findall((run_dir / "log.liggghts").read_text(errors="replace"))
    if not loops:
        raise SystemExit(f"{run_dir}/log.liggghts: no 'Loop time' line")
    t, _procs, steps, atoms = loops[-1]
    share = float(t) / sum(float(x[0]) for x in loops)
    return float(t), int(steps), int(atoms), int(steps) * int(atoms) / float(t), share


def compare_rotation(lig: Path, ref: Path) -> None:
    """Print the last common dump of two runs that started from the same bed."""
    import numpy as np

    from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths

    frames = {}
    for name, run in (("liggghts", lig), ("reference", ref)):
        frames[name] = {
            f.step: f for f in iter_dump_frames(sorted_dump_paths(run.glob("post/dump.*.txt")))
        }
    steps = sorted(set(frames["liggghts"]) & set(frames["reference"]))
    print(
        f"{'step':>8} {'engine':<10} {'sum q [C]':>12} {'wall coll.':>10} {'pair coll.':>10} "
        f"{'mean |dx| [m]':>14}"
    )
    for step in steps:
        a, b = frames["liggghts"][step], frames["reference"][step]
        dx = np.sqrt((a["x"] - b["x"]) ** 2 + (a["y"] - b["y"]) ** 2 + (a["z"] - b["z"]) ** 2)
        for name, f in (("liggghts", a), ("reference", b)):
            print(
                f"{step:>8d} {name:<10} {f['f_tribo[1]'].sum():>12.4e} "
                f"{f['f_tribo[2]'].sum():>10.0f} {f['f_tribo[3]'].sum() / 2:>10.0f} "
                f"{dx.mean():>14.3e}"
            )


def render(run_dir: Path, args: argparse.Namespace) -> None:
    from tribodem.cli import main

    sets = [
        f"particles.count={args.particles}",
        f"run.stiffness_scale={args.stiffness}",
        f"run.duration={args.duration}",
        f"run.dump_interval={args.duration / args.dumps}",
        f"run.settle_velocity={args.settle_velocity}",
        f"run.settle_max_time={args.settle_max_time}",
    ]
    argv = ["deck", str(ROOT / "cases" / "quick.toml"), "-o", str(run_dir), "--force"]
    for s in sets:
        argv += ["--set", s]
    if main(argv) != 0:
        raise SystemExit("tribodem deck failed")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--particles", type=int, default=300)
    p.add_argument("--duration", type=float, default=0.005, help="rotation time [s]")
    p.add_argument("--stiffness", type=float, default=1e-3, help="run.stiffness_scale")
    p.add_argument("--settle-velocity", type=float, default=0.02, help="[m/s]")
    p.add_argument("--settle-max-time", type=float, default=0.05, help="[s]")
    p.add_argument("--keep", default=None, help="keep both run directories under DIR")
    p.add_argument("--dumps", type=int, default=1, help="dumps during the rotation")
    p.add_argument("--skip-liggghts", action="store_true")
    p.add_argument(
        "--same-bed",
        action="store_true",
        help="start the reference from LIGGGHTS' settled bed (its charge-start dump) "
        "and print how the two rotation phases compare",
    )
    args = p.parse_args()

    base = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench-engines-"))
    base.mkdir(parents=True, exist_ok=True)
    results = {}
    try:
        if not args.skip_liggghts:
            from tribodem.deck.simulate import simulate

            lig = base / "liggghts"
            render(lig, args)
            t0 = time.monotonic()
            cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
            simulate(lig, nprocs=1, report=None)
            cpu = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - cpu0
            print(f"liggghts: whole run {time.monotonic() - t0:.1f} s", file=sys.stderr)
            t, steps, atoms, rate, share = rotation_throughput(lig)
            results["liggghts"] = (t, steps, atoms, rate, steps * atoms / (cpu * share))
        from tribodem.refdem.run import simulate_reference

        ref = base / "reference"
        render(ref, args)
        t0 = time.monotonic()
        start_from = base / "liggghts" if args.same_bed and not args.skip_liggghts else None
        simulate_reference(ref, report=None, start_from=start_from)
        print(f"reference: whole run {time.monotonic() - t0:.1f} s", file=sys.stderr)
        t, steps, atoms, rate, _share = rotation_throughput(ref)
        info = json.loads((ref / "run.json").read_text())["reference"]
        results["reference"] = (t, steps, atoms, rate, steps * atoms / info["rotation_cpu_seconds"])
    finally:
        if not args.keep:
            shutil.rmtree(base, ignore_errors=True)
    print(
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (wall-clock rates "
        "suffer from other jobs; CPU rates less so)"
    )
    print(
        f"{'engine':<10} {'steps':>7} {'spheres':>8} {'seconds':>9} {'sphere-steps/s':>15} "
        f"{'per CPU-s':>12}"
    )
    for name, (t, steps, atoms, rate, cpu_rate) in results.items():
        print(f"{name:<10} {steps:>7d} {atoms:>8d} {t:>9.2f} {rate:>15.3e} {cpu_rate:>12.3e}")
    if len(results) == 2:
        wall = results["reference"][3] / results["liggghts"][3]
        cpu = results["reference"][4] / results["liggghts"][4]
        print(f"reference / liggghts = {wall:.3f} wall-clock, {cpu:.3f} CPU (goal >= 0.2)")
    if args.same_bed and len(results) == 2 and args.keep:
        compare_rotation(base / "liggghts", base / "reference")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
