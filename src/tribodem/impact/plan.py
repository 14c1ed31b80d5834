"""The impact experiment's parameters and plan, and the analytic Hertz first impact.

One sphere of diameter D starts ``2 δ_max`` above a flat steel plate (a square of side
``2 · 5 D``) moving down at the impact speed v, with no gravity. Before each of the N
impacts its position, velocity and spin are reset, so all impacts hit at the same speed;
each impact runs ``ceil((2 δ_max / v + 2 t_c) / dt) + 10`` steps, dt a fraction of the
Rayleigh time. This module is the one owner of those numbers: both engines
(:mod:`tribodem.impact.liggghts`, :mod:`tribodem.impact.reference`) import the plan and
neither is imported here.

Hertz (Johnson 1985 §11.4): one undamped impact reaches
δ_max = (15 m* v² / (16 E* √R*))^(2/5), charges by Δq = k_s π R* δ_max ΔV, and
repeated impacts approach q∞ = A_sp ε0 Δφ / (ξ z) geometrically (docs/fix_tribocharge.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

from tribodem.case.schema import SCHEMA
from tribodem.errors import CaseError
from tribodem.physics import charge as charge_law
from tribodem.physics import hertz

__all__ = [
    "RESULT_KEYS",
    "ROW_KEYS",
    "ImpactParameters",
    "ImpactPlan",
    "analytic_first_impact",
    "parse_overrides",
    "plan_impacts",
    "q_infinity",
]

ROW_KEYS = ("charge", "max_overlap", "max_area", "wall_collisions", "gain", "overshoots")
"""Keys of one engine row: charge after the impact [C], largest overlap [m], charged area
[m²], cumulative wall collisions, largest gain g so far, cumulative transfers with g > 1."""
RESULT_KEYS = ("charge", "max_overlap", "max_area")
"""Keys of one impact in the JSON result (and of the analytic first impact)."""
START_GAP_OVERLAPS = 2.0
"""The sphere starts this many Hertz overlaps δ_max above the plate [-]."""
CONTACT_TIMES = 2.0
"""Each impact lasts this many undamped contact times after the approach (damped contacts
last longer) [-]."""
EXTRA_STEPS = 10
"""Margin of steps added to every impact [-]."""
PLATE_HALF_DIAMETERS = 5.0
"""Half the plate's side in sphere diameters [-]."""
SKIN_RADII = 0.5
"""Neighbour skin in sphere radii [-]."""

_PARTICLE, _WALL, _CHARGE = SCHEMA["particles"], SCHEMA["drum"], SCHEMA["charge"]
_STRING_FIELDS = ("stiffness_correction", "gain_cap")
_OPTIONAL_FIELDS = ("a_sp", "youngs_real_particle", "youngs_real_wall")


