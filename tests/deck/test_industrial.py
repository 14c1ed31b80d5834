"""cases/industrial.toml renders: its grid per rank count, a job.slurm for 256 ranks and the
estimate. The paper shape is replaced by an analytic ellipsoid (the preset's generation
takes minutes); the drum, the counts and the run are the case's."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tribodem.case import load_case, resolve_case
from tribodem.cli import main
from tribodem.deck import deck_context, render_deck
from tribodem.deck.cost import estimate
from tribodem.deck.grid import case_bed, choose_grid
from tribodem.deck.slurm import slurm_script

CASE = Path(__file__).resolve().parents[2] / "cases" / "industrial.toml"


@pytest.fixture
def industrial(particle_stl):
    """The industrial case with ellipsoids of 2.4/1.9/1.4 mm (scale 10, 8, 6), one sphere each."""
    sets = [f"particles.shape={particle_stl}", "particles.spheres=1"]
    sets += [f"particles.{i}.scale={s}" for i, s in ((1, 6.0), (2, 8.0), (3, 10.0))]
    return resolve_case(load_case(CASE, overrides=sets), check=False)


def test_case_is_a_big_drum():
    case = load_case(CASE)
    assert (case.drum.diameter, case.drum.length, case.drum.rpm) == (0.2, 0.3, 20.0)
    assert sum(k.count for k in case.particles) == 131100
    assert [k.scale * 0.4e-3 for k in case.particles] == pytest.approx(
        [2e-3, 3e-3, 4e-3], rel=1e-12, abs=0
    )  # D_max of shape I is 0.4 mm
    assert case.run.processors == "auto"


def test_deck_carries_the_grid_of_every_rank_count(industrial):
    deck = render_deck(deck_context(industrial, ["a.spheres", "b.spheres", "c.spheres"]))
    table = dict(
        re.findall(r'^if "0\$\{tribodem_np\} == (\d+)" then "processors ([\d ]+)"', deck, re.M)
    )
    bed = case_bed(industrial)
    for p in ("2", "64", "256", "1024"):
        assert table[p] == choose_grid(bed, int(p)).text()
    assert all(g.split()[2] == "1" for g in table.values())  # never cut across the height
    assert "create_box 4 domain" in deck  # three kinds and the drum


def test_job_script_for_256_ranks(industrial, tmp_path):
    script = slurm_script(industrial, tmp_path / "run", nprocs=256, driver=Path("/bin/true"))
    sb = dict(re.findall(r"^#SBATCH --([a-z-]+)=(\S+)$", script, re.M))
    e = estimate(industrial, 256)
    assert sb["ntasks"] == "256"
    mem = int(sb["mem-per-cpu"].rstrip("M"))
    assert mem == pytest.approx(1.5 * e.memory_per_rank / 1e6 + 100, abs=1)
    hours, minutes, _ = (int(v) for v in sb["time"].split(":"))
    assert hours * 60 + minutes >= (2 * e.wall_seconds + 1800) / 60
    assert f"Processor grid at 256 ranks: {e.grid}" in script


def test_estimate_on_256_ranks(industrial, capsys, particle_stl):
    e = estimate(industrial, 256)
    assert e.spheres == 131100 and e.atoms_per_rank == pytest.approx(131100 / 256, rel=1e-12)
    assert e.grid == choose_grid(case_bed(industrial), 256).text()
    assert e.core_hours == pytest.approx(e.wall_seconds * 256 / 3600, rel=1e-12, abs=0)
    sets = [f"particles.shape={particle_stl}", "particles.spheres=1"]
    argv = ["estimate", str(CASE), "--np", "256"]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    out = capsys.readouterr().out
    for word in ("memory", "steps", "core-hours", "grid", "per rank"):
        assert word in out
