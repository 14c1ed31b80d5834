"""Rendered decks run in Debian's LIGGGHTS through liggghts-tribo (short runs, marker liggghts)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tribodem.deck.rundir import write_run_dir
from tribodem.deck.simulate import simulate
from tribodem.errors import EngineError

pytestmark = pytest.mark.liggghts

DUMP_COLUMNS = "id mol type x y z vx vy vz radius f_tribo[1] f_tribo[2] f_tribo[3]".split()


@pytest.fixture(autouse=True)
def _driver():
    from tribodem.engine import find_driver

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")


def _thermo(log: Path) -> list[dict[str, float]]:
    """Thermo rows by column; LIGGGHTS prints f_tribo[1] as tribo[1] and v_tcharge as tcharge."""
    rows, header = [], None
    for line in log.read_text(errors="replace").splitlines():
        toks = line.split()
        if toks[:1] == ["Step"]:
            header = toks
        elif header and len(toks) == len(header) and toks[0].isdigit():
            rows.append(dict(zip(header, map(float, toks), strict=True)))
        elif toks[:2] == ["Loop", "time"]:
            header = None
    return rows


def _dump(path: Path) -> tuple[int, list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    cols = lines[8].split()[2:]
    return int(lines[1]), cols, np.array([ln.split() for ln in lines[9:]], dtype=float)


def _settle_lines(run: Path) -> list[tuple[float, float]]:
    pat = re.compile(r"^tribodem settle: time (\S+) s, largest speed (\S+) m/s", re.M)
    return [(float(t), float(v)) for t, v in pat.findall((run / "log.stdout").read_text())]


def test_settles_on_the_criterion_then_charges(make_resolved, tmp_path):
    threshold = 1e-2
    res = make_resolved(
        kinds=(("a", 12, 4),),
        run=f"settle_velocity = {threshold}\nsettle_check_interval = 5e-4\nsettle_max_time = 0.3\n",
        overrides=["run.duration=2e-3", "run.dump_interval=1e-3"],
    )
    run = tmp_path / "run"
    write_run_dir(res, run)
    out = simulate(run, report=None)
    checks = _settle_lines(run)
    t_min = res.settle_min_time
    # stopped at the first check that met the criterion, not after a fixed count
    first_ok = next(i for i, (t, v) in enumerate(checks) if t >= t_min and v < threshold)
    assert first_ok == len(checks) - 1 and len(checks) > 2
    assert "WARNING: tribodem: not settled" not in (run / "log.stdout").read_text()
    manifest = json.loads((run / "run.json").read_text())
    start = int((run / "charge_start.txt").read_text())
    assert manifest["charge_start_step"] == start == out.charge_start_step
    assert manifest["status"] == "complete"
    assert out.end_step == start + res.rotate_steps
    # the settling checks ran every settle_check_steps from the end of insertion, then the
    # bed settled on to the next multiple of the dump interval (one instant per row)
    settled = res.settle_check_steps * (1 + len(checks))
    assert start == -(-settled // res.dump_steps) * res.dump_steps
    dumps = sorted((run / "post").glob("dump.*.txt"), key=lambda p: int(p.name.split(".")[1]))
    step0, cols, data = _dump(dumps[0])
    assert step0 == start and cols == DUMP_COLUMNS and len(data) == 12 * 4
    assert np.all(data[:, 10] == 0.0)  # no charge before rotation starts
    rows = [r for r in _thermo(run / "log.liggghts") if "tribo[1]" in r]
    assert rows and max(abs(r["tribo[1]"] + r["tribo[2]"]) for r in rows) <= 1e-25
    assert rows[-1]["tribo[3]"] > 0  # the bed touches the wall: collisions were counted
    _, _, last = _dump(dumps[-1])
    assert (
        last[:, 10].sum() == pytest.approx(rows[-1]["tribo[2]"], rel=1e-6, abs=1e-24)
        or int(dumps[-1].name.split(".")[1]) != rows[-1]["Step"]
    )


def test_two_kinds_of_multisphere_particles_run(make_resolved, tmp_path):
    res = make_resolved(
        kinds=(("big", 6, 4), ("small", 5, 1)),
        run="settle_velocity = 1e-9\nsettle_min_time = 0.0\n"
        "settle_check_interval = 2e-4\nsettle_max_time = 5e-4\n",
        overrides=["run.duration=3e-4", "run.dump_interval=3e-4", "run.vtk=true"],
    )
    run = tmp_path / "run"
    write_run_dir(res, run)
    simulate(run, report=None)
    text = (run / "log.stdout").read_text()
    assert "WARNING: tribodem: not settled after 0.0005 s" in text
    dumps = sorted((run / "post").glob("dump.*.txt"), key=lambda p: int(p.name.split(".")[1]))
    assert len(dumps) >= 2
    _, _, first = _dump(dumps[0])
    _, _, data = _dump(dumps[-1])
    types = data[:, 2].astype(int)
    assert (types == 1).sum() == 6 * 4 and (types == 2).sum() == 5 * 1
    ids, mols = data[:, 0].astype(int), data[:, 1].astype(int)
    for mol in np.unique(mols):  # atom ids of one body are consecutive (shared contract)
        mine = np.sort(ids[mols == mol])
        assert np.all(np.diff(mine) == 1)

    # bodies stay rigid (nve/sphere integrates only the lone spheres) while they move
    def shape(d, mol):
        x = d[d[:, 1] == mol][:, 3:6]
        return np.linalg.norm(x[:, None] - x[None], axis=2)

    moved = np.abs(first[:, 3:6] - data[:, 3:6]).max()
    assert moved > 1e-7
    for mol in np.unique(mols[mols > 0]):
        assert np.allclose(shape(first, mol), shape(data, mol), atol=1e-9)
    assert np.all(mols[types == 2] <= 0)  # lone spheres have no body
    vtk = sorted((run / "post" / "vtk").glob("particles_[0-9]*.vtk"))
    assert len(vtk) == len(dumps) and "tribo" in vtk[-1].read_text(errors="replace")
    radii = np.sort(np.unique(np.round(data[types == 1, 9], 12)))
    assert np.allclose(radii, np.sort(np.unique(np.round(res.kinds[0].geometry.spheres[:, 3], 12))))


def test_a_killed_run_resumes_from_its_last_restart(make_resolved, tmp_path):
    res = make_resolved(
        kinds=(("a", 12, 1),),
        run="settle_velocity = 1e-9\n"
        "settle_min_time = 0.0\nsettle_check_interval = 2e-4\n"
        "settle_max_time = 3e-4\n",
        overrides=["run.duration=0.03", "run.restart_interval=1e-3", "run.dump_interval=1e-3"],
    )
    run = tmp_path / "run"
    write_run_dir(res, run)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "tribodem", "simulate", str(run), "--quiet"],
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    while len(list((run / "restart").glob("tribodem.*.restart"))) < 2:
        assert proc.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (run / "done.txt").exists()
    with pytest.raises(EngineError, match=r"already started.*--resume"):
        simulate(run, report=None)
    restarts = sorted(int(p.name.split(".")[1]) for p in (run / "restart").glob("tribodem.*"))
    # as if the kill came while the newest restart was written: cut it short
    newest = run / "restart" / f"tribodem.{restarts[-1]}.restart"
    newest.write_bytes(newest.read_bytes()[: newest.stat().st_size // 2])
    before = _thermo(run / "log.liggghts")
    out = simulate(run, resume=True, report=None)
    # the truncated newest restart is set aside and the one before is used
    assert out.resumed_from == f"tribodem.{restarts[-2]}.restart"
    assert (run / "restart" / f"{newest.name}.unreadable").is_file()
    resumed = restarts[-2]
    assert out.end_step == out.charge_start_step + res.rotate_steps
    rows = _thermo(run / "log.liggghts")[len(before) :]
    first = rows[0]
    assert first["Step"] == resumed
    # continued, not restarted: time since charge start and the collision count carry over
    assert first["tcharge"] == pytest.approx(
        (resumed - out.charge_start_step) * res.timestep, rel=1e-6, abs=0
    )  # 8-digit thermo
    earlier = [r for r in before if "tribo[3]" in r and r["Step"] <= resumed]
    later = [r for r in before if "tribo[3]" in r and r["Step"] >= resumed]
    assert earlier[-1]["tribo[3]"] <= first["tribo[3]"]
    if later:
        assert first["tribo[3]"] <= later[0]["tribo[3]"]
    assert rows[-1]["Step"] == out.end_step
    assert json.loads((run / "run.json").read_text())["status"] == "complete"


def test_liggghts_errors_are_surfaced(make_resolved, tmp_path):
    run = tmp_path / "run"
    write_run_dir(make_resolved(), run)
    deck = run / "in.tribodem"
    deck.write_text(
        deck.read_text().replace(
            "fix ms all multisphere", "fix ms all multisphere\nfix broken all no_such_style", 1
        )
    )
    with pytest.raises(EngineError, match=r"exit [1-9].*ERROR: Invalid fix style"):
        simulate(run, report=None)
    assert json.loads((run / "run.json").read_text())["status"] == "failed"


PAPER_CASES = [
    "pei2015-dmax-I",
    "pei2015-dmax-II",
    "pei2015-dmax-III",
    "pei2015-dmax-IV",
    "pei2015-sphere",
    "pei2015-dv-I",
    "pei2015-dv-II",
    "pei2015-dv-III",
    "pei2015-dv-IV",
]


@pytest.mark.parametrize("name", PAPER_CASES)
def test_paper_cases_render_and_start(name, tmp_path):
    """Each shipped case renders and runs a few hundred steps of each phase.

    For speed the test uses the fast "cover" sphere fit and 100 of the 300 particles
    (with cover spheres 300 particles need many insertion rounds while the first ones fall).
    """
    pytest.importorskip("tribodem.mesh.shapes")
    from tribodem.case import load_case, resolve_case

    path = Path(__file__).resolve().parents[2] / "cases" / f"{name}.toml"
    shipped = load_case(path)
    assert shipped.particles[0].count == 300 and shipped.drum.rpm == 30.0
    assert shipped.charge.k_s == 0.02 and shipped.drum.triangles == 504
    assert shipped.particles[0].spheres == (1 if name.endswith("sphere") else 8)
    case = load_case(
        path,
        overrides=[
            "particles.count=100",
            "particles.sphere_fit=cover",
            "particles.sphere_seeds=300",
            "run.settle_min_time=0.0",
            "run.settle_velocity=1e-9",
            "run.settle_check_interval=1e-4",
            "run.settle_max_time=1.5e-4",
            "run.duration=2e-4",
            "run.dump_interval=2e-4",
        ],
    )
    res = resolve_case(case)
    run = tmp_path / name
    write_run_dir(res, run)
    out = simulate(run, report=None)
    _, _, data = _dump(sorted((run / "post").glob("dump.*.txt"))[-1])
    labels = np.where(data[:, 1] > 0, data[:, 1], -data[:, 0])  # lone spheres: mol -1
    assert len(data) == res.natoms and len(np.unique(labels)) == 100
    assert out.end_step == out.charge_start_step + res.rotate_steps


def test_two_ranks_through_mpirun(make_resolved, tmp_path):
    import shutil

    if shutil.which("mpirun") is None:
        pytest.skip("mpirun not installed")
    res = make_resolved(
        kinds=(("a", 8, 4),),
        run="settle_velocity = 1e-9\nsettle_min_time = 0.0\nsettle_check_interval = 2e-4\n"
        "settle_max_time = 3e-4\n",
        overrides=["run.duration=3e-4", "run.dump_interval=3e-4"],
    )
    run = tmp_path / "run"
    write_run_dir(res, run)
    out = simulate(run, nprocs=2, report=None)
    assert out.command[0].endswith("mpirun") and "-np" in out.command
    assert re.search(r"\b2 by 1 by 1 MPI processor grid", (run / "log.stdout").read_text())
    _, _, data = _dump(sorted((run / "post").glob("dump.*.txt"))[-1])
    assert len(data) == 8 * 4
    assert json.loads((run / "run.json").read_text())["nprocs"] == 2
