"""``tribodem impact``: plan the experiment, run it on the chosen engine, add Hertz theory.

The engine is chosen where every engine is, :func:`tribodem.engine.interface.get_engine`
(its names, :data:`~tribodem.engine.interface.ENGINE_NAMES`); each engine's side of the
experiment (:mod:`tribodem.impact.liggghts`, :mod:`tribodem.impact.reference`) is keyed by
that engine's name.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from tribodem.engine.interface import ENGINE_NAMES, LIGGGHTS, REFERENCE, get_engine
from tribodem.impact.liggghts import ImpactRun, run_liggghts
from tribodem.impact.plan import (
    RESULT_KEYS,
    ImpactParameters,
    ImpactPlan,
    analytic_first_impact,
    plan_impacts,
    q_infinity,
)
from tribodem.impact.reference import run_reference

__all__ = ["ENGINES", "impact_experiment", "reference_impacts", "run_impacts"]

ENGINES = ENGINE_NAMES
"""Engines of ``tribodem impact --engine``: the engine interface's."""

Rows = list[dict[str, float]]


def _liggghts_rows(plan: ImpactPlan, workdir: str | Path | None, nprocs: int) -> Rows:
    return run_liggghts(plan, workdir, nprocs).rows


def _reference_rows(plan: ImpactPlan, workdir: str | Path | None, nprocs: int) -> Rows:
    return run_reference(plan)  # one core, nothing kept: workdir and nprocs do not apply


_SIDES: dict[str, Callable[[ImpactPlan, str | Path | None, int], Rows]] = {
    LIGGGHTS: _liggghts_rows,
    REFERENCE: _reference_rows,
}
"""Each engine's side of the experiment, by the engine's name."""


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
        One of :data:`ENGINES`: ``"liggghts"`` or ``"reference"`` (the pure-numpy
        :mod:`tribodem.refdem`), chosen by :func:`tribodem.engine.interface.get_engine`.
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
    UsageError
        ``engine`` is no engine (:func:`tribodem.engine.interface.get_engine`).
    CaseError
        For bad arguments. EngineError if LIGGGHTS fails or an impact did not finish.
    """
    side = _SIDES[get_engine(engine).name]
    plan = plan_impacts(diameter, velocity, impacts, restitution, params)
    rows = side(plan, workdir, nprocs)
    return {
        "impacts": [{k: row[k] for k in RESULT_KEYS} for row in rows],
        "analytic": analytic_first_impact(diameter, velocity, plan.params),
        "q_inf": q_infinity(diameter, plan.params),
    }
