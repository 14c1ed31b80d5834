"""benchmarks/study_convergence.py on synthetic sweep folders (no LIGGGHTS).

Each synthetic run charges exactly as eq. 9 with σ_0 = 0, σ_p(t) = σ_∞ (1 − e^(−k t)), so
the common-span refit must return the run's k and every mean, scatter and ratio is known
by hand.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
SIGMA_INF = 6.13e-6  # C/m², the analytic σ_∞ of the quick scene
KC_TOL = 0.05  # tribodem.advise.KC_TOLERANCE


@pytest.fixture(scope="module")
def study():
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(BENCH))
    for name in ("study_convergence", "study_summary", "study_common"):
        sys.modules.pop(name, None)
    import study_convergence

    yield study_convergence
    mp.undo()


def _run(path: Path, k: float, seed: int, scale: float, n: int, duration: float, law="fresh_area"):
    """One analysed run directory charging at k [1/s] (dumps every duration / 20 s)."""
    (path / "analysis").mkdir(parents=True)
    t = np.linspace(0.0, duration, 21)
    sigma = SIGMA_INF * (1.0 - np.exp(-k * t))
    lines = ["time,particle_charge,wall_charge,sigma_mean"]
    lines += [f"{a:.12g},0,0,{b:.12g}" for a, b in zip(t, sigma, strict=True)]
    (path / "analysis" / "timeseries.csv").write_text("\n".join(lines) + "\n")
    fixed = {"k_c": k * 1.01, "k_c_stderr": 0.01, "ok": True, "t_span": duration}
    fixed["sigma_inf_analytic"] = SIGMA_INF
    fit = {"k_c": None, "k_c_stderr": None, "t_span": duration, "fixed_sigma_inf": fixed}
    (path / "analysis" / "fit.json").write_text(json.dumps(fit))
    (path / "run.json").write_text(
        json.dumps(
            {
                "case_name": "quick",
                "status": "complete",
                "stiffness_scale": scale,
                "duration": duration,
                "wall_time": 100.0 * duration / math.sqrt(scale),
                "overrides": [f"case.seed={seed}"],
                "particle_types": {"1": {"shape": "pei2015-dmax-III", "nspheres": n}},
                "charge": {"law": law, "stiffness_correction": "impact", "rolling_renewal": 0},
            }
        )
    )
    (path / "case.toml").write_text(f'[case]\nseed = {seed}\n[drum]\nmotion = "rotate"\n')


def _sweep(root: Path, name: str, runs: list[tuple]) -> Path:
    """A sweep folder of (k, seed, scale, n, duration) runs; a 'rendered' point without
    results at the end."""
    sweep = root / name
    points = []
    for i, (k, seed, scale, n, duration) in enumerate(runs):
        d = f"p{i:03d}"
        _run(sweep / d, k, seed, scale, n, duration)
        points.append({"index": i, "dir": d, "bed": seed - 1, "seed": seed})
    pending = sweep / f"p{len(runs):03d}"
    pending.mkdir()
    (pending / "run.json").write_text(json.dumps({"status": "rendered"}))
    points.append({"index": len(runs), "dir": pending.name, "bed": 0, "seed": 1})
    (sweep / "sweep.json").write_text(json.dumps({"points": points, "vary": {}}))
    return sweep


# stiffness: 1e-4 and 1e-3 over 1 s (3 beds), 1e-2 and 1e-1 over 0.2 s (2 and 1 beds)
SOFT = [(1.00, 1, 1e-4, 8, 1.0), (1.02, 2, 1e-4, 8, 1.0), (0.98, 3, 1e-4, 8, 1.0)]
SOFT += [(1.01, 1, 1e-3, 8, 1.0), (1.03, 2, 1e-3, 8, 1.0), (0.99, 3, 1e-3, 8, 1.0)]
STIFF = [(1.10, 1, 1e-2, 8, 0.2), (1.122, 2, 1e-2, 8, 0.2), (1.10, 1, 1e-1, 8, 0.2)]
# N: 4 (seeds 1-3), 8 from SOFT, 32 on other seeds (no pair: ratio of the means)
NS = [(0.90, 1, 1e-4, 4, 1.0), (0.92, 2, 1e-4, 4, 1.0), (0.88, 3, 1e-4, 4, 1.0)]
NS += [(0.99, 7, 1e-4, 32, 1.0), (1.01, 8, 1e-4, 32, 1.0)]


@pytest.fixture(scope="module")
def charts(study, tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("convergence")
    root = tmp_path / "runs"
    _sweep(root, "fa-soft", SOFT)
    _sweep(root, "fa-stiff", STIFF)
    _sweep(root, "fa-N", NS)
    (root / "pool.log").write_text("not a sweep\n")
    out = tmp_path / "out"
    assert study.main([str(root), "--out", str(out)]) == 0
    return out, {c: json.loads((out / f"convergence_{c}.json").read_text()) for c in study.CHARTS}


def test_stiffness_chart_means_ratios_and_judgement(charts):
    out, docs = charts
    doc = docs["stiffness"]
    assert doc["command"].startswith("python benchmarks/study_convergence.py ")
    (series,) = doc["series"]  # N = 4 and 32 have one scale each: no stiffness series
    assert series["scene"] == "quick" and series["law"] == "fresh_area"
    assert series["held"] == {"nspheres": 8} and series["span"] == pytest.approx(0.2, rel=1e-12)
    pts = {p["stiffness_scale"]: p for p in series["points"]}
    assert [pts[s]["beds"] for s in (1e-4, 1e-3, 1e-2, 1e-1)] == [3, 3, 2, 1]
    # the common-span refit of noiseless eq. 9 returns each run's k
    ref = [1.00, 1.02, 0.98]
    assert pts[1e-4]["k_c_common"] == pytest.approx(1.0, rel=1e-6, abs=0)
    assert pts[1e-4]["k_c_common_sd"] == pytest.approx(statistics.stdev(ref), rel=1e-5, abs=0)
    assert series["bed_scatter"] == pytest.approx(0.02, rel=1e-5, abs=0)
    # the scatter of the tolerance: the largest relative sem of the paired ratios
    sems = [pts[s]["ratio_common_sem"] / pts[s]["ratio_common"] for s in (1e-3, 1e-2)]
    assert series["scatter"] == pytest.approx(max(sems), rel=1e-9, abs=0)
    # the full fits are fit.json's (1.01 k), over 1 s
    assert pts[1e-3]["k_c_full"] == pytest.approx(1.01 * 1.01, rel=1e-12, abs=0)
    q = [1.01 / 1.00, 1.03 / 1.02, 0.99 / 0.98]
    assert pts[1e-3]["ratio_common"] == pytest.approx(statistics.fmean(q), rel=1e-6, abs=0)
    assert pts[1e-3]["ratio_common_sem"] == pytest.approx(
        statistics.stdev(q) / math.sqrt(3), rel=1e-4, abs=0
    )
    assert pts[1e-3]["pairs_common"] == 3 and pts[1e-1]["pairs_common"] == 1
    assert pts[1e-2]["ratio_common"] == pytest.approx(1.1, rel=1e-6, abs=0)
    # 0.2-s points have no 1-s ratio
    assert pts[1e-2]["ratio_full"] is None and pts[1e-3]["ratio_full"] is not None
    # tolerance max(5 %, 2 × 2 %) = 5 %; the reference is E × 1e-1 (ratio 1.1): 1e-2 is
    # within it, 1e-3 (1.01 / 1.1 − 1 = −8 %) and 1e-4 are not
    v = series["verdict"]
    assert v["tolerance"] == pytest.approx(0.05, rel=1e-12, abs=0)
    assert (v["pick"], v["reference"]) == (1e-2, 1e-1)
    assert v["off"] == [1e-4, 1e-3] and v["converged"] is False
    assert pts[1e-3]["judgement_common"] == "off" and pts[1e-2]["judgement_common"] == "ok"
    assert pts[1e-3]["deviation_common"] == pytest.approx(
        statistics.fmean(q) / 1.1 - 1, rel=1e-5, abs=0
    )
    # over 1 s only 1e-4 and 1e-3 count, and they agree within 5 %
    assert series["verdict_full"]["converged"] is True
    assert series["verdict_full"]["pick"] == 1e-4
    assert "rendered" in " ".join(doc["runs_not_analysed"])
    for ext in ("csv", "png"):
        assert (out / f"convergence_stiffness.{ext}").stat().st_size > 0


def test_spheres_chart_merges_sweeps_and_falls_back_to_unpaired_ratio(charts):
    _out, docs = charts
    (series,) = docs["spheres"]["series"]
    assert series["held"] == {"stiffness_scale": 1e-4}
    pts = {p["nspheres"]: p for p in series["points"]}
    assert sorted(pts) == [4, 8, 32]  # N = 8 comes from the stiffness sweep
    assert series["span"] == pytest.approx(1.0, rel=1e-12)  # every N run lasted 1 s
    q8 = [1.00 / 0.90, 1.02 / 0.92, 0.98 / 0.88]
    assert pts[8]["ratio_common"] == pytest.approx(statistics.fmean(q8), rel=1e-6, abs=0)
    # N = 32 shares no seed with N = 4: ratio of the means, sem from the sems
    assert pts[32]["pairs_common"] == 0
    m32, m4 = 1.0, 0.9
    sem = (m32 / m4) * math.hypot(
        statistics.stdev([0.99, 1.01]) / (m32 * math.sqrt(2)),
        statistics.stdev([0.90, 0.92, 0.88]) / (m4 * math.sqrt(3)),
    )
    assert pts[32]["ratio_common"] == pytest.approx(m32 / m4, rel=1e-6, abs=0)
    assert pts[32]["ratio_common_sem"] == pytest.approx(sem, rel=1e-4, abs=0)
    # reference N = 32 (ratio 1.111); N = 8 (1.1117) is within 5 %, N = 4 (1.0) is not
    v = series["verdict"]
    assert (v["pick"], v["reference"], v["off"]) == (8, 32, [4])


def test_summary_puts_the_charts_into_the_advise_table(charts, study):
    out, _docs = charts
    import study_summary

    from tribodem.advise import CaseSettings, advise

    table = study_summary.build(out)
    fa = table["convergence"]["fresh_area"]
    (st,) = fa["stiffness"]
    assert [p["scale"] for p in st["points"]] == [1e-4, 1e-3, 1e-2, 1e-1]
    assert st["points"][2]["ratio"] == pytest.approx(1.1, rel=1e-6, abs=0)
    assert st["command"].startswith("python benchmarks/study_convergence.py")
    case = CaseSettings("c", 4, 1e-4, "impact", 0.15, 0.1, law="fresh_area")
    adv = advise(case, table)
    assert (adv.nspheres, adv.stiffness_scale) == (8, 1e-2)
    assert any("particles.spheres = 4" in w for w in adv.warnings)
    assert any("run.stiffness_scale = 0.0001" in w for w in adv.warnings)


def _rec(scale, seed, k):
    return {
        "scene": "quick",
        "law": "collision",
        "stiffness_scale": scale,
        "nspheres": 8,
        "seed": seed,
        "duration": 1.0,
        "common_span": 1.0,
        "k_c_common": k,
        "k_c_fixed": k,
        "wall_time": 100.0,
    }


def test_paired_scatter_resolves_a_shift_the_bed_scatter_hides(study):
    # beds scatter by ~14 % but each bed moves by +27-29 % from 1e-4 to 1e-3: paired, the
    # shift is resolved (sem 0.6 %) and fails 5 %; against 2 × the bed sd (28 %) it would pass
    soft = {1: 0.37, 2: 0.42, 3: 0.32}
    move = {1: 1.27, 2: 1.28, 3: 1.29}
    runs = [_rec(1e-4, s, k) for s, k in soft.items()]
    runs += [_rec(1e-3, s, k * move[s]) for s, k in soft.items()]
    paired = study.summarise("stiffness", "x", runs)
    q = statistics.fmean(move.values())
    sem = statistics.stdev(move.values()) / math.sqrt(3)
    assert paired["scatter"] == pytest.approx(sem / q, rel=1e-9, abs=0)
    assert paired["verdict"]["tolerance"] == KC_TOL
    assert paired["verdict"]["off"] == [1e-4] and paired["verdict"]["pick"] == 1e-3
    beds = study.summarise("stiffness", "x", runs, scatter="beds")
    rel_sd = statistics.stdev(soft.values()) / statistics.fmean(soft.values())
    assert beds["verdict"]["tolerance"] == pytest.approx(2 * rel_sd, rel=1e-9, abs=0)
    assert beds["verdict"]["converged"] is True


def test_a_fit_that_is_not_ok_enters_no_chart(study, tmp_path):
    _run(tmp_path / "p000", 1.0, 1, 1e-4, 8, 1.0)
    fit_path = tmp_path / "p000" / "analysis" / "fit.json"
    fit = json.loads(fit_path.read_text())
    fit["fixed_sigma_inf"].update(ok=False, message="k_c = 1 ± 2 1/s: not determined")
    fit_path.write_text(json.dumps(fit))
    (tmp_path / "p000" / "done.txt").write_text("")
    rec = study.run_record(tmp_path, {"dir": "p000", "bed": 0})
    assert rec["status"] == "analysed" and rec["seed"] == 1 and rec["motion"] == "rotate"
    assert rec["k_c_fixed"] is None and rec["k_c_fixed_raw"] == pytest.approx(1.01, rel=1e-12)
    assert "not determined" in rec["fit_message"]
