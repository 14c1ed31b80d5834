"""The rule of ``tribodem advise`` on synthetic charts with known answers (no LIGGGHTS)."""

from __future__ import annotations

import json
import math

import pytest

from tribodem.advise import (
    KC_TOLERANCE,
    CaseSettings,
    advise,
    cheapest_spheres,
    effective_tolerance,
    judge_chart,
    largest_timestep,
    load_table,
    predicted_gain,
    softest_stiffness,
    wall_gain_hertz,
)
from tribodem.errors import CaseError

EPS0 = 8.8541878128e-12
NS = (1, 2, 4, 8, 16, 32)
SCALES = (1e-4, 1e-3, 1e-2, 1e-1, 1.0)
FRACTIONS = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5)


def _brute_cheapest(values: dict, ref_key, tol: float, order) -> object:
    """The cheapest key such that it and every key between it and ref are within tol."""
    ref = values[ref_key]
    best = ref_key
    for key in order:  # from the reference towards the cheap end
        if abs(values[key] / ref - 1) > tol:
            break
        best = key
    return best


def test_cheapest_spheres_matches_closed_form_convergence():
    # k_c(N) = 0.4 (1 + 0.3 / N²): within 5 % of N = 32 from N = 4 on (0.3/16 = 1.9 %),
    # not at N = 2 (7.5 %)
    kc = {n: 0.4 * (1 + 0.3 / n**2) for n in NS}
    pts = [{"n": n, "k_c": kc[n], "status": "ok"} for n in NS]
    n, ref, failing = cheapest_spheres(pts, 0.05)
    assert ref == 32
    assert n == _brute_cheapest(kc, 32, 0.05, sorted(NS, reverse=True)) == 4
    assert failing == [1, 2]


def test_cheapest_spheres_needs_every_larger_n_within_tolerance():
    # N = 2 happens to agree, N = 4 does not: the advice is 8, not 2
    kc = {1: 0.30, 2: 0.40, 4: 0.50, 8: 0.41, 16: 0.40, 32: 0.40}
    n, _ref, failing = cheapest_spheres([{"n": k, "k_c": v} for k, v in kc.items()], 0.05)
    assert n == 8
    assert 4 in failing and 1 in failing and 2 not in failing


def test_cheapest_spheres_reference_is_largest_finished_run():
    pts = [
        {"n": 8, "k_c": 0.40},
        {"n": 16, "k_c": 0.41},
        {"n": 32, "k_c": None, "status": "failed", "failure": "timeout"},
    ]
    n, ref, failing = cheapest_spheres(pts, 0.05)
    assert (n, ref) == (8, 16)
    assert failing == [32]


def test_softest_stiffness_log_drift():
    # k_c(s) = 0.4 (1 + 0.02 log10(1/s)): 2 % per decade, 4 % at 1e-2, 6 % at 1e-3
    kc = {s: 0.4 * (1 + 0.02 * math.log10(1 / s)) for s in SCALES}
    pts = [{"scale": s, "k_c": kc[s], "status": "ok"} for s in SCALES]
    s, ref, failing = softest_stiffness(pts, 0.05)
    assert ref == 1.0
    assert s == _brute_cheapest(kc, 1.0, 0.05, sorted(SCALES, reverse=True)) == 1e-2
    assert failing == [1e-4, 1e-3]


def test_softest_stiffness_reference_is_stiffest_that_ran():
    pts = [{"scale": 1e-4, "k_c": 0.50}, {"scale": 1e-3, "k_c": 0.41}, {"scale": 1e-2, "k_c": 0.40}]
    s, ref, failing = softest_stiffness(pts, 0.05)
    assert (s, ref, failing) == (1e-3, 1e-2, [1e-4])


