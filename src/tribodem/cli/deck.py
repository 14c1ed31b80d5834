"""``tribodem deck CASE -o RUN``: render a case into a run directory (no simulation)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from tribodem.cli.options import add_json_option, add_set_option

if TYPE_CHECKING:
    from tribodem.case.resolve import ResolvedCase


def add_case_arguments(p: argparse.ArgumentParser) -> None:
    """CASE, ``--set``, ``--force``, ``--force-timestep`` and ``--force-gain`` (shared by
    deck and run)."""
    p.add_argument("case", help="case file (.toml), e.g. cases/quick.toml")
    add_set_option(
        p,
        "override one case value before validation (repeatable), e.g. "
        "--set drum.rpm=20 --set particles.count=50; recorded in RUN/case.toml and "
        "run.json",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace the run tribodem rendered in the run directory: only the files the run "
        "wrote (listed in its run.json) are removed, your own files are kept; nothing else",
    )
    p.add_argument(
        "--force-timestep",
        action="store_true",
        help="accept a timestep above the stable limit (same as --set run.force_timestep=true)",
    )
    p.add_argument(
        "--force-gain",
        action="store_true",
        help="accept a predicted per-transfer charge gain above 2 (the transfers diverge and "
        "the charge flips sign; refused without this flag)",
    )


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "deck",
        help="render a case into a run directory (deck, templates, drum, run.json, job.slurm)",
        description="Validate CASE, build the particle geometry (shape, sphere "
        "tree, mass properties) and write RUN/{in.tribodem, particles/, drum.stl, "
        "case.toml, run.json, job.slurm}. Run it with `tribodem simulate RUN` or "
        "`sbatch RUN/job.slurm`. Prints the warnings of `tribodem advise` for the case "
        "(settings past a measured failure point; --quiet hides them). SI units.",
    )
    add_case_arguments(p)
    p.add_argument("-o", "--output", required=True, metavar="RUN", help="run directory to write")
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no advice warnings (settings past a measured failure point, see tribodem advise)",
    )
    p.add_argument(
        "--slurm-tasks",
        type=int,
        default=4,
        metavar="N",
        help="MPI ranks the SLURM script requests (4)",
    )
    add_json_option(p, "run_dir, case_name, status, steps, ... and the cost estimate")
    p.set_defaults(func=handler)


def case_overrides(args: argparse.Namespace) -> list[str]:
    """The ``--set`` strings of ``args``, plus ``run.force_timestep=true`` for
    ``--force-timestep`` (last, so it wins)."""
    extra = ["run.force_timestep=true"] if getattr(args, "force_timestep", False) else []
    return [*args.overrides, *extra]


def unstable_timestep_message(res: ResolvedCase) -> str:
    """One line: the timestep of ``res`` is above its stable limit, and how to fix or force it.

    The limit is min(0.3 t_R, t_c / 10) (docs/model.md#dem-contact, ``tribodem.case.resolve``).
    """
    from tribodem.case.resolve import HERTZ_MIN_STEPS, RAYLEIGH_LIMIT

    c = res.case
    which = (
        f"{RAYLEIGH_LIMIT:g} × the Rayleigh time"
        if res.timestep_limit == RAYLEIGH_LIMIT * res.rayleigh_time
        else f"1/{HERTZ_MIN_STEPS} of the Hertz impact time"
    )
    return (
        f"{c.source or '<case>'} [run] timestep = {c.run.timestep_spec!r}: "
        f"{res.timestep:.3g} s is above the stable limit "
        f"{res.timestep_limit:.3g} s ({which}; Rayleigh time "
        f"{res.rayleigh_time:.3g} s at E × {c.run.stiffness_scale:g}); lower "
        "it (e.g. '0.15 rayleigh') or lower run.stiffness_scale, or accept it with "
        "--force-timestep (same as --set run.force_timestep=true; --force only replaces "
        "the run directory)"
    )


def check_case(res: ResolvedCase, force_gain: bool = False) -> None:
    """:func:`tribodem.case.check_resolved`, with the unstable-timestep problem worded for
    this CLI (it names ``--force-timestep``), and a predicted transfer gain above 2
    (:func:`tribodem.advise.gain_problem`) unless ``force_gain``.

    Raises
    ------
    CaseError
        One line per problem (timestep first, then fill and particle size, then gain).
    """
    import dataclasses

    from tribodem.case import check_resolved
    from tribodem.errors import CaseError

    c = res.case
    problems = []
    if res.timestep > res.timestep_limit and not c.run.force_timestep:
        problems.append(unstable_timestep_message(res))
        forced = dataclasses.replace(c, run=dataclasses.replace(c.run, force_timestep=True))
        res = dataclasses.replace(res, case=forced)
    try:
        check_resolved(res)
    except CaseError as exc:
        problems.append(str(exc))
    if not force_gain:
        from tribodem.advise import gain_problem

        gain = gain_problem(res)
        if gain is not None:
            problems.append(f"{gain}; or accept it with --force-gain")
    if problems:
        raise CaseError("\n  ".join(problems))


def render_case(args: argparse.Namespace, run_dir: str, nprocs: int) -> ResolvedCase:
    """Load, resolve and write the case of ``args`` into ``run_dir``; print a summary.

    ``--force`` only replaces an existing run directory; a timestep above the stable
    limit needs ``--force-timestep`` (or ``--set run.force_timestep=true``), a predicted
    transfer gain above 2 ``--force-gain``.
    """
    import sys

    from tribodem.case import load_case, resolve_case
    from tribodem.deck.cost import estimate_seconds
    from tribodem.deck.rundir import check_run_dir, write_run_dir

    case = load_case(args.case, overrides=case_overrides(args))
    check_run_dir(run_dir, args.force)  # before the (slow) geometry
    print(
        f"tribodem: building the geometry of {case.name} ({len(case.particles)} particle "
        "kind(s); a new sphere-tree fit takes up to a minute, then it is cached)",
        file=sys.stderr,
    )
    res = resolve_case(case, check=False)
    force_gain = bool(getattr(args, "force_gain", False))
    check_case(res, force_gain=force_gain)
    deck = write_run_dir(res, run_dir, force=args.force, nprocs=nprocs)
    if res.timestep > res.timestep_limit:
        print(
            f"tribodem: warning: timestep {res.timestep:.3g} s is above the stable limit "
            f"{res.timestep_limit:.3g} s (accepted: run.force_timestep = true)",
            file=sys.stderr,
        )
    if force_gain:
        from tribodem.advise import gain_problem

        gain = gain_problem(res)
        if gain is not None:
            from tribodem.deck.rundir import update_manifest

            update_manifest(deck.parent, force_gain=True)  # for rerender_command
            print(f"tribodem: warning: {gain} (accepted: --force-gain)", file=sys.stderr)
    nparticles = sum(k.kind.count for k in res.kinds)
    print(
        f"wrote {deck.parent}: {res.natoms} primary spheres in {nparticles} particles, "
        f"fill ratio {res.fill_ratio:.3f}, timestep {res.timestep:.3g} s "
        f"({res.timestep / res.rayleigh_time:.2f} of the Rayleigh time), {res.rotate_steps} "
        f"rotation steps; estimated {estimate_seconds(res, 1) / 60:.1f} min on one rank"
    )
    if not getattr(args, "quiet", False):
        print_advice_warnings(res, args)
    return res


def print_advice_warnings(res: ResolvedCase, args: argparse.Namespace) -> None:
    """Print the warnings of ``tribodem advise`` for ``res`` to stderr (``warning:`` lines),
    nothing when there are none or no measured table (tribodem/data/advise_table.json)."""
    import shlex
    import sys

    from tribodem.advise import case_warnings

    warns = case_warnings(res)
    for w in warns:
        print(f"warning: {w}", file=sys.stderr)
    if warns:
        cmd = ["tribodem", "advise", str(args.case)]
        for o in case_overrides(args):
            cmd += ["--set", o]
        print(
            f"tribodem: {len(warns)} warning(s) from the measured charts; "
            f"`{' '.join(shlex.quote(w) for w in cmd)}` explains them, --quiet hides them",
            file=sys.stderr,
        )


DECK_KEYS = (
    "case_name",
    "engine",
    "status",
    "timestep",
    "rayleigh_time",
    "timestep_limit",
    "duration",
    "rotate_steps",
    "dump_steps",
    "natoms",
    "fill_ratio",
)
"""The ``run.json`` keys ``tribodem deck --json`` repeats (same names, same values)."""


def deck_record(res: ResolvedCase, run_dir: str) -> dict[str, object]:
    """``tribodem deck --json``: ``run_dir``, the :data:`DECK_KEYS` of ``RUN/run.json`` and
    ``estimate``, the one-rank cost estimate (the keys of ``tribodem estimate --json``:
    ``steps``, ``wall_seconds`` ...)."""
    from tribodem.deck.cost import estimate
    from tribodem.deck.rundir import read_manifest

    info: dict[str, object] = dict(read_manifest(run_dir))
    return {
        "run_dir": str(run_dir),
        **{k: info[k] for k in DECK_KEYS if k in info},
        "estimate": estimate(res, 1).record(),
    }


def handler(args: argparse.Namespace) -> int:
    from tribodem.cli._common import dump_json, stdout_for_json

    with stdout_for_json(args.json) as stdout:
        res = render_case(args, args.output, args.slurm_tasks)
    if args.json:
        print(dump_json(deck_record(res, args.output)), file=stdout)
    return 0
