"""``tribodem sweep``: render a parameter sweep, run it here, or gather it into one CSV.

- ``tribodem sweep CASE --vary KEY=V1,V2 [--vary ...] [--beds B] -o DIR``: one run
  directory per point, ``DIR/sweep.json`` and the job array ``DIR/sweep.slurm``;
- ``tribodem sweep DIR --local [-j J] [--np N]``: simulate and analyse the points here;
- ``tribodem sweep DIR --gather [--csv FILE]``: one CSV row per point (``DIR/sweep.csv``);
- ``tribodem sweep DIR``: the status of every point.
"""

from __future__ import annotations

import argparse

from tribodem.cli.options import add_set_option


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="render a parameter sweep (run dirs + SLURM job array), run it here, gather it",
        description="With a case file: render one run directory per point of the cross "
        "product of the --vary values (times --beds beds, which differ in case.seed) into "
        "DIR, with DIR/sweep.json (the points) and DIR/sweep.slurm (a SLURM job array, one "
        "task per point; `sbatch DIR/sweep.slurm`). With a sweep folder: --local runs the "
        "points here (tribodem simulate --resume, then analyse; finished points are "
        "skipped, a failed point does not stop the others) and gathers them; --gather writes "
        "DIR/sweep.csv, one row per point with the varied keys as columns (k_c, its stderr, "
        "sigma_inf, ok, data problems); neither prints the status of every point. "
        "--local exits 1 when a point failed (recorded in sweep.json with its error).",
    )
    p.add_argument("target", metavar="CASE|DIR", help="case file (.toml) or rendered sweep folder")
    g = p.add_argument_group("rendering (CASE)")
    g.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="TABLE.KEY=V1,V2,...",
        help="a --set key and its values, comma-separated (repeatable: the cross product), "
        "e.g. --vary run.stiffness_scale=1e-4,3e-4",
    )
    g.add_argument(
        "--beds", type=int, default=1, metavar="B", help="beds per point (seeds case.seed + 0..B-1)"
    )
    add_set_option(
        g,
        "override a case value in every point (repeatable)",
    )
    g.add_argument("-o", "--output", metavar="DIR", help="sweep folder to create (new or empty)")
    g.add_argument(
        "--force-gain",
        action="store_true",
        help="accept a predicted per-transfer charge gain above 2 (as tribodem deck)",
    )
    g.add_argument(
        "--force-timestep",
        action="store_true",
        help="accept a timestep above the stable limit (same as --set run.force_timestep=true)",
    )
    r = p.add_argument_group("running (DIR)")
    r.add_argument("--local", action="store_true", help="simulate and analyse the points here")
    r.add_argument(
        "-j", "--jobs", type=int, default=1, metavar="J", help="points run at once (--local; 1)"
    )
    r.add_argument("--gather", action="store_true", help="write DIR/sweep.csv (or --csv FILE)")
    r.add_argument(
        "--csv", default=None, metavar="FILE", help="gathered CSV (default DIR/sweep.csv)"
    )
    r.add_argument("--force", action="store_true", help="overwrite an existing --csv file")
    p.add_argument(
        "--np",
        type=int,
        default=None,
        dest="nprocs",
        metavar="N",
        help="MPI ranks per point: the job array's --ntasks when rendering (1), the ranks "
        "--local gives each point (default: those of sweep.json)",
    )
    p.add_argument(
        "--oversubscribe",
        action="store_true",
        help="--local: allow J × N above the cores (ranks share cores; slower)",
    )
    p.add_argument("--quiet", action="store_true", help="no per-point lines")
    p.set_defaults(func=handler)


