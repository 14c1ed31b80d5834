"""The C++ fresh-area kernel (liggghts_plugin/src/fresh_area_kernel.h) against the Python
state machine (tribodem.physics.fresh_area) on random contact sequences, via ctypes: the
same episode decisions and states, and fresh areas and charges to one rounding (Python's
``x ** 2`` is libm's pow, which differs from C++'s x * x in the last bit now and then)."""

from __future__ import annotations

import ctypes
import math
import random
import subprocess

import pytest
from plugin_decks import load_capi

from tribodem.physics.fresh_area import (
    A_ANCHOR,
    STATE_SIZE,
    TRAVEL_FOOTPRINT,
    TRAVEL_PATH,
    fresh_area_charge,
    fresh_area_close,
    fresh_area_state,
    fresh_area_step,
)

Vec3 = ctypes.c_double * 3
State = ctypes.c_double * STATE_SIZE
Out = ctypes.c_double * 4


@pytest.fixture(scope="module")
def capi(driver):
    lib = load_capi(driver, "tribo_fresh_area_capi")
    d, p = ctypes.c_double, ctypes.POINTER(ctypes.c_double)
    lib.tribo_fresh_area_step.argtypes = [p, d, d, d, p, p, d, ctypes.c_int, p]
    lib.tribo_fresh_area_close.argtypes = [p]
    lib.tribo_fresh_area_charge.argtypes = [d, d, d, d, d]
    lib.tribo_fresh_area_charge.restype = d
    lib.tribo_quat_integrate.argtypes = [p, p, d]
    lib.tribo_body_point.argtypes = [p, d, p, p]
    return lib


@pytest.mark.parametrize("rule", [TRAVEL_PATH, TRAVEL_FOOTPRINT], ids=["path", "footprint"])
def test_random_contact_sequences_match_python(capi, rule):
    """Both travel rules (docs/model.md#travel-at-the-footprints-resolution); the footprint
    run adds jumps of up to 3 contact radii so that the anchor moves often."""
    rng = random.Random(20151)
    r = 1e-4
    episodes = jumps = 0
    for trial in range(40):
        py = fresh_area_state()
        cc = State(*py)
        partners = [0, 3, 5]
        point = [0.0, 0.0, -r]
        for _ in range(300):
            if rng.random() < 0.15:
                fresh_area_close(py)
                capi.tribo_fresh_area_close(cc)
                continue
            partner = rng.choice(partners) if rng.random() < 0.1 else partners[trial % 3]
            area = rng.choice([0.0, rng.uniform(0.0, 4e-10)])
            radius = math.sqrt(area / math.pi) * rng.uniform(0.8, 1.2)
            point = [c + rng.gauss(0.0, 3e-7) for c in point]
            if rule == TRAVEL_FOOTPRINT and rng.random() < 0.2:
                point = [c + rng.uniform(-3.0, 3.0) * radius for c in point]
            wall = partner == 0
            other = None if wall else [rng.uniform(-r, r) for _ in range(3)]
            dv = rng.uniform(-0.3, 0.3)
            anchor_a = py[A_ANCHOR]
            step = fresh_area_step(py, partner, area, radius, point, other, dv, rule)
            jumps += (not step.new_episode) and py[A_ANCHOR] != anchor_a
            out = Out()
            capi.tribo_fresh_area_step(
                cc,
                float(partner),
                area,
                radius,
                Vec3(*point),
                None if wall else Vec3(*other),
                dv,
                rule,
                out,
            )
            assert (out[0], out[2], bool(out[3])) == (step.grow, step.dv_run, step.new_episode)
            assert out[1] == pytest.approx(step.travel, rel=1e-15, abs=0.0)
            assert list(cc) == py  # S_max, points, dV_run, flags: exact copies
            k_s = 0.02
            assert capi.tribo_fresh_area_charge(k_s, out[0], out[1], out[2], dv) == pytest.approx(
                fresh_area_charge(k_s, step, dv), rel=1e-14, abs=1e-300
            )
            episodes += step.new_episode
    assert episodes > 40  # new episodes (other partner, far re-contacts) did happen
    if rule == TRAVEL_FOOTPRINT:
        assert jumps > 100  # the anchor moved within episodes


def test_quaternion_rolls_the_body_point_by_omega_dt(capi):
    """One step of q <- normalize(q + dt/2 (0, w) q) turns the body-frame point of a fixed
    space-frame normal by |w x n| dt (to first order), here w = 1e4 rad/s about y."""
    q = (ctypes.c_double * 4)(1.0, 0.0, 0.0, 0.0)
    n, p0, p1 = Vec3(0.0, 0.0, -1.0), Vec3(), Vec3()
    r, dt, w = 1e-4, 1e-7, 1e4
    capi.tribo_body_point(q, r, n, p0)
    capi.tribo_quat_integrate(q, Vec3(0.0, w, 0.0), dt)
    capi.tribo_body_point(q, r, n, p1)
    moved = math.dist(p0, p1)
    assert math.sqrt(sum(v * v for v in q)) == pytest.approx(1.0, abs=1e-15)
    assert moved == pytest.approx(r * w * dt, rel=1e-6, abs=0.0)
    # body frame: the point moves against the rotation (+x for a spin about +y, n = -z)
    assert p1[0] > 0.0


def test_fresh_area_kernel_unit_test(driver):
    """The C++ unit test of fresh_area_kernel.h built next to the driver (closed forms:
    one impact = S_m and Eq. 4, chatter adds nothing, rolling = S_0 + 2 a L)."""
    exe = driver.parent / "test_fresh_area_kernel"
    if not exe.is_file():
        pytest.skip(f"{exe} is not built (cmake --build of liggghts_plugin builds it)")
    proc = subprocess.run([str(exe)], capture_output=True, text=True, check=False)
    print(proc.stdout)
    assert proc.returncode == 0
    assert "0 failure(s)" in proc.stdout
