"""Cost of fix tribocharge in the paper's drum: 300 bodies x 8 spheres (docs/model.md#dem-contact).

Settles 300 cube-corner 8-sphere bodies in the 3 mm x 5 mm, 504-triangle drum once
(without the fix), writes one restart file, then runs the same rotating-drum deck from
that restart twice, without and with ``fix tribocharge``, under ``modify_timing on``.
Prints the loop times, the fix's own share of the step (LIGGGHTS' per-fix timing) and
the slow-down. E = 8.7e6 Pa (E/1000), dt = 6e-7 s, 30 rpm (static mesh with
``surface_ang_vel``).

    python benchmarks/bench_fix_cost.py [--steps 10000] [--np 1] [--workdir DIR]
        [--tribo-extra "law fresh_area" | "rolling_renewal 1"] [--dump]

``--dump`` makes the runs with the fix print thermo rows with 17 significant digits and
write the final per-atom state (``final.with``: positions, velocities, spins, the fix's
five per-atom columns, sorted by id, 17 digits), so that two builds of the plugin can be
compared byte for byte (``log.with``'s thermo rows and ``final.with``).
"""

from __future__ import annotations

import argparse
import math
import re
import resource
import subprocess
import sys
import tempfile
from pathlib import Path

from tribodem.engine import run_deck

RADIUS = 8.5e-5  # primary sphere radius [m]
OFFSET = 6.5e-5  # cube-corner offset of the sphere centres [m]; D_max ~ 0.40 mm
VOLUME = 1.84e-11  # particle III volume (the paper's Table 1) [m^3]
DENSITY = 1500.0  # [kg/m^3]
A_SP = 3.63e-7 / 8  # A_p / n_p of particle III [m^2]

