"""Write a sphere tree as JSON and as a LIGGGHTS multisphere template.

LIGGGHTS 3.8 ``fix particletemplate/multisphere ... spheres file F scale 1.0
... mass M inertia_tensor Ixx Ixy Ixz Iyy Iyz Izz use_density`` reads the six
upper-triangle elements of the inertia *tensor* about the centre of mass in
the template frame, products of inertia with their minus sign,
I_xy = −∫ρ x y dV (the same convention as ``MassProperties.inertia``; checked
by running LIGGGHTS, tests/spheretree/test_liggghts_template.py). With
``use_density`` it does not re-centre the spheres: ours are already about the
polyhedron's centre of mass.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tribodem.errors import SphereTreeError
from tribodem.spheretree.report import FitReport
from tribodem.spheretree.tree import SphereTree

__all__ = ["LiggghtsTemplate", "inertia6", "tree_to_dict", "write_json", "write_liggghts_template"]


@dataclass(frozen=True)
class LiggghtsTemplate:
    """What a deck needs to declare one multisphere template.

    Attributes
    ----------
    path : Path
        The sphere file (``x y z r`` per line, metres).
    nspheres : int
    mass : float
        Polyhedron mass [kg] at ``density``.
    density : float
        [kg m⁻³].
    volume : float
        Polyhedron volume V_p [m³].
    inertia : tuple of 6 float
        (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) about the COM [kg m²], LIGGGHTS order
        and sign convention.
    area : float
        Polyhedron area A_p [m²].
    a_sp : float
        A_p / N [m²].
    """

    path: Path
    nspheres: int
    mass: float
    density: float
    volume: float
    inertia: tuple[float, float, float, float, float, float]
    area: float
    a_sp: float

    def fix_arguments(self, template_type: int = 1, ntry: int = 1000000) -> str:
        """Tail of ``fix particletemplate/multisphere`` after ``density constant RHO``.

        ``nspheres N ntry M spheres file F scale 1.0 type T mass M inertia_tensor
        Ixx Ixy Ixz Iyy Iyz Izz use_density``, numbers in full (repr) precision;
        ``template_type`` is the template's ``type`` (1..number of templates).
        """
        i = " ".join(repr(float(x)) for x in self.inertia)
        return (
            f"nspheres {self.nspheres} ntry {ntry} spheres file {self.path} scale 1.0 "
            f"type {template_type} mass {self.mass!r} inertia_tensor {i} use_density"
        )


def inertia6(tensor: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """(Ixx, Ixy, Ixz, Iyy, Iyz, Izz) of a symmetric 3×3 tensor, LIGGGHTS' order."""
    t = np.asarray(tensor, dtype=np.float64)
    return (
        float(t[0, 0]),
        float(t[0, 1]),
        float(t[0, 2]),
        float(t[1, 1]),
        float(t[1, 2]),
        float(t[2, 2]),
    )


def write_liggghts_template(tree: SphereTree, path: str | Path, density: float) -> LiggghtsTemplate:
    """Write the LIGGGHTS sphere file and return the template's properties.

    Parameters
    ----------
    tree : SphereTree
    path : str or Path
        Output sphere file; one ``x y z r`` line per sphere [m], ``repr``
        precision (round-trips exactly), ``#`` header comments.
    density : float
        Particle density [kg m⁻³] (gives the mass and inertia written).

    Returns
    -------
    LiggghtsTemplate

    Raises
    ------
    SphereTreeError
        Non-positive density.
    """
    if not (np.isfinite(density) and density > 0):
        raise SphereTreeError(f"density: got {density!r}; must be a positive number [kg/m^3]")
    path = Path(path)
    lines = [
        f"# tribodem multisphere template: {tree.nspheres} spheres, x y z r [m], "
        "body frame (origin = polyhedron centre of mass)",
        f"# fit {tree.fit}; polyhedron volume {tree.volume!r} m^3, area {tree.area!r} m^2",
    ]
    lines += [" ".join(repr(float(v)) for v in row) for row in tree.spheres]
    path.write_text("\n".join(lines) + "\n")
    return LiggghtsTemplate(
        path=path,
        nspheres=tree.nspheres,
        mass=tree.mass(density),
        density=float(density),
        volume=tree.volume,
        inertia=inertia6(tree.inertia(density)),
        area=tree.area,
        a_sp=tree.a_sp,
    )


def tree_to_dict(tree: SphereTree, report: FitReport | None = None) -> dict:
    """JSON-ready dict: ``spheres``, ``metrics`` (if a report is given), ``time_s`` and more.

    Inertia is given per unit density (``inertia_per_density``, [m⁵], LIGGGHTS
    order) so the deck scales it by the case's density.
    """
    out = {
        "spheres": [[float(v) for v in row] for row in tree.spheres],
        "nspheres": tree.nspheres,
        "fit": tree.fit,
        "volume": tree.volume,
        "area": tree.area,
        "a_sp": tree.a_sp,
        "center_of_mass": [float(v) for v in tree.center_of_mass],
        "inertia_per_density": list(inertia6(tree.inertia_per_density)),
        "n_seeds": tree.n_seeds,
        "params": tree.params,
        "time_s": tree.time_s,
    }
    if report is not None:
        out["metrics"] = report.metrics()
    return out


def write_json(tree: SphereTree, path: str | Path, report: FitReport | None = None) -> Path:
    """Write :func:`tree_to_dict` to ``path`` (floats round-trip exactly)."""
    path = Path(path)
    path.write_text(json.dumps(tree_to_dict(tree, report), indent=1) + "\n")
    return path
