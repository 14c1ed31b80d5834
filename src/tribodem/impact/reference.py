"""The impact experiment on the reference engine (:mod:`tribodem.refdem`).

Runs the same :class:`~tribodem.impact.plan.ImpactPlan` as the LIGGGHTS deck
``impact.in.j2``: a one-sphere body above a flat plate (a square of two triangles), no
gravity, position, velocity and spin reset before each impact, ``plan.steps`` steps per
impact. Returns the same per-impact rows (:data:`tribodem.impact.plan.ROW_KEYS`).
"""

from __future__ import annotations

import numpy as np

from tribodem.impact.plan import ImpactPlan
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.engine import Simulation
from tribodem.refdem.scene import ChargeModel, Material, Scene

__all__ = ["impact_scene", "run_reference"]


def impact_scene(plan: ImpactPlan) -> Scene:
    """The reference scene of ``plan``: sphere type 1 at ``z0`` moving at −v, plate type 2."""
    p = plan.params
    tpl = sphere_template(
        plan.radius,
        p.density,
        atom_type=1,
        a_sp=plan.a_sp,
        work_function=p.work_function_particle,
    )
    real_particle, real_wall = p.youngs_real
    model = ChargeModel(
        k_s=p.k_s,
        gap_wall=p.gap_wall,
        gap_particle=p.gap_particle,
        image_factor=p.image_factor,
        gain_cap=0.0 if p.gain_cap == "none" else float(p.gain_cap),
        stiffness_correction=p.stiffness_correction,
        youngs_real={1: real_particle, 2: real_wall},
    )
    pairs = [(1, 1), (1, 2), (2, 2)]
    return Scene(
        templates=[tpl],
        body_template=np.array([0]),
        position=np.array([[0.0, 0.0, plan.z0]]),
        quaternion=np.array([[1.0, 0.0, 0.0, 0.0]]),
        velocity=np.array([[0.0, 0.0, -plan.velocity]]),
        materials={
            1: Material(p.youngs_particle, p.poisson_particle),
            2: Material(p.youngs_wall, p.poisson_wall),
        },
        restitution={pair: plan.restitution for pair in pairs},
        friction={pair: p.friction for pair in pairs},
        timestep=plan.timestep,
        walls=[plane_wall(plan.plate_half, work_function=p.work_function_wall)],
        gravity=(0.0, 0.0, 0.0),
        charge=model,
    )


def run_reference(plan: ImpactPlan) -> list[dict[str, float]]:
    """Run ``plan`` on the reference engine; one row per impact (``ROW_KEYS``)."""
    sim = Simulation(impact_scene(plan), skin=plan.skin)
    tr = sim.tracker
    if tr is None:  # a Scene with a ChargeModel always has a tracker
        raise AssertionError("reference impact scene has no charge tracker")
    z0 = np.array([0.0, 0.0, plan.z0])
    v0 = np.array([0.0, 0.0, -plan.velocity])
    rows = []
    for _ in range(plan.impacts):
        sim.set_body_state(0, z0, v0)
        sim.step(plan.steps)
        rows.append(
            {
                "charge": float(tr.q.sum()),
                "max_overlap": float(tr.last_overlap.max()),
                "max_area": float(tr.last_area.max()),
                "wall_collisions": float(tr.total_wall_collisions),
                "gain": float(tr.gain_max),
                "overshoots": float(tr.n_overshoot),
            }
        )
    return rows
