"""Deck fixtures: small resolved cases built from an analytic mesh (SI units)."""

from __future__ import annotations

import pytest
import trimesh

from tribodem.case import loads_case, resolve_case


@pytest.fixture
def particle_stl(tmp_path):
    """An ellipsoid of semi-axes 120, 100, 80 µm (icosphere, 320 faces), as STL."""
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale((1.2e-4, 1.0e-4, 0.8e-4))
    path = tmp_path / "ellipsoid.stl"
    mesh.export(path)
    return path


def case_text(stl, kinds=(("a", 12, 1),), run: str = "") -> str:
    """Case TOML with one [[particles]] per (name, count, spheres) and fast settings."""
    parts = "".join(
        f'[[particles]]\nname = "{n}"\nshape = "{stl}"\ncount = {c}\nspheres = {s}\n'
        f'sphere_fit = "cover"\nsphere_seeds = 300\n'
        for n, c, s in kinds
    )
    return f"""[case]
name = "deck-test"
seed = 3
{parts}
[run]
stiffness_scale = 1e-3
duration = 0.01
dump_interval = 0.005
restart_interval = 0.005
{run}
"""


@pytest.fixture
def make_resolved(particle_stl, tmp_path):
    """Resolve a case built by :func:`case_text` (sphere trees use a per-test cache)."""

    def _make(kinds=(("a", 12, 1),), run: str = "", overrides=()):
        case = loads_case(
            case_text(particle_stl, kinds, run),
            source="deck-test.toml",
            base_dir=tmp_path,
            overrides=overrides,
        )
        return resolve_case(case)

    return _make
