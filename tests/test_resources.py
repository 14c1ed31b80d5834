"""tribodem.resources: the package data resolve to real files, and the wheel ships them all."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

from tribodem import resources

ROOT = Path(__file__).resolve().parents[1]


def test_templates_resolve_to_the_deck_templates():
    tdir = resources.templates_dir()
    for name in ("drum.j2", "impact.in.j2"):
        assert (tdir / name).is_file()
        # one copy: the package's templates are the top-level templates/ of the design
        assert (tdir / name).read_bytes() == (ROOT / "templates" / name).read_bytes()


def test_plugin_sources_resolve_to_a_cmake_project():
    src = resources.plugin_source()
    cmake = src / "CMakeLists.txt"
    assert cmake.is_file() and "project(liggghts_tribo" in cmake.read_text()
    names = {p.relative_to(src).as_posix() for p in resources.plugin_source_files(src)}
    assert {"CMakeLists.txt", "cmake/abi_check.cpp", "src/fix_tribocharge.cpp"} <= names
    assert not [n for n in names if n.startswith("build/")]


def test_advise_table_is_the_measured_json_table():
    table = json.loads(resources.advise_table().read_text())
    assert 0.0 < table["tolerance"] < 1.0
    assert table["gain"]["calibration"] > 0.0


def test_plugin_source_files_lists_only_the_shipped_parts(tmp_path):
    for rel in ("CMakeLists.txt", "src/a.cpp", "src/sub/b.h", "tests/t.cpp", "build/x.o"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(rel)
    got = [p.relative_to(tmp_path).as_posix() for p in resources.plugin_source_files(tmp_path)]
    assert got == ["CMakeLists.txt", "src/a.cpp", "src/sub/b.h", "tests/t.cpp"]


def test_package_data_globs_cover_every_shipped_file():
    """Every file the package reads at run time matches a pyproject package-data glob
    (globbed as setuptools does, through the source tree's links)."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    pkg = ROOT / "src" / "tribodem"
    shipped = {
        p.relative_to(pkg).as_posix()
        for g in config["package-data"]["tribodem"]
        for p in pkg.glob(g)
        if p.is_file()
    }
    wanted = [
        *(resources.templates_dir() / n for n in ("drum.j2", "impact.in.j2")),
        resources.advise_table(),
        *resources.plugin_source_files(resources.plugin_source()),
    ]
    missing = [p for p in wanted if p.relative_to(pkg).as_posix() not in shipped]
    assert missing == []
    assert not [s for s in shipped if s.startswith("liggghts_plugin/build/")]
