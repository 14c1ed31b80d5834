"""``ok`` of the eq. 9 fit: an undetermined k_c or a charge that flips sign is not ok."""

from __future__ import annotations

import numpy as np
import pytest

from tribodem.analysis import charging_curve, fit_charging
from tribodem.analysis.fit import MAX_RELATIVE_STDERR, sign_changes

SIGMA_INF = 6.13e-6


def test_diverging_charge_that_flips_sign_is_not_ok():
    # a wall transfer with gain g moves q_eq − q to (1 − g)(q_eq − q): g = 2.2 grows and
    # alternates; a bed mixes spheres at different phases, so the mean swings and grows
    t = np.linspace(0.0, 2.0, 60)
    n = 3.0 * t / t[-1] * 10  # collisions per sphere so far
    y = SIGMA_INF * (1.0 - np.cos(np.pi * n / 4) * 1.2 ** (n / 2))
    changes, allowed = sign_changes(y)
    assert changes >= 2 and allowed == 0
    for fixed in (None, SIGMA_INF):
        fit = fit_charging(t, y, sigma_inf=fixed)
        assert not fit.ok and "changes sign" in fit.message


def test_sign_flip_from_an_uncharged_start_is_not_ok():
    t = np.linspace(0.0, 3.0, 40)
    y = SIGMA_INF * (t - 0.4 * t**2)  # charges up, then turns over and goes negative
    assert sign_changes(y) == (1, 0)
    fit = fit_charging(t, y)
    assert not fit.ok and "allows 0" in fit.message


def test_one_crossing_from_a_charged_start_is_ok():
    # σ_0 < 0 to σ_∞ > 0 crosses zero once: eq. 9 itself
    t = np.linspace(0.0, 6.0, 80)
    y = charging_curve(t, 0.8, -0.5 * SIGMA_INF, SIGMA_INF)
    assert sign_changes(y) == (1, 1)
    fit = fit_charging(t, y)
    assert fit.ok and fit.k_c == pytest.approx(0.8, rel=1e-6, abs=0)


def test_noise_near_zero_is_not_a_sign_change():
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 5.0, 100)
    y = charging_curve(t, 0.6, 0.0, SIGMA_INF) + 0.03 * SIGMA_INF * rng.standard_normal(100)
    y[[0, 2]] = -0.05 * SIGMA_INF, 0.04 * SIGMA_INF
    assert (y < 0).any()  # the early points scatter about zero...
    assert sign_changes(y)[0] == 0  # ...but below 10 % of the largest |σ_p|
    assert fit_charging(t, y).ok


def test_undetermined_k_c_is_not_ok():
    # pure noise about a constant: any k_c fits, its error dwarfs it
    rng = np.random.default_rng(5)
    t = np.linspace(0.0, 2.0, 50)
    y = SIGMA_INF * (1.0 + 0.02 * rng.standard_normal(50))
    fit = fit_charging(t, y)
    assert not fit.ok
    if np.isfinite(fit.k_c_stderr):
        assert fit.k_c_stderr > MAX_RELATIVE_STDERR * fit.k_c
        assert "do not determine k_c" in fit.message
