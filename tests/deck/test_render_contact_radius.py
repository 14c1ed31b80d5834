"""``[charge] contact_radius`` in the drum deck and the reference scene: ``contact_radius
rho_1 ... rho_T`` only for "particle" (each kind's D_v/2, the drum's 0), the same radii in
``scene_from_case`` (docs/model.md#contact-radius-of-the-fresh-area-law)."""

from __future__ import annotations

import json
import re

from tribodem.deck import deck_context, render_deck, write_run_dir
from tribodem.deck.render import contact_radii, num
from tribodem.refdem.case_scene import scene_from_case

FILES = ["particles/a.spheres", "particles/b.spheres"]
KINDS = (("a", 12, 1), ("b", 6, 4))
FRESH = ["charge.law=fresh_area"]


def test_keyword_only_for_the_particle_radius(make_resolved):
    default = render_deck(deck_context(make_resolved(KINDS, overrides=FRESH), FILES))
    sphere = render_deck(
        deck_context(
            make_resolved(KINDS, overrides=[*FRESH, "charge.contact_radius=sphere"]), FILES
        )
    )
    res = make_resolved(KINDS, overrides=[*FRESH, "charge.contact_radius=particle"])
    particle = render_deck(deck_context(res, FILES))
    assert sphere == default
    assert "contact_radius" not in default
    rho = [0.5 * k.geometry.descriptors.dv for k in res.kinds] + [0.0]
    assert contact_radii(res) == rho
    line = f"    contact_radius {num(rho)} &\n"
    assert re.search(r"^    law fresh_area &\n" + re.escape(line), particle, re.M)
    assert particle.replace(line, "") == default  # nothing else changes
    # the single sphere keeps its own radius exactly (bit-identical results, N = 1)
    assert rho[0] == res.kinds[0].geometry.spheres[0, 3]


def test_the_reference_scene_gets_the_same_radii(make_resolved):
    res = make_resolved(KINDS, overrides=[*FRESH, "charge.contact_radius=particle"])
    model = scene_from_case(res).charge
    assert model is not None
    rho = contact_radii(res)[: len(res.kinds)]  # the drum's 0 has no sphere
    assert model.contact_radius == {k.atom_type: r for k, r in zip(res.kinds, rho, strict=True)}
    plain = scene_from_case(make_resolved(KINDS, overrides=FRESH)).charge
    assert plain is not None and plain.contact_radius is None


def test_run_json_records_the_contact_radius(make_resolved, tmp_path):
    for rule in ("sphere", "particle"):
        run = tmp_path / rule
        write_run_dir(make_resolved(overrides=[*FRESH, f"charge.contact_radius={rule}"]), run)
        assert json.loads((run / "run.json").read_text())["charge"]["contact_radius"] == rule
