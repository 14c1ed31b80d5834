"""The rotating drum: a closed polygonal cylinder about the x axis (written as ASCII STL by
:func:`tribodem.mesh.io.write_ascii_stl`).

The side is ``segments`` × ``rings`` quads split into two triangles each and
each end cap is a fan of ``segments`` triangles around its centre, so a drum
has T = 2 n (k + 1) triangles for n segments and k rings. Vertices lie on the
true circle (an inscribed polygon).

:meth:`DrumMesh.wall` and :meth:`DrumMesh.caps` are its two smooth surfaces, the
cylinder (2 n k triangles) and both end caps (2 n), for decks that give each its own
wall mesh (``[drum] end_caps``, docs/model.md#corners-of-a-mesh): an engine treats a
sphere touching several facets of one mesh as one contact, which at the 90° edge
between cylinder and cap is an artefact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh

from tribodem.errors import MeshError
from tribodem.mesh.io import write_ascii_stl  # the one STL writer, re-exported for callers

__all__ = ["DrumMesh", "drum_layouts", "make_drum", "write_ascii_stl"]

MIN_SEGMENTS = 12
"""Fewest polygon sides accepted for a drum cross-section [-]."""


@dataclass(frozen=True)
class DrumMesh:
    """A drum mesh and how far it is from the ideal cylinder.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        Closed, outward-wound cylinder about x, centred at the origin [m].
    segments, rings : int
        Polygon sides n and axial divisions k of the side wall.
    volume : float
        Enclosed volume of the polygonal drum [m³].
    cylinder_volume : float
        π D² L / 4 of the ideal cylinder [m³].
    max_radial_gap : float
        Largest gap between the true circle and the polygon, R (1 - cos(π/n)) [m].
    area_deficit : float
        1 - (polygon area)/(circle area) = 1 - n sin(2π/n)/(2π) [-].
    """

    mesh: trimesh.Trimesh
    segments: int
    rings: int
    volume: float
    cylinder_volume: float
    max_radial_gap: float
    area_deficit: float

    @property
    def wall_triangles(self) -> int:
        """Triangles of the cylinder, 2 n k (the first faces of :attr:`mesh`)."""
        return 2 * self.segments * self.rings

    def _part(self, faces: np.ndarray) -> trimesh.Trimesh:
        part = trimesh.Trimesh(vertices=self.mesh.vertices, faces=faces, process=False)
        part.remove_unreferenced_vertices()
        return part

    def wall(self) -> trimesh.Trimesh:
        """The cylinder alone (open at both ends, wound as in :attr:`mesh`) [m]."""
        return self._part(self.mesh.faces[: self.wall_triangles])

    def caps(self) -> trimesh.Trimesh:
        """Both end caps, the discs at x = ±L/2 (one mesh of 2 n triangles) [m]."""
        return self._part(self.mesh.faces[self.wall_triangles :])


def drum_layouts(triangles: int) -> list[tuple[int, int]]:
    """All (segments n, rings k) with 2 n (k + 1) == ``triangles`` and n ≥ MIN_SEGMENTS."""
    if triangles % 2:
        return []
    half = triangles // 2
    return [
        (n, half // n - 1)
        for n in range(MIN_SEGMENTS, half // 2 + 1)
        if half % n == 0 and half // n >= 2
    ]


def _possible_near(triangles: int) -> str:
    nearby = [
        t for t in range(max(4 * MIN_SEGMENTS, triangles - 40), triangles + 41) if drum_layouts(t)
    ]
    below = [t for t in nearby if t < triangles][-3:]
    above = [t for t in nearby if t > triangles][:3]
    return ", ".join(str(t) for t in below + above)


def make_drum(
    diameter: float, length: float, triangles: int, segments: int | None = None
) -> DrumMesh:
    """Build the drum mesh.

    Parameters
    ----------
    diameter, length : float
        Inner diameter and axial length [m].
    triangles : int
        Exact triangle count T = 2 n (k + 1).
    segments : int, optional
        Polygon sides n; by default the largest n the count allows (k = 1 if T
        is a multiple of 4), which keeps the cross-section closest to a circle.

    Raises
    ------
    MeshError
        If no layout gives exactly ``triangles`` (the message lists nearby counts).
    """
    if not (diameter > 0 and length > 0):
        raise MeshError(f"drum: diameter and length must be positive, got {diameter}, {length}")
    layouts = drum_layouts(triangles)
    if segments is not None:
        layouts = [lay for lay in layouts if lay[0] == segments]
    if not layouts:
        extra = f" with {segments} segments" if segments is not None else ""
        raise MeshError(
            f"drum: {triangles} triangles is not possible{extra}: a drum has "
            f"2·n·(k+1) triangles (n ≥ {MIN_SEGMENTS} sides, k ≥ 1 rings); "
            f"nearby possible counts: {_possible_near(triangles)}"
        )
    n, k = max(layouts)
    r = diameter / 2.0
    theta = 2.0 * math.pi * np.arange(n) / n
    xs = np.linspace(-length / 2.0, length / 2.0, k + 1)
    ring = np.column_stack([np.cos(theta) * r, np.sin(theta) * r])
    side = np.array([[x, y, z] for x in xs for y, z in ring])
    centres = np.array([[-length / 2.0, 0.0, 0.0], [length / 2.0, 0.0, 0.0]])
    vertices = np.vstack([side, centres])
    c0, c1 = len(side), len(side) + 1
    faces = []
    for i in range(k):
        for j in range(n):
            a, b = i * n + j, i * n + (j + 1) % n
            faces += [[a, b + n, b], [a, a + n, b + n]]
    top = k * n
    for j in range(n):
        faces.append([c0, j, (j + 1) % n])  # x = -L/2 cap, normal -x
        faces.append([c1, top + (j + 1) % n, top + j])  # x = +L/2 cap, normal +x
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.array(faces), process=False)
    if mesh.volume < 0:
        mesh.invert()
    poly_area = 0.5 * n * r * r * math.sin(2.0 * math.pi / n)
    return DrumMesh(
        mesh=mesh,
        segments=n,
        rings=k,
        volume=float(mesh.volume),
        cylinder_volume=math.pi * r * r * length,
        max_radial_gap=r * (1.0 - math.cos(math.pi / n)),
        area_deficit=1.0 - poly_area / (math.pi * r * r),
    )
