"""The single-sphere impact experiment (``tribodem impact``) on the reference engine.

Mirrors :func:`tribodem.impact.run_impacts` (the LIGGGHTS deck ``impact.in.j2``): one
sphere starts 2 δ_max above a flat steel plate (a 10 D square, two triangles) moving
down at the impact speed, no gravity; before each of the N impacts its position,
velocity and spin are reset, and each impact runs (2 δ_max / v + 2 t_c) / dt + 10
steps with dt a fraction of the Rayleigh time. Returns the same per-impact rows.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tribodem.physics import hertz
from tribodem.refdem.builders import plane_wall, sphere_template
from tribodem.refdem.engine import Simulation
from tribodem.refdem.scene import ChargeModel, Material, Scene

__all__ = ["reference_impacts"]


def reference_impacts(
    diameter: float, velocity: float, impacts: int = 1, restitution: float = 1.0, params: Any = None
) -> list[dict[str, float]]:
    """Per impact: ``charge`` [C] after it, ``max_overlap`` [m], ``max_area`` [m²],
    ``wall_collisions``, ``gain`` (largest g so far), ``overshoots``.

    ``params`` is a :class:`tribodem.impact.ImpactParameters` (default: the paper's).
    """
    from tribodem.impact import ImpactParameters

    p = params or ImpactParameters()
    r = 0.5 * diameter
    e_eff = hertz.effective_modulus(
        p.youngs_particle, p.poisson_particle, p.youngs_wall, p.poisson_wall
    )
    tpl = sphere_template(
        r,
        p.density,
        atom_type=1,
        a_sp=p.a_sp if p.a_sp is not None else math.pi * diameter**2,
        work_function=p.work_function_particle,
    )
    overlap = hertz.hertz_max_overlap(tpl.mass, velocity, e_eff, r)
    t_contact = hertz.hertz_contact_time(tpl.mass, velocity, e_eff, r)
    dt = p.timestep_fraction * hertz.rayleigh_time(
        r, p.density, p.youngs_particle, p.poisson_particle
    )
    gap0 = 2.0 * overlap
    steps = math.ceil((gap0 / velocity + 2.0 * t_contact) / dt) + 10
    z0 = np.array([0.0, 0.0, r + gap0])
    v0 = np.array([0.0, 0.0, -velocity])
    youngs_real = {
        1: p.youngs_real_particle or p.youngs_particle,
        2: p.youngs_real_wall or p.youngs_wall,
    }
    model = ChargeModel(
        k_s=p.k_s,
        gap_wall=p.gap_wall,
        gap_particle=p.gap_particle,
        image_factor=p.image_factor,
        gain_cap=0.0 if p.gain_cap == "none" else float(p.gain_cap),
        stiffness_correction=p.stiffness_correction,  # type: ignore[arg-type]
        youngs_real=youngs_real,
    )
    pairs = {(1, 1): restitution, (1, 2): restitution, (2, 2): restitution}
    fric = {(1, 1): p.friction, (1, 2): p.friction, (2, 2): p.friction}
    scene = Scene(
        templates=[tpl],
        body_template=np.array([0]),
        position=z0[None, :],
        quaternion=np.array([[1.0, 0.0, 0.0, 0.0]]),
        velocity=v0[None, :],
        materials={
            1: Material(p.youngs_particle, p.poisson_particle),
            2: Material(p.youngs_wall, p.poisson_wall),
        },
        restitution=pairs,
        friction=fric,
        timestep=dt,
        walls=[plane_wall(5.0 * diameter, work_function=p.work_function_wall)],
        gravity=(0.0, 0.0, 0.0),
        charge=model,
    )
    sim = Simulation(scene, skin=0.5 * r)
    tr = sim.tracker
    assert tr is not None
    rows = []
    for _ in range(impacts):
        sim.set_body_state(0, z0, v0)
        sim.step(steps)
        rows.append(
            {
                "charge": float(tr.q.sum()),
                "max_overlap": float(tr.last_overlap.max()),
                "max_area": float(tr.last_area.max()),
                "wall_collisions": float(tr.total_wall_collisions),
                "gain": tr.gain_max,
                "overshoots": float(tr.n_overshoot),
            }
        )
    return rows
