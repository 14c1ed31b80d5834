"""``fix tribocharge ... law fresh_area wall_travel either`` against closed forms
(docs/model.md#travel-over-the-wall, docs/fix_tribocharge.md): a wall contact's travel is the
larger of the contact point's travels over the sphere (p, body frame) and over the wall (w,
the wall's frame), as a pair's is the larger of its two spheres'.

- A sphere sliding without rotation over L on a plate: ``either`` charges the stepped rule of
  Σ ΔS_fresh = S_0 + 2aL (within 1e-6; the area within 1 %), ``sphere`` only S_0.
- Rolling without slip: ``either`` equals ``sphere`` within 1e-6 (|Δw| = |Δp|).
- A sphere carried round by a turning plate without slip (``fix move/mesh rotate`` +
  ``mesh_rotation``, or a static plate with ``surface_ang_vel`` + ``mesh_spin``) travels
  nothing in the wall's frame; the two motions agree within 1 %.
- A restart in the middle of a slide (or of a carried turn) carries the wall point: the
  charge is that of the uninterrupted run.
- The keywords' errors name the keyword.
"""

from __future__ import annotations

import math

import pytest
from plugin_decks import (
    GOOD_TRIBO,
    ROLL_RADIUS,
    TURN_RADIUS,
    fix_error,
    plate_deck,
    rolling_plate_deck,
    thermo_rows,
    turntable_deck,
)

from tribodem.constants import EPSILON_0
from tribodem.engine import run_deck
from tribodem.physics import charge as charge_law
from tribodem.physics.hertz import effective_modulus

pytestmark = pytest.mark.liggghts

# every pytest.approx of a charge gives abs=0.0 (charges here are 1e-15 .. 1e-12 C)
E_P, E_W, NU = 8.7e9, 2.1e11, 0.3  # real moduli of sphere and wall [Pa], Poisson [1]
K_S, DPHI, GAP, XI = 0.005, 4.70 - 4.52, 130e-9, 2.0  # [C m^-2 V^-1], [V], [m], [1]
A_SP = 5.03e-7  # [m^2]
FRESH = f"law fresh_area stiffness_correction impact youngs_real {E_P!r} {E_W!r}"
SCALE = 1e-2  # stiffness scale of the runs [1]
YOUNGS = (SCALE * E_P, SCALE * E_W)  # simulated moduli [Pa]
ROLL_V, ROLL_DT, ROLL_STEPS = 1.0, 1e-7, 10000  # [m/s], [s], L = 1 mm
TURN_W, TURN_DT, TURN_STEPS = 50.0, 5e-7, (10000, 10000)  # [rad/s], [s], 0.01 s: 0.5 rad


def _weight_overlap(scale: float) -> float:
    """DEM overlap under the sphere's weight at the stiffness scale [m]:
    m g = 4/3 E*_sim sqrt(R) delta^(3/2)."""
    r = ROLL_RADIUS
    mass = 1500.0 * 4.0 / 3.0 * math.pi * r**3
    es = effective_modulus(scale * E_P, NU, scale * E_W, NU)
    return (3.0 * mass * 9.81 / (4.0 * es * math.sqrt(r))) ** (2.0 / 3.0)


def _stepped(travel_steps: int, step_travel: float) -> tuple[float, float, float, float]:
    """The fresh-area rule stepped as the fix steps it: the first touching step grows S_0,
    each of ``travel_steps`` further steps travels ``step_travel`` [m] at constant a;
    returns (q after them [C], q after the first step [C], S_0 [m²], a [m])."""
    r = ROLL_RADIUS
    delta = -((r - _weight_overlap(SCALE)) - r)  # as the fix computes it from z
    s0 = math.pi * r * delta * SCALE**0.4  # (E*_sim/E*_real)^(2/5) = scale^(2/5)
    a = math.sqrt(r * delta * SCALE ** (2.0 / 3.0))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    q1 = float(charge_law.wall_transfer(0.0, A_SP, s0, K_S, DPHI, GAP, XI))
    g = K_S * 2.0 * a * step_travel * XI * GAP / (EPSILON_0 * A_SP)
    return q_inf - (q_inf - q1) * (1.0 - g) ** travel_steps, q1, s0, a


def _fresh_area(q: float) -> float:
    """Σ ΔS_fresh [m²] that takes a wall contact from 0 to charge ``q`` [C] (each step
    moves g = k_s ΔS ξ z/(ε0 A_sp) of the way to q_∞; in the limit of small steps)."""
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    return -math.log(1.0 - q / q_inf) * EPSILON_0 * A_SP / (K_S * XI * GAP)


