"""The LIGGGHTS log thermo parser: several runs, interleaved warnings, case-insensitive names."""

from __future__ import annotations

import numpy as np
import pytest

from tribodem.analysis import read_thermo
from tribodem.errors import DumpError

LOG = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, compiled 2020)
units si
thermo_style custom step atoms ke
Setting up run ...
Memory usage per processor = 5.9 Mbytes
Step Atoms KinEng
       0        0            0
     100      320    1.5e-09
INFO: Particle insertion ins: inserted 40 particle templates (mass 1.1e-06) at step 101
     200      320    2.5e-09
Loop time of 0.5 on 1 procs for 200 steps with 320 atoms

Step Time Atoms f_tribo[1] f_tribo[2]
     200   0.002  320   -0    0
     300   0.003  320   -1e-12 1e-12
WARNING: fix tribocharge (id tribo): transfer gain 1.2 > 1 (overshoot)
     400   0.004  320   -3e-12 3e-12
Loop time of 1.0 on 1 procs for 200 steps with 320 atoms
Step Time Atoms TRIBO[1] tribo[2]
     400   0.004  320   -3e-12 3e-12
     500   0.005  320   -4e-12 4e-12
     600   0.006  32
"""


def test_blocks_rows_and_series(tmp_path):
    path = tmp_path / "log.liggghts"
    path.write_text(LOG)
    log = read_thermo(path)
    assert [b.columns[0] for b in log.blocks] == ["Step"] * 3
    assert [b.data.shape for b in log.blocks] == [(3, 3), (3, 5), (2, 5)]
    assert log.blocks[1].line == 13
    # case-insensitive, duplicated boundary step 400 kept once, truncated last row dropped
    steps, wall = log.series("f_tribo[1]")
    np.testing.assert_array_equal(steps, [200, 300, 400, 500])
    np.testing.assert_array_equal(wall, [0, -1e-12, -3e-12, -4e-12])
    steps, ke = log.series("kineng")
    np.testing.assert_array_equal(ke, [0, 1.5e-9, 2.5e-9])
    assert log.has("TIME") and not log.has("f_tribo[3]")
    # LIGGGHTS prints f_tribo[1] as tribo[1]: both spellings find it; a bare name does
    # not pick up a prefixed header
    assert log.blocks[2].index("f_tribo[1]") == log.blocks[2].index("TRIBO[1]") == 3
    assert log.blocks[1].index("tribo[1]") is None
    with pytest.raises(DumpError, match=r"no thermo column 'f_tribo\[3\]'"):
        log.series("f_tribo[3]")


def test_missing_log(tmp_path):
    with pytest.raises(DumpError, match="log not found"):
        read_thermo(tmp_path / "log.liggghts")


# A run killed after step 600 and resumed from its restart at step 400 (`tribodem simulate
# --resume` appends to the log): the abandoned rows 500-600 differ from the continued ones;
# then killed again before step 800 and resumed from 700.
RESUMED = """Step Time Atoms tribo[1] tribo[2]
     300   0.003  320   -1e-12 1e-12
     400   0.004  320   -2e-12 2e-12
     500   0.005  320   -9e-12 9e-12
     600   0.006  320   -9e-12 9e-12
     7
Reading restart file ...
Step Time Atoms tribo[1] tribo[2]
     400   0      320   -2e-12 2e-12
     500   0.001  320   -3e-12 3e-12
     600   0.002  320   -4e-12 4e-12
     700   0.003  320   -5e-12 5e-12
     800   0.004  320   -8e-12 8e-12
Step Time Atoms tribo[1] tribo[2]
     700   0      320   -5e-12 5e-12
     800   0.001  320   -6e-12 6e-12
