"""A sphere between two opposite plates: the rolling renewal's zero wall normal.

A sphere centred in a slot touches both plates with the same overlap. With both plates
in one mesh the overlap-weighted mean of the unit vectors to the touched facets
cancels: the rule (docs/fix_tribocharge.md) makes no rolling update in such a step
(no renewal, nothing stored), instead of dividing by zero and carrying NaN in the
contact's state and restart file. The spinning sphere is then moved up (it touches the
upper plate only: a defined normal) and must renew exactly as a fresh contact,
floor((N - 1) / ceil(F 2a / travel)) times, with each transfer moving the fraction g of
the way to equilibrium; in the run that goes on and in one read back from the restart
written while it sat centred. With the plates as two meshes each contact renews on its
own; the global vector then holds the renewal counts at [7], [8] and the charges of the
two meshes at [9], [10] (its layout does not depend on the number of meshes).
"""

from __future__ import annotations

import math

import pytest
from plugin_decks import ROLL_RADIUS, slot_deck, thermo_rows

from tribodem.engine import run_deck
from tribodem.physics import charge as charge_law
from tribodem.tribo_columns import GLOBAL_INDEX, f_tribo, global_size, mesh_charge_column, printed

pytestmark = pytest.mark.liggghts

DT = 1e-7  # [s]
SPIN = 5000.0  # [rad/s]: surface speed R SPIN = 1 m/s
FACTOR = 0.5  # renewal factor F
K_S, A_SP = 0.02, 5.03e-7  # [C m^-2 V^-1], [m^2]
DPHI = 4.70 - 4.52  # [V]
GAP, XI = 130e-9, 2.0  # [m], [1]
N_CENTRED, N_SHIFTED = 1000, 1000  # steps
# F 2a in the shifted position is 37.3 steps of travel (not near a whole number, so the
# count is safe from round-off); centred, the overlap is 1/2.5 of the shifted one
STEPS_PER_RENEWAL = 37.3
OVERLAP_SHIFTED = (STEPS_PER_RENEWAL * ROLL_RADIUS * SPIN * DT / (2.0 * FACTOR)) ** 2 / ROLL_RADIUS
OVERLAP = OVERLAP_SHIFTED / 2.5  # centred [m]
HALF_GAP = ROLL_RADIUS - OVERLAP  # plates at z = +-HALF_GAP [m]
SHIFT = 1.5 * OVERLAP  # upper overlap 2.5 OVERLAP, the lower plate is left [m]


def col(name: str) -> str:
    """Thermo header of a named global value (LIGGGHTS prints f_tribo[k] as tribo[k])."""
    return printed(f_tribo(GLOBAL_INDEX[name]))


def _stepped_renewals(n_contact_steps: int, travel: float, threshold: float) -> int:
    """The rule stepped in IEEE doubles: the first step with a normal only stores it,
    then L += travel each step, renewal (and L = 0) at L >= threshold."""
    length, count = 0.0, 0
    for _ in range(n_contact_steps - 1):
        length += travel
        if length >= threshold:
            count += 1
            length = 0.0
    return count


def _rows_by_step(stdout: str) -> dict[int, dict[str, float]]:
    """Thermo rows by step; a step printed twice (end of a run, start of the next, after a
    displace_atoms) keeps its first row."""
    rows: dict[int, dict[str, float]] = {}
    for r in thermo_rows(stdout):
        if col("wall_charge") in r:
            rows.setdefault(int(r["Step"]), r)
    return rows


def _run(tmp_path, name, stage="full", two_meshes=False, steps_shifted=N_SHIFTED, src=None):
    work = tmp_path / name
    work.mkdir()
    if src is not None:
        (work / "slot.restart").write_bytes((src / "slot.restart").read_bytes())
    deck = slot_deck(
        work,
        stage,
        f"rolling_renewal {FACTOR!r}",
        HALF_GAP,
        SPIN,
        DT,
        N_CENTRED,
        steps_shifted,
        SHIFT,
        two_meshes=two_meshes,
        k_s=K_S,
        a_sp=A_SP,
    )
    return work, _rows_by_step(run_deck(deck).stdout)


def _assert_finite(rows: dict[int, dict[str, float]]) -> None:
    for step, row in rows.items():
        assert all(math.isfinite(v) for v in row.values()), (step, row)


@pytest.fixture(scope="module")
def one_mesh(tmp_path_factory, driver):
    root = tmp_path_factory.mktemp("slot")
    work, full = _run(root, "full")
    _, restarted = _run(root, "restart", stage="restart", src=work)
    return full, restarted


