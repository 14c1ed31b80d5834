"""Reading particle meshes (STL ASCII/binary, OBJ, PLY) with validation; writing ASCII STL.

Every problem a user can fix raises :class:`~tribodem.errors.MeshError` with
one line naming the file, what is wrong and what to do; repairs that cannot
change the shape (an inside-out mesh) are made with a warning.

:func:`write_ascii_stl` (text: :func:`ascii_stl`) is the package's one STL writer: the
drum, the particle polyhedra of a run, the impact plate and the test scenes' walls.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from tribodem.errors import MeshError

__all__ = ["SIZE_RANGE", "ascii_stl", "load_mesh", "validate_mesh", "write_ascii_stl"]

SUPPORTED = (".stl", ".obj", ".ply")

SIZE_RANGE = (1e-6, 1e-2)
"""Plausible particle size D_max [m]; outside it a warning suggests ``--scale``."""

AREA_TOL = 1e-14
"""Faces with area below AREA_TOL · (bounding-box diagonal)² count as degenerate [-]."""


def load_mesh(path: str | Path, scale: float = 1.0, check_size: bool = True) -> trimesh.Trimesh:
    """Load and validate a closed particle mesh.

    Parameters
    ----------
    path : str or Path
        STL (ASCII or binary), OBJ or PLY file.
    scale : float
        Factor applied to the coordinates (e.g. 1e-3 for a file in mm) [-].
    check_size : bool
        Warn when D_max lies outside :data:`SIZE_RANGE` (off for wall meshes).

    Returns
    -------
    trimesh.Trimesh
        Watertight, consistently and outward-wound mesh in metres.

    Raises
    ------
    MeshError
        Missing, empty or unreadable file; NaN/inf coordinates; degenerate
        faces; open (not watertight) or inconsistently wound surface.
    """
    path = Path(path)
    if path.suffix.lower() not in SUPPORTED:
        raise MeshError(f"{path}: unsupported file type {path.suffix!r}; use one of {SUPPORTED}")
    if not path.is_file():
        raise MeshError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise MeshError(f"{path}: the file is empty; re-export the mesh")
    if not (np.isfinite(scale) and scale > 0):
        raise MeshError(f"{path}: --scale must be a positive number, got {scale}")
    if path.suffix.lower() == ".obj" and (bad := _not_utf8(path)):  # OBJ is always text
        raise MeshError(
            f"{path}: OBJ is a text format, but {bad} (a binary file, or Latin-1 text); "
            "re-export it, or convert it with `iconv -f latin1 -t utf-8`"
        )
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds for corrupt files
        why = str(exc)
        if "charset_normalizer" in why:  # trimesh's fallback for text that is not UTF-8
            why = f"ASCII text, but {_not_utf8(path) or 'not UTF-8'}"
        raise MeshError(
            f"{path}: cannot be read as {path.suffix[1:].upper()} ({why}); "
            "re-export it as STL, OBJ or PLY"
        ) from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise MeshError(f"{path}: holds no triangles; re-export the mesh with its faces")
    mesh = trimesh.Trimesh(
        vertices=np.asarray(loaded.vertices, dtype=np.float64) * scale,
        faces=np.asarray(loaded.faces),
        process=False,
    )
    return validate_mesh(mesh, name=str(path), check_size=check_size)


def _not_utf8(path: Path) -> str:
    """'byte 0x.. at offset N is not UTF-8' for the first such byte of ``path``, or ''."""
    data = path.read_bytes()
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return f"byte 0x{data[exc.start]:02x} at offset {exc.start} is not UTF-8"
    return ""


def validate_mesh(
    mesh: trimesh.Trimesh, name: str = "mesh", check_size: bool = True
) -> trimesh.Trimesh:
    """Check a mesh is a usable closed solid; return it merged and outward-wound.

    See :func:`load_mesh` for the checks; ``name`` labels the messages.
    """
    v = np.asarray(mesh.vertices)
    if not np.all(np.isfinite(v)):
        bad = int(np.sum(~np.isfinite(v).all(axis=1)))
        raise MeshError(
            f"{name}: {bad} vertices have NaN or infinite coordinates; "
            "fix the exporter or remove those vertices"
        )
    diag = float(np.linalg.norm(np.ptp(v, axis=0)))
    if diag == 0.0:
        raise MeshError(f"{name}: all vertices coincide; the mesh has no extent")
    # STL stores each triangle's corners separately: merge them. trimesh's merge
    # tolerance is absolute (1e-8), so merge at unit size to stay scale-free.
    mesh = trimesh.Trimesh(vertices=v / diag, faces=np.asarray(mesh.faces), process=False)
    mesh.merge_vertices()
    mesh.vertices = mesh.vertices * diag
    areas = mesh.area_faces
    degenerate = int(np.sum(areas <= AREA_TOL * diag * diag))
    if degenerate:
        raise MeshError(
            f"{name}: {degenerate} degenerate (zero-area) faces; remove them "
            "(e.g. in MeshLab: Cleaning > Remove Zero Area Faces) and re-export"
        )
    if not mesh.is_winding_consistent:
        raise MeshError(
            f"{name}: inconsistent face winding (neighbouring triangles face opposite "
            "ways); re-orient the faces consistently and re-export"
        )
    if not mesh.is_watertight:
        raise MeshError(
            f"{name}: the surface is not closed (not watertight); a particle must be a "
            "closed solid: fill the holes and re-export"
        )
    if mesh.volume < 0.0:
        warnings.warn(f"{name}: faces point inwards (inside-out); reversed them", stacklevel=2)
        mesh.invert()
    if check_size:
        size = diag
        lo, hi = SIZE_RANGE
        if size > hi or size < lo:
            warnings.warn(
                f"{name}: particle size {size:.3g} m is implausible for SI metres "
                f"(expected {lo:g}-{hi:g} m); if the file is in mm use --scale 1e-3",
                stacklevel=2,
            )
    return mesh


def _unit_normals(tri: np.ndarray) -> np.ndarray:
    """Unit normals n = (b − a) × (c − a) / |…| of triangles (n, 3, 3); 0 for a degenerate one."""
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def ascii_stl(triangles: Any, name: str = "mesh", normals: Any = None) -> str:
    """ASCII STL text of ``triangles`` ((n, 3, 3) vertices [m]), every number at 17
    significant digits (the doubles exactly).

    ``normals`` (n, 3) are the facet normals written; None: the unit normals of the
    vertex order (right-hand rule; ``0 0 0`` for a degenerate triangle). LIGGGHTS
    recomputes normals from the vertices either way.
    """
    tri = np.asarray(triangles, dtype=np.float64).reshape(-1, 3, 3)
    if not np.isfinite(tri).all():
        raise MeshError(f"STL {name}: a vertex is NaN or infinite; fix the geometry that made it")
    nrm = _unit_normals(tri) if normals is None else np.asarray(normals, dtype=np.float64)
    lines = [f"solid {name}"]
    for n, (p, q, s) in zip(nrm, tri, strict=True):
        lines.append(f"  facet normal {n[0]:.17g} {n[1]:.17g} {n[2]:.17g}")
        lines.append("    outer loop")
        for v in (p, q, s):
            lines.append(f"      vertex {v[0]:.17g} {v[1]:.17g} {v[2]:.17g}")
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def write_ascii_stl(mesh: trimesh.Trimesh | Any, path: str | Path, name: str = "drum") -> None:
    """Write ``mesh`` as ASCII STL (the only STL Debian's LIGGGHTS reads), full precision.

    ``mesh`` is a :class:`trimesh.Trimesh` (its ``face_normals`` are written) or
    triangles (n, 3, 3) [m] (normals from the vertex order); see :func:`ascii_stl`.
    """
    if isinstance(mesh, trimesh.Trimesh):
        text = ascii_stl(mesh.triangles, name, mesh.face_normals)
    else:
        text = ascii_stl(mesh, name)
    Path(path).write_text(text, encoding="utf-8")
