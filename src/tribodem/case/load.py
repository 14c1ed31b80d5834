"""Read a case file (TOML) into a validated :class:`~tribodem.case.model.Case`."""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from pathlib import Path

from tribodem.case.model import Case
from tribodem.case.overrides import apply_overrides
from tribodem.case.validate import build_case
from tribodem.errors import CaseError

__all__ = ["load_case", "loads_case"]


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
        If the file is missing or not TOML, or for every invalid value (one line each).
    """
    path = Path(path)
    if not path.is_file():
        hint = " (cases/ has the shipped ones)" if not path.exists() else ""
        raise CaseError(f"{path}: no such case file{hint}; give the path of a .toml case")
    return loads_case(
        path.read_text(), source=str(path), base_dir=path.parent.resolve(), overrides=overrides
    )
