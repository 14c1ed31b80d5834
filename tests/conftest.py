"""Shared fixtures: seeded generators and small analytic meshes (SI units)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh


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
