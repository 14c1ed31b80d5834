"""The run directory's one owner, :mod:`tribodem.run_layout`: the run.json reader and writer,
the file names every module takes from it, and the template writing the same names."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

import tribodem
from tribodem import run_layout as rl
from tribodem.analysis.manifest import load_manifest
from tribodem.deck.rundir import read_manifest, update_manifest
from tribodem.deck.runfiles import run_dir_owned
from tribodem.errors import CaseError, OutputError
from tribodem.resources import templates_dir
from tribodem.sweep import point_status

SRC = Path(tribodem.__file__).parent


def _sample() -> dict:
    """A run.json as ``tribodem deck`` writes it (a subset of the keys), after a run."""
    return {
        "case_name": "café",
        "engine": "liggghts",
        "status": "complete",
        "tribodem_version": "0.0",
        "source": None,
        "overrides": ["drum.rpm=40"],
        "dump_glob": rl.DUMP_GLOB,
        "log": rl.LOG_NAME,
        "timestep": 6.25e-7,
        "rotate_steps": 160000,
        "thermo_columns": dict(rl.DEFAULT_THERMO_COLUMNS),
        "dump_columns": dict(rl.DEFAULT_DUMP_COLUMNS),
        "particle_types": {"1": {"name": "p1", "area": 3.63e-7, "mass": 2.76e-8}},
        "drum": {"diameter": 3e-3},
        "charge_start_step": 5000,
        "force_gain": True,
        "user_key": [1, 2],  # unknown keys are kept as they are
    }


def test_writer_then_reader_round_trips(tmp_path):
    data = _sample()
    path = rl.save_run_json(tmp_path, data)
    assert path == tmp_path / "run.json"
    assert path.read_text(encoding="utf-8") == json.dumps(data, indent=2) + "\n"
    assert rl.load_run_json(tmp_path) == data
    assert not (tmp_path / "run.json.tmp").exists()
    new = rl.update_run_json(tmp_path, status="running", nprocs=4)
    assert new == {**data, "status": "running", "nprocs": 4}
    assert rl.load_run_json(tmp_path) == new


@pytest.mark.parametrize(
    ("field", "value", "named"),
    [
        ("timestep", "6e-7", "'timestep'"),
        ("timestep", True, "'timestep'"),
        ("charge_start_step", 5000.5, "'charge_start_step'"),
        ("particle_types", [], "'particle_types'"),
        ("status", 3, "'status'"),
        ("force_gain", 1, "'force_gain'"),
        ("particle_types", {"1": 7}, "'particle_types.1'"),
        ("thermo_columns", {"time": 1}, "'thermo_columns.time'"),
    ],
)
def test_reader_rejects_a_damaged_field_in_one_line(tmp_path, field, value, named):
    data = _sample()
    data[field] = value
    (tmp_path / "run.json").write_text(json.dumps(data))
    with pytest.raises(rl.RunJsonError) as err:
        rl.load_run_json(tmp_path)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"{tmp_path / 'run.json'}: field {named}")
    assert err.value.field == named.strip("'") and err.value.reason == "field"


@pytest.mark.parametrize(
    ("content", "reason", "says"),
    [
        (None, "missing", "no run.json"),
        (b'{"timestep": 1e-6', "json", "not valid JSON"),
        (b"\x80\x81 binary", "json", "not valid JSON"),
        (b"[1, 2]", "object", "not an object"),
    ],
)
def test_reader_rejects_a_damaged_file_in_one_line(tmp_path, content, reason, says):
    if content is not None:
        (tmp_path / "run.json").write_bytes(content)
    with pytest.raises(rl.RunJsonError) as err:
        rl.load_run_json(tmp_path, fix="do X")
    msg = str(err.value)
    assert "\n" not in msg and str(tmp_path) in msg and says in msg and msg.endswith("; do X")
    assert err.value.reason == reason and err.value.field is None


def test_writer_refuses_a_bad_field_and_writes_nothing(tmp_path):
    with pytest.raises(rl.RunJsonError, match="'natoms'"):
        rl.save_run_json(tmp_path, {"natoms": "12"})
    assert not (tmp_path / "run.json").exists()


def test_every_reader_goes_through_the_one_reader(tmp_path):
    data = _sample()
    data["timestep"] = "fast"
    (tmp_path / "run.json").write_text(json.dumps(data))
    for read in (load_manifest, read_manifest):
        with pytest.raises(CaseError, match=r"run\.json: field 'timestep' = 'fast' must be"):
            read(tmp_path)
    with pytest.raises(CaseError, match="'timestep'"):
        update_manifest(tmp_path, status="x")
    with pytest.raises(OutputError, match=r"unreadable \(field 'timestep' = 'fast'"):
        run_dir_owned(tmp_path, force=True)
    assert point_status(tmp_path) == "missing"


def _string_literals(path: Path) -> list[tuple[int, str]]:
    """(line, value) of every plain string constant of a module: no docstring, no part of
    an f-string (messages)."""
    tree = ast.parse(path.read_text())
    skip: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            skip.update(id(v) for v in node.values)
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr):
            skip.add(id(body[0].value))
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in skip
    ]


OTHERS = {"run_layout.py", "engine/run.py"}
"""The owner, and ``run_deck``'s default ``-log`` name (any deck's, LIGGGHTS' own default)."""


