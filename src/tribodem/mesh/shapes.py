"""Irregular particle meshes that hit target descriptors (issue 2 item 6,
docs/model.md#particle-shape).

``make_shape(name_or_targets, seed)`` returns a closed, outward triangle mesh
(4,500 triangles) whose D_max and volume equal the targets to ~1e-12 and whose
area is within ~1e-6 of the target (required: 3 %). Presets are the paper's
particles (Pei, Wu & Adams 2015, Tables 1-2) and a sphere.

Method: a seeded random star-shaped family r(u) on a geodesic sphere (broad
lumps, dimples, planar facets, axial stretch; :mod:`tribodem.mesh.shape_family`)
is fitted to the scale-free pair ρ = D_max / D_v, ψ = sphericity
(:mod:`tribodem.mesh.shape_fit`), centred on its centre of mass, turned to its
principal axes and scaled to the target volume. If a drawn family cannot reach
the target, further families are drawn from the same generator.

Reachable targets: besides the hard limits D_max > D_v (isodiametric
inequality) and A > π^(1/3) (6 V)^(2/3) (isoperimetric inequality), the family
covers a band in (ρ, ψ): it needs ρ − 1 ≳ 2 (1 − ψ) (rougher members
overshoot D_max), and ψ below its smoothest member at that ρ (near the prolate
spheroid's sphericity). Seed 0 reaches, e.g., ρ = 1.02 for ψ 0.995, 1.05 for
0.99-0.995, 1.1 for 0.97-0.995, 1.2 for 0.90-0.97, 1.3 for 0.85-0.97, 1.5 for
0.80-0.92 and 1.8 for 0.80-0.85. The paper's targets (ρ 1.06-1.35, ψ 0.91-0.99,
ρ − 1 ≈ 3-5 (1 − ψ)) lie well inside: 100 seeds of each preset all fit with
the first family drawn.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import trimesh
from numpy.typing import NDArray

from tribodem.errors import ShapeError
from tribodem.mesh.shape_family import GRID_FREQUENCY, random_family
from tribodem.mesh.shape_fit import FamilyFit, Unreachable, fit_family
from tribodem.mesh.shape_metrics import farthest_pair, volume_area
from tribodem.mesh.shape_sphere import geodesic_sphere

__all__ = ["PRESETS", "ShapeTarget", "make_shape"]

MAX_ATTEMPTS = 6
"""Families drawn per call before giving up on a target."""
AREA_ACCEPT = 1e-3
"""Largest relative area error accepted from one fit (the requirement is 3 %)."""
EXACT_RTOL = 1e-9
"""Checked tolerance on D_max and volume of the returned mesh (required 1e-6)."""
SPHERE_DIAMETER = 4e-4
"""Diameter of the paper's particle V [m] (Table 1)."""


@dataclass(frozen=True)
class ShapeTarget:
    """Target descriptors of a particle, SI units.

    Attributes
    ----------
    dmax : float
        Largest vertex-to-vertex distance D_max [m].
    volume : float
        Volume V_p [m³].
    area : float
        Surface area A_p [m²].
    d32 : float or None
        The paper's Sauter diameter for reference [m] (not a target).
    sphericity : float or None
        The paper's sphericity ζ for reference [-] (not a target).
    source : str
        Where the numbers come from.
    """

    dmax: float
    volume: float
    area: float
    d32: float | None = None
    sphericity: float | None = None
    source: str = "custom"

    @property
    def dv(self) -> float:
        """Equivalent-volume diameter (6 V / π)^(1/3) [m]."""
        return (6.0 * self.volume / math.pi) ** (1.0 / 3.0)

    @property
    def implied_sphericity(self) -> float:
        """π^(1/3) (6 V)^(2/3) / A of the targets [-] (docs/model.md#particle-shape)."""
        return math.pi ** (1.0 / 3.0) * (6.0 * self.volume) ** (2.0 / 3.0) / self.area

    @property
    def implied_d32(self) -> float:
        """6 V / A of the targets [m]."""
        return 6.0 * self.volume / self.area


