"""``tribodem deck|run``: ``--force`` replaces a run directory, ``--force-timestep`` accepts an
unstable timestep; the two are independent."""

from __future__ import annotations

import json
import math
import re
import tomllib

import pytest
import trimesh
from tests.deck.conftest import case_text

from tribodem.cli import build_parser, main
from tribodem.deck.rundir import rerender_command
from tribodem.errors import EXIT_FAILURE, EXIT_USAGE, EngineError

UNSTABLE = 'timestep = "0.5 rayleigh"'  # above the 0.3 t_R limit


def _rayleigh_by_hand(r: float, rho: float, e: float, nu: float) -> float:
    """t_R = π R √(ρ/G) / (0.1631 ν + 0.8766), G = E / (2 (1 + ν)) (Thornton 2015 eq. 2.55)."""
    g = e / (2.0 * (1.0 + nu))
    return math.pi * r * math.sqrt(rho / g) / (0.1631 * nu + 0.8766)


@pytest.fixture
def case_file(particle_stl, tmp_path):
    def _write(run: str = "", count: int = 12, name: str = "c.toml"):
        path = tmp_path / name
        path.write_text(case_text(particle_stl, (("a", count, 1),), run))
        return path

    return _write


def _manifest(run):
    return json.loads((run / "run.json").read_text())


def _deck(case, run, *flags):
    return main(["deck", str(case), "-o", str(run), *flags])


def test_unstable_timestep_needs_force_timestep_not_force(case_file, tmp_path, capsys):
    case, run = case_file(UNSTABLE), tmp_path / "run"
    for flags in ((), ("--force",)):
        assert _deck(case, run, *flags) == EXIT_FAILURE
        err = capsys.readouterr().err
        assert "[run] timestep = '0.5 rayleigh'" in err and "above the stable limit" in err
        assert "--force-timestep" in err and "--set run.force_timestep=true" in err
        lines = err.splitlines()  # the geometry note, then the one-line error
        assert "Traceback" not in err and len(lines) == 2
        assert lines[1].startswith("tribodem deck: error: ")
        assert not (run / "run.json").exists()

    assert _deck(case, run, "--force-timestep") == 0
    err = capsys.readouterr().err
    m = _manifest(run)
    p = m["particle_types"]["1"]
    t_r = _rayleigh_by_hand(
        p["r_min"], p["density"], p["youngs_modulus"] * m["stiffness_scale"], p["poisson_ratio"]
    )
    assert m["rayleigh_time"] == pytest.approx(t_r, rel=1e-12, abs=0)
    assert m["timestep"] == pytest.approx(0.5 * t_r, rel=1e-12, abs=0)
    assert m["timestep"] > m["timestep_limit"]
    assert m["timestep_limit"] <= 0.3 * t_r * (1 + 1e-12)
    assert f"{m['timestep']:.3g} s is above the stable limit {m['timestep_limit']:.3g} s" in err
    assert m["overrides"] == ["run.force_timestep=true"]
    resolved = tomllib.loads((run / "case.toml").read_text())
    assert resolved["run"]["force_timestep"] is True


def test_refusal_message_carries_the_limit_it_computed(case_file, tmp_path, capsys):
    case = case_file(UNSTABLE)
    assert _deck(case, tmp_path / "ok", "--force-timestep") == 0
    m = _manifest(tmp_path / "ok")
    capsys.readouterr()
    assert _deck(case, tmp_path / "refused") == EXIT_FAILURE
    err = capsys.readouterr().err
    assert f"{m['timestep']:.3g} s is above the stable limit {m['timestep_limit']:.3g} s" in err


def test_force_replaces_only_and_keeps_the_case_stable(case_file, tmp_path, capsys):
    case, run = case_file(), tmp_path / "run"
    assert _deck(case, run) == 0
    (run / "log.liggghts").write_text("old run")
    # --force-timestep does not replace a run directory
    assert _deck(case, run, "--force-timestep") == EXIT_USAGE
    err = capsys.readouterr().err
    assert "already holds a run" in err and "--force" in err
    assert (run / "log.liggghts").read_text() == "old run"
    assert _deck(case, run, "--force") == 0
    assert not (run / "log.liggghts").exists()
    assert tomllib.loads((run / "case.toml").read_text())["run"]["force_timestep"] is False
    assert _manifest(run)["overrides"] == []


def test_both_flags_replace_an_unstable_run(case_file, tmp_path):
    case, run = case_file(UNSTABLE), tmp_path / "run"
    assert _deck(case, run, "--force-timestep") == 0
    (run / "log.liggghts").write_text("old run")
    assert _deck(case, run, "--force") == EXIT_FAILURE  # replacing is allowed, the timestep is not
    assert (run / "log.liggghts").exists()
    assert _deck(case, run, "--force", "--force-timestep") == 0
    assert not (run / "log.liggghts").exists()
    m = _manifest(run)
    assert m["timestep"] > m["timestep_limit"]


