"""``tribodem impact``: plan the experiment, run it on the chosen engine, add Hertz theory."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tribodem.errors import CaseError
from tribodem.impact.liggghts import ImpactRun, run_liggghts
from tribodem.impact.plan import (
    RESULT_KEYS,
    ImpactParameters,
    analytic_first_impact,
    plan_impacts,
    q_infinity,
)
from tribodem.impact.reference import run_reference

__all__ = ["ENGINES", "impact_experiment", "reference_impacts", "run_impacts"]

ENGINES = ("liggghts", "reference")
"""Engines of ``tribodem impact --engine``."""


def run_impacts(
    diameter: float,
    velocity: float,
    impacts: int = 1,
    restitution: float = 1.0,
    params: ImpactParameters | None = None,
    workdir: str | Path | None = None,
    nprocs: int = 1,
) -> ImpactRun:
    """Run N impacts under liggghts-tribo and return the per-impact fix outputs.

    Parameters are those of :func:`impact_experiment`.

    Raises
    ------
    CaseError
        For bad arguments. EngineError if LIGGGHTS fails or an impact did not finish.
    """
    plan = plan_impacts(diameter, velocity, impacts, restitution, params)
    return run_liggghts(plan, workdir, nprocs)


def reference_impacts(
    diameter: float,
    velocity: float,
    impacts: int = 1,
    restitution: float = 1.0,
    params: ImpactParameters | None = None,
) -> list[dict[str, float]]:
    """Run N impacts on the reference engine; the rows of :func:`run_impacts`.

    Raises
    ------
    CaseError
        For bad arguments.
    """
    return run_reference(plan_impacts(diameter, velocity, impacts, restitution, params))


def impact_experiment(
    diameter: float,
    velocity: float,
    impacts: int = 1,
    restitution: float = 1.0,
    params: ImpactParameters | None = None,
    engine: str = "liggghts",
    workdir: str | Path | None = None,
    nprocs: int = 1,
) -> dict[str, Any]:
    """Run the impact experiment and return the JSON-ready result.

    Parameters
    ----------
    diameter : float
        Sphere diameter [m].
    velocity : float
        Impact speed [m/s], the same for every impact.
    impacts : int
        Number of impacts N.
    restitution : float
        Coefficient of restitution sphere-plate, in (0, 1] (1: undamped).
    params : ImpactParameters, optional
        Materials and charge parameters (default: the paper's).
    engine : str
        ``"liggghts"`` or ``"reference"`` (the pure-numpy :mod:`tribodem.refdem`).
    workdir : path, optional
        LIGGGHTS only: keep the run (deck, log, plate) here; default a temporary directory.
    nprocs : int
        LIGGGHTS only: MPI ranks.

    Returns
    -------
    dict
        ``impacts``: list of {``charge`` [C] after the impact, ``max_overlap`` [m],
        ``max_area`` [m²]}; ``analytic``: the same keys for the first undamped impact;
        ``q_inf`` [C].

    Raises
    ------
    CaseError
        For bad arguments. EngineError if LIGGGHTS fails or an impact did not finish.
    """
    if engine not in ENGINES:
        raise CaseError(f"--engine {engine}: must be 'liggghts' or 'reference'")
    plan = plan_impacts(diameter, velocity, impacts, restitution, params)
    if engine == "reference":
        rows = run_reference(plan)
    else:
        rows = run_liggghts(plan, workdir, nprocs).rows
    return {
        "impacts": [{k: row[k] for k in RESULT_KEYS} for row in rows],
        "analytic": analytic_first_impact(diameter, velocity, plan.params),
        "q_inf": q_infinity(diameter, plan.params),
    }
