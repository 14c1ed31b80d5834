"""The :class:`SphereTree` result: N spheres in the polyhedron's body frame."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

__all__ = ["SphereTree"]


@dataclass(frozen=True)
class SphereTree:
    """A multi-sphere particle and the polyhedron it stands for.

    The body frame has its origin at the polyhedron's centre of mass (Mirtich)
    and the axes of the input mesh (no rotation), so LIGGGHTS, given mass and
    inertia with ``use_density``, needs no re-centring.

    Attributes
    ----------
    centers : (n, 3) float
        Sphere centres in the body frame [m].
    radii : (n,) float
        Sphere radii [m], all > 0.
    volume : float
        Polyhedron volume V_p [m³].
    area : float
        Polyhedron surface area A_p [m²].
    center_of_mass : (3,) float
        Polyhedron centre of mass in the input mesh's frame [m]; body = input − this.
    inertia_per_density : (3, 3) float
        Polyhedron inertia tensor about its centre of mass at unit density
        [m⁵ = kg m² / (kg m⁻³)], products with a minus sign (I_xy = −∫ x y dV).
    fit : str
        ``"cover"`` (Bradshaw-O'Sullivan covering spheres) or ``"volume"``
        (volume-matched refinement).
    n_seeds : int
        Surface seeds used (after adaptive refinement).
    time_s : float
        Wall time of the build [s].
    """

    centers: NDArray
    radii: NDArray
    volume: float
    area: float
    center_of_mass: NDArray
    inertia_per_density: NDArray
    fit: str
    n_seeds: int
    time_s: float
    params: dict = field(default_factory=dict)

    @property
    def nspheres(self) -> int:
        """Number of spheres N."""
        return len(self.radii)

    @property
    def a_sp(self) -> float:
        """Surface area per primary sphere A_sp = A_p / N [m²] (docs/model.md#condenser-model)."""
        return self.area / self.nspheres

    @cached_property
    def spheres(self) -> NDArray:
        """(n, 4) float: rows ``[x, y, z, r]`` [m]."""
        return np.column_stack([self.centers, self.radii])

    def mass(self, density: float) -> float:
        """Polyhedron mass at ``density`` [kg m⁻³] → [kg]."""
        return density * self.volume

    def inertia(self, density: float) -> NDArray:
        """(3, 3) inertia tensor about the COM at ``density`` [kg m²]."""
        return density * self.inertia_per_density
