"""``tribodem advise CASE``: cheapest sound N, stiffness scale and timestep, with warnings."""

from __future__ import annotations

import argparse

from tribodem.cli.options import add_set_option


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "advise",
        help="cheapest spheres/stiffness/timestep keeping k_c within tribodem.advise's "
        "tolerance (printed with the advice), and warnings for settings past a failure point",
        description="Read CASE (with --set overrides), then apply the rule of "
        "tribodem.advise to the measured study charts (the table shipped with tribodem, "
        "tribodem/data/advise_table.json): "
        "the fewest primary spheres, the softest stiffness scale and the largest timestep "
        "fraction whose k_c stays within the tolerance of the converged value (under "
        "charge.law = fresh_area, N and the stiffness scale from the fresh-area convergence "
        "charts of benchmarks/study_convergence.py), and a "
        "warning for every setting past a failure point (predicted gain g > 1 or 2, "
        "timestep above the stable fraction, ...). SI units.",
    )
    p.add_argument("case", help="case file (.toml), e.g. cases/pei2015-dmax-I.toml")
    add_set_option(p)
    p.add_argument(
        "--table",
        default=None,
        metavar="JSON",
        help="measured table (default: the one shipped in tribodem/data/advise_table.json)",
    )
    p.add_argument("--json", action="store_true", help="print the advice as JSON")
    p.add_argument("--strict", action="store_true", help="exit 1 when there is a warning")
    p.set_defaults(func=handler)


def handler(args: argparse.Namespace) -> int:
    from tribodem.advise import advise, load_table, settings_from_case, tolerance_text
    from tribodem.case import load_case, resolve_case

    table = load_table(args.table)
    res = resolve_case(load_case(args.case, overrides=args.overrides), check=False)
    adv = advise(settings_from_case(res), table)
    if args.json:
        from tribodem.cli._common import dump_json

        print(dump_json(adv.to_dict()))
    else:
        c = adv.case
        print(
            f"case {c.name}: law {c.law}, N = {c.nspheres}, stiffness scale "
            f"{c.stiffness_scale:g} (correction {c.correction}), dt = {c.dt_fraction:.3g} t_R, "
            f"predicted largest gain {_g(adv.predicted_gain)}"
        )
        print(f"cheapest settings keeping k_c within {tolerance_text(adv.detail)} of converged:")
        print(
            f"  spheres per particle  {_v(adv.nspheres)}  (reference N = "
            f"{_v(adv.detail.get('nspheres_reference'))}{_chart(adv.detail, 'nspheres')})"
        )
        print(
            f"  stiffness scale       {_v(adv.stiffness_scale)}  (reference "
            f"{_v(adv.detail.get('stiffness_reference'))}, correction {c.correction}"
            f"{_chart(adv.detail, 'stiffness')})"
        )
        print(
            f"  timestep / t_R        {_v(adv.dt_fraction)}  (first failure "
            f"{_v(adv.detail.get('dt_first_failure'))}: "
            f"{adv.detail.get('dt_failure_reason') or '-'})"
        )
        ov = adv.overrides()
        if ov:
            print("apply with: " + " ".join(f"--set '{o}'" for o in ov))
        for w in adv.warnings:
            print(f"warning: {w}")
        for n in adv.notes:
            print(f"note: {n}")
    return 1 if args.strict and adv.warnings else 0


def _chart(detail: dict[str, object], part: str) -> str:
    """``, within T, CHART`` when the advice came from a convergence chart."""
    from tribodem.advise import percent

    tol, chart = detail.get(f"{part}_tolerance"), detail.get(f"{part}_chart")
    if not isinstance(tol, float) or not isinstance(chart, str):
        return ""
    if not chart.startswith("convergence."):
        return ""
    return f", within {percent(tol)}, {chart}"


def _v(x: object) -> str:
    return "not measured" if x is None else f"{x:g}" if isinstance(x, float) else str(x)


def _g(x: float | None) -> str:
    return "unknown (no gain calibration)" if x is None else f"g ≈ {x:.3g}"