def _plate(work, extra: str, omega: tuple[float, float, float] | None) -> float:
    """Charge of the sphere after :data:`ROLL_STEPS` on the plate (``omega`` None: rolling
    without slip; (0, 0, 0): sliding without rotation) [C]."""
    work.mkdir()
    deck = rolling_plate_deck(
        work,
        f"{FRESH} {extra}",
        _weight_overlap(SCALE),
        ROLL_V,
        ROLL_DT,
        ROLL_STEPS,
        k_s=K_S,
        a_sp=A_SP,
        omega=omega,
        youngs=YOUNGS,
    )
    rows = thermo_rows(run_deck(deck).stdout)
    assert [r for r in rows if r["Step"] == ROLL_STEPS][-1]["tribo[3]"] == 1  # one episode
    return [r for r in rows if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]


def test_sliding_counts_the_travel_over_the_wall(tmp_path, driver):
    """A sphere sliding without rotation over L = 1 mm: ``either`` charges the stepped rule
    with travel |Δw| = v dt per step, Σ ΔS_fresh = S_0 + 2aL (within 1 %); ``sphere`` (and
    no keyword, bit for bit) only the first step's S_0."""
    still = (0.0, 0.0, 0.0)
    q_either = _plate(tmp_path / "either", "wall_travel either", still)
    q_sphere = _plate(tmp_path / "sphere", "wall_travel sphere", still)
    q_plain = _plate(tmp_path / "plain", "", still)
    q_ref, q1, s0, a = _stepped(ROLL_STEPS - 1, ROLL_V * ROLL_DT)
    length = ROLL_V * ROLL_DT * ROLL_STEPS
    print(
        f"either {q_either:.12e} C (stepped {q_ref:.12e}), sphere {q_sphere:.12e} C (q1 {q1:.12e})"
    )
    print(f"fresh area {_fresh_area(q_either):.6e} m², S_0 + 2aL = {s0 + 2 * a * length:.6e} m²")
    assert q_either == pytest.approx(q_ref, rel=1e-6, abs=0.0)
    assert _fresh_area(q_either) == pytest.approx(s0 + 2.0 * a * length, rel=0.01)
    assert q_sphere == pytest.approx(q1, rel=1e-12, abs=0.0)
    assert q_plain == q_sphere
    assert q_either > 10.0 * q_sphere


def test_rolling_without_slip_is_the_same_under_either(tmp_path, driver):
    """Rolling without slip: the point travels v dt over the wall and R |Δn_body| = v dt
    (to (ω dt)²) over the sphere, so ``either`` charges what ``sphere`` does (1e-6)."""
    q_either = _plate(tmp_path / "either", "wall_travel either", None)
    q_sphere = _plate(tmp_path / "sphere", "", None)
    q_ref, _, _, _ = _stepped(ROLL_STEPS - 1, ROLL_V * ROLL_DT)
    print(f"either {q_either:.12e} C, sphere {q_sphere:.12e} C, stepped {q_ref:.12e} C")
    assert q_either == pytest.approx(q_sphere, rel=1e-6, abs=0.0)
    assert q_sphere == pytest.approx(q_ref, rel=1e-6, abs=0.0)


def _turn(work, stage: str, extra: str, motion: str, slide: float = 0.0) -> dict[str, float]:
    """Last thermo row of :func:`turntable_deck` (``stage`` "full" or "restart")."""
    if stage == "full":
        work.mkdir()
    deck = turntable_deck(
        work,
        stage,
        f"{FRESH} {extra}",
        motion,
        TURN_W,
        _weight_overlap(SCALE),
        TURN_DT,
        TURN_STEPS,
        YOUNGS,
        k_s=K_S,
        a_sp=A_SP,
        slide=slide,
    )
    return thermo_rows(run_deck(deck, workdir=work).stdout)[-1]