def test_flag_equals_set_override(case_file, tmp_path):
    case = case_file(UNSTABLE)
    assert _deck(case, tmp_path / "flag", "--force-timestep") == 0
    assert _deck(case, tmp_path / "set", "--set", "run.force_timestep=true") == 0
    a, b = (tomllib.loads((tmp_path / d / "case.toml").read_text()) for d in ("flag", "set"))
    assert a == b
    ma, mb = _manifest(tmp_path / "flag"), _manifest(tmp_path / "set")
    assert ma["timestep"] == mb["timestep"] and ma["overrides"] == mb["overrides"]
    assert (tmp_path / "flag/in.tribodem").read_text() == (tmp_path / "set/in.tribodem").read_text()


def test_unstable_timestep_and_overfill_are_reported_together(
    case_file, particle_stl, tmp_path, capsys
):
    # ellipsoid V = 4/3 π 120·100·80 µm³ = 4.02e-12 m³; 6000 of them fill > 0.5 of the drum
    case = case_file(UNSTABLE, count=6000)
    assert _deck(case, tmp_path / "run") == EXIT_FAILURE
    err = capsys.readouterr().err
    assert "--force-timestep" in err and "fill ratio" in err
    assert _deck(case, tmp_path / "run", "--force-timestep") == EXIT_FAILURE
    err = capsys.readouterr().err
    assert "fill ratio" in err and "stable limit" not in err
    # the fill it reports: N V_p / V_drum, V_drum within 0.1 % of π R² L (504 facets)
    v_p = trimesh.load(particle_stl).volume
    fill = float(re.search(r"fill ratio (\S+)", err).group(1))
    assert fill == pytest.approx(6000 * v_p / (math.pi * 1.5e-3**2 * 5e-3), rel=2e-3, abs=0)


def test_run_has_both_flags_and_refuses_before_simulating(case_file, tmp_path, capsys):
    args = build_parser().parse_args(["run", "x.toml", "--force", "--force-timestep"])
    assert args.force and args.force_timestep
    args = build_parser().parse_args(["run", "x.toml", "--force"])
    assert args.force and not args.force_timestep
    run = tmp_path / "run"
    assert (
        main(["run", str(case_file(UNSTABLE)), "-o", str(run), "--force", "--quiet"])
        == EXIT_FAILURE
    )
    assert "--force-timestep" in capsys.readouterr().err
    assert not (run / "log.liggghts").exists()


def test_simulate_hints_rerender_with_the_flags_the_run_needs(case_file, tmp_path):
    from tribodem.deck.simulate import simulate

    case, run = case_file(UNSTABLE), tmp_path / "run"
    assert _deck(case, run, "--force-timestep", "--set", "drum.rpm=20") == 0
    cmd = rerender_command(run)
    assert cmd == (
        f"tribodem deck {case} -o {run} --force --set drum.rpm=20 --set run.force_timestep=true"
    )
    # a run rendered when --force also forced the timestep records no override: add the flag
    m = _manifest(run)
    old = {**m, "overrides": ["drum.rpm=20"]}
    assert rerender_command(run, old) == (
        f"tribodem deck {case} -o {run} --force --set drum.rpm=20 --force-timestep"
    )
    (run / "log.liggghts").write_text("started")
    with pytest.raises(EngineError, match="already started") as exc:
        simulate(run, report=None)
    assert str(exc.value).count("--force") >= 1 and "--resume" in str(exc.value)
    assert f"deck {case} -o {run.resolve()} --force" in str(exc.value)


# --- deck-time advice warnings (tribodem.advise on the rendered case) ---------------------

EPS0 = 8.8541878128e-12  # [F/m]


def _gain_per_k_s_by_hand(run) -> float:
    """g / k_s of a wall impact (docs/model.md#condenser-model) from the rendered run alone.

    Whole-particle mass on its largest primary sphere at max(ω D/2, √(2 g D)); with the
    impact correction the area is that of the real modulus: S = π R δ_max(E*_real),
    δ_max = (15 m v² / (16 E* √R))^(2/5); g = k_s S ξ z / (ε0 A_sp).
    """
    m = _manifest(run)
    p, drum, ch = m["particle_types"]["1"], m["drum"], m["charge"]
    assert ch["stiffness_correction"] == "impact" and m["stiffness_scale"] < 1
    rows = [ln.split() for ln in (run / p["spheres_file"]).read_text().splitlines()]
    r = max(float(row[3]) for row in rows if row and not row[0].startswith("#"))
    v = max(drum["omega"] * drum["diameter"] / 2, math.sqrt(2 * 9.81 * drum["diameter"]))
    e_star = 1 / (
        (1 - p["poisson_ratio"] ** 2) / p["youngs_modulus"]
        + (1 - drum["poisson_ratio"] ** 2) / drum["youngs_modulus"]
    )
    delta = (15 * p["mass"] * v**2 / (16 * e_star * math.sqrt(r))) ** 0.4
    return math.pi * r * delta * ch["image_factor"] * ch["gap_wall"] / (EPS0 * p["a_sp"])


