"""PLACE FOR THE REAL-RUN TEST: ``tribodem analyse`` on a short drum run with fix tribocharge.

Until the deck engineer's runs exist this test runs only when ``TRIBODEM_REAL_RUN`` names
a finished run directory (it is copied, never modified). It checks what must hold for any
real run: charge conservation between particles and drum (SPEC §4), the dump's Σq
against the fix's own thermo total, polar-cell sums against the total, and positive
charging against the steel drum. Replace the environment variable by a run produced in
the test (``liggghts`` marker) once a short case is fast enough.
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


@pytest.fixture
def real_run(tmp_path):
    src = os.environ.get("TRIBODEM_REAL_RUN")
    if not src:
        pytest.skip("set TRIBODEM_REAL_RUN to a finished short drum run directory")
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
