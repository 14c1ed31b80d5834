"""``tribodem analyse`` and ``tribodem compare`` on synthetic run directories with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from tribodem.analysis.synthetic import write_synthetic_run
from tribodem.cli import main
from tribodem.errors import EXIT_FAILURE

K_C, SIGMA_INF = 0.9, 6.13e-6


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    rng = np.random.default_rng(7)
    run = write_synthetic_run(
        tmp_path_factory.mktemp("run") / "r",
        rng,
        n_particles=30,
        n_frames=50,
        t_end=5.0,
        k_c=K_C,
        sigma_inf=SIGMA_INF,
        noise=2e-8,
        case_name="pei2015-dmax-III",
    )
    assert main(["analyse", str(run.run_dir), "--quiet"]) == 0
    return run


def _tau(q):  # independent τ: q (n_particles, n_sp), all particles have all indices
    q_i, q_s = q.mean(axis=0), q.mean()
    return math.sqrt(np.mean((q_i - q_s) ** 2)) / abs(q_s) if q_s else 0.0


def test_timeseries_matches_what_was_written(analysed):
    run = analysed
    ts = pd.read_csv(run.run_dir / "analysis/timeseries.csv")
    assert list(ts.columns[:6]) == [
        "time",
        "particle_charge",
        "wall_charge",
        "sigma_mean",
        "charge_to_mass",
        "tau",
    ]
    n_part = run.charges.shape[1]
    assert len(ts) == run.times.size  # settling frames before charge_start_step excluded
    np.testing.assert_allclose(ts["time"], run.times, rtol=1e-9, atol=1e-12)
    # the dump stores 9 significant digits
    np.testing.assert_allclose(ts["sigma_mean"], run.sigma, rtol=1e-7, atol=1e-18)
    np.testing.assert_allclose(
        ts["particle_charge"], run.charges.sum(axis=(1, 2)), rtol=1e-7, atol=1e-24
    )
    np.testing.assert_allclose(
        ts["charge_to_mass"],
        run.charges.sum(axis=(1, 2)) / (n_part * run.mass),
        rtol=1e-7,
        atol=1e-18,
    )
    wall = np.interp(run.steps, run.log_steps, run.wall_charge)
    np.testing.assert_allclose(ts["wall_charge"], wall, rtol=1e-7, atol=1e-24)
    tau = [_tau(q) for q in run.charges]
    np.testing.assert_allclose(ts["tau"], tau, rtol=1e-5, atol=1e-9)


def test_fit_json(analysed):
    rec = json.loads((analysed.run_dir / "analysis/fit.json").read_text())
    for key in (
        "k_c",
        "k_c_stderr",
        "sigma_0",
        "sigma_inf",
        "sigma_inf_stderr",
        "r2",
        "t_span",
        "extrapolated",
        "fixed_sigma_inf",
        "charge_conservation_error",
    ):
        assert key in rec
    assert rec["k_c"] == pytest.approx(K_C, rel=0.05, abs=0)
    assert abs(rec["k_c"] - K_C) < 4 * rec["k_c_stderr"]
    assert rec["sigma_inf"] == pytest.approx(SIGMA_INF, rel=0.02, abs=0)
    assert rec["t_span"] == pytest.approx(analysed.times[-1], rel=1e-6, abs=0)
    assert rec["extrapolated"] is False  # 5 s × 0.9 /s = 4.5 time constants
    fixed = rec["fixed_sigma_inf"]
    # run.json: ΔW = 4.70 − 4.52 V, ξ = 2, z = 130 nm (docs/model.md#condenser-model)
    assert fixed["sigma_inf"] == pytest.approx(
        8.8541878128e-12 * 0.18 / (2 * 130e-9), rel=1e-9, abs=0
    )
    assert fixed["k_c"] == pytest.approx(K_C, rel=0.05, abs=0)
    assert rec["charge_conservation_error"] < 0.02


def test_polar_maps_sum_to_total_charge(analysed):
    out = analysed.run_dir / "analysis"
    grid = pd.read_csv(out / "polar_grid.csv")
    assert len(grid) == 5 * 20
    cells = pd.read_csv(out / "polar_maps.csv").merge(grid, on=["ring", "sector"])
    ts = pd.read_csv(out / "timeseries.csv")
    per_time = cells.groupby("time")["charge"].sum().to_numpy()
    np.testing.assert_allclose(per_time, ts["particle_charge"], rtol=1e-6, atol=1e-24)
    areas = cells.groupby("time")["area"].sum().to_numpy()
    np.testing.assert_allclose(areas, math.pi * 1.5e-3**2, rtol=1e-8)
    assert cells.groupby("time")["count"].sum().eq(analysed.charges[0].size).all()
    np.testing.assert_allclose(cells["sigma_g"], cells["charge"] / cells["area"], rtol=1e-6)
    radial = pd.read_csv(out / "radial_profile.csv")
    np.testing.assert_allclose(
        radial.groupby("time")["charge"].sum(), ts["particle_charge"], rtol=1e-6, atol=1e-24
    )
    # the synthetic charge starts at the wall: outer ring ahead of the inner at the start
    first = radial[radial.time == radial.time.unique()[1]]
    assert first.mean_sphere_charge.iloc[-1] > 3 * first.mean_sphere_charge.iloc[0]


def test_per_particle_and_per_index_tables(analysed):
    out = analysed.run_dir / "analysis"
    pc = pd.read_csv(out / "particle_charges.csv")
    last = pc[pc.time == pc.time.max()].sort_values("particle")
    np.testing.assert_allclose(last["charge"], analysed.charges[-1].sum(axis=1), rtol=1e-7)
    bi = pd.read_csv(out / "charge_by_index.csv")
    np.testing.assert_allclose(bi.iloc[-1, 1:], analysed.charges[-1].mean(axis=0), rtol=1e-7)


def test_figures_written(analysed):
    out = analysed.run_dir / "analysis"
    for name in (
        "charge_maps",
        "sphere_maps",
        "charging",
        "tau",
        "primary_charge",
        "radial_profile",
    ):
        data = (out / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name


def test_json_output_and_one_file_gzip_layout(tmp_path, capsys):
    rng = np.random.default_rng(3)
    run = write_synthetic_run(
        tmp_path / "g", rng, n_particles=10, n_frames=20, k_c=K_C, compress=True, single_file=True
    )
    assert (
        main(
            ["analyse", str(run.run_dir), "--json", "--no-figures", "--quiet", "--cells", "4", "10"]
        )
        == 0
    )
    rec = json.loads(capsys.readouterr().out)
    assert rec["k_c"] == pytest.approx(K_C, rel=1e-4, abs=0)  # noise-free data
    cells = pd.read_csv(run.run_dir / "analysis/polar_maps.csv")
    assert len(cells) == 20 * 4 * 10


def test_bad_run_dir_is_a_one_line_error(tmp_path, capsys):
    assert main(["analyse", str(tmp_path), "--quiet"]) == EXIT_FAILURE
    err = capsys.readouterr().err
    assert "run.json" in err and "Traceback" not in err and err.count("\n") == 1


def test_compare_prints_paper_values(analysed, tmp_path, capsys):
    other = write_synthetic_run(
        tmp_path / "s",
        np.random.default_rng(5),
        n_particles=10,
        nspheres=1,
        n_frames=30,
        k_c=1.3,
        case_name="pei2015-sphere-x",
    )
    png = tmp_path / "cmp.png"
    assert main(["compare", str(analysed.run_dir), str(other.run_dir), "-o", str(png)]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    row3 = next(ln for ln in lines if ln.startswith("pei2015-dmax-III"))
    rows = next(ln for ln in lines if ln.startswith("pei2015-sphere-x"))
    assert row3.rstrip().endswith("0.43") and rows.rstrip().endswith("1.28")
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert main(["compare", str(analysed.run_dir), "-o", str(png)]) == 2  # refuses overwrite
    capsys.readouterr()
    assert (
        main(
            [
                "compare",
                str(analysed.run_dir),
                str(other.run_dir),
                "-o",
                str(png),
                "--force",
                "--json",
            ]
        )
        == 0
    )
    recs = json.loads(capsys.readouterr().out)
    assert [r["paper_k_c"] for r in recs] == [0.43, 1.28]
    assert recs[1]["k_c"] == pytest.approx(1.3, rel=1e-4, abs=0)


def test_manifest_errors(tmp_path):
    from tribodem.analysis import load_manifest
    from tribodem.errors import CaseError

    run = write_synthetic_run(tmp_path / "m", np.random.default_rng(0), n_particles=2, n_frames=3)
    rec = json.loads((run.run_dir / "run.json").read_text())
    for change, what in [
        ({"charge_start_step": None}, "charge_start_step"),
        ({"timestep": -1.0}, "timestep"),
        ({"particle_types": {"1": {"area": 1e-7}}}, "mass"),
    ]:
        bad = {**rec, **change}
        if change.get("charge_start_step", 0) is None:
            del bad["charge_start_step"]
        (run.run_dir / "run.json").write_text(json.dumps(bad))
        with pytest.raises(CaseError, match=what):
            load_manifest(run.run_dir)
    (run.run_dir / "run.json").write_text("{")
    with pytest.raises(CaseError, match="not valid JSON"):
        load_manifest(run.run_dir)


def test_run_without_log_warns_and_leaves_wall_charge_nan(tmp_path):
    from tribodem.analysis import DumpWarning, analyse_run

    run = write_synthetic_run(
        tmp_path / "nolog", np.random.default_rng(2), n_particles=5, n_frames=8
    )
    (run.run_dir / "log.liggghts").unlink()
    with pytest.warns(DumpWarning, match="no LIGGGHTS log"):
        summary = analyse_run(run.run_dir, figures=False)
    ts = pd.read_csv(run.run_dir / "analysis/timeseries.csv")
    assert ts["wall_charge"].isna().all()
    np.testing.assert_allclose(ts["sigma_mean"], run.sigma, rtol=1e-7, atol=1e-18)
    assert "charge_conservation_error" not in summary.record
