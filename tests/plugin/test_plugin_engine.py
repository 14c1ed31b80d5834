"""tribodem.engine: finding the driver, MPI launch line, LIGGGHTS error extraction."""

from __future__ import annotations

import json
import os

import pytest

from tribodem.cli import main
from tribodem.engine import find_driver, liggghts_errors, mpi_launcher
from tribodem.errors import EngineError


def test_find_driver_explains_a_bad_override(tmp_path, monkeypatch):
    bogus = tmp_path / "liggghts-tribo"
    bogus.write_text("not executable")
    monkeypatch.setenv("TRIBODEM_DRIVER", str(bogus))
    with pytest.raises(EngineError, match="tribodem build-plugin"):
        find_driver()


def test_find_driver_reports_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.delenv("TRIBODEM_DRIVER", raising=False)
    monkeypatch.setenv("TRIBODEM_PLUGIN_BUILD", str(tmp_path / "nowhere"))
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(EngineError) as info:
        find_driver()
    assert str(tmp_path / "nowhere" / "liggghts-tribo") in str(info.value)


def test_liggghts_errors_are_extracted_once_in_order():
    text = "step\nERROR: first (a.cpp:1)\nx\nERROR on proc 1: second\nERROR: first (a.cpp:1)\n"
    assert liggghts_errors(text) == ["ERROR: first (a.cpp:1)", "ERROR on proc 1: second"]


def test_mpi_launcher():
    assert mpi_launcher(1) == []
    cmd = mpi_launcher(2)
    assert cmd[-2:] == ["-np", "2"] and "--oversubscribe" not in cmd
    assert "--oversubscribe" in mpi_launcher(2, oversubscribe=True)
    assert ("--allow-run-as-root" in cmd) == (os.geteuid() == 0)
    with pytest.raises(EngineError):
        mpi_launcher(0)


@pytest.mark.liggghts
def test_impact_cli_json_keys(driver, capsys):
    assert (
        main(["impact", "--diameter", "4e-4", "--velocity", "0.5", "--impacts", "2", "--json"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    print(json.dumps(out))
    assert set(out) == {"impacts", "analytic", "q_inf"}
    assert len(out["impacts"]) == 2
    for row in [*out["impacts"], out["analytic"]]:
        assert set(row) == {"charge", "max_overlap", "max_area"}
    assert out["impacts"][0]["charge"] == pytest.approx(out["analytic"]["charge"], rel=5e-3, abs=0)


def test_impact_cli_rejects_unknown_override(capsys):
    code = main(["impact", "--diameter", "4e-4", "--velocity", "1", "--set", "k_x=1"])
    assert code != 0
    err = capsys.readouterr().err
    assert "--set k_x: unknown key" in err
