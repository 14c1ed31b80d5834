"""``[charge] rolling_renewal`` in the drum deck: rendered only when > 0."""

from __future__ import annotations

import re

from tribodem.deck import deck_context, render_deck


def _tribo_line(deck: str) -> str:
    return re.search(r"^fix tribo all tribocharge (.*?)gain_cap \S+$", deck, re.M | re.S).group(1)


def test_renewal_keyword_and_thermo_columns_only_when_on(make_resolved):
    off = render_deck(deck_context(make_resolved(), ["particles/a.spheres"]))
    on = render_deck(
        deck_context(
            make_resolved(overrides=["charge.rolling_renewal=1.5"]), ["particles/a.spheres"]
        )
    )
    assert "rolling_renewal" not in off and "f_tribo[8]" not in off
    assert "    rolling_renewal 1.5 &\n" in _tribo_line(on)
    thermo = re.findall(r"^thermo_style custom step time .*$", on, re.M)[-1]
    assert thermo.endswith("f_tribo[6] f_tribo[8] f_tribo[9] v_tcharge")
    # nothing else changes
    strip = on.replace("    rolling_renewal 1.5 &\n", "").replace(" f_tribo[8] f_tribo[9]", "")
    assert strip == off


def test_run_json_records_the_renewal_factor(make_resolved, tmp_path):
    import json

    from tribodem.deck import write_run_dir

    for factor in (0.0, 2.5):
        run = tmp_path / f"run{factor}"
        res = make_resolved(overrides=[f"charge.rolling_renewal={factor}"])
        write_run_dir(res, run)
        assert json.loads((run / "run.json").read_text())["charge"]["rolling_renewal"] == factor
