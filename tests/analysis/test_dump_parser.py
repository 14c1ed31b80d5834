"""The dump parser: round trips, header-named columns, gzip, many frames per file,
truncated, empty and malformed files."""

from __future__ import annotations

import gzip
import warnings

import numpy as np
import pytest

from tribodem.analysis import DumpWarning, iter_dump_frames, read_dump
from tribodem.analysis.dump import sorted_dump_paths
from tribodem.analysis.synthetic import DUMP_COLUMNS, format_frame
from tribodem.errors import DumpError


def _data(rng, n, ncol=None):
    ncol = ncol or len(DUMP_COLUMNS)
    d = rng.normal(size=(n, ncol)) * 1e-3
    d[:, 0] = rng.permutation(n) + 1
    d[:, 1] = (d[:, 0] - 1) // 4 + 1
    d[:, 2] = 1 + (d[:, 1] % 2)
    return d


def _close(a, b):
    # format_frame writes 9 significant digits
    np.testing.assert_allclose(a, b, rtol=1e-8, atol=0)


def test_single_frame_round_trip(tmp_path, rng):
    data = _data(rng, 37)
    path = tmp_path / "dump.100.txt"
    path.write_bytes(format_frame(100, data))
    (frame,) = list(iter_dump_frames(path))
    assert frame.step == 100 and frame.natoms == 37
    assert frame.columns == DUMP_COLUMNS
    _close(frame.data, data)
    assert np.array_equal(frame.ints("id"), data[:, 0].astype(int))
    _close(frame["f_tribo[1]"], data[:, 10])
    np.testing.assert_array_equal(frame.box, [[-2e-3, 2e-3]] * 3)
    assert frame.line == 1


def test_columns_found_by_header_name(tmp_path, rng):
    cols = ("type", "f_tribo[1]", "x", "id", "mol", "y", "z")
    data = _data(rng, 10, len(cols))
    data[:, 3] = np.arange(1, 11)
    data[:, 0] = 1
    path = tmp_path / "d.txt"
    path.write_bytes(format_frame(5, data, columns=cols))
    (frame,) = list(iter_dump_frames(path))
    _close(frame["f_tribo[1]"], data[:, 1])
    _close(frame["y"], data[:, 5])
    with pytest.raises(DumpError, match=r"no column 'vx'"):
        frame["vx"]


