"""Mass properties of a closed triangle mesh by Mirtich's method.

Volume, centre of mass and inertia tensor of a homogeneous polyhedron from
surface integrals: the divergence theorem turns volume integrals into face
integrals, and each face integral is reduced to a line integral over the
face's projection onto a coordinate plane (Green's theorem).

References
----------
.. [1] B. Mirtich, "Fast and accurate computation of polyhedral mass
   properties", J. Graphics Tools 1(2):31-50, 1996.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MassProperties", "mass_properties"]


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body properties of a homogeneous solid.

    Attributes
    ----------
    volume : float
        Volume [m³].
    mass : float
        Mass [kg] = density · volume.
    center_of_mass : (3,) float
        Centre of mass [m].
    inertia : (3, 3) float
        Inertia tensor about the centre of mass [kg m²], with products of
        inertia entering with a minus sign (I_xy = -∫ρ x y dV).
    principal_moments : (3,) float
        Eigenvalues of ``inertia``, ascending [kg m²].
    principal_axes : (3, 3) float
        Columns are the unit principal axes matching ``principal_moments``;
        a right-handed frame (determinant +1).
    """

    volume: float
    mass: float
    center_of_mass: NDArray[np.float64]
    inertia: NDArray[np.float64]
    principal_moments: NDArray[np.float64]
    principal_axes: NDArray[np.float64]


def _projection_integrals(a: NDArray, b: NDArray) -> dict[str, NDArray]:
    """Line integrals over the projected triangle edges, Mirtich (1996) §4.

    ``a``, ``b`` are (m, 3) projected coordinates of the three vertices of m
    faces; returns the (m,) projection integrals P1, Pa, ... Pbbb.
    """
    a0, b0 = a, b
    a1, b1 = np.roll(a, -1, axis=1), np.roll(b, -1, axis=1)
    da, db = a1 - a0, b1 - b0
    a0_2, b0_2, a1_2, b1_2 = a0 * a0, b0 * b0, a1 * a1, b1 * b1
    a0_3, b0_3, a1_3, b1_3 = a0_2 * a0, b0_2 * b0, a1_2 * a1, b1_2 * b1
    c1 = a1 + a0
    ca = a1 * c1 + a0_2
    caa = a1 * ca + a0_3
    caaa = a1 * caa + a0_3 * a0
    cb = b1 * (b1 + b0) + b0_2
    cbb = b1 * cb + b0_3
    cbbb = b1 * cbb + b0_3 * b0
    cab = 3 * a1_2 + 2 * a1 * a0 + a0_2
    kab = a1_2 + 2 * a1 * a0 + 3 * a0_2
    caab = a0 * cab + 4 * a1_3
    kaab = a1 * kab + 4 * a0_3
    cabb = 4 * b1_3 + 3 * b1_2 * b0 + 2 * b1 * b0_2 + b0_3
    kabb = b1_3 + 2 * b1_2 * b0 + 3 * b1 * b0_2 + 4 * b0_3
    s = lambda x: x.sum(axis=1)  # noqa: E731  (sum over the three edges)
    return {
        "P1": s(db * c1) / 2.0,
        "Pa": s(db * ca) / 6.0,
        "Paa": s(db * caa) / 12.0,
        "Paaa": s(db * caaa) / 20.0,
        "Pb": s(da * cb) / -6.0,
        "Pbb": s(da * cbb) / -12.0,
        "Pbbb": s(da * cbbb) / -20.0,
        "Pab": s(db * (b1 * cab + b0 * kab)) / 24.0,
        "Paab": s(db * (b1 * caab + b0 * kaab)) / 60.0,
        "Pabb": s(da * (a1 * cabb + a0 * kabb)) / -60.0,
    }


