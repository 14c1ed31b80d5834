"""The inputs of fix tribocharge (docs/fix_tribocharge.md#material-values-and-the-drums-spin):
material values per atom type from ``fix property/global ... peratomtype`` (workFunction,
youngsModulusOriginal) or the deprecated keywords, and the spin of a static mesh from
``mesh_spin``."""

from __future__ import annotations

import pytest
from plugin_decks import GOOD_TRIBO, fix_error, plate_deck, thermo_rows

from tribodem.engine import run_deck
from tribodem.errors import EngineError

pytestmark = pytest.mark.liggghts

PHI = "4.40 4.70"
"""Work functions of the sphere and plate types [V] (not GOOD_TRIBO's 4.52: a value that was
not read would show)."""
E_REAL = "8.7e10 2.1e12"
"""Real Young's moduli [Pa], ten times the plate deck's simulated ones."""
PHI_PROP = f"fix m5 all property/global workFunction peratomtype {PHI}\n"
E_PROP = f"fix m6 all property/global youngsModulusOriginal peratomtype {E_REAL}\n"
OLD = GOOD_TRIBO.replace("work_function 4.52 4.70", f"work_function {PHI}")
NEW = GOOD_TRIBO.replace("work_function 4.52 4.70 ", "")
SPIN_MESH = "type 2 surface_ang_vel origin 0 0 0 axis 0 1 0 omega 5.0\n"
"""The plate of plate_deck as a static mesh with a surface angular velocity."""


def _final(tmp_path, name, tribo, mesh=None):
    """The last thermo row of one sphere falling at 1 m/s onto the plate, bouncing off."""
    work = tmp_path / name
    work.mkdir()
    deck = plate_deck(work, tribo=tribo, steps=30000, velocity=1.0)
    if mesh is not None:
        deck.write_text(deck.read_text().replace("type 2\n", mesh, 1))
    return thermo_rows(run_deck(deck).stdout)[-1]


@pytest.mark.parametrize("stiffness", ["", " stiffness_correction impact"])
def test_properties_give_the_charge_of_the_keywords(tmp_path, driver, stiffness):
    """The same impact with the values as keywords and as fix property/global: the same
    charge (to 1e-12; the same doubles reach the fix, so in fact equal), and not the charge
    of GOOD_TRIBO's work function (the property is read)."""
    old = OLD + stiffness + (f" youngs_real {E_REAL}" if stiffness else "")
    new = PHI_PROP + (E_PROP if stiffness else "") + NEW + stiffness
    a = _final(tmp_path, "old", old)
    b = _final(tmp_path, "new", new)
    c = _final(tmp_path, "other", GOOD_TRIBO + (stiffness and f"{stiffness} youngs_real {E_REAL}"))
    print(
        f"old keywords {a['tribo[2]']:.17g} C, properties {b['tribo[2]']:.17g} C, "
        f"phi 4.52: {c['tribo[2]']:.17g} C"
    )
    assert a["tribo[3]"] == b["tribo[3]"] == 1
    assert a["tribo[2]"] > 0.0
    assert b["tribo[2]"] == pytest.approx(a["tribo[2]"], rel=1e-12, abs=0.0)
    assert b["tribo[1]"] == pytest.approx(a["tribo[1]"], rel=1e-12, abs=0.0)
    assert abs(c["tribo[2]"] - a["tribo[2]"]) > 0.1 * a["tribo[2]"]


def test_youngs_modulus_original_enters_the_area_correction(tmp_path, driver):
    """youngsModulusOriginal is the E_real of the correction: the corrected S_m of the impact
    is (E*_real/E*_sim)^(-2/5) = 10^(-2/5) times the uncorrected one (docs/model.md), seen in
    the gain record [5], g = k_s S_m xi z/(eps0 A_sp)."""
    plain = _final(tmp_path, "plain", PHI_PROP + NEW)
    corrected = _final(tmp_path, "corr", PHI_PROP + E_PROP + NEW + " stiffness_correction impact")
    ratio = corrected["tribo[5]"] / plain["tribo[5]"]
    print(f"g (S_m) corrected / plain = {ratio:.15g} (10^-0.4 = {10**-0.4:.15g})")
    assert ratio == pytest.approx(10.0**-0.4, rel=1e-12)


