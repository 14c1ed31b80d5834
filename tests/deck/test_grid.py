"""The processor grid of the drum deck (tribodem.deck.grid) against analytic counts, the
``[run] processors`` key and its rendering."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tests.deck.conftest import case_text

from tribodem.case import loads_case
from tribodem.deck import deck_context, render_deck
from tribodem.deck.grid import (
    DECK_RANKS,
    BedModel,
    _surface_offset,
    choose_grid,
    factorizations,
    parse_processors,
    predict,
    subdomain_edges,
)
from tribodem.errors import CaseError


def _drum(
    length: float = 5e-3,
    diameter: float = 3e-3,
    natoms: int = 2400,
    area_fraction: float = 0.4,
    tilt: float = 0.0,
    cutoff: float = 4.5e-4,
    margin: float = 0.05,
) -> BedModel:
    """A BedModel in the deck's box (margin × D around the drum)."""
    m = margin * diameter
    hx, hr = 0.5 * length + m, 0.5 * diameter + m
    return BedModel(
        natoms=natoms,
        length=length,
        radius=0.5 * diameter,
        box=(-hx, hx, -hr, hr, -hr, hr),
        area_fraction=area_fraction,
        tilt=tilt,
        cutoff=cutoff,
    )


def test_factorizations_are_every_ordered_triple():
    triples = list(factorizations(12))
    assert all(a * b * c == 12 for a, b, c in triples)
    assert len(triples) == len(set(triples)) == 18  # Σ over divisors d of 12 of τ(12/d)
    assert list(factorizations(1)) == [(1, 1, 1)]


def test_parse_processors():
    assert parse_processors("auto") is None
    assert parse_processors(" 4 1 1 ") == ("4", "1", "1")
    assert parse_processors("* * 1") == ("*", "*", "1")
    for bad in ("4 1", "0 1 1", "4x1x1", "a b c", "1 1 1 1"):
        with pytest.raises(ValueError):
            parse_processors(bad)


def test_surface_offset_inverts_the_segment_area():
    assert _surface_offset(0.5) == pytest.approx(0.0, abs=1e-12)
    for d in (-0.6, -0.2, 0.3, 0.8):
        a = (math.acos(d) - d * math.sqrt(1 - d * d)) / math.pi
        assert _surface_offset(a) == pytest.approx(d, rel=1e-9, abs=1e-12)


def test_subdomain_edges_are_the_uniform_cuts_of_the_box():
    box = (-2.65e-3, 2.65e-3, -1.65e-3, 1.65e-3, -1.65e-3, 1.65e-3)
    x, y, z = subdomain_edges(box, (4, 2, 1))
    assert x == pytest.approx([-2.65e-3, -1.325e-3, 0.0, 1.325e-3, 2.65e-3], rel=1e-12, abs=1e-18)
    assert y == pytest.approx([-1.65e-3, 0.0, 1.65e-3], rel=1e-12, abs=1e-18)
    assert z == pytest.approx([-1.65e-3, 1.65e-3], rel=1e-12, abs=0)


def test_x_slabs_own_their_drum_length_and_ghost_one_cutoff_per_face():
    bed = _drum()
    n, L, rc = bed.natoms, bed.length, bed.cutoff
    two = predict(bed, (2, 1, 1), ghost_weight=2.0)
    assert two.owned.ravel() == pytest.approx([n / 2, n / 2], rel=1e-12, abs=0)
    assert two.ghosts.ravel() == pytest.approx([n * rc / L] * 2, rel=1e-9, abs=0)  # 216 here
    assert two.imbalance == pytest.approx(1.0, rel=1e-12, abs=0)
    assert two.max_work == pytest.approx(n / 2 + 2.0 * n * rc / L, rel=1e-9, abs=0)
    # four slabs of the 5.3 mm box: the end slabs hold 1.325 - 0.15 mm of the drum
    four = predict(bed, (4, 1, 1), ghost_weight=2.0)
    slab, cut = bed.box[1] / 2, bed.box[1] - 0.5 * L
    own = np.array([slab - cut, slab, slab, slab - cut]) / L * n
    assert four.owned.ravel() == pytest.approx(own, rel=1e-12, abs=0)
    assert four.ghosts.ravel() == pytest.approx(
        [n * rc / L] + [2 * n * rc / L] * 2 + [n * rc / L], rel=1e-9, abs=0
    )
    assert four.imbalance == pytest.approx(slab / (L / 4), rel=1e-12, abs=0)


