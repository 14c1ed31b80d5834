"""The fresh-area budget of the reference charge tracker (counters only,
docs/model.md#fresh-area-law): on a hand-built sequence of one wall contact and one pair
contact the parts (growth of a new episode, growth within a continuing episode, travel)
match the hand computation, sum to the fresh area an independent
:class:`~tribodem.physics.fresh_area.FreshAreaTracker` gives, and the charge parts sum to
the charge that moved."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tribodem.constants import EPSILON_0
from tribodem.physics.fresh_area import FreshAreaTracker
from tribodem.refdem import ChargeModel
from tribodem.refdem.charging import ChargeTracker

R = 1.0e-4  # sphere radius [m]
A_SP = 1.0e-6  # charged area per sphere [m²] (gains 0.06-0.14: no overshoot)
PHI_P, PHI_W = 4.52, 4.70  # work functions [V]
K_S, Z_W, Z_P, XI = 0.02, 130e-9, 260e-9, 2.0
N = 3  # spheres 0, 1 (the pair) and 2 (the wall contact)
PAIR_KEY = 0 * N + 1
Q0 = (2.0e-15, 0.0, 0.0)  # initial charges [C] (sphere 0 charged, so the pair moves charge)


def _p(x: float, y: float = 0.0, z: float = -R) -> list[float]:
    return [x, y, z]


# step -> (S [m²], a [m], p [m]) of sphere 2 against mesh 0; missing steps: no touch
WALL = {
    1: (1.0e-10, 5e-6, _p(0.0)),  # first contact: new episode, first growth run
    2: (2.0e-10, 6e-6, _p(0.0)),  # the first growth run goes on
    3: (1.5e-10, 6e-6, _p(1e-6)),  # unloads, travels 1 µm: (6 + 6) µm × 1 µm
    4: (2.5e-10, 7e-6, _p(1e-6)),  # grows again: continuing growth 0.5e-10
    # 5: separation
    6: (2.6e-10, 7e-6, _p(4e-6)),  # re-touch 3 µm away (< 2a = 14 µm): continued re-contact
    # 7, 8: separated
    9: (1.0e-10, 7e-6, _p(54e-6)),  # re-touch 50 µm away (> 14 µm): far re-contact
}
# step -> (S, a, p_0, p_1) of the pair (0, 1)
PAIR = {
    1: (1.0e-10, 5e-6, _p(R, 0.0, 0.0), _p(-R, 0.0, 0.0)),  # first contact
    2: (0.8e-10, 5e-6, _p(R, 2e-6, 0.0), _p(-R, 1e-6, 0.0)),  # travel max(2, 1) µm × 10 µm
    # 3: separation
    4: (1.2e-10, 5e-6, _p(R, 32e-6, 0.0), _p(-R, 1e-6, 0.0)),  # 30 µm > 2a: far re-contact
}
STEPS = 9


def _tracker(gain_cap: float = 0.0) -> ChargeTracker:
    model = ChargeModel(
        k_s=K_S,
        gap_wall=Z_W,
        gap_particle=Z_P,
        image_factor=XI,
        gain_cap=gain_cap,
        stiffness_correction="impact",
        law="fresh_area",
    )
    one = np.ones(N)
    tr = ChargeTracker(model, A_SP * one, PHI_P * one, np.array([PHI_W]), np.array(Q0), 1e-7)
    tr.remap_pairs(np.array([PAIR_KEY]))
    return tr


def _run(tr: ChargeTracker) -> list[np.ndarray]:
    """Replay WALL and PAIR; returns the charges at the start of each step (index 1..9)."""
    q_start = [tr.q.copy()]
    empty, none3 = np.zeros(0), np.zeros((0, 3))
    for k in range(1, STEPS + 1):
        q_start.append(tr.q.copy())
        tr.begin_step()
        if k in PAIR:
            s, a, pi, pj = PAIR[k]
            one = np.array([0])
            tr.fresh_pairs(
                np.array([PAIR_KEY]),
                one,
                np.array([1]),
                np.array([s]),
                np.array([a]),
                np.array([pi]),
                np.array([pj]),
            )
        else:
            e = np.zeros(0, dtype=np.int64)
            tr.fresh_pairs(e, e, e, empty, empty, none3, none3)
        if k in WALL:
            s, a, p = WALL[k]
            tr.fresh_walls(0, np.array([2]), np.array([s]), np.array([a]), np.array([p]))
        else:
            tr.fresh_walls(0, np.zeros(0, dtype=np.int64), empty, empty, none3)
        tr.end_step()
    return q_start


def _dv_wall(q: float) -> float:
    """ΔV of sphere 2 against the wall (docs/model.md#induced-potential-at-a-wall) [V]."""
    return (PHI_W - PHI_P) - XI * Z_W * q / (EPSILON_0 * A_SP)


def _dv_pair(q0: float, q1: float) -> float:
    """ΔV of sphere 0 against sphere 1 (docs/model.md#induced-potential-between-spheres)."""
    return -(Z_P / EPSILON_0) * (q0 / A_SP - q1 / A_SP)


def test_the_wall_budget_splits_the_fresh_area_as_by_hand():
    tr = _tracker()
    _run(tr)
    b = tr.fresh_area_budget()["wall"]
    assert isinstance(b, dict)
    area = b["area"]
    rel = pytest.approx
    assert area["grow_new"] == rel(1e-10 + 1e-10 + 1e-10, rel=1e-12)  # steps 1, 2, 9
    assert b["grow_new_far"] == rel(1e-10, rel=1e-12)  # step 9
    assert area["grow_continuing"] == rel(0.5e-10 + 0.1e-10, rel=1e-12)  # steps 4, 6
    assert b["grow_at_recontact"] == rel(0.1e-10, rel=1e-12)  # step 6
    assert area["travel"] == rel(12e-6 * 1e-6 + 14e-6 * 3e-6, rel=1e-12)  # steps 3, 6
    assert b["travel_at_recontact"] == rel(14e-6 * 3e-6, rel=1e-12)
    assert (b["touching_steps"], b["new_episodes"], b["first_contacts"]) == (6, 2, 1)
    assert (b["far_recontacts"], b["continued_recontacts"]) == (1, 1)
    assert b["continued_gap"] == [1, 0, 0, 0, 0]  # separated in step 5 only: gap 1
    assert b["far_gap"] == [0, 1, 0, 0, 0]  # steps 7 and 8: gap 2
    assert b["far_distance"] == [0, 1, 0, 0]  # 50 µm / 14 µm = 3.6 in [2, 5)
    assert b["steps"] == STEPS


def test_the_pair_budget_splits_the_fresh_area_as_by_hand():
    tr = _tracker()
    _run(tr)
    b = tr.fresh_area_budget()["pair"]
    assert isinstance(b, dict)
    area = b["area"]
    assert area["grow_new"] == pytest.approx(1e-10 + 1.2e-10, rel=1e-12)
    assert b["grow_new_far"] == pytest.approx(1.2e-10, rel=1e-12)
    assert area["grow_continuing"] == 0.0
    assert area["travel"] == pytest.approx(10e-6 * 2e-6, rel=1e-12)
    assert (b["touching_steps"], b["first_contacts"], b["far_recontacts"]) == (3, 1, 1)
    assert b["continued_recontacts"] == 0 and b["far_gap"] == [1, 0, 0, 0, 0]
    assert b["far_distance"] == [0, 1, 0, 0]  # 30 µm / 2a = 10 µm: 3, in [2, 5)


def test_the_parts_sum_to_the_fresh_area_of_an_independent_tracker():
    tr = _tracker()
    _run(tr)
    ref = FreshAreaTracker()
    wall = pair = 0.0
    for k in range(1, STEPS + 1):
        ref.begin_step()
        if k in WALL:
            s, a, p = WALL[k]
            wall += ref.step(2, N, s, a, p).fresh
        if k in PAIR:
            s, a, pi, pj = PAIR[k]
            pair += ref.step(0, 1, s, a, pi, pj).fresh
        ref.end_step()
    budget = tr.fresh_area_budget()
    for kind, total in (("wall", wall), ("pair", pair)):
        b = budget[kind]
        assert isinstance(b, dict)
        parts = b["area"]
        assert sum(parts[p] for p in ("grow_new", "grow_continuing", "travel")) == pytest.approx(
            total, rel=1e-12
        )
        assert parts["total"] == pytest.approx(total, rel=1e-12)


def test_the_charge_parts_match_the_hand_computation():
    tr = _tracker()
    q = _run(tr)
    b = tr.fresh_area_budget()
    wall, pair = b["wall"], b["pair"]
    assert isinstance(wall, dict) and isinstance(pair, dict)
    dvw = {k: _dv_wall(q[k][2]) for k in WALL}
    # growth runs: (1, 2) frozen at step 1, 4 at 4, 6 at 6, 9 at 9; travel with each step's ΔV
    new = K_S * (2e-10 * dvw[1] + 1e-10 * dvw[9])
    cont = K_S * (0.5e-10 * dvw[4] + 0.1e-10 * dvw[6])
    travel = K_S * (12e-12 * dvw[3] + 42e-12 * dvw[6])
    c = wall["charge"]
    assert c["grow_new"] == pytest.approx(new, rel=1e-12)
    assert wall["charge_new_far"] == pytest.approx(K_S * 1e-10 * dvw[9], rel=1e-12)
    assert c["grow_continuing"] == pytest.approx(cont, rel=1e-12)
    assert c["travel"] == pytest.approx(travel, rel=1e-12)
    assert c["total"] == pytest.approx(-float(tr.wall_charge.sum()), rel=1e-12)
    assert c["total"] == pytest.approx(float(tr.q[2]), rel=1e-12)
    dvp = {k: _dv_pair(q[k][0], q[k][1]) for k in PAIR}
    p = pair["charge"]
    new_pair = K_S * (1e-10 * abs(dvp[1]) + 1.2e-10 * abs(dvp[4]))
    assert p["grow_new"] == pytest.approx(new_pair, rel=1e-12)
    assert p["travel"] == pytest.approx(K_S * 2e-11 * abs(dvp[2]), rel=1e-12)
    # the pair moved sphere 0's charge by exactly what the budget counts (one sign here)
    assert p["total"] == pytest.approx(Q0[0] - float(tr.q[0]), rel=1e-12)


@pytest.mark.parametrize("cap", [0.0, 1e-4])
def test_the_charge_parts_sum_to_the_charge_moved_under_a_gain_cap(cap):
    tr = _tracker(gain_cap=cap)
    _run(tr)
    b = tr.fresh_area_budget()
    wall, pair = b["wall"], b["pair"]
    assert isinstance(wall, dict) and isinstance(pair, dict)
    assert wall["charge"]["total"] == pytest.approx(float(tr.q[2]), rel=1e-12)
    assert pair["charge"]["total"] == pytest.approx(Q0[0] - float(tr.q[0]), rel=1e-12)
    json.dumps(b)  # plain JSON values


def test_coarse_travel_ignores_rocking_and_follows_rolling():
    """Rolling h a step with a = h: the anchor moves every 2h, so the coarse travel counts
    2a · 2h per 2 steps (= 2a L), as the path's (a_prev + a) ΔL; rocking back and forth by
    h (within 2a) adds path travel but no coarse travel (h = 2⁻²⁰ m, exact in binary)."""
    h = 2.0**-20
    for rock in (False, True):
        tr = _tracker()
        for k in range(11):
            x = (k % 2) * h if rock else k * h
            tr.begin_step()
            tr.fresh_walls(0, np.array([2]), np.array([1e-12]), np.array([h]), np.array([_p(x)]))
            tr.end_step()
        b = tr.wall_budget
        assert b.area["travel"] == pytest.approx(10 * 2 * h * h, rel=1e-12)
        assert b.travel_coarse == (0.0 if rock else pytest.approx(5 * 2 * h * 2 * h, rel=1e-12))


def test_a_reference_run_records_the_budget_in_run_json(tmp_path):
    """``tribodem run ... --engine reference --set charge.law=fresh_area`` (small): run.json
    holds ``fresh_area_budget``, whose wall charge is the charge the particles gained."""
    from pathlib import Path

    from tribodem.cli import main

    root = Path(__file__).resolve().parents[2]
    run = tmp_path / "run"
    sets = [
        "charge.law=fresh_area",
        "particles.shape=sphere",
        "particles.spheres=1",
        "particles.count=12",
        "run.duration=0.01",
        "run.settle_max_time=0.03",
        "run.dump_interval=0.005",
    ]
    argv = ["run", str(root / "cases" / "quick.toml"), "--engine", "reference", "-o", str(run)]
    for s in sets:
        argv += ["--set", s]
    assert main([*argv, "--quiet"]) == 0
    manifest = json.loads((run / "run.json").read_text())
    budget = manifest["fresh_area_budget"]
    wall = budget["wall"]
    assert budget["law"] == "fresh_area" and wall["steps"] == manifest["rotate_steps"]
    assert wall["touching_steps"] > 0 and wall["new_episodes"] > 0
    parts = sum(wall["area"][p] for p in budget["parts"])
    assert wall["area"]["total"] == pytest.approx(parts, rel=1e-12)
    dump = sorted((run / "post").glob("dump.*.txt"), key=lambda p: int(p.name.split(".")[1]))[-1]
    q = np.loadtxt(dump, skiprows=9, usecols=10)
    assert wall["charge"]["total"] == pytest.approx(float(q.sum()), rel=1e-8)
