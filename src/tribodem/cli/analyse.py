"""``tribodem analyse RUN``: charge time series, eq. 9 fit, polar maps and figures of a run."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "analyse",
        help="analyse a run directory: σ_p(t), k_c fit, charge maps, τ, figures",
        description="Read RUN/run.json, the dumps and the LIGGGHTS log; write "
        "RUN/analysis/{timeseries.csv, fit.json, polar_maps.csv, radial_profile.csv, "
        "charge_by_index.csv, particle_charges.csv, polar_grid.csv} and PNG figures "
        "(Pei et al. 2015 Figs 8, 11-18). SI units.",
    )
    p.add_argument("run", help="run directory (holds run.json)")
    p.add_argument("--json", action="store_true", help="print fit.json to stdout")
    p.add_argument(
        "--times",
        type=float,
        nargs="+",
        metavar="T",
        help="times [s] of the charge-map figures (default: the paper's 0.33 1.6 "
        "3.0 5.0 s where the run reaches them)",
    )
    p.add_argument(
        "--radius",
        type=float,
        default=None,
        help="polar-map disc radius [m] (default: drum radius from run.json)",
    )
    p.add_argument(
        "--cells",
        type=int,
        nargs=2,
        default=(5, 20),
        metavar=("NR", "NTHETA"),
        help="polar-map rings and sectors (default 5 20)",
    )
    p.add_argument("--no-figures", action="store_true", help="write the tables only")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    import math
    import sys

    from tribodem.analysis.base import RunData
    from tribodem.analysis.maps import default_grid
    from tribodem.analysis.pipeline import analyse_run
    from tribodem.cli._common import dump_json
    from tribodem.errors import TribodemError

    nr, nt = args.cells
    if nr < 1 or nt < 1:
        raise TribodemError(f"--cells {nr} {nt}: both must be >= 1")
    if args.radius is not None and not args.radius > 0:
        raise TribodemError(f"--radius {args.radius}: must be > 0 m")
    grid = default_grid(RunData(args.run), nr, nt, args.radius)
    if not args.quiet:
        print(f"tribodem analyse: reading {args.run}", file=sys.stderr)
    summary = analyse_run(
        args.run,
        map_times=args.times,
        grid=grid,
        figures=not args.no_figures,
        progress=None if args.quiet else sys.stderr,
    )
    if args.json:
        print(dump_json(summary.record))
        return 0
    f = summary.fit
    rec = summary.record
    print(
        f"case {rec['case_name']}: {rec['n_frames']} frames, {rec['n_particles']} particles, "
        f"t_span {f.t_span:.3g} s"
    )
    if f.ok:
        print(f"  k_c       = {f.k_c:.4g} ± {f.k_c_stderr:.2g} 1/s   (R² = {f.r2:.4f})")
        print(f"  sigma_inf = {f.sigma_inf:.4g} ± {f.sigma_inf_stderr:.2g} C/m²")
        print(f"  sigma_0   = {f.sigma_0:.4g} ± {f.sigma_0_stderr:.2g} C/m²")
        if f.extrapolated:
            print(f"  note: {f.message}")
    else:
        if math.isfinite(f.k_c):  # the values, marked: fit.json keeps them with ok false
            print(f"  k_c       = {f.k_c:.4g} ± {f.k_c_stderr:.2g} 1/s   (NOT OK)")
        print(f"  fit not ok: {f.message}")
    ff = summary.fit_fixed
    if ff is not None and ff.ok:
        print(
            f"  with sigma_inf fixed at eps0 dW/(xi z) = {ff.sigma_inf:.4g} C/m²: "
            f"k_c = {ff.k_c:.4g} ± {ff.k_c_stderr:.2g} 1/s (R² = {ff.r2:.4f})"
        )
    for problem in rec.get("data_problems") or []:
        print(f"  data: {problem}")
    print(f"  wrote {len(summary.files)} files to {summary.out_dir}")
    return 0
