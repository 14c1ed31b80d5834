"""``[charge] law`` in the drum deck: ``law fresh_area`` only for that law, run.json."""

from __future__ import annotations

import json
import re

from tribodem.deck import deck_context, render_deck, write_run_dir


def _tribo_line(deck: str) -> str:
    return re.search(r"^fix tribo all tribocharge (.*?)gain_cap \S+$", deck, re.M | re.S).group(1)


def test_law_keyword_only_for_the_fresh_area_law(make_resolved):
    files = ["particles/a.spheres"]
    default = render_deck(deck_context(make_resolved(), files))
    collision = render_deck(deck_context(make_resolved(overrides=["charge.law=collision"]), files))
    # one wall mesh as the collision law's (the fresh-area law's default separate end caps:
    # tests/deck/test_render_end_caps.py)
    fresh_case = make_resolved(overrides=["charge.law=fresh_area", "drum.end_caps=merged"])
    fresh = render_deck(deck_context(fresh_case, files))
    assert collision == default
    assert " law " not in _tribo_line(default)
    line = _tribo_line(fresh)
    assert "    law fresh_area &\n" in line
    assert "stiffness_correction impact &\n" in line
    assert "fix m6 all property/global youngsModulusOriginal peratomtype " in fresh
    assert fresh.replace("    law fresh_area &\n", "") == default  # nothing else changes


def test_fresh_area_passes_the_real_moduli_at_stiffness_scale_1(make_resolved):
    res = make_resolved(overrides=["run.stiffness_scale=1.0", "charge.law=fresh_area"])
    deck = render_deck(deck_context(res, ["particles/a.spheres"]))
    line = _tribo_line(deck)
    assert "law fresh_area" in line and "stiffness_correction impact &\n" in line
    # the real moduli [Pa] of fix tribocharge's correction (= the simulated ones here)
    assert "\nfix m6 all property/global youngsModulusOriginal peratomtype 8700000000.0 " in deck


def test_run_json_records_the_law(make_resolved, tmp_path):
    for law in ("collision", "fresh_area"):
        run = tmp_path / law
        write_run_dir(make_resolved(overrides=[f"charge.law={law}"]), run)
        charge = json.loads((run / "run.json").read_text())["charge"]
        assert charge["law"] == law and charge["stiffness_correction"] == "impact"
