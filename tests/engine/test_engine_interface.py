"""The engine interface: one choice by name, two implementations, one run.json status word."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import tribodem.engine.liggghts as lig
import tribodem.engine.reference as ref
from tribodem.cli import main
from tribodem.engine import ENGINE_NAMES, LIGGGHTS, REFERENCE, EngineRun, get_engine
from tribodem.engine import run as engine_run
from tribodem.errors import UsageError
from tribodem.run_layout import STATUS_COMPLETE, load_run_json, save_run_json


@pytest.fixture
def two_cores(monkeypatch):
    monkeypatch.setattr(engine_run.os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.delenv("SLURM_NTASKS", raising=False)


def test_engines_are_chosen_by_name_in_one_place():
    assert ENGINE_NAMES == (LIGGGHTS, REFERENCE) == ("liggghts", "reference")
    assert type(get_engine("liggghts")) is lig.LiggghtsEngine
    assert type(get_engine("reference")) is ref.ReferenceEngine
    for name in ENGINE_NAMES:
        assert get_engine(name).name == name
    with pytest.raises(UsageError, match=r"--engine 'lammps': no such engine; .*liggghts, ref"):
        get_engine("lammps")


def test_run_offers_exactly_the_engines(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "cases/quick.toml", "--engine", "lammps"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'lammps'" in err and "'liggghts', 'reference'" in err


def test_rank_checks(two_cores):
    """LIGGGHTS refuses more ranks than cores without --oversubscribe; the reference engine
    runs on one core whatever --np says."""
    liggghts, reference = get_engine(LIGGGHTS), get_engine(REFERENCE)
    assert liggghts.check_ranks(2) is None
    with pytest.raises(UsageError, match=r"--np 3: .*2 core\(s\).*--oversubscribe"):
        liggghts.check_ranks(3)
    assert "--np 3" in (liggghts.check_ranks(3, oversubscribe=True) or "")
    assert reference.check_ranks(64) is None


def _reference_result(run_dir, report=None, **kwargs):
    if report is not None:
        report("probe: progress")
    return ref.ReferenceResult(Path(run_dir), 1200, 1700, 12.34, 5.0e5)


def test_reference_engine_run_and_summary(monkeypatch, capsys):
    calls = []

    def fake(run_dir, report=None, **kwargs):
        calls.append((run_dir, report, kwargs))
        return _reference_result(run_dir, report)

    monkeypatch.setattr(ref, "simulate_reference", fake)
    eng = get_engine(REFERENCE)
    res = eng.run("runs/x/", nprocs=4)
    assert res == EngineRun("runs/x/", REFERENCE, 1200, 1700, 12.34, 1, None)
    assert calls[0][0] == "runs/x/" and calls[0][2] == {}
    assert capsys.readouterr().err == "probe: progress\n"  # progress on stderr
    eng.run("runs/x/", progress=False)
    assert calls[1][1] is None and capsys.readouterr().err == ""
    assert eng.summary(res) == (
        "simulated runs/x/ with the reference engine: charge from step 1200 to 1700, "
        "12.3 s wall time"
    )
    with pytest.raises(UsageError, match="cannot resume"):
        eng.run("runs/x/", resume=True)
    assert len(calls) == 2


def test_liggghts_engine_run_and_summary(monkeypatch):
    calls = []

    def fake(run_dir, **kwargs):
        calls.append((run_dir, kwargs))
        resumed = "tribodem.4000.restart" if kwargs["resume"] else None
        return lig.SimulationResult(Path(run_dir).resolve(), ["x"], 1000, 9000, 61.25, resumed)

    monkeypatch.setattr(lig, "simulate", fake)
    eng = get_engine(LIGGGHTS)
    res = eng.run("runs/y", nprocs=2, oversubscribe=True)
    assert res == EngineRun("runs/y", LIGGGHTS, 1000, 9000, 61.25, 2, None)
    kwargs = calls[0][1]
    assert kwargs["report"] is lig.print_progress and kwargs["report_every"] == 15.0  # no tty
    assert (kwargs["nprocs"], kwargs["resume"], kwargs["oversubscribe"]) == (2, False, True)
    assert eng.summary(res) == (
        "simulated runs/y: charge from step 1000 to 9000, 61.2 s wall time on 2 rank(s)"
    )
    again = eng.run("runs/y", resume=True, progress=False)
    assert calls[1][1]["report"] is None and again.resumed_from == "tribodem.4000.restart"
    assert eng.summary(again).startswith("simulated runs/y (resumed from tribodem.4000.restart):")


def test_simulate_json_through_the_interface(monkeypatch, tmp_path, capsys):
    """``tribodem simulate RUN --json``: the record is the EngineRun plus run.json's engine
    and status (a fake LIGGGHTS run; the real one is tests/test_cli_conventions.py's)."""
    run = tmp_path / "run"
    run.mkdir()
    save_run_json(run, {"engine": LIGGGHTS, "status": "rendered", "timestep": 1e-6})

    def fake(run_dir, **kwargs):
        save_run_json(run_dir, {**load_run_json(run_dir), "status": STATUS_COMPLETE})
        return lig.SimulationResult(Path(run_dir), ["x"], 10, 30, 0.5, None)

    monkeypatch.setattr(lig, "simulate", fake)
    assert main(["simulate", str(run), "--json", "--quiet"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out) == {
        "run_dir": str(run),
        "engine": "liggghts",
        "status": "complete",
        "charge_start_step": 10,
        "end_step": 30,
        "wall_time": 0.5,
        "nprocs": 1,
        "resumed_from": None,
    }
    assert "simulated" in cap.err


def test_one_status_word_and_the_old_one_is_read_as_it(tmp_path):
    """Both engines end a run with STATUS_COMPLETE; a reference run written before says
    ``done``, which every reader sees as ``complete`` (the file itself is left alone)."""
    assert STATUS_COMPLETE == "complete"
    from tribodem.sweep import DONE_STATUSES

    assert STATUS_COMPLETE in DONE_STATUSES
    save_run_json(tmp_path, {"engine": REFERENCE, "status": "done", "end_step": 5})
    assert load_run_json(tmp_path)["status"] == STATUS_COMPLETE
    assert json.loads((tmp_path / "run.json").read_text())["status"] == "done"
    for word in ("rendered", "running", "interrupted", "failed", "complete"):
        save_run_json(tmp_path, {"status": word})
        assert load_run_json(tmp_path)["status"] == word
