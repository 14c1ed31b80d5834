"""The package's one ASCII STL writer, :func:`tribodem.mesh.io.write_ascii_stl`."""

from __future__ import annotations

import numpy as np
import pytest

from tribodem.errors import MeshError
from tribodem.impact.liggghts import plate_stl
from tribodem.mesh import drum as drum_module
from tribodem.mesh.drum import make_drum
from tribodem.mesh.io import ascii_stl, load_mesh, write_ascii_stl


def _reference_drum_stl(mesh, name: str = "drum") -> bytes:
    """The drum STL as the drum's own writer wrote it before the writers were merged
    (transcribed layout: two-space facets, 17 significant digits, trimesh's normals)."""
    out = [f"solid {name}"]
    for n, tri in zip(mesh.face_normals, mesh.triangles, strict=True):
        out.append("  facet normal " + " ".join(f"{x:.17g}" for x in n))
        out.append("    outer loop")
        out += ["      vertex " + " ".join(f"{x:.17g}" for x in v) for v in tri]
        out += ["    endloop", "  endfacet"]
    out.append(f"endsolid {name}")
    return ("\n".join(out) + "\n").encode("ascii")


def test_drum_stl_is_byte_identical(tmp_path):
    drum = make_drum(3e-3, 5e-3, 504)
    path = tmp_path / "drum.stl"
    write_ascii_stl(drum.mesh, path)
    data = path.read_bytes()
    assert data == _reference_drum_stl(drum.mesh)
    assert data.count(b"facet normal") == 504
    assert drum_module.write_ascii_stl is write_ascii_stl  # one writer, re-exported


def test_triangles_get_right_hand_unit_normals_and_exact_vertices(tmp_path):
    tri = np.array(
        [
            [[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [0.0, 2e-3, 0.0]],  # +z
            [[0.0, 0.0, 0.0], [0.0, 0.0, 3e-3], [0.0, 1e-3, 0.0]],  # -x
            [[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [2e-3, 0.0, 0.0]],  # degenerate
        ]
    )
    text = ascii_stl(tri, name="t")
    normals = [line.split()[2:] for line in text.splitlines() if "facet normal" in line]
    assert normals == [["0", "0", "1"], ["-1", "0", "0"], ["0", "0", "0"]]
    vertices = [line.split()[1:] for line in text.splitlines() if "vertex" in line]
    assert np.array(vertices, dtype=float).tolist() == tri.reshape(-1, 3).tolist()
    assert text.startswith("solid t\n") and text.endswith("endsolid t\n")


def test_plate_is_written_by_the_one_writer():
    half = 1.234e-3
    text = plate_stl(half)
    assert text == ascii_stl(
        [
            [(-half, -half, 0), (half, -half, 0), (half, half, 0)],
            [(-half, -half, 0), (half, half, 0), (-half, half, 0)],
        ],
        name="plate",
    )
    assert text.count("facet normal 0 0 1") == 2


def test_non_finite_vertex_is_refused():
    with pytest.raises(MeshError, match="NaN or infinite"):
        ascii_stl([[(0, 0, 0), (1, 0, 0), (0, float("nan"), 0)]], name="x")


def test_written_mesh_loads_back_exactly(tmp_path):
    drum = make_drum(3e-3, 5e-3, 504)
    write_ascii_stl(drum.mesh.triangles, tmp_path / "d.stl")  # triangles: own normals
    back = load_mesh(tmp_path / "d.stl", check_size=False)
    assert back.volume == pytest.approx(drum.volume, rel=1e-14, abs=0)
