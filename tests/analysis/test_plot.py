"""Plot helpers: unit prefixes and shared colour scales (figures are looked at by hand)."""

from __future__ import annotations

import numpy as np
import pytest

from tribodem.analysis import PolarGrid
from tribodem.analysis.plot import figure_charge_maps, si_scale


@pytest.mark.parametrize(
    ("value", "factor", "unit"),
    [
        (6.7e-10, 1e12, "pC"),
        (1.6e-11, 1e12, "pC"),
        (8e-5, 1e6, "µC"),
        (2e-15, 1e15, "fC"),
        (5.0, 1.0, "C"),
        (0.0, 1e15, "fC"),
    ],
)
def test_si_scale(value, factor, unit):
    f, u = si_scale(np.array([value, -value / 2]), "C")
    assert u == unit and f == pytest.approx(factor, rel=1e-6, abs=0)
    assert value == 0 or 1 <= abs(value) * f < 1000


def test_charge_maps_share_one_colour_scale(rng):
    g = PolarGrid(n_radial=3, n_angular=8)
    sigma = rng.uniform(0, 1e-5, (3, 3, 8)) * np.array([1, 2, 4])[:, None, None]
    fig = figure_charge_maps(g, [0.1, 0.2, 0.3], sigma)
    meshes = [ax.collections[0] for ax in fig.axes if ax.name == "polar"]
    assert len(meshes) == 3
    limits = {(m.norm.vmin, m.norm.vmax) for m in meshes}
    assert len(limits) == 1
    vmin, vmax = limits.pop()
    assert vmin == 0.0 and vmax == pytest.approx(sigma.max() * 1e6, rel=1e-6, abs=0)  # µC/m²
