"""Files shipped inside the ``tribodem`` package, found with :mod:`importlib.resources`.

- ``tribodem/templates/``: the Jinja2 deck templates (``drum.j2``, ``impact.in.j2``);
- ``tribodem/liggghts_plugin/``: the plugin sources ``tribodem build-plugin`` compiles
  (``CMakeLists.txt``, ``src/``, ``cmake/``, ``tests/``);
- ``tribodem/data/advise_table.json``: the measured table of ``tribodem advise``
  (written by ``benchmarks/study_summary.py``).

In the source tree ``src/tribodem/templates`` and ``src/tribodem/liggghts_plugin`` are
symbolic links to the top-level ``templates/`` and ``liggghts_plugin/`` (the one copy of
those files), so an editable install reads them in place; a wheel holds copies
(``[tool.setuptools.package-data]`` in ``pyproject.toml``). This module is the only place
that knows where package data live.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from tribodem.errors import TribodemError

__all__ = [
    "PLUGIN_PARTS",
    "advise_table",
    "package_path",
    "plugin_source",
    "plugin_source_files",
    "templates_dir",
]

PLUGIN_PARTS = ("CMakeLists.txt", "src", "cmake", "tests")
"""What of ``liggghts_plugin/`` is shipped and built (never its ``build/``)."""


def package_path(*parts: str) -> Path:
    """Return the file-system path of ``tribodem/<parts...>`` (it may not exist).

    Raises
    ------
    TribodemError
        If tribodem is not installed as plain files (e.g. imported from a zip archive).
    """
    node = resources.files("tribodem").joinpath(*parts)
    if not isinstance(node, Path):
        raise TribodemError(
            f"tribodem package data {node}: not a file on disk; install tribodem unpacked "
            "(pip install tribodem), not as a zip archive"
        )
    return node


def templates_dir() -> Path:
    """Directory of the Jinja2 deck templates."""
    return package_path("templates")


def plugin_source() -> Path:
    """Directory of the shipped plugin sources (holds ``CMakeLists.txt``)."""
    return package_path("liggghts_plugin")


def advise_table() -> Path:
    """The measured table ``tribodem advise`` and ``deck``'s advice read."""
    return package_path("data", "advise_table.json")


def plugin_source_files(root: Path) -> list[Path]:
    """Files of the plugin sources under ``root`` (:data:`PLUGIN_PARTS`), sorted."""
    files: list[Path] = []
    for part in PLUGIN_PARTS:
        path = root / part
        if path.is_file():
            files.append(path)
        elif path.is_dir():
            files.extend(p for p in path.rglob("*") if p.is_file() and "__pycache__" not in p.parts)
    return sorted(files)