def test_spin_keyword_on_a_surface_mesh_runs(tmp_path, driver):
    """mesh_spin repeats the plate's surface_ang_vel; with rolling renewal the fix reports it."""
    work = tmp_path / "spin"
    work.mkdir()
    deck = plate_deck(work, tribo=GOOD_TRIBO + " mesh_spin plate 5.0 0 1 0 rolling_renewal 1")
    deck.write_text(deck.read_text().replace("type 2\n", SPIN_MESH, 1))
    out = run_deck(deck).stdout
    assert "mesh 'plate' has surface_ang_vel (axis 0 1 0, omega 5 rad/s)" in out


ERRORS = [
    (
        PHI_PROP + GOOD_TRIBO,
        None,
        "the work function is given twice, by the keyword 'work_function' and by "
        "'fix property/global workFunction'",
    ),
    (NEW, None, "needs the work function per atom type: 'fix property/global workFunction"),
    (
        E_PROP + GOOD_TRIBO + f" stiffness_correction impact youngs_real {E_REAL}",
        None,
        "the real Young's modulus is given twice, by the keyword 'youngs_real' and by "
        "'fix property/global youngsModulusOriginal'",
    ),
    (
        GOOD_TRIBO + " stiffness_correction hybrid",
        None,
        "needs the real Young's modulus per atom type: 'fix property/global "
        "youngsModulusOriginal peratomtype E_1 ... E_N'",
    ),
    (
        "fix m6 all property/global youngsModulusOriginal peratomtype 8.7e10 0\n"
        + GOOD_TRIBO
        + " stiffness_correction impact",
        None,
        "fix property/global youngsModulusOriginal: the value of atom type 2 must be > 0",
    ),
    (
        GOOD_TRIBO + " mesh_spin plate 5.0 0 1 0",
        None,
        "'mesh_spin plate' is given but mesh 'plate' has no surface_ang_vel",
    ),
    (
        GOOD_TRIBO + " mesh_spin nosuch 5.0 0 1 0",
        SPIN_MESH,
        "keyword 'mesh_spin' names mesh 'nosuch', which is not in 'meshes'",
    ),
    (
        GOOD_TRIBO + " mesh_spin plate 5.0 0 1 0 mesh_spin plate 5.0 0 1 0",
        SPIN_MESH,
        "keyword 'mesh_spin' gives mesh 'plate' twice",
    ),
    (GOOD_TRIBO + " mesh_spin plate 5.0 0 0 0", SPIN_MESH, "the axis is 0 0 0"),
    (GOOD_TRIBO + " mesh_spin plate 5.0 0 1", SPIN_MESH, "expects 'ID W ax ay az'"),
    (
        GOOD_TRIBO + " mesh_spin plate v_nosuch 0 1 0",
        SPIN_MESH,
        "'mesh_spin plate v_nosuch': no equal-style variable 'nosuch'",
    ),
    (
        GOOD_TRIBO + " rolling_renewal 1",
        SPIN_MESH,
        "mesh 'plate' has a surface velocity: give 'mesh_spin plate W ax ay az'",
    ),
    (
        GOOD_TRIBO + " law fresh_area",
        SPIN_MESH,
        "mesh 'plate' has a surface velocity: give 'mesh_spin plate W ax ay az'",
    ),
]


@pytest.mark.parametrize(("tribo", "mesh", "message"), ERRORS)
def test_bad_inputs_name_the_keyword_or_property(tmp_path, driver, tribo, mesh, message):
    deck = plate_deck(tmp_path, tribo=tribo, steps=1)
    if mesh is not None:
        deck.write_text(deck.read_text().replace("type 2\n", mesh, 1))
    text = fix_error(deck, driver)
    assert "Fix tribocharge (id tribo)" in text
    assert message in text


def test_surface_mesh_without_the_spin_runs_the_collision_law(tmp_path, driver):
    """Without renewal or law fresh_area the spin is not used: no mesh_spin needed (decks
    rendered before the keyword run as before)."""
    row = _final(tmp_path, "nospin", GOOD_TRIBO, mesh=SPIN_MESH)
    assert row["tribo[3]"] == 1


def test_short_property_is_refused_by_liggghts(tmp_path, driver):
    """A peratomtype table with fewer values than atom types: LIGGGHTS' own error names it."""
    deck = plate_deck(
        tmp_path, tribo="fix m5 all property/global workFunction peratomtype 4.40\n" + NEW
    )
    with pytest.raises(EngineError) as info:
        run_deck(deck, driver=driver)
    assert "Length not correct for variable workFunction" in str(info.value)
