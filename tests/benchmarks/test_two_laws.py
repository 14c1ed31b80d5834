"""benchmarks/two_laws.py: a second fix tribocharge in a rendered deck, and its view.

The deck text is checked line by line against the first fix's; a LIGGGHTS run of the
two-law deck (when the plugin is built) must give the first law's charges bit-identical
to a run without the second fix, and the view's charges bit-identical to a plain run of
the second law (the charge does not act on the particles).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from tribodem.cli import main

ROOT = Path(__file__).resolve().parents[2]
QUICK = ROOT / "cases" / "quick.toml"
SMALL = [  # a bed that settles and turns in seconds (as tests/test_cli_conventions.py)
    "particles.shape=sphere",
    "particles.spheres=1",
    "particles.count=12",
    "run.duration=0.01",
    "run.settle_max_time=0.03",
    "run.dump_interval=0.005",
]


@pytest.fixture(scope="module")
def two_laws():
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(ROOT / "benchmarks"))
    sys.modules.pop("two_laws", None)
    import two_laws

    yield two_laws
    mp.undo()


def _render(run: Path, law: str) -> None:
    sets = [a for v in [*SMALL, f"charge.law={law}"] for a in ("--set", v)]
    assert main(["deck", str(QUICK), "-o", str(run), *sets, "--quiet"]) == 0


def test_second_fix_copies_the_first_with_the_other_law(tmp_path, two_laws):
    run = tmp_path / "run"
    _render(run, "collision")
    before = (run / "in.tribodem").read_text()
    view = two_laws.prepare(run, "fresh_area")
    deck = (run / "in.tribodem").read_text()
    first = two_laws._fix_block(before, run).group(0)
    second = deck[deck.index("fix tribo_b all tribocharge") :].split("\n\n")[0]
    # the same keywords and values, the law added, nothing else
    words_a = first.replace("&\n", " ").split()[5:]
    words_b = second.replace("&\n", " ").split()
    words_b = words_b[5 : 5 + len(words_a) + 2]
    i = words_b.index("law")
    assert words_b[i + 1] == "fresh_area"
    assert words_b[:i] + words_b[i + 2 :] == words_a
    assert "f_tribo_b[6]" in deck and "post_b/dump.*.txt" in deck
    assert "write_dump all custom post_b/dump.${end_step}.txt" in deck
    man = json.loads((view / "run.json").read_text())
    assert man["charge"]["law"] == "fresh_area"
    assert man["dump_glob"] == "post_b/dump.*.txt"
    assert man["thermo_columns"]["particle_charge"] == "f_tribo_b[2]"
    assert man["dump_columns"]["charge"] == "f_tribo_b[1]"
    assert 'law = "fresh_area"' in (view / "case.toml").read_text()


def test_refusals_name_the_problem(tmp_path, two_laws):
    run = tmp_path / "run"
    _render(run, "fresh_area")
    with pytest.raises(two_laws.TwoLawsError, match="already uses law fresh_area"):
        two_laws.prepare(run, "fresh_area")
    two_laws.prepare(run, "collision")
    with pytest.raises(two_laws.TwoLawsError, match="exists; remove it first"):
        two_laws.prepare(run, "collision")
    with pytest.raises(two_laws.TwoLawsError, match="not a rendered run"):
        two_laws.prepare(tmp_path / "nothing", "collision")


def _last_charges(run: Path, sub: str, column: str) -> np.ndarray:
    from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths

    frames = list(iter_dump_frames(sorted_dump_paths(run.glob(f"{sub}/dump.*.txt"))))
    return np.asarray(frames[-1][column], dtype=float)


def test_two_laws_on_one_trajectory_equal_two_runs(tmp_path, two_laws):
    from tribodem.engine import find_driver
    from tribodem.errors import EngineError

    try:
        find_driver()
    except EngineError as exc:
        pytest.skip(f"liggghts-tribo is not built (tribodem build-plugin): {exc}")
    runs = {}
    for law in ("collision", "fresh_area"):
        runs[law] = tmp_path / law
        _render(runs[law], law)
    both = tmp_path / "both"
    _render(both, "collision")
    two_laws.prepare(both, "fresh_area")
    for run in (*runs.values(), both):
        assert main(["simulate", str(run), "--quiet"]) == 0
    (view,) = two_laws.views(both)
    q_a = _last_charges(both, "post", "f_tribo[1]")
    q_b = _last_charges(both, "post_b", "f_tribo_b[1]")
    q_c = _last_charges(runs["collision"], "post", "f_tribo[1]")
    q_f = _last_charges(runs["fresh_area"], "post", "f_tribo[1]")
    assert np.abs(q_f).max() > 0 and np.abs(q_c).max() > 0
    assert np.array_equal(q_a, q_c)
    assert np.array_equal(q_b, q_f)
    status = json.loads((both / "run.json").read_text())["status"]
    assert json.loads((view / "run.json").read_text())["status"] == status


def test_set_changes_one_keyword_in_the_second_fix_and_its_view(tmp_path, two_laws):
    run = tmp_path / "run"
    _render(run, "fresh_area")
    first = two_laws._fix_block((run / "in.tribodem").read_text(), run).group(0)
    settings = two_laws.parse_settings(["charge.gap_wall=1e-15", "charge.gap_particle=2e-15"])
    view = two_laws.prepare(run, settings=settings, name="nosat")
    assert view.name == "run-nosat"
    deck = (run / "in.tribodem").read_text()
    second = deck[deck.index("fix tribo_b all tribocharge") :].split("\n\n")[0]
    words_a = first.replace("&\n", " ").split()[5:]
    words_b = second.replace("&\n", " ").split()[5 : 5 + len(words_a)]
    changed = {
        w: (a, b) for w, a, b in zip(words_a, words_a[1:], words_b[1:], strict=False) if a != b
    }
    assert changed == {
        "gap_wall": (words_a[words_a.index("gap_wall") + 1], "1e-15"),
        "gap_particle": (words_a[words_a.index("gap_particle") + 1], "2e-15"),
    }
    import tomllib

    case = tomllib.loads((view / "case.toml").read_text())
    assert case["charge"]["gap_wall"] == pytest.approx(1e-15, rel=0)
    assert case["charge"]["gap_particle"] == pytest.approx(2e-15, rel=0)
    man = json.loads((view / "run.json").read_text())
    assert man["charge"]["gap_wall"] == pytest.approx(1e-15, rel=0)
    assert man["two_laws"]["settings"] == {"gap_wall": "1e-15", "gap_particle": "2e-15"}
    # an added keyword (absent from the first fix) lands in the second fix only
    run2 = tmp_path / "run2"
    _render(run2, "fresh_area")
    two_laws.prepare(run2, settings={"fresh_travel": "footprint"})
    deck2 = (run2 / "in.tribodem").read_text()
    assert deck2.count("fresh_travel footprint") == 1
    assert deck2.index("fresh_travel footprint") > deck2.index("fix tribo_b")
    assert (tmp_path / "run2-fresh_travel-footprint").is_dir()
    with pytest.raises(two_laws.TwoLawsError, match=r"charge\.KEY=VALUE"):
        two_laws.parse_settings(["charge.nonsense=1"])
    with pytest.raises(two_laws.TwoLawsError, match=r"charge\.KEY=VALUE"):
        two_laws.parse_settings(["gap_wall=1"])


def test_set_contact_radius_writes_the_decks_radii(tmp_path, two_laws):
    """--set charge.contact_radius=particle gives the second fix the radii the deck renderer
    writes for a case with that key (each kind's D_v/2, 0 for the drum); sphere drops it."""
    import re

    rendered = tmp_path / "rendered"
    sets = [a for v in [*SMALL, "charge.law=fresh_area"] for a in ("--set", v)]
    extra = ["--set", "charge.contact_radius=particle"]
    assert main(["deck", str(QUICK), "-o", str(rendered), *sets, *extra, "--quiet"]) == 0
    want = re.search(r"contact_radius ([^&\n]*?) &", (rendered / "in.tribodem").read_text())
    assert want is not None
    run = tmp_path / "run"
    _render(run, "fresh_area")
    view = two_laws.prepare(
        run, settings=two_laws.parse_settings(["charge.contact_radius=particle"])
    )
    deck = (run / "in.tribodem").read_text()
    first = two_laws._fix_block(deck, run).group(0)
    second = deck[deck.index("fix tribo_b all tribocharge") :].split("\nvariable")[0]
    assert "contact_radius" not in first
    got = re.search(r"contact_radius ([^&\n]*?) &", second)
    assert got is not None
    assert [float(x) for x in got.group(1).split()] == pytest.approx(
        [float(x) for x in want.group(1).split()], rel=1e-12
    )
    assert json.loads((view / "run.json").read_text())["charge"]["contact_radius"] == "particle"
    # back to the sphere's own radius: the keyword goes
    back = two_laws.prepare(rendered, settings={"contact_radius": "sphere"}, name="sphere-radius")
    deck = (rendered / "in.tribodem").read_text()
    second = deck[deck.index("fix tribo_b all tribocharge") :].split("\nvariable")[0]
    assert "contact_radius" not in second
    assert json.loads((back / "run.json").read_text())["charge"]["contact_radius"] == "sphere"


@pytest.mark.parametrize("motion", ["rotate", "surface"])
def test_set_wall_travel_writes_the_decks_keywords(tmp_path, two_laws, motion):
    """--set charge.wall_travel=either gives the second fix the lines the deck renderer writes
    for a case with that key: ``wall_travel either`` and, on a drum turned by fix move/mesh,
    ``mesh_rotation ID ω 1 0 0`` per turned mesh (drum, caps; surface motion: none, its
    mesh_spin lines are kept); sphere drops them."""
    import re

    rendered = tmp_path / "rendered"
    sets = [
        a for v in [*SMALL, "charge.law=fresh_area", f"drum.motion={motion}"] for a in ("--set", v)
    ]
    extra = ["--set", "charge.wall_travel=either"]
    assert main(["deck", str(QUICK), "-o", str(rendered), *sets, *extra, "--quiet"]) == 0
    want = re.findall(
        r"^    (wall_travel \S+|mesh_rotation [^&\n]*?) &$",
        (rendered / "in.tribodem").read_text(),
        re.M,
    )
    assert want[0] == "wall_travel either"
    # two wall meshes under the fresh-area law (end_caps auto): mesh_rotation drum and caps
    assert len(want) == (3 if motion == "rotate" else 1)
    if motion == "rotate":
        assert [w.split()[1] for w in want[1:]] == ["drum", "caps"]
    run = tmp_path / "run"
    assert main(["deck", str(QUICK), "-o", str(run), *sets, "--quiet"]) == 0
    view = two_laws.prepare(
        run, settings=two_laws.parse_settings(["charge.wall_travel=either"]), name="either"
    )
    deck = (run / "in.tribodem").read_text()
    first = two_laws._fix_block(deck, run).group(0)
    second = deck[deck.index("fix tribo_b all tribocharge") :].split("\nvariable")[0]
    assert "wall_travel" not in first and "mesh_rotation" not in first
    got = re.findall(r"^    (wall_travel \S+|mesh_rotation [^&\n]*?) &$", second, re.M)
    assert got == want
    assert (motion == "surface") == ("mesh_spin drum" in second)
    assert (motion == "surface") == ("mesh_spin caps" in second)
    assert view.name == "run-either"
    assert json.loads((view / "run.json").read_text())["charge"]["wall_travel"] == "either"
    # back to the sphere's travel: both keywords go
    back = two_laws.prepare(rendered, settings={"wall_travel": "sphere"}, name="sphere-travel")
    deck = (rendered / "in.tribodem").read_text()
    second = deck[deck.index("fix tribo_b all tribocharge") :].split("\nvariable")[0]
    assert "wall_travel" not in second and "mesh_rotation" not in second
    assert json.loads((back / "run.json").read_text())["charge"]["wall_travel"] == "sphere"
