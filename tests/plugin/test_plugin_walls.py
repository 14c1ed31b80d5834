"""Sphere-wall collisions: one collision per sphere and mesh, whatever the facets."""

from __future__ import annotations

import pytest
from plugin_decks import plate_deck, thermo_rows

from tribodem.engine import run_deck

pytestmark = pytest.mark.liggghts

# sphere of D = 0.4 mm, 2 µm above the plate at 1 m/s, dt = 1e-8 s: one impact in 600 steps
IMPACT = {"z0": 2.02e-4, "velocity": 1.0, "steps": 600}


def _final(tmp_path, name, **options):
    work = tmp_path / name
    work.mkdir()
    rows = thermo_rows(run_deck(plate_deck(work, **IMPACT, **options)).stdout)
    return rows[-1]


def test_edge_face_and_no_history_paths_agree(tmp_path, driver):
    # (0, 0) lies on the shared diagonal edge of the plate's two triangles
    edge = _final(tmp_path, "edge")
    face = _final(tmp_path, "face", xy=(5e-4, -3e-4))
    slow = _final(tmp_path, "nohist", tangential="no_history")
    for name, row in (("edge", edge), ("face", face), ("no history", slow)):
        print(f"{name}: q = {row['tribo[2]']:.15e} C, wall collisions {row['tribo[3]']:.0f}")
    assert edge["tribo[3]"] == face["tribo[3]"] == slow["tribo[3]"] == 1
    assert edge["tribo[2]"] > 0
    assert edge["tribo[2]"] == pytest.approx(face["tribo[2]"], rel=1e-9, abs=0)
    assert slow["tribo[2]"] == pytest.approx(edge["tribo[2]"], rel=1e-12, abs=0)
    assert edge["tribo[1]"] == -edge["tribo[2]"]