def test_a_cut_across_the_height_leaves_the_upper_ranks_empty():
    # a half-full resting drum (a = 1/2, surface through the axis): the upper half owns nothing
    bed = _drum(area_fraction=0.5)
    z = predict(bed, (1, 1, 2), ghost_weight=1.0)
    assert z.owned.ravel() == pytest.approx([bed.natoms, 0.0], rel=1e-9, abs=1e-6)
    assert z.imbalance == pytest.approx(2.0, rel=1e-9, abs=0)
    # across y the resting bed is symmetric; tilted, the +y side holds more
    flat = predict(bed, (1, 2, 1), ghost_weight=1.0)
    assert flat.owned.ravel() == pytest.approx([bed.natoms / 2] * 2, rel=1e-9, abs=0)
    tilted = predict(_drum(area_fraction=0.5, tilt=math.radians(30)), (1, 2, 1), 1.0)
    lo, hi = tilted.owned.ravel()
    assert hi > lo and lo + hi == pytest.approx(bed.natoms, rel=1e-9, abs=0)
    # a half disk tilted by θ: the chord through the axis sweeps a sector 2θ from -y to +y
    assert (hi - lo) / bed.natoms == pytest.approx(2 * 30 / 180, rel=2e-3, abs=0)


def test_choice_slabs_a_long_drum_and_never_cuts_the_height_of_the_paper_drum():
    long = _drum(length=20e-3)  # 4x the paper drum
    for p in (2, 4, 8):
        assert choose_grid(long, p).grid == (p, 1, 1)
    paper = _drum()
    assert choose_grid(paper, 2).grid == (2, 1, 1)
    for p in (64, 256, 1024):
        g = choose_grid(paper, p)
        assert g.grid[2] == 1 and g.grid[1] > 1  # slabs thinner than r_c cost more than a y cut
    # the choice is the least largest work among all grids
    best = choose_grid(paper, 16, ghost_weight=2.4)
    assert all(best.max_work <= predict(paper, g, 2.4).max_work + 1e-9 for g in factorizations(16))


def test_processors_key_is_validated(particle_stl, tmp_path):
    ok = loads_case(case_text(particle_stl, run='processors = "4 1 1"'), base_dir=tmp_path)
    assert ok.run.processors == "4 1 1"
    default = loads_case(case_text(particle_stl), base_dir=tmp_path)
    assert default.run.processors == "auto"
    with pytest.raises(CaseError, match=r'processors = "4x1x1": must be "auto" or three'):
        loads_case(case_text(particle_stl, run='processors = "4x1x1"'), base_dir=tmp_path)
    over = loads_case(
        case_text(particle_stl), base_dir=tmp_path, overrides=["run.processors=* * 1"]
    )
    assert over.run.processors == "* * 1"


def test_deck_writes_the_grid(make_resolved):
    auto = render_deck(deck_context(make_resolved(), ["particles/a.spheres"]))
    assert "variable tribodem_np getenv OMPI_COMM_WORLD_SIZE\nprocessors * * 1\n" in auto
    lines = [ln for ln in auto.splitlines() if ln.startswith('if "0${tribodem_np} == ')]
    assert [int(ln.split()[3].rstrip('"')) for ln in lines] == [p for p in DECK_RANKS if p > 1]
    assert 'if "0${tribodem_np} == 2" then "processors 2 1 1"' in auto
    # before create_box and before read_restart (the resume branch jumps past create_box)
    assert (
        auto.index("processors * * 1") < auto.index("jump SELF resume") < auto.index("create_box")
    )
    fixed = render_deck(
        deck_context(make_resolved(overrides=["run.processors=4 1 1"]), ["particles/a.spheres"])
    )
    assert "\nprocessors 4 1 1\n" in fixed and "tribodem_np" not in fixed
