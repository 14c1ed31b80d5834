"""Real short quick-case runs with fix tribocharge (marker liggghts): one instant per row.

The quick case (``cases/quick.toml``) is cut to 0.03 s of rotation with dumps every
0.01 s and restarts every 0.02 s. Checked on ``analysis/timeseries.csv``: particle + wall
charge vanishes on every row to 1e-9 of the particle charge (the fix conserves charge; the
dump's Σq and the log's wall charge are taken at the same step), the last frame is the
final step, and the frames fall on the charge start plus whole dump intervals. The same
after ``kill -9`` of the engine and ``tribodem simulate RUN --resume``, and after SIGTERM
to ``tribodem simulate`` (status ``interrupted``, the resume command named) and a resume.

``TRIBODEM_REAL_RUN`` may name a finished run directory to check instead of the clean run
(copied, never modified).
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from tests.plugin.conftest import driver  # noqa: F401 (fixture)

from tribodem.analysis import read_thermo
from tribodem.cli import main

pytestmark = pytest.mark.liggghts

QUICK = Path(__file__).resolve().parents[2] / "cases" / "quick.toml"
SHORT = ["run.duration=0.03", "run.dump_interval=0.01", "run.restart_interval=0.02"]
WAIT = 300.0
"""Longest wait for a run to reach a given point [s] (a failure, not a hang)."""


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    """One sphere-tree cache for the module's runs (the quick case's fit takes ~10 s)."""
    return tmp_path_factory.mktemp("cache")


def _render(run: Path, cache: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    monkeypatch.setenv("TRIBODEM_CACHE", str(cache))
    sets = [a for s in SHORT for a in ("--set", s)]
    assert main(["deck", str(QUICK), "-o", str(run), "--quiet", *sets]) == 0
    return json.loads((run / "run.json").read_text())


def _analyse(run: Path) -> pd.DataFrame:
    assert main(["analyse", str(run), "--quiet"]) == 0
    return pd.read_csv(run / "analysis" / "timeseries.csv")


def _check_instants(run: Path, ts: pd.DataFrame) -> None:
    """Every row one instant; the last frame the final step; frames on whole dump steps."""
    m = json.loads((run / "run.json").read_text())
    q, wall = ts["particle_charge"].to_numpy(), ts["wall_charge"].to_numpy()
    assert np.abs(q).max() > 0 and np.isfinite(wall).all()
    assert np.all(np.abs(q + wall) <= 1e-9 * np.abs(q))
    start, end = m["charge_start_step"], m["end_step"]
    assert end == start + m["rotate_steps"]
    assert start % m["dump_steps"] == 0 and m["dump_steps"] % m["thermo_steps"] == 0
    steps = ts["step"].to_numpy()
    regular = np.arange(start, end + 1, m["dump_steps"])
    np.testing.assert_array_equal(steps, np.union1d(regular, [end]))
    dumps = sorted(int(p.name.split(".")[1]) for p in (run / "post").glob("dump.*.txt"))
    assert dumps[-1] == end
    assert np.isclose(ts["time"].iloc[-1], m["duration"], rtol=1e-9, atol=0.5 * m["timestep"])
    # the fix's own total in the log agrees with the dump's Σq at each (shared) step
    np.testing.assert_allclose(ts["particle_charge_log"], q, rtol=1e-9, atol=0.0)


@pytest.fixture(scope="module")
def clean_run(request, cache, tmp_path_factory) -> Path:
    src = os.environ.get("TRIBODEM_REAL_RUN")
    run = tmp_path_factory.mktemp("clean") / "run"
    if src:
        shutil.copytree(Path(src), run, ignore=shutil.ignore_patterns("analysis", "restart"))
        return run
    request.getfixturevalue("driver")  # skips without LIGGGHTS
    with pytest.MonkeyPatch.context() as mp:
        _render(run, cache, mp)
        assert main(["simulate", str(run), "--quiet"]) == 0
    return run


def test_analyse_real_run(clean_run):
    ts = _analyse(clean_run)
    out = clean_run / "analysis"
    rec = json.loads((out / "fit.json").read_text())
    q = ts["particle_charge"].to_numpy()
    scale = np.abs(q).max()
    assert q[-1] > 0  # particles charge positive against the steel drum (docs/analysis.md)
    assert rec["charge_conservation_error"] < 1e-9
    assert rec["dump_steps_in_log"] == len(ts)  # every dump step has a thermo row
    assert rec["dump_vs_log_charge_error"] < 1e-9
    cells = pd.read_csv(out / "polar_maps.csv")
    np.testing.assert_allclose(
        cells.groupby("time")["charge"].sum(), q, rtol=1e-6, atol=1e-9 * scale
    )
    if not os.environ.get("TRIBODEM_REAL_RUN"):
        _check_instants(clean_run, ts)


def _engine_pid(parent: int) -> int | None:
    """The child process of ``parent`` (the driver, or mpirun), from /proc."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == parent:
            return int(stat.parent.name)
    return None


