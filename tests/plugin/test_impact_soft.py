"""``tribodem impact`` with a Young's modulus below LIGGGHTS' 5e6 Pa floor (``soft_particles``)."""

from __future__ import annotations

import json
import math

import pytest

from tribodem.cli import main
from tribodem.impact import impact_deck_context, parse_overrides, plan_impacts, render_impact_deck

DIAMETER = 4e-4  # [m]
VELOCITY = 1.0  # [m/s]
EPS0 = 8.8541878128e-12  # [F/m]
# k_s small enough that one impact stays below equilibrium at E = 1e6 Pa (gain g < 1)
SOFT = ["youngs_particle=1e6", "k_s=1e-4"]


def _deck(overrides: list[str]) -> str:
    plan = plan_impacts(DIAMETER, VELOCITY, params=parse_overrides(overrides))
    return render_impact_deck(impact_deck_context(plan))


def _lines(deck: str, word: str) -> list[str]:
    return [ln.strip() for ln in deck.splitlines() if ln.startswith(word)]


def test_deck_flags_follow_the_moduli():
    # particle 1e6 Pa < 5e6 and steel plate 2.1e11 Pa > 1e9: both flags
    deck = _deck(SOFT)
    assert _lines(deck, "soft_particles") == ["soft_particles  yes"]
    assert _lines(deck, "hard_particles") == ["hard_particles  yes"]
    # both between the limits: neither flag
    deck = _deck(["youngs_particle=5e6", "youngs_wall=1e9"])
    assert not _lines(deck, "soft_particles") and not _lines(deck, "hard_particles")
    # the default (paper) materials: hard only, as before
    deck = _deck([])
    assert not _lines(deck, "soft_particles") and _lines(deck, "hard_particles")


def _hertz_by_hand(e_p: float, nu_p: float, e_w: float, nu_w: float, rho: float):
    """δ_max = (15 m v² / (16 E* √R))^(2/5), S_m = π R δ_max (sphere on a plate, m* = m)."""
    r = DIAMETER / 2
    m = rho * math.pi * DIAMETER**3 / 6
    e_star = 1.0 / ((1 - nu_p**2) / e_p + (1 - nu_w**2) / e_w)
    delta = (15 * m * VELOCITY**2 / (16 * e_star * math.sqrt(r))) ** 0.4
    return delta, math.pi * r * delta


@pytest.mark.liggghts
def test_soft_sphere_impacts_charge_as_hertz_and_the_condenser(driver, tmp_path, capsys):
    n = 3
    argv = ["impact", "--diameter", str(DIAMETER), "--velocity", str(VELOCITY)]
    argv += ["--impacts", str(n), "--json", "--workdir", str(tmp_path)]
    for o in SOFT:
        argv += ["--set", o]
    assert main(argv) == 0
    rec = json.loads(capsys.readouterr().out)
    assert "soft_particles  yes" in (tmp_path / "in.impact").read_text()

    delta, area = _hertz_by_hand(1e6, 0.3, 2.1e11, 0.3, 1500.0)
    k_s, dphi, xi, z = 1e-4, 4.70 - 4.52, 2.0, 130e-9
    a_sp = math.pi * DIAMETER**2
    q_inf = EPS0 * dphi / (xi * z) * a_sp  # q∞ = A_sp ε0 Δφ / (ξ z)
    g = k_s * area * xi * z / (EPS0 * a_sp)  # per-impact gain (docs/model.md)
    first = rec["impacts"][0]
    print(
        f"E = 1e6 Pa: overlap {first['max_overlap']:.6e} m (Hertz {delta:.6e}), "
        f"dq {first['charge']:.6e} C (k_s S dV {k_s * area * dphi:.6e}), g = {g:.4f}"
    )
    assert 0.05 < g < 1.0
    assert first["max_overlap"] == pytest.approx(delta, rel=5e-3, abs=0)
    assert first["max_area"] == pytest.approx(area, rel=5e-3, abs=0)
    assert first["charge"] == pytest.approx(k_s * area * dphi, rel=5e-3, abs=0)  # q0 = 0
    assert rec["analytic"]["charge"] == pytest.approx(k_s * area * dphi, rel=1e-9, abs=0)
    assert rec["q_inf"] == pytest.approx(q_inf, rel=1e-9, abs=0)
    # each impact closes the fraction g of the gap to q∞: q_k = q∞ (1 − (1 − g)^k)
    for k, row in enumerate(rec["impacts"], start=1):
        assert row["charge"] == pytest.approx(q_inf * (1 - (1 - g) ** k), rel=1e-2, abs=0)
