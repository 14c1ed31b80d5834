"""Fit of Pei et al. (2015) eq. 9 on seeded synthetic σ_p(t) with known parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tribodem.analysis import charging_curve, fit_charging
from tribodem.constants import EPSILON_0

SIGMA_INF = EPSILON_0 * 0.18 / (2 * 130e-9)  # docs/model.md#condenser-model equilibrium, 6.13e-6
# C/m²


@pytest.mark.parametrize("k_c", [0.29, 0.54, 1.28])
def test_recovers_parameters_from_noisy_data(k_c):
    rng = np.random.default_rng(42)
    t = np.linspace(0.0, 5.0, 120)
    noise = 0.01 * SIGMA_INF
    y = charging_curve(t, k_c, 2e-8, SIGMA_INF) + noise * rng.standard_normal(t.size)
    fit = fit_charging(t, y)
    assert fit.ok and not fit.sigma_inf_fixed
    # 1 % noise on 120 points: k_c to a few %, σ_∞ to ~1 %; and within 4 standard errors
    assert fit.k_c == pytest.approx(k_c, rel=0.06, abs=0)
    assert fit.sigma_inf == pytest.approx(SIGMA_INF, rel=0.03, abs=0)
    assert abs(fit.k_c - k_c) < 4 * fit.k_c_stderr
    assert abs(fit.sigma_inf - SIGMA_INF) < 4 * fit.sigma_inf_stderr
    assert abs(fit.sigma_0 - 2e-8) < 4 * fit.sigma_0_stderr
    assert fit.r2 > 0.99
    assert fit.t_span == pytest.approx(5.0, rel=1e-6, abs=0)
    assert fit.extrapolated == (5.0 * k_c < 3.0)


def test_standard_errors_are_calibrated():
    # over 40 seeds the true k_c lies within 2 stderr in about 95 % of fits
    hits = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        t = np.linspace(0.0, 4.0, 60)
        y = charging_curve(t, 0.8, 0.0, SIGMA_INF) + 0.02 * SIGMA_INF * rng.standard_normal(60)
        fit = fit_charging(t, y)
        hits += abs(fit.k_c - 0.8) < 2 * fit.k_c_stderr
    assert hits >= 33  # binomial(40, 0.95): P(hits < 33) < 0.5 %


def test_exact_data_and_fixed_sigma_inf():
    t = np.linspace(0.0, 8.0, 50)
    y = charging_curve(t, 0.43, 1e-7, SIGMA_INF)
    fit = fit_charging(t, y)
    assert fit.k_c == pytest.approx(0.43, rel=1e-6, abs=0)
    assert fit.sigma_inf == pytest.approx(SIGMA_INF, rel=1e-6, abs=0)
    assert fit.sigma_0 == pytest.approx(1e-7, rel=1e-4, abs=0)
    assert not fit.extrapolated  # 8 s × 0.43 = 3.4 time constants
    fixed = fit_charging(t, y, sigma_inf=SIGMA_INF)
    assert fixed.sigma_inf_fixed and fixed.sigma_inf == SIGMA_INF and fixed.sigma_inf_stderr == 0
    assert fixed.k_c == pytest.approx(0.43, rel=1e-6, abs=0)
    # a wrong fixed σ_∞ must show up as a worse fit
    wrong = fit_charging(t, y, sigma_inf=0.7 * SIGMA_INF)
    assert wrong.r2 < fixed.r2


def test_short_series_is_flagged_extrapolated():
    t = np.linspace(0.0, 1.0, 40)
    fit = fit_charging(t, charging_curve(t, 0.3, 0.0, SIGMA_INF))
    assert fit.ok and fit.extrapolated and "extrapolated" in fit.message
    assert fit.k_c == pytest.approx(0.3, rel=1e-4, abs=0)


def test_degenerate_inputs_do_not_raise():
    fit = fit_charging([0.0, 1.0], [0.0, 1e-6])
    assert not fit.ok and math.isnan(fit.k_c)
    fit = fit_charging([0.0, 1.0, 2.0], [0.0, 1e-6, 1.5e-6])  # 3 points, 3 parameters
    assert not fit.ok and "need >= 4 points" in fit.message
    assert fit_charging([0.0, 1.0, 2.0], [0.0, 1e-6, 1.5e-6], sigma_inf=2e-6).ok
    fit = fit_charging([1.0, 1.0, 1.0], [1.0, 2.0, 3.0])
    assert not fit.ok
    t = np.linspace(0, 1, 10)
    fit = fit_charging(np.append(t, np.nan), np.append(charging_curve(t, 2.0, 0, 1e-6), 1.0))
    assert fit.n_points == 10 and fit.k_c == pytest.approx(2.0, rel=1e-4, abs=0)
    d = fit_charging([0.0, 1.0], [0.0, 1e-6]).to_dict()
    assert d["k_c"] is None and d["ok"] is False


def test_linear_early_series_is_reported_undetermined():
    # 0.16 s of a k_c = 0.4 /s curve: σ is a straight line, only the slope is known
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 0.1, 6)
    y = charging_curve(t, 0.4, 0.0, SIGMA_INF) * (1 + 0.05 * rng.standard_normal(6))
    fit = fit_charging(t, y)
    assert fit.extrapolated and not fit.ok
    assert fit.k_c * fit.t_span < 0.1
    assert math.isnan(fit.k_c_stderr) and "not determined" in fit.message
    fixed = fit_charging(t, y, sigma_inf=SIGMA_INF)
    assert fixed.ok and math.isfinite(fixed.k_c_stderr)
    assert abs(fixed.k_c - 0.4) < 4 * fixed.k_c_stderr
