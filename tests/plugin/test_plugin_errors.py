"""Bad fix tribocharge input stops LIGGGHTS with a message naming the problem."""

from __future__ import annotations

import subprocess

import pytest
from plugin_decks import GOOD_TRIBO, plate_deck

from tribodem.engine import run_deck
from tribodem.engine.plugin import default_build_dir
from tribodem.errors import EngineError

pytestmark = pytest.mark.liggghts

CASES = [
    (GOOD_TRIBO + " bogus 1", {}, "unknown keyword 'bogus'"),
    (GOOD_TRIBO.replace("k_s 0.02 ", ""), {}, "keyword 'k_s' (C m^-2 V^-1) is required"),
    (GOOD_TRIBO.replace("k_s 0.02", "k_s -1"), {}, "keyword 'k_s' must be > 0"),
    (GOOD_TRIBO.replace("k_s 0.02", "k_s abc"), {}, "keyword 'k_s' expects a number"),
    (
        GOOD_TRIBO.replace("4.52 4.70 a_sp", "4.52 a_sp"),
        {},
        "keyword 'work_function' expects a number (V), got 'a_sp'",
    ),
    (GOOD_TRIBO.replace("a_sp 5e-7 5e-7", "a_sp 5e-7 0"), {}, "keyword 'a_sp' must be > 0"),
    (
        GOOD_TRIBO.replace("meshes plate", "meshes nosuch"),
        {},
        "mesh 'nosuch' in 'meshes' is not a defined fix",
    ),
    (
        GOOD_TRIBO.replace(
            "n_meshes 1 meshes plate wall_work_function 4.70", "n_meshes 1 meshes plate"
        ),
        {},
        "needs 'wall_work_function'",
    ),
    (
        GOOD_TRIBO + " stiffness_correction sometimes",
        {},
        "expects 'none', 'impact', 'quasistatic' or 'hybrid', got 'sometimes'",
    ),
    (GOOD_TRIBO + " stiffness_correction impact", {}, "needs 'youngs_real'"),
    (GOOD_TRIBO + " gain_cap 0", {}, "keyword 'gain_cap' must be > 0"),
    (GOOD_TRIBO + " initial_charge q0", {}, "expects v_NAME"),
    (GOOD_TRIBO + " initial_charge v_nosuch", {}, "no atom-style variable 'nosuch'"),
    (GOOD_TRIBO, {"newton": "on", "tangential": "no_history"}, "requires 'newton off'"),
    (GOOD_TRIBO, {"tribo_first": True}, "must be defined after every fix wall/gran"),
    (GOOD_TRIBO + " rolling_renewal -1", {}, "keyword 'rolling_renewal' must be >= 0"),
    (GOOD_TRIBO + " rolling_renewal x", {}, "keyword 'rolling_renewal' expects a number"),
]


@pytest.mark.parametrize(("line", "options", "message"), CASES)
def test_bad_input_gives_clear_error(tmp_path, driver, line, options, message):
    deck = plate_deck(tmp_path, tribo=line, **options)
    with pytest.raises(EngineError) as info:
        run_deck(deck, driver=driver)
    text = str(info.value)
    print(text.split("; see ")[0])
    assert "Fix tribocharge (id tribo)" in text
    assert message in text


def test_good_deck_runs(tmp_path, driver):
    result = run_deck(plate_deck(tmp_path), driver=driver)
    assert "ERROR" not in result.stdout


def test_charge_kernel_unit_test(driver):
    """The C++ kernel test built next to the driver (closed forms, no LIGGGHTS)."""
    exe = driver.parent / "test_tribocharge_kernel"
    if not exe.is_file():
        exe = default_build_dir() / "test_tribocharge_kernel"
    proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    print(proc.stdout)
    assert proc.returncode == 0
    assert "0 failure(s)" in proc.stdout
