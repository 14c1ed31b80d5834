"""The impact experiment under ``liggghts-tribo``: render ``templates/impact.in.j2``, run it.

The deck is rendered through :func:`tribodem.deck.render.render_deck` (the drum deck's
Jinja environment and its ``num`` filter, which refuses NaN, infinities and booleans) from
an :class:`~tribodem.impact.plan.ImpactPlan`; it runs through :func:`tribodem.engine.run_deck`.
After each impact the deck prints ``TRIBODEM_IMPACT index q area overlap nwall gmax nover``.
"""

from __future__ import annotations

import re
import tempfile
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from tribodem.deck.render import HARD_MODULUS, SOFT_MODULUS, render_deck
from tribodem.engine import run_deck
from tribodem.errors import EngineError
from tribodem.impact.plan import ImpactPlan
from tribodem.mesh.io import ascii_stl

__all__ = [
    "IMPACT_DECK",
    "IMPACT_TEMPLATE",
    "PLATE_STL",
    "ImpactRun",
    "impact_deck_context",
    "plate_stl",
    "render_impact_deck",
    "run_liggghts",
]

IMPACT_TEMPLATE = "impact.in.j2"
"""Deck template of the experiment, in :func:`tribodem.resources.templates_dir`."""
IMPACT_DECK = "in.impact"
"""File name of the rendered deck in the run directory."""
PLATE_STL = "plate.stl"
"""File name of the plate mesh in the run directory."""

_IMPACT_RE = re.compile(r"^TRIBODEM_IMPACT((?:\s+\S+){7})\s*$", re.M)


def plate_stl(half: float) -> str:
    """ASCII STL of the square plate z = 0, |x|, |y| <= ``half`` [m], normal +z
    (:func:`tribodem.mesh.io.ascii_stl`)."""
    v = [(-half, -half, 0.0), (half, -half, 0.0), (half, half, 0.0), (-half, half, 0.0)]
    return ascii_stl([(v[0], v[1], v[2]), (v[0], v[2], v[3])], name="plate")


def impact_deck_context(plan: ImpactPlan) -> dict[str, Any]:
    """Every value ``templates/impact.in.j2`` substitutes, from ``plan`` (SI units)."""
    p = plan.params
    half, d = plan.plate_half, plan.diameter
    # LIGGGHTS (SI units) refuses E > 1e9 Pa without hard_particles, E < 5e6 Pa without
    # soft_particles: decided from the simulated moduli, as for the drum deck
    moduli = (p.youngs_particle, p.youngs_wall)
    real_particle, real_wall = p.youngs_real
    return {
        "hard_particles": max(moduli) > HARD_MODULUS,
        "soft_particles": min(moduli) < SOFT_MODULUS,
        "box": {"xlo": -half, "xhi": half, "ylo": -half, "yhi": half, "zlo": -d, "zhi": 4.0 * d},
        "skin": plan.skin,
        "timestep": plan.timestep,
        "plate_file": PLATE_STL,
        "diameter": d,
        "density": p.density,
        "z0": plan.z0,
        "gap0": plan.gap0,
        "velocity": plan.velocity,
        "vz": -plan.velocity,
        "restitution": plan.restitution,
        "thermo": plan.steps,
        "a_sp": plan.a_sp,
        "impacts": [{"index": k + 1, "steps": plan.steps} for k in range(plan.impacts)],
        **{k: v for k, v in asdict(p).items() if k != "a_sp"},
        "youngs_real_particle": real_particle,
        "youngs_real_wall": real_wall,
    }


def render_impact_deck(context: Mapping[str, Any]) -> str:
    """Render ``templates/impact.in.j2`` with ``context`` (StrictUndefined, ``num`` filter).

    Raises
    ------
    ValueError, TypeError
        From ``num`` for a NaN, infinite or boolean number (no deck is written).
    """
    return render_deck(dict(context), template=IMPACT_TEMPLATE)


@dataclass(frozen=True)
class ImpactRun:
    """Raw outcome of :func:`run_liggghts`.

    Attributes
    ----------
    rows : list of dict
        Per impact, the keys :data:`tribodem.impact.plan.ROW_KEYS`: ``charge`` [C] after
        it, ``max_overlap`` [m], ``max_area`` [m²], ``wall_collisions`` (cumulative),
        ``gain`` (largest g so far) and ``overshoots`` (cumulative transfers with g > 1).
    stdout : str
        LIGGGHTS output (warnings included).
    """

    rows: list[dict[str, float]]
    stdout: str


def _parse_rows(stdout: str, impacts: int) -> list[dict[str, float]]:
    """The ``TRIBODEM_IMPACT`` lines of ``stdout`` as rows; each impact must have finished."""
    lines = [m.split() for m in _IMPACT_RE.findall(stdout)]
    if len(lines) != impacts:
        raise EngineError(f"impact run printed {len(lines)} of {impacts} impact lines")
    rows = []
    for index, q, area, overlap, nwall, gmax, nover in lines:
        if round(float(nwall)) != int(index):
            raise EngineError(
                f"impact {index}: {float(nwall):.0f} wall collisions finished instead of {index}; "
                "the sphere did not separate within the run"
            )
        rows.append(
            {
                "charge": float(q),
                "max_overlap": float(overlap),
                "max_area": float(area),
                "wall_collisions": float(nwall),
                "gain": float(gmax),
                "overshoots": float(nover),
            }
        )
    return rows


def run_liggghts(plan: ImpactPlan, workdir: str | Path | None = None, nprocs: int = 1) -> ImpactRun:
    """Run ``plan`` under liggghts-tribo and return the per-impact fix outputs.

    ``workdir`` keeps the deck (``in.impact``), ``plate.stl`` and the log; default a
    temporary directory. ``nprocs`` is the number of MPI ranks.

    Raises
    ------
    EngineError
        If LIGGGHTS fails or an impact did not finish.
    """
    deck_text = render_impact_deck(impact_deck_context(plan))
    with tempfile.TemporaryDirectory(prefix="tribodem-impact-") as tmp:
        run_dir = Path(workdir) if workdir else Path(tmp)
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / PLATE_STL).write_text(plate_stl(plan.plate_half), encoding="ascii")
        deck = run_dir / IMPACT_DECK
        deck.write_text(deck_text, encoding="utf-8")
        result = run_deck(deck, workdir=run_dir, nprocs=nprocs)
    return ImpactRun(rows=_parse_rows(result.stdout, plan.impacts), stdout=result.stdout)
