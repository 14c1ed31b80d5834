"""The fresh-area law with ``contact_radius`` in both engines: fix tribocharge ``law
fresh_area contact_radius rho 0`` against the reference DEM's ``ChargeModel(law="fresh_area",
contact_radius={1: rho})`` (docs/model.md#contact-radius-of-the-fresh-area-law).

The 3-sphere clump of the parity tests (radii r, 0.8 r, 0.7 r) gets rho = its spheres'
volume-equivalent radius (1.23 r), so every sphere's a, S and contact point change (by
(rho/r_i)^(1/3), ^(2/3) and rho/r_i); the reference starts from LIGGGHTS' first dump as in
tests/refdem/test_vs_liggghts.py, with its tolerances (round-off until contact chaos: 1e-9 r
in position, 1e-7 relative in charge). Each scene also runs the reference without the
keyword, which must differ by far more than the tolerance (a fix ignoring it fails).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from liggghts_scenes import (
    Body,
    Setup,
    clump3,
    oblique_clump_pair,
    on_a_wall,
    plate,
    read_dumps,
    reference_scene,
    write_deck,
)

from tribodem.refdem import Simulation

pytestmark = pytest.mark.liggghts

R = 1e-4  # largest primary-sphere radius [m]
RHO = float(np.cbrt(np.sum(clump3(R)[0][:, 3] ** 3)))  # the clump's D_v/2 [m]
YOUNGS_REAL = (8.7e9, 2.1e11)  # real moduli of particle and wall [Pa]


def run_fresh(setup: Setup, workdir: Path, driver) -> tuple[dict, dict, dict]:
    """LIGGGHTS with ``law fresh_area contact_radius RHO 0``, then the reference from its
    first dump with and without ``contact_radius``; returns (dumps, {step: (x, q, n_wall,
    n_pair)} with the keyword, {step: q} without)."""
    from tribodem.engine import run_deck

    deck = write_deck(setup, workdir)
    text = deck.read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("fix tribo all tribocharge"))
    deck.write_text(text.replace(line, f"{line} law fresh_area contact_radius {RHO!r} 0"))
    run_deck(deck, workdir=workdir, driver=driver)
    dumps = read_dumps(workdir / "post")
    steps = sorted(dumps)
    out: list[dict] = []
    for rho in ({1: RHO}, None):
        scene = reference_scene(setup, dumps[steps[0]])
        assert scene.charge is not None
        scene.charge = dataclasses.replace(scene.charge, law="fresh_area", contact_radius=rho)
        sim = Simulation(scene, skin=0.3 * float(setup.spheres[:, 3].max()))
        ref = {}
        for s in steps[1:]:
            sim.step(s - steps[0] - sim.step_count)
            tr = sim.tracker
            assert tr is not None
            ref[s] = (sim.x.copy(), sim.charges(), tr.n_wall.copy(), tr.n_pair.copy())
        out.append(ref)
    return dumps, out[0], {s: v[1] for s, v in out[1].items()}


def test_two_clumps_exchange_charge_with_the_particle_radius(tmp_path, driver):
    """Body 1 charged (1e-13 C per sphere), an oblique collision that spins both up."""
    setup = oblique_clump_pair(R, stiffness="impact", youngs_real=YOUNGS_REAL, youngs=(1e7, 1e7))
    dumps, ref, plain = run_fresh(setup, tmp_path, driver)
    last = max(ref)
    assert dumps[last][:, 12].sum() >= 1  # they collided
    for step, (x, q, _, n_pair) in ref.items():
        lig = dumps[step]
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.allclose(q, lig[:, 10], rtol=1e-7, atol=1e-7 * 1e-13), step
        assert np.array_equal(n_pair, lig[:, 12]), step
    q, q0 = ref[last][1], plain[last]
    moved, moved0 = 3e-13 - q[:3].sum(), 3e-13 - q0[:3].sum()
    print(f"charge moved to body 2: {moved:.6e} C with rho = {RHO:.4e} m, {moved0:.6e} without")
    assert q.sum() == pytest.approx(3e-13, rel=1e-12, abs=0)
    assert moved > 0.0
    assert abs(moved / moved0 - 1.0) > 1e-3  # the keyword matters far beyond 1e-7


def test_clump_on_a_plate_charges_with_the_particle_radius(tmp_path, driver):
    """A tilted clump falls on a charging plate, bounces and rocks (travel and growth)."""
    q = (math.cos(0.3), 0.3 * math.sin(0.3), 0.9 * math.sin(0.3), 0.3 * math.sin(0.3))
    start = Body((0.0, 0.0, 2.5 * R), (0.05, 0.0, -0.3), q)
    setup = on_a_wall(
        clump3(R),
        start,
        plate(30 * R),
        20000,
        restitution=0.1,
        rolling_renewal=0.0,
        stiffness="impact",
        youngs_real=YOUNGS_REAL,
    )
    dumps, ref, plain = run_fresh(setup, tmp_path, driver)
    last = max(ref)
    assert np.all(dumps[last][:, 11] >= 1)  # every sphere touched the plate
    for step, (x, q_ref, n_wall, _) in ref.items():
        lig = dumps[step]
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.array_equal(n_wall, lig[:, 11]), step
        assert np.allclose(q_ref, lig[:, 10], rtol=1e-7, atol=1e-7 * scale), step
    q1, q0 = ref[last][1].sum(), plain[last].sum()
    print(f"clump charge {q1:.6e} C with rho = {RHO:.4e} m, {q0:.6e} C without")
    assert abs(q1 / q0 - 1.0) > 1e-3
