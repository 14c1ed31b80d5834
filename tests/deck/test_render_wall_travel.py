"""``[charge] wall_travel`` in the drum deck, run.json and the reference scene
(docs/model.md#travel-over-the-wall): ``wall_travel either`` only for "either", with
``mesh_rotation drum ω 1 0 0`` when the drum turns by ``fix move/mesh`` (motion rotate),
from the same ω as that fix's period; nothing else changes."""

from __future__ import annotations

import json
import math
import re

import pytest

from tribodem.deck import deck_context, render_deck, write_run_dir
from tribodem.refdem.case_scene import scene_from_case

FILES = ["particles/a.spheres", "particles/b.spheres"]
KINDS = (("a", 12, 1), ("b", 6, 4))
FRESH = ["charge.law=fresh_area"]


def _deck(make_resolved, *overrides: str) -> str:
    return render_deck(deck_context(make_resolved(KINDS, overrides=[*FRESH, *overrides]), FILES))


@pytest.mark.parametrize("motion", ["rotate", "surface"])
def test_keyword_only_for_either(make_resolved, motion):
    m = f"drum.motion={motion}"
    default = _deck(make_resolved, m)
    sphere = _deck(make_resolved, m, "charge.wall_travel=sphere")
    either = _deck(make_resolved, m, "charge.wall_travel=either")
    assert sphere == default
    assert "wall_travel" not in default and "mesh_rotation" not in default
    extra = "    wall_travel either &\n"
    if motion == "rotate":
        turn = re.search(
            r"^fix turn all move/mesh mesh drum rotate origin 0 0 0 axis 1 0 0 "
            r"period (\S+)$",
            either,
            re.M,
        )
        assert turn is not None
        # one per wall mesh: the cylinder and the end caps (end_caps auto: separate)
        rot = list(re.finditer(r"^    mesh_rotation (\S+) (\S+) 1 0 0 &\n", either, re.M))
        assert [r.group(1) for r in rot] == ["drum", "caps"]
        for r in rot:
            w = float(r.group(2))
            assert w == pytest.approx(2.0 * math.pi / float(turn.group(1)), rel=1e-12)
            extra += r.group(0)
    else:
        assert "mesh_rotation" not in either
        assert re.search(r"^    mesh_spin drum \S+ 1 0 0 &\n", either, re.M)
    assert re.search(r"^    law fresh_area &\n(?:.*\n)*?" + re.escape(extra), either, re.M)
    assert either.replace(extra, "") == default  # nothing else changes


def test_a_drum_at_rest_has_no_rotation(make_resolved):
    either = _deck(make_resolved, "drum.rpm=0", "charge.wall_travel=either")
    assert "wall_travel either" in either
    assert "move/mesh" not in either and "mesh_rotation" not in either


def test_run_json_and_the_reference_scene_record_it(make_resolved, tmp_path):
    for rule in ("sphere", "either"):
        res = make_resolved(overrides=[*FRESH, f"charge.wall_travel={rule}"])
        run = tmp_path / rule
        write_run_dir(res, run)
        assert json.loads((run / "run.json").read_text())["charge"]["wall_travel"] == rule
        model = scene_from_case(res).charge
        assert model is not None and model.wall_travel == rule
