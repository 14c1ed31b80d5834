"""``tribodem drum``: the closed cylinder about x as ASCII STL for LIGGGHTS."""

from __future__ import annotations

import argparse
from typing import Any

from tribodem.case.schema import SCHEMA

_DRUM = SCHEMA["drum"]
"""The drum's fields of the case schema: the one place their defaults live."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "drum",
        help="write the drum (closed cylinder about x) as ASCII STL",
        description="Closed polygonal cylinder about the x axis centred at the "
        "origin, exactly --triangles triangles (2·n·(k+1)), ASCII STL. SI units.",
    )
    p.add_argument(
        "--diameter",
        type=float,
        default=_DRUM["diameter"].default,
        help=f"inner diameter [m] ({_DRUM['diameter'].default:g})",
    )
    p.add_argument(
        "--length",
        type=float,
        default=_DRUM["length"].default,
        help=f"axial length [m] ({_DRUM['length'].default:g})",
    )
    p.add_argument(
        "--triangles",
        type=int,
        default=_DRUM["triangles"].default,
        help=f"triangle count ({_DRUM['triangles'].default})",
    )
    p.add_argument(
        "--segments",
        type=int,
        default=None,
        help="polygon sides n (default: the most the count allows)",
    )
    p.add_argument("-o", "--output", required=True, help="output .stl file")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    from tribodem.cli._common import dump_json
    from tribodem.errors import TribodemError
    from tribodem.mesh.drum import make_drum, write_ascii_stl
    from tribodem.outpaths import check_output_file

    if args.diameter > 0.5 or args.length > 0.5:
        raise TribodemError(
            f"--diameter {args.diameter} / --length {args.length}: values are in "
            "metres (3 mm is 3e-3); check the units"
        )
    out = check_output_file(args.output, args.force)
    drum = make_drum(args.diameter, args.length, args.triangles, args.segments)
    write_ascii_stl(drum.mesh, out)
    rec: dict[str, Any] = {
        "output": str(out),
        "triangles": len(drum.mesh.faces),
        "segments": drum.segments,
        "rings": drum.rings,
        "volume": drum.volume,
        "cylinder_volume": drum.cylinder_volume,
        "volume_deficit": 1.0 - drum.volume / drum.cylinder_volume,
        "max_radial_gap": drum.max_radial_gap,
        "area_deficit": drum.area_deficit,
        "watertight": bool(drum.mesh.is_watertight),
    }
    if args.json:
        print(dump_json(rec))
    else:
        print(
            f"wrote {out}: {rec['triangles']} triangles ({drum.segments} sides × "
            f"{drum.rings} rings + 2 caps), volume {drum.volume:.6g} m³ "
            f"({100 * rec['volume_deficit']:.3f} % below the true cylinder), "
            f"largest radial gap to the circle {drum.max_radial_gap:.3g} m"
        )
    return 0
