"""Mesh input: each kind of bad mesh gives one clear MeshError (or a repair warning)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from tribodem.errors import MeshError
from tribodem.mesh.io import load_mesh, write_ascii_stl


def _box(size=2e-4) -> trimesh.Trimesh:
    return trimesh.creation.box((size, 1.5 * size, 2 * size))


@pytest.mark.parametrize("suffix", ["stl", "obj", "ply"])
def test_formats_load_same_volume(tmp_path, suffix):
    mesh = trimesh.creation.icosphere(3).apply_scale(2e-4)
    path = tmp_path / f"p.{suffix}"
    mesh.export(path)
    loaded = load_mesh(path)
    assert loaded.is_watertight
    # trimesh writes OBJ coordinates to 8 decimal places (1e-8 m on a 2e-4 m sphere: 5e-5
    # of a coordinate, up to ~1.5e-4 of the volume); STL float32 and PLY keep ~1e-7
    rel = 2e-4 if suffix == "obj" else 1e-6
    assert loaded.volume == pytest.approx(mesh.volume, rel=rel, abs=0)


def test_ascii_and_binary_stl(tmp_path):
    mesh = _box()
    write_ascii_stl(mesh, tmp_path / "a.stl")
    mesh.export(tmp_path / "b.stl")  # trimesh writes binary STL
    assert (tmp_path / "a.stl").read_text().startswith("solid")
    va, vb = load_mesh(tmp_path / "a.stl").volume, load_mesh(tmp_path / "b.stl").volume
    assert va == pytest.approx(mesh.volume, rel=1e-12, abs=0)
    assert vb == pytest.approx(mesh.volume, rel=1e-6, abs=0)  # binary STL is float32


def test_scale_converts_mm(tmp_path):
    mesh = _box(0.2)  # a file written in mm
    mesh.export(tmp_path / "mm.stl")
    loaded = load_mesh(tmp_path / "mm.stl", scale=1e-3)
    assert loaded.volume == pytest.approx(mesh.volume * 1e-9, rel=1e-6, abs=0)


def test_missing_file(tmp_path):
    with pytest.raises(MeshError, match="no such file"):
        load_mesh(tmp_path / "nope.stl")


def test_empty_file(tmp_path):
    (tmp_path / "e.stl").write_bytes(b"")
    with pytest.raises(MeshError, match="empty"):
        load_mesh(tmp_path / "e.stl")


def test_unreadable_file(tmp_path):
    (tmp_path / "g.ply").write_bytes(b"ply\nformat garbage\n\x00\x01\x02")
    with pytest.raises(MeshError, match=r"cannot be read|no triangles"):
        load_mesh(tmp_path / "g.ply")


def test_unsupported_suffix(tmp_path):
    (tmp_path / "p.step").write_text("x")
    with pytest.raises(MeshError, match="unsupported file type"):
        load_mesh(tmp_path / "p.step")


def test_nan_coordinates(tmp_path):
    path = tmp_path / "nan.stl"
    write_ascii_stl(_box(), path)
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        if "vertex" in line:
            parts = line.split()
            lines[i] = f"      vertex nan {parts[-2]} {parts[-1]}"
            break
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(MeshError, match="NaN or infinite"):
        load_mesh(path)


def test_degenerate_faces(tmp_path):
    box = _box()
    v = np.vstack([box.vertices, box.vertices[:1]])  # a zero-area sliver
    f = np.vstack([box.faces, [[0, 0, len(v) - 1]]])
    path = tmp_path / "deg.stl"
    write_ascii_stl(trimesh.Trimesh(v, f, process=False), path)
    with pytest.raises(MeshError, match="degenerate"):
        load_mesh(path)


def test_not_watertight(tmp_path):
    box = _box()
    path = tmp_path / "open.stl"
    write_ascii_stl(trimesh.Trimesh(box.vertices, box.faces[1:], process=False), path)
    with pytest.raises(MeshError, match="not watertight"):
        load_mesh(path)


def test_inconsistent_winding(tmp_path):
    box = _box()
    faces = box.faces.copy()
    faces[0] = faces[0][::-1]
    path = tmp_path / "wind.obj"
    trimesh.Trimesh(box.vertices, faces, process=False).export(path)
    with pytest.raises(MeshError, match="inconsistent face winding"):
        load_mesh(path)


def test_inside_out_is_repaired_with_warning(tmp_path):
    box = _box()
    box.invert()
    path = tmp_path / "inv.obj"
    box.export(path)
    with pytest.warns(UserWarning, match="inside-out"):
        mesh = load_mesh(path)
    assert mesh.volume == pytest.approx(-box.volume, rel=1e-9, abs=0) and mesh.volume > 0


@pytest.mark.parametrize("size", [0.05, 1e-7])
def test_implausible_size_warns_about_scale(tmp_path, size):
    path = tmp_path / "big.obj"
    trimesh.creation.box((size, size, size)).export(path)
    with pytest.warns(UserWarning, match="--scale"):
        load_mesh(path)
