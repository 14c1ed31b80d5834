"""Bad fix tribocharge input stops LIGGGHTS with a message naming the problem."""

from __future__ import annotations

import struct
import subprocess
from pathlib import Path

import pytest
from plugin_decks import (
    GOOD_TRIBO,
    HEADER,
    fix_error,
    materials,
    plate_deck,
    write_sphere_data,
    write_stl,
)

from tribodem.engine import run_deck
from tribodem.engine.plugin import default_build_dir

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
    (
        GOOD_TRIBO + " stiffness_correction impact",
        {},
        "needs the real Young's modulus per atom type: 'fix property/global youngsModulusOriginal",
    ),
    (GOOD_TRIBO + " gain_cap 0", {}, "keyword 'gain_cap' must be > 0"),
    (GOOD_TRIBO + " initial_charge q0", {}, "expects v_NAME"),
    (GOOD_TRIBO + " initial_charge v_nosuch", {}, "no atom-style variable 'nosuch'"),
    (GOOD_TRIBO, {"newton": "on", "tangential": "no_history"}, "requires 'newton off'"),
    (GOOD_TRIBO, {"tribo_first": True}, "must be defined after every fix wall/gran"),
    (GOOD_TRIBO + " rolling_renewal -1", {}, "keyword 'rolling_renewal' must be >= 0"),
    (GOOD_TRIBO + " rolling_renewal x", {}, "keyword 'rolling_renewal' expects a number"),
    (GOOD_TRIBO + " law sometimes", {}, "keyword 'law' expects 'collision' or 'fresh_area', got"),
    (GOOD_TRIBO + " law", {}, "keyword 'law' expects 'collision' or 'fresh_area', got ''"),
    (
        GOOD_TRIBO + " law fresh_area rolling_renewal 1",
        {},
        "'law fresh_area' counts rolling itself; drop 'rolling_renewal'",
    ),
    (
        GOOD_TRIBO + " law fresh_area fresh_travel foot",
        {},
        "keyword 'fresh_travel' expects 'path' or 'footprint', got 'foot'",
    ),
    (
        GOOD_TRIBO + " fresh_travel footprint",
        {},
        "keyword 'fresh_travel' is a rule of 'law fresh_area'",
    ),
]


@pytest.mark.parametrize(("line", "options", "message"), CASES)
def test_bad_input_gives_clear_error(tmp_path, driver, line, options, message):
    deck = plate_deck(tmp_path, tribo=line, **options)
    text = fix_error(deck, driver)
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


Q_MARK = 1.2345678901234567e-13
"""Initial charge [C] that marks the fix's per-atom restart row in the file."""


def _restart_decks(work: Path, tribo: str = GOOD_TRIBO) -> tuple[Path, Path]:
    """``in.write``: one sphere above a plate (no contact), ``run 1``, ``write_restart``;
    ``in.read``: read it back and re-declare the fix (line ``tribo``), ``run 1``."""
    write_stl(work / "plate.stl", [((-1e-3, -1e-3, 0.0), (1e-3, -1e-3, 0.0), (0.0, 1e-3, 0.0))])
    write_sphere_data(
        work / "sphere.data",
        (-1e-3, 1e-3, -1e-3, 1e-3, -2e-4, 1e-3),
        [(1, 2e-4, (0.0, 0.0, 5e-4), (0.0,) * 6)],
    )
    physics = (
        "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((8.7e9, 2.1e11), 0.9, 0.5)
        + "pair_style gran model hertz tangential history\npair_coeff * *\ntimestep 1e-8\n"
        + "fix plate all mesh/surface file plate.stl type 2\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate\n"
        + tribo
        + " initial_charge v_q0\nfix integr all nve/sphere\n"
    )
    write = work / "in.write"
    write.write_text(
        HEADER
        + "read_data sphere.data\n"
        + f"variable q0 atom {Q_MARK!r}\n"
        + physics
        + "run 1\nwrite_restart bad.restart\n",
        encoding="ascii",
    )
    read = work / "in.read"
    read.write_text(
        "atom_modify map array\nread_restart bad.restart\nnewton off\n"
        + "communicate single vel yes\n"
        + f"variable q0 atom {Q_MARK!r}\n"
        + physics
        + "run 1\n",
        encoding="ascii",
    )
    return write, read


def test_restart_row_of_another_layout_stops_every_rank_without_hanging(tmp_path, driver):
    """The per-atom restart check runs per atom on the rank that holds it; on 2 ranks with
    one atom the other rank never reaches it. It must abort the job (Error::one), not wait
    in the barrier of Error::all: the run ends with the message, well within the timeout."""
    write, read = _restart_decks(tmp_path)
    run_deck(write, driver=driver)
    data = (tmp_path / "bad.restart").read_bytes()
    # the fix's row: its length + 1 (40 + 1 values with one mesh, no renewal), then q
    row = struct.pack("<dd", 41.0, Q_MARK)
    assert data.count(row) == 1
    (tmp_path / "bad.restart").write_bytes(data.replace(row, struct.pack("<dd", 39.0, Q_MARK)))
    text = fix_error(read, driver, nprocs=2, timeout=120)
    assert "exceeded" not in text  # not the timeout: the job stopped
    assert "Fix tribocharge (id tribo): restart file holds per-atom data of another layout" in text
    assert "for atom 1 (38 values, expected 40, 125 or 367" in text


def test_fresh_area_restart_of_the_12_double_layout_stops_with_its_name(tmp_path, driver):
    """A law fresh_area restart of global layout 3 (episodes of 12 doubles, before the
    footprint anchor): made by patching this build's version 4 to 3; reading it back under
    law fresh_area stops with an error naming the layout."""
    write, read = _restart_decks(tmp_path, GOOD_TRIBO + " law fresh_area")
    run_deck(write, driver=driver)
    data = (tmp_path / "bad.restart").read_bytes()
    head = struct.pack("<dd", 4.0, 1.0)  # the fix's global data: version 4, one mesh
    assert data.count(head) == 1
    (tmp_path / "bad.restart").write_bytes(data.replace(head, struct.pack("<dd", 3.0, 1.0)))
    text = fix_error(read, driver, timeout=120)
    assert "fresh-area episodes of the 12-double layout (restart version 3" in text
