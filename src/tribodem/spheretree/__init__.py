"""Multi-sphere (sphere-tree) particles from polyhedra: fit, report, export.

Public API::

    tree = build_sphere_tree(mesh, n=8, fit="volume", seeds=3000, rng=0)
    report = fit_report(tree, mesh)
    info = write_liggghts_template(tree, "particle.spheres", density=1500.0)

See docs/spheretree.md.
"""

from tribodem.spheretree.build import DEFAULT_FIT, DEFAULT_SEEDS, FITS, N_MAX, build_sphere_tree
from tribodem.spheretree.export import (
    LiggghtsTemplate,
    inertia6,
    tree_to_dict,
    write_json,
    write_liggghts_template,
)
from tribodem.spheretree.report import FitReport, fit_report, sphere_union_volume
from tribodem.spheretree.tree import SphereTree

__all__ = [
    "DEFAULT_FIT",
    "DEFAULT_SEEDS",
    "FITS",
    "N_MAX",
    "FitReport",
    "LiggghtsTemplate",
    "SphereTree",
    "build_sphere_tree",
    "fit_report",
    "inertia6",
    "sphere_union_volume",
    "tree_to_dict",
    "write_json",
    "write_liggghts_template",
]