def test_largest_timestep_energy_drift_power_law():
    # drift = 1e-3 (f / 0.1)^4 per s, limit 1e-2: sound up to f = 0.1 · 10^(1/4) = 0.178
    energy = [
        {"fraction": f, "drift_per_s": 1e-3 * (f / 0.1) ** 4, "status": "ok"} for f in FRACTIONS
    ]
    drum = [{"fraction": f, "k_c": 0.4, "status": "ok"} for f in FRACTIONS]
    f, first, why = largest_timestep(drum, energy, 0.05, 1e-2)
    limit = 0.1 * 10**0.25
    assert f == max(x for x in FRACTIONS if x <= limit) == 0.15
    assert first == min(x for x in FRACTIONS if x > limit) == 0.2
    assert "energy drift" in why


def test_largest_timestep_lost_atoms_and_kc_shift():
    drum = [
        {"fraction": 0.05, "k_c": 0.400},
        {"fraction": 0.1, "k_c": 0.405},
        {"fraction": 0.2, "k_c": 0.410},
        {"fraction": 0.4, "k_c": None, "status": "failed", "failure": "lost atoms"},
    ]
    f, first, why = largest_timestep(drum, [], 0.05, 1e-2)
    assert (f, first) == (0.2, 0.4) and "lost atoms" in why
    drum[2]["k_c"] = 0.43  # +7.5 % at 0.2
    f, first, why = largest_timestep(drum, [], 0.05, 1e-2)
    assert (f, first) == (0.1, 0.2) and "k_c" in why


def _gain_by_hand(k_s, a_sp, r, m, v, e, nu, ew, nuw, gap, xi):
    e_star = 1.0 / ((1 - nu**2) / e + (1 - nuw**2) / ew)
    delta = (15 * m * v**2 / (16 * e_star * math.sqrt(r))) ** 0.4
    return k_s * math.pi * r * delta * xi * gap / (EPS0 * a_sp)


def test_wall_gain_matches_hand_formula_and_impact_correction_restores_real_modulus():
    args = dict(
        k_s=0.02,
        a_sp=4.5e-8,
        r_sphere=1e-4,
        mass=2.76e-8,
        speed=0.24,
        e_real=8.7e9,
        nu=0.3,
        e_wall_real=2.1e11,
        nu_wall=0.3,
        gap=130e-9,
        image_factor=2.0,
    )
    g_real = wall_gain_hertz(**args, stiffness_scale=1.0, correction="none")
    hand = _gain_by_hand(0.02, 4.5e-8, 1e-4, 2.76e-8, 0.24, 8.7e9, 0.3, 2.1e11, 0.3, 130e-9, 2)
    assert g_real == pytest.approx(hand, rel=1e-12, abs=0)
    # impact correction: S_m (E × s) × s^(2/5) is the real-modulus area exactly
    for s in (1e-4, 1e-2):
        assert wall_gain_hertz(**args, stiffness_scale=s, correction="impact") == pytest.approx(
            g_real, rel=1e-12, abs=0
        )
        # uncorrected: the soft contact area is s^(-2/5) larger
        assert wall_gain_hertz(**args, stiffness_scale=s, correction="none") == pytest.approx(
            g_real * s**-0.4, rel=1e-12, abs=0
        )
        # quasistatic: s^(-2/5) · s^(2/3) = s^(4/15)
        assert wall_gain_hertz(
            **args, stiffness_scale=s, correction="quasistatic"
        ) == pytest.approx(g_real * s ** (4 / 15), rel=1e-12, abs=0)


def _table(**gain):
    return {
        "tolerance": 0.05,
        "scene": "synthetic",
        "spheres": [{"n": n, "k_c": 0.4 * (1 + 0.3 / n**2), "status": "ok"} for n in NS],
        "stiffness": {
            "impact": [{"scale": s, "k_c": 0.4 * (1 + 0.02 * math.log10(1 / s))} for s in SCALES]
        },
        "timestep": {
            "drum": [{"fraction": f, "k_c": 0.4} for f in FRACTIONS],
            "energy": [{"fraction": f, "drift_per_s": 1e-3 * (f / 0.1) ** 4} for f in FRACTIONS],
            "drift_limit_per_s": 1e-2,
        },
        "gain": gain,
    }


