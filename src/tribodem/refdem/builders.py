"""Small scene builders for tests, benchmarks and the impact command (SI units)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from tribodem.refdem.scene import BodyTemplate, WallMesh

__all__ = ["plane_wall", "sphere_template"]


def sphere_template(
    radius: float,
    density: float,
    atom_type: int = 1,
    a_sp: float | None = None,
    work_function: float = 0.0,
) -> BodyTemplate:
    """A one-sphere body: m = 4/3 π r³ ρ, I = 2/5 m r²; A_sp defaults to 4π r²."""
    mass = 4.0 / 3.0 * math.pi * radius**3 * density
    moment = 0.4 * mass * radius * radius
    return BodyTemplate(
        offsets=np.zeros((1, 3)),
        radii=np.array([radius]),
        mass=mass,
        principal_moments=np.full(3, moment),
        atom_type=atom_type,
        a_sp=4.0 * math.pi * radius * radius if a_sp is None else a_sp,
        work_function=work_function,
        name="sphere",
    )


def plane_wall(
    half_size: float,
    height: float = 0.0,
    atom_type: int = 2,
    work_function: float = 0.0,
    divisions: int = 1,
) -> WallMesh:
    """A square of side 2·half_size in the plane z = height, normal +z, split into
    2·divisions² triangles."""
    n = divisions + 1
    g = np.linspace(-half_size, half_size, n)
    xx, yy = np.meshgrid(g, g, indexing="ij")
    verts = np.column_stack([xx.ravel(), yy.ravel(), np.full(n * n, height)])
    faces: list[tuple[int, int, int]] = []
    for i in range(divisions):
        for j in range(divisions):
            a, b, c, d = i * n + j, (i + 1) * n + j, (i + 1) * n + j + 1, i * n + j + 1
            faces += [(a, b, c), (a, c, d)]
    f: NDArray[np.int64] = np.array(faces, dtype=np.int64)
    return WallMesh(vertices=verts, faces=f, atom_type=atom_type, work_function=work_function)