@pytest.mark.parametrize("motion", ["rotate", "surface"])
def test_a_sphere_carried_with_the_wall_travels_nothing(tmp_path, driver, motion):
    """The turntable carries the sphere 0.5 rad round (0.2 mm of lab path under it):
    in the wall's frame the contact point stays, so ``either`` adds less than 1 % of what
    that path would add as sliding (2a L), and charges what ``sphere`` charges (1 %)."""
    row_e = _turn(tmp_path / "either", "full", "wall_travel either", motion)
    row_s = _turn(tmp_path / "sphere", "full", "", motion)
    steps = sum(TURN_STEPS)
    arc = TURN_RADIUS * TURN_W * TURN_DT * steps
    assert math.hypot(row_e["px"], row_e["py"]) == pytest.approx(TURN_RADIUS, rel=1e-3)
    assert math.atan2(row_e["py"], row_e["px"]) == pytest.approx(arc / TURN_RADIUS, rel=1e-3)
    _, q1, s0, _ = _stepped(0, 0.0)
    slid = _fresh_area(_stepped(steps - 1, arc / steps)[0]) - s0  # 2aL if it slid [m²]
    extra = _fresh_area(row_e["tribo[2]"]) - _fresh_area(row_s["tribo[2]"])
    print(
        f"{motion}: either {row_e['tribo[2]']:.12e} C, sphere {row_s['tribo[2]']:.12e} C, "
        f"q1 {q1:.12e} C; extra area {extra:.3e} m², 2aL {slid:.3e} m²"
    )
    assert row_e["tribo[3]"] == 1
    assert abs(extra) < 0.01 * slid
    assert row_e["tribo[2]"] == pytest.approx(row_s["tribo[2]"], rel=0.01, abs=0.0)


def test_rotate_and_surface_motion_agree(tmp_path, driver):
    """The carried sphere's charge under ``either`` is the same (1 %) whether the plate
    turns (mesh_rotation) or stands with a surface angular velocity (mesh_spin)."""
    q = {
        m: _turn(tmp_path / m, "full", "wall_travel either", m)["tribo[2]"]
        for m in ("rotate", "surface")
    }
    print(q)
    assert q["rotate"] == pytest.approx(q["surface"], rel=0.01, abs=0.0)


@pytest.mark.parametrize(("motion", "slide"), [("static", 0.02), ("rotate", 0.0)])
def test_restart_carries_the_wall_point(tmp_path, driver, motion, slide):
    """A restart in the middle of a slide over a static plate (0.1 mm before, 0.1 mm after)
    or of a carried turn: the run from the restart file ends with the charge of the
    uninterrupted run (a dropped wall point would count |w| ~ 0.4 mm of travel at once; a
    wall frame that restarted its clock would turn w by Ω t)."""
    work = tmp_path / "run"
    full = _turn(work, "full", "wall_travel either", motion, slide)
    again = _turn(work, "restart", "wall_travel either", motion, slide)
    print(
        f"{motion}: uninterrupted {full['tribo[2]']:.17g} C, restarted {again['tribo[2]']:.17g} C"
    )
    assert again["Step"] == full["Step"]
    assert again["tribo[2]"] == pytest.approx(full["tribo[2]"], rel=1e-9, abs=0.0)
    if motion == "static":  # the slide did charge by travel over the wall
        _, q1, _, _ = _stepped(0, 0.0)
        assert full["tribo[2]"] > 2.0 * q1


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (" wall_travel either", "keyword 'wall_travel' is a rule of 'law fresh_area'"),
        (" law fresh_area wall_travel both", "keyword 'wall_travel' expects 'sphere' or 'either'"),
        (
            " law fresh_area mesh_rotation plate 1 0 0 1",
            "keyword 'mesh_rotation' frames the wall point of 'wall_travel either'",
        ),
        (
            " law fresh_area wall_travel either mesh_rotation plate v_w 0 0 1",
            "keyword 'mesh_rotation' expects a number (W, rad/s)",
        ),
        (
            " law fresh_area wall_travel either mesh_rotation drum 1 0 0 1",
            "keyword 'mesh_rotation' names mesh 'drum', which is not in 'meshes'",
        ),
        (
            " law fresh_area wall_travel either mesh_rotation plate 1 0 0 1",
            "'mesh_rotation plate' is given but no fix move/mesh moves mesh 'plate'",
        ),
    ],
)
def test_wall_travel_errors_name_the_keyword(tmp_path, driver, extra, message):
    deck = plate_deck(tmp_path, tribo=GOOD_TRIBO + extra)
    text = fix_error(deck, driver)
    assert "Fix tribocharge (id tribo)" in text
    assert message in text


def test_a_moving_mesh_without_its_rotation_is_refused(tmp_path, driver):
    """``wall_travel either`` on a mesh that fix move/mesh turns, without mesh_rotation."""
    work = tmp_path / "run"
    work.mkdir()
    deck = turntable_deck(
        work,
        "full",
        f"{FRESH} wall_travel either",
        "rotate",
        TURN_W,
        _weight_overlap(SCALE),
        TURN_DT,
        (10, 10),
        YOUNGS,
    )
    deck.write_text(deck.read_text().replace(" mesh_rotation plate", " #"))
    text = fix_error(deck, driver, workdir=work)
    assert "'wall_travel either' needs the frame of mesh 'plate'" in text
    assert "mesh_rotation plate W ax ay az" in text
