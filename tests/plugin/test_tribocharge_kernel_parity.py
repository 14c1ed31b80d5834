"""The C++ charge law (liggghts_plugin/src/tribocharge_kernel.h, through the ctypes shim
liggghts_plugin/tests/tribocharge_capi.cpp) against tribodem.physics.charge on random inputs:
the same names, argument order and floating-point operations, so the values agree to the
last bit (pow and sqrt to one rounding); the Hertz helpers of tribodem.physics.hertz, which
are written differently, to rel 1e-14."""

from __future__ import annotations

import ctypes
import random

import numpy as np
import pytest
from plugin_decks import load_capi

from tribodem.physics import charge, hertz

N = 500
ONE_ROUNDING = 1e-15


@pytest.fixture(scope="module")
def kernel(driver):
    lib = load_capi(driver, "tribo_kernel_capi")
    d, p = ctypes.c_double, ctypes.POINTER(ctypes.c_double)
    sig = {
        "effective_radius": [d, d],
        "effective_modulus": [d, d, d, d],
        "hertz_area": [d, d],
        "area_exponent": [ctypes.c_int],
        "area_correction": [d, d, d],
        "wall_gain": [d, d, d, d, d],
        "wall_transfer": [d, d, d, d, d, d, d],
        "equilibrium_charge_density": [d, d, d],
        "pair_gain": [d, d, d, d, d],
        "pair_transfer": [d, d, d, d, d, d, d, d, d],
        "gain_cap_scale": [d, d],
        "surface_travel": [d, p, d, p, p],
        "renewal_length": [d, d],
    }
    for name, args in sig.items():
        f = getattr(lib, f"tribo_{name}")
        f.argtypes, f.restype = args, d
    return lib


@pytest.fixture
def rng():
    return random.Random(20151)


def log_uniform(rng: random.Random, lo: float, hi: float) -> float:
    return lo * (hi / lo) ** rng.random()


def test_area_exponents_and_correction(kernel, rng):
    assert kernel.tribo_area_exponent(0) == charge.AREA_EXPONENT_IMPACT
    assert kernel.tribo_area_exponent(1) == charge.AREA_EXPONENT_QUASISTATIC
    for _ in range(N):
        real, sim = log_uniform(rng, 1e5, 1e12), log_uniform(rng, 1e4, 1e12)
        p = rng.choice([charge.area_exponent("impact"), charge.area_exponent("quasistatic")])
        want = kernel.tribo_area_correction(real, sim, p)
        assert float(charge.area_correction(real, sim, p)) == pytest.approx(
            want, rel=ONE_ROUNDING, abs=0.0
        )
    assert charge.area_exponent("none") == 0.0
    with pytest.raises(ValueError, match="mode must be one of"):
        charge.area_exponent("hybrid")


def test_gains_transfers_and_equilibrium_bit_for_bit(kernel, rng):
    for _ in range(N):
        k_s = log_uniform(rng, 1e-5, 1.0)
        area = log_uniform(rng, 1e-14, 1e-8)
        gap, xi = log_uniform(rng, 1e-8, 1e-6), rng.uniform(1.0, 2.0)
        a_i, a_j = log_uniform(rng, 1e-9, 1e-5), log_uniform(rng, 1e-9, 1e-5)
        q_i, q_j = rng.uniform(-1e-12, 1e-12), rng.uniform(-1e-12, 1e-12)
        phi_i, phi_j = rng.uniform(4.0, 5.0), rng.uniform(4.0, 5.0)
        dphi = phi_j - phi_i
        assert float(charge.wall_gain(k_s, area, gap, xi, a_i)) == kernel.tribo_wall_gain(
            k_s, area, gap, xi, a_i
        )
        assert float(
            charge.wall_transfer(q_i, a_i, area, k_s, dphi, gap, xi)
        ) == kernel.tribo_wall_transfer(q_i, a_i, area, k_s, dphi, gap, xi)
        assert float(
            charge.equilibrium_charge_density(dphi, gap, xi)
        ) == kernel.tribo_equilibrium_charge_density(dphi, gap, xi)
        assert float(charge.pair_gain(k_s, area, gap, a_i, a_j)) == kernel.tribo_pair_gain(
            k_s, area, gap, a_i, a_j
        )
        dq = float(charge.pair_transfer(q_i, a_i, phi_i, q_j, a_j, phi_j, area, k_s, gap))
        assert dq == kernel.tribo_pair_transfer(q_i, a_i, phi_i, q_j, a_j, phi_j, area, k_s, gap)
        # swapping the spheres negates the transfer exactly, in both
        assert float(charge.pair_transfer(q_j, a_j, phi_j, q_i, a_i, phi_i, area, k_s, gap)) == -dq
        g, cap = log_uniform(rng, 1e-3, 10.0), rng.choice([0.0, -1.0, 0.5, 1.5, 3.0])
        assert float(charge.gain_cap_scale(g, cap)) == kernel.tribo_gain_cap_scale(g, cap)


