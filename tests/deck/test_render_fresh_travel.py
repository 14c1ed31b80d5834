"""``[charge] fresh_travel`` in the drum deck: ``fresh_travel footprint`` only for that rule
(path decks are byte-identical to decks without the key), and in run.json."""

from __future__ import annotations

import json
import re

from tribodem.deck import deck_context, render_deck, write_run_dir

FILES = ["particles/a.spheres"]


def _tribo_line(deck: str) -> str:
    return re.search(r"^fix tribo all tribocharge (.*?)gain_cap \S+$", deck, re.M | re.S).group(1)


def test_keyword_only_for_the_footprint_rule(make_resolved):
    fresh = ["charge.law=fresh_area"]
    plain = render_deck(deck_context(make_resolved(overrides=fresh), FILES))
    path = render_deck(
        deck_context(make_resolved(overrides=[*fresh, "charge.fresh_travel=path"]), FILES)
    )
    foot = render_deck(
        deck_context(make_resolved(overrides=[*fresh, "charge.fresh_travel=footprint"]), FILES)
    )
    assert path == plain
    assert "fresh_travel" not in plain
    line = _tribo_line(foot)
    assert "    law fresh_area &\n    fresh_travel footprint &\n" in line
    assert foot.replace("    fresh_travel footprint &\n", "") == plain  # nothing else changes


def test_run_json_records_the_rule(make_resolved, tmp_path):
    for rule in ("path", "footprint"):
        run = tmp_path / rule
        res = make_resolved(overrides=["charge.law=fresh_area", f"charge.fresh_travel={rule}"])
        write_run_dir(res, run)
        assert json.loads((run / "run.json").read_text())["charge"]["fresh_travel"] == rule
