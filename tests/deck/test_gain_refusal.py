"""A case whose predicted transfer gain exceeds 2 is refused by ``deck`` and ``run`` (both
engines) unless ``--force-gain``; a gain in (1, 2] stays a warning."""

from __future__ import annotations

import json

import pytest
from tests.deck.conftest import case_text

from tribodem.advise import applied_gain, case_wall_gain, gain_problem
from tribodem.case import load_case, resolve_case
from tribodem.cli import main
from tribodem.deck.rundir import rerender_command
from tribodem.errors import EXIT_FAILURE

CALIBRATION = 0.25


@pytest.fixture
def table(tmp_path, monkeypatch):
    """A measured table with only a gain calibration, as tribodem.advise's default."""
    import tribodem.advise

    path = tmp_path / "advise_table.json"
    path.write_text(json.dumps({"tolerance": 0.05, "gain": {"calibration": CALIBRATION}}))
    monkeypatch.setattr(tribodem.advise, "DEFAULT_TABLE", path)
    return path


@pytest.fixture
def case(particle_stl, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(case_text(particle_stl))
    return path


def _gain(case, *overrides) -> float:
    """calibration × g_Hertz, g_Hertz = k_s S_m ξ z/(ε0 A_sp) (advise.wall_gain_hertz)."""
    return CALIBRATION * case_wall_gain(resolve_case(load_case(case, overrides), check=False))


def _error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if "error:" in ln]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_k_s_10_is_refused_and_force_gain_renders(case, table, tmp_path, capsys):
    g = _gain(case, "charge.k_s=10")
    assert g > 2  # g ∝ k_s: 500 × the paper's k_s = 0.02
    assert _gain(case, "charge.k_s=0.02") == pytest.approx(g / 500, rel=1e-12, abs=0)
    run = tmp_path / "r"
    assert main(["deck", str(case), "-o", str(run), "--set", "charge.k_s=10"]) == EXIT_FAILURE
    line = _error_line(capsys.readouterr().err)
    assert line.startswith(f"tribodem deck: error: {case}: predicted largest transfer gain")
    assert f"g ≈ {g:.3g} > 2" in line and "charge.k_s = 10" in line
    # the fix: k_s at which g = 1, a gain cap, or the flag
    assert f"lower charge.k_s to at most {10 / g:.2g}" in line
    assert "charge.gain_cap = 1" in line and line.endswith("--force-gain")
    assert not run.exists()

    assert main(["deck", str(case), "-o", str(run), "--set", "charge.k_s=10", "--force-gain"]) == 0
    err = capsys.readouterr().err
    assert "(accepted: --force-gain)" in err and (run / "in.tribodem").is_file()
    assert "k_s 10.0 " in (run / "in.tribodem").read_text()
    # run.json says so, and the re-render command repeats the flag
    assert json.loads((run / "run.json").read_text())["force_gain"] is True
    assert rerender_command(run).endswith("--set charge.k_s=10 --force-gain")


def test_a_gain_cap_or_a_gain_up_to_2_is_not_refused(case, table, tmp_path, capsys):
    g = _gain(case, "charge.k_s=10")
    assert main(["deck", str(case), "-o", str(tmp_path / "cap"), "--set", "charge.k_s=10",
                 "--set", "charge.gain_cap=1"]) == 0  # fmt: skip
    assert "error" not in capsys.readouterr().err
    k_s = 10 * 1.8 / g  # g = 1.8: overshoots, converges: a warning only
    assert main(["deck", str(case), "-o", str(tmp_path / "w"), "--set", f"charge.k_s={k_s!r}"]) == 0
    warns = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("warning: ")]
    assert len(warns) == 1 and "g ≈ 1.8 > 1: transfers overshoot" in warns[0]
    assert applied_gain(120.0, 1.0) == 1.0 and applied_gain(120.0, 0.0) == 120.0


def test_soft_contact_area_names_the_stiffness_correction(case, table):
    res = resolve_case(load_case(case, ["charge.stiffness_correction=none"]), check=False)
    g_none, g_impact = (
        CALIBRATION * case_wall_gain(res),
        CALIBRATION * case_wall_gain(res, "impact"),
    )
    # E × 1e-3 without the area correction: S ∝ E*^(-2/5) is 1000^(2/5) ≈ 16 × too large
    assert g_none / g_impact == pytest.approx(1000**0.4, rel=0.02, abs=0)
    if g_none > 2 >= g_impact:
        msg = gain_problem(res)
        assert msg is not None and "charge.stiffness_correction = 'none'" in msg
        assert "run.stiffness_scale = 0.001" in msg and "set charge.stiffness_correction" in msg
    # k_s large enough that even the corrected area diverges: k_s is named
    big = resolve_case(
        load_case(case, ["charge.stiffness_correction=none", "charge.k_s=10"]), check=False
    )
    msg = gain_problem(big)
    assert msg is not None and "charge.k_s = 10" in msg


def test_no_table_no_calibration_no_refusal(case, tmp_path, monkeypatch):
    import tribodem.advise

    monkeypatch.setattr(tribodem.advise, "DEFAULT_TABLE", tmp_path / "missing.json")
    res = resolve_case(load_case(case, ["charge.k_s=10"]), check=False)
    assert gain_problem(res) is None


@pytest.mark.parametrize("engine", ["liggghts", "reference"])
def test_run_is_refused_before_simulating(case, table, tmp_path, capsys, engine):
    run = tmp_path / engine
    argv = ["run", str(case), "-o", str(run), "--engine", engine, "--set", "charge.k_s=10"]
    assert main(argv) == EXIT_FAILURE
    line = _error_line(capsys.readouterr().err)
    assert line.startswith("tribodem run: error: ") and "--force-gain" in line
    assert not (run / "run.json").exists()
