"""Charge conservation, rank independence and exact restarts of fix tribocharge.

40 bodies of 8 spheres bounce in a closed box (wall and pair charging). One run on one
rank writes a restart file and continues; the restart is then run again on one and on
two ranks. Insertion differs between rank counts, so ranks are compared from one
restart file.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from plugin_decks import box_deck, read_last_dump, thermo_rows

from tribodem.engine import run_deck

pytestmark = pytest.mark.liggghts

STEPS = 4000


@pytest.fixture(scope="module")
def box_runs(tmp_path_factory, driver):
    """Dumps and thermo of: continuous run, restart on 1 rank, restart on 2 ranks."""
    root = tmp_path_factory.mktemp("box")
    out = {}
    box_deck(root, "init", steps_before=STEPS, steps_after=STEPS)
    res = run_deck(root / "in.box_init", driver=driver)
    out["continuous"] = (read_last_dump(root / "post"), res.stdout)
    for nprocs in (1, 2):
        work = root / f"np{nprocs}"
        work.mkdir()
        shutil.copytree(root / "restart", work / "restart")
        shutil.copy(root / "box.stl", work / "box.stl")
        deck = box_deck(work, "restart", steps_after=STEPS)
        res = run_deck(deck, nprocs=nprocs, driver=driver)
        out[f"np{nprocs}"] = (read_last_dump(work / "post"), res.stdout)
    return out


def _array(atoms: dict, column: str) -> np.ndarray:
    return np.array([atoms[i][column] for i in sorted(atoms)])


@pytest.mark.parametrize("run", ["continuous", "np1", "np2"])
def test_charge_is_conserved(box_runs, run):
    atoms, stdout = box_runs[run]
    rows = [r for r in thermo_rows(stdout) if "f_tribo[1]" in r or "tribo[1]" in r]
    key_w = "tribo[1]" if "tribo[1]" in rows[-1] else "f_tribo[1]"
    key_p = key_w.replace("[1]", "[2]")
    worst = 0.0
    for r in rows:
        total = abs(r[key_p]) + abs(r[key_w])
        if total > 0:
            worst = max(worst, abs(r[key_p] + r[key_w]) / total)
    q = _array(atoms, "f_tribo[1]")
    print(
        f"{run}: {len(rows)} thermo rows, particle charge {rows[-1][key_p]:.6e} C, "
        f"wall {rows[-1][key_w]:.6e} C, worst |wall+particles|/(|wall|+|particles|) = {worst:.2e}; "
        f"dump sum {q.sum():.6e} C"
    )
    assert rows[-1][key_p] > 0  # the drum (higher work function) charges particles positive
    assert worst <= 1e-12
    assert q.sum() == pytest.approx(rows[-1][key_p], rel=1e-12, abs=0)


def test_enough_collisions_to_matter(box_runs):
    atoms, stdout = box_runs["np2"]
    nwall, npair = _array(atoms, "f_tribo[2]").sum(), _array(atoms, "f_tribo[3]").sum()
    print(f"per-atom collision counts: wall {nwall:.0f}, pair {npair:.0f} (each pair twice)")
    assert nwall > 50 and npair > 100
    assert "Nghost" in stdout


@pytest.mark.parametrize("other", ["np1", "np2"])
def test_restart_and_ranks_reproduce_the_continuous_run(box_runs, other):
    ref, _ = box_runs["continuous"]
    atoms, _ = box_runs[other]
    assert sorted(ref) == sorted(atoms)
    q_ref, q = _array(ref, "f_tribo[1]"), _array(atoms, "f_tribo[1]")
    scale = np.abs(q_ref).max()
    dq = np.abs(q - q_ref).max() / scale
    print(
        f"{other} vs continuous: max |dq|/max|q| = {dq:.2e}, max |dx| = "
        f"{np.abs(_array(atoms, 'x') - _array(ref, 'x')).max():.2e} m"
    )
    for column in ("f_tribo[2]", "f_tribo[3]"):
        assert np.array_equal(_array(atoms, column), _array(ref, column))
    # LIGGGHTS reproduces the trajectory bit for bit here (measured 0); allow rounding
    assert dq <= 1e-12
