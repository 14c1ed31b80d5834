"""Damaged thermo rows of a LIGGGHTS log are counted, reported, and never silently dropped."""

from __future__ import annotations

import numpy as np
import pytest

from tribodem.analysis import DumpWarning, read_thermo
from tribodem.analysis.thermo import MAX_DAMAGED_FRACTION
from tribodem.errors import DumpError

HEADER = "Step Time Atoms f_tribo[1] f_tribo[2]\n"


def _rows(steps) -> list[str]:
    return [f"{s:8d} {s * 1e-5:10.6g} 320 {-s * 1e-15:.9g} {s * 1e-15:.9g}\n" for s in steps]


def _log(body: list[str], closed: bool = True) -> str:
    tail = ["Loop time of 1.0 on 1 procs for 100 steps with 320 atoms\n"] if closed else []
    return (
        "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)\nSetting up run ...\n"
        + HEADER
        + "".join(body + tail)
    )


def test_clean_log_with_messages_warns_nothing(tmp_path):
    body = _rows(range(0, 1000, 10))
    body.insert(5, "WARNING: fix tribocharge: transfer gain g = 1.2 > 1 (overshoot)\n")
    body.insert(9, "INFO: Particle insertion ins: inserted 40 particle templates\n")
    p = tmp_path / "log.liggghts"
    p.write_text(_log(body))
    log = read_thermo(p)  # filterwarnings = error: any warning fails the test
    assert log.damaged == () and log.blocks[0].data.shape == (100, 5)


def test_damaged_rows_are_counted_and_reported(tmp_path):
    body = _rows(range(0, 1000, 10))  # 100 rows
    body[10] = body[10].rsplit(" ", 2)[0] + "\n"  # two fields lost
    body[20] = body[20].replace("320", "3x0")  # not a number
    body[30] = body[30].replace(body[30].split()[3], "nan")  # non-finite
    body[40] = "\x8f\x00\x13garbage" + body[40]  # binary bytes in front of a row
    p = tmp_path / "log.liggghts"
    raw = _log(body).encode()
    p.write_bytes(raw.replace(b"\xc2\x8f", b"\xff"))
    with pytest.warns(DumpWarning, match=r"log\.liggghts: 4 of 100 thermo rows damaged") as rec:
        log = read_thermo(p)
    msg = str(rec[0].message)
    assert "header names 5" in msg and "not a number" in msg and "+1 more" in msg
    assert [ln for ln, _ in log.damaged] == [14, 24, 34, 44]  # 3 lines before the rows
    steps, q = log.series("f_tribo[2]")
    expect = np.array([s for k, s in enumerate(range(0, 1000, 10)) if k not in (10, 20, 30, 40)])
    np.testing.assert_array_equal(steps, expect)
    np.testing.assert_allclose(q, expect * 1e-15, rtol=1e-9)


def test_random_bytes_written_into_a_log(tmp_path):
    # the case: 2,000 random bytes overwrite the middle of the log
    rng = np.random.default_rng(3)
    p = tmp_path / "log.liggghts"
    raw = bytearray(_log(_rows(range(0, 100_000, 10))).encode())  # 10,000 rows
    at = len(raw) // 2
    raw[at : at + 2000] = rng.integers(0, 256, 2000, dtype=np.uint8).tobytes()
    p.write_bytes(bytes(raw))
    with pytest.warns(DumpWarning, match="thermo rows damaged and dropped") as rec:
        log = read_thermo(p)
    n = len(log.damaged)
    assert n >= 1 and f"{n} of " in str(rec[0].message)
    # every row kept is a clean row of the written sequence
    steps, q = log.series("f_tribo[2]")
    assert np.all(steps % 10 == 0)
    np.testing.assert_allclose(q, steps * 1e-15, rtol=1e-9)


def test_too_many_damaged_rows_is_an_error(tmp_path):
    body = _rows(range(0, 200, 10))  # 20 rows
    for k in (3, 7):  # 2 of 20 = 10 % > 5 %
        body[k] = body[k][:12] + "\n"
    p = tmp_path / "log.liggghts"
    p.write_text(_log(body))
    assert 2 > MAX_DAMAGED_FRACTION * 20
    with pytest.raises(DumpError, match=r"2 of 20 thermo rows damaged.*cannot be trusted"):
        read_thermo(p)


def test_a_row_cut_by_a_kill_is_not_damage(tmp_path):
    # killed mid-row; the resumed session appends to the same log from read_restart on
    # (its setup lines start with numbers: '1 by 1 by 1 MPI processor grid', '320 atoms')
    first = _rows(range(0, 500, 10))
    cut = first[-1][:14]
    resumed = (
        "read_restart restart/tribodem.300.restart\n  1 by 1 by 1 MPI processor grid\n  320 atoms\n"
    )
    text = (
        _log(first[:-1], closed=False)
        + cut
        + resumed
        + HEADER
        + "".join(_rows(range(300, 800, 10)))
    )
    p = tmp_path / "log.liggghts"
    p.write_text(text + "   800 0.00")  # and the resumed run still writing its last row
    log = read_thermo(p)  # no warning
    assert log.damaged == ()
    steps, _ = log.series("f_tribo[2]")
    np.testing.assert_array_equal(steps, np.arange(0, 800, 10))


def test_a_log_that_turns_nan_says_the_run_blew_up(tmp_path):
    body = _rows(range(0, 200, 10))
    body[12:] = [f"{s:8d} {s * 1e-5:10.6g} 320 nan -nan\n" for s in range(120, 200, 10)]
    p = tmp_path / "log.liggghts"
    p.write_text(_log(body))
    with pytest.raises(DumpError, match=r"8 of 20 thermo rows damaged .*non-finite.*blew up"):
        read_thermo(p)