def _case(**kw):
    base = dict(
        name="c",
        nspheres=8,
        stiffness_scale=1e-2,
        correction="impact",
        dt_fraction=0.15,
        wall_gain=1.0,
    )
    base.update(kw)
    return CaseSettings(**base)


def test_advise_sound_case_has_no_warnings_and_suggests_savings():
    adv = advise(_case(), _table(calibration=0.2))
    assert (adv.nspheres, adv.stiffness_scale, adv.dt_fraction) == (4, 1e-2, 0.15)
    assert adv.predicted_gain == pytest.approx(0.2, rel=1e-6, abs=0)
    assert adv.warnings == ()
    assert adv.overrides() == ["particles.spheres=4"]


@pytest.mark.parametrize(
    "kw, calibration, text",
    [
        ({"nspheres": 2}, 0.2, "particles.spheres = 2"),
        ({"stiffness_scale": 1e-4}, 0.2, "run.stiffness_scale = 0.0001"),
        ({"dt_fraction": 0.3}, 0.2, "failure point 0.2"),
        ({"wall_gain": 6.0}, 0.25, "overshoot"),  # g = 1.5
        ({"wall_gain": 12.0}, 0.25, "diverge"),  # g = 3
    ],
)
def test_advise_warns_past_each_failure_point(kw, calibration, text):
    adv = advise(_case(**kw), _table(calibration=calibration))
    assert len(adv.warnings) == 1
    assert text in adv.warnings[0]


def test_advise_without_measurements_says_so():
    adv = advise(_case(correction="none"), {"tolerance": 0.05})
    assert adv.nspheres is None and adv.stiffness_scale is None and adv.dt_fraction is None
    assert predicted_gain(_case(), {}) is None
    assert any("correction 'none'" in n for n in adv.notes)


