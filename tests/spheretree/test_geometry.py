"""Geometric kernels against closed forms and brute force."""

from __future__ import annotations

import numpy as np
import trimesh

from tribodem.spheretree._geometry import (
    inside_mesh,
    point_triangle_distance,
    sphere_union_depth,
    surface_distance,
    winding_number,
)


def test_inside_box_exact_on_grid_aligned_points():
    # grid points share coordinates with the box's vertices and edges: the
    # degenerate case for ray casting
    box = trimesh.creation.box((2.0, 2.0, 2.0))
    g = np.linspace(-1.5, 1.5, 13)
    p = np.stack(np.meshgrid(g, g, g), -1).reshape(-1, 3)
    off_surface = np.abs(np.abs(p).max(axis=1) - 1.0) > 1e-9
    expected = np.all(np.abs(p) < 1.0, axis=1)
    got = inside_mesh(p, box.triangles)
    assert np.array_equal(got[off_surface], expected[off_surface])


def test_inside_and_winding_agree_with_ball():
    ball = trimesh.creation.icosphere(3)
    rng = np.random.default_rng(1)
    p = rng.uniform(-1.3, 1.3, (4000, 3))
    r = np.linalg.norm(p, axis=1)
    # the tessellated ball lies between radius cos(edge angle) and 1
    clear = (r < 0.98) | (r > 1.0)
    assert np.array_equal(inside_mesh(p, ball.triangles)[clear], (r < 1.0)[clear])
    w = winding_number(p[clear], ball.triangles)
    assert np.allclose(w, (r[clear] < 1.0).astype(float), atol=1e-9)


def test_surface_distance_equals_brute_force_and_box_closed_form():
    box = trimesh.creation.box((2.0, 1.0, 0.5))
    rng = np.random.default_rng(2)
    p = rng.uniform(-2.0, 2.0, (600, 3))
    fast = surface_distance(p, box.triangles)
    assert np.allclose(fast, point_triangle_distance(p, box.triangles), rtol=0, atol=1e-12)
    # outside a box the distance is the norm of the excess over the half-extents
    half = np.array([1.0, 0.5, 0.25])
    excess = np.maximum(np.abs(p) - half, 0.0)
    out = np.any(np.abs(p) > half, axis=1)
    assert np.allclose(fast[out], np.linalg.norm(excess[out], axis=1), atol=1e-12)


def test_sphere_union_depth_is_distance_outside():
    c = np.array([[0.0, 0, 0], [3.0, 0, 0]])
    r = np.array([1.0, 0.5])
    p = np.array([[5.0, 0, 0], [0, 2.0, 0], [0.2, 0, 0]])
    assert np.allclose(sphere_union_depth(p, c, r), [-1.5, -1.0, 0.8])
