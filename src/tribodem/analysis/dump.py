"""Streaming reader for LIGGGHTS ``dump custom`` text files.

A frame is the block a LIGGGHTS ``dump custom`` writes at one step::

    ITEM: TIMESTEP
    <step>
    ITEM: NUMBER OF ATOMS
    <n>
    ITEM: BOX BOUNDS <flags>
    <lo> <hi>   (x3)
    ITEM: ATOMS <name> <name> ...
    <n rows of numbers>

Files may hold one frame (LIGGGHTS' ``dump.*.txt``: one file per dumped step) or many,
plain or gzip-compressed (``.gz``). Columns are found by the names in the ``ITEM: ATOMS``
header. Frames are yielded one at a time, so memory is bounded by the largest frame.
The atom block is read as one byte block and parsed by pandas' C tokenizer (see
``benchmarks/bench_dump_parser.py`` for the throughput). Values are returned as written
(LIGGGHTS ``units si``: SI).

A truncated last frame (a run killed while writing, or a file still being written) is
skipped with a :class:`DumpWarning`; anything else malformed raises
:class:`tribodem.errors.DumpError` naming the file and line. Values that parse but are not
finite (``nan``, ``inf``: a run that blew up) are returned as written;
:attr:`DumpFrame.nonfinite_rows` counts the rows holding one, and :func:`step_gaps` finds
the dumps missing from a step sequence, for the analysis to report.
"""

from __future__ import annotations

import gzip
import io
import itertools
import re
import warnings
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, NoReturn

import numpy as np
import pandas as pd

from tribodem.errors import DumpError

__all__ = [
    "DumpFrame",
    "DumpWarning",
    "iter_dump_frames",
    "read_dump",
    "sorted_dump_paths",
    "step_from_name",
    "step_gaps",
]


class DumpWarning(UserWarning):
    """A dump or log problem that was worked around (e.g. a truncated last frame skipped)."""


@dataclass(frozen=True)
class DumpFrame:
    """One dumped step.

    Attributes
    ----------
    step : int
        LIGGGHTS timestep number.
    columns : tuple of str
        Column names from the ``ITEM: ATOMS`` header, in file order.
    data : (n, len(columns)) float64 ndarray
        The atom rows, as written (SI units in a ``units si`` deck).
    box : (3, 2) float64 ndarray
        Box bounds [m]: rows x, y, z; columns lo, hi (first two numbers of each line).
    source : str
        File the frame came from.
    line : int
        1-based line of the frame's ``ITEM: TIMESTEP`` in ``source``.
    """

    step: int
    columns: tuple[str, ...]
    data: np.ndarray
    box: np.ndarray
    source: str
    line: int
    _index: dict[str, int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {c: i for i, c in enumerate(self.columns)})

    @property
    def natoms(self) -> int:
        """Number of atom rows."""
        return int(self.data.shape[0])

    @property
    def nonfinite_rows(self) -> int:
        """Number of atom rows with a NaN or infinite value (in the columns read)."""
        return int(np.count_nonzero(~np.isfinite(self.data).all(axis=1)))

    def has(self, name: str) -> bool:
        """Whether the frame has column ``name``."""
        return name in self._index

    def __getitem__(self, name: str) -> np.ndarray:
        """Column ``name`` as a (n,) float64 view; raises DumpError if absent."""
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise DumpError(
                f"{self.source} line {self.line}: dump has no column {name!r} "
                f"(columns: {' '.join(self.columns)}); add it to the deck's dump custom line"
            ) from None

    def ints(self, name: str) -> np.ndarray:
        """Column ``name`` as (n,) int64 (ids, mol, type)."""
        return np.rint(self[name]).astype(np.int64)


_STEP_RE = re.compile(r"(\d+)")


def step_from_name(path: str | Path) -> int | None:
    """The last integer in a dump file's name (its step for ``dump.<step>.txt``), or None."""
    nums = _STEP_RE.findall(Path(path).name)
    return int(nums[-1]) if nums else None


