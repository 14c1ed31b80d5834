"""Locate, build and find the plugin driver ``liggghts-tribo``.

The known place of the build is, in order:

1. ``$TRIBODEM_PLUGIN_BUILD`` if set;
2. ``liggghts_plugin/build/`` of the source tree, when tribodem runs from a clone
   (``pip install -e .``);
3. ``$XDG_DATA_HOME/tribodem/plugin-build`` (default ``~/.local/share/...``).

:func:`find_driver` also honours ``$TRIBODEM_DRIVER`` (an explicit path to the
executable) and finally ``liggghts-tribo`` on ``PATH``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from tribodem.errors import EngineError

__all__ = ["DRIVER_NAME", "build_plugin", "default_build_dir", "find_driver", "plugin_source_dir"]

DRIVER_NAME = "liggghts-tribo"
"""File name of the driver executable."""

_BUILD_HINT = (
    "build it with `tribodem build-plugin` (needs cmake, g++, libliggghts-dev, libopenmpi-dev)"
)


def plugin_source_dir() -> Path | None:
    """Return the ``liggghts_plugin/`` source directory, or None if not available.

    ``$TRIBODEM_PLUGIN_SOURCE`` overrides; otherwise the directory next to the
    ``src/`` of a source checkout is used.
    """
    env = os.environ.get("TRIBODEM_PLUGIN_SOURCE")
    if env:
        return Path(env)
    candidate = Path(__file__).resolve().parents[3] / "liggghts_plugin"
    return candidate if (candidate / "CMakeLists.txt").is_file() else None


def default_build_dir() -> Path:
    """Return the directory where the plugin is (or will be) built."""
    env = os.environ.get("TRIBODEM_PLUGIN_BUILD")
    if env:
        return Path(env)
    source = plugin_source_dir()
    if source is not None and os.access(source, os.W_OK):
        return source / "build"
    data_home = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(data_home) / "tribodem" / "plugin-build"


def _is_executable(path: Path) -> bool:
    return path.is_file() and os.access(path, os.X_OK)


def find_driver() -> Path:
    """Return the path of the ``liggghts-tribo`` executable.

    Raises
    ------
    EngineError
        If no driver is found; the message says where it looked and how to build it.
    """
    env = os.environ.get("TRIBODEM_DRIVER")
    if env:
        path = Path(env)
        if not _is_executable(path):
            raise EngineError(
                f"$TRIBODEM_DRIVER={env}: not an executable file; unset it or {_BUILD_HINT}"
            )
        return path
    looked = []
    for build in (default_build_dir(),):
        candidate = build / DRIVER_NAME
        looked.append(str(candidate))
        if _is_executable(candidate):
            return candidate
    on_path = shutil.which(DRIVER_NAME)
    if on_path:
        return Path(on_path)
    raise EngineError(
        f"{DRIVER_NAME} not found (looked in {', '.join(looked)} and on PATH); {_BUILD_HINT}"
    )


def build_plugin(
    build_dir: Path | None = None,
    source_dir: Path | None = None,
    jobs: int = 2,
    build_type: str = "Release",
    quiet: bool = True,
) -> Path:
    """Configure (CMake, with its ABI check) and build the plugin; return the driver path.

    Parameters
    ----------
    build_dir : Path, optional
        Build directory; default :func:`default_build_dir`.
    source_dir : Path, optional
        ``liggghts_plugin/`` sources; default :func:`plugin_source_dir`.
    jobs : int
        Parallel compile jobs.
    build_type : str
        CMake build type.
    quiet : bool
        Capture the tool output (shown only on failure).

    Raises
    ------
    EngineError
        If cmake is missing, the sources are not found, or configure/build fails
        (the message carries the tail of the tool output).
    """
    source = source_dir or plugin_source_dir()
    if source is None or not (Path(source) / "CMakeLists.txt").is_file():
        raise EngineError(
            "liggghts_plugin/CMakeLists.txt not found; run from a tribodem source checkout "
            "or set $TRIBODEM_PLUGIN_SOURCE to the liggghts_plugin directory"
        )
    cmake = shutil.which("cmake")
    if cmake is None:
        raise EngineError("cmake not found on PATH; install it with `apt-get install cmake g++`")
    build = Path(build_dir) if build_dir else default_build_dir()
    build.mkdir(parents=True, exist_ok=True)
    steps = [
        [cmake, "-S", str(source), "-B", str(build), f"-DCMAKE_BUILD_TYPE={build_type}"],
        [cmake, "--build", str(build), "--parallel", str(jobs)],
    ]
    for cmd in steps:
        proc = subprocess.run(cmd, capture_output=quiet, text=True, check=False)
        if proc.returncode != 0:
            tail = ""
            if quiet:
                lines = (proc.stdout + proc.stderr).strip().splitlines()
                tail = " | ".join(line.strip() for line in lines[-12:])
            raise EngineError(
                f"plugin build failed in {build} at `{' '.join(cmd[1:3])}` "
                f"(exit {proc.returncode}): {tail}"
            )
    driver = build / DRIVER_NAME
    if not _is_executable(driver):
        raise EngineError(
            f"plugin build finished but {driver} is missing; remove {build} and retry"
        )
    return driver
