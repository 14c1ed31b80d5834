"""Which files belong to a run, and how a rendered run replaces a folder without losing any other.

**Manifest rule.** ``run.json`` carries ``"written"``, what the run owns, as paths relative to
the run directory (``/``-separated):

``files``
    every file ``tribodem deck`` rendered, ``run.json`` included (exact names);
``patterns``
    the files later steps write: ``tribodem simulate`` (LIGGGHTS or the reference engine:
    ``log.liggghts``, ``log.stdout``, ``post/dump.<step>.txt``, ``post/vtk/particles_<step>.vtk``,
    ``restart/*.restart`` of the deck's names, ``charge_start.txt``, ``done.txt``), the SLURM
    job (``slurm-<id>.out``) and ``tribodem analyse`` (the exact names of ``analysis/``);
    a ``*`` matches within one path component only. They are :data:`GENERATED` at render
    time, so a step that writes a new name must add it there;
``dirs``
    the folders tribodem creates; they are removed only when nothing else is left in them.

``--force`` removes exactly the existing files that ``files`` or ``patterns`` name, nothing
else (a user's ``analysis/notes.txt`` or ``post/my_plot.png`` stays where it is), and only in
a folder whose ``run.json`` tribodem wrote (a JSON object with ``tribodem_version``); a
``run.json`` of an older version without ``written`` gets this version's rule, its rendered
files named from its particle types. A folder that is not empty and holds no such
``run.json`` is refused.

**Swap.** A run is rendered into a temporary folder and swapped in only once complete:

- a new ``RUN`` is rendered into the hidden sibling ``.RUN.tmp-XXXX`` (same parent, so same
  file system) and renamed to ``RUN``;
- an existing folder (empty, or a run replaced with ``--force``) is kept as it is (a
  symlink, a mount point, its permissions and the user's files stay); the run is rendered
  into ``RUN/.tribodem-render-XXXX``, then the old run's files move into
  ``RUN/.tribodem-old-XXXX``, the new ones move in, and the old ones are deleted.

If rendering or a move fails, the moves done are undone, the old run is left as it was and
the temporary folders are removed. Folders named ``.tribodem-render-*``/``.tribodem-old-*``
left by a killed render are removed by the next one.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path, PurePosixPath
from typing import Any

from tribodem.errors import OutputError
from tribodem.outpaths import check_output_dir
from tribodem.run_layout import (
    ANALYSIS_DIR,
    ANALYSIS_FILES,
    BED_COLUMNS,
    BED_DUMP,
    CASE_FILE,
    CHARGE_START_FILE,
    DECK_NAME,
    DONE_FILE,
    DRUM_STL,
    DUMP_GLOB,
    LOG_NAME,
    MANIFEST,
    PARTICLES_DIR,
    PERIODIC_RESTART_GLOB,
    POST_DIR,
    RESTART_DIR,
    SETTLED_RESTART,
    SLURM_SCRIPT,
    STDOUT_NAME,
    VTK_DIR,
    VTK_GLOB,
    RunJsonError,
    load_run_json,
)

__all__ = [
    "ANALYSIS_FILES",
    "BED_COLUMNS",
    "BED_DUMP",
    "GENERATED",
    "LOG_NAME",
    "MANIFEST",
    "OWNED_DIRS",
    "owned_files",
    "publish_run",
    "run_dir_owned",
    "written_record",
]

GENERATED = (
    f"{MANIFEST}.tmp",
    LOG_NAME,
    STDOUT_NAME,
    CHARGE_START_FILE,
    DONE_FILE,
    "slurm-*.out",
    DUMP_GLOB,
    BED_DUMP,
    VTK_GLOB,
    SETTLED_RESTART,
    PERIODIC_RESTART_GLOB,
    *(f"{ANALYSIS_DIR}/{name}" for name in ANALYSIS_FILES),
)
"""Patterns of the files the steps after ``tribodem deck`` write into a run."""
OWNED_DIRS = (ANALYSIS_DIR, PARTICLES_DIR, POST_DIR, VTK_DIR, RESTART_DIR)
"""Folders tribodem creates in a run (removed by ``--force`` only when left empty)."""
_LEGACY_FILES = (MANIFEST, CASE_FILE, DECK_NAME, DRUM_STL, SLURM_SCRIPT)
_RENDER_PREFIX = ".tribodem-render-"
_OLD_PREFIX = ".tribodem-old-"


def written_record(files: Iterable[str]) -> dict[str, list[str]]:
    """The ``run.json["written"]`` entry of a run that rendered ``files``."""
    return {"files": sorted(files), "patterns": list(GENERATED), "dirs": list(OWNED_DIRS)}


def _safe(rel: object, where: str) -> str:
    """``rel`` if it is a relative path inside the run (no ``..``), else OutputError."""
    p = PurePosixPath(str(rel))
    if not isinstance(rel, str) or not rel or p.is_absolute() or ".." in p.parts:
        raise OutputError(
            f"{where}: {rel!r} is not a path inside the run; tribodem will not replace "
            "this folder: choose another directory"
        )
    return str(p)


def _written(info: dict[str, Any], where: str) -> dict[str, list[str]]:
    """The manifest's ``written`` entry (checked), or this version's rule for older runs."""
    w = info.get("written")
    if w is None:
        files = list(_LEGACY_FILES)
        for entry in (info.get("particle_types") or {}).values():
            sph = entry.get("spheres_file") if isinstance(entry, dict) else None
            if isinstance(sph, str):
                files += [sph, str(PurePosixPath(sph).with_suffix(".stl"))]
        w = {"files": files, "patterns": list(GENERATED), "dirs": list(OWNED_DIRS)}
    if not isinstance(w, dict):
        raise OutputError(f"{where}: 'written' must be an object; choose another directory")
    out = {}
    for key in ("files", "patterns", "dirs"):
        items = w.get(key, [])
        if not isinstance(items, list):
            raise OutputError(f"{where}: written.{key} must be a list; choose another directory")
        out[key] = [_safe(x, f"{where} written.{key}") for x in items]
    return out


def owned_files(run_dir: Path, info: dict[str, Any]) -> list[str]:
    """The existing files of ``run_dir`` its manifest ``info`` names (relative, sorted)."""
    w = _written(info, str(run_dir / MANIFEST))
    found = {f for f in w["files"] if os.path.lexists(run_dir / f)}
    for pattern in w["patterns"]:
        found.update(
            str(PurePosixPath(Path(m).as_posix())) for m in glob.glob(pattern, root_dir=run_dir)
        )
    return sorted(f for f in found if not (run_dir / f).is_dir() or (run_dir / f).is_symlink())


def _tribodem_manifest(run_dir: Path, shown: str, option: str) -> dict[str, Any]:
    try:
        info: dict[str, Any] = dict(load_run_json(run_dir))
    except RunJsonError as exc:
        if exc.reason == "object":
            info = {}  # valid JSON but no object: not tribodem's (below)
        else:
            what = f"field {exc.field!r} {exc.problem}" if exc.field else exc.problem
            raise OutputError(
                f"{option} {shown}: {MANIFEST} is unreadable ({what}), so tribodem cannot "
                "tell which files the run wrote; choose another directory (or clear this one "
                "yourself)"
            ) from None
    if "tribodem_version" not in info:
        raise OutputError(
            f"{option} {shown}: its {MANIFEST} was not written by tribodem; tribodem only "
            "replaces a run it rendered: choose another directory"
        )
    return info


def _ours(name: str) -> bool:
    return name.startswith((_RENDER_PREFIX, _OLD_PREFIX))


def run_dir_owned(run_dir: str | Path, force: bool, option: str = "-o") -> list[str]:
    """Check that a run may be rendered into ``run_dir``; return the files ``--force`` replaces.

    Fine: a missing or empty folder (``[]``), or a tribodem run with ``force`` (its owned
    files, see the module docstring).

    Raises
    ------
    OutputError
        A bad path (:func:`tribodem.outpaths.check_output_dir`), a run without ``force``,
        or a folder that is not empty and not a tribodem run.
    """
    shown = str(run_dir)
    p = check_output_dir(run_dir, option)
    if not p.exists() or not [n for n in os.listdir(p) if not _ours(n)]:
        return []
    if not (p / MANIFEST).is_file():
        raise OutputError(
            f"{option} {shown}: not empty and not a tribodem run (no {MANIFEST}); a run is "
            "rendered into a new or empty folder, or over a run tribodem rendered: choose "
            "another directory"
        )
    info = _tribodem_manifest(p, shown, option)
    owned = owned_files(p, info)
    if not force:
        what = f"case {info.get('case_name', '?')}, status {info.get('status', '?')}"
        raise OutputError(
            f"{option} {shown}: already holds a run ({what}); pass --force to replace it "
            "(only the files the run wrote are removed, yours are kept), or choose another "
            "directory"
        )
    return owned


def _tree(root: Path) -> tuple[list[str], list[str]]:
    """Relative folders (parents first) and files under ``root`` (a tree tribodem wrote)."""
    dirs, files = [], []
    for here, dnames, fnames in os.walk(root):
        rel = Path(here).relative_to(root)
        dirs += [(rel / d).as_posix() for d in sorted(dnames)]
        files += [(rel / f).as_posix() for f in sorted(fnames)]
    return dirs, files


def _conflicts(run_dir: Path, dirs: list[str], files: list[str], owned: set[str]) -> list[str]:
    """Paths the new run would write over that are not the old run's own files."""
    bad = [d for d in dirs if os.path.lexists(run_dir / d) and not (run_dir / d).is_dir()]
    for f in files:
        dest = run_dir / f
        if os.path.lexists(dest) and ((dest.is_dir() and not dest.is_symlink()) or f not in owned):
            bad.append(f)
    return bad


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _remove_leftovers(run_dir: Path) -> None:
    for name in os.listdir(run_dir):
        if _ours(name) and (run_dir / name).is_dir() and not (run_dir / name).is_symlink():
            shutil.rmtree(run_dir / name, ignore_errors=True)


