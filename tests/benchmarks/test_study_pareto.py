"""benchmarks/study_pareto.py and study_costs.py on hand-made records (no LIGGGHTS, no case).

Every expected number is computed here by hand from the synthetic records: the Pareto
front of a point set, the error and cost columns of one-bed and convergence charts, the
judgements of advise's rule, and the cost table with its cluster projection (E(2) of the
2,400-sphere paper case is the measured 0.67 the cost model is fitted to).
"""

from __future__ import annotations

import csv
import json
import math
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
F_ROT = 1.6  # tribodem.deck.cost.ROTATING_MESH_FACTOR (checked below)
REL = 1e-12


@pytest.fixture(scope="module")
def mods():
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(BENCH))
    for name in ("study_pareto", "study_costs", "study_common"):
        sys.modules.pop(name, None)
    import study_costs
    import study_pareto

    yield study_pareto, study_costs
    mp.undo()


def test_rotating_mesh_factor_is_the_one_assumed():
    from tribodem.deck.cost import ROTATING_MESH_FACTOR

    assert ROTATING_MESH_FACTOR == F_ROT


# --- the Pareto front --------------------------------------------------------------------


def test_pareto_front_hand_computed(mods):
    sp, _ = mods
    pts = [
        (10.0, 0.5),  # 0: on (cheapest at 0.5)
        (5.0, 0.8),  # 1: on (the cheapest)
        (20.0, 0.1),  # 2: on
        (15.0, 0.6),  # 3: off (0 is cheaper and better)
        (5.0, 0.9),  # 4: off (1 costs the same, is better)
        (30.0, 0.1),  # 5: off (2 is cheaper, as good)
        (25.0, 0.05),  # 6: on
        (40.0, math.nan),  # 7: no error: left out
        (1.0, math.inf),  # 8: left out
    ]
    assert sp.pareto_front(pts) == [1, 0, 2, 6]


def test_pareto_front_ties_and_empty(mods):
    sp, _ = mods
    assert sp.pareto_front([(1.0, 1.0), (1.0, 1.0)]) == [0]
    assert sp.pareto_front([]) == []
    # one point dominating all: alone on the front
    assert sp.pareto_front([(3.0, 0.3), (1.0, 0.1), (2.0, 0.2)]) == [1]


# --- costs of one run --------------------------------------------------------------------


def _man(wall, start=1000, end=5000, nprocs=1, duration=1.0, **extra):
    return {
        "case_name": "quick",
        "status": "complete",
        "stiffness_scale": 1e-3,
        "duration": duration,
        "natoms": 320,
        "nprocs": nprocs,
        "charge_start_step": start,
        "end_step": end,
        "wall_time": wall,
        "particle_types": {"1": {"nspheres": 8}, "2": {"nspheres": 4}},
        "charge": {"law": "fresh_area", "rolling_renewal": 0.0},
        **extra,
    }


def test_rotation_cost_static_and_turning(mods):
    sp, _ = mods
    # static mesh: the rotation share is the step share, 4000 / 5000
    c = sp.rotation_cost(_man(100.0, nprocs=2, duration=0.5), "surface")
    assert c["cost_total"] == pytest.approx(100.0 * 2 / 0.5, rel=REL, abs=0)
    assert c["cost"] == pytest.approx(400.0 * 0.8, rel=REL, abs=0)
    assert c["settle_share"] == pytest.approx(0.2, rel=REL, abs=0)
    assert c["nprocs"] == 2
    # turning mesh: a rotation step costs 1.6 settling steps, 6400 / (1000 + 6400)
    c = sp.rotation_cost(_man(100.0), "rotate")
    assert c["cost"] == pytest.approx(100.0 * 6400.0 / 7400.0, rel=REL, abs=0)
    assert c["settle_share"] == pytest.approx(1000.0 / 7400.0, rel=REL, abs=0)
    # no step counts: only the total is known
    c = sp.rotation_cost({"wall_time": 50.0, "duration": 0.2}, "rotate")
    assert c["cost"] is None
    assert c["cost_total"] == pytest.approx(250.0, rel=REL, abs=0)


def test_error_bar_and_relative_error(mods):
    sp, _ = mods
    assert sp.relative_error(0.9, 1.2) == pytest.approx(0.25, rel=REL, abs=0)
    assert sp.error_bar(0.9, 1.2, 0.03, 0.04) == pytest.approx(0.75 * 0.05, rel=REL, abs=0)
    assert sp.error_bar(1.0, 1.0, None, 0.1) == pytest.approx(0.1, rel=REL, abs=0)
    assert sp.error_bar(1.0, 1.0, None, None) is None


