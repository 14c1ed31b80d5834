"""Rolling renewal (``fix tribocharge ... rolling_renewal F``) against the analytic rule.

The rule (docs/fix_tribocharge.md): each step a contact persists its rolled length grows
by R |dn - dt (omega x n)| (pair: the larger of both spheres); when it reaches F 2a,
a = sqrt(S/pi), the charge moves as at a separation with the S_m so far. A sphere
rolling without slip at speed v on a plate for time T at constant overlap makes
floor(v T / (F 2a)) renewals (+1 at separation), each moving the charge the fraction
g = k_s S xi z / (eps0 A_sp) of the way to equilibrium: q_k = q_inf (1 - (1 - g)^k).
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from plugin_decks import (
    ROLL_RADIUS,
    box_deck,
    read_last_dump,
    rolling_plate_deck,
    spinning_pair_deck,
    thermo_rows,
)

from tribodem.engine import run_deck
from tribodem.physics import charge as charge_law
from tribodem.tribo_columns import global_column, printed

# thermo headers of the renewal counts, f_tribo[7] and f_tribo[8] whatever the number of
# meshes (LIGGGHTS prints f_tribo[k] as tribo[k])
WALL_RENEW = printed(global_column("wall_renewals"))
PAIR_RENEW = printed(global_column("pair_renewals"))

pytestmark = pytest.mark.liggghts

DT = 1e-7  # [s]
VELOCITY = 1.0  # rolling speed [m/s]
FACTOR = 1.5  # renewal factor F
STEPS = 2000  # rolling steps
A_SP = 5.03e-7  # charged area of the sphere [m^2]
K_S = 0.02  # [C m^-2 V^-1]
DPHI = 4.70 - 4.52  # [V]
# overlap chosen so that F 2a is 89.9 steps of rolling: the step count of the fix and
# v T / (F 2a) round to the same whole number of renewals
STEPS_PER_RENEWAL = 89.9
OVERLAP = (STEPS_PER_RENEWAL * VELOCITY * DT / (2.0 * FACTOR)) ** 2 / ROLL_RADIUS


def _rolled_count(n_contact_steps: int, travel: float, threshold: float) -> int:
    """Renewals of the rule stepped in IEEE doubles as the fix does: the first contact
    step only stores the normal, then L += travel each step, renew at L >= threshold."""
    length, count = 0.0, 0
    for _ in range(n_contact_steps - 1):
        length += travel
        if length >= threshold:
            count += 1
            length = 0.0
    return count


def _roll(tmp_path, name, extra):
    work = tmp_path / name
    work.mkdir()
    deck = rolling_plate_deck(work, extra, OVERLAP, VELOCITY, DT, STEPS, k_s=K_S, a_sp=A_SP)
    rows = thermo_rows(run_deck(deck).stdout)
    return rows[-1]


def test_rolling_sphere_on_plate_matches_analytic_renewals(tmp_path, driver):
    r = ROLL_RADIUS
    z0 = r - OVERLAP
    overlap = -(z0 - r)  # as the fix computes it: distance to the face minus R
    area = math.pi * r * overlap  # Hertz S = pi R delta [m^2]
    two_a = 2.0 * math.sqrt(area / math.pi)
    g = float(charge_law.transfer_gain(K_S, area, 130e-9, 2.0, A_SP))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, 130e-9, 2.0)) * A_SP
    t_roll = STEPS * DT
    analytic = math.floor(VELOCITY * t_roll / (FACTOR * two_a))
    stepped = _rolled_count(STEPS, r * math.sqrt((DT * (VELOCITY / r)) ** 2), FACTOR * two_a)

    on = _roll(tmp_path, "on", f"rolling_renewal {FACTOR!r}")
    off = _roll(tmp_path, "off", "")
    renewals = on[WALL_RENEW]
    print(
        f"F = {FACTOR}, 2a = {two_a:.6e} m, v T = {VELOCITY * t_roll:.6e} m: renewals "
        f"fix {renewals:.0f}, floor(vT/(F 2a)) = {analytic}, stepped rule {stepped}; g = {g:.6f}"
    )
    assert analytic >= 10
    assert renewals == analytic == stepped
    assert on[PAIR_RENEW] == 0  # no pair renewals
    assert on["tribo[3]"] == analytic + 1  # renewals + the separation, as collisions
    k = analytic + 1
    q_expected = q_inf * (1.0 - (1.0 - g) ** k)
    print(f"q after {k} transfers: fix {on['tribo[2]']:.15e} C, analytic {q_expected:.15e} C")
    assert on["tribo[2]"] == pytest.approx(q_expected, rel=1e-12, abs=0)
    assert on["tribo[5]"] == pytest.approx(g, rel=1e-12, abs=0)
    assert on["tribo[1]"] == -on["tribo[2]"]
    # without the keyword: one collision, one transfer, whatever the rolled length
    assert off["tribo[3]"] == 1 and off[WALL_RENEW] == 0
    assert off["tribo[2]"] == pytest.approx(q_inf * g, rel=1e-12, abs=0)


PAIR_RADII = (1e-4, 1.5e-4)  # [m]
PAIR_OVERLAP = 1e-7  # [m]
PAIR_OMEGAS = ((0.0, 8000.0, 0.0), (8000.0, 0.0, 0.0))  # [rad/s]: sphere 2's surface is faster
PAIR_FACTOR = 2.0
PAIR_STEPS = 1500
PAIR_KS = 0.005
PAIR_ASP = 6.3e-8  # [m^2]
Q0 = 1e-13  # initial charge of sphere 1 [C]


def test_spinning_pair_renews_with_the_faster_surface(tmp_path, driver):
    r1, r2 = PAIR_RADII
    deck = spinning_pair_deck(
        tmp_path,
        f"rolling_renewal {PAIR_FACTOR!r}",
        PAIR_RADII,
        PAIR_OVERLAP,
        PAIR_OMEGAS,
        DT,
        PAIR_STEPS,
        Q0,
        PAIR_KS,
        PAIR_ASP,
    )
    rows = thermo_rows(run_deck(deck).stdout)
    atoms = read_last_dump(tmp_path / "post")
    dz = r1 + r2 - PAIR_OVERLAP
    overlap = (r1 + r2) - math.sqrt(dz * dz)
    area = math.pi * ((r1 * r2) / (r1 + r2)) * overlap  # S = pi R* delta
    two_a = 2.0 * math.sqrt(area / math.pi)
    # |omega x n| for n = +z: omega_1 = (0, w, 0) and omega_2 = (w, 0, 0) are both normal to n
    spins = (abs(PAIR_OMEGAS[0][1]), abs(PAIR_OMEGAS[1][0]))  # [rad/s]
    speeds = tuple(r * w for r, w in zip(PAIR_RADII, spins, strict=True))  # [m/s]
    analytic = math.floor(max(speeds) * PAIR_STEPS * DT / (PAIR_FACTOR * two_a))
    travel = max(r * math.sqrt((DT * w) ** 2) for r, w in zip(PAIR_RADII, spins, strict=True))
    stepped = _rolled_count(PAIR_STEPS, travel, PAIR_FACTOR * two_a)
    g = float(charge_law.pair_gain(PAIR_KS, area, 260e-9, PAIR_ASP, PAIR_ASP))
    n_renew = rows[-1][PAIR_RENEW]
    print(
        f"surface speeds {speeds} m/s, 2a = {two_a:.6e} m: pair renewals fix {n_renew:.0f}, "
        f"floor(vT/(F 2a)) = {analytic}, stepped {stepped}; pair gain g = {g:.6f}"
    )
    assert analytic >= 10
    assert n_renew == analytic == stepped
    assert rows[-1][WALL_RENEW] == 0  # no wall renewals
    assert rows[-1]["tribo[4]"] == analytic + 1  # each pair once: renewals + separation
    assert atoms[1]["f_tribo[3]"] == atoms[2]["f_tribo[3]"] == analytic + 1
    q1, q2 = atoms[1]["f_tribo[1]"], atoms[2]["f_tribo[1]"]
    print(f"q1 = {q1:.15e} C, q2 = {q2:.15e} C, (q1 - q2)/q0 = {(q1 - q2) / Q0:.12f}")
    assert q1 + q2 == pytest.approx(Q0, rel=1e-14, abs=0)
    # equal A_sp: the charge difference shrinks by (1 - g) per transfer
    assert (q1 - q2) / Q0 == pytest.approx((1.0 - g) ** (analytic + 1), rel=1e-12, abs=0)
    assert rows[-1]["tribo[5]"] == pytest.approx(g, rel=1e-12, abs=0)


# ---------------------------------------------------------------- box of 40 bodies

BOX_STEPS = 3000


def _box(root, extra, name, steps=BOX_STEPS, omega_dump=False, stiffness="impact"):
    work = root / name
    work.mkdir()
    box_deck(
        work,
        "init",
        steps_before=steps,
        steps_after=steps,
        tribo_extra=extra,
        omega_dump=omega_dump,
        stiffness=stiffness,
    )
    return work, run_deck(work / "in.box_init")


def _array(atoms: dict, column: str) -> np.ndarray:
    return np.array([atoms[i][column] for i in sorted(atoms)])


def test_factor_zero_is_bit_identical_to_no_keyword(tmp_path, driver):
    runs = {}
    for name, extra in (("absent", ""), ("zero", "rolling_renewal 0")):
        work, res = _box(tmp_path, extra, name, steps=1500)
        rows = [r for r in thermo_rows(res.stdout) if "tribo[1]" in r]
        runs[name] = (read_last_dump(work / "post"), rows)
    (a_atoms, a_rows), (z_atoms, z_rows) = runs["absent"], runs["zero"]
    print(
        f"no keyword vs rolling_renewal 0: {len(a_rows)} thermo rows, wall collisions "
        f"{a_rows[-1]['tribo[3]']:.0f}, pair {a_rows[-1]['tribo[4]']:.0f}"
    )
    assert a_rows[-1]["tribo[3]"] > 20 and a_rows[-1]["tribo[4]"] > 20
    assert a_rows == z_rows  # every thermo value, bit for bit
    assert a_atoms == z_atoms  # every dumped value (charges at %.17g), bit for bit
    assert a_rows[-1][WALL_RENEW] == 0 and a_rows[-1][PAIR_RENEW] == 0


@pytest.fixture(scope="module")
def renewal_box(tmp_path_factory, driver):
    """With rolling_renewal 1: the continuous run (1 rank) and its restart on 2 ranks."""
    root = tmp_path_factory.mktemp("renewbox")
    work, res = _box(root, "rolling_renewal 1", "cont", omega_dump=True)
    out = {"continuous": (read_last_dump(work / "post"), res.stdout, work)}
    np2 = root / "np2"
    np2.mkdir()
    shutil.copytree(work / "restart", np2 / "restart")
    shutil.copy(work / "box.stl", np2 / "box.stl")
    deck = box_deck(np2, "restart", steps_after=BOX_STEPS, tribo_extra="rolling_renewal 1")
    res2 = run_deck(deck, nprocs=2)
    out["np2"] = (read_last_dump(np2 / "post"), res2.stdout, np2)
    return out


def test_renewal_conserves_charge_on_two_ranks(renewal_box):
    atoms, stdout, _ = renewal_box["np2"]
    assert "on 2 procs" in stdout
    rows = [r for r in thermo_rows(stdout) if "tribo[1]" in r]
    worst = max(
        abs(r["tribo[1]"] + r["tribo[2]"]) / (abs(r["tribo[1]"]) + abs(r["tribo[2]"]))
        for r in rows
        if r["tribo[2]"] != 0
    )
    last = rows[-1]
    print(
        f"2 ranks: wall collisions {last['tribo[3]']:.0f} ({last[WALL_RENEW]:.0f} renewals), "
        f"pair {last['tribo[4]']:.0f} ({last[PAIR_RENEW]:.0f} renewals); worst "
        f"|wall + particles|/(|wall| + |particles|) = {worst:.2e}"
    )
    assert last[WALL_RENEW] > 20 and last[PAIR_RENEW] > 20
    assert worst <= 1e-15
    assert _array(atoms, "f_tribo[1]").sum() == pytest.approx(last["tribo[2]"], rel=1e-12, abs=0)


def test_renewal_restart_on_two_ranks_reproduces_the_continuous_run(renewal_box):
    ref, ref_out, _ = renewal_box["continuous"]
    atoms, out, _ = renewal_box["np2"]
    assert sorted(ref) == sorted(atoms)
    q_ref, q = _array(ref, "f_tribo[1]"), _array(atoms, "f_tribo[1]")
    dq = np.abs(q - q_ref).max() / np.abs(q_ref).max()
    print(f"restart on 2 ranks vs continuous: max |dq|/max|q| = {dq:.2e}")
    for column in ("f_tribo[2]", "f_tribo[3]"):
        assert np.array_equal(_array(atoms, column), _array(ref, column))
    assert dq <= 1e-12
    last_ref = [r for r in thermo_rows(ref_out) if WALL_RENEW in r][-1]
    last = [r for r in thermo_rows(out) if WALL_RENEW in r][-1]
    for key in ("tribo[3]", "tribo[4]", WALL_RENEW, PAIR_RENEW):
        assert last[key] == last_ref[key], key


def test_multisphere_copies_the_body_omega_to_its_spheres(renewal_box):
    """The rule uses each primary sphere's atom omega: fix multisphere sets it to the
    body's angular velocity (read from the 8 spheres of each body, not all at rest)."""
    _, _, work = renewal_box["continuous"]
    dump = max(work.joinpath("post").glob("omega.*.txt"), key=lambda p: int(p.name.split(".")[1]))
    atoms = read_last_dump(dump)
    bodies: dict[int, list[tuple[float, float, float]]] = {}
    for a in atoms.values():
        bodies.setdefault(int(a["mol"]), []).append((a["omegax"], a["omegay"], a["omegaz"]))
    spread = max(float(np.ptp(np.array(w), axis=0).max()) for w in bodies.values())
    largest = max(float(np.abs(np.array(w)).max()) for w in bodies.values())
    print(f"{len(bodies)} bodies: largest |omega| {largest:.3e} rad/s, spread in a body {spread}")
    assert len(bodies) == 40 and all(len(w) == 8 for w in bodies.values())
    assert largest > 1.0
    assert spread == 0.0


