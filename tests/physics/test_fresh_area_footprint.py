"""The footprint travel rule of the fresh-area law against closed forms
(docs/model.md#travel-at-the-footprints-resolution): ΔS_travel = (a_A + a) d each time the
contact point is d ≥ 2 max(a_A, a) from the episode's anchor, which then moves to it."""

from __future__ import annotations

import math

import pytest

from tribodem.errors import EngineError
from tribodem.physics.fresh_area import (
    A_ANCHOR,
    ANCHOR,
    STATE_FIELDS,
    STATE_SIZE,
    TRAVEL_FOOTPRINT,
    TRAVEL_PATH,
    TRAVEL_RULES,
    FreshAreaTracker,
    fresh_area_charge,
    fresh_area_state,
    fresh_area_step,
    travel_rule,
)

R = 1.0e-4  # sphere radius [m]
WALL = 0
S0 = 1.0e-12  # contact area [m²]
A0 = math.sqrt(S0 / math.pi)  # its radius, 0.56 µm [m]


def on_circle(theta: float) -> tuple[float, float, float]:
    """Body-frame point of a sphere rolled by ``theta`` about +y (contact towards −z) [m]."""
    return (R * math.sin(theta), 0.0, -R * math.cos(theta))


def roll(rule: str, dtheta: float, steps: int, a: float = A0) -> tuple[float, list[float]]:
    """Σ ΔS_travel of a wall contact rolled ``steps`` steps of ``dtheta`` [rad] at constant
    S0 and radius ``a``; returns it [m²] and the per-step travel [m²]."""
    tr = FreshAreaTracker(rule)
    per_step = []
    for k in range(steps + 1):
        tr.begin_step()
        per_step.append(tr.step(1, WALL, S0, a, on_circle(k * dtheta)).travel)
        tr.end_step()
    return sum(per_step), per_step


def test_layout_appends_the_anchor_and_rules_are_named():
    assert STATE_SIZE == 19 == len(STATE_FIELDS)
    assert STATE_FIELDS[12:] == ("ax", "ay", "az", "bx", "by", "bz", "a_anchor")
    assert TRAVEL_RULES == {"path": TRAVEL_PATH, "footprint": TRAVEL_FOOTPRINT}
    assert (TRAVEL_PATH, TRAVEL_FOOTPRINT) == (0, 1)


