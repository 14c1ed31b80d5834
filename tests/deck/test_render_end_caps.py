"""``[drum] end_caps`` in the drum deck and run.json (docs/model.md#corners-of-a-mesh).

"separate": the cylinder (mesh ``drum``, ``drum_wall.stl``) and both end caps (mesh
``caps``, ``drum_caps.stl``), each its own fix mesh/surface, both in fix wall/gran and fix
tribocharge, both turned (move/mesh rotate) or both spinning (surface_ang_vel, mesh_spin).
"merged", and the collision law's "auto": the deck rendered before the key existed, byte
for byte (``tests/deck/data/before_end_caps_*.in``: ``cases/quick.toml`` rendered by the
code before this change; regenerate only if quick.toml changes, with the code of a commit
before end_caps and the overrides named below).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from tribodem.case import load_case, resolve_case
from tribodem.deck import deck_context, render_deck, write_run_dir

CASES = Path(__file__).resolve().parents[2] / "cases"
DATA = Path(__file__).parent / "data"
FILES = ["particles/a.spheres"]
FRESH = ["charge.law=fresh_area"]
BEFORE = {
    "before_end_caps_fresh_rotate.in": [*FRESH, "charge.wall_travel=either"],
    "before_end_caps_fresh_surface.in": [
        *FRESH,
        "charge.wall_travel=either",
        "drum.motion=surface",
    ],
    "before_end_caps_collision_renewal.in": ["charge.rolling_renewal=2"],
}
"""Stored deck -> the overrides of cases/quick.toml it was rendered with."""


def _quick(*overrides: str) -> str:
    res = resolve_case(load_case(CASES / "quick.toml", overrides=list(overrides)))
    files = [f"particles/{k.kind.name}.spheres" for k in res.kinds]
    return render_deck(deck_context(res, files))


def _deck(make_resolved, *overrides: str) -> str:
    return render_deck(deck_context(make_resolved(overrides=list(overrides)), FILES))


@pytest.mark.parametrize("name", sorted(BEFORE))
def test_merged_is_the_deck_before_the_key(name):
    before = (DATA / name).read_text()
    assert _quick(*BEFORE[name], "drum.end_caps=merged") == before
    if "collision" in name:  # the collision law's auto is merged
        assert _quick(*BEFORE[name]) == before
        assert _quick(*BEFORE[name], "drum.end_caps=auto") == before


def test_auto_is_separate_under_the_fresh_area_law(make_resolved):
    assert _deck(make_resolved, *FRESH) == _deck(make_resolved, *FRESH, "drum.end_caps=separate")
    assert _deck(make_resolved) == _deck(make_resolved, "drum.end_caps=merged")
    assert "caps" not in _deck(make_resolved)


MESHES = [
    "fix drum all mesh/surface file drum_wall.stl type 2{spin}",
    "fix caps all mesh/surface file drum_caps.stl type 2{spin}",
    "fix walls all wall/gran model hertz tangential history mesh n_meshes 2 meshes drum caps",
]


def _lines(deck: str, start: str) -> list[str]:
    return [ln for ln in deck.splitlines() if ln.startswith(start)]


@pytest.mark.parametrize("law", ["fresh_area", "collision"])
def test_separate_rotate(make_resolved, law):
    deck = _deck(
        make_resolved,
        f"charge.law={law}",
        "drum.end_caps=separate",
        *(["charge.wall_travel=either"] if law == "fresh_area" else []),
    )
    static = [m.format(spin="") for m in MESHES]
    # settle (static), start of rotation and resume: both meshes each time
    for i in range(3):
        assert _lines(deck, "fix drum ")[i] == static[0]
        assert _lines(deck, "fix caps ")[i] == static[1]
    assert _lines(deck, "fix walls ") == [static[2]] * 3
    assert "unfix walls\nunfix drum\nunfix caps\n" in deck
    period = 60.0 / 30.0
    turn = "all move/mesh mesh {} rotate origin 0 0 0 axis 1 0 0 period " + repr(period)
    want = [f"fix turn {turn.format('drum')}", f"fix turn_caps {turn.format('caps')}"]
    assert _lines(deck, "fix turn") == want * 2  # start of rotation, resume
    assert "    n_meshes 2 meshes drum caps wall_work_function 4.7 4.7 &\n" in deck
    assert "mesh_spin" not in deck
    rot = re.findall(r"^    mesh_rotation (\S+) (\S+) 1 0 0 &$", deck, re.M)
    if law == "fresh_area":
        assert [r[0] for r in rot] == ["drum", "caps"]
        assert all(float(r[1]) == pytest.approx(2 * math.pi / period, rel=1e-15) for r in rot)
    else:
        assert rot == []


def test_separate_surface(make_resolved):
    deck = _deck(make_resolved, *FRESH, "drum.motion=surface")
    omega = repr(2.0 * math.pi * 30.0 / 60.0)
    spin = f" surface_ang_vel origin 0 0 0 axis 1 0 0 omega {omega}"
    assert (
        _lines(deck, "fix drum ") == [MESHES[0].format(spin="")] + [MESHES[0].format(spin=spin)] * 2
    )
    assert (
        _lines(deck, "fix caps ") == [MESHES[1].format(spin="")] + [MESHES[1].format(spin=spin)] * 2
    )
    assert "move/mesh" not in deck and "mesh_rotation" not in deck
    assert re.findall(r"^    mesh_spin .*&$", deck, re.M) == [
        f"    mesh_spin drum {omega} 1 0 0 &",
        f"    mesh_spin caps {omega} 1 0 0 &",
    ]


def test_run_dir_writes_the_parts_and_records_them(make_resolved, tmp_path):
    for caps in ("separate", "merged"):
        run = tmp_path / caps
        write_run_dir(make_resolved(overrides=[*FRESH, f"drum.end_caps={caps}"]), run)
        info = json.loads((run / "run.json").read_text())
        whole = trimesh.load(run / "drum.stl")
        assert len(whole.faces) == 504  # drum.stl is always the whole drum
        assert info["drum"]["end_caps"] == caps
        if caps == "merged":
            assert info["drum"]["meshes"] == {"drum": "drum.stl"}
            assert not (run / "drum_wall.stl").exists()
            continue
        assert info["drum"]["meshes"] == {"drum": "drum_wall.stl", "caps": "drum_caps.stl"}
        wall, ends = trimesh.load(run / "drum_wall.stl"), trimesh.load(run / "drum_caps.stl")
        assert (len(wall.faces), len(ends.faces)) == (252, 252)
        assert np.allclose(np.abs(ends.vertices[:, 0]), 2.5e-3, rtol=0, atol=1e-12)
        assert "drum_wall.stl" in info["written"]["files"] or any(
            "drum_wall.stl" in str(v) for v in info["written"].values()
        )
