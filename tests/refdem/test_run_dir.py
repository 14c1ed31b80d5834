"""A rendered case run by the reference engine writes what the analysis reads."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from tribodem.analysis.base import RunData
from tribodem.cli import main
from tribodem.constants import EPSILON_0

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("renewal", [0.0, 1.0])
def test_reference_run_directory_serves_the_analysis(tmp_path, capsys, renewal):
    run = tmp_path / "run"
    sets = [
        "particles.shape=sphere",
        "particles.spheres=1",
        "particles.count=12",
        "run.duration=0.01",
        "run.settle_max_time=0.03",
        "run.dump_interval=0.005",
        f"charge.rolling_renewal={renewal}",
    ]
    argv = ["deck", str(ROOT / "cases" / "quick.toml"), "-o", str(run)]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    from tribodem.refdem.run import simulate_reference

    res = simulate_reference(run, report=None)
    manifest = json.loads((run / "run.json").read_text())
    assert manifest["engine"] == "reference"
    assert manifest["status"] == "complete"
    assert manifest["charge_start_step"] == res.charge_start_step
    assert res.end_step - res.charge_start_step == manifest["rotate_steps"]
    assert (run / "done.txt").read_text().split()[0] == str(res.end_step)

    data = RunData(run)
    frames = list(data.frames())
    assert frames[0].step == res.charge_start_step and frames[-1].step == res.end_step
    # one instant per row: the charge starts on a dump step, every dump has a thermo row
    assert res.charge_start_step % manifest["dump_steps"] == 0
    steps = np.array([f.step for f in frames])
    assert np.isin(steps, data.thermo_series("wall_charge")[0]).all()
    last = frames[-1]
    assert last.q.shape == (12,)
    # thermo: particle charge equals the dumped sum, the wall holds the opposite charge
    q_thermo = data.thermo_at("particle_charge", np.array([res.end_step]))[0]
    assert abs(q_thermo - last.q.sum()) <= 1e-9 * np.abs(last.q).sum()
    q_wall = data.thermo_at("wall_charge", np.array([res.end_step]))[0]
    assert abs(q_wall + q_thermo) <= 1e-9 * max(abs(q_thermo), 1e-30)
    # spheres touching the charging wall charge positive (φ_drum > φ_particle), never
    # beyond the wall equilibrium A_sp ε0 Δφ / (ξ z) for g < 1
    a_sp = manifest["particle_types"]["1"]["a_sp"]
    q_inf = a_sp * EPSILON_0 * (4.70 - 4.52) / (2.0 * 130e-9)
    assert last.q.max() > 0.0
    assert np.all(last.q <= q_inf * (1 + 1e-9))
    assert math.isfinite(float(last.q.sum()))
    # collision counts: the dumped per-sphere wall collisions sum to thermo f_tribo[3];
    # with rolling renewal the deck's renewal columns f_tribo[7], f_tribo[8] follow
    from tribodem.analysis.dump import iter_dump_frames
    from tribodem.analysis.thermo import read_thermo

    log = read_thermo(run / "log.liggghts")
    cols = manifest["thermo_columns"]
    n_wall = log.series(cols["wall_collisions"])[1][-1]
    dumped = next(iter(iter_dump_frames([run / "post" / f"dump.{res.end_step}.txt"])))
    assert n_wall == dumped[manifest["dump_columns"]["wall_collisions"]].sum() > 0
    assert ("wall_renewals" in cols) == (renewal > 0) == ("pair_renewals" in cols)
    assert log.has("f_tribo[7]") == (renewal > 0) == log.has("f_tribo[8]")
    if renewal > 0:
        assert (cols["wall_renewals"], cols["pair_renewals"]) == ("f_tribo[7]", "f_tribo[8]")
        renew_wall = log.series(cols["wall_renewals"])[1][-1]
        assert 0 < renew_wall <= n_wall  # settled spheres roll on the turning drum
        assert (
            log.series(cols["pair_renewals"])[1][-1] <= log.series(cols["pair_collisions"])[1][-1]
        )
    capsys.readouterr()