def _restart(root, src, name, extra, nprocs=1):
    work = root / name
    work.mkdir()
    shutil.copytree(src / "restart", work / "restart")
    shutil.copy(src / "box.stl", work / "box.stl")
    deck = box_deck(work, "restart", steps_after=1500, tribo_extra=extra)
    rows = [r for r in thermo_rows(run_deck(deck, nprocs=nprocs).stdout) if WALL_RENEW in r]
    return rows


def test_restart_files_switch_renewal_on_and_off(tmp_path, renewal_box):
    """A restart written without renewal continues with it (running contacts start with
    L = 0), and one written with renewal continues without it (its counts are kept)."""
    plain, _ = _box(tmp_path, "", "plain", steps=1500)
    on = _restart(tmp_path, plain, "on", "rolling_renewal 1")
    _, _, renewing = renewal_box["continuous"]
    off = _restart(tmp_path, renewing, "off", "")
    print(
        f"F = 0 file, run with F = 1: renewals {on[0][WALL_RENEW]:.0f} -> {on[-1][WALL_RENEW]:.0f}"
        f" (wall), {on[0][PAIR_RENEW]:.0f} -> {on[-1][PAIR_RENEW]:.0f} (pair); F = 1 file, run "
        f"with F = 0: {off[0][WALL_RENEW]:.0f} -> {off[-1][WALL_RENEW]:.0f}, "
        f"{off[0][PAIR_RENEW]:.0f} -> {off[-1][PAIR_RENEW]:.0f}"
    )
    assert on[0][WALL_RENEW] == on[0][PAIR_RENEW] == 0
    assert on[-1][WALL_RENEW] > 5 and on[-1][PAIR_RENEW] > 5
    assert off[0][WALL_RENEW] > 5 and off[0][PAIR_RENEW] > 5  # restored from the file
    assert off[-1][WALL_RENEW] == off[0][WALL_RENEW] and off[-1][PAIR_RENEW] == off[0][PAIR_RENEW]
    assert off[-1]["tribo[3]"] > off[0]["tribo[3]"]  # collisions go on, without renewal
    for rows in (on, off):
        r = rows[-1]
        assert abs(r["tribo[1]"] + r["tribo[2]"]) <= 1e-15 * (
            abs(r["tribo[1]"]) + abs(r["tribo[2]"])
        )