def test_straight_roll_counts_the_anchor_jumps_and_stays_within_2a_of_the_path_rule():
    """Steps of chord h = 0.3 a: the anchor jumps every m steps, m the first with chord
    2R sin(m dθ/2) ≥ 2a, and each jump counts 2a × that chord (closed form)."""
    h = 0.3 * A0
    dtheta = 2.0 * math.asin(h / (2.0 * R))
    steps = 3000  # 3000 h = 900 a of roll
    m = next(k for k in range(1, 100) if 2.0 * R * math.sin(k * dtheta / 2.0) >= 2.0 * A0)
    jump = 2.0 * R * math.sin(m * dtheta / 2.0)
    expected = (steps // m) * 2.0 * A0 * jump
    foot, per_step = roll("footprint", dtheta, steps)
    path, _ = roll("path", dtheta, steps)
    assert m == 7
    assert foot == pytest.approx(expected, rel=1e-9, abs=0)
    assert sum(1 for t in per_step if t > 0.0) == steps // m
    assert path == pytest.approx(steps * 2.0 * A0 * h, rel=1e-9, abs=0)
    # L − r with 0 ≤ r < 2a: the footprint rule lags the path rule by less than 2a (a_A + a)
    assert 0.0 <= path - foot < 2.0 * A0 * 2.0 * A0 * (1.0 + 1e-6)


def test_straight_roll_with_a_varying_radius_counts_a_anchor_plus_a_times_d():
    """a varies each step; the expected sum is computed from the points by the rule's
    words: distance from the anchor, jump at d ≥ 2 max(a_A, a), count (a_A + a) d."""
    dtheta = 2.0 * math.asin(0.4 * A0 / (2.0 * R))
    pts = [on_circle(k * dtheta) for k in range(800)]
    radii = [A0 * (1.0 + 0.3 * math.sin(0.05 * k)) for k in range(800)]
    expected, anchor, a_anchor = 0.0, pts[0], radii[0]
    for p, a in zip(pts[1:], radii[1:], strict=True):
        d = math.dist(p, anchor)
        if d >= 2.0 * max(a_anchor, a):
            expected += (a_anchor + a) * d
            anchor, a_anchor = p, a
    st = fresh_area_state()
    got = sum(
        fresh_area_step(st, WALL, S0, a, p, None, 0.0, TRAVEL_FOOTPRINT).travel
        for p, a in zip(pts, radii, strict=True)
    )
    assert expected > 0.0
    assert got == pytest.approx(expected, rel=1e-12, abs=0)


def test_oscillation_within_the_footprint_adds_nothing_under_footprint_only():
    """The point rocks ±0.8 a about its first position, 500 steps: path rule 2a per unit
    path (> 0), footprint rule nothing (the point never leaves 2a of the anchor)."""
    amp = 0.8 * A0 / R  # angle of a 0.8 a excursion [rad]
    totals = {}
    for rule in ("path", "footprint"):
        tr = FreshAreaTracker(rule)
        travel = 0.0
        for k in range(500):
            tr.begin_step()
            travel += tr.step(1, WALL, S0, A0, on_circle(amp * math.sin(0.7 * k))).travel
            tr.end_step()
        totals[rule] = travel
    assert totals["footprint"] == 0.0
    assert totals["path"] > 100.0 * 2.0 * A0 * A0  # hundreds of a of path, each 2a wide


def test_pair_rocking_of_either_sphere_within_the_footprint_adds_nothing():
    st = fresh_area_state()
    total = 0.0
    for k in range(300):
        c = 0.9 * A0 * math.sin(0.3 * k)
        p, q = (c, 0.0, -R), (0.0, -c, R)
        total += fresh_area_step(st, 5, S0, A0, p, q, 0.1, TRAVEL_FOOTPRINT).fresh
    assert total == S0  # the first contact's area only
    # the partner's point alone leaves the footprint: the jump counts its distance
    step = fresh_area_step(st, 5, S0, A0, (0.0, 0.0, -R), (0.0, -2.5 * A0, R), 0.1, 1)
    anchor_q = st[ANCHOR + 3 : ANCHOR + 6]
    assert step.travel == pytest.approx(2.0 * A0 * 2.5 * A0, rel=1e-9, abs=0)
    assert anchor_q == [0.0, -2.5 * A0, R]


def test_recontact_within_2a_continues_without_travel_and_a_new_episode_resets_the_anchor():
    tr = FreshAreaTracker("footprint")
    tr.begin_step()
    assert tr.step(1, WALL, S0, A0, (0.0, 0.0, -R)).fresh == S0
    tr.end_step()
    for _ in range(3):  # separated
        tr.begin_step()
        tr.end_step()
    # re-contact 1.5 a away (within 2a of the last point): same episode, no travel, no area
    tr.begin_step()
    st = tr.step(1, WALL, S0, A0, (1.5 * A0, 0.0, -R))
    tr.end_step()
    assert not st.new_episode and st.fresh == 0.0
    state = tr.states[(1, WALL)]
    assert state[ANCHOR : ANCHOR + 3] == [0.0, 0.0, -R]  # the anchor stayed
    # re-contact 5 a from the last point: a new episode, whole area, the anchor is reset
    for _ in range(3):
        tr.begin_step()
        tr.end_step()
    far = (6.5 * A0, 0.0, -R)
    tr.begin_step()
    st = tr.step(1, WALL, S0, A0, far)
    tr.end_step()
    assert st.new_episode and st.fresh == S0 and st.travel == 0.0
    assert state[ANCHOR : ANCHOR + 3] == list(far) and state[A_ANCHOR] == A0
    # from the new anchor: 1.9 a counts nothing, then 2.1 a counts 2a × 2.1 a
    tr.begin_step()
    assert tr.step(1, WALL, S0, A0, (8.4 * A0, 0.0, -R)).travel == 0.0
    tr.end_step()
    tr.begin_step()
    st = tr.step(1, WALL, S0, A0, (8.6 * A0, 0.0, -R))
    tr.end_step()
    assert st.travel == pytest.approx(2.0 * A0 * 2.1 * A0, rel=1e-9, abs=0)


def test_one_impact_is_unchanged_by_the_rule():
    """A normal impact (the point stays) under both rules: the same steps, Σ grow = S_m, and
    the same charge to the last bit."""
    areas = [S0 * math.sin(math.pi * k / 20) for k in range(1, 20)]
    out = []
    for rule in (TRAVEL_PATH, TRAVEL_FOOTPRINT):
        st, q = fresh_area_state(), 0.0
        for s in areas:
            step = fresh_area_step(st, WALL, s, math.sqrt(s / math.pi), (0, 0, -R), None, 0.2, rule)
            q += fresh_area_charge(0.02, step, 0.2)
        out.append(q)
    assert out[0] == out[1] == pytest.approx(0.02 * max(areas) * 0.2, rel=1e-12, abs=0)


def test_path_rule_keeps_the_anchor_but_counts_the_path():
    """The anchor is kept under both rules (one state machine); the path rule's travel is
    (a_prev + a)|p − p_prev| whatever the anchor says."""
    st_p, st_f = fresh_area_state(), fresh_area_state()
    for k in range(50):
        p = on_circle(k * 0.5 * A0 / R)
        a = fresh_area_step(st_p, WALL, S0, A0, p, None, 0.0, TRAVEL_PATH)
        fresh_area_step(st_f, WALL, S0, A0, p, None, 0.0, TRAVEL_FOOTPRINT)
        if k:
            assert a.travel == pytest.approx(2.0 * A0 * 0.5 * A0, rel=1e-6, abs=0)
    assert st_p == st_f  # the same state, anchor included


def test_unknown_rules_raise_engine_errors_naming_them():
    with pytest.raises(EngineError, match="fresh_travel = 'foot'"):
        FreshAreaTracker("foot")
    with pytest.raises(EngineError, match="fresh_travel = 'Path'"):
        travel_rule("Path")
    with pytest.raises(EngineError, match="travel rule 2"):
        fresh_area_step(fresh_area_state(), 1, S0, A0, (0, 0, -R), None, 0.0, 2)
    assert FreshAreaTracker.from_state({"keys": [], "states": []}, "footprint").rule == 1
