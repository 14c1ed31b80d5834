"""job.slurm calls the driver found at render time, else tribodem's own lookup (run by bash
with a stand-in ``mpirun``; no SLURM or LIGGGHTS needed)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

from tribodem.deck.slurm import slurm_script


@pytest.fixture
def job(make_resolved, tmp_path, monkeypatch):
    """Write job.slurm for a run dir; return a runner giving (exit code, stderr, mpirun argv)."""
    res = make_resolved()
    run = tmp_path / "run"
    run.mkdir()
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    argv = tmp_path / "mpirun.argv"
    mpirun = bin_dir / "mpirun"
    mpirun.write_text(f'#!/bin/bash\nprintf "%s\\n" "$@" > {argv}\n')
    mpirun.chmod(0o755)
    env = {
        "PATH": f"{bin_dir}:/usr/bin:/bin",
        "HOME": str(tmp_path / "home"),
        "TRIBODEM_PLUGIN_BUILD": str(tmp_path / "no-build"),
        "TRIBODEM_CACHE": str(tmp_path / "cache"),
    }
    for key, value in env.items():  # the render-time lookup sees the same (empty) world
        monkeypatch.setenv(key, value)
    monkeypatch.delenv("TRIBODEM_DRIVER", raising=False)

    def _run(driver: Path | None, **extra: str) -> tuple[int, str, list[str]]:
        script = run / "job.slurm"
        script.write_text(slurm_script(res, run, nprocs=3, driver=driver))
        argv.unlink(missing_ok=True)
        proc = subprocess.run(
            ["bash", str(script)], env={**env, **extra}, capture_output=True, text=True
        )
        called = argv.read_text().splitlines() if argv.is_file() else []
        return proc.returncode, proc.stderr, called

    return _run


def _exe(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("#!/bin/sh\n")
    path.chmod(0o755)
    return path


def test_job_calls_the_driver_found_at_render_time(job, tmp_path):
    exe = _exe(tmp_path / "opt dir" / "liggghts-tribo")  # a space survives the quoting
    code, err, called = job(exe)
    assert code == 0, err
    assert called == ["-np", "3", str(exe), "-in", "in.tribodem", "-log", "log.liggghts"]
    other = _exe(tmp_path / "other" / "liggghts-tribo")
    code, err, called = job(exe, TRIBODEM_DRIVER=str(other))  # the override wins
    assert code == 0 and called[2] == str(other)


def test_job_looks_the_driver_up_when_the_rendered_one_is_gone(job, tmp_path):
    build = tmp_path / "late-build"
    exe = _exe(build / "liggghts-tribo")  # built after the deck was rendered
    code, err, called = job(tmp_path / "gone" / "liggghts-tribo", TRIBODEM_PLUGIN_BUILD=str(build))
    assert code == 0, err
    assert called[2] == str(exe)


def test_job_without_any_driver_stops_with_a_message(job, tmp_path):
    code, err, called = job(None)
    assert code == 1 and called == []
    assert "job.slurm: no liggghts-tribo driver; build it with 'tribodem build-plugin'" in err
    assert "Traceback" not in err


def test_render_time_lookup_is_absolute(make_resolved, tmp_path, monkeypatch):
    exe = _exe(tmp_path / "d" / "liggghts-tribo")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TRIBODEM_DRIVER", os.path.join("d", "liggghts-tribo"))  # relative
    script = slurm_script(make_resolved(), tmp_path / "run")
    assert f"RENDERED_DRIVER={exe}  #" in script