def _sphere_target() -> ShapeTarget:
    """Particle V: the geodesic sphere with the volume of a 0.4 mm ball.

    A polyhedron of diameter d has volume below π d³ / 6 (isodiametric
    inequality), so D_max and V of a true ball cannot both be met; the volume
    (mass) is kept, and D_max = 0.40033 mm, A = 5.028e-7 m² result. Both match
    Table 1 (4×10⁻⁴ m, 3.35e-11 m³, 5.03e-7 m²) to the digits given.
    """
    u, faces = geodesic_sphere(GRID_FREQUENCY)
    volume, area = volume_area(u, faces)
    ball = math.pi / 6.0 * SPHERE_DIAMETER**3
    k = (ball / volume) ** (1.0 / 3.0)
    return ShapeTarget(
        dmax=2.0 * k,  # unit circumradius, antipodal vertices
        volume=ball,
        area=area * k * k,
        d32=4.00e-4,
        sphericity=1.0,
        source="Pei et al. 2015 Table 1, particle V (sphere); geodesic, volume of the 0.4 mm ball",
    )


def _table(dmax: float, volume: float, area: float, d32: float, zeta: float | None, src: str):
    return ShapeTarget(dmax, volume, area, d32, zeta, f"Pei et al. 2015 {src}")


PRESETS: dict[str, ShapeTarget] = {
    "pei2015-dmax-I": _table(4.0e-4, 2.79e-11, 4.51e-7, 3.72e-4, 0.987, "Table 1, particle I"),
    "pei2015-dmax-II": _table(4.0e-4, 2.38e-11, 4.14e-7, 3.45e-4, 0.966, "Table 1, particle II"),
    "pei2015-dmax-III": _table(4.0e-4, 1.84e-11, 3.63e-7, 3.04e-4, 0.928, "Table 1, particle III"),
    "pei2015-dmax-IV": _table(4.0e-4, 1.38e-11, 3.04e-7, 2.71e-4, 0.913, "Table 1, particle IV"),
    # Table 2 gives no sphericity. Its row I is inconsistent: 6 V / A = 3.24e-4 m,
    # not the D_32 = 3.16e-4 m printed; A_p is the target here.
    "pei2015-dv-I": _table(3.48e-4, 1.84e-11, 3.41e-7, 3.16e-4, None, "Table 2, particle I"),
    "pei2015-dv-II": _table(3.67e-4, 1.84e-11, 3.50e-7, 3.15e-4, None, "Table 2, particle II"),
    "pei2015-dv-III": _table(4.00e-4, 1.84e-11, 3.63e-7, 3.04e-4, None, "Table 2, particle III"),
    "pei2015-dv-IV": _table(4.40e-4, 1.84e-11, 3.68e-7, 2.99e-4, None, "Table 2, particle IV"),
    "sphere": _sphere_target(),
}
"""Named targets; ``pei2015-dmax-III`` and ``pei2015-dv-III`` are the same particle."""


def _resolve(name_or_targets: str | ShapeTarget | Mapping[str, float]) -> tuple[str, ShapeTarget]:
    """(label, target) for a preset name, a ShapeTarget or a {dmax, volume, area} mapping."""
    if isinstance(name_or_targets, str):
        if name_or_targets not in PRESETS:
            names = ", ".join(PRESETS)
            raise ShapeError(f"shape {name_or_targets!r}: unknown preset; use one of {names}")
        return name_or_targets, PRESETS[name_or_targets]
    if isinstance(name_or_targets, ShapeTarget):
        same = [name for name, t in PRESETS.items() if t == name_or_targets]
        return (same[0] if same else "custom"), name_or_targets
    if isinstance(name_or_targets, Mapping):
        keys = set(name_or_targets)
        if keys != {"dmax", "volume", "area"}:
            raise ShapeError(
                f"shape targets {sorted(keys)}: need exactly the keys dmax, volume, area"
            )
        try:
            values = {k: float(name_or_targets[k]) for k in ("dmax", "volume", "area")}
        except (TypeError, ValueError) as exc:
            raise ShapeError(
                f"shape targets {dict(name_or_targets)}: not numbers ({exc})"
            ) from None
        return "custom", ShapeTarget(values["dmax"], values["volume"], values["area"])
    raise ShapeError(
        f"shape {name_or_targets!r}: pass a preset name, a ShapeTarget or a dict "
        "with dmax, volume, area"
    )


