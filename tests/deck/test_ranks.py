"""``--np`` above the available cores needs ``--oversubscribe``; the engine's death signal."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from tribodem.cli import main
from tribodem.deck.simulate import _engine_signal, resume_command
from tribodem.engine import run as engine_run
from tribodem.errors import UsageError


@pytest.fixture
def two_cores(monkeypatch):
    monkeypatch.setattr(engine_run.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.delenv("SLURM_NTASKS", raising=False)


def test_a_slurm_allocation_counts_its_tasks(two_cores, monkeypatch):
    monkeypatch.setenv("SLURM_NTASKS", "64")  # e.g. two nodes of 32 cores
    assert engine_run.available_cores() == 64
    assert engine_run.check_ranks(64) is None


def test_ranks_above_the_cores_need_oversubscribe(two_cores):
    assert engine_run.available_cores() == 2
    assert engine_run.check_ranks(2) is None
    with pytest.raises(UsageError, match=r"--np 3: more MPI ranks than the 2 core\(s\).*lower"):
        engine_run.check_ranks(3)
    assert "--np 3" in (engine_run.check_ranks(3, oversubscribe=True) or "")
    with pytest.raises(UsageError, match="must be >= 1"):
        engine_run.check_ranks(0)


def test_simulate_cli_refuses_np_64_on_two_cores(two_cores, tmp_path, capsys):
    # refused before the run directory is even read
    assert main(["simulate", str(tmp_path / "nothing"), "--np", "64"]) == 2
    err = capsys.readouterr().err
    assert "--np 64" in err and "2 core(s)" in err and "--oversubscribe" in err
    assert "Traceback" not in err


def test_oversubscribe_warns_then_runs(two_cores, tmp_path, capsys):
    # with the flag it gets past the check (and fails later: no run directory)
    assert main(["simulate", str(tmp_path / "nothing"), "--np", "64", "--oversubscribe"]) != 0
    err = capsys.readouterr().err
    assert "warning: --np 64" in err and "Traceback" not in err


def test_engine_signal_from_exit_code_or_mpirun_text():
    assert _engine_signal(-9, [], 1) == signal.SIGKILL
    tail = ["mpirun noticed that process rank 0 with PID 1 on node x exited on signal 9 (Killed)."]
    assert _engine_signal(137, tail, 2) == 9
    assert _engine_signal(143, [], 2) == 15
    assert _engine_signal(1, ["ERROR: x"], 1) is None
    assert resume_command(Path("/r"), 2) == "tribodem simulate /r --resume --np 2"
    assert resume_command(Path("/r")) == "tribodem simulate /r --resume"
