"""``area_share = "exposed"`` in both engines: fix tribocharge's ``a_sp_radius`` table against
the reference DEM's per-sphere A_sp (docs/model.md#area-share-of-a-primary-sphere).

The 3-sphere clump of the parity tests (radii r, 0.8 r, 0.7 r, overlapping) gets
A_sp,i = A_p e_i / Σ e_j from :func:`tribodem.physics.area_share.area_shares`; the deck
passes them as ``a_sp_radius 1 3 r_1 A_1 r_2 A_2 r_3 A_3`` and its plain ``a_sp`` vector a
different value (3× the mean share), so a fix that ignores the table fails the test. The
reference starts from LIGGGHTS' first dump as in tests/refdem/test_vs_liggghts.py, with the
same tolerances (round-off until contact chaos: 1e-9 r in position, 1e-7 relative in charge).

Skipped while the built fix does not know the keyword (its "unknown keyword 'a_sp_radius'"
error): the keyword comes with the plugin change of issue 14's area share.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from tribodem.errors import EngineError
from tribodem.physics.area_share import area_shares, exposed_areas, merge_by_radius

pytestmark = pytest.mark.liggghts

R = 1e-4  # largest primary-sphere radius [m]


def _load_scenes() -> ModuleType:
    """tests/refdem/liggghts_scenes.py, the parity tests' scenes (one copy of them)."""
    name = "liggghts_scenes"
    if name in sys.modules:
        return sys.modules[name]
    path = Path(__file__).resolve().parents[1] / "refdem" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


scenes = _load_scenes()


def clump_shares() -> np.ndarray:
    """(3,) A_sp,i of the clump with A_p its union's surface (Σ of the exposed areas) [m²]."""
    spheres = scenes.clump3(R)[0]
    a_p = float(exposed_areas(spheres[:, :3], spheres[:, 3]).sum())
    shares = area_shares(spheres[:, :3], spheres[:, 3], a_p)
    return merge_by_radius(spheres[:, 3], shares)


def run_exposed(setup, workdir: Path, driver):
    """LIGGGHTS with the ``a_sp_radius`` table of :func:`clump_shares`, then the reference
    with the same per-sphere A_sp from LIGGGHTS' first dump; skip if the fix lacks the
    keyword. Returns (dumps, {step: (x, q, n_wall, n_pair)})."""
    from tribodem.engine import run_deck
    from tribodem.refdem import Simulation

    shares = clump_shares()
    radii = setup.spheres[:, 3]
    deck = scenes.write_deck(setup, workdir)
    table = " ".join(f"{r!r} {a!r}" for r, a in zip(radii.tolist(), shares.tolist(), strict=True))
    text = deck.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("fix tribo all tribocharge"))
    deck.write_text(text.replace(line, f"{line} a_sp_radius 1 {len(radii)} {table}"))
    try:
        run_deck(deck, workdir=workdir, driver=driver)
    except EngineError as exc:
        if "unknown keyword 'a_sp_radius'" in str(exc):
            pytest.skip(f"the built fix tribocharge has no a_sp_radius keyword yet: {exc}")
        raise
    dumps = scenes.read_dumps(workdir / "post")
    steps = sorted(dumps)
    scene = scenes.reference_scene(setup, dumps[steps[0]])
    scene.templates[0] = dataclasses.replace(scene.templates[0], a_sp=shares)
    sim = Simulation(scene, skin=0.3 * float(radii.max()))
    ref = {}
    for s in steps[1:]:
        sim.step(s - steps[0] - sim.step_count)
        tr = sim.tracker
        assert tr is not None
        ref[s] = (sim.x.copy(), sim.charges(), tr.n_wall.copy(), tr.n_pair.copy())
    return dumps, ref


def test_the_clump_shares_differ_from_the_plain_vector():
    shares = clump_shares()
    spheres = scenes.clump3(R)[0]
    assert len(set(spheres[:, 3])) == 3  # three radii: no merge, one table entry each
    assert np.ptp(shares) > 0.1 * shares.mean()  # the shares differ from A_p/N


def test_two_clumps_exchange_charge_with_their_exposed_shares(tmp_path, driver):
    """Body 1 charged (1e-13 C per sphere): the pair transfer uses q_i/A_i − q_j/A_j from
    the first contact, so the per-sphere A_sp decides every transfer."""
    setup = scenes.oblique_clump_pair(R, a_sp=3.0 * float(clump_shares().mean()))
    dumps, ref = run_exposed(setup, tmp_path, driver)
    last = max(ref)
    assert dumps[last][:, 12].sum() >= 1  # they collided
    for step, (x, q, _, n_pair) in ref.items():
        lig = dumps[step]
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.allclose(q, lig[:, 10], rtol=1e-7, atol=1e-7 * 1e-13), step
        assert np.array_equal(n_pair, lig[:, 12]), step
    assert ref[last][1].sum() == pytest.approx(3e-13, rel=1e-12, abs=0)
    assert np.count_nonzero(ref[last][1][3:]) >= 1  # charge moved to the second body


def test_clump_on_a_plate_charges_with_its_exposed_shares(tmp_path, driver):
    """A tilted clump falls on a charging plate and rocks: from the second wall transfer of
    a sphere on, ΔV carries its own q_i/A_sp,i."""
    q = (math.cos(0.3), 0.3 * math.sin(0.3), 0.9 * math.sin(0.3), 0.3 * math.sin(0.3))
    start = scenes.Body((0.0, 0.0, 2.5 * R), (0.05, 0.0, -0.3), q)
    setup = scenes.on_a_wall(
        scenes.clump3(R),
        start,
        scenes.plate(30 * R),
        40000,
        restitution=0.1,
        rolling_renewal=0.0,
        a_sp=3.0 * float(clump_shares().mean()),
    )
    dumps, ref = run_exposed(setup, tmp_path, driver)
    last = max(ref)
    assert np.all(dumps[last][:, 11] >= 1)  # every sphere touched the plate
    assert dumps[last][:, 11].sum() >= 4  # and some more than once
    for step, (x, q_ref, n_wall, _) in ref.items():
        lig = dumps[step]
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.array_equal(n_wall, lig[:, 11]), step
        assert np.allclose(q_ref, lig[:, 10], rtol=1e-9, atol=1e-9 * scale), step
