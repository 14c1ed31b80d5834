"""The fresh-area state machine against closed forms (docs/model.md#fresh-area-law).

Per-step inputs are generated from Hertz closed forms (tribodem.physics.hertz) at several
stiffness scales, as an engine would hand them over: the impact-corrected area S, the
contact radius a from the elastic contact force at the real modulus, the contact point
R n̂ in the sphere's body frame.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tribodem.constants import EPSILON_0
from tribodem.errors import EngineError
from tribodem.physics.charge import (
    AREA_EXPONENT_IMPACT,
    area_correction,
    pair_transfer,
    wall_transfer,
)
from tribodem.physics.fresh_area import (
    STATE_FIELDS,
    STATE_SIZE,
    FreshAreaTracker,
    fresh_area_charge,
    fresh_area_state,
    fresh_area_step,
)
from tribodem.physics.hertz import effective_modulus, hertz_contact_area, hertz_max_overlap

R = 1.0e-4  # sphere radius [m]
RHO = 1500.0  # density [kg/m³]
MASS = RHO * 4.0 / 3.0 * math.pi * R**3  # [kg]
E_P, E_W, NU = 8.7e9, 2.1e11, 0.3  # particle, wall modulus [Pa], Poisson [-]
E_REAL = effective_modulus(E_P, NU, E_W, NU)
K_S, DPHI, GAP, XI = 0.02, 0.18, 130e-9, 2.0  # paper values (SI)
WALL = 0  # partner id of the wall (sphere ids start at 1)
DOWN = (0.0, 0.0, -R)  # contact point of a sphere on a plate, body frame = lab [m]
SCALES = (1e-4, 1e-3, 1e-2, 1e-1, 1.0)


def e_sim(scale: float) -> float:
    """E* of the DEM at a stiffness scale [Pa]."""
    return effective_modulus(scale * E_P, NU, scale * E_W, NU)


def real_radius_from_overlap(overlap: float, estar_sim: float) -> float:
    """a from the DEM's elastic Hertz force at the real modulus [m]:
    F = 4/3 E*_sim √R δ^(3/2), a = (3 F R / (4 E*_real))^(1/3)."""
    force = 4.0 / 3.0 * estar_sim * math.sqrt(R) * overlap**1.5
    return (3.0 * force * R / (4.0 * E_REAL)) ** (1.0 / 3.0)


def wall_dv(q: float, a_sp: float) -> float:
    """ΔV of a wall contact [V]: (φ_wall − φ_p) − ξ z q / (ε0 A_sp)."""
    return DPHI - XI * GAP / EPSILON_0 * q / a_sp


def impact_areas(scale: float, speed: float, steps: int) -> list[float]:
    """Impact-corrected areas of a head-on Hertz wall impact at a stiffness scale [m²]:
    δ(t) = δ_max sin(π t / t_c), sampled so that one sample is the peak."""
    es = e_sim(scale)
    d_max = hertz_max_overlap(MASS, speed, es, R)
    return [
        float(
            hertz_contact_area(R, d_max * math.sin(math.pi * k / steps))
            * area_correction(E_REAL, es, AREA_EXPONENT_IMPACT)
        )
        for k in range(1, steps)
    ]


# ---------------------------------------------------------------- (a) one binary impact
@pytest.mark.parametrize("scale", [1e-4, 1e-2, 1.0])
def test_impact_fresh_area_is_real_peak_area_and_charge_is_eq4(scale):
    speed, q0 = 0.2, 1.0e-15
    s_real = hertz_contact_area(R, hertz_max_overlap(MASS, speed, E_REAL, R))
    a_sp = K_S * s_real * XI * GAP / (EPSILON_0 * 0.3)  # gain g = 0.3
    tr = FreshAreaTracker()
    q, total = q0, 0.0
    for s in [*impact_areas(scale, speed, 400), 0.0]:
        tr.begin_step()
        if s > 0.0:
            dv = wall_dv(q, a_sp)  # charges at the start of the step
            st = tr.step(1, WALL, s, math.sqrt(s / math.pi), DOWN, None, dv)
            total += st.fresh
            q += fresh_area_charge(K_S, st, dv)
        tr.end_step()
    assert total == pytest.approx(s_real, rel=1e-12, abs=0)
    eq4 = wall_transfer(q0, a_sp, s_real, K_S, DPHI, GAP, XI)
    gain = K_S * s_real * XI * GAP / (EPSILON_0 * a_sp)
    assert gain == pytest.approx(0.3, rel=1e-6, abs=0)  # a sizeable gain: the ΔV rule matters
    assert q - q0 == pytest.approx(float(eq4), rel=1e-12, abs=0)


def test_unfrozen_dv_would_not_give_eq4():
    """Charging the growth with each step's ΔV gives the continuous limit
    q_eq − q = (q_eq − q0) e^(−g), not Eq. 4's (1 − g): why ΔV is frozen per growth run."""
    speed = 0.2
    areas = impact_areas(1e-2, speed, 400)
    s_m = max(areas)
    a_sp = K_S * s_m * XI * GAP / (EPSILON_0 * 0.3)  # gain g = 0.3
    q, prev = 0.0, 0.0
    for s in areas:
        q += K_S * max(0.0, s - prev) * wall_dv(q, a_sp)
        prev = max(prev, s)
    gain = K_S * s_m * XI * GAP / (EPSILON_0 * a_sp)
    q_eq = EPSILON_0 * DPHI * a_sp / (XI * GAP)
    assert q == pytest.approx(q_eq * (1.0 - math.exp(-gain)), rel=1e-3, abs=0)
    assert abs(q / float(wall_transfer(0.0, a_sp, s_m, K_S, DPHI, GAP, XI)) - 1.0) > 0.05