@pytest.fixture
def table(tmp_path, monkeypatch):
    """A measured table with only a gain calibration, as tribodem.advise's default."""
    import tribodem.advise

    path = tmp_path / "advise_table.json"
    path.write_text(json.dumps({"tolerance": 0.05, "gain": {"calibration": 0.25}}))
    monkeypatch.setattr(tribodem.advise, "DEFAULT_TABLE", path)
    return path


def _warnings(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if ln.startswith("warning: ")]


def test_deck_warns_when_the_predicted_gain_diverges(case_file, table, tmp_path, capsys):
    case = case_file()
    assert _deck(case, tmp_path / "probe", "--quiet") == 0
    per_k_s = 0.25 * _gain_per_k_s_by_hand(tmp_path / "probe")  # calibration × g_Hertz / k_s
    capsys.readouterr()
    for g, expect in ((3.0, "> 2: repeated transfers diverge"), (1.5, "> 1: transfers overshoot")):
        force = ["--force-gain"] if g > 2 else []  # g > 2 is refused without it
        assert _deck(case, tmp_path / f"g{g}", "--set", f"charge.k_s={g / per_k_s!r}", *force) == 0
        captured = capsys.readouterr()
        warns = _warnings(captured.err)
        assert len(warns) == 1, warns
        assert ("accepted: --force-gain" in captured.err) == (g > 2)
        assert warns[0].startswith(
            f"warning: charge.k_s: predicted largest gain g ≈ {g:.2g} {expect}"
        )
        assert f"tribodem advise {case} --set charge.k_s=" in captured.err
        assert "warning" not in captured.out
        # the gain behind the warning is the hand-computed one
        ks = ["--set", f"charge.k_s={g / per_k_s!r}"]
        assert main(["advise", str(case), *ks, "--table", str(table), "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["predicted_gain"] == pytest.approx(
            g, rel=1e-9, abs=0
        )
    # g = 0.5: nothing to say; --quiet silences even g = 3
    assert _deck(case, tmp_path / "g0.5", "--set", f"charge.k_s={0.5 / per_k_s!r}") == 0
    assert _warnings(capsys.readouterr().err) == []
    quiet = ["--quiet", "--force-gain", "--set", f"charge.k_s={3 / per_k_s!r}"]
    assert _deck(case, tmp_path / "q", *quiet) == 0
    err = capsys.readouterr().err  # only the forced gain, as a forced timestep, is said
    assert _warnings(err) == [] and err.count("warning") == 1 and "--force-gain)" in err


def test_advice_is_silent_without_a_table_and_never_fails(
    case_file, table, tmp_path, capsys, monkeypatch
):
    import tribodem.advise

    case = case_file()
    huge = ["--set", "charge.k_s=10"]  # predicted g > 1: a warning with a table
    monkeypatch.setattr(tribodem.advise, "DEFAULT_TABLE", tmp_path / "missing.json")
    assert _deck(case, tmp_path / "a", *huge) == 0
    assert "warning" not in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    monkeypatch.setattr(tribodem.advise, "DEFAULT_TABLE", bad)
    assert _deck(case, tmp_path / "b", *huge) == 0
    warns = _warnings(capsys.readouterr().err)
    assert len(warns) == 1 and "advice skipped" in warns[0] and "not valid JSON" in warns[0]


def test_run_quiet_silences_the_advice(case_file, table, tmp_path, capsys):
    from tribodem.cli.deck import render_case

    case = str(case_file())
    for quiet, n in (([], 1), (["--quiet"], 0)):
        ks = ["--set", "charge.k_s=10", "--force-gain"]  # g > 2: refused without the flag
        args = build_parser().parse_args(["run", case, "-o", str(tmp_path / f"r{n}"), *ks, *quiet])
        render_case(args, args.output, 1)  # what `run` does before simulating
        assert len(_warnings(capsys.readouterr().err)) == n


def test_quick_case_prints_no_gain_warning(tmp_path, capsys, monkeypatch):
    from pathlib import Path

    from tribodem.advise import DEFAULT_TABLE, load_table

    quick = Path(__file__).resolve().parents[2] / "cases" / "quick.toml"
    assert main(["deck", str(quick), "-o", str(tmp_path / "quick")]) == 0
    err = capsys.readouterr().err
    assert not [w for w in _warnings(err) if "charge.k_s" in w or "gain" in w]
    if DEFAULT_TABLE.is_file():  # the measured table of this checkout
        cal = load_table()["gain"]["calibration"]
        k_s = _manifest(tmp_path / "quick")["charge"]["k_s"]
        g = cal * k_s * _gain_per_k_s_by_hand(tmp_path / "quick")
        print(f"quick: predicted largest gain {g:.3f} (calibration {cal:.3f})")
        assert g < 1.0