# ------------------------------------------- walls with a surface angular velocity
# (docs/model.md#walls-with-a-surface-angular-velocity)

SPIN = VELOCITY / ROLL_RADIUS  # [rad/s]: R * SPIN = 1 m/s, the surface speed of the roll above


def _spin_on_plate(tmp_path, name, sphere_spin, wall, factor=FACTOR):
    """The sphere of the rolling test at rest on the plate, spinning with (0, sphere_spin, 0)
    [rad/s]; ``wall``: None (no surface velocity) or the plate's surface angular velocity
    about +y through a point 1 mm above it [rad/s], or a string: an equal-style variable's
    formula for it. ``fix freeze`` holds the sphere: only the renewal sees the surfaces."""
    work = tmp_path / name
    work.mkdir()
    variables, mesh = "", ""
    if isinstance(wall, str):
        variables = f"variable W equal {wall}\n"
        mesh = "surface_ang_vel origin 0 0 1e-3 axis 0 1 0 omega v_W"
    elif wall is not None:
        mesh = f"surface_ang_vel origin 0 0 1e-3 axis 0 1 0 omega {wall!r}"
    deck = rolling_plate_deck(
        work,
        f"rolling_renewal {factor!r}" if factor else "",
        OVERLAP,
        0.0,
        DT,
        STEPS,
        k_s=K_S,
        a_sp=A_SP,
        omega=(0.0, sphere_spin, 0.0),
        mesh_extra=mesh,
        variables=variables,
    )
    res = run_deck(deck)
    return thermo_rows(res.stdout)[-1], res.stdout


