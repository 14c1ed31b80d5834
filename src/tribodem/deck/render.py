"""Render the drum deck ``templates/drum.j2`` from a :class:`~tribodem.case.ResolvedCase`.

All arithmetic and unit handling happen here; the template only substitutes. Every
number passes through :func:`num` (the template's ``num`` filter): floats in
shortest round-trip form (``repr``), integers as integers, sequences space-separated.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import jinja2
import numpy as np

from tribodem import __version__
from tribodem.case.resolve import ResolvedCase
from tribodem.constants import GRAVITY
from tribodem.deck.box import BOX_MARGIN, SKIN_FACTOR, deck_box, deck_skin
from tribodem.deck.grid import bed_model, deck_grids, parse_processors
from tribodem.resources import templates_dir
from tribodem.run_layout import (
    BED_COLUMNS,
    BED_DUMP,
    DECK_NAME,
    DRUM_STL,
    DUMP_COLUMNS,
    LOG_NAME,
    wall_meshes,
)
from tribodem.spheretree.export import inertia6
from tribodem.tribo_columns import drum_thermo_keywords

__all__ = [
    "BOX_MARGIN",  # BOX_MARGIN, SKIN_FACTOR: tribodem.deck.box's, re-exported (old home)
    "DECK_NAME",
    "SKIN_FACTOR",
    "TEMPLATE_DIR",
    "a_sp_radius_tables",
    "contact_radii",
    "deck_context",
    "num",
    "prime_seeds",
    "render_deck",
]

TEMPLATE_DIR = templates_dir()
"""Deck templates shipped in the package (the top-level ``templates/``)."""
NTRY = 100000
"""Monte-Carlo samples of ``particletemplate/multisphere`` (bounding volume only: mass and
inertia are given)."""
INSERT_MAX_TIME = 0.5
"""Insertion gives up (deck error) after this simulated time [s]."""
HARD_MODULUS = 1e9
"""Largest Young's modulus LIGGGHTS accepts in SI units without ``hard_particles yes`` [Pa]."""
SOFT_MODULUS = 5e6
"""Smallest Young's modulus LIGGGHTS accepts in SI units without ``soft_particles yes`` [Pa]."""
DRUM_ORIGIN = (0, 0, 0)
"""A point of the drum's axis [m] (``mesh.drum.make_drum``: a cylinder about x)."""
DRUM_AXIS = (1, 0, 0)
"""The drum's axis of rotation (positive omega: counter-clockwise about +x)."""


