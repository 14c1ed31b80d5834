"""Exposed areas and area shares of primary spheres against closed forms
(docs/model.md#area-share-of-a-primary-sphere).

A sphere of radius r whose surface is cut by another sphere loses a spherical cap of height
h, of area 2π r h (Archimedes). For spheres r_1, r_2 at distance d (|r_1 − r_2| < d <
r_1 + r_2) the plane of the intersection circle lies at x_1 = (d² + r_1² − r_2²)/(2d) from
c_1, so h_1 = r_1 − x_1 and the exposed area of sphere 1 is 4π r_1² − 2π r_1 h_1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.physics.area_share import (
    FLOOR,
    N_POINTS,
    area_shares,
    exposed_areas,
    fibonacci_sphere,
    merge_by_radius,
    radius_table,
)

R = 1e-4  # [m]
TOL = 2.5e-3
"""Largest error |ΔE|/(4π r²) at N_POINTS (measured 1.9e-3 over random overlaps)."""


def exposed_two(r1: float, r2: float, d: float) -> float:
    """Exposed area of sphere 1 of two overlapping spheres (closed form above) [m²]."""
    x1 = (d * d + r1 * r1 - r2 * r2) / (2.0 * d)
    return 4.0 * math.pi * r1 * r1 - 2.0 * math.pi * r1 * (r1 - x1)


def test_fibonacci_points_are_unit_vectors_with_zero_mean():
    u = fibonacci_sphere(N_POINTS)
    assert u.shape == (N_POINTS, 3)
    assert np.abs(np.linalg.norm(u, axis=1) - 1.0).max() < 1e-15
    assert np.abs(u.mean(axis=0)).max() < 2.0 / N_POINTS  # no hemisphere favoured


def test_one_sphere_is_wholly_exposed():
    e = exposed_areas([[1e-4, -2e-4, 3e-4]], [R])
    assert e[0] == pytest.approx(4.0 * math.pi * R * R, rel=1e-15, abs=0)


@pytest.mark.parametrize("d_over_r", [0.1, 0.5, 1.0, 1.4, 1.9])
def test_two_equal_spheres_each_lose_a_cap_of_height_r_minus_half_d(d_over_r):
    d = d_over_r * R
    e = exposed_areas([[0.0, 0.0, 0.0], [d, 0.0, 0.0]], [R, R])
    h = R - 0.5 * d
    exact = 4.0 * math.pi * R * R - 2.0 * math.pi * R * h
    assert exact == pytest.approx(exposed_two(R, R, d), rel=1e-14, abs=0)
    assert np.abs(e - exact).max() < TOL * 4.0 * math.pi * R * R


@pytest.mark.parametrize(("r2", "d"), [(0.6 * R, 0.9 * R), (0.5 * R, 0.7 * R), (1.5 * R, 1.2 * R)])
def test_two_unequal_spheres_against_the_cap_formula(r2, d):
    e = exposed_areas([[0.0, 0.0, 0.0], [0.0, d, 0.0]], [R, r2])
    for got, exact, r in ((e[0], exposed_two(R, r2, d), R), (e[1], exposed_two(r2, R, d), r2)):
        assert abs(got - exact) < TOL * 4.0 * math.pi * r * r


def test_random_overlaps_are_within_the_stated_accuracy():
    """200 overlaps of every depth and direction, radius ratio 0.5-1.5 (the module
    docstring's measurement): largest error below TOL, mean below TOL / 3."""
    rng = np.random.default_rng(0)
    err = []
    for _ in range(200):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        r2 = rng.uniform(0.5, 1.5) * R
        d = rng.uniform(abs(R - r2) + 0.01 * R, R + r2 - 0.01 * R)
        got = exposed_areas([[0.0, 0.0, 0.0], d * u], [R, r2])[0]
        err.append(abs(got - exposed_two(R, r2, d)) / (4.0 * math.pi * R * R))
    assert max(err) < TOL
    assert np.mean(err) < TOL / 3.0


def test_tangent_spheres_are_both_wholly_exposed():
    e = exposed_areas([[0.0, 0.0, 0.0], [2.0 * R, 0.0, 0.0]], [R, R])
    assert e == pytest.approx([4.0 * math.pi * R * R] * 2, rel=1e-15, abs=0)


def test_three_collinear_spheres_middle_loses_two_caps():
    """Spacing d ≥ r: the outer spheres do not touch each other, the middle one's two caps
    (height r − d/2 ≤ r/2 on opposite sides) do not overlap."""
    d = 1.3 * R
    c = [[-d, 0.0, 0.0], [0.0, 0.0, 0.0], [d, 0.0, 0.0]]
    e = exposed_areas(c, [R, R, R])
    cap = 2.0 * math.pi * R * (R - 0.5 * d)
    full = 4.0 * math.pi * R * R
    assert np.abs(e - [full - cap, full - 2.0 * cap, full - cap]).max() < TOL * full


def test_a_sphere_inside_another_is_buried_and_gets_the_floor():
    big, small = 2.0 * R, 0.5 * R
    c = [[0.0, 0.0, 0.0], [0.3 * R, 0.2 * R, 0.0]]
    e = exposed_areas(c, [big, small])
    assert e[0] == pytest.approx(4.0 * math.pi * big**2, rel=1e-15, abs=0)
    assert e[1] == 0.0
    a_p = 5.0e-7
    shares = area_shares(c, [big, small], a_p)
    e_floor = FLOOR * 4.0 * math.pi * small**2
    total = 4.0 * math.pi * big**2 + e_floor
    assert shares == pytest.approx(
        [a_p * (total - e_floor) / total, a_p * e_floor / total], rel=1e-14, abs=0
    )


def test_identical_spheres_the_first_keeps_the_surface():
    e = exposed_areas([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [R, R])
    assert e[0] == pytest.approx(4.0 * math.pi * R * R, rel=1e-15, abs=0)
    assert e[1] == 0.0


def test_shares_sum_to_the_particle_area_and_follow_the_exposed_areas():
    rng = np.random.default_rng(4)
    c = rng.normal(scale=0.8 * R, size=(12, 3))
    r = R * (0.4 + 0.6 * rng.random(12))
    a_p = 3.3e-7
    shares = area_shares(c, r, a_p)
    assert shares.sum() == pytest.approx(a_p, rel=1e-14, abs=0)
    e = np.maximum(exposed_areas(c, r), FLOOR * 4.0 * math.pi * r * r)
    assert shares == pytest.approx(a_p * e / e.sum(), rel=1e-14, abs=0)
    assert np.all(shares > 0.0)


def test_disjoint_equal_spheres_share_equally():
    c = [[0.0, 0.0, 0.0], [3 * R, 0.0, 0.0], [0.0, 3 * R, 0.0], [0.0, 0.0, 3 * R]]
    shares = area_shares(c, [R] * 4, 8e-8)
    assert shares == pytest.approx([2e-8] * 4, rel=1e-15, abs=0)  # the "equal" rule A_p/N


def test_error_falls_with_the_number_of_points():
    """Largest error over two-sphere overlaps of every depth, in units of 4π r²: below
    10/n at every n, and 64 times the points give at least 8 times less error."""
    d = np.linspace(0.05, 1.95, 39) * R
    worst = {}
    for n in (256, 1024, 4096, 16384):
        err = [
            abs(exposed_areas([[0, 0, 0], [x, 0, 0]], [R, R], n)[0] - exposed_two(R, R, x))
            for x in d
        ]
        worst[n] = max(err) / (4.0 * math.pi * R * R)
        assert worst[n] < 10.0 / n, n
    assert worst[16384] < worst[256] / 8.0


def test_merge_by_radius_averages_equal_radii_and_keeps_the_sum():
    r = np.array([2.0, 1.0, 2.0, 3.0, 1.0 * (1 + 1e-12)]) * R
    v = np.array([1.0, 2.0, 3.0, 4.0, 6.0])
    m = merge_by_radius(r, v)
    assert m.tolist() == [2.0, 4.0, 2.0, 4.0, 4.0]
    assert m.sum() == pytest.approx(v.sum(), rel=1e-15, abs=0)
    table = radius_table(r, v)
    assert [t[0] for t in table] == [r[1], r[0], r[3]]  # the spheres' own doubles, ascending
    assert [t[1] for t in table] == [4.0, 2.0, 4.0]


def test_bad_input_is_refused_in_one_line():
    with pytest.raises(ValueError, match="one radius per centre"):
        exposed_areas([[0, 0, 0]], [R, R])
    with pytest.raises(ValueError, match="radii > 0"):
        exposed_areas([[0, 0, 0]], [0.0])
    with pytest.raises(ValueError, match="particle_area"):
        area_shares([[0, 0, 0]], [R], 0.0)
