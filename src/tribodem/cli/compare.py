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
        "paper's case names (pei2015-dmax-I..IV, pei2015-sphere, pei2015-dv-I..IV).",
    )
    p.add_argument("runs", nargs="+", help="run directories")
    p.add_argument("-o", "--output", default="compare.png", help="PNG (default compare.png)")
    p.add_argument("--force", action="store_true", help="overwrite --output")
    p.add_argument("--json", action="store_true", help="print the table as JSON records")
    p.add_argument("--reanalyse", action="store_true", help="re-run the analysis of each run")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    import sys

    from tribodem.analysis.compare import comparison_table, format_table, load_run_summary
    from tribodem.cli._common import check_output, dump_json

    out = check_output(args.output, args.force)
    runs = [
        load_run_summary(r, args.reanalyse, progress=None if args.json else sys.stderr)
        for r in args.runs
    ]
    table = comparison_table(runs)
    from tribodem.analysis import plot

    fig = plot.figure_compare(
        [(r.case_name, r.time, r.sigma, r.fit) for r in runs], tau=[r.tau for r in runs]
    )
    fig.savefig(out, dpi=130)
    if args.json:
        print(dump_json(table.to_dict(orient="records")))
    else:
        print(format_table(table))
        print(f"wrote {out}")
    return 0
