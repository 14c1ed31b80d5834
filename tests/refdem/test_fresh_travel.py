"""``fresh_travel`` in the reference DEM: the case key reaches ChargeModel and its tracker,
unknown values and the collision law are refused
(docs/model.md#travel-at-the-footprints-resolution)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tribodem.errors import EngineError
from tribodem.physics.fresh_area import TRAVEL_FOOTPRINT, TRAVEL_PATH
from tribodem.refdem.charging import ChargeTracker
from tribodem.refdem.scene import ChargeModel

ROOT = Path(__file__).resolve().parents[2]


def _tracker(**kw) -> ChargeTracker:
    model = ChargeModel(k_s=0.02, stiffness_correction="impact", **kw)
    return ChargeTracker(model, np.full(2, 1e-8), np.full(2, 4.5), np.array([4.7]))


@pytest.mark.parametrize("rule", ["path", "footprint"])
def test_scene_from_case_feeds_the_rule_to_the_tracker(rule):
    from tribodem.case import load_case, resolve_case
    from tribodem.refdem import Simulation
    from tribodem.refdem.case_scene import scene_from_case

    sets = ["particles.shape=sphere", "particles.spheres=1", "particles.count=4"]
    sets += ["charge.law=fresh_area", f"charge.fresh_travel={rule}"]
    res = resolve_case(load_case(ROOT / "cases" / "quick.toml", sets), check=False)
    scene = scene_from_case(res)
    assert scene.charge is not None and scene.charge.fresh_travel == rule
    sim = Simulation(scene, charging=False)
    assert sim.tracker is not None
    assert sim.tracker.fresh_rule == (TRAVEL_FOOTPRINT if rule == "footprint" else TRAVEL_PATH)


def test_unknown_rule_and_the_collision_law_are_refused():
    with pytest.raises(EngineError, match="fresh_travel = 'foot'"):
        _tracker(law="fresh_area", fresh_travel="foot")
    with pytest.raises(EngineError, match="fresh_travel = 'footprint' with law 'collision'"):
        _tracker(fresh_travel="footprint")
    assert _tracker().fresh_rule == TRAVEL_PATH


def test_a_rocking_wall_contact_charges_only_under_the_path_rule():
    """Sphere 0 rocks ±0.8 a on mesh 0 for 200 steps: the footprint rule moves only the first
    contact's growth, the path rule also its travel."""
    r, s0 = 1e-4, 1e-12
    a0 = np.sqrt(s0 / np.pi)
    charge = {}
    for rule in ("path", "footprint"):
        tr = _tracker(law="fresh_area", fresh_travel=rule)
        for k in range(200):
            tr.begin_step()
            p = np.array([[0.8 * a0 * np.sin(0.7 * k), 0.0, -r]])
            tr.fresh_walls(0, np.array([0]), np.array([s0]), np.array([a0]), p)
            tr.end_step()
        charge[rule] = tr.q[0]
        travel = tr.wall_budget.area["travel"]
        assert (travel == 0.0) == (rule == "footprint")
    grow_only = 0.02 * s0 * (4.7 - 4.5)
    assert charge["footprint"] == pytest.approx(grow_only, rel=1e-12)
    assert charge["path"] > 1.5 * grow_only
