"""``tribodem spheres MESH -n 8``: fit N spheres to a particle mesh and report the fit."""

from __future__ import annotations

import argparse

from tribodem.cli.options import add_deprecated_alias


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "spheres",
        help="multi-sphere (sphere-tree) approximation of a particle mesh, with its fit report",
        description="Medial-axis sphere tree (Bradshaw & O'Sullivan) merged to exactly N spheres, "
        "optionally refined to match the polyhedron's volume, with an independent fit report "
        "(exact boolean union volume, IoU, coverage, deviations, inertia). Spheres are in the "
        "body frame: origin at the polyhedron's centre of mass, metres. See docs/spheretree.md.",
    )
    p.add_argument("mesh", help="particle mesh (STL, OBJ or PLY), in metres unless --scale")
    p.add_argument(
        "-n", "--nspheres", type=int, default=8, help="number of spheres, 1-64 (default 8)"
    )
    p.add_argument(
        "--fit",
        choices=("cover", "volume"),
        default=None,
        help="cover: covering spheres (conservative); volume: volume-matched (default volume)",
    )
    p.add_argument(
        "--seeds",
        type=int,
        default=None,
        help="area-weighted surface samples added to the vertices (default 3000)",
    )
    p.add_argument(
        "--scale",
        type=float,
        default=1.0,
        help="factor applied to the coordinates, e.g. 1e-3 for a file in mm",
    )
    p.add_argument(
        "--density",
        type=float,
        default=None,
        help="density [kg/m³] for the template's mass and inertia (default 1500)",
    )
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="S",
        help="random seed of the surface sampling (default 0)",
    )
    add_deprecated_alias(p, "--rng", "--seed", dest="seed", type=int)
    p.add_argument("-o", "--output", help="write the JSON record here")
    p.add_argument("--template", help="also write the LIGGGHTS sphere file (x y z r per line) here")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.add_argument("--json", action="store_true", help="print the JSON record instead of a table")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    import json

    from tribodem.case.schema import SCHEMA
    from tribodem.cli._common import dump_json
    from tribodem.errors import TribodemError
    from tribodem.mesh.io import load_mesh
    from tribodem.outpaths import check_output_file
    from tribodem.spheretree import (
        DEFAULT_FIT,
        DEFAULT_SEEDS,
        build_sphere_tree,
        fit_report,
        tree_to_dict,
        write_liggghts_template,
    )

    density = (
        float(SCHEMA["particles"]["density"].default) if args.density is None else args.density
    )
    if not density > 0:
        raise TribodemError(f"--density must be positive [kg/m³], got {density}")
    out = check_output_file(args.output, args.force) if args.output is not None else None
    tpl = (
        check_output_file(args.template, args.force, "--template")
        if args.template is not None
        else None
    )
    mesh = load_mesh(args.mesh, scale=args.scale)
    tree = build_sphere_tree(
        mesh,
        args.nspheres,
        fit=args.fit or DEFAULT_FIT,
        seeds=DEFAULT_SEEDS if args.seeds is None else args.seeds,
        rng=args.seed,
    )
    report = fit_report(tree, mesh)
    rec = tree_to_dict(tree, report)
    rec["mesh"] = str(args.mesh)
    rec["density"] = density
    if tpl is not None:
        info = write_liggghts_template(tree, tpl, density)
        rec["template"] = {
            "path": str(tpl),
            "mass": info.mass,
            "inertia": list(info.inertia),
            "fix_arguments": info.fix_arguments(),
        }
    if out is not None:
        out.write_text(json.dumps(rec, indent=1) + "\n")
    if args.json:
        print(dump_json(rec))
        return 0
    m = rec["metrics"]
    print(
        f"{args.mesh}: {tree.nspheres} spheres, fit {tree.fit}, {tree.n_seeds} seeds, "
        f"{tree.time_s:.2f} s (report {m['report_time_s']:.2f} s)"
    )
    print(
        f"  volume_error   {m['volume_error']:+.4%}   (union {m['volume_union']:.6g} m³, "
        f"Monte Carlo {m['volume_union_mc']:.6g} ± {m['volume_union_mc_stderr']:.2g})"
    )
    print(
        f"  iou            {m['iou']:.4f}     (tessellation bounds {m['iou_bounds'][0]:.4f}-"
        f"{m['iou_bounds'][1]:.4f}, Monte Carlo {m['iou_mc']:.4f})"
    )
    print(f"  coverage       {m['coverage']:.4f}")
    print(f"  max_out        {m['max_out']:.4g} m  ({m['max_out_rel']:.3f} D_v)")
    print(f"  max_in         {m['max_in']:.4g} m  ({m['max_in_rel']:.3f} D_v)")
    print(f"  inertia_error  {m['inertia_error']:.4%}")
    print(f"  a_sp           {tree.a_sp:.6g} m²")
    for row in tree.spheres:
        print("  " + " ".join(f"{v: .6e}" for v in row))
    return 0
