"""Every output path a command writes is checked first: a bad one is a single error line naming
the option and the path (exit code != 0, no traceback), and nothing is written."""

from __future__ import annotations

import os

import pytest
import trimesh
from tests.deck.conftest import case_text

from tribodem.cli import main
from tribodem.errors import OutputError
from tribodem.outpaths import check_output_dir, check_output_file


@pytest.fixture
def place(tmp_path, monkeypatch):
    """tmp_path as the working folder, with a regular file ``afile`` and a folder ``adir``."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("keep")
    (tmp_path / "adir").mkdir()
    return tmp_path


def _snapshot(root):
    return sorted(
        (p.relative_to(root).as_posix(), p.read_bytes() if p.is_file() else b"")
        for p in root.rglob("*")
        if "tribodem-cache" not in p.parts
    )


def _refused(capsys, argv, *needles) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code != 0 and "Traceback" not in err, err
    assert len([ln for ln in lines if "error" in ln]) == 1 and "error:" in lines[-1], err
    for n in needles:
        assert n in lines[-1], lines[-1]
    return lines[-1]


LONG = "a" * 300  # longer than NAME_MAX (255) on every Linux file system

BAD_FILES = [
    ("", "empty path"),
    ("afile/sub.stl", "afile is a file"),
    ("afile/deeper/sub.stl", "afile is a file"),
    ("adir", "is a folder"),
    ("adir/", "is a folder"),
    ("missing/out.stl", "does not exist"),
    ("/proc/tribodem-x.stl", "cannot create files in /proc"),
    (f"{LONG}.stl", "longer than"),
]


@pytest.mark.parametrize(("path", "why"), BAD_FILES)
def test_bad_output_files(place, path, why):
    if path.startswith("/proc") and not os.path.isdir("/proc"):
        pytest.skip("no /proc on this system")
    with pytest.raises(OutputError, match=why) as exc:
        check_output_file(path, force=True)
    shown = path if path.strip() else repr(path)
    assert "\n" not in str(exc.value) and str(exc.value).startswith(f"-o {shown}:")


def test_existing_files_need_force(place):
    with pytest.raises(OutputError, match="exists; pass --force"):
        check_output_file("afile", force=False)
    assert check_output_file("afile", force=True) == place.joinpath("afile").relative_to(place)
    assert str(check_output_file("adir/new.stl", force=False)) == "adir/new.stl"
    os.symlink("nowhere", "dangling")
    with pytest.raises(OutputError, match="not a regular file"):
        check_output_file("dangling", force=True)
    assert not list(place.glob("**/.tribodem-probe-*"))  # the probe files are removed


@pytest.mark.parametrize(
    ("path", "why"),
    [
        ("", "empty path"),
        ("   ", "empty path"),
        ("afile", "not a folder"),
        ("afile/run", "afile is a file"),
        ("/proc/tribodem-x", "cannot create files in /proc"),
        (f"new/{LONG}/run", "longer than"),
    ],
)
def test_bad_output_folders(place, path, why):
    with pytest.raises(OutputError, match=why) as exc:
        check_output_dir(path, "--workdir")
    shown = path if path.strip() else repr(path)
    assert "\n" not in str(exc.value) and str(exc.value).startswith(f"--workdir {shown}:")
    assert sorted(os.listdir(place)) == ["adir", "afile"]


def test_good_output_folders(place):
    for path in ("adir", "new", "new/deeper/run", "."):
        assert str(check_output_dir(path)) == path
    assert sorted(os.listdir(place)) == ["adir", "afile"]  # checking creates nothing


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_unwritable_folder(place):
    ro = place / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(OutputError, match="cannot create files in"):
            check_output_file(ro / "x.stl", force=False)
        with pytest.raises(OutputError, match="cannot create files in"):
            check_output_dir(ro / "run")
    finally:
        ro.chmod(0o700)


@pytest.fixture
def mesh_file(place):
    path = place / "p.stl"
    trimesh.creation.icosphere(subdivisions=1, radius=1e-4).export(path)
    return path


@pytest.mark.parametrize(("path", "why"), BAD_FILES)
def test_every_command_refuses_a_bad_file(place, mesh_file, capsys, path, why):
    if path.startswith("/proc") and not os.path.isdir("/proc"):
        pytest.skip("no /proc on this system")
    before = _snapshot(place)
    commands = [
        ["drum", "-o", path, "--force"],
        ["shape", "pei2015-dmax-I", "-o", path, "--force"],
        ["spheres", str(mesh_file), "-n", "1", "-o", path, "--force"],
        ["spheres", str(mesh_file), "-n", "1", "--template", path, "--force"],
        ["compare", "no-such-run", "-o", path, "--force"],
        ["compare", "no-such-run", "-o", "ok.png", "--csv", path, "--force"],
    ]
    for argv in commands:
        _refused(capsys, argv, why)
    assert _snapshot(place) == before


@pytest.mark.parametrize(
    ("path", "why"),
    [
        ("", "empty path"),
        ("afile", "not a folder"),
        ("afile/run", "afile is a file"),
        ("/proc/tribodem-x", "cannot create files in /proc"),
    ],
)
def test_deck_run_and_impact_refuse_a_bad_folder(place, mesh_file, capsys, path, why):
    if path.startswith("/proc") and not os.path.isdir("/proc"):
        pytest.skip("no /proc on this system")
    case = place / "c.toml"
    case.write_text(case_text(mesh_file))
    before = _snapshot(place)
    shown = path or "''"
    _refused(capsys, ["deck", str(case), "-o", path, "--force", "--quiet"], f"-o {shown}:", why)
    for engine in ("reference", "liggghts"):
        argv = ["run", str(case), "--engine", engine, "-o", path, "--force", "--quiet"]
        _refused(capsys, argv, f"-o {shown}:", why)
    argv = ["impact", "--diameter", "1e-4", "--velocity", "1", "--workdir", path]
    _refused(capsys, argv, f"--workdir {shown}:", why)
    assert _snapshot(place) == before


def test_run_without_output_refuses_a_file_named_runs(place, mesh_file, capsys):
    case = place / "c.toml"
    case.write_text(case_text(mesh_file))
    (place / "runs").write_text("not a folder")
    _refused(capsys, ["run", str(case), "--engine", "reference", "--quiet"], "runs is a file")
    assert (place / "runs").read_text() == "not a folder"
