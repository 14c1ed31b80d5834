"""``tribodem describe MESH``: descriptors and Mirtich mass properties of a particle."""

from __future__ import annotations

import argparse

from tribodem.case.schema import SCHEMA

DEFAULT_DENSITY = float(SCHEMA["particles"]["density"].default)
"""Particle density [kg/m³] when --density is not given: the case schema's default."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "describe",
        help="shape descriptors and mass properties of a particle mesh",
        description="Volume, area, D_max, D_32, sphericity, D_v (docs/model.md#particle-shape) "
        "and the "
        "Mirtich mass properties of a closed particle mesh. SI units.",
    )
    p.add_argument("mesh", help="particle mesh (STL, OBJ or PLY), in metres unless --scale")
    p.add_argument(
        "--density",
        type=float,
        default=DEFAULT_DENSITY,
        help=f"density [kg/m³] (default {DEFAULT_DENSITY:g})",
    )
    p.add_argument(
        "--scale",
        type=float,
        default=1.0,
        help="factor applied to the coordinates, e.g. 1e-3 for a file in mm",
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=handler)


def describe(mesh, density: float) -> dict:
    """The ``describe`` record of a validated mesh (the JSON keys of issue 2)."""
    from tribodem.mesh.descriptors import descriptors
    from tribodem.mesh.mass import mass_properties

    d = descriptors(mesh)
    mp = mass_properties(mesh.vertices, mesh.faces, density)
    return {
        "volume": d.volume,
        "area": d.area,
        "d_max": d.d_max,
        "d32": d.d32,
        "sphericity": d.sphericity,
        "dv": d.dv,
        "mass": mp.mass,
        "center_of_mass": mp.center_of_mass,
        "inertia": mp.inertia,
        "principal_moments": mp.principal_moments,
        "principal_axes": mp.principal_axes,
        "triangles": len(mesh.faces),
    }


def handler(args: argparse.Namespace) -> int:
    from tribodem.cli._common import dump_json
    from tribodem.errors import TribodemError
    from tribodem.mesh.io import load_mesh

    if not args.density > 0:
        raise TribodemError(f"--density must be positive [kg/m³], got {args.density}")
    mesh = load_mesh(args.mesh, scale=args.scale)
    rec = describe(mesh, args.density)
    if args.json:
        print(dump_json(rec))
        return 0
    units = {
        "volume": "m³",
        "area": "m²",
        "d_max": "m",
        "d32": "m",
        "sphericity": "-",
        "dv": "m",
        "mass": "kg",
    }
    print(f"{args.mesh}  ({rec['triangles']} triangles, density {args.density:g} kg/m³)")
    for key, unit in units.items():
        print(f"  {key:<18} {rec[key]:.6g} {unit}")
    com = rec["center_of_mass"]
    print(f"  {'center_of_mass':<18} {com[0]:.6g} {com[1]:.6g} {com[2]:.6g} m")
    pm = rec["principal_moments"]
    print(f"  {'principal_moments':<18} {pm[0]:.6g} {pm[1]:.6g} {pm[2]:.6g} kg m²")
    return 0