def test_sphere_turning_with_a_surface_velocity_wall_makes_no_renewals(tmp_path, driver):
    """The surface-wall rule: the travel through a contact with a static mesh that has
    surface_ang_vel Omega_wall is R |dn - dt (omega - Omega_wall) x n|. A sphere spinning
    with the wall (omega = Omega_wall, a flat facet: dn = 0) makes none; the same sphere on
    the plate without surface velocity rolls R*Omega*t through the contact (the old rule);
    a sphere at rest on the spinning wall the same; one spinning against it (a variable
    -Omega, read every step) twice that."""
    r = ROLL_RADIUS
    overlap = -((r - OVERLAP) - r)
    area = math.pi * r * overlap
    threshold = FACTOR * 2.0 * math.sqrt(area / math.pi)
    g = float(charge_law.transfer_gain(K_S, area, 130e-9, 2.0, A_SP))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, 130e-9, 2.0)) * A_SP
    travel = r * math.sqrt((DT * SPIN) ** 2)  # R |dt Omega x n|, n = -z [m]
    t_spin = STEPS * DT
    once = math.floor(r * SPIN * t_spin / threshold)
    twice = math.floor(2.0 * r * SPIN * t_spin / threshold)
    stepped = {
        "carried": 0,
        "plain": _rolled_count(STEPS, travel, threshold),
        "wall only": _rolled_count(STEPS, r * math.sqrt((DT * SPIN) ** 2), threshold),
        "against": _rolled_count(STEPS, r * math.sqrt((DT * 2.0 * SPIN) ** 2), threshold),
    }
    cases = {
        "carried": (SPIN, SPIN),
        "plain": (SPIN, None),
        "wall only": (0.0, SPIN),
        "against": (SPIN, repr(-SPIN)),
    }
    rows = {}
    for name, (w_sphere, w_wall) in cases.items():
        rows[name], out = _spin_on_plate(tmp_path, name.replace(" ", "_"), w_sphere, w_wall)
        if w_wall is not None:
            assert "has surface_ang_vel (axis 0 1 0" in out
        n = rows[name][WALL_RENEW]
        print(
            f"{name}: sphere omega {w_sphere:g}, wall {w_wall}: wall renewals {n:.0f} "
            f"(stepped rule {stepped[name]}), collisions {rows[name]['tribo[3]']:.0f}"
        )
    assert once >= 10 and twice >= 2 * once
    assert stepped["plain"] == stepped["wall only"] == once
    assert stepped["against"] == twice
    for name, row in rows.items():
        k = stepped[name]
        assert row[WALL_RENEW] == k, name
        assert row["tribo[3]"] == k + 1, name  # renewals + the separation
        assert row["tribo[2]"] == pytest.approx(
            q_inf * (1.0 - (1.0 - g) ** (k + 1)), rel=1e-12, abs=0
        )
        assert row["tribo[1]"] == -row["tribo[2]"]
    # the sphere was held: spin, position and overlap as set
    assert rows["carried"]["oy"] == SPIN and rows["carried"]["px"] == -1e-3


