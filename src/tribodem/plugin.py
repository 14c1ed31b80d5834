"""Build and find the plugin driver ``liggghts-tribo``: its one owner.

The deck needs the driver when it is rendered (``job.slurm`` names the one found then:
:func:`tribodem.deck.slurm.render_time_driver`), the engines when they run
(:mod:`tribodem.engine.liggghts`, :func:`tribodem.engine.run.run_deck`); so it lives
beside both, importing neither (``tribodem.engine.plugin`` and ``tribodem.engine``
re-export it).

The plugin sources ship inside the package (:func:`tribodem.resources.plugin_source`;
``$TRIBODEM_PLUGIN_SOURCE`` overrides). They are built, never in the source tree nor in
site-packages, into the known build directory:

1. ``$TRIBODEM_PLUGIN_BUILD`` if set;
2. else ``$XDG_DATA_HOME/tribodem/plugin-build`` (default ``~/.local/share/tribodem/plugin-build``).

A build made by :func:`build_plugin` leaves a stamp (:data:`STAMP_NAME`: the SHA-256 of the
sources it compiled); :func:`find_driver` refuses a driver whose stamp does not match the
current sources (a build of another tribodem version or of edited sources), so a stale
plugin never runs silently. :func:`find_driver` also honours ``$TRIBODEM_DRIVER`` (an
explicit path to the executable, not checked against the sources) and finally
``liggghts-tribo`` on ``PATH``.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

from tribodem import resources
from tribodem.errors import EngineError

__all__ = [
    "DRIVER_NAME",
    "STAMP_NAME",
    "build_plugin",
    "default_build_dir",
    "find_driver",
    "plugin_source_dir",
    "sources_digest",
]

DRIVER_NAME = "liggghts-tribo"
"""File name of the driver executable."""
STAMP_NAME = "tribodem-build.json"
"""File in the build directory naming the sources a :func:`build_plugin` compiled."""

_BUILD_HINT = (
    "build it with `tribodem build-plugin` (needs cmake, g++, libliggghts-dev, libopenmpi-dev)"
)


def plugin_source_dir() -> Path | None:
    """Return the ``liggghts_plugin/`` source directory, or None if not available.

    ``$TRIBODEM_PLUGIN_SOURCE`` overrides; otherwise the sources shipped in the package.
    """
    env = os.environ.get("TRIBODEM_PLUGIN_SOURCE")
    if env:
        return Path(env)
    candidate = resources.plugin_source()
    return candidate if (candidate / "CMakeLists.txt").is_file() else None


def default_build_dir() -> Path:
    """Return the directory where the plugin is (or will be) built.

    ``$TRIBODEM_PLUGIN_BUILD``, else ``$XDG_DATA_HOME/tribodem/plugin-build`` (an unset,
    empty or relative ``XDG_DATA_HOME`` means ``~/.local/share``, as the XDG spec says).
    """
    env = os.environ.get("TRIBODEM_PLUGIN_BUILD")
    if env:
        return Path(env)
    data_home = os.environ.get("XDG_DATA_HOME", "")
    base = Path(data_home) if os.path.isabs(data_home) else Path.home() / ".local" / "share"
    return base / "tribodem" / "plugin-build"


def sources_digest(source: Path) -> str:
    """SHA-256 over the relative names and contents of the plugin sources in ``source``."""
    h = hashlib.sha256()
    for path in resources.plugin_source_files(source):
        h.update(path.relative_to(source).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def _is_executable(path: Path) -> bool:
    return path.is_file() and os.access(path, os.X_OK)


def _stale_reason(build: Path) -> str | None:
    """Why the build in ``build`` is not of the current sources, or None if it is (or unknown).

    A build without a stamp (configured by hand with cmake) is accepted as it is.
    """
    stamp = build / STAMP_NAME
    source = plugin_source_dir()
    if not stamp.is_file() or source is None or not (source / "CMakeLists.txt").is_file():
        return None
    try:
        built = json.loads(stamp.read_text()).get("sources_sha256")
    except (OSError, ValueError, AttributeError):
        return f"its stamp {stamp} is unreadable"
    if built != sources_digest(source):
        return f"it was built from other plugin sources than {source} (another tribodem version?)"
    return None


def find_driver() -> Path:
    """Return the path of the ``liggghts-tribo`` executable.

    Raises
    ------
    EngineError
        If no driver is found, or the one in the build directory was built from other
        sources; the message says where it looked and how to build it.
    """
    env = os.environ.get("TRIBODEM_DRIVER")
    if env:
        path = Path(env)
        if not _is_executable(path):
            raise EngineError(
                f"$TRIBODEM_DRIVER={env}: not an executable file; unset it or {_BUILD_HINT}"
            )
        return path
    build = default_build_dir()
    candidate = build / DRIVER_NAME
    if _is_executable(candidate):
        stale = _stale_reason(build)
        if stale is not None:
            raise EngineError(f"{candidate}: {stale}; rebuild it with `tribodem build-plugin`")
        return candidate
    on_path = shutil.which(DRIVER_NAME)
    if on_path:
        return Path(on_path)
    raise EngineError(f"{DRIVER_NAME} not found (looked in {candidate} and on PATH); {_BUILD_HINT}")


def _forget_other_source(build: Path, source: Path) -> None:
    """Drop CMake's cache when ``build`` was configured from another source directory.

    CMake refuses to reuse a build directory for a new source path (a reinstalled
    package, another checkout); only its own ``CMakeCache.txt`` and ``CMakeFiles/`` go.
    """
    cache = build / "CMakeCache.txt"
    if not cache.is_file():
        return
    home = None
    for line in cache.read_text(errors="replace").splitlines():
        if line.startswith("CMAKE_HOME_DIRECTORY:"):
            home = line.split("=", 1)[1].strip()
            break
    if home is not None and Path(home).resolve() == source.resolve():
        return
    cache.unlink()
    shutil.rmtree(build / "CMakeFiles", ignore_errors=True)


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
    source = Path(source_dir) if source_dir else plugin_source_dir()
    if source is None or not (source / "CMakeLists.txt").is_file():
        raise EngineError(
            f"{source or resources.plugin_source()}/CMakeLists.txt not found; reinstall "
            "tribodem or set $TRIBODEM_PLUGIN_SOURCE to a liggghts_plugin directory"
        )
    cmake = shutil.which("cmake")
    if cmake is None:
        raise EngineError("cmake not found on PATH; install it with `apt-get install cmake g++`")
    build = Path(build_dir) if build_dir else default_build_dir()
    try:
        build.mkdir(parents=True, exist_ok=True)
        lock = (build / ".tribodem-build.lock").open("w")
    except OSError as exc:
        raise EngineError(
            f"plugin build directory {build}: {exc.strerror}; "
            "pass --build-dir or set $TRIBODEM_PLUGIN_BUILD to a writable directory"
        ) from None
    with lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # one build at a time in one directory
        return _build_locked(cmake, source, build, jobs, build_type, quiet)


def _build_locked(
    cmake: str, source: Path, build: Path, jobs: int, build_type: str, quiet: bool
) -> Path:
    _forget_other_source(build, source)
    (build / STAMP_NAME).unlink(missing_ok=True)
    digest = sources_digest(source)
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
    stamp = {"source": str(source), "sources_sha256": digest}
    (build / STAMP_NAME).write_text(json.dumps(stamp, indent=1) + "\n")
    return driver
