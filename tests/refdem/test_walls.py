"""Triangle closest points and mesh topology of the reference walls."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from tribodem.mesh.drum import make_drum
from tribodem.refdem.walls import closest_points, mesh_topology


def test_closest_points_match_dense_sampling():
    """No sampled point of the triangle is closer than the returned one, and the
    region code is consistent with the barycentric position of that point."""
    rng = np.random.default_rng(1234)
    n = 2000
    a, b, c = rng.normal(size=(3, n, 3))
    p = 2.0 * rng.normal(size=(n, 3))
    q, region = closest_points(p, a, b, c)
    best = np.full(n, np.inf)
    for u in np.linspace(0.0, 1.0, 61):
        for v in np.linspace(0.0, 1.0 - u, max(2, int(61 * (1.0 - u)))):
            best = np.minimum(best, np.linalg.norm(p - (a + u * (b - a) + v * (c - a)), axis=1))
    d = np.linalg.norm(p - q, axis=1)
    assert np.all(d <= best + 1e-12)
    corners = {1: a, 2: b, 3: c}
    for code, pt in corners.items():
        sel = region == code
        assert sel.any() and np.allclose(q[sel], pt[sel], atol=1e-12)
    # face points: p - q is along the normal
    face = region == 0
    nrm = np.cross(b - a, c - a)
    assert np.allclose(
        np.linalg.norm(np.cross(p[face] - q[face], nrm[face]), axis=1),
        0.0,
        atol=1e-9 * np.linalg.norm(nrm[face], axis=1).max(),
    )


def test_cube_topology_counts_each_edge_and_corner_once():
    cube = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    topo = mesh_topology(np.asarray(cube.vertices), np.asarray(cube.faces))
    assert topo.group.max() + 1 == 6  # six coplanar pairs
    # 12 cube edges, each active on one triangle; the 6 face diagonals inactive
    assert topo.active[:, 4:].sum() == 12
    # 8 corners, each active on exactly one triangle
    assert topo.active[:, 1:4].sum() == 8


def test_drum_lateral_strips_are_coplanar_groups():
    drum = make_drum(3e-3, 5e-3, 504)
    topo = mesh_topology(np.asarray(drum.mesh.vertices), np.asarray(drum.mesh.faces))
    # one group per side segment plus the two end caps
    assert topo.group.max() + 1 == drum.segments + 2
    # vertices on the side lie on straight axial lines: their corners are inactive;
    # only the rim vertices (cap-side junction) can have an active corner
    assert topo.active[:, 1:4].sum() <= 2 * drum.segments


def test_ball_on_a_rotating_turntable_circles_at_two_sevenths():
    """A solid ball rolling without slipping on a turntable turning at ω (a moving
    mesh, ``move_mesh``) moves on a circle at Ω = 2ω/7 = ω I/(I + m r²): this checks
    the wall velocity at the contact, the rolling kinematics and the tangential
    history across moving triangles."""
    import math

    from tribodem.refdem import Material, Scene, Simulation, WallMesh
    from tribodem.refdem.builders import plane_wall, sphere_template

    r, omega = 1e-3, 50.0
    plate = plane_wall(20e-3, divisions=2)
    wall = WallMesh(
        vertices=plate.vertices,
        faces=plate.faces,
        atom_type=2,
        angular_velocity=omega,
        axis=(0.0, 0.0, 1.0),
        move_mesh=True,
    )
    tables = {(1, 1): 0.5, (1, 2): 0.5, (2, 2): 0.5}
    friction = {(1, 1): 1.0, (1, 2): 1.0, (2, 2): 1.0}
    sim = Simulation(
        Scene(
            templates=[sphere_template(r, 2500.0)],
            body_template=np.array([0]),
            position=np.array([[2e-3, 0.0, r - 1e-7]]),
            quaternion=np.array([[1.0, 0, 0, 0]]),
            materials={1: Material(1e7, 0.3), 2: Material(1e7, 0.3)},
            restitution=tables,
            friction=friction,
            timestep=1e-5,
            walls=[wall],
        )
    )
    t, angle = [], []
    for _ in range(240):
        sim.step(50)
        t.append(sim.time)
        angle.append(math.atan2(sim.vcm[0, 1], sim.vcm[0, 0]))
    t, angle = np.array(t), np.unwrap(angle)
    late = t > 0.02  # after the initial slip
    rate = np.polyfit(t[late], angle[late], 1)[0]
    assert rate == pytest.approx(2.0 * omega / 7.0, rel=5e-3, abs=0)
    assert sim.walls.angle[0] == pytest.approx(omega * sim.time, rel=1e-12, abs=0)


def _spinning_plate(move_mesh: bool, omega: float = 7.0, height: float = 2e-3):
    from dataclasses import replace

    from tribodem.refdem.builders import plane_wall
    from tribodem.refdem.wallset import WallSet

    wall = replace(
        plane_wall(1e-3, divisions=2),
        angular_velocity=omega,
        axis=(0.0, 2.0, 0.0),  # not normalised on purpose
        origin=(0.0, 0.0, height),
        move_mesh=move_mesh,
    )
    return WallSet([wall])


def test_surface_velocity_of_a_static_mesh_is_the_liggghts_node_field():
    """surface_ang_vel on a static plate z = 0, W about +y through (0, 0, h): LIGGGHTS
    gives each node the part of W y x (node - o) = W (-h, 0, -x) tangential to the plate,
    rescaled to its full length, -W sqrt(h² + x²) x̂, and a contact point the barycentric
    mean of its triangle's nodes; a moving mesh the rigid field W y x (p - o)."""
    w, h = 7.0, 2e-3
    static = _spinning_plate(False, w, h)
    rng = np.random.default_rng(5)
    tri = rng.integers(0, static.tri.shape[0], 50)
    lam = rng.dirichlet(np.ones(3), 50)
    nodes = static.tri[tri]
    p = np.einsum("nk,nkj->nj", lam, nodes)
    v = static.velocity(p, tri)
    # independent: barycentric weights by least squares, node speeds from the formula
    expected = np.zeros_like(p)
    for k in range(p.shape[0]):
        a, b, c = nodes[k]
        m = np.column_stack([b - a, c - a])
        st = np.linalg.lstsq(m, p[k] - a, rcond=None)[0]
        bary = np.array([1.0 - st.sum(), st[0], st[1]])
        expected[k, 0] = -w * float(bary @ np.sqrt(h * h + nodes[k, :, 0] ** 2))
    assert np.allclose(v, expected, rtol=1e-12, atol=1e-15)
    assert np.array_equal(static.surface_spin(0), np.array([0.0, w, 0.0]))

    moving = _spinning_plate(True, w, h)
    rigid = np.cross(np.array([0.0, w, 0.0]), p - np.array([0.0, 0.0, h]))
    assert np.allclose(moving.velocity(p, tri), rigid, rtol=1e-12, atol=1e-15)
    assert np.array_equal(moving.surface_spin(0), np.zeros(3))  # the facets turn themselves
    still = _spinning_plate(False, 0.0, h)
    assert np.array_equal(still.surface_spin(0), np.zeros(3))
    assert np.array_equal(still.velocity(p, tri), np.zeros_like(p))
