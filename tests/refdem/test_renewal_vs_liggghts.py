"""Rolling renewal (``fix tribocharge ... rolling_renewal F``) against the reference DEM.

Same scenes and tolerances as test_vs_liggghts.py: the reference starts from LIGGGHTS'
first dump and both codes integrate the same equations, so trajectories agree to
round-off; the per-sphere collision counts (renewals included) must be identical at
every dump and the charges agree to 1e-9 relative. The renewal counts of the global
vector ([6+M+1] wall, [6+M+2] pair) are read from the thermo output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from liggghts_scenes import Body, Setup, read_dumps, reference_scene, write_deck

from tribodem.refdem import Simulation

pytestmark = pytest.mark.liggghts

R = 1e-4  # primary-sphere radius [m]


@pytest.fixture(scope="module")
def driver():
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        return find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo not built: {exc}")


def _both(setup: Setup, tmp_path, driver):
    """LIGGGHTS dumps, its thermo renewal counts per dump step, and the reference's
    (x, q, n_wall, n_pair, global vector) at the same steps."""
    from tribodem.analysis.thermo import read_thermo
    from tribodem.engine import run_deck

    deck = write_deck(setup, tmp_path)
    run_deck(deck, workdir=tmp_path, driver=driver)
    dumps = read_dumps(tmp_path / "post")
    log = read_thermo(tmp_path / "log.liggghts")
    nmesh = 0 if setup.wall_triangles is None else 1
    thermo = {}
    for k in (7 + nmesh, 8 + nmesh):
        st, val = log.series(f"f_tribo[{k}]")
        for s, v in zip(st, val, strict=True):
            thermo.setdefault(int(s), []).append(float(v))
    steps = sorted(dumps)
    sim = Simulation(reference_scene(setup, dumps[steps[0]]), skin=0.3 * R)
    ref = {}
    for s in steps[1:]:
        sim.step(s - steps[0] - sim.step_count)
        tr = sim.tracker
        ref[s] = (sim.x.copy(), sim.charges(), tr.n_wall.copy(), tr.n_pair.copy())
        ref[s] += (tr.global_vector(),)
    return dumps, thermo, ref, sim


def _compare(dumps, thermo, ref, nmesh: int) -> None:
    for step, (x, q, nwall, npair, gv) in ref.items():
        lig = dumps[step]
        scale = max(np.abs(lig[:, 10]).max(), 1e-300)
        print(
            f"step {step}: |dx|/r = {np.abs(x - lig[:, 3:6]).max() / R:.2e}, "
            f"|dq|/q = {np.abs(q - lig[:, 10]).max() / scale:.2e}, wall "
            f"{nwall.sum():.0f} / {lig[:, 11].sum():.0f}, pair {npair.sum():.0f} / "
            f"{lig[:, 12].sum():.0f}, renewals {gv[6 + nmesh :]} / {thermo.get(step)}"
        )
        assert np.abs(x - lig[:, 3:6]).max() < 1e-9 * R, step
        assert np.array_equal(nwall, lig[:, 11]), step
        assert np.array_equal(npair, lig[:, 12]), step
        assert np.allclose(q, lig[:, 10], rtol=1e-9, atol=1e-9 * scale), step
        assert gv[6 + nmesh :] == thermo[step], step


def test_dumbbell_rolling_on_a_charging_plate(tmp_path, driver):
    """A two-sphere clump (axle along x) dropped on a plate with a sideways velocity
    skids, spins up by friction and rolls: both spheres renew their wall contacts
    every F 2a of rolled surface, with the body's ω (LIGGGHTS copies it to the atoms)."""
    half = 60 * R
    tris = np.array(
        [
            [[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0]],
            [[-half, -half, 0.0], [half, half, 0.0], [-half, half, 0.0]],
        ]
    )
    spheres = np.array([[-0.9 * R, 0.0, 0.0, R], [0.9 * R, 0.0, 0.0, R]])
    m1 = 1500.0 * 4.0 / 3.0 * math.pi * R**3
    i_axis = 2 * 0.4 * m1 * R * R
    i_perp = i_axis + 2 * m1 * (0.9 * R) ** 2
    setup = Setup(
        spheres=spheres,
        mass=2 * m1,
        moments=(i_axis, i_perp, 1.02 * i_perp),
        bodies=(Body((0.0, -20 * R, 1.05 * R), (0.0, 0.06, -0.05), (1.0, 0.0, 0.0, 0.0)),),
        youngs=(1e7, 1e8),
        restitution=0.3,
        friction=0.5,
        timestep=1e-7,
        steps=40000,
        dump_every=5000,
        gravity=True,
        wall_triangles=tris,
        k_s=0.002,
        rolling_renewal=0.5,
    )
    dumps, thermo, ref, sim = _both(setup, tmp_path, driver)
    tr = sim.tracker
    assert tr.total_wall_renewals >= 10  # it rolled through many contact diameters
    assert np.all(tr.wall_renewals >= 5)  # on both spheres
    assert abs(sim.omega[0, 0]) * R == pytest.approx(abs(sim.vcm[0, 1]), rel=0.02)  # rolls
    _compare(dumps, thermo, ref, nmesh=1)


def test_two_clumps_spinning_past_each_other_renew_the_pair_contact(tmp_path, driver):
    """The oblique collision of test_vs_liggghts with F = 0.02: the clumps spin up by
    friction during the contact, which renews several times."""
    spheres = np.array(
        [
            [-0.9 * R, 0.0, 0.0, R],
            [0.6 * R, 0.5 * R, 0.0, 0.8 * R],
            [0.3 * R, -0.5 * R, 0.4 * R, 0.7 * R],
        ]
    )
    mass = 1500.0 * 4.0 / 3.0 * math.pi * float(np.sum(spheres[:, 3] ** 3))
    setup = Setup(
        spheres=spheres,
        mass=mass,
        moments=(0.9 * mass * R * R, 1.3 * mass * R * R, 1.6 * mass * R * R),
        bodies=(
            Body((-2.4 * R, 0.0, 0.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)),
            Body((2.4 * R, 0.5 * R, 0.3 * R), (-0.5, 0.05, 0.0), (0.8, 0.2, -0.3, 0.4)),
        ),
        youngs=(1e7, 1e7),
        restitution=0.7,
        friction=0.5,
        timestep=5e-8,
        steps=8000,
        dump_every=1000,
        gravity=False,
        wall_triangles=None,
        q_first=1e-13,
        rolling_renewal=0.02,
    )
    dumps, thermo, ref, sim = _both(setup, tmp_path, driver)
    assert sim.tracker.total_pair_renewals >= 2
    _compare(dumps, thermo, ref, nmesh=0)
    assert sim.charges().sum() == pytest.approx(3e-13, rel=1e-12)
