"""A small drum in both engines from the same settled bed: statistical agreement.

LIGGGHTS settles 40 eight-sphere particles (cases/quick.toml, E × 1e-4) and rotates them
for 0.04 s; the reference starts from LIGGGHTS' settled bed (``post/bed.txt``, 17 digits).
Contact chaos and the
tangential histories the dump does not hold decorrelate the trajectories within
milliseconds, so only statistics can agree (for both drum motions: the static mesh with
a surface velocity, and the mesh turning from the charge start): the cumulative wall- and
pair-collision counts N (~100-150 by the end) and the total particle charge. Two independent runs
would differ by ~√N (Poisson, ~9 % at N ≈ 130); the band is 20 % (≈ 2.3 σ), one run
pair having shown 1-4 %.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths
from tribodem.cli import main

pytestmark = [pytest.mark.liggghts, pytest.mark.slow]

ROOT = Path(__file__).resolve().parents[2]
SETS = [
    "particles.count=40",
    "run.duration=0.04",
    "run.dump_interval=0.01",
    "run.settle_velocity=0.01",
    "run.settle_max_time=0.1",
]
BAND = 0.20


def _frames(run: Path) -> dict:
    return {f.step: f for f in iter_dump_frames(sorted_dump_paths(run.glob("post/dump.*.txt")))}


@pytest.mark.parametrize("motion", ["surface", "rotate"])
def test_small_drum_statistics_agree(motion, tmp_path, capsys, driver):
    from tribodem.deck.simulate import simulate
    from tribodem.refdem.run import simulate_reference

    runs = {}
    for name in ("liggghts", "reference"):
        runs[name] = tmp_path / name
        argv = ["deck", str(ROOT / "cases" / "quick.toml"), "-o", str(runs[name])]
        for s in [*SETS, f"drum.motion={motion}"]:
            argv += ["--set", s]
        assert main(argv) == 0
    simulate(runs["liggghts"], nprocs=1, report=None)
    simulate_reference(runs["reference"], report=None, start_from=runs["liggghts"])
    lig, ref = _frames(runs["liggghts"]), _frames(runs["reference"])
    steps = sorted(set(lig) & set(ref))
    assert len(steps) >= 4
    with capsys.disabled():
        for step in steps:
            a, b = lig[step], ref[step]
            print(
                f"step {step}: sum q {a['f_tribo[1]'].sum():.4e} / {b['f_tribo[1]'].sum():.4e} C,"
                f" wall {a['f_tribo[2]'].sum():.0f} / {b['f_tribo[2]'].sum():.0f}, "
                f"pair {a['f_tribo[3]'].sum() / 2:.0f} / {b['f_tribo[3]'].sum() / 2:.0f}"
            )
    # the same bed: the reference took LIGGGHTS' full-precision post/bed.txt, and both
    # engines print their first frame at %.10g (10 significant digits); so each value
    # agrees to one unit in its 10th digit (a rounding boundary); the rigid-body refit adds
    # ~1e-16 of the column's largest value (1e-12 of it allowed: a near-zero velocity
    # component prints finer than the fit resolves it)
    a0, b0 = lig[steps[0]], ref[steps[0]]
    (bed,) = iter_dump_frames([runs["liggghts"] / "post" / "bed.txt"])
    assert bed.step == steps[0] and np.array_equal(bed["id"], a0["id"])
    for col in ("x", "y", "z", "vx", "vy", "vz"):
        x, y = np.asarray(a0[col]), np.asarray(b0[col])
        digit = 10.0 ** (np.floor(np.log10(np.maximum(np.abs(x), 1e-300))) - 9)
        assert np.all(np.abs(x - y) <= digit + 1e-12 * np.abs(x).max()), col
    a, b = lig[steps[-1]], ref[steps[-1]]
    for col in ("f_tribo[1]", "f_tribo[2]", "f_tribo[3]"):
        sa, sb = a[col].sum(), b[col].sum()
        assert sa > 0.0
        assert abs(sb - sa) <= BAND * sa, col
