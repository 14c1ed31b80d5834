"""``[charge] area_share`` reaches the reference DEM: one A_sp per primary sphere under
"exposed", the values the deck's ``a_sp_radius`` tables give LIGGGHTS for the same radii
(docs/model.md#area-share-of-a-primary-sphere)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from tribodem.case import loads_case, resolve_case
from tribodem.deck.render import a_sp_radius_tables
from tribodem.errors import EngineError
from tribodem.refdem import Simulation
from tribodem.refdem.case_scene import scene_from_case
from tribodem.refdem.integrator import per_sphere
from tribodem.refdem.scene import body_template


@pytest.fixture
def resolved(tmp_path):
    """Two kinds of an ellipsoid (120, 100, 80 µm): 4 primary spheres and 1."""
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale((1.2e-4, 1.0e-4, 0.8e-4))
    mesh.export(tmp_path / "e.stl")

    def _make(rule: str):
        kinds = "".join(
            f'[[particles]]\nname = "{n}"\nshape = "e.stl"\ncount = {c}\nspheres = {s}\n'
            'sphere_fit = "cover"\nsphere_seeds = 300\n'
            for n, c, s in (("a", 3, 4), ("b", 2, 1))
        )
        text = f'[case]\nname = "t"\nseed = 3\n{kinds}[charge]\narea_share = "{rule}"\n'
        return resolve_case(loads_case(text, source="t.toml", base_dir=tmp_path))

    return _make


def test_exposed_gives_one_area_per_sphere_as_the_deck_tables(resolved):
    res = resolved("exposed")
    scene = scene_from_case(res)
    for tpl, k in zip(scene.templates, res.kinds, strict=True):
        assert np.shape(tpl.a_sp) == (k.geometry.nspheres,)
        assert tpl.a_sp == pytest.approx(k.geometry.a_sp_spheres("exposed"), rel=1e-15, abs=0)
        assert float(np.sum(tpl.a_sp)) == pytest.approx(
            k.geometry.descriptors.area, rel=1e-12, abs=0
        )
    # LIGGGHTS' lookup: each sphere's A is the table entry of its radius (rel. 1e-9)
    tables = {t["atom_type"]: t["table"] for t in a_sp_radius_tables(res)}
    expected = []
    for t in scene.body_template:
        tpl = scene.templates[t]
        radii, areas = np.array(tables[tpl.atom_type][::2]), tables[tpl.atom_type][1::2]
        for r in tpl.radii:
            (hit,) = np.flatnonzero(np.abs(radii - r) <= 1e-9 * r)
            expected.append(areas[hit])
    sim = Simulation(scene, charging=False)
    assert sim.tracker is not None
    assert sim.tracker.a_sp.tolist() == expected  # the same doubles as the deck
    assert per_sphere(scene, "a_sp").tolist() == expected


def test_equal_keeps_one_float_per_template(resolved):
    res = resolved("equal")
    scene = scene_from_case(res)
    for tpl, k in zip(scene.templates, res.kinds, strict=True):
        assert isinstance(tpl.a_sp, float) and tpl.a_sp == k.geometry.a_sp
    sim = Simulation(scene, charging=False)
    assert sim.tracker is not None
    n = [res.kinds[t].geometry.nspheres for t in scene.body_template]
    a = [res.kinds[t].geometry.a_sp for t in scene.body_template]
    assert sim.tracker.a_sp.tolist() == np.repeat(a, n).tolist()


def test_a_template_refuses_a_wrong_number_of_areas():
    centres, radii = np.zeros((2, 3)), np.array([1e-4, 1e-4])
    with pytest.raises(EngineError, match="3 a_sp values for 2 spheres"):
        body_template(centres, radii, 1e-9, np.zeros(3), np.eye(3) * 1e-18, 1, a_sp=[1, 2, 3])
