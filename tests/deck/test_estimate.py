"""``tribodem estimate`` and :mod:`tribodem.deck.cost`: steps, wall time, core-hours and memory
against hand computations from the case's timestep and the model's constants."""

from __future__ import annotations

import json
import math

import pytest
from tests.deck.conftest import case_text

from tribodem.cli import main
from tribodem.deck import cost
from tribodem.deck.cost import estimate, ghost_ratio, step_seconds, useful_ranks


def test_steps_are_the_settling_guess_and_the_duration_over_the_timestep(make_resolved):
    res = make_resolved(overrides=["run.duration=0.02", "run.settle_max_time=0.1"])
    e = estimate(res)
    dt = res.timestep
    assert e.timestep == dt
    assert e.rotate_steps == round(0.02 / dt)
    assert e.settle_time == 0.1  # SETTLE_GUESS = 0.3 s, clipped to settle_max_time
    assert e.settle_steps == round(0.1 / dt) and e.steps == e.settle_steps + e.rotate_steps
    long = estimate(make_resolved(overrides=["run.settle_max_time=1.0"]))
    assert long.settle_time == cost.SETTLE_GUESS
    short = estimate(make_resolved(overrides=["run.settle_min_time=0.5"]))
    assert short.settle_time == 0.5  # at least the minimum settling time


def test_one_rank_wall_time_by_hand(make_resolved):
    for motion, factor in (("rotate", cost.ROTATING_MESH_FACTOR), ("surface", 1.0)):
        res = make_resolved(overrides=[f"drum.motion={motion}"])
        e = estimate(res)
        n = res.natoms
        per_step = cost.STEP_OVERHEAD + cost.ATOM_COST * n
        wall = (e.settle_steps + factor * e.rotate_steps) * per_step
        assert e.wall_seconds == pytest.approx(wall, rel=1e-12, abs=0)
        assert e.core_hours == pytest.approx(wall / 3600.0, rel=1e-12, abs=0)
        assert e.efficiency == 1.0 and e.ghost_ratio == 0.0
        assert e.memory_per_rank == pytest.approx(
            cost.MEMORY_BASE + cost.MEMORY_PER_ATOM * n, rel=1e-6, abs=0
        )
        assert e.rotating_mesh is (motion == "rotate")
        assert cost.estimate_seconds(res) == e.wall_seconds


def test_the_model_gives_the_measured_two_rank_figures():
    # 2,400 spheres, 1,200 per rank: 207 ghosts per rank, E(2) = 0.67 (module docstring)
    assert ghost_ratio(1200, 2) == pytest.approx(207 / 1200, rel=1e-12, abs=0)
    t1, t2 = step_seconds(2400, 1), step_seconds(2400, 2)
    assert t1 / (2 * t2) == pytest.approx(cost.PARALLEL_EFFICIENCY, rel=1e-12, abs=0)
    # memory per rank against the peak resident sizes measured (within 3 %)
    for natoms, nprocs, ghosts, measured in ((2400, 1, 0, 51.0e6), (320, 1, 0, 46.6e6)):
        model = cost.MEMORY_BASE + cost.MEMORY_PER_ATOM * (natoms / nprocs + ghosts)
        assert model == pytest.approx(measured, rel=0.03, abs=0)


def test_several_ranks_by_hand(make_resolved):
    res = make_resolved(overrides=["drum.motion=surface"])
    n_total = res.natoms
    for p in (2, 4, 8):  # n = N/P >= 1 (12 spheres)
        e = estimate(res, p)
        n = n_total / p
        g = cost.GHOST_FACE * min(6.0, math.log2(p)) / n ** (1 / 3)
        t = cost.STEP_OVERHEAD + cost.ATOM_COST * n * (1 + cost.GHOST_COST * g)
        assert e.ghost_ratio == pytest.approx(g, rel=1e-12, abs=0)
        assert e.seconds_per_step == pytest.approx(t, rel=1e-12, abs=0)
        assert e.wall_seconds == pytest.approx(e.steps * t, rel=1e-12, abs=0)
        assert e.core_hours == pytest.approx(e.steps * t * p / 3600, rel=1e-12, abs=0)
        assert e.efficiency == pytest.approx(step_seconds(n_total) / (p * t), rel=1e-12, abs=0)
        per_rank = cost.MEMORY_BASE + cost.MEMORY_PER_ATOM * n * (1 + g)
        assert e.memory_per_rank == pytest.approx(per_rank, rel=1e-12, abs=0)
        assert e.memory_total == pytest.approx(p * per_rank, rel=1e-12, abs=0)


def test_useful_ranks_is_where_the_efficiency_falls_below_one_half():
    for natoms in (320, 2400, 10**5, 10**6):
        p = useful_ranks(natoms)
        t1 = step_seconds(natoms)
        assert t1 / (p * step_seconds(natoms, p)) >= 0.5
        assert t1 / (2 * p * step_seconds(natoms, 2 * p)) < 0.5
    assert useful_ranks(10**6) > useful_ranks(2400)  # bigger beds scale further


@pytest.fixture
def case_file(particle_stl, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(case_text(particle_stl))
    return path


def test_cli_json_is_the_estimate(case_file, make_resolved, capsys):
    assert main(["estimate", str(case_file), "--np", "4", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    e = estimate(make_resolved(), 4)
    assert rec["nprocs"] == 4 and rec["steps"] == e.steps and rec["spheres"] == e.spheres
    assert rec["wall_seconds"] == pytest.approx(e.wall_seconds, rel=1e-12, abs=0)
    assert rec["core_hours"] == pytest.approx(e.core_hours, rel=1e-12, abs=0)
    assert rec["memory_total"] == pytest.approx(e.memory_total, rel=1e-12, abs=0)
    assert main(["estimate", str(case_file), "--json", "--set", "run.duration=0.02"]) == 0
    longer = json.loads(capsys.readouterr().out)
    assert longer["rotate_steps"] == round(0.02 / e.timestep) == 2 * e.rotate_steps


def test_cli_text_and_bad_np(case_file, capsys):
    assert main(["estimate", str(case_file), "--np", "2"]) == 0
    out = capsys.readouterr().out
    assert "primary spheres" in out and "core-hours" in out and "per rank" in out
    assert main(["estimate", str(case_file), "--np", "0"]) == 2
    err = capsys.readouterr().err
    assert err.strip() == "tribodem estimate: error: --np 0: must be >= 1"
