"""Check an output path before anything is computed or written (one helper for every command).

:func:`check_output_file` is for a file a command writes (``shape -o``, ``drum -o``,
``spheres -o/--template``, ``compare -o/--csv``); :func:`check_output_dir` for a folder
it creates or fills (``deck -o``, ``run -o``, ``impact --workdir``). Each bad path is one
:class:`tribodem.errors.OutputError` line naming the option, the path and the fix: an
empty path, a path under a regular file, an existing path of the wrong kind, a missing
folder (files only: run folders are created with their parents), or a place that cannot
be written (permission, read-only or virtual file systems such as ``/proc``). Whether a
place can be written is tested by creating and removing a hidden probe file there, so
the answer is the kernel's, also for root.
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

from tribodem.errors import OutputError

__all__ = ["check_output_dir", "check_output_file", "nearest_existing"]

_PROBE_PREFIX = ".tribodem-probe-"


def _text(path: str | os.PathLike[str], option: str, kind: str) -> str:
    text = os.fspath(path)
    if not text.strip():
        raise OutputError(f"{option} {text!r}: empty path; give the name of a {kind}")
    return text


def nearest_existing(path: Path) -> Path:
    """``path`` or its nearest ancestor that exists (``.`` for a relative path with none)."""
    for p in (path, *path.parents):
        if os.path.lexists(p):
            return p
    return Path(".")


def _writable_dir(folder: Path, option: str, shown: str) -> None:
    """Raise unless a file can be created in the existing directory ``folder``."""
    try:
        fd, probe = tempfile.mkstemp(prefix=_PROBE_PREFIX, dir=folder)
    except OSError as exc:
        # ENOENT in an existing folder: a virtual file system (/proc) that takes no files
        why = "it takes no new files" if exc.errno == errno.ENOENT else exc.strerror or exc
        raise OutputError(
            f"{option} {shown}: cannot create files in {folder} ({why}); "
            "choose a folder you can write to"
        ) from None
    os.close(fd)
    os.unlink(probe)


def _names_fit(path: Path, base: Path, option: str, shown: str) -> None:
    """Raise if a component of ``path`` below ``base`` is longer than the file system allows."""
    try:
        limit = os.pathconf(base, "PC_NAME_MAX")
    except (OSError, ValueError):
        return
    for part in path.parts[len(base.parts) if base != Path(".") else 0 :]:
        if len(os.fsencode(part)) > limit:
            raise OutputError(
                f"{option} {shown}: the name {part[:20]}... is longer than the {limit} bytes "
                "the file system allows; choose a shorter name"
            )


def _ancestor_is_dir(path: Path, option: str, shown: str) -> Path:
    """The nearest existing ancestor of ``path``, which must be a directory."""
    base = nearest_existing(path.parent)
    if not os.path.isdir(base):
        kind = "a file" if os.path.isfile(base) else "not a folder"
        raise OutputError(f"{option} {shown}: {base} is {kind}; choose a path outside it")
    return base


def check_output_file(path: str | os.PathLike[str], force: bool, option: str = "-o") -> Path:
    """Check that a command may write the file ``path``; return it as a Path.

    Refused: an empty path, a name ending in ``/``, an existing directory or
    non-regular file, an existing file without ``force``, a missing folder, a folder
    under a regular file, and a place that cannot be written.

    Raises
    ------
    OutputError
        One line naming ``option``, the path and the fix.
    """
    text = _text(path, option, "file")
    p = Path(text)
    if text.endswith(("/", os.sep)) or os.path.isdir(p):
        raise OutputError(
            f"{option} {text}: is a folder; give the name of a file, e.g. {option} {p / 'name'}"
        )
    if os.path.lexists(p):
        if not os.path.isfile(p):
            raise OutputError(
                f"{option} {text}: exists and is not a regular file; choose another path"
            )
        if not force:
            raise OutputError(f"{option} {text}: exists; pass --force to overwrite it")
        if not os.access(p, os.W_OK):
            raise OutputError(f"{option} {text}: exists and is read-only; choose another path")
        return p
    base = _ancestor_is_dir(p, option, text)
    parent = p.parent
    if not os.path.isdir(parent):
        raise OutputError(
            f"{option} {text}: folder {parent} does not exist; create it first "
            f"(mkdir -p {parent}) or choose another path"
        )
    _names_fit(p, base, option, text)
    _writable_dir(base, option, text)
    return p


def check_output_dir(path: str | os.PathLike[str], option: str = "-o") -> Path:
    """Check that a command may create or fill the folder ``path``; return it as a Path.

    Missing folders (and their parents) are fine; refused are an empty path, an existing
    non-directory, a path under a regular file and a place that cannot be written. What
    the folder already holds is the caller's business (see
    :func:`tribodem.deck.rundir.check_run_dir`).

    Raises
    ------
    OutputError
        One line naming ``option``, the path and the fix.
    """
    text = _text(path, option, "folder")
    p = Path(text)
    if os.path.lexists(p):
        if not os.path.isdir(p):
            raise OutputError(f"{option} {text}: exists and is not a folder; choose another path")
        _writable_dir(p, option, text)
        return p
    base = _ancestor_is_dir(p, option, text)
    _names_fit(p, base, option, text)
    _writable_dir(base, option, text)
    return p