def test_run_file_names_are_written_only_by_the_owner():
    names = {rl.MANIFEST, rl.LOG_NAME, rl.DUMP_GLOB, rl.BED_DUMP, rl.DECK_NAME, rl.DRUM_STL}
    found = []
    for path in sorted(SRC.rglob("*.py")):
        if path.relative_to(SRC).as_posix() in OTHERS or "cli" in path.parts:
            continue
        found += [
            f"{path.relative_to(SRC)}:{line}: {value!r}"
            for line, value in _string_literals(path)
            if value in names
        ]
    assert found == []


def test_run_statuses_are_written_only_by_the_owner(tmp_path):
    """Every ``status`` word (run.json's and a sweep point's) is run_layout's constant: no
    module spells one as a literal, and point_status reports only those words."""
    assert rl.RUN_STATUSES == ("rendered", "running", "interrupted", "failed", "complete")
    assert set(rl.POINT_STATUSES) == {*rl.RUN_STATUSES, "analysed", "missing"}
    found = [
        f"{path.relative_to(SRC)}:{line}: {value!r}"
        for path in sorted(SRC.rglob("*.py"))
        if path.name != "run_layout.py"
        for line, value in _string_literals(path)
        if value in rl.POINT_STATUSES
    ]
    assert found == []
    run = tmp_path / "r"
    run.mkdir()
    rl.save_run_json(run, {**_sample(), "status": rl.STATUS_RUNNING})
    assert point_status(run) == rl.STATUS_RUNNING
    (run / rl.DONE_FILE).write_text("")  # the deck's end marker: complete, whatever run.json says
    assert point_status(run) == rl.STATUS_COMPLETE
    (run / rl.ANALYSIS_DIR).mkdir()
    (run / rl.FIT_FILE).write_text("{}")
    assert point_status(run) == rl.STATUS_ANALYSED
    rl.save_run_json(run, {**_sample(), "status": "done"})  # an older reference run
    (run / rl.DONE_FILE).unlink()
    assert point_status(run) == rl.STATUS_ANALYSED


def test_only_mesh_io_writes_stl_text():
    writers = [
        str(p.relative_to(SRC))
        for p in SRC.rglob("*.py")
        if "endsolid" in p.read_text() and p.name != "io.py"
    ]
    assert writers == []


def test_the_template_writes_the_names_of_the_layout():
    deck = (templates_dir() / "drum.j2").read_text()
    for name in (
        rl.DUMP_GLOB,
        rl.VTK_GLOB,
        rl.SETTLED_RESTART,
        rl.PERIODIC_RESTART_GLOB,
        rl.CHARGE_START_FILE,
        rl.DONE_FILE,
    ):
        assert name in deck, name
    assert rl.dump_file(120) == "post/dump.120.txt"
    assert rl.DUMP_COLUMNS[: len(rl.BED_COLUMNS)] == rl.BED_COLUMNS
    assert rl.DUMP_COLUMNS[len(rl.BED_COLUMNS) :] == tuple(rl.DEFAULT_DUMP_COLUMNS.values())