Loop time of 1.0 on 1 procs for 100 steps with 320 atoms
"""


def test_resumed_rows_replace_the_abandoned_ones(tmp_path):
    path = tmp_path / "log.liggghts"
    path.write_text(RESUMED)
    log = read_thermo(path)
    assert [b.data.shape[0] for b in log.blocks] == [4, 5, 2]
    assert log.superseded_from("f_tribo[1]") == [400, 700, np.inf]
    steps, wall = log.series("f_tribo[1]")
    np.testing.assert_array_equal(steps, [300, 400, 500, 600, 700, 800])
    np.testing.assert_array_equal(wall, -1e-12 * np.arange(1, 7))
    _, part = log.series("f_tribo[2]")
    np.testing.assert_array_equal(part, -wall)


def test_synthetic_resumed_run_has_one_instant_per_row(tmp_path, rng):
    from tribodem.analysis.pipeline import analyse_run
    from tribodem.analysis.synthetic import write_synthetic_run

    run = write_synthetic_run(tmp_path / "r", rng, n_frames=12, resumed_at=7)
    text = (run.run_dir / "log.liggghts").read_text()
    assert text.count(f"\n{int(run.log_steps[9]):8d} ") == 2  # a repeated, abandoned row
    log = read_thermo(run.run_dir / "log.liggghts")
    steps, wall = log.series("f_tribo[1]")
    np.testing.assert_array_equal(steps, run.log_steps)
    np.testing.assert_allclose(wall, run.wall_charge, rtol=1e-8)  # 9 digits in the log
    ts = analyse_run(run.run_dir, figures=False).timeseries.results
    np.testing.assert_array_equal(ts.step, run.steps)
    q = ts.particle_charge
    assert np.all(np.abs(q + ts.wall_charge) <= 1e-8 * np.abs(q))


# Debian's LIGGGHTS 3.8 cuts header names to 8 characters: a second fix `tribo_b` prints
# `tribo_b[` for each of its columns; the log echoes the deck's thermo_style line.
TWO_FIXES = """thermo_style custom step atoms ke
Step Atoms KinEng
       0        0            0
Loop time of 0.5 on 1 procs for 0 steps with 320 atoms
thermo_style custom step time atoms ke f_tribo[1] f_tribo[6] f_tribo_b[1] f_tribo_b[6] # both
    Step       Time    Atoms     KinEng   tribo[1]   tribo[6]   tribo_b[   tribo_b[
     200   0.002  320   1e-9   -1e-12  5   -2e-12  7
     300   0.003  320   1e-9   -3e-12  6   -4e-12  9
Loop time of 1.0 on 1 procs for 100 steps with 320 atoms
thermo_style custom step time f_tribo_b[1] &
  f_tribo_b[6]
Step Time tribo_b[ tribo_b[
     300   0.003   -4e-12  9
Loop time of 1.0 on 1 procs for 0 steps with 320 atoms
"""


def test_truncated_header_names_are_found_through_the_echoed_thermo_style(tmp_path):
    path = tmp_path / "log.liggghts"
    path.write_text(TWO_FIXES)
    log = read_thermo(path)
    b = log.blocks[1]
    assert b.keywords[4:] == ("f_tribo[1]", "f_tribo[6]", "f_tribo_b[1]", "f_tribo_b[6]")
    assert [b.index(n) for n in ("f_tribo_b[1]", "F_TRIBO_B[6]", "f_tribo[6]", "ke")] == [
        6,
        7,
        5,
        3,
    ]
    assert b.index("tribo[6]") == 5 and b.index("KinEng") == 3  # header names still work
    steps, over_b = log.series("f_tribo_b[6]")
    np.testing.assert_array_equal(steps, [200, 300])
    np.testing.assert_array_equal(over_b, [7, 9])
    # a continued thermo_style line is not read: its block has only the cut names
    assert log.blocks[2].keywords == () and log.blocks[2].index("f_tribo_b[1]") is None
    assert log.blocks[0].keywords == ("step", "atoms", "ke")


def test_a_thermo_style_that_does_not_pair_with_the_header_is_ignored(tmp_path):
    path = tmp_path / "log.liggghts"
    # one keyword fewer than the header, then names that are not the keywords' starts
    path.write_text(
        "thermo_style custom step f_tribo[1]\nStep Time tribo[1]\n 1 0.1 -1e-12\n"
        "Loop time of 1 on 1 procs for 1 steps with 1 atoms\n"
        "thermo_style custom step time f_other[1]\nStep Time tribo[1]\n 2 0.2 -2e-12\n"
    )
    log = read_thermo(path)
    assert [b.keywords for b in log.blocks] == [(), ()]
    np.testing.assert_array_equal(log.series("f_tribo[1]")[1], [-1e-12, -2e-12])