def num(value: Any) -> str:
    """Format a number (or a sequence of numbers) for a LIGGGHTS deck."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"num: expected a number, got the string {value!r}")
    if isinstance(value, (Sequence, np.ndarray)):
        return " ".join(num(v) for v in value)
    if isinstance(value, (bool, np.bool_)):
        raise TypeError("num: booleans are not deck numbers")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"num: {x} cannot go into a deck")
    return repr(x)


def prime_seeds(seed: int, count: int) -> list[int]:
    """``count`` distinct primes > 10000 derived from ``seed`` (LIGGGHTS wants prime seeds)."""
    out: list[int] = []
    n = 10007 + 7919 * (seed % 100000)
    while len(out) < count:
        n += 1
        if n > 2 and all(n % p for p in range(2, math.isqrt(n) + 1)):
            out.append(n)
    return out


def _pair_matrix(values: Sequence[float], wall: float) -> list[float]:
    """Row-major n×n table over the kinds and the drum (last type): the mean of two kinds
    [choice: the paper gives no mixed-kind values], ``wall`` for any pair with the drum."""
    n = len(values) + 1
    return [
        wall if n - 1 in (a, b) else 0.5 * (values[a] + values[b])
        for a in range(n)
        for b in range(n)
    ]


def a_sp_radius_tables(res: ResolvedCase) -> list[dict[str, Any]]:
    """The ``a_sp_radius T n r_1 A_1 ... r_n A_n`` tables of fix tribocharge, one per particle
    atom type T, under ``[charge] area_share = "exposed"`` (else none: the fix uses ``a_sp``).

    Radii [m] are the spheres' own doubles (as the spheres file and
    ``particletemplate/sphere`` write them, ``repr``), one per group of radii within 1e-9;
    A [m²] the merged share :meth:`KindGeometry.a_sp_spheres` gives those spheres
    (docs/model.md#area-share-of-a-primary-sphere).
    """
    if res.case.charge.area_share != "exposed":
        return []
    from tribodem.physics.area_share import radius_table

    out = []
    for k in res.kinds:
        g = k.geometry
        table = radius_table(g.spheres[:, 3], g.a_sp_spheres("exposed"))
        out.append(
            {
                "atom_type": k.atom_type,
                "count": len(table),
                "table": [v for pair in table for v in pair],
            }
        )
    return out


def contact_radii(res: ResolvedCase) -> list[float]:
    """``fix tribocharge contact_radius ρ_1 ... ρ_T`` [m], one per atom type (the drum's 0:
    no sphere has it), under ``[charge] contact_radius = "particle"``: each kind's D_v/2
    (:meth:`KindGeometry.contact_radius`, docs/model.md#contact-radius-of-the-fresh-area-law);
    ``"sphere"``: [] (no keyword, decks as before)."""
    rule = res.case.charge.contact_radius
    if rule == "sphere":
        return []
    return [k.geometry.contact_radius(rule) for k in res.kinds] + [0.0]


def deck_context(
    res: ResolvedCase, spheres_files: Sequence[str], log_file: str = LOG_NAME
) -> dict[str, Any]:
    """Every value ``templates/drum.j2`` substitutes, computed from ``res`` (SI units)."""
    c, drum = res.case, res.case.drum
    seeds = prime_seeds(c.seed, 3 * len(res.kinds))
    kinds, cum_p, cum_a = [], 0, 0
    for i, (k, sfile) in enumerate(zip(res.kinds, spheres_files, strict=True)):
        cum_p += k.kind.count
        cum_a += k.natoms
        kinds.append(
            {
                "name": k.kind.name,
                "atom_type": k.atom_type,
                "count": k.kind.count,
                "single": k.geometry.nspheres == 1,
                "radius": float(k.geometry.spheres[0, 3]),
                "nspheres": k.geometry.nspheres,
                "density": k.kind.density,
                "mass": k.mass,
                "inertia": inertia6(k.inertia),
                "spheres_file": sfile,
                "seed_template": seeds[3 * i],
                "seed_distribution": seeds[3 * i + 1],
                "seed_insert": seeds[3 * i + 2],
                "cum_particles": cum_p,
                "cum_atoms": cum_a,
            }
        )
    half_len = 0.5 * drum.length * 0.99
    gain_cap = num(c.charge.gain_cap) if c.charge.gain_cap > 0 else "none"
    wall_a_sp = min(k.geometry.a_sp for k in res.kinds)  # unused by the fix for a wall type
    youngs_sim = [c.sim_modulus(k.kind.youngs_modulus) for k in res.kinds] + [
        c.sim_modulus(drum.youngs_modulus)
    ]
    box, skin = deck_box(res), deck_skin(res)  # tribodem.deck.box: the grid's bed model's too
    # run.processors: "Px Py Pz" as given, or "auto": a grid per rank count (tribodem.deck.grid)
    explicit = parse_processors(c.run.processors)
    grids = deck_grids(bed_model(res, box, skin)) if explicit is None else []
    walls = [
        {"id": mid, "stl": stl, "turn": "turn" if i == 0 else f"turn_{mid}"}
        for i, (mid, stl) in enumerate(wall_meshes(c.separate_caps))
    ]
    return {
        "version": __version__,
        # LIGGGHTS refuses E > 1e9 Pa unless hard_particles, E < 5e6 Pa unless soft_particles
        "hard_particles": max(youngs_sim) > HARD_MODULUS,
        "soft_particles": min(youngs_sim) < SOFT_MODULUS,
        "case_name": c.name,
        "n_types": c.n_types,
        "drum_type": c.drum_type,
        "type_names": " ".join([k.kind.name for k in res.kinds] + ["drum"]),
        "stiffness_scale": c.run.stiffness_scale,
        "youngs_sim": youngs_sim,
        "youngs_real": [k.kind.youngs_modulus for k in res.kinds] + [drum.youngs_modulus],
        "poisson": [k.kind.poisson_ratio for k in res.kinds] + [drum.poisson_ratio],
        "restitution": _pair_matrix([k.kind.restitution for k in res.kinds], drum.restitution),
        "friction": _pair_matrix([k.kind.friction for k in res.kinds], drum.friction),
        "skin": skin,
        "timestep": res.timestep,
        "gravity": GRAVITY,
        "box": box,
        "processors": " ".join(explicit) if explicit is not None else "",
        "grids": grids,
        "drum_stl": DRUM_STL,
        # the wall meshes, each its own fix mesh/surface and, turned, fix move/mesh: the one
        # drum.stl, or under separate end caps the cylinder "drum" and the caps "caps"
        # (Case.separate_caps, docs/model.md#corners-of-a-mesh)
        "wall_meshes": walls,
        "mesh_ids": " ".join(w["id"] for w in walls),
        "wall_work_functions": [drum.work_function] * len(walls),
        # the drum's axis (x) through the origin: the mesh's surface_ang_vel or move/mesh
        # rotate, and fix tribocharge's mesh_spin, all rendered from these and omega [rad/s]
        "drum_origin": DRUM_ORIGIN,
        "drum_axis": DRUM_AXIS,
        "omega": drum.omega,
        # drum.motion "rotate" at rpm > 0: fix move/mesh rotate with period 60/rpm s
        # (a drum at rest has no move/mesh: a period must be finite)
        "move_mesh": drum.motion == "rotate" and drum.rpm > 0.0,
        "surface_velocity": drum.motion == "surface",
        "period": drum.period if drum.rpm > 0.0 else 0.0,
        "rpm": drum.rpm,
        "kinds": kinds,
        "ntry": NTRY,
        "any_single": any(k["single"] for k in kinds),
        "insert_radius": res.insert_radius,
        "insert_x": [-half_len, half_len],
        "insert_steps": res.settle_check_steps,
        "insert_max_time": INSERT_MAX_TIME,
        "thermo_steps": res.thermo_steps,
        "settle_check_steps": res.settle_check_steps,
        "settle_velocity": c.run.settle_velocity,
        "settle_min_time": res.settle_min_time,
        "settle_max_time": c.run.settle_max_time,
        "log_file": log_file,
        "k_s": c.charge.k_s,
        "work_functions": [k.kind.work_function for k in res.kinds] + [drum.work_function],
        "a_sp": [k.geometry.a_sp for k in res.kinds] + [wall_a_sp],
        # area_share "exposed": one a_sp_radius table per particle type ([] under "equal")
        "a_sp_radius": a_sp_radius_tables(res),
        "gap_wall": c.charge.gap_wall,
        "gap_particle": c.charge.gap_particle,
        "image_factor": c.charge.image_factor,
        "wall_work_function": drum.work_function,
        "stiffness_correction": c.area_correction,
        "gain_cap": gain_cap,
        # 0: the keyword is left out (decks of cases without renewal stay as they were)
        "rolling_renewal": c.charge.rolling_renewal,
        # "collision": no keyword (collision decks stay as they were); "fresh_area": law
        # fresh_area, with stiffness_correction impact and the real moduli (Case.area_correction)
        "law": c.charge.law,
        # "path": no keyword (decks stay as they were); "footprint": fresh_travel footprint
        # (docs/model.md#travel-at-the-footprints-resolution)
        "fresh_travel": c.charge.fresh_travel,
        # contact_radius "particle" (law fresh_area): one rho per type; [] leaves it out
        "contact_radius": contact_radii(res),
        # wall_travel "either" (law fresh_area): the keyword, and for a mesh turned by fix
        # move/mesh its rotation (mesh_rotation drum omega axis: the wall frame of the wall
        # point, docs/model.md#travel-over-the-wall); "sphere": neither
        "wall_travel": c.charge.wall_travel,
        # output names of fix tribocharge, from tribodem.tribo_columns
        "thermo_keywords": drum_thermo_keywords(renewal=c.charge.rolling_renewal > 0),
        "dump_columns": list(DUMP_COLUMNS),
        "dump_steps": res.dump_steps,
        "restart_steps": res.restart_steps,
        "rotate_steps": res.rotate_steps,
        "duration": c.run.duration,
        "vtk": c.run.vtk,
        "dump_format": " ".join(["%d"] * 3 + ["%.10g"] * 10),
        "bed_dump": BED_DUMP,
        "bed_columns": list(BED_COLUMNS),
        "bed_format": " ".join(["%d"] * 3 + ["%.17g"] * (len(BED_COLUMNS) - 3)),
    }


def render_deck(
    context: dict[str, Any], template: str = "drum.j2", template_dir: Path = TEMPLATE_DIR
) -> str:
    """Render ``template`` with ``context`` (StrictUndefined: a missing value is an error)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_dir)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["num"] = num
    return env.get_template(template).render(**context)
