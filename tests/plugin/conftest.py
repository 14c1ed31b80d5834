"""Fixtures of the plugin tests: the liggghts-tribo driver, built once per session."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from tribodem.engine import build_plugin, find_driver
from tribodem.errors import EngineError


@pytest.fixture(scope="session")
def driver() -> Path:
    """Path of liggghts-tribo: found if built from these sources (``tribodem build-plugin``,
    run by ``make test``), else built now, once per session, into the known build directory
    outside the source tree ($TRIBODEM_PLUGIN_BUILD, else $XDG_DATA_HOME/tribodem/plugin-build)."""
    try:
        return find_driver()
    except EngineError:
        pass
    if shutil.which("liggghts") is None and not Path("/usr/include/liggghts/lammps.h").is_file():
        pytest.skip(
            "Debian's LIGGGHTS 3.8 is not installed (apt-get install liggghts libliggghts-dev)"
        )
    return build_plugin()