HEADER = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
"""

COMMON = """neighbor 4e-5 bin
neigh_modify delay 0
hard_particles yes
fix m1 all property/global youngsModulus peratomtype 8.7e6 2.1e8
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.8 0.8 0.8 0.8
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 6e-7
"""


# insert/pack tops the drum up to 300 bodies (a second pass fills what the first missed)
INSERT = (
    "fix {name} all insert/pack seed {seed} distributiontemplate pdd insert_every once "
    "overlapcheck yes all_in yes orientation random region ins particles_in_region 300 "
    "ntry_mc 10000\n"
)


def _settle_deck(settle_steps: int) -> str:
    mass = DENSITY * VOLUME
    inertia = 0.4 * mass * (0.5 * (6 * VOLUME / math.pi) ** (1 / 3)) ** 2
    return (
        HEADER
        + "region domain block -2.6e-3 2.6e-3 -1.6e-3 1.6e-3 -1.6e-3 1.6e-3 units box\n"
        + "create_box 2 domain\n"
        + COMMON
        + "fix cad all mesh/surface file drum.stl type 2\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes cad\n"
        + "fix pts all particletemplate/multisphere 15485863 atom_type 1 density constant 1500 "
        + "nspheres 8 ntry 1000000 spheres file cube.txt scale 1.0 type 1 "
        + f"mass {mass!r} inertia_tensor {inertia!r} 0 0 {inertia!r} 0 {inertia!r} use_density\n"
        + "fix pdd all particledistribution/discrete 32452843 1 pts 1.0\n"
        + "region ins cylinder x 0 0 1.45e-3 -2.45e-3 2.45e-3 units box\n"
        + INSERT.format(name="ins1", seed=49979687)
        + "fix ms all multisphere\n"
        + "fix grav all gravity 9.81 vector 0 0 -1\n"
        + "thermo_style custom step atoms ke\nthermo 5000\n"
        + "run 5000\n"
        + "unfix ins1\n"
        + INSERT.format(name="ins2", seed=67867967)
        + f"run {settle_steps - 5000}\n"
        + "write_restart settled.restart\n"
    )


# final per-atom state of --dump: enough columns to see any change of the fix's results
DUMP_COLUMNS = (
    "id type x y z vx vy vz omegax omegay omegaz "
    "f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[4] f_tribo[5]"
)


def _dump_lines() -> str:
    ncol = len(DUMP_COLUMNS.split())
    fmt = " ".join(["%d", "%d"] + ["%.17g"] * (ncol - 2))
    return f'write_dump all custom final.with {DUMP_COLUMNS} modify sort id format "{fmt}"\n'


def _drum_deck(steps: int, with_fix: bool, tribo_extra: str = "", dump: bool = False) -> str:
    tribo = (
        "fix tribo all tribocharge k_s 0.02 work_function 4.52 4.70 "
        f"a_sp {A_SP!r} {A_SP!r} gap_wall 130e-9 gap_particle 260e-9 image_factor 2 "
        "n_meshes 1 meshes cad wall_work_function 4.70 mesh_spin cad 3.141592653589793 1 0 0 "
        f"stiffness_correction impact youngs_real 8.7e9 2.1e11 {tribo_extra}\n"
        "thermo_style custom step atoms f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[4] f_tribo[5]\n"
        if with_fix
        else "thermo_style custom step atoms ke\n"
    )
    return (
        "atom_modify map array\nread_restart settled.restart\n"
        + "newton off\ncommunicate single vel yes\n"
        + COMMON
        + "fix cad all mesh/surface file drum.stl type 2 "
        + "surface_ang_vel origin 0 0 0 axis 1 0 0 omega 3.141592653589793\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes cad\n"
        + "fix ms all multisphere\n"
        + "fix grav all gravity 9.81 vector 0 0 -1\n"
        + tribo
        + ("thermo_modify format float %.17g\n" if dump and with_fix else "")
        + "thermo 1000\nmodify_timing on\n"
        + f"run {steps}\n"
        + (_dump_lines() if dump and with_fix else "")
    )


def _loop_time(text: str) -> float:
    return float(re.findall(r"Loop time of (\S+) on", text)[-1])


def _fix_time(text: str, fix_id: str) -> float:
    found = re.findall(rf"^Fix {re.escape(fix_id)} \S+ time \(%\) = (\S+) \((\S+)\)", text, re.M)
    return float(found[-1][0])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10000, help="timed steps per run")
    parser.add_argument("--settle-steps", type=int, default=40000, help="settling steps")
    parser.add_argument("--np", dest="nprocs", type=int, default=1, help="MPI ranks")
    parser.add_argument("--repeat", type=int, default=3, help="runs per variant (min is kept)")
    parser.add_argument("--workdir", default=None, help="keep the runs here")
    parser.add_argument(
        "--tribo-extra", default="", help="appended to the fix line, e.g. 'law fresh_area'"
    )
    parser.add_argument(
        "--dump",
        action="store_true",
        help="17-digit thermo rows and the final per-atom state (final.with) to compare builds",
    )
    args = parser.parse_args(argv)

    with tempfile.TemporaryDirectory(prefix="bench-fix-") as tmp:
        work = Path(args.workdir) if args.workdir else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        subprocess.run(
            [
                sys.executable,
                "-m",
                "tribodem",
                "drum",
                "--diameter",
                "3e-3",
                "--length",
                "5e-3",
                "--triangles",
                "504",
                "-o",
                str(work / "drum.stl"),
                "--force",
            ],
            check=True,
            capture_output=True,
        )
        corners = [
            (sx * OFFSET, sy * OFFSET, sz * OFFSET)
            for sx in (-1, 1)
            for sy in (-1, 1)
            for sz in (-1, 1)
        ]
        (work / "cube.txt").write_text(
            "".join(f"{x!r} {y!r} {z!r} {RADIUS!r}\n" for x, y, z in corners), encoding="ascii"
        )
        if not (work / "settled.restart").is_file():
            (work / "in.settle").write_text(_settle_deck(args.settle_steps), encoding="ascii")
            settled = run_deck(work / "in.settle", log="log.settle")
            atoms = re.findall(r"with (\d+) atoms", settled.stdout)
            print(f"settled: {atoms[-1] if atoms else '?'} atoms after {args.settle_steps} steps")
        times: dict[str, float] = {"without": math.inf, "with": math.inf}
        cpu: dict[str, float] = {"without": math.inf, "with": math.inf}
        fix_time, last = math.nan, []
        for _ in range(args.repeat):  # alternate, keep the fastest of each (shared machine)
            for with_fix in (False, True):
                name = "with" if with_fix else "without"
                deck = work / f"in.drum_{name}"
                deck.write_text(
                    _drum_deck(args.steps, with_fix, args.tribo_extra, args.dump), encoding="ascii"
                )
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                res = run_deck(deck, nprocs=args.nprocs, log=f"log.{name}")
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu[name] = min(cpu[name], after.ru_utime - before.ru_utime)
                loop = _loop_time(res.stdout)
                if loop < times[name]:
                    times[name] = loop
                    if with_fix:
                        fix_time = _fix_time(res.stdout, "tribo")
                        lines = res.stdout.splitlines()
                        loop_at = max(k for k, ln in enumerate(lines) if ln.startswith("Loop time"))
                        last = [lines[loop_at - 1]]
        share = fix_time / times["with"]
        slowdown = times["with"] / times["without"] - 1.0
        print(
            f"{args.steps} steps on {args.nprocs} rank(s), 300 x 8 spheres, 504 triangles, "
            f"fastest of {args.repeat} runs each"
        )
        print(f"loop time without fix: {times['without']:.3f} s")
        print(f"loop time with fix:    {times['with']:.3f} s")
        print(
            f"fix tribocharge time:  {fix_time:.3f} s = {100 * share:.1f} % of the step "
            "(modify_timing)"
        )
        print(f"slow-down with fix:    {100 * slowdown:+.1f} % (loop wall time)")
        print(
            f"user CPU time of the whole run: {cpu['without']:.3f} s without, {cpu['with']:.3f} s "
            f"with the fix ({100 * (cpu['with'] / cpu['without'] - 1):+.1f} %, insensitive to "
            "other load on the machine)"
        )
        if last:
            print("last thermo row (step atoms q_wall q_particles n_wall n_pair g_max):")
            print(f"  {last[-1].strip()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
