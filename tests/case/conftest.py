"""Case-file fixtures: a small ellipsoid mesh and a minimal valid case text (SI units)."""

from __future__ import annotations

import pytest
import trimesh

ELLIPSOID_AXES = (1.2e-4, 1.0e-4, 0.8e-4)
"""Semi-axes of the test particle [m]."""


@pytest.fixture
def ellipsoid_axes():
    """Semi-axes of the test particle [m]."""
    return ELLIPSOID_AXES


@pytest.fixture
def particle_stl(tmp_path):
    """An ellipsoid (icosphere, 320 faces) with semi-axes ELLIPSOID_AXES, as STL."""
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale(ELLIPSOID_AXES)
    path = tmp_path / "ellipsoid.stl"
    mesh.export(path)
    return path


@pytest.fixture
def case_text(particle_stl):
    """A minimal valid case referring to ``particle_stl`` by a relative path."""

    def _text(extra: str = "", particles: str = "") -> str:
        return f"""
[case]
name = "t"
[particles]
shape = "{particle_stl.name}"
count = 20
spheres = 1
{particles}
[run]
stiffness_scale = 1e-3
{extra}
"""

    return _text


@pytest.fixture
def write_case(tmp_path, case_text):
    """Write a case file next to the particle mesh and return its path."""

    def _write(text: str | None = None, name: str = "case.toml", **kw) -> object:
        path = tmp_path / name
        path.write_text(case_text(**kw) if text is None else text)
        return path

    return _write
