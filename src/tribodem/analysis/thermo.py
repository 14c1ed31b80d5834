"""Parser for the thermo blocks of a LIGGGHTS log (``log.liggghts``).

Each ``run`` prints a header line starting with ``Step`` (e.g. ``Step Time Atoms
f_tribo[1] f_tribo[2]``) followed by one numeric row per thermo output, until ``Loop
time of ...``. LIGGGHTS may print warnings or insertion messages between rows; such
lines are skipped. Column names are matched case-insensitively, and with or without the
``c_``/``v_``/``f_`` prefix that LIGGGHTS 3.8 drops from thermo headers (checked on this
machine: ``thermo_style custom ... c_qsum f_avg[1]`` prints ``qsum avg[1]``).

Long names. Debian's LIGGGHTS 3.8 also cuts every header name to its first 8 characters
(checked on this machine: ``v_abcdefghijkl`` prints ``abcdefgh``; a second fix's
``f_tribo_b[1]`` .. ``f_tribo_b[6]`` all print ``tribo_b[``), so such a column cannot be
found by its header. The log echoes the deck's commands, so each block is also given the
keywords of the last ``thermo_style custom`` line before its header
(:attr:`ThermoBlock.keywords`) when they pair one to one with the header names (same count,
each name the start of its keyword without the prefix); a name is looked up among those
keywords first. Any fix id thus works through ``run.json`` ``thermo_columns``.

Damaged rows. Inside a block, a line is a *message* (skipped silently) when it is plain text
whose first word is not a number (``WARNING: ...``, ``INFO: ...``). Any other line that is
not a clean row is *damaged* and dropped: a row with the wrong number of fields, a value
that is not a number, a non-finite value (``nan``, ``inf``), or bytes that are not text.
One exception: a row cut short by a killed run is dropped without counting: the last
row-like line of a block not closed by ``Loop time`` (at the end of the file or before the
next header), or the line where a resumed session (``read_restart``, echoed by the deck)
was appended to the log. Damaged rows are counted in :attr:`ThermoLog.damaged` and reported by a
:class:`~tribodem.analysis.dump.DumpWarning` naming the file; more than
:data:`MAX_DAMAGED_FRACTION` of the rows damaged is a :class:`~tribodem.errors.DumpError`
(the log cannot be trusted).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tribodem.analysis.dump import DumpWarning
from tribodem.errors import DumpError

__all__ = ["MAX_DAMAGED_FRACTION", "ThermoBlock", "ThermoLog", "read_thermo"]

_PREFIX = re.compile(r"^[cvf]_")

MAX_DAMAGED_FRACTION = 0.05
"""Damaged rows (of all row lines) above which :func:`read_thermo` raises instead of
warning [-]."""

_NOT_TEXT = re.compile(r"[\x00-\x08\x0e-\x1f\x7f\ufffd]")
"""Control characters and the replacement character of undecodable bytes."""

_SESSION_START = ("read_restart", "LIGGGHTS (Version")
"""Text that starts a LIGGGHTS session in the log: a resume appends from ``read_restart``."""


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
    keywords: tuple[str, ...] = ()
    """The ``thermo_style custom`` keywords the header names stand for, one per column
    (empty when the log echoes none that pairs with the header; module docstring)."""

    def index(self, name: str) -> int | None:
        """Column position of ``name`` (case-insensitive), or None.

        Looked up among :attr:`keywords` first (as written), then among the header names:
        LIGGGHTS 3.8 prints thermo headers without the ``c_``/``v_``/``f_`` prefix
        (``f_tribo[1]`` appears as ``tribo[1]``), so a prefixed name that is not found as
        written is looked up without its prefix.
        """
        key = name.lower()
        kw = [k.lower() for k in self.keywords]
        if key in kw:
            return kw.index(key)
        low = [c.lower() for c in self.columns]
        if key in low:
            return low.index(key)
        bare = _PREFIX.sub("", key)
        return low.index(bare) if bare != key and bare in low else None


@dataclass(frozen=True)
class ThermoLog:
    """All thermo blocks of one log file."""

    path: str
    blocks: tuple[ThermoBlock, ...]
    damaged: tuple[tuple[int, str], ...] = ()
    """(1-based line, what was wrong) of every damaged row that was dropped."""

    def has(self, name: str) -> bool:
        """Whether some block has column ``name`` (case-insensitive)."""
        return any(b.index(name) is not None for b in self.blocks)

    def superseded_from(self, name: str | None = None, step_name: str = "Step") -> list[float]:
        """Per block, the step from which its rows are superseded by a later block: the
        smallest first step of the later blocks with rows (and with column ``name``, if
        given); inf for none."""
        cut, out = np.inf, []
        for b in reversed(self.blocks):
            out.append(cut)
            s = b.index(step_name)
            if s is not None and b.data.shape[0] and (name is None or b.index(name) is not None):
                cut = min(cut, float(b.data[0, s]))
        return out[::-1]

    def series(self, name: str, step_name: str = "Step") -> tuple[np.ndarray, np.ndarray]:
        """Return ``(steps, values)`` of column ``name`` over all blocks that have it.

        Rows are sorted by step. A block with this column that starts at step s supersedes
        every row of the blocks before it at steps >= s (:meth:`superseded_from`): the
        first row of a ``run`` repeats the last of the one before, and a resumed run (log
        appended to) starts again at its restart step, so the continued trajectory's rows
        win over the abandoned ones of the killed run.

        Raises
        ------
        DumpError
            If no block has the column.
        """
        steps, vals = [], []
        cutoffs = self.superseded_from(name, step_name)
        for b, cut in zip(self.blocks, cutoffs, strict=True):
            i, s = b.index(name), b.index(step_name)
            if i is None or s is None:
                continue
            keep = b.data[:, s] < cut
            steps.append(b.data[keep, s])
            vals.append(b.data[keep, i])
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


def _style_keywords(toks: Sequence[str]) -> tuple[str, ...] | None:
    """The keywords of an echoed ``thermo_style custom k1 k2 ...`` line (None for any
    other line, or one continued with ``&``); a ``#`` comment ends it."""
    if len(toks) < 3 or toks[0] != "thermo_style" or toks[1] != "custom":
        return None
    words = []
    for t in toks[2:]:
        if t.startswith("#"):
            break
        if t == "&":
            return None
        words.append(t)
    return tuple(words)