@dataclass(frozen=True)
class ImpactParameters:
    """Materials, charge law and numerics of the impact experiment (SI units).

    Defaults are the paper's (Pei et al. 2015, Table 3), from the case schema
    (:data:`tribodem.case.schema.SCHEMA`: particles, drum as the plate, charge).
    ``a_sp`` None means the whole sphere surface π D². ``timestep_fraction`` is the
    timestep as a fraction of the particle's Rayleigh time. ``stiffness_correction`` is
    ``none``, ``impact`` or ``quasistatic`` (docs/fix_tribocharge.md); ``youngs_real_*``
    None means the simulated modulus. ``gain_cap`` is ``none`` or a number.
    """

    youngs_particle: float = _PARTICLE["youngs_modulus"].default
    poisson_particle: float = _PARTICLE["poisson_ratio"].default
    density: float = _PARTICLE["density"].default
    youngs_wall: float = _WALL["youngs_modulus"].default
    poisson_wall: float = _WALL["poisson_ratio"].default
    friction: float = _WALL["friction"].default
    k_s: float = _CHARGE["k_s"].default
    work_function_particle: float = _PARTICLE["work_function"].default
    work_function_wall: float = _WALL["work_function"].default
    gap_wall: float = _CHARGE["gap_wall"].default
    gap_particle: float = _CHARGE["gap_particle"].default
    image_factor: float = _CHARGE["image_factor"].default
    a_sp: float | None = None
    timestep_fraction: float = 0.02
    stiffness_correction: charge_law.CorrectionMode = "none"
    youngs_real_particle: float | None = None
    youngs_real_wall: float | None = None
    gain_cap: str = "none"

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in _STRING_FIELDS or (value is None and f.name in _OPTIONAL_FIELDS):
                continue
            if isinstance(value, bool) or not math.isfinite(value):
                raise CaseError(f"--set {f.name}={value}: must be a finite number")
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
        positive += [name for name in _OPTIONAL_FIELDS if getattr(self, name) is not None]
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
        if self.gain_cap != "none":
            try:
                cap = float(self.gain_cap)
            except ValueError:
                cap = math.nan
            if not (math.isfinite(cap) and cap > 0):
                raise CaseError(f"--set gain_cap={self.gain_cap}: must be 'none' or > 0")

    @property
    def youngs_real(self) -> tuple[float, float]:
        """Real Young's moduli of particle and wall for the area correction [Pa]."""
        return (
            self.youngs_real_particle or self.youngs_particle,
            self.youngs_real_wall or self.youngs_wall,
        )

    @property
    def effective_modulus(self) -> float:
        """Simulated sphere-plate E* [Pa]: 1/E* = (1-ν_p²)/E_p + (1-ν_w²)/E_w."""
        return hertz.effective_modulus(
            self.youngs_particle, self.poisson_particle, self.youngs_wall, self.poisson_wall
        )

    @property
    def dphi(self) -> float:
        """Work-function difference wall − particle Δφ [V]."""
        return self.work_function_wall - self.work_function_particle

    def area_factor(self) -> float:
        """Stiffness correction of the contact area, (E*_real/E*_sim)^(-p) [-]."""
        if self.stiffness_correction == "none":
            return 1.0
        real_p, real_w = self.youngs_real
        e_real = hertz.effective_modulus(real_p, self.poisson_particle, real_w, self.poisson_wall)
        exponent = charge_law.area_exponent(self.stiffness_correction)
        return float(charge_law.area_correction(e_real, self.effective_modulus, exponent))

    def sphere_a_sp(self, diameter: float) -> float:
        """Charged surface A_sp of a sphere of ``diameter`` [m²]: ``a_sp`` or π D²."""
        return self.a_sp if self.a_sp is not None else math.pi * diameter**2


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
    names = {f.name for f in fields(ImpactParameters)}
    changes: dict[str, Any] = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        key = key.strip()
        if not sep:
            raise CaseError(f"--set {pair}: expected KEY=VALUE")
        if key not in names:
            raise CaseError(f"--set {key}: unknown key; allowed: {', '.join(sorted(names))}")
        if key in _STRING_FIELDS:
            changes[key] = value.strip()
            continue
        try:
            changes[key] = float(value)
        except ValueError:
            raise CaseError(f"--set {key}={value}: expected a number") from None
    return replace(params, **changes)


@dataclass(frozen=True)
class ImpactPlan:
    """What both engines run: N impacts of one sphere on the plate (SI units).

    Built by :func:`plan_impacts`; every derived number is a field or property here.
    """

    diameter: float
    velocity: float
    impacts: int
    restitution: float
    params: ImpactParameters
    mass: float
    """Sphere mass ρ π D³ / 6 [kg]."""
    max_overlap: float
    """Undamped Hertz δ_max at the simulated modulus [m]."""
    contact_time: float
    """Undamped Hertz contact time t_c [s]."""
    timestep: float
    """``timestep_fraction`` × Rayleigh time [s]."""
    steps: int
    """Steps of one impact, ``ceil((gap0 / v + 2 t_c) / dt) + 10``."""

    @property
    def radius(self) -> float:
        """Sphere radius D / 2 [m]."""
        return 0.5 * self.diameter

    @property
    def gap0(self) -> float:
        """Start gap between sphere and plate, 2 δ_max [m]."""
        return START_GAP_OVERLAPS * self.max_overlap

    @property
    def z0(self) -> float:
        """Start height of the sphere centre above the plate z = 0 [m]."""
        return self.radius + self.gap0

    @property
    def plate_half(self) -> float:
        """Half the side of the square plate, 5 D [m]."""
        return PLATE_HALF_DIAMETERS * self.diameter

    @property
    def skin(self) -> float:
        """Neighbour skin, R / 2 [m]."""
        return SKIN_RADII * self.radius

    @property
    def a_sp(self) -> float:
        """Charged surface of the sphere A_sp [m²]."""
        return self.params.sphere_a_sp(self.diameter)


