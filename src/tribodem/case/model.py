"""The frozen :class:`Case` dataclass: one validated case file, SI units.

A :class:`Case` holds exactly what the TOML file says (with defaults from
:mod:`tribodem.case.schema` filled in and ``--set`` overrides applied). Quantities
that need no geometry are properties here (drum angular velocity, the timestep when
given in seconds); those that need the particle meshes and sphere trees (the timestep
as a fraction of the Rayleigh time, fill ratio, masses) come from
:func:`tribodem.case.resolve.resolve_case`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Case", "ChargeModel", "Drum", "ParticleKind", "RunControl"]


@dataclass(frozen=True)
class ParticleKind:
    """One ``[[particles]]`` entry: one atom type of the deck.

    Attributes
    ----------
    name : str
        Kind name (``p1``, ``p2`` ... unless given).
    shape : str
        Preset of :mod:`tribodem.mesh.shapes` or an absolute mesh path.
    scale : float
        Coordinate factor applied to a mesh file [-].
    count : int
        Number of particles.
    spheres : int
        Primary spheres per particle n_p (1: a true sphere).
    sphere_fit : str
        ``"volume"`` or ``"cover"`` (see :func:`tribodem.spheretree.build_sphere_tree`).
    sphere_seeds : int
        Surface seeds of the sphere-tree fit.
    sphere_min_radius : float
        Smallest radius of the volume fit as a fraction of D_v [-].
    density : float
        ρ [kg/m³].
    youngs_modulus : float
        Real Young's modulus E [Pa] (the DEM uses E × ``run.stiffness_scale``).
    poisson_ratio, restitution, friction : float
        ν, e and μ [-].
    work_function : float
        φ [V].
    """

    name: str
    shape: str
    scale: float
    count: int
    spheres: int
    sphere_fit: str
    sphere_seeds: int
    sphere_min_radius: float
    density: float
    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    friction: float
    work_function: float

    @property
    def is_preset(self) -> bool:
        """Whether ``shape`` names a generator preset rather than a mesh file."""
        return not any(
            self.shape.lower().endswith(ext) for ext in (".stl", ".obj", ".ply", ".off", ".glb")
        )


@dataclass(frozen=True)
class Drum:
    """The ``[drum]`` table: a closed cylinder about x rotating at ``rpm``
    (docs/model.md#drum-and-drum-motion).

    Attributes
    ----------
    diameter, length : float
        Inner diameter and axial length [m].
    triangles : int
        Triangle count of the wall mesh.
    rpm : float
        Rotation speed [1/min] about +x.
    youngs_modulus, poisson_ratio, density : float
        Real wall material [Pa], [-], [kg/m³].
    work_function : float
        φ_wall [V].
    restitution, friction : float
        Particle-wall e and μ [-].
    motion : str
        ``"rotate"``: the mesh rotates rigidly about x at ω (``fix move/mesh rotate``);
        ``"surface"``: the mesh stays put with the surface velocity ω × r
        (``surface_ang_vel``). See docs/refdem.md and docs/fix_tribocharge.md.
    segments : int
        Polygon sides n of the mesh; 0: the largest n the triangle count allows
        (:func:`tribodem.mesh.drum.make_drum`).
    end_caps : str
        ``"separate"``: two wall meshes (cylinder ``drum``, end caps ``caps``);
        ``"merged"``: one; ``"auto"``: separate under the fresh-area law
        (:attr:`Case.separate_caps`, docs/model.md#corners-of-a-mesh).
    """

    diameter: float
    length: float
    triangles: int
    rpm: float
    youngs_modulus: float
    poisson_ratio: float
    density: float
    work_function: float
    restitution: float
    friction: float
    motion: str = "rotate"
    segments: int = 0
    end_caps: str = "auto"

    @property
    def radius(self) -> float:
        """Inner radius D/2 [m]."""
        return 0.5 * self.diameter

    @property
    def omega(self) -> float:
        """Angular velocity 2π rpm / 60 [rad/s]."""
        return 2.0 * math.pi * self.rpm / 60.0

    @property
    def period(self) -> float:
        """Time of one revolution 60 / rpm [s] (``math.inf`` at rest)."""
        return 60.0 / self.rpm if self.rpm > 0.0 else math.inf

    @property
    def wall_speed(self) -> float:
        """Tangential wall speed ω D/2 [m/s]."""
        return self.omega * self.radius

    @property
    def cylinder_volume(self) -> float:
        """π D² L / 4 of the ideal cylinder [m³]."""
        return math.pi * self.radius**2 * self.length


@dataclass(frozen=True)
class ChargeModel:
    """The ``[charge]`` table (docs/model.md#condenser-model).

    Attributes
    ----------
    k_s : float
        Charge transfer coefficient [C m⁻² V⁻¹].
    gap_wall, gap_particle : float
        Cut-off gaps z [m].
    image_factor : float
        ξ of wall contacts [-].
    stiffness_correction : str
        ``"impact"``, ``"quasistatic"``, ``"hybrid"`` (impact for a plain collision,
        quasi-static for a contact segment that touched a rolling renewal;
        docs/model.md#hybrid-correction) or ``"none"``; applied only when the DEM
        modulus is reduced (see :attr:`Case.area_correction`).
    gain_cap : float
        Largest gain applied per transfer (0: no cap) [-].
    rolling_renewal : float
        Rolling-renewal factor F [-]: while a contact endures, its rolled surface length
        L += R |dn - dt ω × n| per step (pair: the larger of both spheres); at L ≥ F·2a,
        a = √(S/π), the charge moves as at a separation (docs/fix_tribocharge.md). 0: off.
    law : str
        Charge law (docs/model.md#charge-laws): ``"collision"`` (Eq. 4 once per
        collision) or ``"fresh_area"`` (Δq = k_s ΔS_fresh ΔV per step,
        docs/model.md#fresh-area-law).
    area_share : str
        Charged area per primary sphere (docs/model.md#area-share-of-a-primary-sphere):
        ``"equal"`` (A_p/N, Eq. 3) or ``"exposed"`` (each sphere's share of the union's
        exposed surface, :mod:`tribodem.physics.area_share`).
    fresh_travel : str
        Travel rule of the fresh-area law (docs/model.md#travel-at-the-footprints-resolution):
        ``"path"`` or ``"footprint"``.
    contact_radius : str
        Radius of the fresh-area contact (docs/model.md#contact-radius-of-the-fresh-area-law):
        ``"sphere"`` (each primary sphere's) or ``"particle"`` (the kind's D_v/2).
    wall_travel : str
        Travel of a wall contact under the fresh-area law (docs/model.md#travel-over-the-wall):
        ``"sphere"`` (over the sphere's surface) or ``"either"`` (the larger of that and the
        travel over the wall's surface, in the wall's frame).
    """

    k_s: float
    gap_wall: float
    gap_particle: float
    image_factor: float
    stiffness_correction: str
    gain_cap: float
    rolling_renewal: float = 0.0
    law: str = "collision"
    area_share: str = "equal"
    fresh_travel: str = "path"
    contact_radius: str = "sphere"
    wall_travel: str = "sphere"


@dataclass(frozen=True)
class RunControl:
    """The ``[run]`` table: settling, duration, timestep and output cadence.

    Attributes
    ----------
    settle_velocity : float
        Settling criterion on the largest sphere speed [m/s].
    settle_min_time, settle_max_time, settle_check_interval : float
        Earliest end (-1: free fall time), give-up time and check period of settling [s].
    duration : float
        Simulated time of the rotation phase [s].
    timestep_seconds : float or None
        The timestep when given in seconds [s].
    timestep_rayleigh : float or None
        The timestep when given as a fraction of the Rayleigh time [-].
    force_timestep : bool
        Accept a timestep above the stable limit.
    stiffness_scale : float
        DEM modulus / real modulus [-].
    dump_interval, restart_interval, thermo_interval : float
        Output periods [s] (thermo 0: a tenth of the dump period).
    vtk : bool
        Also write VTK dumps.
    processors : str
        ``"auto"`` or a LIGGGHTS ``processors`` grid ``"Px Py Pz"`` (tribodem.deck.grid).
    """

    settle_velocity: float
    settle_min_time: float
    settle_max_time: float
    settle_check_interval: float
    duration: float
    timestep_seconds: float | None
    timestep_rayleigh: float | None
    force_timestep: bool
    stiffness_scale: float
    dump_interval: float
    restart_interval: float
    thermo_interval: float
    vtk: bool
    processors: str = "auto"

    @property
    def timestep_spec(self) -> str | float:
        """The timestep as the case file writes it (seconds or ``"<f> rayleigh"``)."""
        if self.timestep_seconds is not None:
            return self.timestep_seconds
        return f"{self.timestep_rayleigh!r} rayleigh"


@dataclass(frozen=True)
class Case:
    """A validated case: every parameter of one simulation (SI units).

    Attributes
    ----------
    name : str
        Case name.
    seed : int
        Master random seed; kind k's shape uses ``seed + k - 1``.
    description : str
        Free text.
    particles : tuple of ParticleKind
        Kinds in atom-type order (kind k is atom type k; the drum is type len + 1).
    drum : Drum
    charge : ChargeModel
    run : RunControl
    source : str
        The case file it was read from ("" if built in code).
    overrides : tuple of str
        The ``table.key=value`` overrides applied, in order.
    """

    name: str
    seed: int
    description: str
    particles: tuple[ParticleKind, ...]
    drum: Drum
    charge: ChargeModel
    run: RunControl
    source: str = ""
    overrides: tuple[str, ...] = ()

    @property
    def n_types(self) -> int:
        """Atom types of the deck: one per particle kind plus the drum wall."""
        return len(self.particles) + 1

    @property
    def drum_type(self) -> int:
        """Atom type of the drum wall (the last one)."""
        return len(self.particles) + 1

    @property
    def area_correction(self) -> str:
        """Stiffness correction the fix applies: ``"none"`` unless the modulus is reduced.

        Under ``law = "fresh_area"`` always ``"impact"`` (docs/model.md#inputs-per-step: S
        impact-corrected, a from the force at the real modulus, so the engines need the
        real moduli; at stiffness_scale 1 both factors are exactly 1)."""
        if self.charge.law == "fresh_area":
            return "impact"
        return "none" if self.run.stiffness_scale == 1.0 else self.charge.stiffness_correction

    @property
    def separate_caps(self) -> bool:
        """Whether the drum is two wall meshes, cylinder and end caps: ``[drum] end_caps =
        "separate"``, or ``"auto"`` under ``law = "fresh_area"``
        (docs/model.md#corners-of-a-mesh). The collision law's ``auto`` keeps the one mesh
        of earlier versions (its decks unchanged)."""
        caps = self.drum.end_caps
        return caps == "separate" or (caps == "auto" and self.charge.law == "fresh_area")

    def sim_modulus(self, real: float) -> float:
        """Young's modulus used in the DEM for a real modulus ``real`` [Pa]."""
        return real * self.run.stiffness_scale
