"""``[drum] motion`` in the drum deck: ``fix move/mesh rotate`` or ``surface_ang_vel``."""

from __future__ import annotations

import math
import re

import pytest

from tribodem.deck import deck_context, render_deck
from tribodem.errors import CaseError

MESH = "fix drum all mesh/surface file drum.stl type 2"
WALLS = "fix walls all wall/gran model hertz tangential history mesh n_meshes 1 meshes drum"


def _deck(make_resolved, *overrides: str) -> str:
    return render_deck(
        deck_context(make_resolved(overrides=list(overrides)), ["particles/a.spheres"])
    )


def _sections(deck: str) -> tuple[str, str, str]:
    """Settling phase, start of the rotation (after ``label settled``), resume section."""
    settle, rest = deck.split("label settled\n")
    start, resume = rest.split("label resume\n")
    return settle, start, resume


def test_rotate_declares_move_mesh_after_the_walls_from_the_charge_start(make_resolved):
    deck = _deck(make_resolved, "drum.rpm=24")
    settle, start, resume = _sections(deck)
    turn = "fix turn all move/mesh mesh drum rotate origin 0 0 0 axis 1 0 0 period 2.5"
    assert turn not in settle and f"{MESH}\n" in settle  # the bed settles in a drum at rest
    for part in (start, resume):
        # LIGGGHTS 3.8: the move/mesh follows the mesh and its wall/gran (a restart restores
        # its time, so the resumed mesh continues at the angle it had)
        assert f"{MESH}\n{WALLS}\n{turn}\n" in part
    assert "surface_ang_vel" not in deck
    assert deck.count("move/mesh") == 2


def test_surface_keeps_the_static_mesh_with_a_surface_velocity(make_resolved):
    surface = _deck(make_resolved, "drum.motion=surface")
    rotate = _deck(make_resolved, "drum.motion=rotate")
    omega = 2.0 * math.pi * 30.0 / 60.0
    spin = f"{MESH} surface_ang_vel origin 0 0 0 axis 1 0 0 omega {omega!r}"
    _settle, start, resume = _sections(surface)
    for part in (start, resume):
        assert f"{spin}\n{WALLS}\n" in part
    assert "move/mesh" not in surface
    # fix tribocharge gets the same spin (W, axis) as its keyword mesh_spin
    mesh_spin = f"    mesh_spin drum {omega!r} 1 0 0 &\n"
    assert surface.count(mesh_spin) == 1 and "mesh_spin" not in rotate
    # the two decks differ in the wall lines and that keyword only
    turn = re.compile(r"^fix turn all move/mesh .*\n", re.M)
    assert turn.sub("", rotate) == surface.replace(spin, MESH).replace(mesh_spin, "")


def test_a_drum_at_rest_has_neither_motion(make_resolved):
    deck = _deck(make_resolved, "drum.rpm=0")
    assert "move/mesh" not in deck and "surface_ang_vel" not in deck


def test_unknown_motion_is_refused_with_the_choices(make_resolved):
    with pytest.raises(CaseError, match=r"\[drum\].*motion.*'rotate', 'surface'"):
        make_resolved(overrides=["drum.motion=spin"])


def test_default_motion_is_rotate(make_resolved):
    assert make_resolved().case.drum.motion == "rotate"


def test_the_cost_estimate_charges_the_turning_mesh(make_resolved):
    from tribodem.deck.cost import ATOM_COST, ROTATING_MESH_FACTOR, STEP_OVERHEAD, estimate_seconds

    rot, srf = make_resolved(), make_resolved(overrides=["drum.motion=surface"])
    per_step = STEP_OVERHEAD + ATOM_COST * rot.natoms
    extra = (ROTATING_MESH_FACTOR - 1.0) * rot.rotate_steps * per_step
    assert estimate_seconds(rot) - estimate_seconds(srf) == pytest.approx(extra, rel=1e-12, abs=0)
    assert ROTATING_MESH_FACTOR > 1.0
