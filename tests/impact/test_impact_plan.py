"""The impact experiment's plan: one owner of its numbers, and a deck that refuses NaN."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import pytest

import tribodem
from tribodem.cli import main
from tribodem.errors import EXIT_FAILURE, CaseError
from tribodem.impact import (
    ImpactParameters,
    analytic_first_impact,
    impact_deck_context,
    parse_overrides,
    plan_impacts,
    reference_impacts,
    render_impact_deck,
)
from tribodem.impact.reference import impact_scene

DIAMETER = 4e-4  # [m]
VELOCITY = 0.1  # [m/s]
PACKAGE = Path(tribodem.__file__).parent


def test_plan_matches_hertz_by_hand():
    p = ImpactParameters()
    plan = plan_impacts(DIAMETER, VELOCITY, impacts=3, restitution=0.7, params=p)
    r = DIAMETER / 2
    m = 1500.0 * math.pi * DIAMETER**3 / 6
    e_star = 1.0 / ((1 - 0.3**2) / 8.7e9 + (1 - 0.3**2) / 2.1e11)
    delta = (15 * m * VELOCITY**2 / (16 * e_star * math.sqrt(r))) ** 0.4  # Johnson §11.4
    t_c = 2.9432 * delta / VELOCITY
    shear = 8.7e9 / (2 * 1.3)
    t_r = math.pi * r * math.sqrt(1500.0 / shear) / (0.1631 * 0.3 + 0.8766)  # Rayleigh
    dt = 0.02 * t_r
    assert plan.max_overlap == pytest.approx(delta, rel=1e-12, abs=0)
    assert plan.timestep == pytest.approx(dt, rel=1e-12, abs=0)
    assert plan.z0 == pytest.approx(r + 2 * delta, rel=1e-12, abs=0)
    assert plan.steps == math.ceil((2 * delta / VELOCITY + 2 * t_c) / dt) + 10
    assert plan.plate_half == pytest.approx(5 * DIAMETER, rel=1e-15, abs=0)
    assert plan.a_sp == pytest.approx(math.pi * DIAMETER**2, rel=1e-15, abs=0)
    assert analytic_first_impact(DIAMETER, VELOCITY, p)["max_overlap"] == plan.max_overlap


def test_both_engines_take_the_plan():
    plan = plan_impacts(DIAMETER, VELOCITY, impacts=2, restitution=0.7, params=ImpactParameters())
    ctx, scene = impact_deck_context(plan), impact_scene(plan)
    assert scene.position[0, 2] == ctx["z0"] == plan.z0
    assert scene.velocity[0, 2] == ctx["vz"] == -VELOCITY
    assert scene.timestep == ctx["timestep"] == plan.timestep
    assert [imp["steps"] for imp in ctx["impacts"]] == [plan.steps, plan.steps]
    assert scene.restitution[(1, 2)] == ctx["restitution"] == 0.7
    assert scene.templates[0].a_sp == ctx["a_sp"] == plan.a_sp
    corners = scene.walls[0].vertices[:, :2]
    assert abs(corners).max() == pytest.approx(ctx["box"]["xhi"], rel=1e-15, abs=0)


def test_reference_first_impact_matches_hertz():
    p = ImpactParameters()
    row = reference_impacts(DIAMETER, VELOCITY, impacts=1, params=p)[0]
    ana = analytic_first_impact(DIAMETER, VELOCITY, p)
    for key in ("charge", "max_overlap", "max_area"):
        assert row[key] == pytest.approx(ana[key], rel=5e-3, abs=0)


def test_nan_override_is_a_case_error():
    with pytest.raises(CaseError, match=r"--set friction=nan: must be a finite number"):
        parse_overrides(["friction=nan"])
    with pytest.raises(CaseError, match=r"gain_cap=abc"):
        parse_overrides(["gain_cap=abc"])


def test_nan_cli_writes_no_deck(tmp_path, capsys):
    argv = ["impact", "--diameter", "4e-4", "--velocity", "0.1", "--workdir", str(tmp_path / "w")]
    assert main([*argv, "--set", "work_function_wall=nan"]) == EXIT_FAILURE
    assert "work_function_wall=nan: must be a finite number" in capsys.readouterr().err
    assert not (tmp_path / "w" / "in.impact").exists()


@pytest.mark.parametrize(
    ("key", "value", "error", "message"),
    [
        ("friction", math.nan, ValueError, "nan cannot go into a deck"),
        ("gap0", math.inf, ValueError, "inf cannot go into a deck"),
        ("restitution", True, TypeError, "booleans are not deck numbers"),
    ],
)
def test_num_guards_the_impact_deck(key, value, error, message):
    """The deck goes through deck/render.py's ``num``: a bad number is refused, not written."""
    ctx = impact_deck_context(plan_impacts(DIAMETER, VELOCITY))
    render_impact_deck(ctx)  # the plan's own context renders
    with pytest.raises(error, match=message):
        render_impact_deck({**ctx, key: value})


def _imports(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
    return names


def test_imports_go_one_way():
    """The plan imports no engine; no engine (deck, refdem, engine) imports the experiment."""
    plan_imports = _imports(PACKAGE / "impact" / "plan.py")
    assert not {m for m in plan_imports if m.startswith(("tribodem.deck", "tribodem.refdem"))}
    assert not {m for m in plan_imports if m.startswith("tribodem.engine")}
    for engine in ("deck", "refdem", "engine"):
        for path in (PACKAGE / engine).rglob("*.py"):
            up = {m for m in _imports(path) if m.startswith("tribodem.impact")}
            assert not up, f"{path.relative_to(PACKAGE)} imports {up}"


def test_the_engine_is_chosen_by_the_engine_interface(monkeypatch):
    """`impact --engine` takes the engine interface's names and its get_engine: no list
    or if/else of its own."""
    import tribodem.impact.experiment as experiment
    from tribodem.engine.interface import ENGINE_NAMES
    from tribodem.errors import UsageError
    from tribodem.impact import ENGINES, impact_experiment

    assert ENGINES is ENGINE_NAMES and set(experiment._SIDES) == set(ENGINE_NAMES)
    asked = []
    real = experiment.get_engine

    def spy(name):
        asked.append(name)
        return real(name)

    monkeypatch.setattr(experiment, "get_engine", spy)
    res = impact_experiment(DIAMETER, VELOCITY, impacts=1, engine="reference")
    assert asked == ["reference"]
    ref = reference_impacts(DIAMETER, VELOCITY, impacts=1)[0]
    assert res["impacts"][0]["charge"] == pytest.approx(ref["charge"], rel=1e-12, abs=0)
    with pytest.raises(UsageError, match="--engine 'gpu': no such engine"):
        impact_experiment(DIAMETER, VELOCITY, engine="gpu")
    assert asked == ["reference", "gpu"]


def test_cli_impact_engine_choices_are_the_interface_names(capsys):
    from tribodem.engine.interface import ENGINE_NAMES

    with pytest.raises(SystemExit) as exc:
        main(["impact", "--diameter", "4e-4", "--velocity", "0.1", "--engine", "gpu"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'gpu'" in err and all(repr(n) in err for n in ENGINE_NAMES)
