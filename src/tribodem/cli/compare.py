"""``tribodem compare RUN_A RUN_B ...``: σ_p(t) overlay and the Table 4/5 layout."""

from __future__ import annotations

import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="overlay σ_p(t) of analysed runs and tabulate k_c beside the paper",
        description="Read RUN/analysis/ of each run (running 'tribodem analyse' tables first "
        "if missing), plot σ_p(t) with the eq. 9 fits, and print D_32, sphericity, "
        "k_c ± stderr and σ_∞ with Pei et al. (2015) Tables 4-5 beside them for the "
        "paper's case names (pei2015-dmax-I..IV, pei2015-sphere, pei2015-dv-I..IV). "
        "Each row names its engine (run.json) and every particle type; for several types "
        "D_32 and sphericity are those of the whole bed, area-weighted: "
        "D_32 = 6 sum(N V) / sum(N A).",
    )
    p.add_argument(
        "runs",
        nargs="+",
        help="run directories; a sweep folder (tribodem sweep) stands for its simulated points",
    )
    p.add_argument("-o", "--output", default="compare.png", help="PNG (default compare.png)")
    p.add_argument("--force", action="store_true", help="overwrite --output and --csv")
    p.add_argument("--json", action="store_true", help="print the table as JSON records")
    p.add_argument(
        "--csv", default=None, metavar="FILE", help="also write the table as CSV (SI units)"
    )
    p.add_argument("--reanalyse", action="store_true", help="re-run the analysis of each run")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    import sys

    from tribodem.analysis.compare import comparison_table, format_table, load_run_summary
    from tribodem.cli._common import dump_json
    from tribodem.outpaths import check_output_file

    out = check_output_file(args.output, args.force)
    csv = check_output_file(args.csv, args.force, option="--csv") if args.csv is not None else None
    from tribodem.sweep import expand_sweeps

    runs = [
        load_run_summary(r, args.reanalyse, progress=None if args.json else sys.stderr)
        for r in expand_sweeps(args.runs)
    ]
    table = comparison_table(runs)
    from tribodem.analysis import plot

    mixed = len({r.engine for r in runs}) > 1  # name the engine when runs differ in it
    fig = plot.figure_compare(
        [
            (f"{r.case_name} ({r.engine})" if mixed else r.case_name, r.time, r.sigma, r.fit)
            for r in runs
        ],
        tau=[r.tau for r in runs],
    )
    fig.savefig(out, dpi=130)
    if csv is not None:
        table.to_csv(csv, index=False)
    if args.json:
        print(dump_json(table.to_dict(orient="records")))
    else:
        print(format_table(table))
        print(f"wrote {out}" + (f" and {csv}" if csv is not None else ""))
    return 0
