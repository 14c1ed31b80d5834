"""The case-file schema: every table, key, type, default, unit and allowed range.

This table is the single place defaults live (STYLE §6.5). Each :class:`Field` says
what a key means; :mod:`tribodem.case.validate` checks a parsed TOML document against
it and ``cases/README.md`` documents the same keys. Units are SI throughout.

``plausible`` is a wider sanity window than ``low``/``high``: a value outside it is
refused with a hint about units (a drum diameter of 3 is metres, not millimetres).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["SCHEMA", "TABLES", "Field"]

REQUIRED = object()
"""Sentinel default: the key must be given."""


@dataclass(frozen=True)
class Field:
    """One key of a case table.

    Attributes
    ----------
    kind : str
        ``"str"``, ``"int"``, ``"float"``, ``"bool"`` or ``"timestep"`` (a number in
        seconds or a string ``"<fraction> rayleigh"``).
    default : object
        Value when the key is absent, or :data:`REQUIRED`.
    unit : str
        SI unit shown in messages and docs ("" for dimensionless, "-" for text).
    doc : str
        One-line meaning.
    low, high : float, optional
        Allowed closed range (None: unbounded).
    low_open : bool
        Whether ``low`` itself is excluded (e.g. a diameter must be > 0).
    plausible : (float, float), optional
        Physically sensible window; outside it the value is refused with a units hint.
    choices : tuple of str, optional
        Allowed strings.
    """

    kind: str
    default: Any
    unit: str
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    plausible: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None

    @property
    def required(self) -> bool:
        """Whether the key has no default."""
        return self.default is REQUIRED

    def allowed(self) -> str:
        """Human-readable description of the allowed values."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind == "timestep":
            return "seconds (e.g. 6e-7) or a string '<fraction> rayleigh' (e.g. '0.15 rayleigh')"
        if self.kind == "str":
            return "text"
        if self.kind == "bool":
            return "true or false"
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '≥'} {_number(self.low)}")
        if self.high is not None:
            parts.append(f"≤ {_number(self.high)}")
        rng = " and ".join(parts)
        unit = f" {self.unit}" if self.unit not in ("", "-") else ""
        return f"a{'n' if self.kind == 'int' else ''} {self.kind}{' ' + rng if rng else ''}{unit}"


def _number(x: float) -> str:
    """``x`` as an integer when it is one (up to 2**31), else in %g form."""
    return str(int(x)) if float(x).is_integer() and abs(x) <= 2**31 else f"{x:g}"


_F = Field

CASE = {
    "name": _F("str", REQUIRED, "-", "case name; names the run in run.json and plots"),
    "seed": _F(
        "int", 1, "", "master random seed (shapes, sphere trees, insertion)", low=1, high=2**31 - 1
    ),
    "description": _F("str", "", "-", "free text, copied to run.json"),
}

PARTICLES = {
    "name": _F("str", "", "-", "name of this particle kind (default: p1, p2, ...)"),
    "shape": _F(
        "str",
        REQUIRED,
        "-",
        "a preset of tribodem.mesh.shapes (pei2015-dmax-I..IV, pei2015-dv-I..IV, "
        "sphere) or a mesh file path, relative to the case file",
    ),
    "scale": _F(
        "float",
        1.0,
        "",
        "factor applied to a mesh file's coordinates (1e-3 for mm)",
        low=0.0,
        low_open=True,
    ),
    "count": _F("int", REQUIRED, "", "number of particles of this kind", low=1, high=10**6),
    "spheres": _F("int", 8, "", "primary spheres per particle (1: a true sphere)", low=1, high=64),
    "sphere_fit": _F(
        "str", "volume", "-", "sphere-tree fit of tribodem.spheretree", choices=("volume", "cover")
    ),
    "sphere_seeds": _F(
        "int", 3000, "", "surface seeds of the sphere-tree fit", low=100, high=10**6
    ),
    "sphere_min_radius": _F(
        "float",
        0.05,
        "",
        "smallest primary-sphere radius of the volume fit, as a fraction of D_v (a "
        "tiny sphere sets a tiny timestep: 0.2 costs no IoU on the paper shapes and "
        "lets dt grow up to 7x)",
        low=0.0,
        low_open=True,
        high=0.45,
    ),
    "density": _F(
        "float",
        1500.0,
        "kg/m³",
        "particle density ρ",
        low=0.0,
        low_open=True,
        plausible=(100.0, 3.0e4),
    ),
    "youngs_modulus": _F(
        "float",
        8.7e9,
        "Pa",
        "real Young's modulus E (the DEM uses E × run.stiffness_scale)",
        low=0.0,
        low_open=True,
        plausible=(1.0e5, 1.0e13),
    ),
    "poisson_ratio": _F("float", 0.3, "", "Poisson's ratio ν", low=0.0, high=0.5),
    "restitution": _F(
        "float",
        0.5,
        "",
        "coefficient of restitution with particles of this kind (pairs of kinds use the mean)",
        low=0.0,
        low_open=True,
        high=1.0,
    ),
    "friction": _F(
        "float",
        0.5,
        "",
        "Coulomb friction coefficient with particles of this kind (pairs of kinds use the mean)",
        low=0.0,
        high=10.0,
    ),
    "work_function": _F(
        "float", 4.52, "V", "work function φ", low=0.0, low_open=True, plausible=(1.0, 10.0)
    ),
}