def check_target(target: ShapeTarget) -> None:
    """Raise ShapeError if no closed surface can have these descriptors."""
    for field in ("dmax", "volume", "area"):
        value = getattr(target, field)
        real = isinstance(value, numbers.Real) and not isinstance(value, bool)
        if not (real and math.isfinite(value) and value > 0):
            raise ShapeError(f"shape target {field} = {value!r}: must be a positive finite number")
    if target.dmax <= target.dv:
        raise ShapeError(
            f"shape target dmax = {target.dmax:.6g} m: must exceed D_v = {target.dv:.6g} m of "
            "the volume (no body is smaller across than the ball of its volume); "
            "raise dmax or lower volume"
        )
    a_ball = math.pi ** (1.0 / 3.0) * (6.0 * target.volume) ** (2.0 / 3.0)
    if target.area <= a_ball:
        raise ShapeError(
            f"shape target area = {target.area:.6g} m²: must exceed {a_ball:.6g} m², the area of "
            "the ball of that volume (sphericity would be > 1); raise area or lower volume"
        )


def make_shape(
    name_or_targets: str | ShapeTarget | Mapping[str, float], seed: int = 0
) -> trimesh.Trimesh:
    """An irregular particle mesh that hits the target descriptors.

    Parameters
    ----------
    name_or_targets : str, ShapeTarget or mapping
        A key of :data:`PRESETS`, a :class:`ShapeTarget`, or a mapping with
        exactly ``dmax`` [m], ``volume`` [m³] and ``area`` [m²].
    seed : int
        Seed of ``np.random.default_rng``; equal seeds give identical meshes.
        Ignored for ``sphere``.

    Returns
    -------
    trimesh.Trimesh
        4,500 triangles, watertight, outward, centred on its centre of mass
        with its principal axes (ascending moments) along x, y, z; D_max and
        volume equal the targets to 1e-9 (relative), area within 0.1 %.
        ``mesh.metadata["tribodem_shape"]`` records name, seed, target and fit.

    Raises
    ------
    ShapeError
        If a target is impossible or outside the generator's reach (the
        message says which way to move it).
    """
    label, target = _resolve(name_or_targets)
    check_target(target)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ShapeError(f"shape seed {seed!r}: must be a non-negative integer")
    if label == "sphere":
        u, faces = geodesic_sphere(GRID_FREQUENCY)
        return _finish(np.array(u), faces, target, label, seed, None)
    rng = np.random.default_rng(int(seed))
    failures: list[Unreachable] = []
    for attempt in range(MAX_ATTEMPTS):
        family = random_family(rng)
        try:
            fit = fit_family(family, target.dmax / target.dv, target.implied_sphericity)
        except Unreachable as exc:
            failures.append(exc)
            far = exc.kind == "rough" and exc.bound - target.implied_sphericity > 0.01
            if attempt >= 1 and (exc.kind in ("compact", "elongated", "smooth") or far):
                break  # well outside the family's reach: more draws will not help
            continue
        if abs(fit.psi / target.implied_sphericity - 1.0) <= AREA_ACCEPT:
            vertices = family.vertices(fit.roughness, fit.elongation)
            return _finish(vertices, family.faces, target, label, seed, fit, attempt)
        failures.append(Unreachable("unstable"))
    raise ShapeError(_unreachable_message(label, target, failures))


