"""``--set table.key=value`` overrides, applied to the parsed TOML before validation.

``value`` is read as a TOML value (``3e-3``, ``40``, ``true``, ``"text"``); anything
that is not valid TOML is taken as a string, so ``--set run.timestep=0.1 rayleigh``
works without inner quotes. With several ``[[particles]]`` kinds, address one by its
1-based position or its name: ``particles.2.count=50`` or ``particles.glass.count=50``;
``particles.count=50`` sets every kind.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Sequence
from typing import Any

from tribodem.case.schema import SCHEMA, TABLES
from tribodem.case.validate import suggest
from tribodem.errors import OverrideError

__all__ = ["apply_overrides", "parse_value"]


def parse_value(text: str) -> Any:
    """The TOML value of ``text``, or ``text`` itself when it is not TOML."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text.strip()


def _kinds(doc: dict[str, Any]) -> list[dict[str, Any]]:
    parts = doc.get("particles", [])
    if isinstance(parts, dict):
        doc["particles"] = parts = [parts]
    return parts


def _select_kinds(opt: str, kinds: list[dict[str, Any]], selector: str) -> list[dict[str, Any]]:
    if selector.isdigit():
        i = int(selector)
        if not 1 <= i <= len(kinds):
            raise OverrideError(
                f"--set {opt}: particle kind #{i} does not exist; the case has "
                f"{len(kinds)} (numbered from 1)"
            )
        return [kinds[i - 1]]
    named = [k for k in kinds if k.get("name") == selector]
    if not named:
        names = [str(k.get("name")) for k in kinds if k.get("name")]
        listed = ", ".join(names) or "(none named)"
        raise OverrideError(
            f"--set {opt}: no particle kind named {selector!r}"
            f"{suggest(selector, names)}; use particles.<number>.key or one of: "
            f"{listed}"
        )
    return named


def apply_overrides(doc: dict[str, Any], overrides: Sequence[str]) -> dict[str, Any]:
    """Return a copy of ``doc`` with each ``table.key=value`` applied in order.

    Raises
    ------
    OverrideError
        For a malformed override, an unknown table or key (with the nearest one), or
        an index that names no particle kind.
    """
    doc = copy.deepcopy(doc)
    for opt in overrides:
        if "=" not in opt:
            raise OverrideError(f"--set {opt!r}: expected table.key=value, e.g. --set drum.rpm=20")
        lhs, text = opt.split("=", 1)
        path = lhs.strip().split(".")
        if len(path) not in (2, 3) or not all(path):
            raise OverrideError(
                f"--set {opt!r}: expected table.key=value (or particles.N.key=value),"
                " e.g. --set run.duration=1.0"
            )
        table, key = path[0], path[-1]
        if table not in SCHEMA:
            raise OverrideError(
                f"--set {opt}: unknown table {table!r}{suggest(table, TABLES)}; "
                f"tables: {', '.join(TABLES)}"
            )
        if key not in SCHEMA[table]:
            raise OverrideError(
                f"--set {opt}: unknown key {key!r} in [{table}]"
                f"{suggest(key, list(SCHEMA[table]))}; keys: "
                f"{', '.join(SCHEMA[table])}"
            )
        value = parse_value(text)
        if table == "particles":
            kinds = _kinds(doc)
            if not kinds:
                raise OverrideError(f"--set {opt}: the case has no [particles] table to change")
            targets = _select_kinds(opt, kinds, path[1]) if len(path) == 3 else kinds
            for kind in targets:
                kind[key] = value
        else:
            if len(path) == 3:
                raise OverrideError(
                    f"--set {opt}: only particles takes an index; write {table}.{key}=..."
                )
            tbl = doc.setdefault(table, {})
            if not isinstance(tbl, dict):
                raise OverrideError(f"--set {opt}: [{table}] is not a table in the case file")
            tbl[key] = value
    return doc