def test_pair_impact_is_eq4_and_conserves_charge_exactly():
    speed, a_i, a_j, q_i0, q_j0 = 0.1, 3.0e-9, 5.0e-9, 2.0e-15, -1.0e-15
    zp = 260e-9
    areas = impact_areas(1e-3, speed, 300)
    tr = FreshAreaTracker()
    q_i, q_j = q_i0, q_j0
    p_i, p_j = (R, 0.0, 0.0), (-R, 0.0, 0.0)
    for s in areas:
        tr.begin_step()
        dv = -zp / EPSILON_0 * (q_i / a_i - q_j / a_j)  # same material: φ_j − φ_i = 0
        st_i = tr.step(1, 2, s, math.sqrt(s / math.pi), p_i, p_j, dv)
        st_j = tr.step(2, 1, s, math.sqrt(s / math.pi), p_j, p_i, -dv)
        assert st_i.fresh == st_j.fresh
        dq_i, dq_j = fresh_area_charge(K_S, st_i, dv), fresh_area_charge(K_S, st_j, -dv)
        assert dq_i == -dq_j
        q_i, q_j = q_i + dq_i, q_j + dq_j
        tr.end_step()
    eq4 = pair_transfer(q_i0, a_i, 0.0, q_j0, a_j, 0.0, max(areas), K_S, zp)
    assert q_i - q_i0 == pytest.approx(float(eq4), rel=1e-12, abs=0)
    assert (q_i - q_i0) / (q_j0 - q_j) == pytest.approx(1.0, rel=1e-12, abs=0)  # increments: exact


# ------------------------------------------------------- (b) rolling without slip on a plate
def rolled_fresh_area(scale: float, distance: float, steps: int) -> tuple[float, float, float]:
    """Σ ΔS_fresh of a sphere rolling without slip over ``distance`` on a plate under its
    weight; returns (Σ ΔS_fresh [m²], the first step's S [m²], the DEM overlap [m])."""
    es = e_sim(scale)
    force = MASS * 9.81
    overlap = (3.0 * force / (4.0 * es * math.sqrt(R))) ** (2.0 / 3.0)  # DEM, Hertz
    area = float(hertz_contact_area(R, overlap) * area_correction(E_REAL, es, AREA_EXPONENT_IMPACT))
    a = real_radius_from_overlap(overlap, es)
    turn = distance / (R - overlap)  # no slip at the contact point, lever R − δ
    tr = FreshAreaTracker()
    total = 0.0
    for k in range(steps + 1):
        th = turn * k / steps  # body turns about +y; lab contact direction stays −z
        tr.begin_step()
        total += tr.step(1, WALL, area, a, (R * math.sin(th), 0.0, -R * math.cos(th))).fresh
        tr.end_step()
    return total, area, overlap


