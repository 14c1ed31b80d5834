"""Parser for the thermo blocks of a LIGGGHTS log (``log.liggghts``).

Each ``run`` prints a header line starting with ``Step`` (e.g. ``Step Time Atoms
f_tribo[1] f_tribo[2]``) followed by one numeric row per thermo output, until ``Loop
time of ...``. LIGGGHTS may print warnings or insertion messages between rows; such
lines are skipped. Column names are matched case-insensitively, and with or without the
``c_``/``v_``/``f_`` prefix that LIGGGHTS 3.8 drops from thermo headers (checked on this
machine: ``thermo_style custom ... c_qsum f_avg[1]`` prints ``qsum avg[1]``).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tribodem.errors import DumpError

__all__ = ["ThermoBlock", "ThermoLog", "read_thermo"]

_PREFIX = re.compile(r"^[cvf]_")


@dataclass(frozen=True)
class ThermoBlock:
    """The thermo output of one ``run`` command.

    Attributes
    ----------
    columns : tuple of str
        Header names as LIGGGHTS printed them.
    data : (n, len(columns)) float64 ndarray
        Numeric rows (units as the deck's ``units si``).
    line : int
        1-based line of the header in the log.
    """

    columns: tuple[str, ...]
    data: np.ndarray
    line: int

    def index(self, name: str) -> int | None:
        """Column position of ``name`` (case-insensitive), or None.

        LIGGGHTS 3.8 prints thermo headers without the ``c_``/``v_``/``f_`` prefix
        (``f_tribo[1]`` appears as ``tribo[1]``), so a prefixed name that is not found
        as written is looked up without its prefix.
        """
        low = [c.lower() for c in self.columns]
        key = name.lower()
        if key in low:
            return low.index(key)
        bare = _PREFIX.sub("", key)
        return low.index(bare) if bare != key and bare in low else None


@dataclass(frozen=True)
class ThermoLog:
    """All thermo blocks of one log file."""

    path: str
    blocks: tuple[ThermoBlock, ...]

    def has(self, name: str) -> bool:
        """Whether some block has column ``name`` (case-insensitive)."""
        return any(b.index(name) is not None for b in self.blocks)

    def series(self, name: str, step_name: str = "Step") -> tuple[np.ndarray, np.ndarray]:
        """Return ``(steps, values)`` of column ``name`` over all blocks that have it.

        Rows are sorted by step; a step printed twice (the last row of one run and the
        first of the next) keeps its first occurrence.

        Raises
        ------
        DumpError
            If no block has the column.
        """
        steps, vals = [], []
        for b in self.blocks:
            i, s = b.index(name), b.index(step_name)
            if i is None or s is None:
                continue
            steps.append(b.data[:, s])
            vals.append(b.data[:, i])
        if not steps:
            have = sorted({c for b in self.blocks for c in b.columns})
            raise DumpError(
                f"{self.path}: no thermo column {name!r} (found: {' '.join(have)}); "
                "add it to the deck's thermo_style or fix run.json thermo_columns"
            )
        st, va = np.concatenate(steps), np.concatenate(vals)
        order = np.argsort(st, kind="stable")
        st, va = st[order], va[order]
        keep = np.ones(st.size, dtype=bool)
        keep[1:] = st[1:] != st[:-1]
        return st[keep].astype(np.int64), va[keep]


def _floats(tokens: Sequence[str]) -> list[float] | None:
    try:
        return [float(t) for t in tokens]
    except ValueError:
        return None


def read_thermo(path: str | Path) -> ThermoLog:
    """Read every thermo block of a LIGGGHTS log.

    Parameters
    ----------
    path : path
        The log file (``log.liggghts`` or redirected stdout).

    Returns
    -------
    ThermoLog

    Raises
    ------
    DumpError
        If the file does not exist.
    """
    path = Path(path)
    if not path.is_file():
        raise DumpError(f"{path}: LIGGGHTS log not found; check run.json 'log'")
    blocks: list[ThermoBlock] = []
    header: tuple[str, ...] | None = None
    rows: list[list[float]] = []
    head_line = 0

    def close() -> None:
        if header is not None:
            data = np.asarray(rows, dtype=np.float64).reshape(-1, len(header))
            blocks.append(ThermoBlock(columns=header, data=data, line=head_line))

    with path.open("r", errors="replace") as fh:
        for lineno, line in enumerate(fh, start=1):
            toks = line.split()
            if not toks:
                continue
            if toks[0].lower() == "step" and len(toks) > 1 and _floats(toks[1:]) is None:
                close()
                header, rows, head_line = tuple(toks), [], lineno
                continue
            if header is None:
                continue
            if toks[0] == "Loop" and len(toks) > 1 and toks[1] == "time":
                close()
                header, rows = None, []
                continue
            if len(toks) == len(header):
                vals = _floats(toks)
                if vals is not None:
                    rows.append(vals)
    close()
    return ThermoLog(path=str(path), blocks=tuple(blocks))