def _publish_new(run_dir: Path, render: Callable[[Path], None], shown: str, option: str) -> None:
    target = Path(os.path.abspath(run_dir))
    created = [p for p in reversed(target.parents) if not os.path.lexists(p)]
    tmp: Path | None = None
    try:
        for p in created:
            p.mkdir()
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
        render(tmp)
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it 0700
        os.rename(tmp, target)
    except OSError as exc:
        _undo_new(tmp, created)
        raise OutputError(
            f"{option} {shown}: cannot write the run ({exc}); nothing was written"
        ) from None
    except BaseException:
        _undo_new(tmp, created)
        raise


def _undo_new(tmp: Path | None, created: list[Path]) -> None:
    if tmp is not None:
        shutil.rmtree(tmp, ignore_errors=True)
    for p in reversed(created):
        with contextlib.suppress(OSError):
            p.rmdir()


def _publish_in_place(
    run_dir: Path, owned: list[str], render: Callable[[Path], None], shown: str, option: str
) -> None:
    tmp = Path(tempfile.mkdtemp(prefix=_RENDER_PREFIX, dir=run_dir))
    moves: list[tuple[Path, Path]] = []
    try:
        render(tmp)
        dirs, files = _tree(tmp)
        bad = _conflicts(run_dir, dirs, files, set(owned))
        if bad:
            raise OutputError(
                f"{option} {shown}: {', '.join(bad[:3])} would be overwritten by the new run "
                "but the old run did not write it; move it away or choose another directory "
                "(nothing was changed)"
            )
        old = Path(tempfile.mkdtemp(prefix=_OLD_PREFIX, dir=run_dir))
        for rel in owned:
            (old / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(run_dir / rel, old / rel)
            moves.append((run_dir / rel, old / rel))
        for rel in dirs:
            (run_dir / rel).mkdir(exist_ok=True)
        for rel in files:
            os.replace(tmp / rel, run_dir / rel)
            moves.append((tmp / rel, run_dir / rel))
    except OSError as exc:
        _undo_moves(moves)
        shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError(
            f"{option} {shown}: cannot write the run ({exc}); the old run is unchanged"
        ) from None
    except BaseException:
        _undo_moves(moves)
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _remove_leftovers(run_dir)  # the old run's files, this render's folder, earlier leftovers
    new_dirs = set(dirs)
    for rel in sorted(OWNED_DIRS, key=lambda d: -d.count("/")):
        d = run_dir / rel
        if rel not in new_dirs and d.is_dir() and not d.is_symlink() and not os.listdir(d):
            d.rmdir()


def _undo_moves(moves: list[tuple[Path, Path]]) -> None:
    for src, dst in reversed(moves):
        with contextlib.suppress(OSError):
            os.replace(dst, src)


def publish_run(
    run_dir: str | Path, owned: list[str], render: Callable[[Path], None], option: str = "-o"
) -> None:
    """Let ``render(folder)`` write a complete run into a temporary folder, then swap it in.

    ``owned`` are the files of the run already in ``run_dir`` (from :func:`run_dir_owned`);
    they are replaced, every other file is kept. See the module docstring.

    Raises
    ------
    OutputError
        If the run cannot be moved in (nothing is changed); whatever ``render`` raises
        (also nothing changed).
    """
    shown = str(run_dir)
    p = Path(run_dir)
    if p.is_dir():
        _publish_in_place(p, owned, render, shown, option)
    else:
        _publish_new(p, render, shown, option)