# --- the one-bed charts of sessions 1-2 ----------------------------------------------------


def _csv(path: Path, rows: list[dict]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


@pytest.fixture
def results(tmp_path):
    """A results folder: noise 4 % (tolerance 8 %), a stiffness and a timestep chart,
    a convergence chart with two run records."""
    (tmp_path / "noise.json").write_text(json.dumps({"relative_std": 0.04}))
    st = [
        (1e-4, 0.5, 10.0),
        (1e-3, 0.95, 40.0),
        (1e-2, 1.0, 160.0),
    ]
    _csv(
        tmp_path / "stiffness.csv",
        [
            {
                "point": f"s{s:g}",
                "status": "ok",
                "failure": "",
                "stiffness_scale": s,
                "correction": "impact",
                "k_c_common": k,
                "wall_per_sim_s": w,
            }
            for s, k, w in st
        ],
    )
    ts = [
        ("drum", 0.1, "ok", "", 1.0, 50.0, ""),
        ("drum", 0.5, "ok", "", 1.02, 10.0, ""),
        ("drum", 1.0, "ok", "", 0.97, 5.0, ""),
        ("drum", 2.0, "failed", "lost atoms", "", "", ""),
        ("energy", 0.1, "ok", "", "", "", 0.01),
        ("energy", 0.5, "ok", "", "", "", 0.02),
        ("energy", 1.0, "ok", "", "", "", 0.5),  # over the 0.25/s limit: 1 t_R fails
    ]
    _csv(
        tmp_path / "timestep.csv",
        [
            {
                "point": f"{sc}_{f:g}",
                "status": st_,
                "failure": why,
                "scene": sc,
                "fraction": f,
                "k_c_fixed": k,
                "wall_per_sim_s": w,
                "energy_drift_per_s": d,
            }
            for sc, f, st_, why, k, w, d in ts
        ],
    )
    (tmp_path / "timestep.json").write_text(json.dumps({"drift_limit_per_s": 0.25}))

    def pt(scale, k, rel, q, sem, beds, runs):
        return {
            "stiffness_scale": scale,
            "nspheres": 8,
            "beds": beds,
            "k_c_common": k,
            "k_c_common_rel_sd": rel,
            "ratio_common": q,
            "ratio_common_sem": sem,
            "runs": runs,
        }

    series = {
        "name": "quick fresh_area nspheres=8",
        "scene": "quick",
        "law": "fresh_area",
        "motion": "rotate",
        "correction": "impact",
        "rolling_renewal": 0.0,
        "span": 0.2,
        "scatter": 0.03,  # tolerance max(5 %, 6 %) = 6 %
        "bed_scatter": 0.1,
        "points": [
            pt(1e-4, 1.0, 0.1, 1.0, 0.0, 3, [{"point": "a", "wall_time": 100.0, "duration": 1.0}]),
            pt(
                1e-3,
                1.2,
                0.2,
                1.1,
                0.022,
                3,
                [
                    {"point": "b", "wall_time": 300.0, "duration": 1.0},
                    {"point": "c", "wall_time": 500.0, "duration": 1.0},
                ],
            ),
            pt(1e-2, 1.3, 0.05, 1.2, 0.024, 3, []),
        ],
    }
    (tmp_path / "convergence_stiffness.json").write_text(
        json.dumps({"chart": "stiffness", "series": [series]})
    )
    for name, wall in (("b", 300.0), ("c", 500.0)):
        run = tmp_path / "convergence" / "runs" / "sw" / name
        run.mkdir(parents=True)
        (run / "run.json").write_text(json.dumps(_man(wall)))
        (run / "case.toml").write_text('[drum]\nmotion = "rotate"\n')
    return tmp_path


def _by(settings, source, value):
    hit = [s for s in settings if s.source == source and math.isclose(s.value, value)]
    assert len(hit) == 1, (source, value, hit)
    return hit[0]


def test_one_bed_charts(mods, results):
    sp, _ = mods
    tol = 0.08  # 2 × 4 %
    settings = sp.study_settings(results, tol, 0.04)
    # stiffness: reference the stiffest (1e-2); 1e-3 within 8 %, 1e-4 off
    ref = _by(settings, "stiffness.csv", 1e-2)
    assert (ref.judgement, ref.error, ref.error_err) == ("reference", 0.0, None)
    s3 = _by(settings, "stiffness.csv", 1e-3)
    assert s3.judgement == "ok"
    assert s3.error == pytest.approx(0.05, rel=1e-9, abs=0)
    assert s3.error_err == pytest.approx(0.95 * 0.04 * math.sqrt(2.0), rel=1e-9, abs=0)
    assert s3.cost == pytest.approx(40.0, rel=REL, abs=0)
    s4 = _by(settings, "stiffness.csv", 1e-4)
    assert s4.judgement == "off"
    assert s4.error == pytest.approx(0.5, rel=1e-9, abs=0)
    # timestep: reference the smallest fraction; 1 t_R fails in the energy scene, 2 lost atoms
    f01 = _by(settings, "timestep.csv", 0.1)
    assert f01.judgement == "reference"
    f05 = _by(settings, "timestep.csv", 0.5)
    assert (f05.judgement, f05.cost) == ("ok", 10.0)
    assert f05.error == pytest.approx(0.02, rel=1e-9, abs=0)
    f1 = _by(settings, "timestep.csv", 1.0)
    assert f1.judgement == "failed"
    assert "energy drift" in f1.reason
    assert f1.error == pytest.approx(0.03, rel=1e-9, abs=0)
    f2 = _by(settings, "timestep.csv", 2.0)
    assert (f2.judgement, f2.reason, f2.error) == ("failed", "lost atoms", None)


def test_convergence_chart(mods, results):
    sp, _ = mods
    index = sp.run_index(results / "convergence" / "runs")
    assert sorted(index) == [("b", 300.0), ("c", 500.0)]
    settings = sp.convergence_settings(results / "convergence_stiffness.json", index)
    assert [s.tolerance for s in settings] == [pytest.approx(0.06, rel=1e-12, abs=0)] * 3
    ref = _by(settings, "convergence_stiffness.json", 1e-2)
    assert (ref.judgement, ref.error) == ("reference", 0.0)
    # 1e-3: |1.1 / 1.2 − 1| = 1/12, outside 6 %
    s3 = _by(settings, "convergence_stiffness.json", 1e-3)
    assert s3.judgement == "off"
    assert s3.error == pytest.approx(1.0 / 12.0, rel=1e-12, abs=0)
    assert s3.error_err == pytest.approx(11.0 / 12.0 * math.hypot(0.2, 0.05), rel=1e-12, abs=0)
    assert s3.error_err_paired == pytest.approx(
        11.0 / 12.0 * math.hypot(0.02, 0.02), rel=1e-12, abs=0
    )
    # cost: the mean of the two runs' rotation shares (turning mesh)
    assert s3.cost == pytest.approx(400.0 * 6400.0 / 7400.0, rel=1e-12, abs=0)
    assert s3.cost_total == pytest.approx(400.0, rel=REL, abs=0)
    assert s3.settle_share == pytest.approx(1000.0 / 7400.0, rel=1e-12, abs=0)
    # 1e-4: no run record found: only the whole run's cost, no rotation share
    s4 = _by(settings, "convergence_stiffness.json", 1e-4)
    assert s4.judgement == "off"
    assert s4.error == pytest.approx(1.0 / 6.0, rel=1e-12, abs=0)
    assert (s4.cost, s4.cost_total) == (None, 100.0)
    assert s3.law == "fresh_area" and s3.motion == "rotate"


def test_picks_land_on_their_chart(mods, results):
    sp, _ = mods
    settings = sp.study_settings(results, 0.08, 0.04)
    settings += sp.convergence_settings(
        results / "convergence_stiffness.json", sp.run_index(results / "convergence" / "runs")
    )
    picks = [
        {
            "case": "pei2015-dmax-I",
            "law": "collision",
            "sphere_shape": False,
            "correction": "impact",
            "rolling_renewal": 0.0,
            "nspheres": 32,  # no spheres chart here: on no point
            "stiffness_scale": 1e-3,
            "dt_fraction": 0.5,
            "nspheres_chart": None,
            "stiffness_chart": "stiffness",
        },
        {
            "case": "pei2015-dmax-I",
            "law": "fresh_area",
            "sphere_shape": False,
            "correction": "impact",
            "rolling_renewal": 0.0,
            "nspheres": None,
            "stiffness_scale": 1e-2,
            "dt_fraction": 0.5,
            "nspheres_chart": None,
            "stiffness_chart": "convergence.fresh_area.stiffness (quick)",
        },
    ]
    missed = sp.mark_picks(settings, picks)
    assert missed == ["pei2015-dmax-I:collision spheres=32"]
    assert _by(settings, "stiffness.csv", 1e-3).advise == ["pei2015-dmax-I:collision"]
    assert _by(settings, "convergence_stiffness.json", 1e-2).advise == ["pei2015-dmax-I:fresh_area"]
    assert _by(settings, "timestep.csv", 0.5).advise == [
        "pei2015-dmax-I:collision",
        "pei2015-dmax-I:fresh_area",
    ]
    # the front of quick · collision: 1 t_R failed, so 0.5 t_R (cost 10, 2 %) and
    # 1e-4 (cost 10, 50 %) tie on cost: only the better one; then nothing cheaper is better
    front = sp.fronts(settings)
    got = [(s.source, s.value) for s in front[("quick", "collision")]]
    assert got == [("timestep.csv", 0.5)]
    assert [s.value for s in front[("quick", "fresh_area")]] == [1e-3]


def test_main_writes_the_three_files(mods, results, tmp_path):
    sp, _ = mods
    out = tmp_path / "out"
    assert sp.main(["--results", str(results), "--out", str(out), "--no-advise"]) == 0
    doc = json.loads((out / "pareto.json").read_text())
    assert doc["command"].endswith("--no-advise")
    assert doc["tolerance_one_bed"] == pytest.approx(0.08, rel=1e-12, abs=0)
    with open(out / "pareto.csv", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 + 4 + 3
    assert (out / "pareto.png").stat().st_size > 10_000


# --- the cost table ----------------------------------------------------------------------


def test_run_cost_columns(mods):
    _, sc = mods
    r = sc.run_cost(_man(720.0, nprocs=2), {"drum": {"motion": "rotate"}})
    assert (r["steps"], r["settle_steps"], r["rotate_steps"]) == (5000, 1000, 4000)
    assert r["core_hours"] == pytest.approx(720.0 * 2 / 3600.0, rel=REL, abs=0)
    assert (r["nspheres"], r["law"], r["ranks"], r["motion"]) == (4, "fresh_area", 2, "rotate")
    r = sc.run_cost({**_man(None), "charge": {"law": "collision", "rolling_renewal": 1.0}})
    assert (r["wall_s"], r["core_hours"], r["law"]) == (None, None, "collision + rolling renewal")


def test_cluster_cost_at_the_measured_efficiency(mods):
    _, sc = mods
    # 2,400 spheres on 2 ranks: E(2) = 0.67, the measured value the model is fitted to
    c = sc.cluster_cost(2400, 3600.0, 1, 2)
    assert c["cluster_efficiency"] == pytest.approx(0.67, rel=1e-9, abs=0)
    assert c["cluster_wall_s"] == pytest.approx(3600.0 / (2 * 0.67), rel=1e-9, abs=0)
    assert c["cluster_core_hours"] == pytest.approx(1.0 / 0.67, rel=1e-9, abs=0)
    # one rank to one rank: unchanged; a 2-rank run moved to 2 ranks: unchanged
    assert sc.cluster_cost(320, 100.0, 1, 1)["cluster_wall_s"] == pytest.approx(
        100.0, rel=REL, abs=0
    )
    assert sc.cluster_cost(2400, 100.0, 2, 2)["cluster_wall_s"] == pytest.approx(
        100.0, rel=1e-12, abs=0
    )


def test_cost_table_groups_and_writes(mods, tmp_path):
    _, sc = mods
    runs = tmp_path / "runs"
    for name, wall in (("r0", 360.0), ("r1", 720.0)):
        (runs / name).mkdir(parents=True)
        (runs / name / "run.json").write_text(json.dumps(_man(wall, natoms=2400)))
    (runs / "r2").mkdir()
    (runs / "r2" / "run.json").write_text(json.dumps({**_man(None), "status": "running"}))
    rows = sc.group(sc.collect([runs]), ranks=2)
    assert len(rows) == 1
    row = rows[0]
    assert (row["runs"], row["ranks"], row["steps"]) == (2, "1", 5000)
    assert row["wall_s"] == pytest.approx(540.0, rel=REL, abs=0)
    assert (row["wall_s_min"], row["wall_s_max"]) == (360.0, 720.0)
    assert row["core_hours"] == pytest.approx(0.15, rel=1e-12, abs=0)
    assert row["core_hours_total"] == pytest.approx(0.3, rel=1e-12, abs=0)
    assert row["cluster_core_hours"] == pytest.approx(0.15 / 0.67, rel=1e-9, abs=0)
    out = tmp_path / "out"
    assert sc.main([str(runs), "--out", str(out), "--cluster-ranks", "2"]) == 0
    md = (out / "costs.md").read_text()
    assert "| quick | fresh_area | 0.001 | 4 | 1 | 2 | 1 | 5,000 (1,000 + 4,000) |" in md
    assert "r2 (running)" in md
    with open(out / "costs.csv", encoding="utf-8") as fh:
        assert len(list(csv.DictReader(fh))) == 1
