"""Single-sphere impact experiment: N normal impacts on a flat steel plate (SPEC §4).

It is how k_s is calibrated against impact-charging experiments (Matsusaka et al.
2000) and how the charge model is checked against Hertz theory: one undamped impact
reaches δ_max = (15 m* v² / (16 E* √R*))^(2/5) (Johnson 1985 §11.4), charges by
Δq = k_s π R* δ_max ΔV, and repeated impacts approach q∞ = A_sp ε0 Δφ / (ξ z)
geometrically.

The sphere starts a small gap above the plate with the impact velocity; there is no
gravity, and before every impact position and velocity are reset, so all impacts hit at
the same speed.
"""

from __future__ import annotations

import math
import re
import tempfile
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

from tribodem.errors import CaseError, EngineError
from tribodem.physics import charge as charge_law
from tribodem.physics import hertz
from tribodem.resources import templates_dir

__all__ = [
    "ImpactParameters",
    "ImpactRun",
    "analytic_first_impact",
    "impact_experiment",
    "parse_overrides",
    "q_infinity",
    "render_impact_deck",
    "run_impacts",
]

TEMPLATE_DIR = templates_dir()
"""Deck templates shipped in the package (the top-level ``templates/``)."""

_IMPACT_RE = re.compile(r"^TRIBODEM_IMPACT((?:\s+\S+){7})\s*$", re.M)


@dataclass(frozen=True)
class ImpactParameters:
    """Materials, charge law and numerics of the impact experiment (SI units).

    Defaults are the paper's (Pei et al. 2015, Table 3; SPEC §3-4). ``a_sp`` None
    means the whole sphere surface π D². ``timestep_fraction`` is the timestep as a
    fraction of the particle's Rayleigh time. ``stiffness_correction`` is ``none``,
    ``impact`` or ``quasistatic`` (docs/fix_tribocharge.md); ``youngs_real_*`` None
    means the simulated modulus. ``gain_cap`` is ``none`` or a number.
    """

    youngs_particle: float = 8.7e9
    poisson_particle: float = 0.3
    density: float = 1500.0
    youngs_wall: float = 2.1e11
    poisson_wall: float = 0.3
    friction: float = 0.5
    k_s: float = 0.02
    work_function_particle: float = 4.52
    work_function_wall: float = 4.70
    gap_wall: float = 130e-9
    gap_particle: float = 260e-9
    image_factor: float = 2.0
    a_sp: float | None = None
    timestep_fraction: float = 0.02
    stiffness_correction: str = "none"
    youngs_real_particle: float | None = None
    youngs_real_wall: float | None = None
    gain_cap: str = "none"

    def __post_init__(self) -> None:
        positive = [
            "youngs_particle",
            "density",
            "youngs_wall",
            "k_s",
            "gap_wall",
            "gap_particle",
            "image_factor",
            "timestep_fraction",
        ]
        for name in positive:
            if not getattr(self, name) > 0:
                raise CaseError(f"--set {name}={getattr(self, name)}: must be > 0")
        for name in ("poisson_particle", "poisson_wall"):
            if not 0.0 <= getattr(self, name) < 0.5:
                raise CaseError(f"--set {name}={getattr(self, name)}: must be in [0, 0.5)")
        if self.stiffness_correction not in ("none", "impact", "quasistatic"):
            raise CaseError(
                f"--set stiffness_correction={self.stiffness_correction}: "
                "must be none, impact or quasistatic"
            )
        if self.gain_cap != "none" and not float(self.gain_cap) > 0:
            raise CaseError(f"--set gain_cap={self.gain_cap}: must be 'none' or > 0")


def parse_overrides(
    pairs: list[str] | None, base: ImpactParameters | None = None
) -> ImpactParameters:
    """Apply ``KEY=VALUE`` strings (``--set``) to ``base``.

    Raises
    ------
    CaseError
        For an unknown key, a missing ``=`` or a value of the wrong kind.
    """
    params = base or ImpactParameters()
    names = {f.name: f for f in fields(ImpactParameters)}
    changes: dict[str, Any] = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        key = key.strip()
        if not sep:
            raise CaseError(f"--set {pair}: expected KEY=VALUE")
        if key not in names:
            raise CaseError(f"--set {key}: unknown key; allowed: {', '.join(sorted(names))}")
        if key in ("stiffness_correction", "gain_cap"):
            changes[key] = value.strip()
            continue
        try:
            changes[key] = float(value)
        except ValueError:
            raise CaseError(f"--set {key}={value}: expected a number") from None
    return replace(params, **changes)


