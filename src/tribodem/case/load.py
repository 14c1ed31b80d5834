"""Read a case file (TOML) into a validated :class:`~tribodem.case.model.Case`."""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from pathlib import Path

from tribodem.case.model import Case
from tribodem.case.overrides import apply_overrides
from tribodem.case.validate import build_case
from tribodem.errors import CaseError

__all__ = ["decode_text", "load_case", "loads_case"]


def decode_text(data: bytes, source: str, what: str = "case file") -> str:
    """``data`` decoded as UTF-8 (a leading byte-order mark is dropped).

    Raises
    ------
    CaseError
        One line naming ``source`` and the byte offset: a binary file (NUL bytes) or text
        in another encoding (e.g. Latin-1).
    """
    if b"\x00" in data:
        at = data.index(b"\x00")
        raise CaseError(
            f"{source}: a binary file (NUL byte at offset {at}), not a TOML {what}; "
            "give the path of a .toml text file"
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        bad = data[exc.start]
        raise CaseError(
            f"{source}: not UTF-8 text (byte 0x{bad:02x} at offset {exc.start}); save the "
            f"{what} as UTF-8 (e.g. `iconv -f latin1 -t utf-8 FILE`)"
        ) from None


def loads_case(
    text: str, source: str = "<string>", base_dir: str | Path = ".", overrides: Sequence[str] = ()
) -> Case:
    """Parse TOML ``text``, apply ``overrides`` and validate it (see :func:`load_case`)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(
            f"{source}: not valid TOML ({exc}); check quotes, = signs and [table] headers"
        ) from None
    doc = apply_overrides(doc, overrides)
    return build_case(doc, source=source, base_dir=base_dir, overrides=tuple(overrides))


def load_case(path: str | Path, overrides: Sequence[str] = ()) -> Case:
    """Load and validate a case file.

    Parameters
    ----------
    path : path
        The ``.toml`` case file; mesh paths in it are relative to its directory.
    overrides : sequence of str
        ``table.key=value`` strings (``--set``), applied before validation.

    Returns
    -------
    Case

    Raises
    ------
    CaseError
        If the file is missing, not UTF-8 text (:func:`decode_text`) or not TOML, or for
        every invalid value (one line each).
    """
    path = Path(path)
    if not path.is_file():
        hint = " (cases/ has the shipped ones)" if not path.exists() else ""
        raise CaseError(f"{path}: no such case file{hint}; give the path of a .toml case")
    text = decode_text(path.read_bytes(), str(path))
    return loads_case(text, source=str(path), base_dir=path.parent.resolve(), overrides=overrides)