def test_surface_velocity_wall_without_renewal_is_one_collision(tmp_path, driver):
    """F = 0 (keyword omitted) ignores the surface velocity: one collision, one transfer."""
    r = ROLL_RADIUS
    area = math.pi * r * (-((r - OVERLAP) - r))
    g = float(charge_law.transfer_gain(K_S, area, 130e-9, 2.0, A_SP))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, 130e-9, 2.0)) * A_SP
    row, out = _spin_on_plate(tmp_path, "off", 0.0, SPIN, factor=0.0)
    assert "has surface_ang_vel" not in out
    assert row["tribo[3]"] == 1 and row[WALL_RENEW] == 0
    assert row["tribo[2]"] == pytest.approx(q_inf * g, rel=1e-12, abs=0)


# ---------------------------------------------------------------- stiffness_correction hybrid
# (docs/model.md#hybrid-correction): S_m uncorrected per segment, scaled at the transfer by the
# impact factor (plain collision) or the quasi-static one (a segment that touched a renewal);
# the renewal length from the quasi-static-corrected area.

SIM_YOUNGS = (8.7e6, 2.1e8)  # E x 1e-3 [Pa]
REAL_YOUNGS = (8.7e9, 2.1e11)  # [Pa]
NU = 0.3


def _estar(e1: float, e2: float) -> float:
    """E* = 1/((1-nu^2)/E1 + (1-nu^2)/E2) [Pa] (docs/model.md), Poisson ratio 0.3 on both sides."""
    return 1.0 / ((1.0 - NU * NU) / e1 + (1.0 - NU * NU) / e2)