def test_centred_sphere_makes_no_rolling_update_and_then_renews_as_a_fresh_contact(one_mesh):
    r = ROLL_RADIUS
    full, restarted = one_mesh
    _assert_finite(full)
    _assert_finite(restarted)
    travel = r * math.sqrt((DT * SPIN) ** 2)  # R |dt omega x n|, n = +z [m]
    overlap = r - (HALF_GAP - SHIFT)  # upper plate, as the fix computes it [m]
    area = math.pi * r * overlap  # Hertz S = pi R delta [m^2]
    threshold = FACTOR * 2.0 * math.sqrt(area / math.pi)
    k = _stepped_renewals(N_SHIFTED, travel, threshold)
    g = float(charge_law.transfer_gain(K_S, area, GAP, XI, A_SP))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    q = q_inf * (1.0 - (1.0 - g) ** (k + 1))  # k renewals and the separation, all with S
    centred = full[N_CENTRED]
    end = full[N_CENTRED + N_SHIFTED + 2]
    print(
        f"centred {N_CENTRED} steps: renewals {centred[col('wall_renewals')]:.0f}, collisions "
        f"{centred[col('wall_collisions')]:.0f}; shifted: renewals {end[col('wall_renewals')]:.0f} "
        f"(stepped rule {k}), q {end[col('particle_charge')]:.15e} C (analytic {q:.15e} C)"
    )
    assert k == math.floor((N_SHIFTED - 1) / math.ceil(STEPS_PER_RENEWAL)) >= 20
    # centred: the sphere stays put, no renewal and no transfer (the contact goes on)
    assert centred["pz"] == 0.0
    assert centred[col("wall_renewals")] == 0 and centred[col("wall_collisions")] == 0
    assert centred[col("particle_charge")] == 0.0
    for run in (full, restarted):
        last = run[N_CENTRED + N_SHIFTED + 2]
        assert last[col("wall_renewals")] == k
        assert last[col("wall_collisions")] == k + 1
        assert last[col("pair_renewals")] == 0
        # overlap from positions near 2e-4 m: about 1e-12 relative round-off in S
        assert last[col("particle_charge")] == pytest.approx(q, rel=1e-10, abs=0)
        assert last[col("wall_charge")] == -last[col("particle_charge")]
        assert last[col("max_gain")] == pytest.approx(g, rel=1e-10, abs=0)
    # the restart written while centred continues exactly as the run that went on
    assert restarted[N_CENTRED + N_SHIFTED + 2] == full[N_CENTRED + N_SHIFTED + 2]


def test_two_meshes_renew_each_contact_and_keep_the_renewal_columns(tmp_path, driver):
    """The plates as two meshes: each contact's normal is defined (+-z), both renew every
    ceil(F 2a / travel) steps in the same step, from the charge at the start of that step:
    q_n = q_inf (1 - (1 - 2g)^n). Renewals at [7], [8], mesh charges at [9], [10]."""
    r = ROLL_RADIUS
    _, rows = _run(tmp_path, "two", two_meshes=True, steps_shifted=0)
    _assert_finite(rows)
    overlap = r - HALF_GAP
    area = math.pi * r * overlap
    threshold = FACTOR * 2.0 * math.sqrt(area / math.pi)
    k = _stepped_renewals(N_CENTRED, r * math.sqrt((DT * SPIN) ** 2), threshold)
    g = float(charge_law.transfer_gain(K_S, area, GAP, XI, A_SP))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    q = q_inf * (1.0 - (1.0 - 2.0 * g) ** (k + 1))
    last = rows[N_CENTRED + 2]
    # LIGGGHTS 3.8 cuts thermo headers to 8 characters: f_tribo[10] shows as tribo[10
    lower, upper = (printed(mesh_charge_column(m))[:8] for m in (1, 2))
    print(
        f"two meshes: renewals {last[col('wall_renewals')]:.0f} (2 x {k}), q "
        f"{last[col('particle_charge')]:.15e} C (analytic {q:.15e} C), meshes "
        f"{last[lower]:.6e} {last[upper]:.6e} C"
    )
    assert k >= 20
    assert len([c for c in last if c.startswith("tribo[")]) == global_size(2) == 10
    assert (mesh_charge_column(1), mesh_charge_column(2)) == ("f_tribo[9]", "f_tribo[10]")
    assert last[col("wall_renewals")] == 2 * k
    assert last[col("pair_renewals")] == 0
    assert last[col("wall_collisions")] == 2 * (k + 1)
    assert last[col("particle_charge")] == pytest.approx(q, rel=1e-10, abs=0)
    assert last[lower] == last[upper] == pytest.approx(-q / 2.0, rel=1e-10, abs=0)
    assert last[lower] + last[upper] == pytest.approx(last[col("wall_charge")], rel=1e-15, abs=0)
