"""The fresh-area law under both travel rules, reference DEM against LIGGGHTS + fix
tribocharge (docs/model.md#travel-at-the-footprints-resolution): a tilted 3-sphere clump
falls on a charging plate, bounces and rocks, so its wall contacts grow, travel and
re-touch; trajectory, new episodes and charges agree in both engines, and the footprint
rule charges less than the path rule (the rocking it does not count)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from liggghts_scenes import Body, clump3, on_a_wall, plate, run_both

pytestmark = pytest.mark.liggghts

R = 1e-4  # largest primary-sphere radius [m]
E_REAL = (8.7e9, 2.1e11)  # real moduli of particle and wall [Pa]


def _rocking_clump(rule: str):
    q = (math.cos(0.3), 0.3 * math.sin(0.3), 0.9 * math.sin(0.3), 0.3 * math.sin(0.3))
    start = Body((0.0, 0.0, 2.5 * R), (0.05, 0.0, -0.3), q)
    return on_a_wall(
        clump3(R),
        start,
        plate(30 * R),
        40000,
        restitution=0.1,
        rolling_renewal=0.0,
        stiffness="impact",
        youngs_real=E_REAL,
        law="fresh_area",
        fresh_travel=rule,
    )


@pytest.fixture(scope="module")
def both_rules(tmp_path_factory, driver):
    out = {}
    for rule in ("path", "footprint"):
        out[rule] = run_both(_rocking_clump(rule), tmp_path_factory.mktemp(rule), driver)
    return out


@pytest.mark.parametrize("rule", ["path", "footprint"])
def test_reference_and_fix_agree_under_the_rule(both_rules, rule):
    both = both_rules[rule]
    dumps, ref = both.dumps, both.ref
    last = max(ref)
    assert dumps[last][:, 11].sum() >= 3  # new wall episodes of the three spheres
    for step, r in ref.items():
        lig = dumps[step]
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        print(
            f"{rule} step {step}: |dx|/r = {np.abs(r.x - lig[:, 3:6]).max() / R:.2e}, "
            f"|dq|/q = {np.abs(r.q - lig[:, 10]).max() / scale:.2e}, "
            f"q = {lig[:, 10].sum():.6e} C"
        )
        assert np.abs(r.x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.array_equal(r.n_wall, lig[:, 11]), step
        assert np.allclose(r.q, lig[:, 10], rtol=1e-6, atol=1e-6 * scale), step


def test_footprint_counts_less_travel_than_the_path(both_rules):
    last = max(both_rules["path"].ref)
    q_path = both_rules["path"].dumps[last][:, 10].sum()
    q_foot = both_rules["footprint"].dumps[last][:, 10].sum()
    print(f"charge after the rocking: path {q_path:.9e} C, footprint {q_foot:.9e} C")
    assert 0.0 < q_foot < q_path
