"""Write ``tests/data/contact_trace.json``: the event trace of the collision law's contact
state machine that both engines replay (``tests/plugin/test_contact_trace.py``: the fix's
``liggghts_plugin/src/contact_state.h`` through a ctypes shim, and the reference DEM's
``tribodem.refdem.charging.ChargeTracker``).

Contacts in: per step the touching pairs and sphere-mesh contacts with their areas S [m²]
and unit normals (or none), per sphere its angular velocity. Transfers out: the charge of
every sphere and mesh after every step and the counters. The expected values do not come
from either engine: the transfers (which step, which S_m) are listed by hand below from the
rules of docs/fix_tribocharge.md (largest area until separation; rolling renewal at L >= F 2a
with travel R |dn - dt ω × n|, set up so that L grows by 0.8 · 2a per step; hybrid factors),
and each moves Eq. 4 of docs/model.md, Δq = k_s S_m ΔV, with the charges of the start of its
step, evaluated here in plain floats. Run ``python tests/data/make_contact_trace.py`` to
rewrite the file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

EPS0 = 8.8541878128e-12  # vacuum permittivity [F/m], CODATA 2018
S = 1e-10  # area unit of the plain cases [m²]
SR = math.pi * 1e-10  # area of contact radius a = 1e-5 m [m²]: 2a = 2e-5 m
DT = 1e-6  # timestep [s]
W = 8e4  # spin [rad/s]: R dt W = 0.8 · 2a for R = 1e-4 m
THETA = 2.0 * math.asin(0.02)  # pair normal turn per step: R_2 |dn| = 2e-4 · 0.04 = 0.8 · 2a


class Case:
    """One scenario: law, spheres, meshes, contacts per step, and the hand-listed transfers."""

    def __init__(
        self,
        name: str,
        what: str,
        nstep: int,
        spheres: list[dict],
        walls: list[float],
        **law: float | str,
    ) -> None:
        self.name, self.what, self.nstep = name, what, nstep
        self.law = {
            "k_s": 1e-3,
            "gap_wall": 130e-9,
            "gap_particle": 260e-9,
            "image_factor": 2.0,
            "gain_cap": 0.0,
            "rolling_renewal": 0.0,
            "dt": DT,
            "stiffness_correction": "none",
        }
        self.law.update(law)
        self.spheres, self.walls = spheres, walls
        n = len(spheres)
        self.steps: list[dict] = [{"pairs": [], "walls": []} for _ in range(nstep)]
        self.omega = [[[0.0, 0.0, 0.0] for _ in range(n)] for _ in range(nstep)]
        self.wall_factors = [[[1.0, 1.0] for _ in walls] for _ in range(n)]
        self.pair_factors = [[[1.0, 1.0] for _ in range(n)] for _ in range(n)]
        self.events: list[dict] = []

    def pair(self, i: int, j: int, areas: dict[int, float], normals=None) -> None:
        """Pair (i, j) touching at the steps of ``areas``; normal from i to j (None: none)."""
        for k, a in areas.items():
            n = None if normals is None else normals(k)
            self.steps[k]["pairs"].append({"i": i, "j": j, "area": a, "normal": n})

    def wall(self, s: int, m: int, areas: dict[int, float], normals=None) -> None:
        for k, a in areas.items():
            n = None if normals is None else normals(k)
            self.steps[k]["walls"].append({"sphere": s, "mesh": m, "area": a, "normal": n})

    def spin(self, s: int, w: list[float]) -> None:
        for k in range(self.nstep):
            self.omega[k][s] = list(w)

    def expect(
        self, step: int, kind: str, a: int, b: int, s_m: float, renewal: bool, why: str
    ) -> None:
        """A transfer at ``step``: wall (sphere a, mesh b) or pair (a, b) with S_m [m²]."""
        self.events.append(
            {"step": step, "kind": kind, "a": a, "b": b, "s_m": s_m, "renewal": renewal, "why": why}
        )

    # ---------------------------------------------------------------- Eq. 4, by hand
    def expected(self) -> dict:
        law, sp = self.law, self.spheres
        k_s, cap = law["k_s"], law["gain_cap"]
        q = [s["q0"] for s in sp]
        wall_q = [0.0 for _ in self.walls]
        q_steps, wall_steps = [], []
        counts = {
            "wall_collisions": 0,
            "pair_collisions": 0,
            "wall_renewals": 0,
            "pair_renewals": 0,
            "gain_max": 0.0,
            "n_overshoot": 0,
        }
        for step in range(self.nstep):
            q0 = list(q)  # every transfer of the step uses the charges of its start
            for ev in (e for e in self.events if e["step"] == step):
                a, b, s_m = ev["a"], ev["b"], ev["s_m"]
                if ev["kind"] == "wall":
                    z, xi, area_a = law["gap_wall"], law["image_factor"], sp[a]["a_sp"]
                    g = k_s * s_m * xi * z / (EPS0 * area_a)
                    dv = (self.walls[b] - sp[a]["phi"]) - xi * z / EPS0 * (q0[a] / area_a)
                    dq = k_s * s_m * dv * (cap / g if 0.0 < cap < g else 1.0)
                    q[a] += dq
                    wall_q[b] -= dq
                    counts["wall_collisions"] += 1
                    counts["wall_renewals"] += ev["renewal"]
                else:
                    z = law["gap_particle"]
                    ai, aj = sp[a]["a_sp"], sp[b]["a_sp"]
                    g = k_s * s_m * z * (1.0 / ai + 1.0 / aj) / EPS0
                    dv = (sp[b]["phi"] - sp[a]["phi"]) - z / EPS0 * (q0[a] / ai - q0[b] / aj)
                    dq = k_s * s_m * dv * (cap / g if 0.0 < cap < g else 1.0)
                    q[a] += dq
                    q[b] -= dq
                    counts["pair_collisions"] += 1
                    counts["pair_renewals"] += ev["renewal"]
                counts["gain_max"] = max(counts["gain_max"], g)
                counts["n_overshoot"] += g > 1.0
            q_steps.append(list(q))
            wall_steps.append(list(wall_q))
        return {"q": q_steps, "wall_charge": wall_steps, "counts": counts, "transfers": self.events}

    def to_json(self) -> dict:
        return {
            "name": self.name,
            "what": self.what,
            "law": self.law,
            "spheres": self.spheres,
            "wall_phi": self.walls,
            "wall_factors": self.wall_factors,
            "pair_factors": self.pair_factors,
            "steps": self.steps,
            "omega": self.omega,
            "expected": self.expected(),
        }


def sphere(a_sp: float, phi: float, q0: float = 0.0, radius: float = 1e-4) -> dict:
    return {"a_sp": a_sp, "phi": phi, "q0": q0, "radius": radius}


def fixed(n: list[float]):
    return lambda k: list(n)


def turning(k: int) -> list[float]:
    """Pair normal turning by THETA per step about y [-]."""
    return [math.sin(k * THETA), 0.0, math.cos(k * THETA)]


def collision() -> Case:
    c = Case(
        "collision",
        "F = 0: the largest area until separation, one transfer then; transfers of one step "
        "with the charges of its start; a sphere with three partners at once; re-contact",
        10,
        [
            sphere(4.5e-8, 4.52),
            sphere(4.0e-8, 4.60, 1e-15),
            sphere(5.0e-8, 4.45, -2e-15),
            sphere(4.5e-8, 4.52),
            sphere(3.0e-8, 4.50, 5e-16),
            sphere(6.0e-8, 4.55),
            sphere(4.0e-8, 4.48),
        ],
        [4.70, 4.30],
    )
    c.wall(0, 0, {0: 1 * S, 1: 3 * S, 2: 2 * S, 5: 2 * S, 6: 1.5 * S})
    c.expect(3, "wall", 0, 0, 3 * S, False, "first separation: the largest of 1, 3, 2 S")
    c.expect(7, "wall", 0, 0, 2 * S, False, "second collision, charge of the first")
    c.pair(1, 2, {1: 2 * S, 2: 4 * S, 3: 1 * S, 6: 1 * S, 7: 0.5 * S})
    c.wall(1, 1, {2: 2.5 * S, 3: 2 * S})
    c.expect(4, "pair", 1, 2, 4 * S, False, "pair separation, same step as the wall's")
    c.expect(4, "wall", 1, 1, 2.5 * S, False, "uses q_1 of the start of step 4")
    c.expect(8, "pair", 1, 2, 1 * S, False, "re-contact: a new collision")
    c.pair(3, 4, {0: S, 1: S, 2: S, 3: 2 * S, 4: S, 5: S})
    c.pair(5, 3, {0: 3 * S, 1: 1 * S})  # listed as (5, 3): the order of a pair is irrelevant
    c.pair(3, 6, {k: 1.5 * S for k in range(1, 7)})
    c.wall(3, 0, {4: S, 5: 2 * S, 6: 3 * S, 7: 2 * S, 8: S})
    c.expect(2, "pair", 3, 5, 3 * S, False, "the middle one of three partners ends first")
    c.expect(6, "pair", 3, 4, 2 * S, False, "")
    c.expect(7, "pair", 3, 6, 1.5 * S, False, "")
    c.expect(9, "wall", 3, 0, 3 * S, False, "")
    return c


def gain_cap() -> Case:
    c = Case(
        "gain_cap",
        "gain cap 1.5: g > cap scaled by cap/g, transfers with g > 1 counted (a pair once)",
        6,
        [sphere(4.5e-8, 4.52), sphere(4.5e-8, 4.52), sphere(4.5e-8, 4.60)],
        [4.70],
        k_s=1e-2,
        gain_cap=1.5,
    )
    c.wall(0, 0, {0: 3 * S, 1: 2 * S})
    c.expect(2, "wall", 0, 0, 3 * S, False, "g = 1.96: capped, counted")
    c.wall(1, 0, {0: 1 * S})
    c.expect(1, "wall", 1, 0, 1 * S, False, "g = 0.65")
    c.pair(1, 2, {2: 4 * S, 3: 1 * S})
    c.wall(2, 0, {3: 2 * S})
    c.expect(4, "pair", 1, 2, 4 * S, False, "g = 5.2: capped, counted once")
    c.expect(4, "wall", 2, 0, 2 * S, False, "same step as the pair: q_2 of its start")
    c.pair(0, 2, {4: 1 * S})
    c.expect(5, "pair", 0, 2, 1 * S, False, "g = 1.3: not capped, counted once")
    return c


def renewal() -> Case:
    c = Case(
        "renewal",
        "rolling renewal F = 1: L grows by 0.8 (2a) per step (wall: R dt |w x n|; pair: "
        "R_2 |dn| of a turning normal, the larger sphere), renewal at L >= 2a with the S_m so "
        "far, then S_m = S; a step without a normal keeps L; no normal at first: L starts at "
        "the first step with one",
        11,
        [
            sphere(4.5e-8, 4.52),
            sphere(4.5e-8, 4.60),
            sphere(4.5e-8, 4.45, 0.0, 2e-4),
            sphere(4.5e-8, 4.52, 1e-15),
        ],
        [4.70, 4.30],
        rolling_renewal=1.0,
    )
    c.spin(0, [W, 0.0, 0.0])
    c.spin(3, [0.0, 0.0, W])
    areas = {0: SR, 1: 1.2 * SR, 2: SR, 3: SR, 4: SR, 5: 1.1 * SR, 6: SR, 7: SR, 8: SR}
    areas[9] = 0.9 * SR
    down = [0.0, 0.0, -1.0]
    c.wall(0, 0, areas, lambda k: None if k == 8 else down)
    c.expect(3, "wall", 0, 0, 1.2 * SR, True, "L = 0, 0.8, 1.6, 2.4 (2a): renewal")
    c.expect(6, "wall", 0, 0, 1.1 * SR, True, "S_m restarted at S of step 3")
    c.expect(10, "wall", 0, 0, SR, False, "step 8 without a normal: L = 1.6 at step 9")
    c.wall(1, 0, {0: 2 * SR, 1: SR}, fixed(down))  # ω = 0, fixed n: no travel
    c.expect(2, "wall", 1, 0, 2 * SR, False, "no rolling: a plain collision")
    pair_areas = {2: SR, 3: SR, 4: 1.3 * SR, 5: SR, 6: SR, 7: 1.05 * SR, 8: SR}
    c.pair(1, 2, {k: a for k, a in pair_areas.items() if k % 2 == 0}, turning)
    c.pair(
        2,
        1,
        {k: a for k, a in pair_areas.items() if k % 2 == 1},
        lambda k: [-v for v in turning(k)],
    )  # listed from 2 to 1 on odd steps
    c.expect(5, "pair", 1, 2, 1.3 * SR, True, "first step stores n; renewal at step 5")
    c.expect(8, "pair", 1, 2, 1.05 * SR, True, "")
    c.expect(9, "pair", 1, 2, SR, False, "S_m = S of the renewal step 8")
    side = [1.0, 0.0, 0.0]
    c.wall(3, 1, {k: SR for k in range(7)}, lambda k: None if k < 2 else side)
    c.expect(5, "wall", 3, 1, SR, True, "steps 0, 1 without a normal: L from step 2")
    c.expect(7, "wall", 3, 1, SR, False, "")
    return c


def hybrid() -> Case:
    c = Case(
        "hybrid",
        "stiffness_correction hybrid, F = 1: S_m uncorrected, the renewal length from S f_qs, "
        "a segment that touched a renewal transfers S_m f_qs, a plain collision S_m f_imp (also "
        "the next collision after a renewed one)",
        12,
        [
            sphere(4.5e-8, 4.52),
            sphere(4.0e-8, 4.60),
            sphere(4.5e-8, 4.45, 0.0, 2e-4),
            sphere(5.0e-8, 4.50, -1e-15),
        ],
        [4.70],
        rolling_renewal=1.0,
        stiffness_correction="hybrid",
    )
    c.wall_factors = [[[0.3, 0.1]], [[0.25, 0.05]], [[0.5, 0.2]], [[0.5, 0.2]]]
    c.pair_factors = [[[0.6, 0.3] for _ in range(4)] for _ in range(4)]
    c.pair_factors[2][3] = c.pair_factors[3][2] = [0.4, 0.2]
    c.spin(0, [W, 0.0, 0.0])
    down = [0.0, 0.0, -1.0]
    a10, a12, a11, a3, a2 = 10 * SR, 12 * SR, 11 * SR, 3 * SR, 2 * SR
    areas = {0: a10, 1: a12, 2: a10, 3: a10, 4: a10, 5: a11, 6: a10, 7: a10, 9: a3, 10: a2}
    c.wall(0, 0, areas, fixed(down))
    c.expect(3, "wall", 0, 0, a12 * 0.1, True, "S f_qs = S_r: renewal at L = 2.4 a")
    c.expect(6, "wall", 0, 0, a11 * 0.1, True, "")
    c.expect(8, "wall", 0, 0, a10 * 0.1, False, "renewed before: quasi-static")
    c.expect(11, "wall", 0, 0, a3 * 0.3, False, "a new, plain collision: impact")
    c.wall(1, 0, {0: 2 * SR, 1: 5 * SR, 2: SR}, fixed(down))
    c.expect(3, "wall", 1, 0, 5 * SR * 0.25, False, "plain collision: impact")
    p5, p6 = 5 * SR, 6 * SR
    c.pair(2, 3, {1: p5, 2: p6, 3: p5, 4: p5, 5: p5}, turning)
    c.expect(4, "pair", 2, 3, p6 * 0.2, True, "")
    c.expect(6, "pair", 2, 3, p5 * 0.2, False, "renewed before: quasi-static")
    c.pair(1, 3, {7: 2 * SR, 8: 3 * SR}, fixed([1.0, 0.0, 0.0]))
    c.expect(9, "pair", 1, 3, 3 * SR * 0.6, False, "plain pair collision: impact")
    return c


def main() -> None:
    cases = [collision(), gain_cap(), renewal(), hybrid()]
    doc = {
        "about": (
            "Event trace of the collision law's contact state machine (docs/fix_tribocharge.md), "
            "replayed by liggghts_plugin/src/contact_state.h and tribodem.refdem.charging."
            "ChargeTracker in tests/plugin/test_contact_trace.py; written by "
            "tests/data/make_contact_trace.py (expected: hand-listed transfers, Eq. 4 of "
            "docs/model.md). Units si; pair normals from i to j, wall normals from the sphere "
            "towards the wall, null: undefined; factors [impact, quasi-static] (hybrid only)."
        ),
        "cases": [c.to_json() for c in cases],
    }
    out = Path(__file__).with_name("contact_trace.json")
    out.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