def _factor(exponent: float) -> float:
    """Area factor (E*_real / E*_sim)^(-p) of the sphere-plate contact [1]."""
    return (_estar(*REAL_YOUNGS) / _estar(*SIM_YOUNGS)) ** (-exponent)


F_IMPACT, F_QUASI = _factor(0.4), _factor(2.0 / 3.0)
# overlap chosen so that F 2a of the QUASI-STATIC-corrected area is again 89.9 steps
HYBRID_OVERLAP = (STEPS_PER_RENEWAL * VELOCITY * DT / (2.0 * FACTOR)) ** 2 / (ROLL_RADIUS * F_QUASI)
HYBRID = "stiffness_correction hybrid youngs_real 8.7e9 2.1e11"


def test_hybrid_renewals_use_the_quasistatic_area_and_a_plain_collision_the_impact_one(
    tmp_path, driver
):
    r = ROLL_RADIUS
    overlap = -((r - HYBRID_OVERLAP) - r)  # as the fix computes it
    area_sim = math.pi * r * overlap  # uncorrected Hertz S [m^2]
    area_qs, area_imp = area_sim * F_QUASI, area_sim * F_IMPACT
    two_a = 2.0 * math.sqrt(area_qs / math.pi)  # quasi-static contact diameter [m]
    g_qs = float(charge_law.transfer_gain(K_S, area_qs, 130e-9, 2.0, A_SP))
    g_imp = float(charge_law.transfer_gain(K_S, area_imp, 130e-9, 2.0, A_SP))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, 130e-9, 2.0)) * A_SP
    analytic = math.floor(VELOCITY * STEPS * DT / (FACTOR * two_a))
    stepped = _rolled_count(STEPS, r * math.sqrt((DT * (VELOCITY / r)) ** 2), FACTOR * two_a)

    def roll(name, extra):
        work = tmp_path / name
        work.mkdir()
        deck = rolling_plate_deck(
            work,
            extra,
            HYBRID_OVERLAP,
            VELOCITY,
            DT,
            STEPS,
            k_s=K_S,
            a_sp=A_SP,
            youngs=SIM_YOUNGS,
        )
        return thermo_rows(run_deck(deck).stdout)[-1]

    on = roll("renew", f"{HYBRID} rolling_renewal {FACTOR!r}")
    plain = roll("plain", f"{HYBRID} rolling_renewal 1e6")  # never reaches F 2a
    k = analytic + 1
    q_expected = q_inf * (1.0 - (1.0 - g_qs) ** k)
    print(
        f"hybrid at E x 1e-3: quasi-static factor {F_QUASI:.6e}, impact {F_IMPACT:.6e}; "
        f"renewals fix {on[WALL_RENEW]:.0f}, floor(vT/(F 2a_qs)) = {analytic}, stepped {stepped}; "
        f"q fix {on['tribo[2]']:.15e} C, analytic {q_expected:.15e} C; plain collision q "
        f"{plain['tribo[2]']:.15e} C vs q_inf g_imp {q_inf * g_imp:.15e} C"
    )
    assert analytic >= 10
    assert on[WALL_RENEW] == analytic == stepped
    assert on["tribo[3]"] == k  # renewals + the separation
    # every transfer (the renewals and the separation after them) with the quasi-static area
    assert on["tribo[2]"] == pytest.approx(q_expected, rel=1e-12, abs=0)
    assert on["tribo[5]"] == pytest.approx(g_qs, rel=1e-12, abs=0)
    # no renewal: one plain collision, impact-corrected
    assert plain[WALL_RENEW] == 0 and plain["tribo[3]"] == 1
    assert plain["tribo[2]"] == pytest.approx(q_inf * g_imp, rel=1e-12, abs=0)
    assert plain["tribo[5]"] == pytest.approx(g_imp, rel=1e-12, abs=0)