def _render(args: argparse.Namespace) -> int:
    import sys
    from pathlib import Path

    from tribodem.errors import UsageError
    from tribodem.sweep import SWEEP_JSON, SWEEP_SLURM, parse_vary, render_sweep

    if not args.output:
        raise UsageError(f"{args.target}: rendering a sweep needs -o DIR (a new folder)")
    if not args.vary and args.beds < 2:
        raise UsageError(
            f"{args.target}: give at least one --vary TABLE.KEY=V1,V2 (e.g. "
            "--vary run.stiffness_scale=1e-4,3e-4), or --beds B >= 2 for an ensemble of beds"
        )
    if args.local or args.gather:
        raise UsageError(
            "--local and --gather take a rendered sweep folder, not a case file; render with "
            "-o DIR first, then `tribodem sweep DIR --local`"
        )
    nprocs = args.nprocs or 1
    if nprocs < 1:
        raise UsageError(f"--np {nprocs}: must be >= 1")
    overrides = list(args.overrides)
    if args.force_timestep:
        overrides.append("run.force_timestep=true")
    if not args.quiet:
        print(
            "tribodem: building the geometry of every point (a new sphere-tree fit, one per "
            "seed, takes up to a minute, then it is cached)",
            file=sys.stderr,
        )
    manifest = render_sweep(
        args.target,
        [parse_vary(v) for v in args.vary],
        args.output,
        beds=args.beds,
        base_overrides=overrides,
        nprocs=nprocs,
        force_gain=args.force_gain,
        report=None if args.quiet else print,
    )
    from tribodem.engine.run import available_cores

    out = Path(args.output)
    n = len(manifest["points"])
    jobs = max(1, available_cores() // nprocs)
    longest = max(p["estimate_seconds"] for p in manifest["points"])
    print(
        f"wrote {out}: {n} point(s) ({out / SWEEP_JSON}), job array {out / SWEEP_SLURM} "
        f"(--array=0-{n - 1}, {nprocs} rank(s) each; longest point estimated "
        f"{longest / 60:.1f} min); run it with `sbatch {out / SWEEP_SLURM}` or "
        f"`tribodem sweep {out} --local -j {jobs}`"
    )
    return 0


def _write_csv(args: argparse.Namespace, progress) -> int:
    from pathlib import Path

    from tribodem.outpaths import check_output_file
    from tribodem.sweep import SWEEP_CSV, gather

    if args.csv is not None:
        csv = check_output_file(args.csv, args.force, option="--csv")
    else:
        csv = check_output_file(Path(args.target) / SWEEP_CSV, True, option="DIR")
    table = gather(args.target, progress=progress)
    table.to_csv(csv, index=False)
    ok = int(table["ok"].sum())
    print(f"wrote {csv}: {len(table)} point(s), {ok} with an ok fit")
    if not args.quiet:
        cols = [
            c for c in ("point", "status", "k_c", "k_c_stderr", "sigma_inf", "ok") if c in table
        ]
        print(table[cols].to_string(index=False))
    return 0


def _check_cores(jobs: int, nprocs: int, oversubscribe: bool) -> None:
    """Refuse J × N ranks above the cores this process may use, unless ``oversubscribe``."""
    from tribodem.engine.run import available_cores
    from tribodem.errors import UsageError

    if nprocs < 1:
        raise UsageError(f"--np {nprocs}: must be >= 1")
    cores = available_cores()
    if jobs * nprocs > cores and not oversubscribe:
        raise UsageError(
            f"-j {jobs} × --np {nprocs} = {jobs * nprocs} ranks at once, more than the "
            f"{cores} core(s) this process may use; lower -j or --np, or pass --oversubscribe"
        )


def handler(args: argparse.Namespace) -> int:
    import sys
    from pathlib import Path

    from tribodem.errors import UsageError
    from tribodem.run_layout import STATUS_FAILED
    from tribodem.sweep import SWEEP_JSON, load_sweep, point_status, run_local

    target = Path(args.target)
    if not target.is_dir():
        return _render(args)
    if args.vary or args.output:
        raise UsageError(
            f"{target}: is a folder; --vary and -o render a sweep from a case file "
            f"(tribodem sweep CASE --vary ... -o DIR)"
        )
    if not (target / SWEEP_JSON).is_file():
        raise UsageError(
            f"{target}: no {SWEEP_JSON}; render a sweep with `tribodem sweep CASE --vary "
            f"KEY=V1,V2 -o {target}`"
        )
    manifest = load_sweep(target)
    if args.local:
        if args.jobs < 1:
            raise UsageError(f"-j {args.jobs}: must be >= 1")
        nprocs = args.nprocs or int(manifest.get("nprocs", 1))
        _check_cores(args.jobs, nprocs, args.oversubscribe)
        counts = run_local(
            target,
            jobs=args.jobs,
            nprocs=nprocs,
            oversubscribe=args.oversubscribe,
            report=(lambda s: None) if args.quiet else print,
        )
        print("points: " + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())))
        rc = _write_csv(args, None)
        return rc if not counts.get(STATUS_FAILED) else 1
    if args.gather:
        return _write_csv(args, None if args.quiet else sys.stderr)
    for p in manifest["points"]:
        print(f"{p['dir']}: {point_status(target / p['dir'])}")
    return 0
