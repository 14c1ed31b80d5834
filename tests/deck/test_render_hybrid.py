"""``[charge] stiffness_correction = "hybrid"`` in the drum deck: the fix keyword value."""

from __future__ import annotations

import re

from tribodem.deck import deck_context, render_deck


def _tribo_line(deck: str) -> str:
    return re.search(r"^fix tribo all tribocharge (.*?)gain_cap \S+$", deck, re.M | re.S).group(1)


def test_hybrid_renders_as_the_fix_mode_with_the_real_moduli(make_resolved):
    impact = render_deck(deck_context(make_resolved(), ["particles/a.spheres"]))
    hybrid = render_deck(
        deck_context(
            make_resolved(overrides=["charge.stiffness_correction=hybrid"]),
            ["particles/a.spheres"],
        )
    )
    assert "    stiffness_correction impact &\n" in _tribo_line(impact)
    assert "    stiffness_correction hybrid &\n" in _tribo_line(hybrid)
    assert "fix m6 all property/global youngsModulusOriginal peratomtype " in hybrid
    # nothing else changes
    assert hybrid.replace("stiffness_correction hybrid", "stiffness_correction impact") == impact
