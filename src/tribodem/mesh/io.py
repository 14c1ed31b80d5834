"""Reading particle meshes (STL ASCII/binary, OBJ, PLY) with validation.

Every problem a user can fix raises :class:`~tribodem.errors.MeshError` with
one line naming the file, what is wrong and what to do; repairs that cannot
change the shape (an inside-out mesh) are made with a warning.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import trimesh

from tribodem.errors import MeshError

__all__ = ["SIZE_RANGE", "load_mesh", "validate_mesh"]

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
