"""``[charge] rolling_renewal`` in the drum deck: rendered only when > 0."""

from __future__ import annotations

import re

from tribodem.deck import deck_context, render_deck
from tribodem.tribo_columns import drum_thermo_keywords


def _tribo_line(deck: str) -> str:
    return re.search(r"^fix tribo all tribocharge (.*?)gain_cap \S+$", deck, re.M | re.S).group(1)


def test_renewal_keyword_and_thermo_columns_only_when_on(make_resolved):
    off = render_deck(deck_context(make_resolved(), ["particles/a.spheres"]))
    on = render_deck(
        deck_context(
            make_resolved(overrides=["charge.rolling_renewal=1.5"]), ["particles/a.spheres"]
        )
    )
    # the renewal counts are f_tribo[7], f_tribo[8] whatever the number of meshes
    assert "rolling_renewal" not in off and "f_tribo[7]" not in off and "f_tribo[8]" not in off
    assert "    rolling_renewal 1.5 &\n" in _tribo_line(on)
    thermo = re.findall(r"^thermo_style custom step time .*$", on, re.M)[-1]
    assert thermo.endswith("f_tribo[6] f_tribo[7] f_tribo[8] v_tcharge")
    assert thermo.split()[2:] == drum_thermo_keywords(renewal=True)
    # nothing else changes
    strip = on.replace("    rolling_renewal 1.5 &\n", "").replace(" f_tribo[7] f_tribo[8]", "")
    assert strip == off


def test_run_json_names_the_thermo_and_dump_columns(make_resolved, tmp_path):
    import json

    from tribodem.deck import write_run_dir

    for factor, renewals in ((0.0, {}), (1.0, {"wall_renewals": 7, "pair_renewals": 8})):
        run = tmp_path / f"cols{factor}"
        write_run_dir(make_resolved(overrides=[f"charge.rolling_renewal={factor}"]), run)
        man = json.loads((run / "run.json").read_text())
        expected = {"wall_charge": 1, "particle_charge": 2, "wall_collisions": 3}
        expected |= {"pair_collisions": 4, "max_gain": 5, "overshoots": 6, **renewals}
        cols = man["thermo_columns"]
        assert {k: v for k, v in cols.items() if v.startswith("f_")} == {
            k: f"f_tribo[{i}]" for k, i in expected.items()
        }
        assert cols["time"] == "time" and cols["charge_time"] == "v_tcharge"
        # every named thermo column is one the deck prints
        thermo = re.findall(r"^thermo_style custom (.*)$", (run / "in.tribodem").read_text(), re.M)
        assert set(cols.values()) <= set(thermo[-1].split())
        assert man["dump_columns"] == {
            "charge": "f_tribo[1]",
            "wall_collisions": "f_tribo[2]",
            "pair_collisions": "f_tribo[3]",
        }


def test_run_json_records_the_renewal_factor(make_resolved, tmp_path):
    import json

    from tribodem.deck import write_run_dir

    for factor in (0.0, 2.5):
        run = tmp_path / f"run{factor}"
        res = make_resolved(overrides=[f"charge.rolling_renewal={factor}"])
        write_run_dir(res, run)
        assert json.loads((run / "run.json").read_text())["charge"]["rolling_renewal"] == factor
