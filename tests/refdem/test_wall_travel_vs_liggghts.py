"""``wall_travel either`` in both engines: fix tribocharge ``law fresh_area wall_travel
either`` (with ``mesh_rotation`` for a turning mesh) against the reference DEM's
``ChargeModel(law="fresh_area", wall_travel="either")`` (docs/model.md#travel-over-the-wall).

- The rocking 3-sphere clump on a plate of tests/refdem/test_fresh_travel_vs_liggghts.py
  (it bounces, slides and rocks): trajectory, new episodes and charges agree within that
  test's tolerances (1e-9 r, 1e-6 relative), and ``either`` charges more than ``sphere``
  (its sliding counts) by far more than the tolerance.
- The dumbbell carried with a 12-gon drum (tests/refdem/test_drum_motion_vs_liggghts.py),
  the mesh turning (``fix move/mesh`` + ``mesh_rotation``) or standing with a surface
  velocity (``surface_ang_vel`` + ``mesh_spin``): both engines frame the wall point alike.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from liggghts_scenes import Body, Both, carried_dumbbell, clump3, on_a_wall, plate, run_both

pytestmark = pytest.mark.liggghts

R = 1e-4  # largest primary-sphere radius [m]
E_REAL = (8.7e9, 2.1e11)  # real moduli of particle and wall [Pa]


def _compare(both: Both, dx: float) -> None:
    for step, r in both.ref.items():
        lig = both.dumps[step]
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        print(
            f"step {step}: |dx|/r = {np.abs(r.x - lig[:, 3:6]).max() / R:.2e}, "
            f"|dq|/q = {np.abs(r.q - lig[:, 10]).max() / scale:.2e}, "
            f"q = {lig[:, 10].sum():.6e} C, wall {lig[:, 11]}"
        )
        assert np.abs(r.x - lig[:, 3:6]).max() < dx * R, step
        assert np.array_equal(r.n_wall, lig[:, 11]), step
        assert np.allclose(r.q, lig[:, 10], rtol=1e-6, atol=1e-6 * scale), step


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
        wall_travel=rule,
    )


def test_rocking_clump_agrees_under_either(tmp_path, driver):
    for name in ("either", "sphere"):
        (tmp_path / name).mkdir()
    either = run_both(_rocking_clump("either"), tmp_path / "either", driver)
    sphere = run_both(_rocking_clump("sphere"), tmp_path / "sphere", driver)
    _compare(either, 1e-9)
    last = max(either.ref)
    assert either.dumps[last][:, 11].sum() >= 3  # new wall episodes of the three spheres
    q_e, q_s = either.dumps[last][:, 10].sum(), sphere.dumps[last][:, 10].sum()
    print(f"clump charge: either {q_e:.9e} C, sphere {q_s:.9e} C")
    assert q_e > q_s * (1.0 + 1e-3)  # its sliding counts, far beyond the tolerance


@pytest.mark.parametrize("motion", ["rotate", "surface"])
def test_carried_dumbbell_agrees_under_either(tmp_path, driver, motion):
    setup = dataclasses.replace(
        carried_dumbbell(motion, 0.0), law="fresh_area", wall_travel="either"
    )
    both = run_both(setup, tmp_path, driver)
    _compare(both, 1e-7)
    assert np.all(both.dumps[max(both.dumps)][:, 10] > 0.0)  # it charged
