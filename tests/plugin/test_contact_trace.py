"""One event trace, two engines: the collision law's contact state machine of fix tribocharge
(liggghts_plugin/src/contact_state.h, through the ctypes shim
liggghts_plugin/tests/contact_state_capi.cpp) and the reference DEM's ChargeTracker
(tribodem.refdem.charging) replay tests/data/contact_trace.json and give its transfers: the
charge of every sphere and mesh after every step and the counters, to rounding (rel 1e-12).
The expected values are derived by hand (tests/data/make_contact_trace.py: the transfers
listed from the rules, each Eq. 4 of docs/model.md), not recorded from either engine."""

from __future__ import annotations

import ctypes
import json
from pathlib import Path

import numpy as np
import pytest
from plugin_decks import load_capi

from tribodem.refdem.charging import ChargeTracker
from tribodem.refdem.scene import ChargeModel

TRACE = Path(__file__).parents[1] / "data" / "contact_trace.json"
CASES = json.loads(TRACE.read_text())["cases"]
REL = 1e-12


@pytest.fixture(scope="module")
def shim(driver):
    lib = load_capi(driver, "tribo_contact_state_capi")
    p, i = ctypes.POINTER(ctypes.c_double), ctypes.c_int
    lib.tribo_contact_replay.argtypes = [p, i, p, i, p, p, p, i, ctypes.POINTER(i), p, p, p, p, p]
    lib.tribo_contact_replay.restype = i
    return lib


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def _normal(n: list[float] | None) -> list[float]:
    return [0.0, 0.0, 0.0] if n is None else n


