"""``fix tribocharge ... law fresh_area`` against closed forms (docs/fix_tribocharge.md,
docs/model.md#fresh-area-law): one impact moves Eq. 4 with the real S_m, a sphere rolling on
a plate charges with 2 a L whatever the stiffness scale, restarts carry the episodes and the
orientations, and pair episodes conserve charge on 1 and 2 ranks."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from plugin_decks import (
    HEADER,
    ROLL_RADIUS,
    box_deck,
    materials,
    num,
    read_last_dump,
    rolling_plate_deck,
    thermo_rows,
    two_body_deck,
    write_stl,
)

from tribodem.constants import EPSILON_0
from tribodem.engine import run_deck
from tribodem.physics import charge as charge_law
from tribodem.physics.hertz import effective_modulus, hertz_max_overlap, rayleigh_time

pytestmark = pytest.mark.liggghts

# every pytest.approx of a charge gives abs=0.0: its default abs=1e-12 is larger than the
# charges of these tests (1e-15 .. 1e-12 C) and would accept anything

E_P, E_W, NU = 8.7e9, 2.1e11, 0.3  # real moduli of sphere and wall [Pa], Poisson [1]
K_S, DPHI, GAP, XI = 0.02, 4.70 - 4.52, 130e-9, 2.0  # [C m^-2 V^-1], [V], [m], [1]
A_SP = 5.03e-7  # [m^2]
FRESH = f"law fresh_area stiffness_correction impact youngs_real {E_P!r} {E_W!r}"


def _estar(scale: float) -> float:
    return effective_modulus(scale * E_P, NU, scale * E_W, NU)


def _last(stdout: str) -> dict[str, float]:
    return [r for r in thermo_rows(stdout) if "tribo[2]" in r][-1]


# ------------------------------------------------------------------ one impact on a plate
IMPACT_R = 2e-4  # [m]
IMPACT_V = 0.5  # [m/s]


def _impact(
    work,
    scale: float,
    steps_per_contact: int = 4000,
    law: str = FRESH,
    gravity: float = 0.0,
    restitution: float = 1.0,
    duration: float | None = None,
) -> tuple[list[dict], float, float]:
    """A sphere hitting a plate head-on at IMPACT_V, no friction, at the stiffness scale
    (``gravity`` [m/s^2] pulls it back for more bounces, ``duration`` [s] is added to the
    one impact's time); returns the thermo rows (every ``steps_per_contact`` steps), the
    real S_m [m^2] of an impact at IMPACT_V and the contact time [s]."""
    r = IMPACT_R
    mass = 1500.0 * 4.0 / 3.0 * math.pi * r**3
    es = _estar(scale)
    d_max = hertz_max_overlap(mass, IMPACT_V, es, r)
    t_c = 2.94 * d_max / IMPACT_V  # Hertz contact time
    dt = t_c / steps_per_contact
    gap = 0.1 * d_max
    steps = int(((duration or 0.0) + 2 * gap / IMPACT_V + 1.5 * t_c) / dt)
    write_stl(
        work / "plate.stl",
        [
            ((-1e-3, -1e-3, 0), (1e-3, -1e-3, 0), (1e-3, 1e-3, 0)),
            ((-1e-3, -1e-3, 0), (1e-3, 1e-3, 0), (-1e-3, 1e-3, 0)),
        ],
    )
    deck = (
        HEADER
        + "region domain block -1e-3 1e-3 -1e-3 1e-3 -2e-4 1e-3 units box\ncreate_box 2 domain\n"
        + "neighbor 5e-5 bin\nneigh_modify delay 0\nhard_particles yes\n"
        + materials((scale * E_P, scale * E_W), restitution, 0.0)
        + "pair_style gran model hertz tangential history\npair_coeff * *\n"
        + f"timestep {num(dt)}\n"
        + "fix plate all mesh/surface file plate.stl type 2\n"
        + "fix wall all wall/gran model hertz tangential history mesh n_meshes 1 meshes plate\n"
        + f"fix tribo all tribocharge k_s {num(K_S)} work_function 4.52 4.70 "
        + f"a_sp {num(A_SP)} {num(A_SP)} n_meshes 1 meshes plate wall_work_function 4.70 "
        + f"{law}\n"
        + f"create_atoms 1 single 0 0 {num(r + gap)} units box\n"
        + f"set atom 1 diameter {num(2 * r)} density 1500\n"
        + f"velocity all set 0 0 {num(-IMPACT_V)}\n"
        + "fix integr all nve/sphere\n"
        + (f"fix grav all gravity {num(gravity)} vector 0 0 -1\n" if gravity else "")
        + "variable pz equal z[1]\n"
        + "thermo_style custom step f_tribo[1] f_tribo[2] f_tribo[3] f_tribo[5] v_pz\n"
        + f"thermo_modify format float %.17g\nthermo {steps_per_contact}\nrun {steps}\n"
    )
    (work / "in.impact").write_text(deck, encoding="ascii")
    s_real = math.pi * r * hertz_max_overlap(mass, IMPACT_V, _estar(1.0), r)
    rows = [r for r in thermo_rows(run_deck(work / "in.impact").stdout) if "tribo[2]" in r]
    return rows, s_real, t_c


@pytest.mark.parametrize("scale", [1e-3, 1e-1])
def test_one_impact_moves_eq4_with_the_real_peak_area(tmp_path, driver, scale):
    rows, s_real, t_c = _impact(tmp_path, scale)
    row = rows[-1]
    eq4 = float(charge_law.wall_transfer(0.0, A_SP, s_real, K_S, DPHI, GAP, XI))
    print(
        f"E x {scale:g}: t_c = {t_c:.3e} s, q = {row['tribo[2]']:.12e} C, Eq. 4 with the real "
        f"S_m = {s_real:.6e} m^2: {eq4:.12e} C, rel. {row['tribo[2]'] / eq4 - 1:.2e}"
    )
    assert row["tribo[3]"] == 1  # one episode
    # the sampled peak overlap misses the true one by O((pi/steps)^2 / 2) ~ 3e-7
    assert row["tribo[2]"] == pytest.approx(eq4, rel=2e-6, abs=0.0)
    assert row["tribo[1]"] == -row["tribo[2]"]


def test_bouncing_sphere_charges_only_at_its_first_contact(tmp_path, driver):
    """Pulled back by gravity, restitution 0.8, no spin: the sphere re-touches the same
    spot with ever smaller areas, so one episode and no charge after the first contact,
    where the collision law counts (and charges) every bounce."""
    kw = {"gravity": 2000.0, "restitution": 0.8, "duration": 1.5e-3, "steps_per_contact": 500}
    (tmp_path / "fresh").mkdir()
    (tmp_path / "collision").mkdir()
    fresh, _, _ = _impact(tmp_path / "fresh", 1e-3, **kw)
    plain, _, _ = _impact(
        tmp_path / "collision",
        1e-3,
        law=f"stiffness_correction impact youngs_real {E_P!r} {E_W!r}",
        **kw,
    )
    # the first row after the first contact (charged, back above the plate)
    first = next(r for r in fresh if r["tribo[2]"] != 0.0 and r["pz"] > IMPACT_R)
    print(
        f"collision law: {plain[-1]['tribo[3]']:.0f} collisions, q = {plain[-1]['tribo[2]']:.6e} C;"
        f" fresh area: {fresh[-1]['tribo[3]']:.0f} episode(s), q after the first contact "
        f"{first['tribo[2]']:.15e} C, at the end {fresh[-1]['tribo[2]']:.15e} C"
    )
    assert plain[-1]["tribo[3]"] >= 4  # it did bounce
    assert fresh[-1]["tribo[3]"] == 1
    assert fresh[-1]["tribo[2]"] == first["tribo[2]"]


# ---------------------------------------------------------------- rolling on a plate
ROLL_V = 1.0  # [m/s]
ROLL_DT = 1e-7  # [s]
ROLL_STEPS = 10000  # L = 1 mm


def _weight_overlap(scale: float) -> float:
    """DEM overlap of the rolling sphere under its weight at the stiffness scale [m]:
    m g = 4/3 E*_sim sqrt(R) delta^(3/2)."""
    r = ROLL_RADIUS
    mass = 1500.0 * 4.0 / 3.0 * math.pi * r**3
    return (3.0 * mass * 9.81 / (4.0 * _estar(scale) * math.sqrt(r))) ** (2.0 / 3.0)


def _rolled_charge(scale: float) -> tuple[float, float, float]:
    """The fresh-area rule stepped as the fix steps it: the first touching step grows S,
    each further step travels 2 a v dt; returns (q [C], a [m], S [m^2])."""
    r = ROLL_RADIUS
    delta = -((r - _weight_overlap(scale)) - r)  # as the fix computes it from z
    s0 = math.pi * r * delta * scale**0.4  # (E*_sim/E*_real)^(2/5), the ratio being the scale
    a = math.sqrt(r * delta * scale ** (2.0 / 3.0))
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    q = float(charge_law.wall_transfer(0.0, A_SP, s0, K_S, DPHI, GAP, XI))
    travel = 2.0 * a * ROLL_V * ROLL_DT
    g = K_S * travel * XI * GAP / (EPSILON_0 * A_SP)
    q = q_inf - (q_inf - q) * (1.0 - g) ** (ROLL_STEPS - 1)
    return q, a, s0


def _roll(work, scale, extra="", **kw):
    work.mkdir()
    deck = rolling_plate_deck(
        work,
        f"{FRESH} {extra}",
        _weight_overlap(scale),
        kw.pop("velocity", ROLL_V),
        ROLL_DT,
        ROLL_STEPS,
        k_s=K_S,
        a_sp=A_SP,
        youngs=(scale * E_P, scale * E_W),
        variables="soft_particles yes\n" if scale * E_P < 5e6 else "",
        **kw,
    )
    return deck, thermo_rows(run_deck(deck).stdout)


def test_rolling_charge_is_independent_of_the_stiffness_scale(tmp_path, driver):
    charges = {}
    for scale in (1e-4, 1e-2, 1.0):
        _, rows = _roll(tmp_path / f"s{scale:g}", scale)
        rolled = [r for r in rows if r["Step"] == ROLL_STEPS][-1]
        q_ref, a, s0 = _rolled_charge(scale)
        charges[scale] = rolled["tribo[2]"]
        print(
            f"E x {scale:g}: overlap {_weight_overlap(scale):.4e} m, a = {a:.6e} m, "
            f"S_0 = {s0:.4e} m^2 (2aL = {2 * a * 1e-3:.4e}): q = {rolled['tribo[2]']:.12e} C, "
            f"stepped rule {q_ref:.12e} C"
        )
        assert rolled["tribo[3]"] == 1  # one episode however far it rolls
        assert rolled["tribo[2]"] == pytest.approx(q_ref, rel=1e-6, abs=0.0)
        assert rows[-1]["tribo[2]"] == rolled["tribo[2]"]  # the lift-off adds nothing
    spread = max(charges.values()) / min(charges.values()) - 1.0
    print(f"spread of the rolled charge over the scales 1e-4 .. 1: {spread:.2e}")
    assert spread < 0.01


def _footprint_charge(scale: float) -> tuple[float, float, int]:
    """The footprint rule stepped by hand for the rolling sphere (docs/model.md#travel-at-
    the-footprints-resolution): the body-frame point turns by φ = ω dt per step, so k steps
    from the anchor it is d = 2R sin(k φ/2) away; at d ≥ 2a the charge moves with 2a d and
    the anchor moves. Returns (q [C], the band's closed-form q [C], jumps)."""
    r = ROLL_RADIUS
    q, a, s0 = _rolled_charge(scale)  # only a and S_0 are used from it
    q = float(charge_law.wall_transfer(0.0, A_SP, s0, K_S, DPHI, GAP, XI))
    q_first = q
    phi = ROLL_V / r * ROLL_DT
    anchor, jumps = 0, 0
    for k in range(1, ROLL_STEPS):
        d = 2.0 * r * math.sin((k - anchor) * phi / 2.0)
        if d >= 2.0 * a:
            q += float(charge_law.wall_transfer(q, A_SP, 2.0 * a * d, K_S, DPHI, GAP, XI))
            anchor, jumps = k, jumps + 1
    # charge against distance rolled: the band (a_A + a) L = 2aL, L = (steps - 1) v dt
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    g = K_S * 2.0 * a * ROLL_V * ROLL_DT * (ROLL_STEPS - 1) * XI * GAP / (EPSILON_0 * A_SP)
    return q, q_inf - (q_inf - q_first) * math.exp(-g), jumps


@pytest.mark.parametrize("scale", [1e-4, 1.0])
def test_footprint_rolling_charge_counts_the_band_at_two_stiffness_scales(tmp_path, driver, scale):
    """``fresh_travel footprint``: the rolled charge is the stepped footprint rule's (to
    1e-6) and the band 2aL's (to 1 %), and below the path rule's by less than a 2a lag."""
    _, rows = _roll(tmp_path / "foot", scale, "fresh_travel footprint")
    _, path_rows = _roll(tmp_path / "path", scale)
    q_foot = [r for r in rows if r["Step"] == ROLL_STEPS][-1]
    q_path = [r for r in path_rows if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]
    q_ref, q_band, jumps = _footprint_charge(scale)
    print(
        f"E x {scale:g}: footprint q = {q_foot['tribo[2]']:.12e} C, stepped rule {q_ref:.12e} "
        f"({jumps} jumps), band 2aL {q_band:.12e}, path rule {q_path:.12e}"
    )
    assert jumps > 100
    assert q_foot["tribo[3]"] == 1  # one episode
    assert q_foot["tribo[2]"] == pytest.approx(q_ref, rel=1e-6, abs=0.0)
    assert q_foot["tribo[2]"] == pytest.approx(q_band, rel=0.01, abs=0.0)
    assert 0.0 < 1.0 - q_foot["tribo[2]"] / q_path < 0.01
    assert rows[-1]["tribo[2]"] == q_foot["tribo[2]"]  # the lift-off adds nothing


SPIN = ROLL_V / ROLL_RADIUS  # [rad/s]


def test_sphere_carried_by_a_surface_velocity_wall_gains_only_its_first_area(tmp_path, driver):
    """At rest on a plate with surface_ang_vel about y, spinning with the wall's Omega: in
    the wall's co-rotating frame its contact point does not move (no travel); spinning
    against a plain plate it travels R Omega t."""
    wall = f"surface_ang_vel origin 0 0 0 axis 0 1 0 omega {SPIN!r}"
    _, carried = _roll(tmp_path / "carried", 1.0, velocity=0.0, omega=(0, SPIN, 0), mesh_extra=wall)
    _, plain = _roll(tmp_path / "plain", 1.0, velocity=0.0, omega=(0, SPIN, 0))
    q_roll, _, s0 = _rolled_charge(1.0)
    q_first = float(charge_law.wall_transfer(0.0, A_SP, s0, K_S, DPHI, GAP, XI))
    print(
        f"carried: q = {carried[-1]['tribo[2]']:.12e} C (first area {q_first:.12e}); plain "
        f"plate: {plain[-1]['tribo[2]']:.12e} C (rolled {q_roll:.12e})"
    )
    assert carried[-1]["tribo[2]"] == pytest.approx(q_first, rel=1e-6, abs=0.0)
    assert plain[-1]["tribo[2]"] == pytest.approx(q_roll, rel=1e-6, abs=0.0)


# ---------------------------------------------------------------- restart continuity
def _restart_pair(root, scale, **kw):
    """The rolling deck run through (``cont``), and the same split by write_restart at
    half-way into two decks (``second`` reads the restart); returns both final rows."""
    half = ROLL_STEPS // 2
    deck, cont = _roll(root / "cont", scale, **kw)
    text = deck.read_text(encoding="ascii")
    first = text.replace(
        f"run {ROLL_STEPS}\n", f"run {half}\nwrite_restart r.restart\nrun {ROLL_STEPS - half}\n"
    )
    deck.write_text(first, encoding="ascii")
    split = thermo_rows(run_deck(deck).stdout)
    body = text.split("read_data sphere.data\n", 1)[1]
    second = (
        "atom_modify map array\nread_restart r.restart\nnewton off\ncommunicate single vel yes\n"
        + body.replace(f"run {ROLL_STEPS}\n", f"run {ROLL_STEPS - half}\n")
    )
    path = deck.parent / "in.second"
    path.write_text(second, encoding="ascii")
    resumed = thermo_rows(run_deck(path).stdout)
    return cont, split, resumed


@pytest.mark.parametrize(
    "case",
    ["rolling", "carried"],
)
def test_restart_carries_episodes_and_orientations(tmp_path, driver, case):
    """Dropping the episode would count S_0 again after the restart, dropping the sphere's
    or the wall frame's quaternion would make the contact point jump: either changes the
    charge by far more than the tolerance (printed)."""
    kw = {}
    if case == "carried":
        kw = {
            "velocity": 0.0,
            "omega": (0, SPIN, 0),
            "mesh_extra": f"surface_ang_vel origin 0 0 0 axis 0 1 0 omega {SPIN!r}",
        }
    cont, split, resumed = _restart_pair(tmp_path, 1e-2, **kw)
    q_cont = [r for r in cont if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]
    q_split = [r for r in split if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]
    q_res = [r for r in resumed if r["Step"] == ROLL_STEPS][-1]
    _, _, s0 = _rolled_charge(1e-2)
    q_first = float(charge_law.wall_transfer(0.0, A_SP, s0, K_S, DPHI, GAP, XI))
    print(
        f"{case}: continuous {q_cont:.15e} C, with write_restart {q_split:.15e}, resumed "
        f"{q_res['tribo[2]']:.15e}; S_0 counted again would add ~{q_first:.3e} C"
    )
    assert q_split == q_cont
    assert q_res["tribo[2]"] == pytest.approx(q_cont, rel=1e-13, abs=0.0)
    assert q_first > 1e5 * 1e-13 * q_cont  # a dropped episode would fail the test
    assert q_res["tribo[3]"] == 1  # the episode goes on: no new one after the restart


def test_restart_carries_the_footprint_anchor(tmp_path, driver):
    """``fresh_travel footprint``: a restart at half-way continues the roll to 1e-13. A
    dropped anchor (zeros) would count a jump of about a R at the first step after it, a
    reset one (at the point of that step) would lose up to 2a of travel: both far above."""
    cont, split, resumed = _restart_pair(tmp_path, 1e-2, extra="fresh_travel footprint")
    q_cont = [r for r in cont if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]
    q_split = [r for r in split if r["Step"] == ROLL_STEPS][-1]["tribo[2]"]
    q_res = [r for r in resumed if r["Step"] == ROLL_STEPS][-1]
    _, a, _ = _rolled_charge(1e-2)
    q_inf = float(charge_law.equilibrium_charge_density(DPHI, GAP, XI)) * A_SP
    dropped = K_S * a * ROLL_RADIUS * (q_inf - q_cont) * XI * GAP / (EPSILON_0 * A_SP)
    print(
        f"footprint: continuous {q_cont:.15e} C, with write_restart {q_split:.15e}, resumed "
        f"{q_res['tribo[2]']:.15e}; a dropped anchor would add ~{dropped:.3e} C"
    )
    assert q_split == q_cont
    assert q_res["tribo[2]"] == pytest.approx(q_cont, rel=1e-13, abs=0.0)
    assert dropped > 1e5 * 1e-13 * q_cont
    assert q_res["tribo[3]"] == 1


# ---------------------------------------------------- pairs: 1 and 2 ranks, restart on 2
BOX_STEPS = 3000


@pytest.fixture(scope="module")
def fresh_box(tmp_path_factory, driver):
    root = tmp_path_factory.mktemp("freshbox")
    work = root / "cont"
    work.mkdir()
    box_deck(
        work, "init", steps_before=BOX_STEPS, steps_after=BOX_STEPS, tribo_extra="law fresh_area"
    )
    res = run_deck(work / "in.box_init")
    np2 = root / "np2"
    np2.mkdir()
    shutil.copytree(work / "restart", np2 / "restart")
    shutil.copy(work / "box.stl", np2 / "box.stl")
    deck = box_deck(np2, "restart", steps_after=BOX_STEPS, tribo_extra="law fresh_area")
    res2 = run_deck(deck, nprocs=2)
    return {
        "np1": (read_last_dump(work / "post"), res.stdout),
        "np2": (read_last_dump(np2 / "post"), res2.stdout),
    }


def _worst_imbalance(stdout: str) -> float:
    rows = [r for r in thermo_rows(stdout) if "tribo[1]" in r and r["tribo[2]"] != 0]
    return max(
        abs(r["tribo[1]"] + r["tribo[2]"]) / (abs(r["tribo[1]"]) + abs(r["tribo[2]"])) for r in rows
    )


def _column(atoms: dict, column: str) -> np.ndarray:
    return np.array([atoms[i][column] for i in sorted(atoms)])


def test_fresh_area_conserves_charge_on_one_and_two_ranks(fresh_box):
    for name in ("np1", "np2"):
        atoms, stdout = fresh_box[name]
        last = _last(stdout)
        worst = _worst_imbalance(stdout)
        print(
            f"{name}: wall episodes {last['tribo[3]']:.0f}, pair episodes {last['tribo[4]']:.0f}, "
            f"worst |wall + particles|/(|wall| + |particles|) = {worst:.2e}"
        )
        assert last["tribo[3]"] > 20 and last["tribo[4]"] > 20
        assert worst <= 1e-15
        q = _column(atoms, "f_tribo[1]")
        assert q.sum() == pytest.approx(last["tribo[2]"], rel=0.0, abs=1e-13 * np.abs(q).sum())
    assert "on 2 procs" in fresh_box["np2"][1]


def test_fresh_area_restart_on_two_ranks_reproduces_the_continuous_run(fresh_box):
    ref, ref_out = fresh_box["np1"]
    atoms, out = fresh_box["np2"]
    q_ref, q = _column(ref, "f_tribo[1]"), _column(atoms, "f_tribo[1]")
    dq = np.abs(q - q_ref).max() / np.abs(q_ref).max()
    print(f"restart on 2 ranks vs continuous: max |dq|/max|q| = {dq:.2e}")
    assert dq <= 1e-12
    for column in ("f_tribo[2]", "f_tribo[3]"):
        assert np.array_equal(_column(atoms, column), _column(ref, column))
    for key in ("tribo[3]", "tribo[4]"):
        assert _last(out)[key] == _last(ref_out)[key], key


def test_law_collision_is_bit_identical_to_no_keyword(tmp_path, driver):
    runs = {}
    for name, extra in (("absent", ""), ("collision", "law collision")):
        work = tmp_path / name
        work.mkdir()
        box_deck(work, "init", steps_before=1500, steps_after=1500, tribo_extra=extra)
        res = run_deck(work / "in.box_init")
        rows = [r for r in thermo_rows(res.stdout) if "tribo[1]" in r]
        runs[name] = (read_last_dump(work / "post"), rows)
    (a_atoms, a_rows), (c_atoms, c_rows) = runs["absent"], runs["collision"]
    print(f"wall collisions {a_rows[-1]['tribo[3]']:.0f}, pair {a_rows[-1]['tribo[4]']:.0f}")
    assert a_rows[-1]["tribo[3]"] > 20 and a_rows[-1]["tribo[4]"] > 20
    assert a_rows == c_rows  # every thermo value, bit for bit
    assert a_atoms == c_atoms  # every dumped value (charges at %.17g), bit for bit


# ------------------------------------------- pair episodes: kept near, dropped out of reach
PAIR_R = 1e-4  # primary sphere radius [m]
PAIR_KS, PAIR_ASP, PAIR_Q0 = 0.005, 6.3e-8, 1e-13  # [C m^-2 V^-1], [m^2], [C]


def _two_bodies(work, gap_radii: float, steps: int, law: str) -> dict:
    """Two 2-sphere bodies meeting head-on again and again between two plates (no spin,
    the same spots meet), ``gap_radii`` r apart at the start; returns the dumped atoms."""
    work.mkdir()
    dt = 0.05 * rayleigh_time(PAIR_R, 1500.0, 8.7e9, NU)
    case = two_body_deck(
        work, PAIR_R, 0.5, PAIR_Q0, PAIR_KS, PAIR_ASP, steps, gap_radii * PAIR_R, dt
    )
    text = case["deck"].read_text(encoding="ascii")
    case["deck"].write_text(text.replace("initial_charge v_qinit", f"initial_charge v_qinit {law}"))
    run_deck(case["deck"])
    return read_last_dump(work / "post")


def test_pair_episode_is_kept_within_reach_and_dropped_beyond(tmp_path, driver):
    """Bodies that stay within the neighbour list's reach (gap 0.02 r < skin 0.3 r) between
    meetings continue one episode: only the first meeting charges. Bodies that part by more
    than the skin start a new episode at every meeting, which then charges like the
    collision law's collision (same area, f = 1 without a stiffness correction)."""
    near = _two_bodies(tmp_path / "near", 0.02, 6000, "law fresh_area")
    near_c = _two_bodies(tmp_path / "near_c", 0.02, 6000, "law collision")
    far = _two_bodies(tmp_path / "far", 0.6, 60000, "law fresh_area")
    far_c = _two_bodies(tmp_path / "far_c", 0.6, 60000, "law collision")
    for name, atoms in (("near", near), ("near_c", near_c), ("far", far), ("far_c", far_c)):
        print(
            f"{name}: meetings/episodes {atoms[1]['f_tribo[3]']:.0f}, "
            f"q1 {atoms[1]['f_tribo[1]']:.6e}"
        )
    assert near_c[1]["f_tribo[3]"] >= 3 and far_c[1]["f_tribo[3]"] >= 2
    assert near[1]["f_tribo[3]"] == near[4]["f_tribo[3]"] == 1
    # kept: the later meetings add only travel (the bodies, inserted within 1e-3 r of the
    # axis, meet slightly off-centre and turn a little), far less than one more meeting
    first = _two_bodies(tmp_path / "first", 0.02, 600, "law fresh_area")[1]["f_tribo[1]"]
    assert abs(near[1]["f_tribo[1]"] - first) < 1e-2 * (PAIR_Q0 - first)
    # dropped: every meeting a new episode, charging as the collision law's collision (its
    # travel is some 1e-5 of the transfer)
    assert far[1]["f_tribo[3]"] == far[4]["f_tribo[3]"] == far_c[1]["f_tribo[3]"]
    assert far[1]["f_tribo[1]"] == pytest.approx(far_c[1]["f_tribo[1]"], rel=1e-4, abs=0.0)
    for atoms in (near, far):
        assert atoms[1]["f_tribo[1]"] + atoms[4]["f_tribo[1]"] == pytest.approx(
            PAIR_Q0, rel=1e-12, abs=0.0
        )