def test_load_table_errors(tmp_path):
    with pytest.raises(CaseError, match="no such file"):
        load_table(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(CaseError, match="not valid JSON"):
        load_table(bad)
    good = tmp_path / "t.json"
    good.write_text(json.dumps(_table(calibration=0.2)))
    assert load_table(good)["tolerance"] == 0.05


def test_cli_advise_on_a_sphere_case(tmp_path, capsys):
    import argparse

    from tribodem.cli import advise as cli

    table = tmp_path / "t.json"
    table.write_text(json.dumps(_table(calibration=0.2)))
    case = tmp_path / "c.toml"
    case.write_text(
        '[case]\nname = "one"\n[particles]\nshape = "sphere"\ncount = 5\n'
        'spheres = 1\n[run]\nstiffness_scale = 1e-3\ntimestep = "0.4 rayleigh"\n'
        "force_timestep = true\n"
    )
    parser = argparse.ArgumentParser()
    cli.add_parser(parser.add_subparsers())
    args = parser.parse_args(["advise", str(case), "--table", str(table), "--json"])
    assert args.func(args) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["case"]["nspheres"] == 1 and rec["case"]["dt_fraction"] == pytest.approx(
        0.4, rel=1e-6, abs=0
    )
    text = " ".join(rec["warnings"])
    assert rec["case"]["sphere_shape"] is True
    assert "particles.spheres" not in text and "failure point 0.2" in text
    assert "run.stiffness_scale = 0.001" in text
    assert any("spheres: one primary sphere is exact" in n for n in rec["notes"])
    assert not any(o.startswith("particles.spheres") for o in rec["overrides"])
    args = parser.parse_args(["advise", str(case), "--table", str(table), "--strict"])
    assert args.func(args) == 1


def test_advise_notes_unconverged_charts():
    table = _table(calibration=0.2)
    # k_c still falls by 20 % per doubling of N: only the largest N is "within" itself
    table["spheres"] = [{"n": n, "k_c": 0.4 * 0.8 ** math.log2(n)} for n in NS]
    table["stiffness"]["impact"] = [{"scale": 1e-4, "k_c": 0.37}, {"scale": 1e-3, "k_c": 0.48}]
    adv = advise(_case(nspheres=8, stiffness_scale=1e-3), table)
    assert adv.nspheres == 32 and adv.stiffness_scale == 1e-3
    assert any("not converged in N" in n for n in adv.notes)
    assert any("not converged in stiffness" in n for n in adv.notes)
    assert any("particles.spheres = 8" in w for w in adv.warnings)


def test_tolerance_widens_to_twice_the_run_to_run_scatter():
    table = _table(calibration=0.2)
    # k_c at N = 2 is 7.5 % off: outside 5 %, inside 2 × 4 % = 8 %
    table["noise_relative_std"] = 0.04
    adv = advise(_case(), table)
    assert adv.detail["tolerance"] == pytest.approx(0.08, rel=1e-6, abs=0)
    assert adv.nspheres == 2
    assert any("scatter" in n for n in adv.notes)
    table["noise_relative_std"] = 0.01  # below half the tolerance: 5 % stays
    adv = advise(_case(), table)
    assert adv.detail["tolerance"] == 0.05 and adv.nspheres == 4


def test_sphere_particles_get_no_n_advice_and_large_dt_is_forced():
    adv = advise(_case(nspheres=1, sphere_shape=True, dt_fraction=0.15), _table(calibration=0.2))
    assert not any("particles.spheres" in w for w in adv.warnings)
    assert not any(o.startswith("particles.spheres") for o in adv.overrides())
    table = _table(calibration=0.2)
    table["timestep"]["energy"] = [{"fraction": f, "drift_per_s": 0.0} for f in FRACTIONS]
    adv = advise(_case(), table)
    assert adv.dt_fraction == 0.5
    assert "run.timestep=0.5 rayleigh" in adv.overrides()
    assert "run.force_timestep=true" in adv.overrides()


def test_rolling_renewal_takes_the_stiffness_chart_measured_with_renewal():
    """With [charge] rolling_renewal > 0 the stiffness advice comes from 'stiffness_renewal'."""
    table = _table(calibration=0.2)
    # with renewal, k_c is flat in stiffness down to 1e-3 and 30 % off at 1e-4
    table["stiffness_renewal"] = {
        "impact": [{"scale": s, "k_c": 1.0 if s >= 1e-3 else 1.3} for s in SCALES]
    }
    plain = advise(_case(stiffness_scale=1e-3), table)
    renew = advise(_case(stiffness_scale=1e-3, rolling_renewal=1.0), table)
    assert plain.detail["stiffness_chart"] == "stiffness"
    assert renew.detail["stiffness_chart"] == "stiffness_renewal"
    assert renew.stiffness_scale == pytest.approx(1e-3, rel=1e-6, abs=0)
    assert not any("stiffness_scale" in w for w in renew.warnings)
    assert any("rolling renewal" in n for n in renew.notes)
    soft = advise(_case(stiffness_scale=1e-4, rolling_renewal=1.0), table)
    assert any("run.stiffness_scale = 0.0001" in w for w in soft.warnings)


def _convergence(scatter=0.02, sphere=None):
    """Fresh-area charts: k_c / k_c(cheap end) per N and per scale, known picks.

    N: ratios 1.00, 1.12, 1.10, 1.11 at N = 4, 8, 16, 32; against N = 32, N = 16 is −0.9 %,
    N = 8 +0.9 %, N = 4 −9.9 %. Scale: 0.93, 0.97, 1.00, 1.01, 1.00 from 1e-4 to 1; against
    E, 1e-1 +1 %, 1e-2 0, 1e-3 −3 %, 1e-4 −7 %.
    """
    n_ratio = {4: 1.00, 8: 1.12, 16: 1.10, 32: 1.11}
    s_ratio = dict(zip(SCALES, (0.93, 0.97, 1.00, 1.01, 1.00), strict=True))
    series = {
        "stiffness": [
            {
                "scene": "quick",
                "sphere_shape": False,
                "scatter": scatter,
                "span": 0.2,
                "points": [{"scale": s, "ratio": q, "status": "ok"} for s, q in s_ratio.items()],
            }
        ],
        "spheres": [
            {
                "scene": "quick",
                "sphere_shape": False,
                "scatter": scatter,
                "points": [{"n": n, "ratio": q, "status": "ok"} for n, q in n_ratio.items()],
            }
        ],
    }
    if sphere is not None:
        series["stiffness"].append(
            {
                "scene": "pei2015-sphere",
                "sphere_shape": True,
                "scatter": 0.0,
                "points": [{"scale": s, "ratio": q} for s, q in sphere.items()],
            }
        )
    table = _table(calibration=0.2)
    table["convergence"] = {"fresh_area": series}
    return table


def test_fresh_area_law_takes_n_and_stiffness_from_the_fresh_area_charts():
    table = _convergence()
    fresh = advise(_case(nspheres=4, stiffness_scale=1e-4, law="fresh_area"), table)
    assert (fresh.nspheres, fresh.stiffness_scale) == (8, 1e-3)
    assert fresh.detail["nspheres_reference"] == 32 and fresh.detail["stiffness_reference"] == 1.0
    assert fresh.detail["nspheres_failing"] == [4] and fresh.detail["stiffness_failing"] == [1e-4]
    assert any("particles.spheres = 4: below N = 8" in w for w in fresh.warnings)
    assert any("run.stiffness_scale = 0.0001" in w for w in fresh.warnings)
    assert fresh.overrides()[:2] == ["particles.spheres=8", "run.stiffness_scale=0.001"]
    assert any("collision law" in n for n in fresh.notes)  # the timestep chart's law
    # the collision law keeps today's charts (N = 4, E × 1e-2 in _table)
    plain = advise(_case(nspheres=4, stiffness_scale=1e-4), table)
    assert (plain.nspheres, plain.stiffness_scale) == (4, 1e-2)
    assert plain.detail["stiffness_chart"] == "stiffness"


def test_fresh_area_tolerance_widens_to_twice_the_chart_scatter():
    # scatter 4 %: tolerance 8 %, so E × 1e-4 (−7 %) passes; N = 4 (−9.9 %) still fails
    adv = advise(_case(law="fresh_area"), _convergence(scatter=0.04))
    assert adv.detail["stiffness_tolerance"] == pytest.approx(0.08, rel=1e-12, abs=0)
    assert (adv.nspheres, adv.stiffness_scale) == (8, 1e-4)
    assert any("measured scatter" in n for n in adv.notes)


def test_fresh_area_missing_and_unconverged_charts_are_said():
    table = _table(calibration=0.2)
    adv = advise(_case(law="fresh_area"), table)
    assert adv.nspheres is None and adv.stiffness_scale is None
    assert any("no fresh-area chart of N" in n for n in adv.notes)
    assert any("no fresh-area chart of the stiffness" in n for n in adv.notes)
    assert adv.overrides() == []  # no advice, nothing to apply
    # k_c falls 20 % per decade: only the stiffest is within 5 % of itself
    table = _convergence()
    pts = table["convergence"]["fresh_area"]["stiffness"][0]["points"]
    for p in pts:
        p["ratio"] = 0.8 ** math.log10(p["scale"] / 1e-4)
    adv = advise(_case(law="fresh_area", stiffness_scale=1e-2), table)
    assert adv.stiffness_scale == 1.0
    assert any("not converged in stiffness" in n for n in adv.notes)


def test_fresh_area_sphere_case_uses_the_sphere_series():
    sphere = {1e-4: 1.0, 1e-3: 1.02, 1e-2: 1.2}  # the sphere: sound only at 1e-2
    table = _convergence(sphere=sphere)
    adv = advise(_case(nspheres=1, sphere_shape=True, law="fresh_area"), table)
    assert adv.stiffness_scale == 1e-2 and adv.nspheres is None
    assert "pei2015-sphere" in adv.detail["stiffness_chart"]
    assert any("N does not apply" in n for n in adv.notes)
    multi = advise(_case(law="fresh_area"), table)
    assert multi.stiffness_scale == 1e-3 and "quick" in multi.detail["stiffness_chart"]


def test_judge_chart_separates_failed_runs_from_values_off_the_tolerance():
    pts = [
        {"n": 4, "k_c": 0.80},
        {"n": 8, "k_c": 0.99},
        {"n": 16, "k_c": None, "status": "failed"},
        {"n": 32, "k_c": 1.00},
    ]
    v = judge_chart(pts, "n", 0.05)
    assert (v["pick"], v["reference"]) == (8, 32)
    assert v["failing"] == [4, 16] and v["off"] == [4] and v["converged"] is False
    assert effective_tolerance(0.05, 0.03) == pytest.approx(0.06, rel=1e-12, abs=0)
    assert effective_tolerance(0.05, None) == 0.05 == KC_TOLERANCE
    with pytest.raises(ValueError, match="key"):
        judge_chart(pts, "dt", 0.05)


def test_cli_advise_reads_the_charge_law_of_the_case(tmp_path, capsys):
    import argparse

    from tribodem.cli import advise as cli

    table = tmp_path / "t.json"
    table.write_text(json.dumps(_convergence()))
    case = tmp_path / "c.toml"
    case.write_text(
        '[case]\nname = "fa"\n[particles]\nshape = "pei2015-dmax-III"\ncount = 5\n'
        'spheres = 4\n[charge]\nlaw = "fresh_area"\n[run]\nstiffness_scale = 1e-4\n'
    )
    parser = argparse.ArgumentParser()
    cli.add_parser(parser.add_subparsers())
    args = parser.parse_args(["advise", str(case), "--table", str(table)])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "law fresh_area" in out
    assert "spheres per particle  8" in out and "stiffness scale       0.001" in out


def test_the_header_prints_the_tolerances_the_advice_judged_with(tmp_path, capsys):
    """`tribodem advise`'s header names the tolerance of each part, as the warnings do."""
    import argparse
    import re

    from tribodem.advise import percent, tolerance_text
    from tribodem.cli import advise as cli

    # collision law: one tolerance, 2 × the measured scatter 4.66 % = 9.32 %
    table = {**_table(calibration=0.2), "noise_relative_std": 0.0466}
    adv = advise(_case(nspheres=1), table)
    assert adv.detail["tolerance"] == pytest.approx(0.0932, rel=1e-12, abs=0)
    assert tolerance_text(adv.detail) == percent(0.0932) == "9.3%"
    said = {m for w in adv.warnings for m in re.findall(r"within (\S+%)", w)}
    assert said == {"9.3%"}  # N = 1 is 30 % off N = 32; N = 2 (7.5 %) is the pick
    # fresh-area law: N and stiffness from the charts (2 × scatter 4 % = 8 %), dt 9.3 %
    path = tmp_path / "t.json"
    path.write_text(json.dumps({**_convergence(scatter=0.04), "noise_relative_std": 0.0466}))
    case = tmp_path / "c.toml"
    case.write_text(
        '[case]\nname = "fa"\n[particles]\nshape = "pei2015-dmax-III"\ncount = 5\n'
        'spheres = 4\n[charge]\nlaw = "fresh_area"\n[run]\nstiffness_scale = 1e-4\n'
    )
    parser = argparse.ArgumentParser()
    cli.add_parser(parser.add_subparsers())
    args = parser.parse_args(["advise", str(case), "--table", str(path), "--json"])
    assert args.func(args) == 0
    rec = json.loads(capsys.readouterr().out)
    tols = [rec[f"{p}_tolerance"] for p in ("nspheres", "stiffness", "dt")]
    assert tols == pytest.approx([0.08, 0.08, 0.0932], rel=1e-12, abs=0)
    args = parser.parse_args(["advise", str(case), "--table", str(path)])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "keeping k_c within 8% (N), 8% (stiffness), 9.3% (timestep) of converged" in out
    assert "stiffness scale       0.0001  (reference 1, correction impact, within 8%" in out
