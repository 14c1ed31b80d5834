"""A binary run.json or fit.json is a one-line error, not a UnicodeDecodeError traceback."""

from __future__ import annotations

import numpy as np

from tribodem.analysis.synthetic import write_synthetic_run
from tribodem.cli import main
from tribodem.errors import EXIT_FAILURE

GARBAGE = bytes(range(128, 256)) * 3  # not UTF-8 from the first byte


def _one_error(err: str, command: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"tribodem {command}: error: ")
    return lines[0]


def test_binary_run_json(tmp_path, capsys):
    (tmp_path / "run.json").write_bytes(GARBAGE)
    for command in ("analyse", "simulate"):
        assert main([command, str(tmp_path)]) == EXIT_FAILURE
        line = _one_error(capsys.readouterr().err, command)
        assert "run.json: not valid JSON" in line and "can't decode byte 0x80" in line


def test_binary_fit_json(tmp_path, capsys):
    run = write_synthetic_run(tmp_path / "r", np.random.default_rng(0), n_particles=5, n_frames=8)
    assert main(["analyse", str(run.run_dir), "--quiet", "--no-figures"]) == 0
    capsys.readouterr()
    (run.run_dir / "analysis/fit.json").write_bytes(GARBAGE)
    assert main(["compare", str(run.run_dir), "-o", str(tmp_path / "c.png")]) == EXIT_FAILURE
    line = _one_error(capsys.readouterr().err, "compare")
    assert "fit.json: not valid JSON" in line and "re-run tribodem analyse" in line
