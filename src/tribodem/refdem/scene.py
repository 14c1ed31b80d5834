"""Plain dataclasses that describe a reference-DEM scene (SI units).

A :class:`Scene` holds everything the engine needs and nothing it does not:
body templates (primary spheres in the principal frame, polyhedron mass and
principal moments), the bodies' initial state, materials per atom type,
restitution/friction per type pair, wall meshes and the charge model. Atom
types are LIGGGHTS' 1-based type numbers, so the same numbers index both
engines; walls have their own type.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from tribodem.case.schema import SCHEMA
from tribodem.errors import EngineError
from tribodem.refdem.rigid import quat_from_matrix, quat_multiply

__all__ = ["BodyTemplate", "ChargeModel", "Material", "Scene", "WallMesh", "body_template"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Material:
    """Elastic constants of one atom type."""

    youngs_modulus: float
    """E [Pa], as simulated (possibly reduced)."""
    poisson_ratio: float
    """ν [-]."""


@dataclass(frozen=True)
class BodyTemplate:
    """One rigid multi-sphere particle shape.

    ``offsets`` are the primary-sphere centres relative to the centre of mass
    in the principal frame, so the inertia tensor is ``diag(principal_moments)``
    there; ``frame`` is the rotation (columns = principal axes) from that frame
    into the template's own (mesh) frame.
    """

    offsets: Array
    """(n, 3) sphere centres in the principal frame [m]."""
    radii: Array
    """(n,) sphere radii [m]."""
    mass: float
    """Body mass [kg] (of the polyhedron, not of the sphere union)."""
    principal_moments: Array
    """(3,) principal moments of inertia [kg m²]."""
    atom_type: int
    """LIGGGHTS atom type of the primary spheres."""
    a_sp: float | Array = 0.0
    """Charged area per primary sphere [m²]: one value for all (A_sp = A_p / n_p,
    docs/model.md#condenser-model) or (n,) one per sphere (``area_share = "exposed"``,
    docs/model.md#area-share-of-a-primary-sphere)."""
    work_function: float = 0.0
    """Work function φ of the particle material [V]."""
    frame: Array = field(default_factory=lambda: np.eye(3))
    """(3, 3) principal axes (columns) in the template frame [-]."""
    name: str = ""

    @property
    def nspheres(self) -> int:
        return int(self.radii.shape[0])


def body_template(
    centres: Array,
    radii: Array,
    mass: float,
    center_of_mass: Array,
    inertia: Array,
    atom_type: int,
    a_sp: float | Array = 0.0,
    work_function: float = 0.0,
    name: str = "",
) -> BodyTemplate:
    """Template from sphere centres in the mesh frame and the polyhedron's mass properties.

    ``inertia`` (3, 3) about ``center_of_mass`` [kg m²] (as
    ``tribodem.mesh.mass.mass_properties`` returns it) is diagonalised; the
    sphere centres are moved into the principal frame. ``a_sp`` [m²] is one value or one
    per sphere, in the order of ``centres``.
    """
    if np.ndim(a_sp) == 0:
        areas: float | Array = float(a_sp)
    else:
        areas = np.array(a_sp, dtype=float).reshape(-1)
        if areas.shape[0] != np.shape(radii)[0]:
            raise EngineError(
                f"template {name or atom_type}: {areas.shape[0]} a_sp values for "
                f"{np.shape(radii)[0]} spheres; give one per sphere or one for all"
            )
    moments, axes = np.linalg.eigh(np.asarray(inertia, dtype=float))
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    offsets = (np.asarray(centres, dtype=float) - np.asarray(center_of_mass, dtype=float)) @ axes
    return BodyTemplate(
        offsets=offsets,
        radii=np.asarray(radii, dtype=float).copy(),
        mass=float(mass),
        principal_moments=moments,
        atom_type=int(atom_type),
        a_sp=areas,
        work_function=float(work_function),
        frame=axes,
        name=name,
    )


@dataclass(frozen=True)
class WallMesh:
    """A triangle-mesh wall, optionally rotating rigidly about an axis."""

    vertices: Array
    """(nv, 3) vertex positions at t = 0 [m]."""
    faces: NDArray[np.int64]
    """(m, 3) vertex indices, merged vertices."""
    atom_type: int
    """LIGGGHTS atom type of the wall material."""
    work_function: float = 0.0
    """φ_wall [V]."""
    angular_velocity: float = 0.0
    """Rotation rate about ``axis`` through ``origin`` [rad/s] (right-handed)."""
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    move_mesh: bool = True
    """True: the triangles rotate (``fix move/mesh rotate``); False: they stay
    put and only their surface velocity is set (``surface_ang_vel``)."""


StiffnessCorrection = Literal["none", "impact", "quasistatic", "hybrid"]


@dataclass(frozen=True)
class ChargeModel:
    """Parameters of the condenser model, as ``fix tribocharge`` takes them
    (docs/model.md#condenser-model)."""

    k_s: float
    """Charge transfer coefficient [C m⁻² V⁻¹]."""
    gap_wall: float = SCHEMA["charge"]["gap_wall"].default
    """Cut-off gap z sphere-wall [m] (default: the case schema's)."""
    gap_particle: float = SCHEMA["charge"]["gap_particle"].default
    """Cut-off gap z sphere-sphere [m] (default: the case schema's)."""
    image_factor: float = SCHEMA["charge"]["image_factor"].default
    """ξ for sphere-wall transfers [-]."""
    gain_cap: float = 0.0
    """Largest gain applied (a transfer with g > cap is scaled by cap/g); 0: none."""
    stiffness_correction: StiffnessCorrection = "none"
    """Area correction for a reduced modulus: ``impact`` (S x (E*_sim/E*_real)^(2/5)),
    ``quasistatic`` (^(2/3)), ``hybrid`` (docs/model.md#hybrid-correction: S_m uncorrected per
    contact segment, impact factor for a plain collision, quasi-static for a segment that
    touched a renewal; the renewal length from the quasi-static area) or ``none``."""
    youngs_real: dict[int, float] | None = None
    """Real Young's modulus per atom type (walls too) for the area correction [Pa]."""
    rolling_renewal: float = 0.0
    """Rolling-renewal factor F [-]: an enduring contact also transfers (and counts a
    collision) each time F contact diameters 2a of surface have rolled through it
    (``fix tribocharge rolling_renewal F``); 0: off, the docs/model.md#condenser-model model."""
    law: Literal["collision", "fresh_area"] = "collision"
    """Charge law (docs/model.md#charge-laws): ``collision`` (Eq. 4 once per collision) or
    ``fresh_area`` (Δq = k_s ΔS_fresh ΔV each step, docs/model.md#fresh-area-law; needs
    ``stiffness_correction`` ``impact`` or ``none`` and no rolling renewal)."""
    fresh_travel: Literal["path", "footprint"] = "path"
    """Travel rule of the fresh-area law (docs/model.md#travel-at-the-footprints-resolution):
    ``path`` ((a_prev + a) ΔL every step) or ``footprint`` ((a_A + a) d at each jump of the
    point d ≥ 2a from its anchor); only ``path`` with the collision law."""
    contact_radius: dict[int, float] | None = None
    """Curvature radius ρ per atom type [m] that replaces a primary sphere's radius in the
    fresh-area inputs (docs/model.md#contact-radius-of-the-fresh-area-law; ``fix
    tribocharge contact_radius``); a missing type or 0: the sphere's own radius. Only with
    ``law = "fresh_area"``."""
    wall_travel: Literal["sphere", "either"] = "sphere"
    """Travel of a wall contact under the fresh-area law (docs/model.md#travel-over-the-wall):
    ``sphere`` (the contact point's travel over the sphere, p in its body frame) or
    ``either`` (the larger of that and its travel over the wall, w = R_wallᵀ (x + R n̂) in
    the wall's frame [m]; ``fix tribocharge wall_travel``). Only with ``law =
    "fresh_area"``."""


@dataclass
class Scene:
    """Everything the reference engine integrates (initial state included)."""

    templates: list[BodyTemplate]
    body_template: NDArray[np.int64]
    """(nb,) template index of each body."""
    position: Array
    """(nb, 3) centres of mass [m]."""
    quaternion: Array
    """(nb, 4) orientation (w, x, y, z) of the principal frame [-]."""
    materials: dict[int, Material]
    """Material per atom type (particles and walls)."""
    restitution: dict[tuple[int, int], float]
    """Coefficient of restitution per type pair (symmetric) [-]."""
    friction: dict[tuple[int, int], float]
    """Coulomb friction coefficient per type pair (symmetric) [-]."""
    timestep: float
    """dt [s]."""
    velocity: Array | None = None
    omega: Array | None = None
    walls: list[WallMesh] = field(default_factory=list)
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    charge: ChargeModel | None = None
    charge_initial: Array | None = None
    """(nspheres,) initial primary-sphere charges [C]; default zero."""

    @property
    def nbodies(self) -> int:
        return int(self.body_template.shape[0])

    def validate(self) -> None:
        """Raise EngineError for inconsistent shapes or missing type data."""
        nb = self.nbodies
        for name, arr, cols in (("position", self.position, 3), ("quaternion", self.quaternion, 4)):
            if np.shape(arr) != (nb, cols):
                raise EngineError(
                    f"reference scene: '{name}' has shape {np.shape(arr)}, "
                    f"expected ({nb}, {cols}); give one row per body"
                )
        types = {t.atom_type for t in self.templates} | {w.atom_type for w in self.walls}
        for t in types:
            if t not in self.materials:
                raise EngineError(
                    f"reference scene: atom type {t} has no material; add it to 'materials'"
                )
        for a in types:
            for b in types:
                for table, name in ((self.restitution, "restitution"), (self.friction, "friction")):
                    if (a, b) not in table and (b, a) not in table:
                        raise EngineError(f"reference scene: no {name} for type pair ({a}, {b})")


def orientation_from_template_frame(template: BodyTemplate, q_template: Array) -> Array:
    """Quaternion of the principal frame for a body whose template frame has orientation
    ``q_template`` (4,) in space: q = q_template · q(frame)."""
    qf = quat_from_matrix(template.frame)
    return quat_multiply(np.asarray(q_template, dtype=float)[None, :], qf[None, :])[0]
