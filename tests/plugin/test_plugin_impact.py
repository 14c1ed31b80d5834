"""Single-sphere impacts under liggghts-tribo against Hertz theory (docs/model.md)."""

from __future__ import annotations

import math

import pytest

from tribodem.impact import (
    ImpactParameters,
    analytic_first_impact,
    impact_experiment,
    parse_overrides,
    q_infinity,
    run_impacts,
)
from tribodem.physics import charge as charge_law

pytestmark = pytest.mark.liggghts

DIAMETER = 4e-4  # paper's sphere, D_max = 0.4 mm [m]
VELOCITY = 1.0  # [m/s]


def _wall_gain(params: ImpactParameters, area: float) -> float:
    a_sp = math.pi * DIAMETER**2
    return float(
        charge_law.transfer_gain(params.k_s, area, params.gap_wall, params.image_factor, a_sp)
    )


def test_single_impact_matches_hertz(driver):
    result = impact_experiment(DIAMETER, VELOCITY, impacts=1)
    sim, ana = result["impacts"][0], result["analytic"]
    for key in ("charge", "max_overlap", "max_area"):
        rel = abs(sim[key] - ana[key]) / ana[key]
        print(f"{key}: LIGGGHTS {sim[key]:.9e}  Hertz {ana[key]:.9e}  rel.diff {rel:.2e}")
        assert rel < 5e-3
    # the charge is k_s S_m dV of the area the fix itself reports (q0 = 0)
    expected = 0.02 * sim["max_area"] * (4.70 - 4.52)
    print(f"charge from reported area {expected:.12e} vs {sim['charge']:.12e}")
    assert sim["charge"] == pytest.approx(expected, rel=1e-12, abs=0)


def test_repeated_impacts_approach_q_inf_geometrically(driver):
    n = 6
    params = ImpactParameters()
    result = impact_experiment(DIAMETER, VELOCITY, impacts=n, params=params)
    q_inf = result["q_inf"]
    g = _wall_gain(params, result["analytic"]["max_area"])
    print(f"q_inf = {q_inf:.6e} C, analytic gain g = {g:.6f}")
    q_prev = 0.0
    for k, row in enumerate(result["impacts"], start=1):
        ratio = (q_inf - row["charge"]) / (q_inf - q_prev)
        # independent recursion with the area of this impact: the fix's arithmetic
        q_rec = q_prev + float(
            charge_law.wall_transfer(
                q_prev,
                math.pi * DIAMETER**2,
                row["max_area"],
                params.k_s,
                0.18,
                params.gap_wall,
                params.image_factor,
            )
        )
        print(
            f"impact {k}: q = {row['charge']:.9e}  (q_inf-q_k)/(q_inf-q_k-1) = {ratio:.6f}"
            f"  1-g = {1 - g:.6f}  recursion {q_rec:.9e}"
        )
        assert ratio == pytest.approx(1.0 - g, rel=5e-3, abs=0)
        assert row["charge"] == pytest.approx(q_rec, rel=1e-10, abs=0)
        q_prev = row["charge"]
    assert q_inf - q_prev == pytest.approx(q_inf * (1.0 - g) ** n, rel=5e-2, abs=0)


def test_damped_impacts_charge_with_their_own_area(driver):
    run = run_impacts(DIAMETER, VELOCITY, impacts=2, restitution=0.5)
    ana = analytic_first_impact(DIAMETER, VELOCITY, ImpactParameters())
    first = run.rows[0]
    print(f"e = 0.5: overlap {first['max_overlap']:.6e} m vs undamped {ana['max_overlap']:.6e} m")
    # damping dissipates energy on loading: smaller overlap than the undamped Hertz one
    assert first["max_overlap"] < ana["max_overlap"]
    assert first["max_area"] == pytest.approx(
        math.pi * 0.5 * DIAMETER * first["max_overlap"], rel=1e-12, abs=0
    )
    assert first["charge"] == pytest.approx(0.02 * first["max_area"] * 0.18, rel=1e-12, abs=0)


def test_stiffness_correction_recovers_real_modulus_area(driver):
    reduced = parse_overrides(
        [
            "youngs_particle=8.7e6",
            "youngs_wall=2.1e8",
            "stiffness_correction=impact",
            "youngs_real_particle=8.7e9",
            "youngs_real_wall=2.1e11",
        ]
    )
    run = run_impacts(DIAMETER, VELOCITY, impacts=1, params=reduced)
    real = analytic_first_impact(DIAMETER, VELOCITY, ImpactParameters())
    soft = analytic_first_impact(DIAMETER, VELOCITY, replace_params(reduced))
    row = run.rows[0]
    print(
        f"E/1000 with impact correction: dq {row['charge']:.6e} C, full-stiffness Hertz "
        f"{real['charge']:.6e} C, uncorrected {soft['charge']:.6e} C"
    )
    assert row["charge"] == pytest.approx(real["charge"], rel=5e-3, abs=0)
    assert row["max_overlap"] == pytest.approx(soft["max_overlap"], rel=5e-3, abs=0)


def replace_params(params: ImpactParameters) -> ImpactParameters:
    """The same parameters without stiffness correction."""
    return parse_overrides(["stiffness_correction=none"], params)


def test_gain_guard_counts_overshoot_and_caps(driver):
    params = parse_overrides(["k_s=0.06"])
    g = _wall_gain(params, analytic_first_impact(DIAMETER, VELOCITY, params)["max_area"])
    run = run_impacts(DIAMETER, VELOCITY, impacts=3, params=params)
    last = run.rows[-1]
    print(
        f"k_s = 0.06: analytic g = {g:.4f}, fix reports g_max = {last['gain']:.4f}, "
        f"overshoots = {last['overshoots']:.0f}"
    )
    assert g > 1.0
    assert last["gain"] == pytest.approx(g, rel=5e-3, abs=0)
    assert last["overshoots"] == 3
    assert "transfers had gain g > 1" in run.stdout
    q_inf = q_infinity(DIAMETER, params)
    assert run.rows[0]["charge"] > q_inf  # overshoot
    capped = run_impacts(
        DIAMETER, VELOCITY, impacts=2, params=parse_overrides(["gain_cap=1"], params)
    )
    print(f"gain_cap 1: q1 = {capped.rows[0]['charge']:.12e}, q_inf = {q_inf:.12e}")
    assert capped.rows[0]["charge"] == pytest.approx(q_inf, rel=1e-9, abs=0)
    assert capped.rows[1]["charge"] == pytest.approx(q_inf, rel=1e-9, abs=0)
    assert capped.rows[-1]["overshoots"] == 2  # g is reported uncapped
