"""The drum deck's simulation box and neighbour skin: one owner for the deck
(:mod:`tribodem.deck.render`), the processor grid's bed model
(:func:`tribodem.deck.grid.case_bed`) and the reference engine's box
(:mod:`tribodem.engine.reference`).

The box is the drum (a cylinder of length L and diameter D about x, centred on the
origin) grown by :data:`BOX_MARGIN` × D on every side; the skin is :data:`SKIN_FACTOR`
times the largest primary-sphere radius.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from tribodem.case.resolve import ResolvedCase

__all__ = ["BOX_MARGIN", "SKIN_FACTOR", "deck_box", "deck_skin", "largest_radius"]

SKIN_FACTOR = 0.5
"""Neighbour skin as a fraction of the largest primary-sphere radius [-]."""
BOX_MARGIN = 0.05
"""Simulation box margin around the drum as a fraction of its diameter [-]."""


def largest_radius(res: ResolvedCase) -> float:
    """The largest primary-sphere radius of all kinds of ``res`` [m]."""
    return max(float(k.geometry.spheres[:, 3].max()) for k in res.kinds)


def deck_box(res: ResolvedCase) -> list[float]:
    """``[xlo, xhi, ylo, yhi, zlo, zhi]`` [m]: the drum grown by BOX_MARGIN × D."""
    drum = res.case.drum
    margin = BOX_MARGIN * drum.diameter
    hx, hr = 0.5 * drum.length + margin, drum.radius + margin
    return [-hx, hx, -hr, hr, -hr, hr]


def deck_skin(res: ResolvedCase) -> float:
    """The neighbour skin of the deck [m]: SKIN_FACTOR × the largest sphere radius."""
    return SKIN_FACTOR * largest_radius(res)