def test_vectorised_calls_give_the_scalar_values(kernel, rng):
    k_s, gap, xi = 0.02, 130e-9, 2.0
    q = np.array([rng.uniform(-1e-13, 1e-13) for _ in range(50)])
    a_sp = np.array([log_uniform(rng, 1e-9, 1e-6) for _ in range(50)])
    area = np.array([log_uniform(rng, 1e-12, 1e-9) for _ in range(50)])
    dq = charge.wall_transfer(q, a_sp, area, k_s, 0.18, gap, xi)
    g = charge.wall_gain(k_s, area, gap, xi, a_sp)
    scale = charge.gain_cap_scale(g, 0.5)
    for c in range(50):
        assert dq[c] == kernel.tribo_wall_transfer(q[c], a_sp[c], area[c], k_s, 0.18, gap, xi)
        assert scale[c] == kernel.tribo_gain_cap_scale(g[c], 0.5)


def test_rolling_renewal_helpers(kernel, rng):
    vec = ctypes.c_double * 3
    for _ in range(N):
        r, dt = log_uniform(rng, 1e-5, 1e-2), log_uniform(rng, 1e-8, 1e-4)
        dn = [rng.gauss(0.0, 1e-2) for _ in range(3)]
        omega = [rng.gauss(0.0, 100.0) for _ in range(3)]
        n = np.array([rng.gauss(0.0, 1.0) for _ in range(3)])
        n = (n / np.linalg.norm(n)).tolist()
        want = kernel.tribo_surface_travel(r, vec(*dn), dt, vec(*omega), vec(*n))
        got = float(charge.surface_travel(r, dn, dt, omega, n))
        assert got == pytest.approx(want, rel=ONE_ROUNDING, abs=0.0)
        # -n and -dn: bit-identical (both spheres of a pair may use one orientation)
        minus = kernel.tribo_surface_travel(
            r, vec(*[-v for v in dn]), dt, vec(*omega), vec(*[-v for v in n])
        )
        assert minus == want
        f, s = rng.uniform(0.1, 3.0), log_uniform(rng, 1e-14, 1e-8)
        assert float(charge.renewal_length(f, s)) == pytest.approx(
            kernel.tribo_renewal_length(f, s), rel=ONE_ROUNDING, abs=0.0
        )


def test_hertz_helpers_agree(kernel, rng):
    for _ in range(N):
        r1, r2 = log_uniform(rng, 1e-6, 1e-2), log_uniform(rng, 1e-6, 1e-2)
        e1, e2 = log_uniform(rng, 1e5, 1e12), log_uniform(rng, 1e5, 1e12)
        nu1, nu2 = rng.uniform(0.0, 0.49), rng.uniform(0.0, 0.49)
        delta = log_uniform(rng, 1e-10, 1e-5)
        assert hertz.effective_radius(r1, r2) == pytest.approx(
            kernel.tribo_effective_radius(r1, r2), rel=1e-14, abs=0.0
        )
        assert kernel.tribo_effective_radius(r1, r2) == kernel.tribo_effective_radius(r2, r1)
        assert hertz.effective_modulus(e1, nu1, e2, nu2) == kernel.tribo_effective_modulus(
            e1, nu1, e2, nu2
        )
        assert hertz.hertz_contact_area(r1, delta) == pytest.approx(
            kernel.tribo_hertz_area(r1, delta), rel=ONE_ROUNDING, abs=0.0
        )
