"""``tribodem analyse`` on damaged synthetic runs: every problem is counted and reported,
none passes silently (missing dumps, NaN charges, damaged log rows, overshoots)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from tribodem.analysis import DumpWarning
from tribodem.analysis.dump import step_gaps
from tribodem.analysis.synthetic import write_synthetic_run
from tribodem.cli import main

K_C, SIGMA_INF = 0.9, 6.13e-6


def _run(tmp_path, **kw):
    return write_synthetic_run(
        tmp_path / "r",
        np.random.default_rng(11),
        n_particles=12,
        nspheres=4,
        n_frames=30,
        t_end=3.0,
        k_c=K_C,
        sigma_inf=SIGMA_INF,
        **kw,
    )


def _analyse(run, *flags) -> dict:
    assert main(["analyse", str(run.run_dir), "--quiet", "--no-figures", *flags]) == 0
    return json.loads((run.run_dir / "analysis/fit.json").read_text())


def _put_nan(path, atom_row: int) -> None:
    """Replace the charge (column 11, f_tribo[1]) of one atom row of a dump by nan."""
    lines = path.read_text().splitlines(keepends=True)
    row = 9 + atom_row  # 9 header lines
    toks = lines[row].split()
    toks[10] = "nan"
    lines[row] = " ".join(toks) + " \n"
    path.write_text("".join(lines))


def test_step_gaps_by_hand():
    # outputs every 10 steps from 5 (first off-grid), last step 63: 40 missing
    assert step_gaps([5, 10, 20, 30, 50, 60, 63], 10) == [(30, 50, 1)]
    assert step_gaps([0, 10, 50], 10) == [(10, 50, 3)]
    assert step_gaps([0, 10, 20], 10, end=45) == [(20, 45, 2)]  # 30, 40 never written
    assert step_gaps([0, 10, 20], 10, end=25) == [] and step_gaps([3], 10) == []


def test_clean_run_reports_nothing(tmp_path, capsys):
    rec = _analyse(_run(tmp_path))  # filterwarnings = error: no warning at all
    assert rec["ok"] is True and rec["data_problems"] == []
    assert rec["dumps_missing"] == rec["dump_frames_nonfinite"] == 0
    assert rec["thermo_rows_damaged"] == rec["thermo_rows_missing"] == rec["overshoots"] == 0
    assert "data:" not in capsys.readouterr().out


def test_missing_middle_dump(tmp_path, capsys):
    run = _run(tmp_path)
    gone = int(run.steps[12])
    (run.run_dir / f"post/dump.{gone}.txt").unlink()
    before, after = int(run.steps[11]), int(run.steps[13])
    with pytest.warns(DumpWarning, match=rf"1 dump\(s\) missing .* between dump\.{before}\.txt "
                      rf"and dump\.{after}\.txt") as rec:  # fmt: skip
        fit = _analyse(run)
    assert len(rec) == 1 and str(run.run_dir / "post") in str(rec[0].message)
    assert fit["dumps_missing"] == 1 and fit["n_frames"] == run.times.size - 1
    assert fit["ok"] is True  # the fit on the other frames is sound
    out = capsys.readouterr().out
    assert "data: " in out and "1 dump(s) missing" in out


def test_nan_charge_frame_is_left_out_not_blank(tmp_path):
    run = _run(tmp_path)
    bad = int(run.steps[20])
    _put_nan(run.run_dir / f"post/dump.{bad}.txt", atom_row=5)
    with pytest.warns(DumpWarning, match=rf"1 dump frame\(s\) with NaN .*dump\.{bad}\.txt line 1 "
                      rf"\(step {bad}, 1 atom rows\)"):  # fmt: skip
        fit = _analyse(run)
    assert fit["dump_frames_nonfinite"] == 1 and fit["dumps_missing"] == 0  # not a gap
    ts = pd.read_csv(run.run_dir / "analysis/timeseries.csv")
    assert bad not in set(ts["step"]) and len(ts) == run.times.size - 1
    assert np.isfinite(ts["sigma_mean"]).all()
    keep = np.arange(run.times.size) != 20
    np.testing.assert_allclose(ts["sigma_mean"], run.sigma[keep], rtol=1e-7)
    maps = pd.read_csv(run.run_dir / "analysis/polar_maps.csv")
    assert np.isfinite(maps.select_dtypes("number")).all().all()  # no blank frame
    assert fit["k_c"] == pytest.approx(K_C, rel=1e-4, abs=0) and fit["ok"] is True


def test_damaged_log_rows_are_counted(tmp_path):
    run = _run(tmp_path)
    log = run.run_dir / "log.liggghts"
    raw = bytearray(log.read_bytes())
    at = raw.index(f"\n{int(run.log_steps[20]):8d} ".encode()) + 1
    raw[at : at + 150] = np.random.default_rng(2).integers(0, 256, 150, np.uint8).tobytes()
    log.write_bytes(bytes(raw))
    with pytest.warns(DumpWarning) as rec:
        fit = _analyse(run)
    msgs = [str(w.message) for w in rec]
    missing = fit["thermo_rows_missing"]
    assert missing >= 2 and fit["thermo_rows_damaged"] <= missing  # 150 bytes ≈ 2-3 rows
    assert any("thermo rows damaged and dropped" in m for m in msgs) == (
        fit["thermo_rows_damaged"] > 0
    )
    assert any(f"{log}: {missing} thermo row(s) missing" in m for m in msgs)
    ts = pd.read_csv(run.run_dir / "analysis/timeseries.csv")
    # wall charge still follows −Σq (linear interpolation across the gap of a curve that
    # bends by < 2 % over it); the synthetic log ends before the last dump (NaN there)
    ok = np.isfinite(ts["wall_charge"])
    assert ok.sum() >= len(ts) - 1
    np.testing.assert_allclose(ts["wall_charge"][ok], -ts["particle_charge"][ok], rtol=2e-2)


def test_overshoots_make_the_fit_not_ok(tmp_path, capsys):
    run = _run(tmp_path, overshoots=186)
    fit = _analyse(run)
    assert fit["overshoots"] == 186 and fit["ok"] is False
    assert fit["message"].startswith("186 charge transfers overshot the equilibrium")
    assert fit["fixed_sigma_inf"]["ok"] is False
    assert fit["k_c"] == pytest.approx(K_C, rel=1e-4, abs=0)  # the values are kept
    out = capsys.readouterr().out
    assert "NOT OK" in out and "fit not ok: 186 charge transfers overshot" in out
    # with a gain cap of 1 the fix applied g ≤ 1: counted, but nothing overshot
    manifest = json.loads((run.run_dir / "run.json").read_text())
    manifest["charge"]["gain_cap"] = 1.0
    (run.run_dir / "run.json").write_text(json.dumps(manifest))
    fit = _analyse(run)
    assert fit["overshoots"] == 186 and fit["ok"] is True


def test_warnings_are_printed_by_the_cli(tmp_path):
    run = _run(tmp_path, overshoots=3)
    (run.run_dir / f"post/dump.{int(run.steps[5])}.txt").unlink()
    _put_nan(run.run_dir / f"post/dump.{int(run.steps[9])}.txt", atom_row=0)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    proc = subprocess.run(
        [sys.executable, "-m", "tribodem", "analyse", str(run.run_dir), "--no-figures"],
        capture_output=True,
        text=True,
        env=env,
        check=False,
        cwd=tmp_path,
    )
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr
    warns = [ln for ln in proc.stderr.splitlines() if ln.startswith("tribodem: warning: ")]
    assert len(warns) == 2, proc.stderr
    assert "1 dump(s) missing" in warns[1] and "with NaN or infinite values" in warns[0]
    assert "fit not ok: 3 charge transfers overshot" in proc.stdout


def test_compare_marks_a_fit_that_is_not_ok(tmp_path, capsys):
    run = _run(tmp_path, overshoots=5)
    _analyse(run)
    capsys.readouterr()
    assert main(["compare", str(run.run_dir), "-o", str(tmp_path / "compare.png")]) == 0
    out = capsys.readouterr().out
    row = next(ln for ln in out.splitlines() if ln.startswith("synthetic"))
    assert "!" in row and "! fit not ok" in out


def test_dumps_missing_before_the_end_of_a_finished_run(tmp_path):
    run = _run(tmp_path)
    stride = int(run.steps[1] - run.steps[0])
    manifest = json.loads((run.run_dir / "run.json").read_text())
    # the run went on 2.5 strides past its last dump: two dumps were never read
    manifest.update(status="done", end_step=int(run.steps[-1]) + 5 * stride // 2)
    (run.run_dir / "run.json").write_text(json.dumps(manifest))
    with pytest.warns(DumpWarning) as rec:
        fit = _analyse(run)
    msgs = [str(w.message) for w in rec]
    assert any(re.search(r"2 dump\(s\) missing .* and the end of the run", m) for m in msgs)
    assert fit["dumps_missing"] == 2
    # the log ends at the last dump as well: its rows up to the end are missing too
    assert fit["thermo_rows_missing"] >= 2 and any("thermo row(s) missing" in m for m in msgs)
