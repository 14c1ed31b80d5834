"""``tribodem analyse`` on a real short drum run with fix tribocharge (marker liggghts).

The run is made by the test: 12 four-sphere ellipsoids in the paper's drum at E × 1e-4,
settled loosely, then 0.06 s of rotation (about 20 s here). ``TRIBODEM_REAL_RUN`` may name
a finished run directory to check instead (it is copied, never modified). The checks hold
for any real run: charge conservation between particles and drum (SPEC §4), the dump's Σq
against the fix's own thermo total, polar-cell sums against the total, and positive
charging against the steel drum.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tribodem.cli import main

pytestmark = pytest.mark.liggghts


def _short_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Render and simulate a 12-particle drum run (liggghts-tribo, one rank)."""
    import trimesh
    from tests.deck.conftest import case_text

    from tribodem.case import loads_case, resolve_case
    from tribodem.deck.rundir import write_run_dir
    from tribodem.deck.simulate import simulate

    monkeypatch.setenv("TRIBODEM_CACHE", str(tmp_path / "cache"))
    stl = tmp_path / "ellipsoid.stl"
    trimesh.creation.icosphere(subdivisions=2).apply_scale((1.2e-4, 1.0e-4, 0.8e-4)).export(stl)
    text = case_text(stl, (("a", 12, 4),), "settle_velocity = 2e-2\nsettle_max_time = 0.05\n")
    overrides = [
        "run.stiffness_scale=1e-4",
        "run.duration=0.06",
        "run.dump_interval=0.01",
        "run.restart_interval=0.06",
        "drum.rpm=60",
    ]
    case = loads_case(text, source="real-run.toml", base_dir=tmp_path, overrides=overrides)
    run = tmp_path / "run"
    write_run_dir(resolve_case(case), run)
    simulate(run, report=None)
    return run


@pytest.fixture
def real_run(tmp_path, monkeypatch):
    src = os.environ.get("TRIBODEM_REAL_RUN")
    if not src:
        from tribodem.engine import find_driver

        find_driver()  # EngineError (a failure, not a skip) if the plugin is not built
        return _short_run(tmp_path, monkeypatch)
    dst = tmp_path / "run"
    shutil.copytree(Path(src), dst, ignore=shutil.ignore_patterns("analysis", "restart"))
    return dst


def test_analyse_real_run(real_run):
    assert main(["analyse", str(real_run), "--quiet"]) == 0
    out = real_run / "analysis"
    ts = pd.read_csv(out / "timeseries.csv")
    rec = json.loads((out / "fit.json").read_text())
    q = ts["particle_charge"].to_numpy()
    scale = np.abs(q).max()
    assert scale > 0
    assert q[-1] > 0  # particles charge positive against the steel drum (SPEC §4)
    # fix tribocharge conserves charge; the log prints ~8 significant digits
    assert rec["charge_conservation_error"] < 1e-4
    if rec["dump_steps_in_log"] > 1:  # dumps on thermo steps: compare without interpolation
        assert rec["dump_vs_log_charge_error"] < 1e-4
    cells = pd.read_csv(out / "polar_maps.csv")
    np.testing.assert_allclose(
        cells.groupby("time")["charge"].sum(), q, rtol=1e-6, atol=1e-9 * scale
    )