def test_many_frames_per_file_plain_and_gzip(tmp_path, rng):
    frames = [(s, _data(rng, 20 + s // 10)) for s in (0, 10, 20, 30)]
    blob = b"".join(format_frame(s, d) for s, d in frames)
    (tmp_path / "all.txt").write_bytes(blob)
    with gzip.open(tmp_path / "all.txt.gz", "wb") as fh:
        fh.write(blob)
    for name in ("all.txt", "all.txt.gz"):
        got = list(iter_dump_frames(tmp_path / name))
        assert [f.step for f in got] == [0, 10, 20, 30]
        for f, (_, d) in zip(got, frames, strict=True):
            _close(f.data, d)
        # line numbers of each frame header: 9 header lines + n atoms per frame
        starts = np.cumsum([0] + [9 + d.shape[0] for _, d in frames[:-1]]) + 1
        assert [f.line for f in got] == list(starts)


def test_zero_atom_frame_and_blank_lines(tmp_path, rng):
    d = _data(rng, 3)
    blob = format_frame(0, d[:0]) + b"\n" + format_frame(7, d) + b"\n\n"
    (tmp_path / "x.txt").write_bytes(blob)
    got = list(iter_dump_frames(tmp_path / "x.txt"))
    assert [f.natoms for f in got] == [0, 3]
    assert got[0].data.shape == (0, len(DUMP_COLUMNS))


def test_truncated_last_frame_is_skipped_with_warning(tmp_path, rng):
    good = format_frame(0, _data(rng, 8))
    bad = format_frame(10, _data(rng, 8))
    for cut in (20, len(bad) - 40, len(bad) - 1):  # in the header, mid-row, last newline
        (tmp_path / "t.txt").write_bytes(good + bad[:cut])
        with pytest.warns(DumpWarning, match="ends inside a frame"):
            got = list(iter_dump_frames(tmp_path / "t.txt"))
        assert [f.step for f in got] == [0]


def test_truncated_gzip_is_skipped_with_warning(tmp_path, rng):
    blob = gzip.compress(format_frame(0, _data(rng, 500)) + format_frame(1, _data(rng, 500)))
    (tmp_path / "t.gz").write_bytes(blob[: len(blob) * 3 // 4])
    with pytest.warns(DumpWarning):
        got = list(iter_dump_frames(tmp_path / "t.gz"))
    assert [f.step for f in got] == [0]


def test_truncated_file_before_the_last_is_an_error(tmp_path, rng):
    a, b = tmp_path / "dump.0.txt", tmp_path / "dump.10.txt"
    a.write_bytes(format_frame(0, _data(rng, 5))[:-30])
    b.write_bytes(format_frame(10, _data(rng, 5)))
    with pytest.raises(DumpError, match=r"dump\.0\.txt.*not the last"):
        list(iter_dump_frames([a, b]))


def test_empty_files(tmp_path, rng):
    a, b = tmp_path / "dump.0.txt", tmp_path / "dump.10.txt"
    a.write_bytes(format_frame(0, _data(rng, 5)))
    b.write_bytes(b"")
    with pytest.warns(DumpWarning, match="empty"):
        assert [f.step for f in iter_dump_frames([a, b])] == [0]
    with pytest.raises(DumpError, match="holds no frame"):
        list(iter_dump_frames([b, a]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DumpWarning)
        assert len(read_dump([b])) == 0


@pytest.mark.parametrize(
    ("mangle", "line", "what"),
    [
        (lambda t: t.replace(b"ITEM: NUMBER OF ATOMS", b"ITEM: NATOMS"), 3, "NUMBER OF ATOMS"),
        (lambda t: t.replace(b"TIMESTEP\n0\n", b"TIMESTEP\nzero\n"), 2, "one int"),
        (lambda t: t.replace(b"\n3 ", b"\n3 7 ", 1), None, "values, header names"),
        (lambda t: t.replace(b"\n2 ", b"\n", 1), None, "12 values, header names 13"),
    ],
)
def test_malformed_frames_name_file_and_line(tmp_path, rng, mangle, line, what):
    d = _data(rng, 6)
    d[:, 0] = np.arange(1, 7)
    text = mangle(format_frame(0, d))
    path = tmp_path / "bad.txt"
    path.write_bytes(text)
    with pytest.raises(DumpError, match=what) as exc:
        list(iter_dump_frames(path))
    msg = str(exc.value)
    assert str(path) in msg
    if line is None:  # an atom row: find the mangled row's line independently
        lines = text.split(b"\n")
        line = next(
            i + 1 for i, ln in enumerate(lines[9:], start=9) if len(ln.split()) != len(DUMP_COLUMNS)
        )
    assert f"line {line}:" in msg


def test_non_numeric_atom_value(tmp_path, rng):
    d = _data(rng, 6)
    text = format_frame(0, d).split(b"\n")
    row = text[12].split()
    row[4] = b"1.0e-3x"
    text[12] = b" ".join(row)
    path = tmp_path / "bad.txt"
    path.write_bytes(b"\n".join(text))
    with pytest.raises(DumpError, match=r"line 13: .*non-numeric"):
        list(iter_dump_frames(path))


def test_genuine_nan_values_are_kept(tmp_path, rng):
    d = _data(rng, 4)
    d[2, 5] = np.nan
    path = tmp_path / "nan.txt"
    path.write_bytes(format_frame(0, d))
    (frame,) = list(iter_dump_frames(path))
    assert np.isnan(frame.data[2, 5])
    assert np.isfinite(np.delete(frame.data.ravel(), 2 * 13 + 5)).all()


def test_missing_file_and_natural_sort(tmp_path):
    with pytest.raises(DumpError, match="not found"):
        list(iter_dump_frames(tmp_path / "nope.txt"))
    names = ["dump.10000.txt", "dump.200.txt", "dump.3000.txt", "dump.0.txt"]
    assert [p.name for p in sorted_dump_paths(tmp_path / n for n in names)] == [
        "dump.0.txt",
        "dump.200.txt",
        "dump.3000.txt",
        "dump.10000.txt",
    ]


def test_read_dump_tidy_frame(tmp_path, rng):
    d0, d1 = _data(rng, 4), _data(rng, 6)
    (tmp_path / "a.txt").write_bytes(format_frame(0, d0) + format_frame(5, d1))
    df = read_dump(tmp_path / "a.txt")
    assert list(df.columns) == ["step", *DUMP_COLUMNS]
    assert len(df) == 10 and df["id"].dtype == np.int64
    assert (df["step"].to_numpy() == [0] * 4 + [5] * 6).all()
    _close(df.loc[df.step == 5, "x"].to_numpy(), d1[:, 3])


def test_column_selection(tmp_path, rng):
    d = _data(rng, 50)
    path = tmp_path / "sel.txt"
    path.write_bytes(format_frame(0, d) + format_frame(1, d[:7]))
    got = list(iter_dump_frames(path, columns=["f_tribo[1]", "id", "x"], optional=["mol", "q"]))
    assert got[0].columns == ("id", "mol", "x", "f_tribo[1]")  # file order
    _close(got[0].data, d[:, [0, 1, 3, 10]])
    _close(got[1]["x"], d[:7, 3])
    with pytest.raises(DumpError, match=r"line 1: dump has no column q\b"):
        list(iter_dump_frames(path, columns=["id", "q"]))


def test_short_row_in_an_unselected_column_is_still_caught(tmp_path, rng):
    d = _data(rng, 9)
    lines = format_frame(0, d).split(b"\n")
    lines[14] = b" ".join(lines[14].split()[:-1]) + b" "  # drop f_tribo[3] of one row
    path = tmp_path / "short.txt"
    path.write_bytes(b"\n".join(lines))
    with pytest.raises(DumpError, match=r"line 15: .*12 values, header names 13"):
        list(iter_dump_frames(path, columns=["id", "x"]))


def test_padded_columns_take_the_whitespace_path(tmp_path, rng):
    # a `dump_modify format` with field widths pads with several spaces
    d = _data(rng, 12)
    head, rows = format_frame(3, d[:0]), []
    for row in d:
        rows.append(" ".join(f"{v:>16.9g}" for v in row))
    path = tmp_path / "pad.txt"
    path.write_bytes(
        head.replace(b"NUMBER OF ATOMS\n0", b"NUMBER OF ATOMS\n12")
        + "\n".join(rows).encode()
        + b"\n"
    )
    (frame,) = list(iter_dump_frames(path, columns=["id", "z"]))
    _close(frame.data, d[:, [0, 5]])
    (frame,) = list(iter_dump_frames(path))
    _close(frame.data, d)


@pytest.mark.parametrize("trailing", [True, False])
@pytest.mark.parametrize("change", ["long", "short"])
def test_row_length_checked_with_column_selection(tmp_path, rng, trailing, change):
    d = _data(rng, 9)
    lines = format_frame(0, d).split(b"\n")
    if not trailing:
        lines = [ln.rstrip() for ln in lines]
    toks = lines[13].split()
    toks = [*toks, b"7"] if change == "long" else toks[:-1]
    lines[13] = b" ".join(toks) + (b" " if trailing else b"")
    path = tmp_path / "len.txt"
    path.write_bytes(b"\n".join(lines))
    n = len(toks)
    with pytest.raises(DumpError, match=rf"line 14: .*{n} values, header names 13"):
        list(iter_dump_frames(path, columns=["id", "x"]))