def replay_header(lib, case: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    law = case["law"]
    hybrid = law["stiffness_correction"] == "hybrid"
    head = [law[k] for k in ("k_s", "gap_wall", "gap_particle", "image_factor", "gain_cap")]
    lawv = np.array([*head, law["rolling_renewal"], law["dt"], 1.0 if hybrid else 0.0])
    sph = np.array([[s["a_sp"], s["phi"], s["radius"], s["q0"]] for s in case["spheres"]])
    phi_w = np.array(case["wall_phi"], dtype=float)
    pf = np.array(case["pair_factors"], dtype=float)
    wf = np.array(case["wall_factors"], dtype=float)
    records, counts_per_step = [], []
    for st in case["steps"]:
        rows = [
            [0.0, p["i"], p["j"], p["area"], p["normal"] is not None, *_normal(p["normal"])]
            for p in st["pairs"]
        ]
        rows += [
            [1.0, w["sphere"], w["mesh"], w["area"], w["normal"] is not None, *_normal(w["normal"])]
            for w in st["walls"]
        ]
        records += rows
        counts_per_step.append(len(rows))
    rec = np.array(records, dtype=float)
    ncontact = (ctypes.c_int * len(counts_per_step))(*counts_per_step)
    omega = np.array(case["omega"], dtype=float)
    ns, nm, nstep = sph.shape[0], phi_w.shape[0], len(case["steps"])
    q, wq, counts = np.zeros((nstep, ns)), np.zeros((nstep, nm)), np.zeros(6)
    rc = lib.tribo_contact_replay(
        _ptr(lawv), ns, _ptr(sph), nm, _ptr(phi_w), _ptr(pf), _ptr(wf), nstep, ncontact,
        _ptr(rec), _ptr(omega), _ptr(q), _ptr(wq), _ptr(counts),
    )  # fmt: skip
    assert rc == 0
    names = ("wall_collisions", "pair_collisions", "wall_renewals", "pair_renewals")
    out = {k: counts[n] for n, k in enumerate(names)}
    out.update(gain_max=counts[4], n_overshoot=counts[5])
    return q, wq, out


def replay_tracker(case: dict) -> tuple[np.ndarray, np.ndarray, dict]:
    law = case["law"]
    model = ChargeModel(
        k_s=law["k_s"],
        gap_wall=law["gap_wall"],
        gap_particle=law["gap_particle"],
        image_factor=law["image_factor"],
        gain_cap=law["gain_cap"],
        stiffness_correction=law["stiffness_correction"],
        rolling_renewal=law["rolling_renewal"],
    )
    sp = case["spheres"]
    ns, nm = len(sp), len(case["wall_phi"])
    a_sp = np.array([s["a_sp"] for s in sp])
    phi = np.array([s["phi"] for s in sp])
    radius = np.array([s["radius"] for s in sp])
    q0 = np.array([s["q0"] for s in sp])
    tr = ChargeTracker(model, a_sp, phi, np.array(case["wall_phi"]), q0, law["dt"])
    ci, cj = (a.ravel() for a in np.triu_indices(ns, 1))  # every pair a candidate, keys sorted
    tr.remap_pairs(ci * ns + cj)
    pf, wf = np.array(case["pair_factors"]), np.array(case["wall_factors"])
    hybrid = law["stiffness_correction"] == "hybrid"
    pair_hyb = (pf[ci, cj, 0], pf[ci, cj, 1]) if hybrid else None
    renew = law["rolling_renewal"] > 0.0
    q_steps, wall_steps = [], []
    for k, st in enumerate(case["steps"]):
        omega = np.array(case["omega"][k])
        tr.begin_step()
        area, normal = np.zeros(ci.size), np.zeros((ci.size, 3))
        touch = np.zeros(ci.size, dtype=bool)
        for p in st["pairs"]:
            i, j = min(p["i"], p["j"]), max(p["i"], p["j"])
            c = int(np.flatnonzero((ci == i) & (cj == j))[0])
            touch[c], area[c] = True, p["area"]
            sign = 1.0 if p["i"] < p["j"] else -1.0  # the tracker's normal: from ci to cj
            normal[c] = sign * np.array(_normal(p["normal"]))
        idx = np.flatnonzero(touch)
        if renew:
            a, b = ci[idx], cj[idx]
            tr.pairs(ci, cj, touch, idx, area[idx], normal[idx], omega[a], omega[b],
                     radius[a], radius[b], factors=pair_hyb)  # fmt: skip
        else:
            tr.pairs(ci, cj, touch, idx, area[idx], factors=pair_hyb)
        for m in range(nm):
            ws = sorted((w for w in st["walls"] if w["mesh"] == m), key=lambda w: w["sphere"])
            s = np.array([w["sphere"] for w in ws], dtype=np.int64)
            s_area = np.array([w["area"] for w in ws])
            wall_hyb = (wf[:, m, 0], wf[:, m, 1]) if hybrid else None
            if renew:
                n = np.array([_normal(w["normal"]) for w in ws]).reshape(-1, 3)
                tr.walls(m, s, s_area, np.zeros(s.size), n, omega[s], radius[s], wall_hyb)
            else:
                tr.walls(m, s, s_area, np.zeros(s.size), factors=wall_hyb)
        tr.end_step()
        q_steps.append(tr.q.copy())
        wall_steps.append(tr.wall_charge.copy())
    counts = {
        "wall_collisions": tr.total_wall_collisions,
        "pair_collisions": tr.total_pair_collisions,
        "wall_renewals": tr.total_wall_renewals,
        "pair_renewals": tr.total_pair_renewals,
        "gain_max": tr.gain_max,
        "n_overshoot": tr.n_overshoot,
    }
    return np.array(q_steps), np.array(wall_steps), counts


def _check(case: dict, q: np.ndarray, wq: np.ndarray, counts: dict) -> None:
    exp = case["expected"]
    assert q == pytest.approx(np.array(exp["q"]), rel=REL, abs=0.0)
    assert wq == pytest.approx(np.array(exp["wall_charge"]), rel=REL, abs=0.0)
    assert counts == pytest.approx(exp["counts"], rel=REL, abs=0.0)


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_contact_state_header_replays_the_trace(shim, case):
    _check(case, *replay_header(shim, case))


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_charge_tracker_replays_the_trace(case):
    _check(case, *replay_tracker(case))


def test_trace_exercises_every_rule():
    """The trace holds renewals of walls and pairs, capped and overshooting gains, hybrid
    transfers, and a step with several transfers of one sphere."""
    by = {c["name"]: c["expected"]["counts"] for c in CASES}
    assert by["renewal"]["wall_renewals"] == 3 and by["renewal"]["pair_renewals"] == 2
    assert by["hybrid"]["wall_renewals"] == 2 and by["hybrid"]["pair_renewals"] == 1
    assert by["gain_cap"]["n_overshoot"] == 4 and by["gain_cap"]["gain_max"] > 1.5
    for c in CASES:
        ev = [(e["step"], e["a"]) for e in c["expected"]["transfers"]]
        assert len(ev) == len(set(ev)) or c["name"] in ("collision", "gain_cap")
    same_step = [(e["step"], e["a"]) for e in CASES[0]["expected"]["transfers"] if e["step"] == 4]
    assert same_step == [(4, 1), (4, 1)]
