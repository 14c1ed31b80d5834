"""The parsers and ``analyse`` on real output of Debian's stock LIGGGHTS 3.8.

A tiny deck (343 spheres on a lattice, no plugin) dumps an atom-style variable
q = 1e-15 C · id · step/1000 as the charge and prints Σq in the thermo output, so every
number the analysis reports is known in closed form. This checks the real text layout
(right-aligned thermo headers without the c_/v_ prefix, trailing spaces, BOX BOUNDS ff,
plain spheres without ``mol``).
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess

import numpy as np
import pandas as pd
import pytest

from tribodem.cli import main

pytestmark = pytest.mark.liggghts

DECK = """\
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.002 0.002 -0.002 0.002 -0.002 0.002 units box
create_box 1 box
neighbor 0.0001 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5e6
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-6
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
region ins block -0.0015 0.0015 -0.0015 0.0015 -0.0015 0.0015 units box
lattice sc 0.0004
create_atoms 1 region ins
set group all diameter 0.0002 density 1500
fix tribo all property/atom tribo vector yes no no 0 2 3
variable q atom 1e-15*id*step/1000
compute qsum all reduce sum v_q
variable wall equal -c_qsum
fix integr all nve/sphere
thermo_style custom step time atoms ke c_qsum v_wall
thermo 200
thermo_modify lost ignore norm no
run 400
dump dmp all custom 200 post/dump.*.txt id type x y z vx vy vz radius v_q f_tribo[2] f_tribo[3]
run 1000
"""

D = 2e-4  # sphere diameter [m]
N = 343  # 7³ lattice sites at -1.2 … 1.2 mm


@pytest.fixture(scope="module")
def liggghts_run(tmp_path_factory):
    exe = shutil.which("liggghts")
    if exe is None:
        pytest.skip("Debian's liggghts is not installed")
    run = tmp_path_factory.mktemp("lig")
    (run / "post").mkdir()
    (run / "in.tribodem").write_text(DECK)
    with (run / "log.liggghts").open("w") as log:
        subprocess.run(
            [exe, "-in", "in.tribodem", "-log", "none"],
            cwd=run,
            stdout=log,
            stderr=subprocess.STDOUT,
            check=True,
            timeout=300,
        )
    area, mass = math.pi * D**2, 1500 * math.pi / 6 * D**3
    (run / "run.json").write_text(
        json.dumps(
            {
                "case_name": "liggghts-format-check",
                "engine": "liggghts",
                "dump_glob": "post/dump.*.txt",
                "log": "log.liggghts",
                "timestep": 1e-6,
                "charge_start_step": 400,
                "thermo_columns": {
                    "time": "time",
                    "wall_charge": "v_wall",
                    "particle_charge": "c_qsum",
                },
                "dump_columns": {"charge": "v_q"},
                "particle_types": {
                    "1": {"name": "sphere", "nspheres": 1, "area": area, "mass": mass}
                },
                "drum": {"diameter": 3e-3},
            }
        )
    )
    assert main(["analyse", str(run), "--quiet", "--no-figures"]) == 0
    return run, area, mass


def test_timeseries_of_a_real_liggghts_run(liggghts_run):
    run, area, mass = liggghts_run
    ts = pd.read_csv(run / "analysis/timeseries.csv")
    steps = np.arange(400, 1401, 200)
    np.testing.assert_array_equal(ts["step"], steps)
    np.testing.assert_allclose(ts["time"], (steps - 400) * 1e-6, atol=1e-15)
    q_total = 1e-15 * steps / 1000 * N * (N + 1) / 2
    # the dump writes 6 significant digits by default
    np.testing.assert_allclose(ts["particle_charge"], q_total, rtol=1e-5)
    np.testing.assert_allclose(ts["wall_charge"], -q_total, rtol=1e-5)
    np.testing.assert_allclose(ts["sigma_mean"], q_total / (N * area), rtol=1e-5)
    np.testing.assert_allclose(ts["charge_to_mass"], q_total / (N * mass), rtol=1e-5)
    np.testing.assert_array_equal(ts["tau"], 0.0)  # one sphere per particle
    assert (ts["n_particles"] == N).all()


def test_polar_map_of_a_real_liggghts_run(liggghts_run):
    run, _, _ = liggghts_run
    cells = pd.read_csv(run / "analysis/polar_maps.csv")
    # lattice: id − 1 = ix + 7 iy + 49 iz at −1.2 mm + 0.4 mm · i; the spheres fall ~10 µm,
    # which moves none across r = 1.5 mm
    ids = np.arange(1, N + 1)
    y = -1.2e-3 + 0.4e-3 * ((ids - 1) // 7 % 7)
    z = -1.2e-3 + 0.4e-3 * ((ids - 1) // 49)
    inside = np.hypot(y, z) <= 1.5e-3
    for step, group in cells.groupby("step"):
        expect = 1e-15 * step / 1000 * ids[inside].sum()
        assert group["charge"].sum() == pytest.approx(expect, rel=1e-5, abs=0)
        assert group["count"].sum() == inside.sum()