def test_rolling_fresh_area_is_start_area_plus_swept_band_at_every_stiffness():
    distance = 1.0e-3
    a_force = (3.0 * MASS * 9.81 * R / (4.0 * E_REAL)) ** (1.0 / 3.0)  # closed form, real E
    totals, overlaps = [], []
    for scale in SCALES:
        total, s0, overlap = rolled_fresh_area(scale, distance, 2000)
        assert total == pytest.approx(s0 + 2.0 * a_force * distance, rel=1e-3, abs=0)  # δ/R, S_0
        totals.append(total)
        overlaps.append(overlap)
    assert max(overlaps) / min(overlaps) > 400.0  # the DEM contacts differ ...
    assert max(totals) / min(totals) - 1.0 < 1e-2  # ... the fresh area does not


def test_rolling_with_the_dem_radius_would_depend_on_stiffness():
    """Travel with the simulated a = √(R δ) instead of the force's real-modulus a grows
    as scale^(−1/3): why the travel uses a from the force."""
    bands = [2.0 * math.sqrt(R * rolled_fresh_area(s, 1e-3, 10)[2]) for s in (1e-4, 1.0)]
    assert bands[0] / bands[1] == pytest.approx(1e4 ** (1.0 / 3.0), rel=1e-9, abs=0)


def test_rolling_charge_approaches_equilibrium_exponentially_in_the_swept_area():
    """Travel charges with each step's ΔV: q_∞ − q = (q_∞ − q_1) exp(−k_s ξ z ΣΔS_travel /
    (ε0 A_sp)) once the step is small (docs/model.md#potential-difference-of-a-growth-run)."""
    s0, a, a_sp, steps = 1.0e-12, math.sqrt(1.0e-12 / math.pi), 2.0e-7, 4000
    length = 0.5e-3  # rolled [m]; k_s ξ z 2 a L / (ε0 A_sp) ≈ 1.7
    tr = FreshAreaTracker()
    q, swept, q1 = 0.0, 0.0, 0.0
    for k in range(steps + 1):
        th = length / R * k / steps
        tr.begin_step()
        dv = wall_dv(q, a_sp)
        st = tr.step(1, WALL, s0, a, (R * math.sin(th), 0.0, -R * math.cos(th)), None, dv)
        q += fresh_area_charge(K_S, st, dv)
        swept += st.travel
        q1 = q if k == 0 else q1
        tr.end_step()
    q_eq = EPSILON_0 * DPHI * a_sp / (XI * GAP)
    decay = math.exp(-K_S * XI * GAP * swept / (EPSILON_0 * a_sp))
    assert 1.0 < -math.log(decay) < 3.0
    assert q_eq - q == pytest.approx((q_eq - q1) * decay, rel=1e-3, abs=0)


# ------------------------------------------------------------------ (c) chatter, re-contact
def chatter(tracker: FreshAreaTracker, cycles: int, s0: float, point=DOWN) -> float:
    """Touch 6 steps (area rising to s0), separate 3 steps, repeat; returns Σ ΔS_fresh."""
    total = 0.0
    for _ in range(cycles):
        for frac in (0.25, 0.5, 0.8, 1.0, 1.0, 0.9):
            tracker.begin_step()
            s = frac * s0
            total += tracker.step(1, WALL, s, math.sqrt(s / math.pi), point).fresh
            tracker.end_step()
        for _ in range(3):
            tracker.begin_step()
            tracker.end_step()
    return total


