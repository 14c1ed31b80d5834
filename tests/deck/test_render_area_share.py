"""``[charge] area_share`` in the drum deck: ``a_sp_radius`` tables only under "exposed",
their radii the spheres file's doubles, their areas the merged shares summing to A_p
(docs/model.md#area-share-of-a-primary-sphere)."""

from __future__ import annotations

import dataclasses
import json
import re

import numpy as np
import pytest

from tribodem.deck import deck_context, render_deck, write_run_dir
from tribodem.deck.render import a_sp_radius_tables
from tribodem.physics.area_share import area_shares

KINDS = (("a", 6, 4), ("b", 5, 1))
FILES = ["particles/a.spheres", "particles/b.spheres"]
TABLE_RE = re.compile(r"^    a_sp_radius (\d+) (\d+) (.*) &$", re.M)


def _tables(deck: str) -> dict[int, list[tuple[str, str]]]:
    """atom type -> [(radius text, area text)] of every a_sp_radius keyword of the deck."""
    out = {}
    for t, n, rest in TABLE_RE.findall(deck):
        words = rest.split()
        assert len(words) == 2 * int(n)
        out[int(t)] = list(zip(words[::2], words[1::2], strict=True))
    return out


def _spheres_file_radii(path) -> list[str]:
    return [ln.split()[3] for ln in path.read_text().splitlines() if not ln.startswith("#")]


def test_no_table_under_the_equal_rule(make_resolved):
    default = render_deck(deck_context(make_resolved(kinds=KINDS), FILES))
    equal = render_deck(
        deck_context(make_resolved(kinds=KINDS, overrides=["charge.area_share=equal"]), FILES)
    )
    assert equal == default
    assert "a_sp_radius" not in default


def test_exposed_tables_carry_the_shares_and_change_nothing_else(make_resolved):
    res = make_resolved(kinds=KINDS, overrides=["charge.area_share=exposed"])
    deck = render_deck(deck_context(res, FILES))
    default = render_deck(deck_context(make_resolved(kinds=KINDS), FILES))
    assert re.sub(r"^    a_sp_radius .*&\n", "", deck, flags=re.M) == default
    tables = _tables(deck)
    assert sorted(tables) == [1, 2]  # every particle type, not the drum (type 3)
    for k in res.kinds:
        g = k.geometry
        rows = tables[k.atom_type]
        radii = np.array([float(r) for r, _ in rows])
        areas = np.array([float(a) for _, a in rows])
        assert np.all(np.diff(radii) > 0)  # distinct, ascending
        # each sphere finds its radius in the table: the A there is its merged share
        per_sphere = [areas[radii.tolist().index(r)] for r in g.spheres[:, 3]]
        shares = area_shares(g.spheres[:, :3], g.spheres[:, 3], g.descriptors.area)
        assert per_sphere == pytest.approx(g.a_sp_spheres("exposed"), rel=1e-15, abs=0)
        assert sum(per_sphere) == pytest.approx(g.descriptors.area, rel=1e-12, abs=0)
        if len(set(g.spheres[:, 3])) == g.nspheres:  # no merge: the raw shares
            assert per_sphere == pytest.approx(shares, rel=1e-15, abs=0)
    # the single sphere of kind b owns the whole particle area
    [(_, ab)] = tables[2]
    assert float(ab) == pytest.approx(res.kinds[1].geometry.descriptors.area, rel=1e-15, abs=0)
    # the plain a_sp vector stays A_p/N per kind, the wall entry the smallest of them
    a_sp = [float(x) for x in re.search(r" a_sp ([^&]*?) &", deck).group(1).split()]
    equal = [k.geometry.a_sp for k in res.kinds]
    assert a_sp == [*equal, min(equal)]


def test_table_radii_are_the_spheres_file_doubles(make_resolved, tmp_path):
    res = make_resolved(kinds=KINDS, overrides=["charge.area_share=exposed"])
    run = tmp_path / "run"
    deck = write_run_dir(res, run).read_text()
    tables = _tables(deck)
    file_radii = _spheres_file_radii(run / "particles" / "a.spheres")
    table_radii = [r for r, _ in tables[1]]
    # the same text, hence the same double in LIGGGHTS: every sphere has its table entry
    assert set(file_radii) == set(table_radii)
    assert len(table_radii) == len(set(file_radii))
    single = re.search(r"particletemplate/sphere \d+ atom_type 2 .* radius constant (\S+)", deck)
    assert [r for r, _ in tables[2]] == [single.group(1)]
    assert json.loads((run / "run.json").read_text())["charge"]["area_share"] == "exposed"


def test_equal_radii_are_merged_into_one_entry(make_resolved):
    """Spheres LIGGGHTS cannot tell apart (one radius) get the mean of their shares."""
    res = make_resolved(kinds=KINDS, overrides=["charge.area_share=exposed"])
    k = res.kinds[0]
    spheres = k.geometry.spheres.copy()
    spheres[:, 3] = spheres[0, 3]  # all four of one radius, the centres as fitted
    geom = dataclasses.replace(k.geometry, spheres=spheres)
    res = dataclasses.replace(res, kinds=(dataclasses.replace(k, geometry=geom), *res.kinds[1:]))
    (table, _) = a_sp_radius_tables(res)
    assert table["atom_type"] == 1 and table["count"] == 1
    r, a = table["table"]
    assert r == spheres[0, 3]
    assert a == pytest.approx(geom.descriptors.area / 4, rel=1e-14, abs=0)
    assert geom.a_sp_spheres("exposed") == pytest.approx([a] * 4, rel=1e-15, abs=0)


def test_a_sp_spheres_of_the_equal_rule_is_a_p_over_n(make_resolved):
    g = make_resolved(kinds=KINDS).kinds[0].geometry
    assert g.a_sp_spheres("equal").tolist() == [g.a_sp] * g.nspheres
    assert g.a_sp == pytest.approx(g.descriptors.area / 4, rel=1e-15, abs=0)
    assert g.a_sp_spheres("exposed").min() < g.a_sp  # the shares differ, their mean is A_p/N
