"""``fix tribocharge ... law fresh_area contact_radius rho_1 ... rho_T`` against closed forms
(docs/model.md#contact-radius-of-the-fresh-area-law, docs/fix_tribocharge.md): a sphere
rolling on a plate with rho = 2R charges 2^(4/3) times as fast per distance rolled as with
rho = R (a x 2^(1/3), travel x 2); rho == R and rho = 0 are bit-identical to no keyword; the
keyword is refused with the collision law and for a negative radius."""

from __future__ import annotations

import math

import pytest
from plugin_decks import (
    GOOD_TRIBO,
    ROLL_RADIUS,
    fix_error,
    plate_deck,
    rolling_plate_deck,
    thermo_rows,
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
SCALE = 1e-2  # stiffness scale of the rolling runs [1]
ROLL_V, ROLL_DT, ROLL_STEPS = 1.0, 1e-7, 10000  # [m/s], [s], L = 1 mm


def _weight_overlap(scale: float) -> float:
    """DEM overlap under the sphere's weight at the stiffness scale [m]:
    m g = 4/3 E*_sim sqrt(R) delta^(3/2)."""
    r = ROLL_RADIUS
    mass = 1500.0 * 4.0 / 3.0 * math.pi * r**3
    es = effective_modulus(scale * E_P, NU, scale * E_W, NU)
    return (3.0 * mass * 9.81 / (4.0 * es * math.sqrt(r))) ** (2.0 / 3.0)


def _stepped(rho_over_r: float) -> tuple[float, float]:
    """The fresh-area rule stepped as the fix steps it, with rho = rho_over_r R: the first
    touching step grows S (x (rho/R)^(2/3)), each further step travels 2 a' (rho/R) v dt,
    a' = a (rho/R)^(1/3); returns (q after the roll [C], q after the first step [C])."""
    r = ROLL_RADIUS
    delta = -((r - _weight_overlap(SCALE)) - r)  # as the fix computes it from z
    f = rho_over_r ** (1.0 / 3.0)
    s0 = math.pi * r * delta * SCALE**0.4 * f * f  # (E*_sim/E*_real)^(2/5) = scale^(2/5)
    a = math.sqrt(r * delta * SCALE ** (2.0 / 3.0)) * f
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    q1 = float(charge_law.wall_transfer(0.0, A_SP, s0, K_S, DPHI, GAP, XI))
    g = K_S * 2.0 * a * rho_over_r * ROLL_V * ROLL_DT * XI * GAP / (EPSILON_0 * A_SP)
    return q_inf - (q_inf - q1) * (1.0 - g) ** (ROLL_STEPS - 1), q1


def _roll(work, extra: str) -> list[dict[str, float]]:
    """Thermo rows of the rolling deck with ``extra`` after the fresh-area keywords."""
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
        youngs=(SCALE * E_P, SCALE * E_W),
    )
    return thermo_rows(run_deck(deck).stdout)


def _rolled(rows: list[dict[str, float]]) -> float:
    return [r for r in rows if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]


def test_rolling_with_twice_the_radius_charges_2_to_the_4_3_per_distance(tmp_path, driver):
    """rho = 2R through the keyword on a single sphere: the rolled charge follows the
    stepped rule with a x 2^(1/3) and travel rho |dn| = 2 v dt, and the charging rate per
    distance, ln((q_inf - q_1)/(q_inf - q_L))/L, is 2^(4/3) times that of rho = R."""
    r = ROLL_RADIUS
    rows_1 = _roll(tmp_path / "own", "")
    rows_2 = _roll(tmp_path / "twice", f"contact_radius {2.0 * r!r} 0")
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    length = ROLL_V * ROLL_DT * ROLL_STEPS
    rates = []
    for rows, ratio in ((rows_1, 1.0), (rows_2, 2.0)):
        q, (q_ref, q1) = _rolled(rows), _stepped(ratio)
        rate = math.log((q_inf - q1) / (q_inf - q)) / length
        rates.append(rate)
        print(f"rho = {ratio:g} R: q = {q:.12e} C, stepped rule {q_ref:.12e} C, rate {rate:.6e}/m")
        assert rows[-1]["tribo[3]"] == 1  # one episode
        assert q == pytest.approx(q_ref, rel=1e-6, abs=0.0)
    print(f"rate ratio {rates[1] / rates[0]:.6f}, 2^(4/3) = {2.0 ** (4.0 / 3.0):.6f}")
    assert rates[1] / rates[0] == pytest.approx(2.0 ** (4.0 / 3.0), rel=0.01)


def test_rho_equal_to_the_radius_or_zero_is_bit_identical_to_no_keyword(tmp_path, driver):
    """N = 1: rho = D_v/2 = R (the deck's value under contact_radius = "particle") and 0
    (the sphere's own radius) leave every thermo value unchanged, bit for bit."""
    plain = _roll(tmp_path / "plain", "")
    same = _roll(tmp_path / "same", f"contact_radius {ROLL_RADIUS!r} 0")
    zero = _roll(tmp_path / "zero", "contact_radius 0 0")
    assert _rolled(plain) != 0.0
    assert same == plain
    assert zero == plain


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (
            " contact_radius 1e-4 0",
            "keyword 'contact_radius' belongs to 'law fresh_area'",
        ),
        (" law fresh_area contact_radius -1e-4 0", "keyword 'contact_radius' must be >= 0"),
        (" law fresh_area contact_radius 1e-4", "keyword 'contact_radius' expects 2 values"),
    ],
)
def test_contact_radius_errors_name_the_keyword(tmp_path, driver, extra, message):
    deck = plate_deck(tmp_path, tribo=GOOD_TRIBO + extra)
    text = fix_error(deck, driver)
    assert "Fix tribocharge (id tribo)" in text
    assert message in text