def _thermo_steps_in(path: Path) -> list[int]:
    steps = []
    for line in path.read_text(errors="replace").splitlines():
        toks = line.split()
        if len(toks) > 5 and toks[0].isdigit():
            steps.append(int(toks[0]))
    return steps


def _wait_for(what: str, cond: Callable[[], bool], proc: subprocess.Popen) -> None:
    deadline = time.monotonic() + WAIT
    while not cond():
        assert proc.poll() is None, f"simulate exited before {what}: {proc.communicate()}"
        assert time.monotonic() < deadline, f"no {what} after {WAIT} s"
        time.sleep(0.01)


def _start_simulate(run: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "tribodem.cli", "simulate", str(run), "--quiet"],
        cwd=run.parent,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_kill_9_of_the_engine_then_resume(driver, cache, tmp_path, monkeypatch):  # noqa: F811
    run = tmp_path / "run"
    m = _render(run, cache, monkeypatch)
    proc = _start_simulate(run)
    try:
        _wait_for("charge start", (run / "charge_start.txt").is_file, proc)
        start = int((run / "charge_start.txt").read_text())
        restart = (start // m["restart_steps"] + 1) * m["restart_steps"]  # counted from 0
        after = restart + 2 * m["thermo_steps"]
        # deterministic: the first periodic restart is complete once later rows are in the
        # log (flushed per row); the kill comes long before the next restart (18 rows on)
        _wait_for(
            f"thermo row {after}",
            lambda: (
                (run / f"restart/tribodem.{restart}.restart").is_file()
                and max(_thermo_steps_in(run / "log.liggghts"), default=0) >= after
            ),
            proc,
        )
        engine = _engine_pid(proc.pid)
        assert engine is not None
        os.kill(engine, signal.SIGKILL)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode != 0
    assert "SIGKILL" in err and f"tribodem simulate {run} --resume" in err, err
    assert "Traceback" not in err
    assert json.loads((run / "run.json").read_text())["status"] == "failed"
    assert max(_thermo_steps_in(run / "log.liggghts")) >= after
    periodic = sorted(int(p.name.split(".")[1]) for p in run.glob("restart/tribodem.*.restart"))
    assert periodic == [restart]  # resumed from here
    assert main(["simulate", str(run), "--resume", "--quiet"]) == 0
    # the resumed run repeats the steps from the restart on: abandoned rows are in the log
    logged = _thermo_steps_in(run / "log.liggghts")
    assert logged.count(restart + m["thermo_steps"]) == 2
    # and the parser keeps the resumed run's rows: the last printed row of each step
    log = read_thermo(run / "log.liggghts")
    name = m["thermo_columns"]["wall_charge"]
    last: dict[int, float] = {}
    for b in log.blocks:
        if (i := b.index(name)) is not None:
            last.update((int(row[0]), float(row[i])) for row in b.data)
    steps, wall = log.series(name)
    np.testing.assert_array_equal(steps, sorted(last))
    np.testing.assert_array_equal(wall, [last[s] for s in sorted(last)])
    _check_instants(run, _analyse(run))


def test_sigterm_stops_the_engine_then_resume(driver, cache, tmp_path, monkeypatch):  # noqa: F811
    run = tmp_path / "run"
    m = _render(run, cache, monkeypatch)
    proc = _start_simulate(run)
    try:
        _wait_for("charge start", (run / "charge_start.txt").is_file, proc)
        start = int((run / "charge_start.txt").read_text())
        _wait_for(
            "a rotation row",
            lambda: max(_thermo_steps_in(run / "log.stdout"), default=0) > start,
            proc,
        )
        engine = _engine_pid(proc.pid)
        assert engine is not None
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM
    assert "SIGTERM" in err and f"tribodem simulate {run} --resume" in err, err
    assert "Traceback" not in err
    assert json.loads((run / "run.json").read_text())["status"] == "interrupted"
    assert not Path(f"/proc/{engine}").exists()  # the engine was stopped and reaped
    assert not list(run.glob("restart_forced_liggghts_*"))  # LIGGGHTS' own, removed
    assert main(["simulate", str(run), "--resume", "--quiet"]) == 0
    assert m["rotate_steps"] > 0
    _check_instants(run, _analyse(run))
