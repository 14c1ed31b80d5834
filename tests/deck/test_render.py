"""Rendering: the number filter, StrictUndefined, the deck's values, run.json and job.slurm."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess

import jinja2
import numpy as np
import pytest

from tribodem.deck import deck_context, num, render_deck
from tribodem.deck.render import prime_seeds
from tribodem.deck.rundir import write_run_dir
from tribodem.errors import OutputError
from tribodem.physics.hertz import rayleigh_time


def test_num_formats_round_trip_and_rejects_non_numbers():
    assert num(1e-6) == "1e-06" and float(num(0.1 + 0.2)) == 0.1 + 0.2
    assert num(3) == "3" and num(np.int64(7)) == "7"
    assert num([1, 2.5, np.float64(3e-9)]) == "1 2.5 3e-09"
    for bad in ("1.0", True, math.nan, math.inf):
        with pytest.raises((TypeError, ValueError)):
            num(bad)


def test_prime_seeds_are_distinct_primes_above_10000():
    seeds = prime_seeds(12345, 9)
    assert len(set(seeds)) == 9 and min(seeds) > 10000
    assert all(all(s % p for p in range(2, math.isqrt(s) + 1)) for s in seeds)
    assert seeds == prime_seeds(12345, 9) and seeds != prime_seeds(12346, 9)


def test_missing_value_is_an_error(make_resolved):
    ctx = deck_context(make_resolved(), ["particles/a.spheres"])
    del ctx["k_s"]
    with pytest.raises(jinja2.UndefinedError):
        render_deck(ctx)


def test_deck_carries_the_case_values(make_resolved):
    res = make_resolved(
        kinds=(("a", 12, 1), ("b", 5, 1)),
        overrides=["particles.b.restitution=0.9", "particles.b.work_function=4.6"],
    )
    deck = render_deck(deck_context(res, ["particles/a.spheres", "particles/b.spheres"]))
    assert "create_box 3 domain" in deck
    # youngsModulus: real × 1e-3 for both kinds and the drum
    assert "youngsModulus peratomtype 8700000.0 8700000.0 210000000.0" in deck
    # restitution table: mean of two kinds, the drum value against the wall
    assert "coefficientRestitution peratomtypepair 3 0.5 0.7 0.5 0.7 0.9 0.5 0.5 0.5 0.5" in deck
    g = res.kinds[0].geometry
    t_r = rayleigh_time(g.r_min, 1500.0, 8.7e6, 0.3)
    step = float(re.search(r"^timestep (\S+)$", deck, re.M).group(1))
    assert step == pytest.approx(0.15 * t_r, rel=1e-12, abs=0)
    tribo = re.search(r"^fix tribo all tribocharge (.*?)gain_cap none$", deck, re.M | re.S).group(1)
    # material values as fix property/global (docs/fix_tribocharge.md#material-values)
    assert "\nfix m5 all property/global workFunction peratomtype 4.52 4.6 4.7\n" in deck
    real = "youngsModulusOriginal peratomtype 8700000000.0 8700000000.0 210000000000.0\n"
    assert f"\nfix m6 all property/global {real}fix tribo all tribocharge" in deck
    assert "work_function" not in tribo.replace("wall_work_function", "")
    assert f"a_sp {num(g.a_sp)} {num(res.kinds[1].geometry.a_sp)} " in tribo
    assert "    stiffness_correction impact &\n" in tribo and "youngs_real" not in tribo
    assert "particles_in_region 12 region ins" in deck and "particles_in_region 17 region" in deck
    assert '"${natoms} >= 17"' in deck  # second kind inserted until all 17 spheres exist
    # drum.motion = "rotate" (the default): the mesh turns once per 60/rpm s
    turn = r"^fix turn all move/mesh mesh drum rotate origin 0 0 0 axis 1 0 0 period (\S+)$"
    assert float(re.search(turn, deck, re.M).group(1)) == pytest.approx(60 / 30, rel=1e-6, abs=0)
    assert (
        f"dump dmp all custom {res.dump_steps} post/dump.*.txt id mol type x y z vx vy vz "
        "radius f_tribo[1] f_tribo[2] f_tribo[3]"
    ) in deck
    assert "soft_particles" not in deck and "hard_particles yes" not in deck  # 8.7e6 .. 2.1e8 Pa


def test_full_modulus_needs_hard_particles_and_no_correction(make_resolved):
    res = make_resolved(overrides=["run.stiffness_scale=1.0", "run.timestep=1e-8"])
    deck = render_deck(deck_context(res, ["particles/a.spheres"]))
    assert "hard_particles yes" in deck and "stiffness_correction" not in deck


def test_run_directory_contents_and_manifest(make_resolved, tmp_path):
    res = make_resolved()
    run = tmp_path / "run"
    write_run_dir(res, run)
    for name in (
        "in.tribodem",
        "case.toml",
        "run.json",
        "drum.stl",
        "job.slurm",
        "particles/a.spheres",
        "particles/a.stl",
    ):
        assert (run / name).is_file(), name
    assert (run / "post").is_dir() and (run / "restart").is_dir()
    m = json.loads((run / "run.json").read_text())
    for key in (
        "case_name",
        "engine",
        "dump_glob",
        "log",
        "timestep",
        "thermo_columns",
        "dump_columns",
        "particle_types",
        "drum",
        "charge",
    ):
        assert key in m
    assert "charge_start_step" not in m  # known only once settling ends
    assert m["engine"] == "liggghts" and m["dump_glob"] == "post/dump.*.txt"
    assert m["thermo_columns"]["wall_charge"] == "f_tribo[1]"
    assert m["dump_columns"] == {
        "charge": "f_tribo[1]",
        "wall_collisions": "f_tribo[2]",
        "pair_collisions": "f_tribo[3]",
    }
    p = m["particle_types"]["1"]
    d = res.kinds[0].geometry.descriptors
    assert p["area"] == d.area and p["nspheres"] == 1 and p["count"] == 12
    assert p["a_sp"] == d.area and p["mass"] == pytest.approx(1500 * d.volume, rel=1e-6, abs=0)
    assert m["drum"]["triangles"] == 504 and m["charge"]["k_s"] == 0.02
    lines = [
        ln
        for ln in (run / "particles/a.spheres").read_text().splitlines()
        if not ln.startswith("#")
    ]
    assert np.allclose(np.array([ln.split() for ln in lines], float), res.kinds[0].geometry.spheres)
    stl = (run / "drum.stl").read_text()
    assert stl.startswith("solid drum") and stl.count("facet normal") == 504


def test_never_overwrites_without_force(make_resolved, tmp_path):
    res = make_resolved()
    run = tmp_path / "run"
    write_run_dir(res, run)
    (run / "log.liggghts").write_text("old")
    with pytest.raises(OutputError, match=r"already holds a run.*--force"):
        write_run_dir(res, run)
    write_run_dir(res, run, force=True)
    assert not (run / "log.liggghts").exists()  # the old run's outputs are gone


def test_slurm_script_is_well_formed(make_resolved, tmp_path):
    run = tmp_path / "run"
    write_run_dir(make_resolved(), run, nprocs=8)
    script = (run / "job.slurm").read_text()
    assert script.startswith("#!/bin/bash\n")
    assert subprocess.run(["bash", "-n", str(run / "job.slurm")]).returncode == 0
    sb = dict(re.findall(r"^#SBATCH --([a-z-]+)=(\S+)$", script, re.M))
    assert sb["ntasks"] == "8" and sb["job-name"] == "tribodem-deck-test"
    assert re.fullmatch(r"\d\d:\d\d:00", sb["time"])
    assert re.search(
        r'^mpirun -np "\$\{SLURM_NTASKS:-8\}" "\$DRIVER" -in in.tribodem '
        r"-log log.liggghts",
        script,
        re.M,
    )
    assert f"cd {run.resolve()}" in script
    if shutil.which("shellcheck"):
        assert subprocess.run(["shellcheck", str(run / "job.slurm")]).returncode == 0
