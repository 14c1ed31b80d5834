"""``tribodem shape PRESET -o OUT.stl``: an irregular particle that hits target descriptors."""

from __future__ import annotations

import argparse

_FORMATS = (".stl", ".obj", ".ply")
_ROWS = (
    ("d_max", "m"),
    ("volume", "m³"),
    ("area", "m²"),
    ("d32", "m"),
    ("sphericity", "-"),
    ("dv", "m"),
)


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "shape",
        help="generate an irregular particle mesh with target D_max, volume and area",
        description="Generate a watertight irregular particle (4,500 triangles) whose D_max and "
        "volume equal the targets and whose area is within 0.1 % (docs/model.md#particle-shape). "
        "Targets: a "
        "preset (--list) and/or --dmax, --volume, --area, which override the preset's values. "
        "Prints achieved descriptors next to the targets. SI units.",
    )
    p.add_argument("preset", nargs="?", help="preset name, e.g. pei2015-dmax-I (see --list)")
    p.add_argument("-o", "--output", metavar="OUT", help="output mesh: .stl (binary), .obj or .ply")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--dmax", type=float, help="target largest vertex distance D_max [m]")
    p.add_argument("--volume", type=float, help="target volume [m³]")
    p.add_argument("--area", type=float, help="target surface area [m²]")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")
    p.add_argument("--list", action="store_true", help="list the presets and exit")
    p.set_defaults(func=handler)


def _targets(args: argparse.Namespace):
    """(label, make_shape argument) from the preset and override options."""
    from tribodem.errors import ShapeError
    from tribodem.mesh.shapes import PRESETS, ShapeTarget

    overrides = {k: getattr(args, k) for k in ("dmax", "volume", "area")}
    given = {k: v for k, v in overrides.items() if v is not None}
    if args.preset is None:
        missing = [f"--{k}" for k, v in overrides.items() if v is None]
        if missing:
            raise ShapeError(
                f"shape: no PRESET and missing {', '.join(missing)}; give a preset "
                "(tribodem shape --list) or all of --dmax, --volume, --area"
            )
        return "custom", ShapeTarget(given["dmax"], given["volume"], given["area"])
    if args.preset not in PRESETS:
        raise ShapeError(f"shape {args.preset!r}: unknown preset; use one of {', '.join(PRESETS)}")
    if not given:
        return args.preset, args.preset
    base = PRESETS[args.preset]
    values = {"dmax": base.dmax, "volume": base.volume, "area": base.area, **given}
    label = f"{args.preset} (overridden: {', '.join(given)})"
    return label, ShapeTarget(values["dmax"], values["volume"], values["area"])


def _record(label: str, seed: int, target, mesh, output: str) -> dict:
    """The JSON record: targets, achieved descriptors and relative errors."""
    from tribodem.mesh.descriptors import descriptors

    got = descriptors(mesh)
    want = {
        "d_max": target.dmax,
        "volume": target.volume,
        "area": target.area,
        "d32": target.implied_d32,
        "sphericity": target.implied_sphericity,
        "dv": target.dv,
    }
    achieved = {key: getattr(got, key) for key, _unit in _ROWS}
    meta = mesh.metadata.get("tribodem_shape", {})
    return {
        "name": label,
        "seed": seed,
        "output": output,
        "triangles": len(mesh.faces),
        "vertices": len(mesh.vertices),
        "watertight": bool(mesh.is_watertight and mesh.is_winding_consistent),
        "target": want,
        "achieved": achieved,
        "rel_error": {k: achieved[k] / want[k] - 1.0 for k in want},
        "paper": {"d32": target.d32, "sphericity": target.sphericity, "source": target.source},
        "fit": {k: meta.get(k) for k in ("roughness", "elongation", "attempt")},
    }


def _print_list() -> None:
    from tribodem.mesh.shapes import PRESETS

    print(f"{'preset':<18} {'D_max [m]':>11} {'V_p [m³]':>11} {'A_p [m²]':>11}  source")
    for name, t in PRESETS.items():
        print(f"{name:<18} {t.dmax:11.4e} {t.volume:11.4e} {t.area:11.4e}  {t.source}")


def handler(args: argparse.Namespace) -> int:
    import time

    from tribodem.cli._common import dump_json
    from tribodem.errors import TribodemError
    from tribodem.mesh.shapes import PRESETS, make_shape
    from tribodem.outpaths import check_output_file

    if args.list:
        _print_list()
        return 0
    label, spec = _targets(args)
    if args.output is None:
        raise TribodemError("shape: -o OUT is required (.stl, .obj or .ply)")
    out = check_output_file(args.output, args.force)
    if out.suffix.lower() not in _FORMATS:
        raise TribodemError(
            f"-o {out}: unknown mesh format {out.suffix!r}; use one of {', '.join(_FORMATS)}"
        )
    start = time.perf_counter()
    mesh = make_shape(spec, seed=args.seed)
    seconds = time.perf_counter() - start
    # OBJ is text with 8 decimals by default: 1e-8 m is 5e-5 of a 0.2 mm radius.
    if out.suffix.lower() == ".obj":
        mesh.export(out, digits=17)
    else:
        mesh.export(out)
    target = PRESETS[spec] if isinstance(spec, str) else spec
    rec = _record(label, args.seed, target, mesh, str(out))
    if args.json:
        print(dump_json(rec))
        return 0
    state = "watertight" if rec["watertight"] else "NOT watertight"
    print(
        f"{label}  seed {args.seed}  -> {out}  ({rec['triangles']} triangles, {state}, "
        f"{seconds:.2f} s)"
    )
    print(f"  {'':<16} {'target':>13} {'achieved':>13} {'rel. error':>11}")
    for key, unit in _ROWS:
        name = f"{key} [{unit}]"
        t, a, e = rec["target"][key], rec["achieved"][key], rec["rel_error"][key]
        print(f"  {name:<16} {t:13.6e} {a:13.6e} {e:+11.2e}")
    paper = rec["paper"]
    if paper["d32"] is not None:
        zeta = "" if paper["sphericity"] is None else f", ζ {paper['sphericity']:g}"
        print(f"  paper: D_32 {paper['d32']:.3e} m{zeta} ({paper['source']})")
    return 0
