"""Derived quantities of a case: geometry, timestep in seconds, step counts, fill checks.

:func:`resolve_case` builds every particle kind's geometry
(:mod:`tribodem.case.geometry`) and the drum mesh, then computes what the deck and the
analyses need and refuses cases that cannot run:

- the timestep limit (docs/model.md#dem-contact): ``dt ≤ RAYLEIGH_LIMIT · t_R`` with t_R the
Rayleigh time
  of the smallest primary sphere at the DEM modulus (Thornton 2015 eq. 2.55), and
  ``dt ≤ t_c / HERTZ_MIN_STEPS`` with t_c the Hertz contact time of a particle hitting
  the wall (or another particle) at the characteristic speed max(ω D/2, √(2 g D));
- the fill (docs/model.md#particle-shape): N V_p / V_drum below :data:`MAX_FILL`, and each particle
smaller
  than the drum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from tribodem.case.geometry import KindGeometry, kind_geometry
from tribodem.case.model import Case, ParticleKind
from tribodem.constants import GRAVITY
from tribodem.errors import CaseError
from tribodem.mesh.drum import DrumMesh, make_drum
from tribodem.physics.hertz import (
    effective_mass,
    effective_modulus,
    hertz_contact_time,
    rayleigh_time,
)

__all__ = [
    "HERTZ_MIN_STEPS",
    "MAX_FILL",
    "RAYLEIGH_LIMIT",
    "ResolvedCase",
    "ResolvedKind",
    "resolve_case",
]

RAYLEIGH_LIMIT = 0.3
"""Largest stable timestep as a fraction of the Rayleigh time [-] (0.1-0.3 is usual in DEM)."""
HERTZ_MIN_STEPS = 10
"""Fewest timesteps per Hertz impact at the characteristic speed [-]."""
INT32_MAX = 2**31 - 1
"""Largest LIGGGHTS output interval (thermo, dump, restart are 32-bit ints) [steps]."""
MAX_FILL = 0.5
"""Largest fill ratio N V_p / V_drum accepted [-]: random loose packing is ~0.55, and the
particles must first be inserted without overlap."""


@dataclass(frozen=True)
class ResolvedKind:
    """One particle kind with its geometry and atom type (SI units)."""

    kind: ParticleKind
    atom_type: int
    geometry: KindGeometry

    @property
    def mass(self) -> float:
        """Particle mass [kg]."""
        return self.geometry.mass(self.kind.density)

    @property
    def inertia(self) -> np.ndarray:
        """(3, 3) inertia tensor about the centre of mass [kg m²]."""
        return self.geometry.inertia(self.kind.density)

    @property
    def natoms(self) -> int:
        """Primary spheres of all particles of this kind."""
        return self.kind.count * self.geometry.nspheres


@dataclass(frozen=True)
class ResolvedCase:
    """A :class:`Case` with geometry and every derived quantity.

    Attributes
    ----------
    case : Case
    kinds : tuple of ResolvedKind
        In atom-type order.
    drum_mesh : DrumMesh
    """

    case: Case
    kinds: tuple[ResolvedKind, ...]
    drum_mesh: DrumMesh

    @cached_property
    def rayleigh_time(self) -> float:
        """Rayleigh time of the smallest primary sphere at the DEM modulus [s]."""
        return min(
            rayleigh_time(
                k.geometry.r_min,
                k.kind.density,
                self.case.sim_modulus(k.kind.youngs_modulus),
                k.kind.poisson_ratio,
            )
            for k in self.kinds
        )

    @cached_property
    def impact_speed(self) -> float:
        """Characteristic impact speed max(ω D/2, √(2 g D)) [m/s]."""
        drum = self.case.drum
        return max(drum.wall_speed, math.sqrt(2.0 * GRAVITY * drum.diameter))

    @cached_property
    def hertz_time(self) -> float:
        """Shortest Hertz contact time at :attr:`impact_speed`, wall or pair [s]."""
        c, drum, v = self.case, self.case.drum, self.impact_speed
        times = []
        for a in self.kinds:
            ea, r = c.sim_modulus(a.kind.youngs_modulus), a.geometry.r_min
            e_wall = effective_modulus(
                ea, a.kind.poisson_ratio, c.sim_modulus(drum.youngs_modulus), drum.poisson_ratio
            )
            times.append(hertz_contact_time(a.mass, v, e_wall, r))
            for b in self.kinds:
                eb = c.sim_modulus(b.kind.youngs_modulus)
                e_pair = effective_modulus(ea, a.kind.poisson_ratio, eb, b.kind.poisson_ratio)
                r_pair = r * b.geometry.r_min / (r + b.geometry.r_min)
                times.append(hertz_contact_time(effective_mass(a.mass, b.mass), v, e_pair, r_pair))
        return min(times)

    @cached_property
    def timestep_limit(self) -> float:
        """Largest stable timestep min(0.3 t_R, t_c/10) [s]."""
        return min(RAYLEIGH_LIMIT * self.rayleigh_time, self.hertz_time / HERTZ_MIN_STEPS)

    @cached_property
    def timestep(self) -> float:
        """The DEM timestep [s]."""
        run = self.case.run
        if run.timestep_seconds is not None:
            return run.timestep_seconds
        assert run.timestep_rayleigh is not None
        return run.timestep_rayleigh * self.rayleigh_time

    def steps(self, seconds: float) -> int:
        """Whole timesteps in ``seconds`` of simulated time (at least 1)."""
        return max(1, round(seconds / self.timestep))

    @property
    def rotate_steps(self) -> int:
        """Steps of the rotation (charging) phase."""
        return self.steps(self.case.run.duration)

    @property
    def thermo_steps(self) -> int:
        """Steps T between thermo rows (a tenth of the dump period unless given), at most
        the dump period."""
        run = self.case.run
        t = run.thermo_interval or run.dump_interval / 10.0
        dump = min(self.steps(run.dump_interval), INT32_MAX)
        return max(1, min(self.steps(t), dump))

    @property
    def dump_steps(self) -> int:
        """Steps D between dumps: ``run.dump_interval`` rounded to a whole multiple of
        :attr:`thermo_steps` (D = m T, m ≥ 1), so every dump step has a thermo row; below
        2**31 (LIGGGHTS output intervals are 32-bit ints)."""
        t = self.thermo_steps
        m = max(1, round(self.steps(self.case.run.dump_interval) / t))
        return t * min(m, INT32_MAX // t)

    @property
    def restart_steps(self) -> int:
        """Steps between restart files: ``run.restart_interval`` rounded to a whole multiple
        of :attr:`dump_steps` (a resume starts on a dump step), at most the rotation rounded
        up to a dump step, and below 2**31 (LIGGGHTS reads the interval as a 32-bit int:
        100 s at dt = 3e-8 s overflowed it and silenced every thermo row and dump)."""
        d = self.dump_steps
        m = max(1, round(self.steps(self.case.run.restart_interval) / d))
        return d * min(m, -(-self.rotate_steps // d), INT32_MAX // d)

    @property
    def settle_check_steps(self) -> int:
        """Steps between two checks of the settling criterion (a multiple of thermo)."""
        n = self.steps(self.case.run.settle_check_interval)
        return max(self.thermo_steps, n - n % self.thermo_steps)

    @property
    def settle_min_time(self) -> float:
        """Earliest end of settling: given, or the free-fall time √(2 D / g) [s]."""
        t = self.case.run.settle_min_time
        return t if t >= 0 else math.sqrt(2.0 * self.case.drum.diameter / GRAVITY)

    @property
    def natoms(self) -> int:
        """Primary spheres in the whole bed."""
        return sum(k.natoms for k in self.kinds)

    @property
    def particle_volume(self) -> float:
        """Σ N V_p over kinds [m³]."""
        return sum(k.kind.count * k.geometry.descriptors.volume for k in self.kinds)

    @property
    def fill_ratio(self) -> float:
        """N V_p / V_drum with the polygonal drum volume [-] (docs/model.md#particle-shape)."""
        return self.particle_volume / self.drum_mesh.volume

    @property
    def insert_radius(self) -> float:
        """Radius of the insertion cylinder: the drum polygon's inscribed circle, less 1 % [m]."""
        return 0.99 * self.case.drum.radius * math.cos(math.pi / self.drum_mesh.segments)


def check_resolved(res: ResolvedCase) -> None:
    """Refuse a timestep above the stable limit (unless forced) and fills that cannot fit.

    Raises
    ------
    CaseError
        One line per problem.
    """
    c = res.case
    src = c.source or "<case>"
    problems = []
    if res.rotate_steps > INT32_MAX:
        problems.append(
            f"{src} [run] duration = {c.run.duration:g} s: {res.rotate_steps:,} steps of "
            f"{res.timestep:.3g} s, more than LIGGGHTS runs in one go (2**31 - 1); shorten "
            "run.duration or raise the timestep (run.stiffness_scale, run.timestep)"
        )
    if res.timestep > res.timestep_limit and not c.run.force_timestep:
        which = (
            "0.3 × the Rayleigh time"
            if res.timestep_limit == RAYLEIGH_LIMIT * res.rayleigh_time
            else f"1/{HERTZ_MIN_STEPS} of the Hertz impact time"
        )
        problems.append(
            f"{src} [run] timestep = {c.run.timestep_spec!r}: {res.timestep:.3g} s is above the "
            f"stable limit {res.timestep_limit:.3g} s ({which}; Rayleigh time "
            f"{res.rayleigh_time:.3g} s at E × {c.run.stiffness_scale:g}); lower it (e.g. "
            f"'0.15 rayleigh'), lower run.stiffness_scale, or pass --force-timestep / set "
            "run.force_timestep = true"
        )
    for k in res.kinds:
        bd = 2.0 * k.geometry.bounding_radius
        if bd >= 0.5 * min(c.drum.diameter, c.drum.length):
            problems.append(
                f"{src} [particles] {k.kind.name}: a particle {bd:.3g} m across does "
                f"not fit a drum {c.drum.diameter:g} m × {c.drum.length:g} m (needs "
                "< half the smaller one); check particles.scale and drum.diameter"
            )
    if res.fill_ratio > MAX_FILL:
        counts = " + ".join(
            f"{k.kind.count} × {k.geometry.descriptors.volume:.3g} m³" for k in res.kinds
        )
        problems.append(
            f"{src} [particles] count: fill ratio {res.fill_ratio:.3f} ({counts} in a "
            f"drum of {res.drum_mesh.volume:.3g} m³) cannot fit: at most {MAX_FILL} "
            "can be inserted and packed; lower count or enlarge the drum"
        )
    if problems:
        raise CaseError("\n  ".join(problems))


def resolve_case(case: Case, check: bool = True, use_cache: bool = True) -> ResolvedCase:
    """Build the geometry of ``case`` and compute its derived quantities.

    Parameters
    ----------
    case : Case
    check : bool
        Run :func:`check_resolved` (timestep limit, fill).
    use_cache : bool
        Use the on-disk sphere-tree cache.

    Raises
    ------
    CaseError
        From :func:`check_resolved`, or a drum triangle count that is impossible.
    """
    from tribodem.errors import MeshError

    try:
        drum_mesh = make_drum(
            case.drum.diameter,
            case.drum.length,
            case.drum.triangles,
            segments=case.drum.segments or None,
        )
    except MeshError as exc:
        raise CaseError(
            f"{case.source or '<case>'} [drum] triangles = {case.drum.triangles}"
            f"{f', segments = {case.drum.segments}' if case.drum.segments else ''}: {exc}"
        ) from None
    kinds = tuple(
        ResolvedKind(
            kind=k, atom_type=i + 1, geometry=kind_geometry(k, case.seed + i, use_cache=use_cache)
        )
        for i, k in enumerate(case.particles)
    )
    res = ResolvedCase(case=case, kinds=kinds, drum_mesh=drum_mesh)
    if check:
        check_resolved(res)
    return res
