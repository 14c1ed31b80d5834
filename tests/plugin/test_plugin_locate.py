"""Where the plugin is built and how its driver is found (no compiler needed)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from tribodem.cli import main
from tribodem.engine import plugin
from tribodem.errors import EngineError


@pytest.fixture
def fake_sources(tmp_path, monkeypatch):
    """A liggghts_plugin tree ($TRIBODEM_PLUGIN_SOURCE) and an empty known build dir."""
    src = tmp_path / "liggghts_plugin"
    (src / "src").mkdir(parents=True)
    (src / "CMakeLists.txt").write_text("project(x)\n")
    (src / "src" / "fix.cpp").write_text("int f() { return 1; }\n")
    build = tmp_path / "build"
    monkeypatch.setenv("TRIBODEM_PLUGIN_SOURCE", str(src))
    monkeypatch.setenv("TRIBODEM_PLUGIN_BUILD", str(build))
    monkeypatch.delenv("TRIBODEM_DRIVER", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "nobin"))
    return src, build


def _fake_driver(build: Path) -> Path:
    build.mkdir(parents=True, exist_ok=True)
    exe = build / plugin.DRIVER_NAME
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    return exe


def test_default_build_dir_is_outside_the_package(tmp_path, monkeypatch):
    monkeypatch.delenv("TRIBODEM_PLUGIN_BUILD", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    assert plugin.default_build_dir() == tmp_path / "data" / "tribodem" / "plugin-build"
    for unusable in ("", "relative/dir"):  # the XDG spec: ignore, use ~/.local/share
        monkeypatch.setenv("XDG_DATA_HOME", unusable)
        expect = tmp_path / "home" / ".local" / "share" / "tribodem" / "plugin-build"
        assert plugin.default_build_dir() == expect
    monkeypatch.setenv("TRIBODEM_PLUGIN_BUILD", str(tmp_path / "mine"))
    assert plugin.default_build_dir() == tmp_path / "mine"


def test_sources_digest_is_sha256_of_names_and_contents(fake_sources):
    src, _ = fake_sources
    h = hashlib.sha256()
    for rel in ("CMakeLists.txt", "src/fix.cpp"):  # sorted relative names
        h.update(rel.encode() + b"\0" + (src / rel).read_bytes() + b"\0")
    assert plugin.sources_digest(src) == h.hexdigest()
    (src / "build").mkdir()
    (src / "build" / "junk.o").write_bytes(b"\x00")  # a build inside is not a source
    assert plugin.sources_digest(src) == h.hexdigest()


def test_find_driver_takes_a_build_of_these_sources_and_refuses_a_stale_one(fake_sources, capsys):
    src, build = fake_sources
    exe = _fake_driver(build)
    assert plugin.find_driver() == exe  # no stamp: built by hand, accepted as it is
    stamp = {"source": str(src), "sources_sha256": plugin.sources_digest(src)}
    (build / plugin.STAMP_NAME).write_text(json.dumps(stamp))
    assert plugin.find_driver() == exe
    assert main(["build-plugin", "--where"]) == 0
    assert capsys.readouterr().out.strip() == str(exe)
    (src / "src" / "fix.cpp").write_text("int f() { return 2; }\n")  # sources edited
    with pytest.raises(EngineError, match=r"other plugin sources.*tribodem build-plugin"):
        plugin.find_driver()
    assert main(["build-plugin", "--where"]) != 0
    assert "other plugin sources" in capsys.readouterr().err


def test_find_driver_names_the_known_build_dir(fake_sources):
    _, build = fake_sources
    with pytest.raises(EngineError, match="tribodem build-plugin") as info:
        plugin.find_driver()
    assert str(build / plugin.DRIVER_NAME) in str(info.value)


def test_cmake_cache_of_another_source_is_dropped(fake_sources, tmp_path):
    src, build = fake_sources
    build.mkdir()
    (build / "CMakeFiles").mkdir()
    (build / "libkeep.so").write_text("")
    cache = build / "CMakeCache.txt"
    cache.write_text(f"FOO:BOOL=ON\nCMAKE_HOME_DIRECTORY:INTERNAL={src}\n")
    plugin._forget_other_source(build, src)
    assert cache.is_file() and (build / "CMakeFiles").is_dir()  # same source: kept
    cache.write_text(f"CMAKE_HOME_DIRECTORY:INTERNAL={tmp_path / 'old-venv'}\n")
    plugin._forget_other_source(build, src)
    assert not cache.exists() and not (build / "CMakeFiles").exists()
    assert (build / "libkeep.so").is_file()  # only CMake's own cache goes


def test_build_plugin_without_sources_says_how_to_fix(tmp_path, monkeypatch):
    monkeypatch.setenv("TRIBODEM_PLUGIN_SOURCE", str(tmp_path / "none"))
    with pytest.raises(EngineError, match=r"CMakeLists.txt not found.*TRIBODEM_PLUGIN_SOURCE"):
        plugin.build_plugin(build_dir=tmp_path / "b")
    assert not (tmp_path / "b").exists()