def _volume_integrals(tri: NDArray) -> tuple[float, NDArray, NDArray, NDArray]:
    """Volume integrals T0 = ∫dV, T1 = ∫(x,y,z), T2 = ∫(x²,y²,z²), TP = ∫(xy,yz,zx).

    ``tri`` is (m, 3, 3): m faces, 3 vertices, xyz [m], outward (CCW) winding.
    """
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(normal, axis=1)
    keep = length > 0.0  # zero-area faces contribute nothing
    tri, normal = tri[keep], normal[keep] / length[keep, None]
    m = len(tri)
    rows = np.arange(m)
    # Mirtich (1996) §5: project onto the plane that maximises the projected area.
    c = np.argmax(np.abs(normal), axis=1)
    a = (c + 1) % 3
    b = (a + 1) % 3
    corner = np.arange(3)[None, :]
    pa = tri[rows[:, None], corner, a[:, None]]  # (m, 3) vertex coordinates along axis a
    pb = tri[rows[:, None], corner, b[:, None]]
    p = _projection_integrals(pa, pb)
    na, nb, nc = normal[rows, a], normal[rows, b], normal[rows, c]
    w = -np.einsum("ij,ij->i", normal, tri[:, 0])  # plane offset: n·x + w = 0
    k1 = 1.0 / nc
    k2, k3, k4 = k1 * k1, k1**3, k1**4
    # Face integrals, Mirtich (1996) eqs. 20-21 (via the projection integrals).
    fa = k1 * p["Pa"]
    fb = k1 * p["Pb"]
    fc = -k2 * (na * p["Pa"] + nb * p["Pb"] + w * p["P1"])
    faa = k1 * p["Paa"]
    fbb = k1 * p["Pbb"]
    fcc = k3 * (
        na**2 * p["Paa"]
        + 2 * na * nb * p["Pab"]
        + nb**2 * p["Pbb"]
        + w * (2 * (na * p["Pa"] + nb * p["Pb"]) + w * p["P1"])
    )
    faaa = k1 * p["Paaa"]
    fbbb = k1 * p["Pbbb"]
    fccc = -k4 * (
        na**3 * p["Paaa"]
        + 3 * na**2 * nb * p["Paab"]
        + 3 * na * nb**2 * p["Pabb"]
        + nb**3 * p["Pbbb"]
        + 3 * w * (na**2 * p["Paa"] + 2 * na * nb * p["Pab"] + nb**2 * p["Pbb"])
        + w * w * (3 * (na * p["Pa"] + nb * p["Pb"]) + w * p["P1"])
    )
    faab = k1 * p["Paab"]
    fbbc = -k2 * (na * p["Pabb"] + nb * p["Pbbb"] + w * p["Pbb"])
    fcca = k3 * (
        na**2 * p["Paaa"]
        + 2 * na * nb * p["Paab"]
        + nb**2 * p["Pabb"]
        + w * (2 * (na * p["Paa"] + nb * p["Pab"]) + w * p["Pa"])
    )
    # Volume integrals, Mirtich (1996) eqs. 10-12: scatter each face's terms
    # to the axis its projection labels a, b and c stand for.
    f_x = np.where(a == 0, fa, np.where(b == 0, fb, fc))  # ∫x over each face
    t0 = float(np.sum(normal[:, 0] * f_x))
    t1, t2, tp = np.zeros(3), np.zeros(3), np.zeros(3)
    for axis_idx, f1, f2, f3 in ((a, faa, faaa, faab), (b, fbb, fbbb, fbbc), (c, fcc, fccc, fcca)):
        n_axis = normal[rows, axis_idx]
        np.add.at(t1, axis_idx, n_axis * f1)
        np.add.at(t2, axis_idx, n_axis * f2)
        np.add.at(tp, axis_idx, n_axis * f3)
    return t0, t1 / 2.0, t2 / 3.0, tp / 2.0


def mass_properties(vertices: ArrayLike, faces: ArrayLike, density: float = 1.0) -> MassProperties:
    """Mass properties of a closed, outward-oriented triangle mesh (Mirtich 1996).

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex coordinates [m].
    faces : (m, 3) int
        Vertex indices of each triangle, counter-clockwise seen from outside.
    density : float
        Uniform density [kg/m³].

    Returns
    -------
    MassProperties
        Volume, mass, centre of mass and the inertia tensor about it.

    Raises
    ------
    ValueError
        If the arrays have the wrong shape or the mesh encloses no positive volume
        (inside-out or open); :func:`tribodem.mesh.io.load_mesh` checks this first.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
        raise ValueError(f"need (n, 3) vertices and (m, 3) faces, got {v.shape} and {f.shape}")
    # Integrate about a point near the body: the cubic terms then stay well
    # conditioned for meshes far from the origin (results are shifted back).
    origin = v.mean(axis=0)
    t0, t1, t2, tp = _volume_integrals(v[f] - origin)
    if not t0 > 0.0:
        raise ValueError(f"mesh encloses a non-positive volume ({t0:.3e}); is it inside-out?")
    mass = density * t0
    com = t1 / t0
    # Inertia about the integration origin, Mirtich (1996) eq. 3; TP = (∫xy, ∫yz, ∫zx).
    jxx = density * (t2[1] + t2[2])
    jyy = density * (t2[2] + t2[0])
    jzz = density * (t2[0] + t2[1])
    jxy, jyz, jzx = -density * tp[0], -density * tp[1], -density * tp[2]
    j = np.array([[jxx, jxy, jzx], [jxy, jyy, jyz], [jzx, jyz, jzz]])
    # Parallel-axis theorem to the centre of mass.
    j -= mass * (np.dot(com, com) * np.eye(3) - np.outer(com, com))
    moments, axes = np.linalg.eigh(j)
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] *= -1.0
    return MassProperties(
        volume=float(t0),
        mass=float(mass),
        center_of_mass=com + origin,
        inertia=j,
        principal_moments=moments,
        principal_axes=axes,
    )
