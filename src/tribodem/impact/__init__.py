"""Single-sphere impact experiment: N normal impacts on a flat steel plate (``tribodem impact``).

It is how k_s is calibrated against impact-charging experiments (Matsusaka et al. 2000)
and how the charge model is checked against Hertz theory (docs/fix_tribocharge.md).

- :mod:`~tribodem.impact.plan`: parameters, the plan both engines run, Hertz first impact;
- :mod:`~tribodem.impact.liggghts`: the deck ``templates/impact.in.j2`` and its run;
- :mod:`~tribodem.impact.reference`: the same plan on :mod:`tribodem.refdem`;
- :mod:`~tribodem.impact.experiment`: engine choice and the JSON result.

Imports go one way: the plan imports no engine; each engine side imports the plan.
"""

from tribodem.impact.experiment import ENGINES, impact_experiment, reference_impacts, run_impacts
from tribodem.impact.liggghts import (
    ImpactRun,
    impact_deck_context,
    plate_stl,
    render_impact_deck,
    run_liggghts,
)
from tribodem.impact.plan import (
    ImpactParameters,
    ImpactPlan,
    analytic_first_impact,
    parse_overrides,
    plan_impacts,
    q_infinity,
)
from tribodem.impact.reference import run_reference

__all__ = [
    "ENGINES",
    "ImpactParameters",
    "ImpactPlan",
    "ImpactRun",
    "analytic_first_impact",
    "impact_deck_context",
    "impact_experiment",
    "parse_overrides",
    "plan_impacts",
    "plate_stl",
    "q_infinity",
    "reference_impacts",
    "render_impact_deck",
    "run_impacts",
    "run_liggghts",
    "run_reference",
]