def test_hybrid_without_renewal_is_bit_identical_to_impact(tmp_path, driver):
    runs = {}
    for mode in ("impact", "hybrid"):
        work, res = _box(tmp_path, "", mode, steps=1500, stiffness=mode)
        rows = [r for r in thermo_rows(res.stdout) if "tribo[1]" in r]
        runs[mode] = (read_last_dump(work / "post"), rows)
    (i_atoms, i_rows), (h_atoms, h_rows) = runs["impact"], runs["hybrid"]
    print(
        f"impact vs hybrid (rolling_renewal 0): wall collisions {i_rows[-1]['tribo[3]']:.0f}, "
        f"pair {i_rows[-1]['tribo[4]']:.0f}, particle charge {i_rows[-1]['tribo[2]']:.6e} C"
    )
    assert i_rows[-1]["tribo[3]"] > 20 and i_rows[-1]["tribo[4]"] > 20
    assert i_rows == h_rows  # every thermo value, bit for bit
    assert i_atoms == h_atoms  # every dumped value, bit for bit


def test_hybrid_with_renewal_restarts_on_two_ranks_like_the_continuous_run(tmp_path, driver):
    work, res = _box(tmp_path, "rolling_renewal 1", "cont", stiffness="hybrid")
    ref = read_last_dump(work / "post")
    np2 = tmp_path / "np2"
    np2.mkdir()
    shutil.copytree(work / "restart", np2 / "restart")
    shutil.copy(work / "box.stl", np2 / "box.stl")
    deck = box_deck(
        np2, "restart", steps_after=BOX_STEPS, tribo_extra="rolling_renewal 1", stiffness="hybrid"
    )
    res2 = run_deck(deck, nprocs=2)
    atoms = read_last_dump(np2 / "post")
    last_ref = [r for r in thermo_rows(res.stdout) if WALL_RENEW in r][-1]
    last = [r for r in thermo_rows(res2.stdout) if WALL_RENEW in r][-1]
    q_ref, q = _array(ref, "f_tribo[1]"), _array(atoms, "f_tribo[1]")
    dq = np.abs(q - q_ref).max() / np.abs(q_ref).max()
    print(
        f"hybrid + renewal, restart on 2 ranks vs continuous: max |dq|/max|q| = {dq:.2e}, "
        f"wall renewals {last_ref[WALL_RENEW]:.0f}, pair renewals {last_ref[PAIR_RENEW]:.0f}"
    )
    assert last_ref[WALL_RENEW] > 0
    assert sorted(ref) == sorted(atoms)
    for column in ("f_tribo[2]", "f_tribo[3]"):
        assert np.array_equal(_array(atoms, column), _array(ref, column))
    assert dq <= 1e-12
    for key in ("tribo[3]", "tribo[4]", WALL_RENEW, PAIR_RENEW):
        assert last[key] == last_ref[key], key