def _sphere_mass(diameter: float, density: float) -> float:
    return density * math.pi * diameter**3 / 6.0


def _a_sp(diameter: float, params: ImpactParameters) -> float:
    return params.a_sp if params.a_sp is not None else math.pi * diameter**2


def _area_factor(params: ImpactParameters) -> float:
    """Stiffness correction of the contact area, (E*_real/E*_sim)^(-p) (SPEC §4)."""
    if params.stiffness_correction == "none":
        return 1.0
    e_sim = hertz.effective_modulus(
        params.youngs_particle, params.poisson_particle, params.youngs_wall, params.poisson_wall
    )
    e_real = hertz.effective_modulus(
        params.youngs_real_particle or params.youngs_particle,
        params.poisson_particle,
        params.youngs_real_wall or params.youngs_wall,
        params.poisson_wall,
    )
    mode: charge_law.CorrectionMode = (
        "impact" if params.stiffness_correction == "impact" else "quasistatic"
    )
    return float(charge_law.area_correction(1.0, e_sim, e_real, mode))


def q_infinity(diameter: float, params: ImpactParameters) -> float:
    """Equilibrium charge of the sphere against the plate, q∞ = A_sp ε0 Δφ / (ξ z) [C]."""
    dphi = params.work_function_wall - params.work_function_particle
    sigma = charge_law.equilibrium_charge_density(dphi, params.gap_wall, params.image_factor)
    return float(sigma) * _a_sp(diameter, params)


def analytic_first_impact(diameter: float, velocity: float, params: ImpactParameters) -> dict:
    """Charge [C], largest overlap [m] and charged area [m²] of one undamped impact.

    Hertz: δ_max = (15 m v² / (16 E* √R))^(2/5) for a sphere on a rigid-mass wall
    (m* = m, R* = R); S_m = π R δ_max times the stiffness correction; Δq from
    :func:`tribodem.physics.charge.wall_transfer` with q0 = 0.
    """
    radius = 0.5 * diameter
    e_eff = hertz.effective_modulus(
        params.youngs_particle, params.poisson_particle, params.youngs_wall, params.poisson_wall
    )
    overlap = hertz.hertz_max_overlap(
        _sphere_mass(diameter, params.density), velocity, e_eff, radius
    )
    area = hertz.hertz_contact_area(radius, overlap) * _area_factor(params)
    dq = charge_law.wall_transfer(
        0.0,
        _a_sp(diameter, params),
        area,
        params.k_s,
        params.work_function_wall - params.work_function_particle,
        params.gap_wall,
        params.image_factor,
    )
    return {"charge": float(dq), "max_overlap": float(overlap), "max_area": float(area)}


def _num(value: float) -> str:
    """Deck number format: shortest repr that round-trips (SI units)."""
    return repr(float(value))


def _plate_stl(half: float) -> str:
    """ASCII STL of the square plate z = 0, |x|, |y| <= half [m], normal +z."""
    v = [(-half, -half), (half, -half), (half, half), (-half, half)]
    tris = [(v[0], v[1], v[2]), (v[0], v[2], v[3])]
    lines = ["solid plate"]
    for tri in tris:
        lines += ["facet normal 0 0 1", "outer loop"]
        lines += [f"vertex {_num(x)} {_num(y)} 0" for x, y in tri]
        lines += ["endloop", "endfacet"]
    lines.append("endsolid plate")
    return "\n".join(lines) + "\n"


def render_impact_deck(context: Mapping[str, Any]) -> str:
    """Render ``templates/impact.in.j2`` (Jinja2, StrictUndefined) with ``context``."""
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATE_DIR)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["num"] = _num
    return env.get_template("impact.in.j2").render(**context)