def plan_impacts(
    diameter: float,
    velocity: float,
    impacts: int = 1,
    restitution: float = 1.0,
    params: ImpactParameters | None = None,
) -> ImpactPlan:
    """Check the arguments and derive the plan (parameters of :func:`impact_experiment`).

    Raises
    ------
    CaseError
        For a diameter or velocity that is not > 0, N < 1 or a restitution outside (0, 1].
    """
    if not diameter > 0 or not math.isfinite(diameter):
        raise CaseError(f"--diameter {diameter}: must be a finite number > 0 (m)")
    if not velocity > 0 or not math.isfinite(velocity):
        raise CaseError(f"--velocity {velocity}: must be a finite number > 0 (m/s)")
    if impacts < 1:
        raise CaseError(f"--impacts {impacts}: must be >= 1")
    if not 0.0 < restitution <= 1.0:
        raise CaseError(f"--restitution {restitution}: must be in (0, 1]")
    p = params or ImpactParameters()
    radius = 0.5 * diameter
    mass = p.density * math.pi * diameter**3 / 6.0
    e_eff = p.effective_modulus
    overlap = hertz.hertz_max_overlap(mass, velocity, e_eff, radius)
    t_contact = hertz.hertz_contact_time(mass, velocity, e_eff, radius)
    dt = p.timestep_fraction * hertz.rayleigh_time(
        radius, p.density, p.youngs_particle, p.poisson_particle
    )
    gap0 = START_GAP_OVERLAPS * overlap
    steps = math.ceil((gap0 / velocity + CONTACT_TIMES * t_contact) / dt) + EXTRA_STEPS
    return ImpactPlan(
        diameter=diameter,
        velocity=velocity,
        impacts=impacts,
        restitution=restitution,
        params=p,
        mass=mass,
        max_overlap=overlap,
        contact_time=t_contact,
        timestep=dt,
        steps=steps,
    )


def q_infinity(diameter: float, params: ImpactParameters) -> float:
    """Equilibrium charge of the sphere against the plate, q∞ = A_sp ε0 Δφ / (ξ z) [C]."""
    sigma = charge_law.equilibrium_charge_density(params.dphi, params.gap_wall, params.image_factor)
    return float(sigma) * params.sphere_a_sp(diameter)


def analytic_first_impact(
    diameter: float, velocity: float, params: ImpactParameters
) -> dict[str, float]:
    """Charge [C], largest overlap [m] and charged area [m²] of one undamped impact.

    Hertz: δ_max = (15 m v² / (16 E* √R))^(2/5) for a sphere on a rigid-mass wall
    (m* = m, R* = R); S_m = π R δ_max times the stiffness correction; Δq from
    :func:`tribodem.physics.charge.wall_transfer` with q0 = 0.
    """
    plan = plan_impacts(diameter, velocity, params=params)
    area = hertz.hertz_contact_area(plan.radius, plan.max_overlap) * params.area_factor()
    dq = charge_law.wall_transfer(
        0.0,
        plan.a_sp,
        area,
        params.k_s,
        params.dphi,
        params.gap_wall,
        params.image_factor,
    )
    return {"charge": float(dq), "max_overlap": float(plan.max_overlap), "max_area": float(area)}