DRUM = {
    "diameter": _F(
        "float", 3.0e-3, "m", "inner diameter", low=0.0, low_open=True, plausible=(1.0e-4, 2.0)
    ),
    "length": _F(
        "float",
        5.0e-3,
        "m",
        "axial length (axis x)",
        low=0.0,
        low_open=True,
        plausible=(1.0e-4, 5.0),
    ),
    "triangles": _F(
        "int", 504, "", "triangle count of the drum mesh, 2·n·(k+1)", low=48, high=10**6
    ),
    "segments": _F(
        "int",
        0,
        "",
        "polygon sides n of the drum mesh (0: the largest n the triangle count allows; "
        "set it for a long drum, whose rings would otherwise become slivers)",
        low=0,
        high=10**5,
    ),
    "rpm": _F("float", 30.0, "1/min", "rotation speed about +x", low=0.0, high=1.0e4),
    "youngs_modulus": _F(
        "float",
        2.1e11,
        "Pa",
        "real Young's modulus of the wall",
        low=0.0,
        low_open=True,
        plausible=(1.0e5, 1.0e13),
    ),
    "poisson_ratio": _F("float", 0.3, "", "Poisson's ratio of the wall", low=0.0, high=0.5),
    "density": _F(
        "float",
        7900.0,
        "kg/m³",
        "wall density (recorded; the wall is rigid)",
        low=0.0,
        low_open=True,
        plausible=(100.0, 3.0e4),
    ),
    "work_function": _F(
        "float",
        4.70,
        "V",
        "work function of the wall",
        low=0.0,
        low_open=True,
        plausible=(1.0, 10.0),
    ),
    "restitution": _F(
        "float",
        0.5,
        "",
        "particle-wall coefficient of restitution",
        low=0.0,
        low_open=True,
        high=1.0,
    ),
    "friction": _F("float", 0.5, "", "particle-wall friction coefficient", low=0.0, high=10.0),
    "motion": _F(
        "str",
        "rotate",
        "-",
        "how the drum turns once settled: rotate (the mesh itself rotates, fix move/mesh "
        "rotate, as in the paper) or surface (a static mesh with a surface velocity, "
        "surface_ang_vel: cheaper, but a carried particle is kicked at every facet vertex)",
        choices=("rotate", "surface"),
    ),
    "end_caps": _F(
        "str",
        "auto",
        "-",
        "wall meshes of the drum (docs/model.md#corners-of-a-mesh): separate (two meshes, the "
        "cylinder 'drum' and both end caps 'caps': an engine makes one contact per sphere "
        "and mesh, so a sphere in the corner of one mesh gets a swinging mean normal that "
        "the fresh-area law counts as travel), merged (one mesh, the decks of earlier "
        "versions) or auto (separate under law fresh_area, merged under the collision law)",
        choices=("auto", "separate", "merged"),
    ),
}