def test_chatter_at_the_same_spot_adds_nothing_after_the_first_contact():
    s0 = 1.0e-12
    tr = FreshAreaTracker()
    assert chatter(tr, 1, s0) == s0
    assert chatter(tr, 200, s0) == 0.0
    assert tr.states[(1, WALL)][STATE_FIELDS.index("open")] == 0.0


def test_recontact_within_two_a_continues_farther_starts_a_new_episode():
    s0 = 1.0e-12
    a0 = math.sqrt(s0 / math.pi)
    tr = FreshAreaTracker()
    chatter(tr, 1, s0)
    # within 2a: the episode continues; only the travel (a_last + a) d is fresh
    d = 1.5 * a0
    shifted = (d, 0.0, -math.sqrt(R * R - d * d))
    dist = math.dist(shifted, DOWN)
    tr.begin_step()
    st = tr.step(1, WALL, 0.25 * s0, math.sqrt(0.25 * s0 / math.pi), shifted)
    tr.end_step()
    assert not st.new_episode and st.grow == 0.0
    assert st.travel == pytest.approx((0.9**0.5 + 0.5) * a0 * dist, rel=1e-12, abs=0)
    # farther than 2a from the last point: a new episode, its whole area is fresh
    for _ in range(3):
        tr.begin_step()
        tr.end_step()
    far = (3.0 * a0 + d, 0.0, -R)
    tr.begin_step()
    st = tr.step(1, WALL, 0.25 * s0, math.sqrt(0.25 * s0 / math.pi), far)
    tr.end_step()
    assert st.new_episode and st.fresh == 0.25 * s0
    # another partner at the same spot: its own episode
    tr.begin_step()
    st = tr.step(1, 7, s0, a0, far, DOWN)
    assert st.new_episode and st.fresh == s0


# ------------------------------------------------------------------ (d) restart state
def test_state_round_trips_through_json_and_dropping_it_counts_a_second_first_contact():
    s0 = 1.0e-12
    whole = FreshAreaTracker()
    uninterrupted = chatter(whole, 20, s0)

    first = FreshAreaTracker()
    before = chatter(first, 10, s0)
    restored = FreshAreaTracker.from_state(json.loads(json.dumps(first.to_state())))
    assert restored.states == first.states
    assert before + chatter(restored, 10, s0) == uninterrupted == s0
    dropped = before + chatter(FreshAreaTracker(), 10, s0)
    assert dropped == 2.0 * s0  # a machine without the state counts the contact again


def test_kernel_runs_on_a_per_atom_float_array_as_on_a_list():
    """The state is STATE_SIZE plain doubles: a numpy row (restart layout) behaves as a list."""
    lst, row = fresh_area_state(), np.array(fresh_area_state())
    assert len(STATE_FIELDS) == STATE_SIZE == row.size
    for k in range(30):
        s = 1e-12 * (1.0 + 0.5 * math.sin(0.3 * k))
        p = (R * math.sin(1e-4 * k), 0.0, -R * math.cos(1e-4 * k))
        a = fresh_area_step(lst, 3, s, math.sqrt(s / math.pi), p, None, 0.1 * k)
        b = fresh_area_step(row, 3, s, math.sqrt(s / math.pi), p, None, 0.1 * k)
        assert a == b
    assert row.tolist() == lst


def test_bad_state_and_inputs_raise_engine_errors():
    with pytest.raises(EngineError, match="expected 19"):
        fresh_area_step([0.0] * 5, 1, 1e-12, 1e-6, DOWN, None, 0.0)
    with pytest.raises(EngineError, match="area"):
        fresh_area_step(fresh_area_state(), 1, -1e-12, 1e-6, DOWN, None, 0.0)
    with pytest.raises(EngineError, match="partner id -1"):
        fresh_area_step(fresh_area_state(), -1, 1e-12, 1e-6, DOWN, None, 0.0)
    with pytest.raises(EngineError, match="keys"):
        FreshAreaTracker.from_state({"keys": [[1, 2]], "states": []})
