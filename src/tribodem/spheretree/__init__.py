"""Multi-sphere (sphere-tree) particles from polyhedra: fit, report, export.

Public API::

    tree = build_sphere_tree(mesh, n=8, fit="volume", seeds=3000, rng=0)
    report = fit_report(tree, mesh)
    info = write_liggghts_template(tree, "particle.spheres", density=1500.0)

See docs/spheretree.md.
"""

from tribodem.spheretree.build import DEFAULT_FIT, DEFAULT_SEEDS, FITS, N_MAX, build_sphere_tree
from tribodem.spheretree.tree import SphereTree

__all__ = ["DEFAULT_FIT", "DEFAULT_SEEDS", "FITS", "N_MAX", "SphereTree", "build_sphere_tree"]