CHARGE = {
    "k_s": _F(
        "float",
        0.02,
        "C/(m² V)",
        "charge transfer coefficient",
        low=0.0,
        low_open=True,
        plausible=(1.0e-8, 10.0),
    ),
    "gap_wall": _F(
        "float",
        130e-9,
        "m",
        "cut-off gap z of sphere-wall contacts",
        low=0.0,
        low_open=True,
        plausible=(1.0e-10, 1.0e-5),
    ),
    "gap_particle": _F(
        "float",
        260e-9,
        "m",
        "cut-off gap z of sphere-sphere contacts",
        low=0.0,
        low_open=True,
        plausible=(1.0e-10, 1.0e-5),
    ),
    "image_factor": _F(
        "float",
        2.0,
        "",
        "image-charge factor ξ of wall contacts",
        low=0.0,
        low_open=True,
        high=10.0,
    ),
    "stiffness_correction": _F(
        "str",
        "impact",
        "-",
        "contact area of the real modulus when stiffness_scale < 1 "
        "(fix tribocharge stiffness_correction; hybrid: impact for a plain collision, "
        "quasi-static for a contact segment that touched a rolling renewal)",
        choices=("impact", "quasistatic", "hybrid", "none"),
    ),
    "gain_cap": _F(
        "float",
        0.0,
        "",
        "largest gain per transfer applied by the fix (0: no cap)",
        low=0.0,
        high=2.0,
    ),
    "rolling_renewal": _F(
        "float",
        0.0,
        "",
        "rolling renewal factor F: an enduring contact counts as a new collision each time "
        "F contact diameters 2a of surface have rolled through it (0: off, the paper's "
        "collision law; fix tribocharge rolling_renewal)",
        low=0.0,
    ),
    "law": _F(
        "str",
        "collision",
        "-",
        "charge law (docs/model.md#charge-laws): collision (Eq. 4 once per collision, the "
        "paper's) or fresh_area (charge in proportion to the contact area new to the contact "
        "episode, growth plus rolled band; needs stiffness_correction impact, no rolling "
        "renewal; fix tribocharge law)",
        choices=("collision", "fresh_area"),
    ),
    "area_share": _F(
        "str",
        "equal",
        "-",
        "charged area A_sp of each primary sphere (docs/model.md#condenser-model): equal "
        "(A_p/N for every sphere, the paper's Eq. 3) or exposed (A_p times the sphere's share "
        "of the union's exposed surface, a floor of 1 % of 4πr² for a buried sphere; the "
        "particle's q_∞ is unchanged; fix tribocharge a_sp_radius)",
        choices=("equal", "exposed"),
    ),
    "fresh_travel": _F(
        "str",
        "path",
        "-",
        "travel rule of the fresh-area law (docs/model.md#travel-at-the-footprints-resolution): "
        "path ((a_prev + a)|Δp| every step) or footprint ((a_A + a) d each time the contact "
        "point is d >= 2a from its anchor, so jitter within the footprint adds nothing); "
        "only with law fresh_area; fix tribocharge fresh_travel",
        choices=("path", "footprint"),
    ),
    "contact_radius": _F(
        "str",
        "sphere",
        "-",
        "radius that sizes a contact under the fresh-area law "
        "(docs/model.md#contact-radius-of-the-fresh-area-law): sphere (each primary sphere's "
        "own radius) or particle (the kind's volume-equivalent radius D_v/2 for every primary "
        "sphere: the contact of the particle's curvature, independent of N; a single sphere "
        "is unchanged); only with law fresh_area; fix tribocharge contact_radius",
        choices=("sphere", "particle"),
    ),
    "wall_travel": _F(
        "str",
        "sphere",
        "-",
        "travel of a wall contact under the fresh-area law "
        "(docs/model.md#travel-over-the-wall): sphere (the contact point's travel over the "
        "sphere's own surface, the rule of earlier versions) or either (the larger of that "
        "and its travel over the wall's surface in the wall's frame, as pairs take the "
        "larger of both spheres': sliding on a wall then counts); only with law fresh_area; "
        "fix tribocharge wall_travel (and mesh_rotation for drum motion rotate)",
        choices=("sphere", "either"),
    ),
}

RUN = {
    "settle_velocity": _F(
        "float",
        1.0e-6,
        "m/s",
        "settling ends when the largest sphere speed is below this",
        low=0.0,
        low_open=True,
        plausible=(1.0e-9, 1.0),
    ),
    "settle_min_time": _F(
        "float",
        -1.0,
        "s",
        "earliest end of settling (-1: the free-fall time across the drum, √(2D/g))",
        low=-1.0,
        high=100.0,
    ),
    "settle_max_time": _F(
        "float",
        2.0,
        "s",
        "settling gives up (warning in the log, rotation starts anyway) after this simulated time",
        low=0.0,
        low_open=True,
        high=100.0,
    ),
    "settle_check_interval": _F(
        "float",
        2.0e-3,
        "s",
        "simulated time between two checks of "
        "the settling criterion (and between insertion attempts)",
        low=0.0,
        low_open=True,
        high=1.0,
    ),
    "duration": _F(
        "float",
        5.0,
        "s",
        "simulated time of the rotation (charging) phase",
        low=0.0,
        low_open=True,
        high=1.0e4,
    ),
    "timestep": _F(
        "timestep",
        "0.15 rayleigh",
        "s",
        "DEM timestep: seconds or a fraction "
        "of the Rayleigh time of the smallest primary sphere at the DEM modulus",
    ),
    "force_timestep": _F("bool", False, "-", "accept a timestep above the stable limit"),
    "stiffness_scale": _F(
        "float",
        1.0,
        "",
        "E used in the DEM = real E × this (particles "
        "and drum); the charge model corrects the contact area",
        low=0.0,
        low_open=True,
        high=1.0,
    ),
    "dump_interval": _F(
        "float", 0.05, "s", "simulated time between particle dumps", low=0.0, low_open=True
    ),
    "restart_interval": _F(
        "float", 0.5, "s", "simulated time between restart files", low=0.0, low_open=True
    ),
    "thermo_interval": _F(
        "float",
        0.0,
        "s",
        "simulated time between thermo rows (0: a tenth of dump_interval)",
        low=0.0,
    ),
    "vtk": _F("bool", False, "-", "also write VTK dumps (post/vtk/) for ParaView"),
    "processors": _F(
        "str",
        "auto",
        "-",
        "MPI processor grid: auto (tribodem.deck.grid picks it for the bed and the rank "
        'count, docs/scaling.md) or LIGGGHTS\' "Px Py Pz" (integers or *, e.g. "4 1 1")',
    ),
}

SCHEMA: dict[str, dict[str, Field]] = {
    "case": CASE,
    "particles": PARTICLES,
    "drum": DRUM,
    "charge": CHARGE,
    "run": RUN,
}
"""Table name -> key name -> :class:`Field`."""

TABLES = tuple(SCHEMA)
"""Allowed top-level tables, in file order."""
