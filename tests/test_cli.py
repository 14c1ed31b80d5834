"""The CLI: every subcommand has a handler and --help; errors exit non-zero without traceback."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import trimesh

from tribodem.cli import COMMANDS, build_parser, main
from tribodem.errors import EXIT_FAILURE


def test_every_subcommand_has_handler_and_help(capsys):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    # module build_plugin registers the command build-plugin
    assert set(sub.choices) == {name.replace("_", "-") for name in COMMANDS}
    for name, p in sub.choices.items():
        assert callable(p.get_default("func")), name
        with pytest.raises(SystemExit) as exc:
            main([name, "--help"])
        assert exc.value.code == 0
    assert "usage" in capsys.readouterr().out
    # the top-level help formats every subcommand's one-line help (a bare "%" breaks it)
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert all(name in out for name in sub.choices)


def test_version(capsys):
    with pytest.raises(SystemExit):
        main(["--version"])
    assert capsys.readouterr().out.startswith("tribodem ")


def test_describe_json_keys_and_values(tmp_path, capsys):
    a, b, c = 1e-4, 2e-4, 3e-4
    path = tmp_path / "box.stl"
    trimesh.creation.box((a, b, c)).export(path)
    assert main(["describe", str(path), "--json", "--density", "2000"]) == 0
    rec = json.loads(capsys.readouterr().out)
    for key in (
        "volume",
        "area",
        "d_max",
        "d32",
        "sphericity",
        "dv",
        "mass",
        "center_of_mass",
        "inertia",
        "principal_moments",
        "principal_axes",
    ):
        assert key in rec
    assert rec["mass"] == pytest.approx(2000 * a * b * c, rel=1e-6, abs=0)
    assert rec["inertia"][0][0] == pytest.approx(
        rec["mass"] / 12 * (b * b + c * c), rel=1e-6, abs=0
    )
    assert len(rec["principal_axes"]) == 3


def test_describe_bad_mesh_is_one_line_error(tmp_path):
    path = tmp_path / "empty.stl"
    path.write_bytes(b"")
    proc = subprocess.run(
        [sys.executable, "-m", "tribodem.cli", "describe", str(path)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == EXIT_FAILURE
    assert "Traceback" not in proc.stderr
    assert str(path) in proc.stderr and "empty" in proc.stderr


def test_drum_cli_refuses_overwrite(tmp_path, capsys):
    out = tmp_path / "drum.stl"
    assert main(["drum", "-o", str(out), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["triangles"] == 504 and rec["watertight"]
    assert main(["drum", "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["drum", "--triangles", "503", "-o", str(tmp_path / "x.stl")]) == EXIT_FAILURE


def test_drum_cli_catches_mm_units(tmp_path, capsys):
    assert main(["drum", "--diameter", "3", "-o", str(tmp_path / "d.stl")]) == EXIT_FAILURE
    assert "metres" in capsys.readouterr().err