def _paired(keywords: tuple[str, ...] | None, header: tuple[str, ...]) -> tuple[str, ...]:
    """``keywords`` if they pair one to one with the ``header`` names LIGGGHTS printed for
    them (same count; each name of a ``c_``/``v_``/``f_`` keyword, case-insensitive, the
    start of that keyword without its prefix; built-in keywords such as ``ke``, printed
    ``KinEng``, are not compared), else ()."""
    if not keywords or len(keywords) != len(header):
        return ()
    for k, h in zip(keywords, header, strict=True):
        bare, name = _PREFIX.sub("", k.lower()), h.lower()
        if k[:2].lower() in ("c_", "v_", "f_") and not bare.startswith(name):
            return ()
    return keywords


def _floats(tokens: Sequence[str]) -> list[float] | None:
    try:
        return [float(t) for t in tokens]
    except ValueError:
        return None


def _row_problem(line: str, toks: Sequence[str], ncol: int) -> str | None:
    """Why the line ``toks`` of a block with ``ncol`` columns is not a clean row: None for
    a row, ``"message"`` for LIGGGHTS text, else what is damaged."""
    if _NOT_TEXT.search(line):
        return "bytes that are not text"
    vals = _floats(toks)
    if vals is None:
        if _floats(toks[:1]) is None:
            return "message"
        return "a value that is not a number"
    if len(vals) != ncol:
        return f"{len(vals)} fields, the header names {ncol}"
    if not all(math.isfinite(v) for v in vals):
        return "a non-finite value"
    return None


def _damage_report(path: Path, damaged: Sequence[tuple[int, str]], nrows: int) -> str:
    """``FILE: N of M thermo rows damaged (line L: why; ...)``."""
    shown = "; ".join(f"line {ln}: {why}" for ln, why in damaged[:3])
    more = f"; +{len(damaged) - 3} more" if len(damaged) > 3 else ""
    return f"{path}: {len(damaged)} of {nrows} thermo rows damaged and dropped ({shown}{more})"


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
        If the file does not exist, or more than :data:`MAX_DAMAGED_FRACTION` of its rows
        are damaged (see the module docstring).

    Warns
    -----
    DumpWarning
        When some rows are damaged (dropped): the file, how many, and where.
    """
    path = Path(path)
    if not path.is_file():
        raise DumpError(f"{path}: LIGGGHTS log not found; check run.json 'log'")
    blocks: list[ThermoBlock] = []
    header: tuple[str, ...] | None = None
    rows: list[list[float]] = []
    head_line = 0
    style: tuple[str, ...] | None = None  # the last echoed thermo_style custom keywords
    keywords: tuple[str, ...] = ()
    damaged: list[tuple[int, str]] = []
    pending: tuple[int, str, bool] | None = None  # last damaged line: (line, why, numeric)

    def flush(truncated: bool = False) -> None:
        """Count the pending damaged line, unless it ends an unclosed block (a cut row)."""
        nonlocal pending
        if pending is not None and not (truncated and pending[2]):
            damaged.append(pending[:2])
        pending = None

    def close() -> None:
        if header is not None:
            data = np.asarray(rows, dtype=np.float64).reshape(-1, len(header))
            blocks.append(ThermoBlock(header, data, head_line, keywords))

    with path.open("r", errors="replace") as fh:
        for lineno, line in enumerate(fh, start=1):
            toks = line.split()
            if not toks:
                continue
            if toks[0].lower() == "step" and len(toks) > 1 and _floats(toks[1:]) is None:
                flush(truncated=True)
                close()
                header, rows, head_line = tuple(toks), [], lineno
                keywords = _paired(style, header)
                continue
            if header is None:
                style = _style_keywords(toks) or style
                continue
            if toks[0] == "Loop" and len(toks) > 1 and toks[1] == "time":
                flush()
                close()
                header, rows = None, []
                continue
            if any(m in line for m in _SESSION_START):
                # a resumed (or new) session appended after a killed run; the line may
                # carry the killed run's cut row in front
                flush()
                close()
                header, rows = None, []
                continue
            why = _row_problem(line, toks, len(header))
            if why == "message":
                continue
            flush()
            if why is None:
                rows.append([float(t) for t in toks])
            else:
                pending = (lineno, why, _floats(toks[:1]) is not None)
    flush(truncated=header is not None)
    close()
    if damaged:
        nrows = len(damaged) + sum(b.data.shape[0] for b in blocks)
        report = _damage_report(path, damaged, nrows)
        if len(damaged) > MAX_DAMAGED_FRACTION * nrows:
            blew_up = any(why == "a non-finite value" for _, why in damaged)
            fix = (
                "non-finite values mean the simulation blew up: lower run.timestep or check "
                "the contact settings, then re-run it"
                if blew_up
                else "restore it or re-run the simulation"
            )
            raise DumpError(
                f"{report}: more than {MAX_DAMAGED_FRACTION:.0%}, the log cannot be trusted; {fix}"
            )
        warnings.warn(report, DumpWarning, stacklevel=2)
    return ThermoLog(path=str(path), blocks=tuple(blocks), damaged=tuple(damaged))