def _deck_context(
    diameter: float, velocity: float, impacts: int, restitution: float, params: ImpactParameters
) -> dict[str, Any]:
    radius = 0.5 * diameter
    e_eff = hertz.effective_modulus(
        params.youngs_particle, params.poisson_particle, params.youngs_wall, params.poisson_wall
    )
    mass = _sphere_mass(diameter, params.density)
    overlap = hertz.hertz_max_overlap(mass, velocity, e_eff, radius)
    t_contact = hertz.hertz_contact_time(mass, velocity, e_eff, radius)
    dt = params.timestep_fraction * hertz.rayleigh_time(
        radius, params.density, params.youngs_particle, params.poisson_particle
    )
    gap0 = 2.0 * overlap  # start this far above the plate [m]
    # approach + contact (damped contacts last longer: 2 undamped contact times) + a margin
    steps = math.ceil((gap0 / velocity + 2.0 * t_contact) / dt) + 10
    half = 5.0 * diameter
    # LIGGGHTS (SI units) refuses E > 1e9 Pa without hard_particles, E < 5e6 Pa without
    # soft_particles: decided from the simulated moduli, as for the drum deck
    from tribodem.deck.render import HARD_MODULUS, SOFT_MODULUS

    moduli = (params.youngs_particle, params.youngs_wall)
    return {
        "hard_particles": max(moduli) > HARD_MODULUS,
        "soft_particles": min(moduli) < SOFT_MODULUS,
        "box": {
            "xlo": -half,
            "xhi": half,
            "ylo": -half,
            "yhi": half,
            "zlo": -diameter,
            "zhi": 4.0 * diameter,
        },
        "skin": 0.5 * radius,
        "timestep": dt,
        "plate_file": "plate.stl",
        "diameter": diameter,
        "density": params.density,
        "z0": radius + gap0,
        "gap0": gap0,
        "velocity": velocity,
        "vz": -velocity,
        "restitution": restitution,
        "thermo": steps,
        "a_sp": _a_sp(diameter, params),
        "impacts": [{"index": k + 1, "steps": steps} for k in range(impacts)],
        **{k: v for k, v in asdict(params).items() if k != "a_sp"},
        "youngs_real_particle": params.youngs_real_particle or params.youngs_particle,
        "youngs_real_wall": params.youngs_real_wall or params.youngs_wall,
        "_plate_half": half,
    }


@dataclass(frozen=True)
class ImpactRun:
    """Raw outcome of :func:`run_impacts`.

    Attributes
    ----------
    rows : list of dict
        Per impact: ``charge`` [C] after it, ``max_overlap`` [m], ``max_area`` [m²],
        ``wall_collisions`` (cumulative), ``gain`` (largest g so far) and
        ``overshoots`` (cumulative transfers with g > 1).
    stdout : str
        LIGGGHTS output (warnings included).
    """

    rows: list[dict[str, float]]
    stdout: str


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
    from tribodem.engine import run_deck

    if not diameter > 0:
        raise CaseError(f"--diameter {diameter}: must be > 0 (m)")
    if not velocity > 0:
        raise CaseError(f"--velocity {velocity}: must be > 0 (m/s)")
    if impacts < 1:
        raise CaseError(f"--impacts {impacts}: must be >= 1")
    if not 0.0 < restitution <= 1.0:
        raise CaseError(f"--restitution {restitution}: must be in (0, 1]")
    params = params or ImpactParameters()
    context = _deck_context(diameter, velocity, impacts, restitution, params)

    with tempfile.TemporaryDirectory(prefix="tribodem-impact-") as tmp:
        run_dir = Path(workdir) if workdir else Path(tmp)
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "plate.stl").write_text(_plate_stl(context["_plate_half"]), encoding="ascii")
        deck = run_dir / "in.impact"
        deck.write_text(render_impact_deck(context), encoding="utf-8")
        result = run_deck(deck, workdir=run_dir, nprocs=nprocs)
    lines = [m.split() for m in _IMPACT_RE.findall(result.stdout)]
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
    return ImpactRun(rows=rows, stdout=result.stdout)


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
        ``"liggghts"`` or ``"reference"`` (:func:`tribodem.refdem.impact.reference_impacts`).
    workdir : path, optional
        Keep the run (deck, log, plate) here; default a temporary directory.
    nprocs : int
        MPI ranks.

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
    if engine not in ("liggghts", "reference"):
        raise CaseError(f"--engine {engine}: must be 'liggghts' or 'reference'")
    params = params or ImpactParameters()
    if engine == "reference":
        from tribodem.refdem.impact import reference_impacts

        rows = reference_impacts(diameter, velocity, impacts, restitution, params)
    else:
        rows = run_impacts(diameter, velocity, impacts, restitution, params, workdir, nprocs).rows
    keys = ("charge", "max_overlap", "max_area")
    return {
        "impacts": [{k: row[k] for k in keys} for row in rows],
        "analytic": analytic_first_impact(diameter, velocity, params),
        "q_inf": q_infinity(diameter, params),
    }