def step_gaps(
    steps: Sequence[int] | np.ndarray, interval: int, end: int | None = None
) -> list[tuple[int, int, int]]:
    """Where outputs written every ``interval`` steps are missing from ``steps``.

    Consecutive steps (sorted, unique) further apart than ``interval`` lost
    ceil(Δ / interval) − 1 outputs in between (exact for outputs on multiples of the
    interval from any origin, plus a first and a last step off that grid). ``end``, when
    given, is the step the run ended at, checked the same way after the last step.

    Returns
    -------
    list of (step_before, step_after, n_missing)
    """
    s = np.unique(np.asarray(steps, dtype=np.int64))
    if end is not None and s.size and end > s[-1]:
        s = np.append(s, np.int64(end))
    if interval < 1 or s.size < 2:
        return []
    d = np.diff(s)
    out = []
    for k in np.nonzero(d > interval)[0]:
        n = -(-int(d[k]) // interval) - 1
        out.append((int(s[k]), int(s[k + 1]), n))
    return out


def sorted_dump_paths(paths: Iterable[str | Path]) -> list[Path]:
    """Sort dump files by the last integer in their name.

    ``dump.1000.txt`` comes before ``dump.10000.txt``.

    Files whose names hold no integer sort first, by name.
    """

    def key(p: Path) -> tuple[int, int, str]:
        nums = _STEP_RE.findall(p.name)
        return (1, int(nums[-1]), p.name) if nums else (0, 0, p.name)

    return sorted((Path(p) for p in paths), key=key)


def _open(path: Path) -> BinaryIO:
    with path.open("rb") as fh:
        magic = fh.read(2)
    if magic == b"\x1f\x8b":
        return gzip.open(path, "rb")  # type: ignore[return-value]
    return path.open("rb", buffering=1 << 20)


class _Truncated(Exception):
    """The file ended inside a frame."""


class _LineReader:
    """Line reader that counts lines, for error messages."""

    def __init__(self, fh: BinaryIO, source: str) -> None:
        self.fh = fh
        self.source = source
        self.lineno = 0

    def header(self, expect: str | None = None) -> bytes:
        raw = self.fh.readline()
        if not raw or not raw.endswith(b"\n"):
            raise _Truncated
        self.lineno += 1
        line = raw.strip()
        if expect is not None and not line.startswith(expect.encode()):
            self.fail(f"expected {expect!r}, found {line[:60].decode(errors='replace')!r}")
        return line

    def fail(self, what: str, lineno: int | None = None) -> NoReturn:
        raise DumpError(
            f"{self.source} line {lineno or self.lineno}: malformed LIGGGHTS dump: {what}; "
            "re-run or delete the damaged file"
        )

    def number(self, kind: type) -> int | float:
        line = self.header()
        try:
            return kind(line.decode())
        except ValueError:
            found = line[:60].decode(errors="replace")
            self.fail(f"expected one {kind.__name__}, found {found!r}")


BATCH_BYTES = 8 << 20
"""Atom text parsed per pandas call [bytes]: several frames at once amortise its overhead."""


@dataclass(frozen=True)
class _RawFrame:
    """A frame read but not yet parsed."""

    step: int
    natoms: int
    columns: tuple[str, ...]
    box: np.ndarray
    block: bytes
    source: str
    line: int
    first_row_line: int


def _locate_error(raw: _RawFrame) -> np.ndarray:
    """Slow path: parse row by row, raising DumpError at the first bad row (file, line);
    returns the rows when they are all valid (genuine 'nan' values)."""
    ncol = len(raw.columns)
    rows = []
    for i, line in enumerate(raw.block.splitlines()):
        toks = line.split()
        where = f"{raw.source} line {raw.first_row_line + i}: malformed LIGGGHTS dump"
        if len(toks) != ncol:
            raise DumpError(
                f"{where}: atom row has {len(toks)} values, header names {ncol}; "
                "re-run or delete the damaged file"
            )
        try:
            rows.append([float(t) for t in toks])
        except ValueError:
            raise DumpError(
                f"{where}: non-numeric value in atom row "
                f"{line[:60].decode(errors='replace')!r}; re-run or delete the "
                "damaged file"
            ) from None
    if len(rows) != raw.natoms:
        raise DumpError(
            f"{raw.source} line {raw.first_row_line}: malformed LIGGGHTS dump: "
            f"{len(rows)} atom rows, NUMBER OF ATOMS says {raw.natoms}"
        )
    return np.asarray(rows, dtype=np.float64).reshape(-1, ncol)


def _csv_layout(block: bytes, ncol: int) -> tuple[str, int]:
    """Separator and field count for pandas: single spaces (LIGGGHTS writes 'a b c ') take
    pandas' fast single-character path; anything else the whitespace regex."""
    row = block[: block.find(b"\n")]
    parts = row.split(b" ")
    if all(parts[:ncol]) and (len(parts) == ncol or (len(parts) == ncol + 1 and not parts[-1])):
        return " ", len(parts)
    return r"\s+", ncol


def _parse_rows(block: bytes, nrows: int, ncol: int, use: list[int]) -> np.ndarray | None:
    """Fast parse of the columns ``use`` (sorted) of ``nrows`` × ``ncol`` numbers, or None
    if anything looks wrong (the caller then locates the error)."""
    sep, _ = _csv_layout(block, ncol)
    if sep != " ":
        try:
            arr = pd.read_csv(
                io.BytesIO(block),
                sep=sep,
                header=None,
                names=range(ncol),
                dtype=np.float64,
                engine="c",
                skip_blank_lines=False,
                index_col=False,
            ).to_numpy()
        except (ValueError, pd.errors.ParserError):
            return None
        ok = arr.shape == (nrows, ncol) and not np.isnan(arr).any()
        return arr[:, use] if ok else None
    # Single spaces: parse the wanted columns plus the last named one (a short row leaves
    # it empty, NaN) and the one after it (empty, or absent, unless a row is too long),
    # so every row's field count is checked even in columns that are not returned.
    cols = sorted({*use, ncol - 1, ncol})
    try:
        arr = pd.read_csv(
            io.BytesIO(block),
            sep=" ",
            header=None,
            names=range(ncol + 1),
            usecols=cols,
            dtype=np.float64,
            engine="c",
            skip_blank_lines=False,
            index_col=False,
        ).to_numpy()
    except (ValueError, pd.errors.ParserError):
        return None
    if arr.shape != (nrows, len(cols)) or not np.isnan(arr[:, -1]).all():
        return None
    arr = arr[:, :-1]
    if np.isnan(arr).any():
        return None
    return arr if len(cols) - 1 == len(use) else arr[:, [cols.index(i) for i in use]]


def _selection(raw: _RawFrame, wanted: Sequence[str] | None, optional: Sequence[str]) -> list[int]:
    """Positions (sorted) of the wanted columns in this frame; DumpError if one is missing."""
    if wanted is None:
        return list(range(len(raw.columns)))
    index = {c: i for i, c in enumerate(raw.columns)}
    missing = [c for c in wanted if c not in index]
    if missing:
        raise DumpError(
            f"{raw.source} line {raw.line}: dump has no column "
            f"{' '.join(missing)} (columns: {' '.join(raw.columns)}); add it to "
            "the deck's dump custom line or fix run.json dump_columns"
        )
    return sorted({index[c] for c in [*wanted, *optional] if c in index})


def _parse_batch(batch: list[_RawFrame], use: list[int]) -> list[DumpFrame]:
    """Parse frames with one pandas call; fall back frame by frame to find errors."""
    ncol = len(batch[0].columns)
    sizes = [r.natoms for r in batch]
    total = sum(sizes)
    empty = np.empty((0, len(use)))
    arr = _parse_rows(b"".join(r.block for r in batch), total, ncol, use) if total else None
    if total == 0:
        parts = [empty for _ in batch]
    elif arr is not None:
        parts = np.split(arr, np.cumsum(sizes)[:-1])
    else:
        parts = []
        for r in batch:
            one = _parse_rows(r.block, r.natoms, ncol, use) if r.natoms else empty
            parts.append(one if one is not None else _locate_error(r)[:, use])
    names = tuple(batch[0].columns[i] for i in use)
    return [
        DumpFrame(
            step=r.step,
            columns=names,
            data=np.ascontiguousarray(data),
            box=r.box,
            source=r.source,
            line=r.line,
        )
        for r, data in zip(batch, parts, strict=True)
    ]


def _read_frame(reader: _LineReader) -> _RawFrame | None:
    """Read one frame's text; None at a clean end of file; _Truncated inside a frame."""
    raw = reader.fh.readline()
    while raw and not raw.strip():  # blank line(s) between frames or at the end
        reader.lineno += 1
        raw = reader.fh.readline()
    if not raw:
        return None
    if not raw.endswith(b"\n"):
        raise _Truncated
    reader.lineno += 1
    start = reader.lineno
    if not raw.strip().startswith(b"ITEM: TIMESTEP"):
        found = raw.strip()[:60].decode(errors="replace")
        reader.fail(f"expected 'ITEM: TIMESTEP', found {found!r}")
    step = int(reader.number(int))
    reader.header("ITEM: NUMBER OF ATOMS")
    natoms = int(reader.number(int))
    if natoms < 0:
        reader.fail(f"negative atom count {natoms}")
    box_head = reader.header("ITEM: BOX BOUNDS")
    box = np.empty((3, 2))
    for k in range(3):
        toks = reader.header().split()
        try:
            box[k] = [float(toks[0]), float(toks[1])]
        except (ValueError, IndexError):
            reader.fail(f"box bounds line needs two numbers (header {box_head.decode()!r})")
    atoms = reader.header("ITEM: ATOMS").decode()
    columns = tuple(atoms.split()[2:])
    if not columns or len(set(columns)) != len(columns):
        reader.fail(f"'ITEM: ATOMS' header must name distinct columns, got {atoms!r}")
    first = reader.lineno + 1
    lines = list(itertools.islice(reader.fh, natoms))
    if len(lines) < natoms or (natoms and not lines[-1].endswith(b"\n")):
        raise _Truncated
    reader.lineno += natoms
    return _RawFrame(step, natoms, columns, box, b"".join(lines), reader.source, start, first)


def _iter_raw(plist: list[Path]) -> Iterator[_RawFrame]:
    """Unparsed frames of the files in order, with the truncation and empty-file rules."""
    for k, path in enumerate(plist):
        last = k == len(plist) - 1
        if not path.is_file():
            raise DumpError(f"{path}: dump file not found; check the run's dump_glob")
        with _open(path) as fh:
            reader = _LineReader(fh, str(path))
            nframes = 0
            try:
                while (frame := _read_frame(reader)) is not None:
                    nframes += 1
                    yield frame
            except (_Truncated, EOFError, gzip.BadGzipFile) as exc:
                what = f"{path}: file ends inside a frame after line {reader.lineno}"
                if isinstance(exc, (EOFError, gzip.BadGzipFile)):
                    what = f"{path}: damaged gzip stream after line {reader.lineno} ({exc})"
                if not last:
                    raise DumpError(
                        f"{what}, and it is not the last dump file; delete or regenerate it"
                    ) from None
                warnings.warn(f"{what}; skipping that (last) frame", DumpWarning, stacklevel=3)
                continue
        if nframes == 0:
            if not last:
                raise DumpError(f"{path}: dump file holds no frame; delete or regenerate it")
            warnings.warn(f"{path}: empty dump file skipped (last file)", DumpWarning, stacklevel=3)


def iter_dump_frames(
    paths: str | Path | Sequence[str | Path],
    columns: Sequence[str] | None = None,
    optional: Sequence[str] = (),
) -> Iterator[DumpFrame]:
    """Yield the frames of one or more dump files, in the order given.

    Frames are read as text and parsed a batch of up to :data:`BATCH_BYTES` at a time.

    Parameters
    ----------
    paths : path or sequence of paths
        Dump files (plain or gzip, detected by content), read in this order. Use
        :func:`sorted_dump_paths` to order ``dump.<step>.txt`` files by step.
    columns : sequence of str, optional
        Parse only these columns (faster); all when None. Rows are still checked for
        the field count the header names.
    optional : sequence of str
        With ``columns``: further columns parsed when the dump has them (e.g. ``mol``).

    Yields
    ------
    DumpFrame
        One frame at a time (memory bounded by one batch of frames).

    Raises
    ------
    DumpError
        A missing file, a malformed frame (message gives file and line), an empty or
        truncated file that is not the last one.

    Warns
    -----
    DumpWarning
        When the last file ends inside a frame, or is empty: that frame is skipped.
    """
    plist = [Path(paths)] if isinstance(paths, (str, Path)) else [Path(p) for p in paths]
    batch: list[_RawFrame] = []
    use: list[int] = []
    size = 0
    for raw in _iter_raw(plist):
        if batch and (raw.columns != batch[0].columns or size + len(raw.block) > BATCH_BYTES):
            yield from _parse_batch(batch, use)
            batch, size = [], 0
        if not batch:
            use = _selection(raw, columns, optional)
        batch.append(raw)
        size += len(raw.block)
    if batch:
        yield from _parse_batch(batch, use)


def read_dump(paths: str | Path | Sequence[str | Path]) -> pd.DataFrame:
    """Read whole dump files into one tidy DataFrame (one row per atom per step).

    Convenience for small dumps: unlike :func:`iter_dump_frames` this holds everything
    in memory. Columns: ``step`` then the dump's own columns (ids, mol and type as int64).

    Raises
    ------
    DumpError
        As :func:`iter_dump_frames`, or when frames disagree on their columns.
    """
    parts = []
    columns: tuple[str, ...] | None = None
    for frame in iter_dump_frames(paths):
        if columns is None:
            columns = frame.columns
        elif frame.columns != columns:
            raise DumpError(
                f"{frame.source} line {frame.line}: columns {frame.columns} differ "
                f"from the first frame's {columns}; dump one layout per run"
            )
        df = pd.DataFrame(frame.data, columns=list(frame.columns))
        df.insert(0, "step", frame.step)
        parts.append(df)
    if not parts:
        return pd.DataFrame({"step": pd.Series(dtype=np.int64)})
    out = pd.concat(parts, ignore_index=True)
    for name in ("id", "mol", "type"):
        if name in out:
            out[name] = np.rint(out[name]).astype(np.int64)
    return out