def _unreachable_message(label: str, target: ShapeTarget, failures: list[Unreachable]) -> str:
    """One line saying which way the target lies outside the family."""
    what = f"shape {label} (dmax {target.dmax:.4g} m, volume {target.volume:.4g} m³, "
    what += f"area {target.area:.4g} m²)"
    kinds = {f.kind for f in failures}
    rho = target.dmax / target.dv
    a_ball = target.area * target.implied_sphericity
    if "compact" in kinds:
        least = min(f.bound for f in failures if f.kind == "compact")
        return (
            f"{what}: D_max/D_v = {rho:.5f} is below {least:.5f}, that of the generator's "
            f"sphere grid; raise dmax to at least {least * target.dv:.6g} m"
        )
    if "elongated" in kinds:
        return f"{what}: D_max/D_v = {rho:.3f} is beyond the generator's reach; lower dmax"
    if "smooth" in kinds:
        psi = max(f.bound for f in failures if f.kind == "smooth")
        return (
            f"{what}: too smooth for its elongation D_max/D_v = {rho:.3f}; the generator needs "
            f"area >= {a_ball / psi:.4g} m² here; raise area or lower dmax"
        )
    rough = [f.bound for f in failures if f.kind == "rough"]
    if rough:
        return (
            f"{what}: too rough for its elongation D_max/D_v = {rho:.3f}; the generator reaches "
            f"area <= {a_ball / min(rough):.4g} m² here; lower area or raise dmax"
        )
    return f"{what}: the fit did not converge for this seed; try another --seed"


def _finish(
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    target: ShapeTarget,
    label: str,
    seed: int,
    fit: FamilyFit | None,
    attempt: int = 0,
) -> trimesh.Trimesh:
    """Centre, align, scale to the target volume and verify; return the mesh."""
    from tribodem.mesh.descriptors import descriptors
    from tribodem.mesh.mass import mass_properties

    mp = mass_properties(vertices, faces)
    vertices = (vertices - mp.center_of_mass) @ mp.principal_axes
    vertices = _exact_size(vertices, faces, target)
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.array(faces), process=False)
    got = descriptors(mesh)
    for name, have, want in (
        ("volume", got.volume, target.volume),
        ("dmax", got.d_max, target.dmax),
    ):
        if abs(have / want - 1.0) > EXACT_RTOL:
            raise ShapeError(
                f"shape {label} seed {seed}: {name} came out {have:.9g}, target {want:.9g} "
                "(generator failure); try another --seed"
            )
    mesh.metadata["tribodem_shape"] = {
        "name": label,
        "seed": int(seed),
        "target": {"dmax": target.dmax, "volume": target.volume, "area": target.area},
        "roughness": None if fit is None else fit.roughness,
        "elongation": None if fit is None else fit.elongation,
        "attempt": attempt,
        "evaluations": 0 if fit is None else fit.evaluations,
    }
    return mesh


def _exact_size(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], target: ShapeTarget
) -> NDArray[np.float64]:
    """Scale to the target volume; trim D_max by stretches along the D_max pair.

    A stretch by λ along the unit D_max direction e multiplies that pair's length
    by λ and the volume by λ; rescaling to the volume leaves the pair at
    λ^(2/3) its length, so λ = (D_target / D)^(3/2). The fit leaves |λ − 1|
    ~1e-14, so this normally ends after the first check.
    """
    for _ in range(5):
        volume, _area = volume_area(vertices, faces)
        vertices = vertices * (target.volume / volume) ** (1.0 / 3.0)
        i, j, d = farthest_pair(vertices)
        if abs(d / target.dmax - 1.0) <= 1e-13:
            break
        e = (vertices[j] - vertices[i]) / d
        lam = (target.dmax / d) ** 1.5
        vertices = vertices + (lam - 1.0) * (vertices @ e)[:, None] * e[None, :]
    else:
        volume, _area = volume_area(vertices, faces)
        vertices = vertices * (target.volume / volume) ** (1.0 / 3.0)
    return vertices
