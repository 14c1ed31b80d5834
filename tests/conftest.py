"""Shared fixtures: seeded generators and small analytic meshes (SI units).

Every test gets its own sphere-tree cache (``$TRIBODEM_CACHE`` under its ``tmp_path``), so no
test reads or writes the user's ``~/.cache/tribodem`` or sees another test's fits.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh


@pytest.fixture(autouse=True)
def _own_cache(tmp_path, monkeypatch):
    """Point ``$TRIBODEM_CACHE`` at a fresh folder of this test."""
    monkeypatch.setenv("TRIBODEM_CACHE", str(tmp_path / "tribodem-cache"))


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


@pytest.fixture
def write_mesh(tmp_path):
    """Write a trimesh to ``tmp_path/name`` and return the path."""

    def _write(mesh: trimesh.Trimesh, name: str = "particle.stl"):
        path = tmp_path / name
        mesh.export(path)
        return path

    return _write
