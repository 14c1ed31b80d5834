"""``[drum] motion = "rotate"`` in LIGGGHTS: the mesh turns from the charge start at ω, and a
resumed run (``read_restart``) continues at the angle it had (marker liggghts)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from tribodem.analysis.dump import iter_dump_frames
from tribodem.deck.rundir import write_run_dir
from tribodem.deck.simulate import simulate
from tribodem.errors import EngineError

pytestmark = pytest.mark.liggghts

RPM = 300.0  # [1/min]: 0.63 rad over the 0.02 s of the run


@pytest.fixture(autouse=True)
def _driver():
    from tribodem.engine import find_driver

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")


def _vertices(path: Path) -> np.ndarray:
    """Vertices (n, 3) [m] of an ASCII STL, in file order."""
    rows = [ln.split()[1:] for ln in path.read_text().splitlines() if ln.split()[:1] == ["vertex"]]
    return np.array(rows, dtype=float)


def _angle(v0: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle [rad] about +x that takes each vertex of ``v0`` to ``v`` (off-axis ones)."""
    off = np.hypot(v0[:, 1], v0[:, 2]) > 1e-6
    a = np.arctan2(v[off, 2], v[off, 1]) - np.arctan2(v0[off, 2], v0[off, 1])
    return np.angle(np.exp(1j * a))


def _frames(run: Path) -> dict:
    return {f.step: f for f in iter_dump_frames(sorted((run / "post").glob("dump.*.txt")))}


def test_the_mesh_turns_from_the_charge_start_and_a_resume_continues_it(make_resolved, tmp_path):
    res = make_resolved(
        kinds=(("a", 12, 1),),
        run="settle_velocity = 1e-9\nsettle_min_time = 0.0\nsettle_check_interval = 2e-4\n"
        "settle_max_time = 3e-4\n",
        overrides=[
            "drum.motion=rotate",
            f"drum.rpm={RPM}",
            "run.duration=0.02",
            "run.dump_interval=0.005",
            "run.restart_interval=0.01",
        ],
    )
    whole, resumed = tmp_path / "whole", tmp_path / "resumed"
    write_run_dir(res, whole)
    # the test also dumps the drum mesh (ASCII STL) with the particles
    deck = (whole / "in.tribodem").read_text()
    mesh_dump = f"dump dmesh all mesh/stl {res.dump_steps} post/mesh.*.stl drum\n"
    assert deck.count("run ${end_step} upto\n") == 1
    run_line = "run ${end_step} upto\n"
    (whole / "in.tribodem").write_text(deck.replace(run_line, mesh_dump + run_line))
    shutil.copytree(whole, resumed)
    out = simulate(whole, report=None)

    # the mesh turns at ω about +x from the charge start: angle ω (step - start) dt
    v0 = _vertices(whole / "drum.stl")
    meshes = sorted((whole / "post").glob("mesh.*.stl"), key=lambda p: int(p.name.split(".")[1]))
    assert len(meshes) >= 3
    omega = 2.0 * math.pi * RPM / 60.0
    for path in meshes:
        step = int(path.name.split(".")[1])
        angle = _angle(v0, _vertices(path))
        want = omega * (step - out.charge_start_step) * res.timestep
        # the STL dump prints 6 digits: ~1e-6 rad
        assert np.abs(angle - want).max() < 1e-5, path.name
    assert want > 0.4

    # resume the copy from the middle restart: the same mesh and particles at every dump
    mid = sorted(int(p.name.split(".")[1]) for p in (whole / "restart").glob("tribodem.*.restart"))[
        0
    ]
    assert out.charge_start_step < mid < out.end_step
    shutil.copy(whole / "charge_start.txt", resumed)
    shutil.copy(whole / "restart" / f"tribodem.{mid}.restart", resumed / "restart")
    (resumed / "log.liggghts").write_text("")
    again = simulate(resumed, resume=True, report=None)
    assert again.resumed_from == f"tribodem.{mid}.restart"
    later = [p for p in meshes if int(p.name.split(".")[1]) > mid]
    assert later
    for path in later:
        assert np.array_equal(_vertices(path), _vertices(resumed / "post" / path.name))
    a, b = _frames(whole), _frames(resumed)
    steps = [s for s in a if s > mid]
    assert steps and set(steps) <= set(b)
    for s in steps:
        for col in ("x", "y", "z", "f_tribo[1]", "f_tribo[2]"):
            assert np.array_equal(a[s][col], b[s][col]), (s, col)
    assert a[max(steps)]["f_tribo[2]"].sum() > 0  # the wall charged them on the way
