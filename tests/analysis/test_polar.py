"""Polar charge map (paper eq. 8): cell areas, cell assignment, charge sums."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.analysis import PolarGrid, polar_charge_map


@pytest.mark.parametrize(("nr", "nt", "radius"), [(5, 20, 1.5e-3), (3, 7, 2.0), (1, 1, 0.1)])
def test_cell_areas_sum_to_disc_area(nr, nt, radius):
    g = PolarGrid(radius=radius, n_radial=nr, n_angular=nt)
    assert g.cell_areas.shape == (nr, nt)
    assert g.cell_areas.sum() == pytest.approx(math.pi * radius**2, rel=1e-12, abs=0)
    # ring k of width R/nr: area π R² (2k+1)/nr², shared by nt equal sectors
    k = np.arange(nr)
    np.testing.assert_allclose(g.cell_areas[:, 0], math.pi * radius**2 * (2 * k + 1) / nr**2 / nt)
    np.testing.assert_allclose(g.ring_areas, g.cell_areas.sum(axis=1))


def test_points_land_in_the_right_cell():
    g = PolarGrid(radius=1.0, n_radial=5, n_angular=20, centre=(0.5, -0.25))
    # (r, θ) -> expected (ring, sector): sectors are 18° wide from +y counter-clockwise
    cases = [(0.1, 9.0, 0, 0), (0.5, 100.0, 2, 5), (0.95, 271.0, 4, 15), (0.3, 359.0, 1, 19)]
    for r, th, ir, it in cases:
        y = 0.5 + r * math.cos(math.radians(th))
        z = -0.25 + r * math.sin(math.radians(th))
        m = polar_charge_map(g, np.array([y]), np.array([z]), np.array([2.0]))
        assert m.count[ir, it] == 1 and m.count.sum() == 1
        assert m.sigma[ir, it] == pytest.approx(2.0 / g.cell_areas[ir, it], rel=1e-6, abs=0)


def test_cell_sums_equal_charge_inside_disc(rng):
    g = PolarGrid()
    y, z = rng.uniform(-2e-3, 2e-3, (2, 5000))
    q = rng.normal(1e-15, 1e-15, 5000)
    m = polar_charge_map(g, y, z, q)
    inside = np.hypot(y, z) <= g.radius
    assert m.charge.sum() == pytest.approx(q[inside].sum(), rel=1e-12, abs=0)
    assert m.charge_outside == pytest.approx(q[~inside].sum(), rel=1e-12, abs=0)
    assert m.count.sum() == inside.sum()
    np.testing.assert_allclose((m.sigma * g.cell_areas).sum(), q[inside].sum(), rtol=1e-12)
    np.testing.assert_allclose(m.radial_sigma * g.ring_areas, m.charge.sum(axis=1))
    r = np.hypot(y, z)[inside]
    ring = np.minimum((r / g.radius * 5).astype(int), 4)
    np.testing.assert_allclose(
        m.radial_mean_charge, [q[inside][ring == k].mean() for k in range(5)], rtol=1e-12
    )


def test_bad_grid():
    with pytest.raises(ValueError, match="radius"):
        PolarGrid(radius=0.0)
    with pytest.raises(ValueError, match="n_radial"):
        PolarGrid(n_radial=0)
