"""The study drivers of benchmarks/ judge by the rule of tribodem advise (issue 17 item 6).

Synthetic study records, no LIGGGHTS: each judge must give the answer of the advise
function it calls, on numbers where the old judges differed from advise.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from tribodem.advise import KC_TOLERANCE, cheapest_spheres, largest_timestep, softest_stiffness

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(BENCH))
    import study_common
    import study_spheres
    import study_stiffness
    import study_timestep

    yield {
        "common": study_common,
        "spheres": study_spheres,
        "stiffness": study_stiffness,
        "timestep": study_timestep,
    }
    mp.undo()


# N = 2 happens to agree with N = 32, N = 4 does not: advise says 8 (the old study judge
# accepted any N within 5 %, so 2)
KC_N = {1: 0.30, 2: 0.40, 4: 0.50, 8: 0.41, 16: 0.40, 32: 0.40}


def test_spheres_judge_is_advise_rule(bench):
    recs = [{"nspheres": n, "k_c_fixed": k, "status": "ok"} for n, k in KC_N.items()]
    v = bench["spheres"].judge(recs, KC_TOLERANCE)
    pick, ref, failing = cheapest_spheres([{"n": n, "k_c": k} for n, k in KC_N.items()], 0.05)
    assert (v["pick"], v["reference"], v["failing"]) == (pick, ref, failing) == (8, 32, [1, 4])
    assert v["reference_n"] == 32 and v["k_c_reference"] == 0.40
    judged = {r["nspheres"]: r.get("judgement") for r in recs}
    assert judged[4] == "k_c +25%" and judged[2] is None


def test_stiffness_judge_is_advise_rule_per_correction(bench):
    kc = {1e-4: 0.40, 1e-3: 0.50, 1e-2: 0.41, 1e-1: 0.40}
    recs = [
        {"stiffness_scale": s, "correction": "impact", "k_c_common": k, "status": "ok"}
        for s, k in kc.items()
    ]
    recs.append({"stiffness_scale": 1e-4, "correction": "none", "k_c_common": 4.0, "status": "ok"})
    v = bench["stiffness"].judge(recs, KC_TOLERANCE)
    s, ref, failing = softest_stiffness([{"scale": a, "k_c": b} for a, b in kc.items()], 0.05)
    assert (v["impact"]["pick"], v["impact"]["reference"]) == (s, ref) == (1e-2, 1e-1)
    assert v["impact"]["off"] == failing == [1e-3]
    assert v["none"]["pick"] == v["none"]["reference"] == 1e-4


def test_timestep_judge_is_advise_rule(bench):
    recs = [
        {"scene": "drum", "fraction": f, "k_c_fixed": k, "status": "ok"}
        for f, k in ((0.05, 0.40), (0.1, 0.41), (0.2, 0.43))
    ]
    recs += [
        {"scene": "energy", "fraction": f, "energy_drift_per_s": d, "status": "ok"}
        for f, d in ((0.05, 0.01), (0.1, 0.02), (0.2, 0.02))
    ]
    recs.append({"scene": "energy", "fraction": 0.4, "status": "failed", "failure": "lost atoms"})
    v = bench["timestep"].judge(recs, KC_TOLERANCE)
    drum = [{"fraction": r["fraction"], "k_c": r["k_c_fixed"]} for r in recs if "k_c_fixed" in r]
    energy = [
        {"fraction": r["fraction"], "drift_per_s": r["energy_drift_per_s"]}
        for r in recs
        if "energy_drift_per_s" in r
    ]
    best, first, _why = largest_timestep(drum, energy, 0.05, bench["timestep"].DRIFT_LIMIT)
    # 0.2 t_R: k_c +7.5 % off the 0.05 t_R value
    assert (v["largest_sound_fraction"], v["first_failure"]) == (best, first) == (0.1, 0.2)
    assert v["drum_first_failure"] == 0.2 and v["energy_first_failure"] == 0.4


def test_tolerance_follows_the_measured_scatter(bench, tmp_path):
    common = bench["common"]
    assert common.kc_tolerance(tmp_path) == KC_TOLERANCE  # no noise.json
    (tmp_path / "noise.json").write_text(json.dumps({"relative_std": 0.047}))
    assert common.kc_tolerance(tmp_path) == pytest.approx(0.094, rel=1e-12, abs=0)


def test_spheres_plot_only_writes_the_shared_outputs(bench, tmp_path):
    runs, out = tmp_path / "runs", tmp_path / "out"
    for n, k in KC_N.items():
        d = runs / "spheres" / f"n{n}"
        d.mkdir(parents=True)
        rec = {"point": f"n{n}", "nspheres": n, "k_c_fixed": k, "k_c_fixed_err": 0.01}
        rec.update(status="ok", duration=1.0, wall_per_sim_s=10.0 * n, volume_error=0.1 / n)
        rec.update(iou=1 - 0.2 / n, max_in_rel=0.1 / n, max_out_rel=0.1 / n)
        (d / "study.json").write_text(json.dumps(rec))
    argv = ["--runs", str(runs), "--out", str(out), "--plot-only"]
    assert bench["spheres"].main(argv) == 0
    doc = json.loads((out / "spheres.json").read_text())
    assert doc["pick"] == 8 and doc["tolerance"] == KC_TOLERANCE and "machine" in doc
    assert (out / "spheres.png").stat().st_size > 0
    rows = (out / "spheres.csv").read_text().splitlines()
    assert len(rows) == 1 + len(KC_N) and rows[0].startswith("point,status,failure,nspheres")
    assert "study_common" in sys.modules


def test_study_figures_are_headless_and_leave_the_backend_alone(bench, tmp_path):
    """study_common.figure: a Figure with its own Agg canvas (no matplotlib.use, no pyplot),
    written by save_figure; the process's backend is what it was."""
    import subprocess

    code = (
        "import sys, matplotlib; import study_common as c; "
        "before = matplotlib.get_backend(); fig, axs = c.figure(3, (6, 4), nrows=2); "
        "axs[1][2].plot([1, 2], [3, 4]); c.save_figure(fig, __import__('pathlib').Path("
        "sys.argv[1]), 'title', 'foot'); print(before == matplotlib.get_backend(), axs.shape, "
        "'matplotlib.pyplot' in sys.modules)"
    )
    out = tmp_path / "f.png"
    env = {"MPLBACKEND": "svg", "PATH": "/usr/bin:/bin", "PYTHONPATH": str(BENCH)}
    res = subprocess.run(
        [sys.executable, "-c", code, str(out)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    )
    assert res.stdout.split() == ["True", "(2,", "3)", "False"]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_log_summary_reads_a_views_columns_through_run_json(bench, tmp_path):
    """study_common.log_summary takes the thermo names from run.json: a two-laws view's
    second fix (f_tribo_b[k], printed `tribo_b[` by LIGGGHTS) reports its own counters."""
    from tribodem.run_layout import save_run_json
    from tribodem.tribo_columns import thermo_column_map

    log = (
        "thermo_style custom step time atoms ke c_vmax f_tribo[2] f_tribo[5] f_tribo[6] "
        "f_tribo_b[2] f_tribo_b[5] f_tribo_b[6]\n"
        "Step Time Atoms KinEng vmax tribo[2] tribo[5] tribo[6] tribo_b[ tribo_b[ tribo_b[\n"
        "100 0.1 40 1e-9 0.20 1e-12 0.1 0 2e-12 0.3 4\n"
        "200 0.2 40 1e-9 0.25 2e-12 0.2 0 4e-12 1.5 9\n"
        "Loop time of 2.5 on 1 procs for 100 steps with 40 atoms\n"
    )
    first = {k: v for k, v in thermo_column_map(renewal=False).items()}
    second = {k: v.replace("f_tribo[", "f_tribo_b[") for k, v in first.items()}
    for name, cols, gain, over in (("run", first, 0.2, 0), ("view", second, 1.5, 9)):
        run = tmp_path / name
        run.mkdir()
        (run / "log.liggghts").write_text(log)
        save_run_json(run, {"thermo_columns": cols})
        s = bench["common"].log_summary(run)
        assert (s["max_gain"], s["overshoots"]) == (gain, over)
        assert (s["rotation_rows"], s["vmax_max"], s["atoms_final"]) == (2, 0.25, 40)
