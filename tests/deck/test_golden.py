"""The rendered deck of a fixed case against a golden file (numbers to rel 1e-9).

Regenerate after an intended template change with
``TRIBODEM_REGEN_GOLDEN=1 pytest tests/deck/test_golden.py`` and review the diff.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest
import trimesh

from tribodem.case import loads_case, resolve_case
from tribodem.deck import deck_context, render_deck

GOLDEN = Path(__file__).parent / "data" / "golden_two_kinds.in"
"""The deck with ``[drum] motion = "surface"``; ``motion = "rotate"`` has its own golden file."""
GOLDENS = {"surface": GOLDEN, "rotate": GOLDEN.with_name("golden_two_kinds_rotate.in")}
EPSILON = 1e-9
"""Relative tolerance on numbers: the geometry passes through mass properties and trimesh."""
_NUM = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _render(tmp_path: Path, motion: str = "surface") -> str:
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    mesh.apply_scale((1.2e-4, 1.0e-4, 0.8e-4))
    mesh.export(tmp_path / "ellipsoid.stl")
    text = f"""[case]
name = "golden"
seed = 7
[[particles]]
name = "a"
shape = "ellipsoid.stl"
count = 10
spheres = 1
[[particles]]
name = "b"
shape = "ellipsoid.stl"
scale = 0.8
count = 4
spheres = 1
restitution = 0.8
work_function = 4.6
[drum]
motion = "{motion}"
[run]
stiffness_scale = 1e-3
duration = 0.5
timestep = 1e-6
vtk = true
"""
    res = resolve_case(loads_case(text, source="golden.toml", base_dir=tmp_path))
    deck = render_deck(deck_context(res, ["particles/a.spheres", "particles/b.spheres"]))
    return re.sub(r"rendered by tribodem \S+", "rendered by tribodem VERSION", deck)


@pytest.mark.parametrize("motion", sorted(GOLDENS))
def test_rendered_deck_matches_the_golden_file(tmp_path, motion):
    deck = _render(tmp_path, motion)
    if os.environ.get("TRIBODEM_REGEN_GOLDEN"):
        GOLDENS[motion].write_text(deck)
    golden = GOLDENS[motion].read_text()
    got, want = deck.splitlines(), golden.splitlines()
    assert len(got) == len(want)
    for i, (a, b) in enumerate(zip(got, want, strict=True), 1):
        assert _NUM.sub("#", a) == _NUM.sub("#", b), f"line {i}"
        for x, y in zip(_NUM.findall(a), _NUM.findall(b), strict=True):
            assert float(x) == pytest.approx(float(y), rel=EPSILON, abs=1e-300), f"line {i}"
