"""benchmarks/study_reproduce.py on synthetic records (no LIGGGHTS run).

The findings of docs/results.md §4 are judged on hand-made per-case records whose verdicts
and numbers are computed here; the stiffness slope is recovered from k_c = A_case · E^b
with a known b (exactly, and with perturbations against the closed-form within-case
regression); the extrapolation's value and uncertainty are recomputed by hand; the
two-law hook adds the second fix to a rendered run and replaces a stale view.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from tribodem.cli import main as tribodem_main

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "benchmarks"
REL = 1e-12


@pytest.fixture(scope="module")
def sr():
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(BENCH))
    for name in ("study_reproduce", "study_common", "two_laws"):
        sys.modules.pop(name, None)
    import study_reproduce

    yield study_reproduce
    mp.undo()


def _rec(case: str, k: float, **kw) -> dict:
    return {"case": case, "status": "ok", "k_c_fixed": k, "k_c_fixed_err": 0.001, **kw}


DMAX = ["pei2015-dmax-I", "pei2015-dmax-II", "pei2015-dmax-III", "pei2015-dmax-IV"]
DV = ["pei2015-dv-I", "pei2015-dv-II", "pei2015-dv-III", "pei2015-dv-IV"]


def test_wall_finding(sr):
    recs = [_rec(DMAX[0], 0.1, wall_ratio=5.7), _rec("pei2015-sphere", 0.1, wall_ratio=3.2)]
    assert sr.finding_wall(recs) == (True, {"wall_ratio": {DMAX[0]: 5.7, "pei2015-sphere": 3.2}})
    recs.append(_rec(DMAX[1], 0.1, wall_ratio=0.9))
    assert sr.finding_wall(recs)[0] is False
    assert sr.finding_wall([_rec(DMAX[0], 0.1)]) == (None, {})


def test_d32_finding_orders_by_d32_and_allows_a_tie_within_tol(sr):
    d32 = [3.7e-4, 3.45e-4, 3.04e-4, 2.72e-4]
    kc = [0.093, 0.117, 0.146, 0.145]  # docs/results.md §4: III and IV tie (−0.7 %)
    recs = [_rec(c, k, d32=d) for c, k, d in zip(DMAX, kc, d32, strict=True)]
    holds, nums = sr.finding_d32(list(reversed(recs)))  # input order does not matter
    assert holds is False
    assert nums["order"] == DMAX
    assert nums["steps"][2] == pytest.approx(0.145 / 0.146 - 1, rel=REL, abs=0)
    assert nums["ratio_to_first"][DMAX[3]] == pytest.approx(0.145 / 0.093, rel=REL, abs=0)
    assert nums["paper_ratio_to_first"][DMAX[3]] == pytest.approx(0.54 / 0.29, rel=REL, abs=0)
    assert sr.finding_d32(recs, tol=0.01)[0] is True
    assert sr.finding_d32(recs[:1]) == (None, {})
    # missing D_32 falls back to the paper's
    _, nums = sr.finding_d32([_rec(DMAX[0], 0.1), _rec(DMAX[1], 0.2)])
    assert nums["d32"][DMAX[1]] == pytest.approx(3.45e-4, rel=1e-2, abs=0)


def test_dv_finding_spread(sr):
    kc = [0.152, 0.147, 0.146, 0.131]
    holds, nums = sr.finding_dv([_rec(c, k) for c, k in zip(DV, kc, strict=True)])
    spread = (0.152 - 0.131) / (sum(kc) / 4)
    assert nums["spread"] == pytest.approx(spread, rel=REL, abs=0)
    assert nums["paper_spread"] == pytest.approx(0.07 / 0.475, rel=REL, abs=0)
    assert holds is True
    assert sr.finding_dv([_rec(DV[0], 0.1), _rec(DV[1], 0.2)])[0] is False  # 66.7 %


def test_sigma_finding_weighted_mean_and_extrapolated_fits(sr):
    a = _rec(DMAX[0], 0.1, sigma_inf=6.0e-6, sigma_inf_err=0.1e-6, sigma_inf_analytic=6.13e-6)
    b = _rec(DMAX[1], 0.1, sigma_inf=6.3e-6, sigma_inf_err=0.2e-6)
    holds, nums = sr.finding_sigma([a, b])
    mean = (6.0 / 0.01 + 6.3 / 0.04) / (1 / 0.01 + 1 / 0.04) * 1e-6  # 6.06e-6
    assert nums["mean"] == pytest.approx(mean, rel=1e-12, abs=0)
    assert nums["deviation_se"][DMAX[1]] == pytest.approx((6.3e-6 - mean) / 0.2e-6, rel=1e-9)
    assert holds is True  # deviations −0.6 and +1.2 se
    c = _rec(DMAX[2], 0.1, sigma_inf=4.6e-6, sigma_inf_err=0.05e-6)
    assert sr.finding_sigma([a, b, c])[0] is False
    # extrapolated free fits are not judged
    holds, nums = sr.finding_sigma([{**a, "extrapolated": True}, {**b, "extrapolated": True}])
    assert holds is None and nums["sigma_inf_analytic"] == 6.13e-6


def test_tau_and_sphere_findings(sr):
    recs = [
        _rec(DMAX[1], 0.117, t_tau_below_5pct=0.8),
        _rec(DMAX[2], 0.146, t_tau_below_5pct=1.0),
        _rec("pei2015-sphere", 0.103, t_tau_below_5pct=None),  # the sphere is left out
        _rec(DMAX[0], 0.093),
    ]
    holds, nums = sr.finding_tau(recs[:3])
    assert holds is True and "pei2015-sphere" not in nums["t_tau_below_5pct"]
    holds, nums = sr.finding_tau(recs)
    assert holds is False and nums["t_tau_below_5pct"][DMAX[0]] is None  # not reached
    holds, nums = sr.finding_sphere(recs)
    assert holds is True
    assert nums["ratio"] == pytest.approx(0.103 / 0.093, rel=REL, abs=0)
    assert nums["paper_ratio"] == pytest.approx(1.28 / 0.29, rel=REL, abs=0)
    assert sr.finding_sphere(recs[:2]) == (None, {})
    # failed runs are not judged
    assert sr.finding_sphere([*recs[:3], {**recs[3], "status": "failed"}]) == (None, {})


def test_findings_lines_name_verdict_and_numbers(sr):
    recs = [_rec("pei2015-sphere", 0.103), _rec(DMAX[0], 0.093, wall_ratio=5.7)]
    lines = sr.findings(recs)
    assert len(lines) == len(sr.FINDINGS) == 6
    assert lines[0].startswith("charge starts at the wall: **holds**; ")
    assert "I 5.70" in lines[0]
    assert lines[2] == "equal D_v gives similar k_c: **not judged**; not measured"
    assert "ratio 1.11 (paper 4.41)" in lines[5]


def _slope_points(b: float, noise: dict | None = None) -> list[dict]:
    out = []
    for case, amp in (("pei2015-dmax-I", 0.5), ("pei2015-dmax-IV", 0.8)):
        for e in (1e-4, 1e-3, 1e-2):
            k = amp * e**b * (noise or {}).get((case, e), 1.0)
            out.append({"case": case, "stiffness_scale": e, "k_c_fixed": k})
    return out


def test_stiffness_slope_recovers_a_known_slope(sr):
    fit = sr.stiffness_slope(_slope_points(0.1))
    assert fit["slope"] == pytest.approx(0.1, rel=1e-12, abs=0)
    assert fit["slope_err"] == pytest.approx(0.0, abs=1e-12)
    assert fit["dof"] == 3 and fit["n_runs"] == 6
    assert fit["intercepts"]["pei2015-dmax-IV"] == pytest.approx(math.log10(0.8), rel=1e-12)


def test_stiffness_slope_error_against_the_within_case_regression(sr):
    noise = {("pei2015-dmax-I", 1e-3): 1.05, ("pei2015-dmax-IV", 1e-2): 0.97}
    pts = _slope_points(0.1, noise)
    fit = sr.stiffness_slope(pts)
    # closed form: b = Σ (x − x̄_c)(y − ȳ_c) / Σ (x − x̄_c)², se² = SSR/(n − 3) / Σ (x − x̄_c)²
    sxx = sxy = 0.0
    groups = {}
    for p in pts:
        groups.setdefault(p["case"], []).append(
            (math.log10(p["stiffness_scale"]), math.log10(p["k_c_fixed"]))
        )
    for g in groups.values():
        xm, ym = np.mean([x for x, _ in g]), np.mean([y for _, y in g])
        sxx += sum((x - xm) ** 2 for x, _ in g)
        sxy += sum((x - xm) * (y - ym) for x, y in g)
    b = sxy / sxx
    ssr = 0.0
    for g in groups.values():
        xm, ym = np.mean([x for x, _ in g]), np.mean([y for _, y in g])
        ssr += sum((y - ym - b * (x - xm)) ** 2 for x, y in g)
    assert fit["slope"] == pytest.approx(b, rel=1e-10, abs=0)
    assert fit["slope_err"] == pytest.approx(math.sqrt(ssr / 3 / sxx), rel=1e-9, abs=0)
    with pytest.raises(ValueError, match="need more than 2"):
        sr.stiffness_slope(pts[:2])
    with pytest.raises(ValueError, match="one stiffness scale"):
        sr.stiffness_slope([{**q, "stiffness_scale": 1e-4} for q in pts])


def test_window_term_and_extrapolation_by_hand(sr):
    rows = [
        {**_rec(DMAX[0], 0.093, stiffness_scale=1e-4), "paper_k_c": 0.29, "label": "I"},
        {**_rec(DMAX[3], 0.145, stiffness_scale=1e-4), "paper_k_c": 0.54, "label": "IV"},
        {**_rec("pei2015-sphere", 0.103, stiffness_scale=1e-4), "paper_k_c": 1.28},
        {"case": DV[0], "status": "not yet run", "paper_k_c": 0.50},
    ]
    slope_runs = [
        {"case": DMAX[0], "stiffness_scale": 1e-4, "k_c_fixed": 0.100},
        {"case": DMAX[0], "stiffness_scale": 1e-3, "k_c_fixed": 0.125},
        {"case": DMAX[3], "stiffness_scale": 1e-4, "k_c_fixed": 0.140},
    ]
    win = sr.window_term(slope_runs, rows)
    d1, d4 = math.log10(0.100 / 0.093), math.log10(0.140 / 0.145)
    assert win["log10_difference"] == pytest.approx({DMAX[0]: d1, DMAX[3]: d4}, rel=REL)
    assert win["term"] == pytest.approx(math.sqrt((d1**2 + d4**2) / 2), rel=REL, abs=0)
    assert sr.window_term(slope_runs[1:2], rows)["term"] is None

    b, se = 0.12, 0.02
    ext = sr.extrapolate(rows, b, se, win["term"])
    assert [e["case"] for e in ext] == [DMAX[0], DMAX[3], "pei2015-sphere"]
    e = ext[0]
    assert e["decades"] == pytest.approx(4.0, rel=REL, abs=0)
    assert e["k_c_real"] == pytest.approx(0.093 * 10 ** (0.12 * 4), rel=1e-12, abs=0)
    u = math.sqrt((0.02 * 4) ** 2 + (0.001 / 0.093 / math.log(10)) ** 2 + win["term"] ** 2)
    assert e["u_log10"] == pytest.approx(u, rel=1e-12, abs=0)
    assert e["lo_1s"] == pytest.approx(e["k_c_real"] / 10**u, rel=1e-12, abs=0)
    assert e["hi_2s"] == pytest.approx(e["k_c_real"] * 10 ** (2 * u), rel=1e-12, abs=0)
    # 0.093 → 0.281 (u 0.082): the paper's 0.29 lies inside 1σ; the sphere's 1.28 does not
    assert e["paper_inside"] == "1σ"
    assert ext[2]["paper_inside"] == "no"
    z4 = abs(math.log10(0.54 / (0.145 * 10 ** (0.48)))) / ext[1]["u_log10"]
    assert ext[1]["paper_inside"] == ("1σ" if z4 <= 1 else "2σ" if z4 <= 2 else "no")
    text = sr.extrapolation_markdown(ext, sr.stiffness_slope(_slope_points(0.12)), win)
    assert "b = 0.120 ± 0.000" in text and "**no**" in text and "yes (1σ)" in text


def test_slope_record_reads_a_run(tmp_path, sr):
    run = tmp_path / "run"
    (run / "analysis").mkdir(parents=True)
    (run / "run.json").write_text(
        json.dumps({"case_name": DMAX[0], "stiffness_scale": 1e-3, "duration": 1.0})
    )
    (run / "analysis" / "fit.json").write_text(
        json.dumps({"fixed_sigma_inf": {"k_c": 0.12, "k_c_stderr": 0.002}})
    )
    rec = sr.slope_record(run)
    assert rec["case"] == DMAX[0] and rec["k_c_fixed"] == 0.12 and rec["law"] == "collision"
    with pytest.raises(ValueError, match="analyse the run first"):
        sr.slope_record(tmp_path)


def test_bed_scatter(sr):
    recs = [
        _rec(DMAX[0], 0.09, sigma_inf=5e-6),
        _rec(DMAX[0], 0.10, sigma_inf=6e-6),
        {"status": "failed"},
    ]
    s = sr.bed_scatter(recs)
    assert s["beds"] == 2
    assert s["k_c_fixed_beds_mean"] == pytest.approx(0.095, rel=1e-12, abs=0)
    assert s["k_c_fixed_beds_std"] == pytest.approx(0.01 / math.sqrt(2), rel=1e-12, abs=0)
    assert s["sigma_inf_beds_std"] == pytest.approx(1e-6 / math.sqrt(2), rel=1e-9, abs=0)
    assert sr.bed_scatter(recs[:1])["k_c_fixed_beds_mean"] is None


def test_markdown_adds_the_bed_column_only_with_beds(sr):
    base = {"table": 4, "label": "I", "paper_d32": 3.72e-4, "paper_sphericity": 0.987}
    r = {**base, "paper_fill": 0.236, "paper_k_c": 0.29, "status": "not yet run"}
    assert "beds:" not in sr.markdown([r], "t")
    text = sr.markdown([{**r, **sr.bed_scatter([_rec("x", 0.09), _rec("x", 0.10)])}], "t")
    assert "beds:" in text and "| 2: 0.095 ± 0.0071;" in text


SMALL = [
    "particles.shape=sphere",
    "particles.spheres=1",
    "particles.count=12",
    "run.duration=0.01",
    "run.settle_max_time=0.03",
    "run.dump_interval=0.005",
    "charge.law=collision",
]


def test_second_law_hook_adds_the_fix_and_replaces_a_stale_view(tmp_path, sr):
    run = tmp_path / "p"
    sets = [x for v in SMALL for x in ("--set", v)]
    assert tribodem_main(["deck", str(ROOT / "cases" / "quick.toml"), "-o", str(run), *sets]) == 0
    sr._add_second_law(run, "fresh_area")
    assert "fix tribo_b all tribocharge" in (run / "in.tribodem").read_text()
    view = tmp_path / "p-fresh_area"
    assert json.loads((view / "run.json").read_text())["charge"]["law"] == "fresh_area"
    # a re-render (deck --force) then the hook again: the old view is replaced
    assert (
        tribodem_main(
            ["deck", str(ROOT / "cases" / "quick.toml"), "-o", str(run), "--force", *sets]
        )
        == 0
    )
    sr._add_second_law(run, "fresh_area")
    assert (run / "in.tribodem").read_text().count("fix tribo_b all tribocharge") == 1


def test_laws_option_is_checked(sr, capsys):
    with pytest.raises(SystemExit):
        sr.main(["--laws", "collision,collision", "--estimate"])
    assert "two different laws" in capsys.readouterr().err


def test_extrapolate_cli_writes_its_files(tmp_path, sr):
    runs = []
    for case, amp in (("pei2015-dmax-I", 0.5), ("pei2015-dmax-IV", 0.8)):
        for e in (1e-4, 1e-3, 1e-2):
            run = tmp_path / f"{case}-{e:g}"
            (run / "analysis").mkdir(parents=True)
            man = {"case_name": case, "stiffness_scale": e, "duration": 1.0}
            (run / "run.json").write_text(json.dumps(man))
            fit = {"fixed_sigma_inf": {"k_c": amp * e**0.1, "k_c_stderr": 0.001}}
            (run / "analysis" / "fit.json").write_text(json.dumps(fit))
            runs.append(str(run))
    out = tmp_path / "out"
    argv = ["--cases", "", "--plot-only", "--runs", str(tmp_path / "none"), "--out", str(out)]
    assert sr.main([*argv, "--extrapolate", *runs]) == 0
    doc = json.loads((out / "reproduction_extrapolated.json").read_text())
    assert doc["slope_fit"]["slope"] == pytest.approx(0.1, rel=1e-12, abs=0)
    assert doc["window"]["term"] is None  # no 5-s rows: nothing to compare
    assert "b = 0.100 ± 0.000" in (out / "reproduction_extrapolated.md").read_text()
    assert (out / "reproduction.csv").is_file()  # the plain table is still written
    assert sr.main([*argv, "--extrapolate", runs[0]]) == 2  # one run: no slope
