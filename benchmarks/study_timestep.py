"""Timestep sweep: dt = 0.05 … 0.5 of the Rayleigh time (issue 8).

Two scenes, both cases/quick.toml (40 pei2015-dmax-III particles, 8 primary spheres,
E × 1e-4, whose Rayleigh time of the smallest primary sphere sets dt):

``energy``: a conservative bed to measure the integrator's energy error. Restitution 1
(no Hertz damping), friction 0 (no tangential force), drum at rest, the particles
falling and bouncing from their insertion for ``--energy-duration`` s. The total
energy E = Σ ½ m v_c² + ½ ωᵀ I ω + m g z_c of the rigid bodies is reconstructed from
the dumps (:func:`body_energies`: centre and orientation of every body from its
primary spheres by a Kabsch fit to the template, v_c and ω by least squares from the
sphere velocities, mass and inertia from run.json) and its drift
(E(t_end) − E(t_0)) / (N m g D) per second is reported, D the drum diameter.

``drum``: the charging scene itself (restitution 0.5, friction 0.5, 30 rpm,
``--duration`` s, all points restart from one settled bed at 0.15 t_R): k_c with σ_∞
fixed, the largest sphere speed, lost atoms (the deck aborts on a lost atom), wall
time per simulated second.

A point fails when LIGGGHTS stops (lost atoms), the energy drift exceeds
:data:`DRIFT_LIMIT`, or k_c leaves the tolerance (5 %, or twice the run-to-run scatter of
``noise.json``) of the smallest-dt value; the largest sound fraction is the rule of
``tribodem advise`` (:func:`tribodem.advise.largest_timestep`).

    python benchmarks/study_timestep.py            # both scenes, chart docs/results/timestep.png
    python benchmarks/study_timestep.py --plot-only
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
from study_common import (
    QUICK,
    QUICK_SPHERES,
    Point,
    add_extra,
    collect,
    common_args,
    figure,
    finite,
    kc_tolerance,
    machine_note,
    mark_failures,
    run_or_collect,
    save_figure,
    write_results,
)

from tribodem.advise import largest_timestep
from tribodem.run_layout import load_run_json

FRACTIONS = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7, 1.0, 2.0, 4.0)
"""dt / t_Rayleigh of the points (the issue asks 0.05-0.5; 0.7-4 look for the break)."""
DRIFT_LIMIT = 0.25
"""Largest accepted |energy drift| per simulated second, relative to N m g D [-]: 5 % of
N m g D in the 0.2 s of the energy scene. The scene's drift at dt ≤ 0.2 t_R is 0.001-0.06
per second, made of single events (two bodies gaining energy in one 5 ms frame), not of a
steady dt-dependent drift, so the limit sits well above that floor."""
GRAVITY = 9.81
COLUMNS = [
    "point",
    "status",
    "failure",
    "scene",
    "fraction",
    "timestep",
    "dt_fraction",
    "energy_drift_per_s",
    "energy_drift_max",
    "energy_scale",
    "k_c_fixed",
    "k_c_fixed_err",
    "k_c",
    "sigma_final",
    "vmax_max",
    "atoms_final",
    "natoms",
    "max_gain",
    "rotate_steps",
    "rotation_wall_s",
    "wall_per_sim_s",
    "sim_cpu_s",
    "machine.cpu",
    "machine.load1",
]


def rayleigh_time_pinned(scale: float = 1e-4) -> float:
    """Rayleigh time of the smallest sphere of the pinned tree (QUICK_SPHERES) at E × scale [s]
    (quick.toml materials: ρ = 1500 kg/m³, E = 8.7e9 Pa, ν = 0.3)."""
    from tribodem.physics.hertz import rayleigh_time

    r_min = float(np.loadtxt(QUICK_SPHERES, ndmin=2)[:, 3].min())
    return rayleigh_time(r_min, 1500.0, 8.7e9 * scale, 0.3)


def points(
    duration: float,
    energy_duration: float,
    fractions: tuple[float, ...] = FRACTIONS,
    case: Path = QUICK,
    scale: float = 1e-4,
    settle_duration: float = 0.02,
) -> list[Point]:
    """Energy-scene points (own insertion each) and drum points (shared settled bed).

    For ``cases/quick.toml`` all use the pinned sphere tree, and dt = fraction × its
    Rayleigh time at E × ``scale`` in seconds (a later sphere-tree fit would otherwise change
    the Rayleigh time the fraction refers to). Any other ``case`` gives dt as
    ``"<fraction> rayleigh"``, resolved by the case at its own DEM modulus.
    """
    pin = QUICK_SPHERES if case == QUICK else None
    t_r = rayleigh_time_pinned(scale) if pin is not None else None

    def dt(f: float) -> str:
        return f"run.timestep={f * t_r:.6g}" if t_r is not None else f"run.timestep={f:g} rayleigh"

    pts = []
    cons = [
        "particles.restitution=1.0",
        "particles.friction=0.0",
        "drum.restitution=1.0",
        "drum.friction=0.0",
        "drum.rpm=0.0",
        "run.settle_min_time=0.0",
        "run.settle_max_time=0.01",
        f"run.duration={energy_duration}",
        "run.dump_interval=0.005",
        "run.restart_interval=10",
        "run.force_timestep=true",
    ]
    for f in fractions:
        pts.append(
            Point(
                f"energy_f{f:g}",
                case,
                [*cons, dt(f)],
                {"scene": "energy", "fraction": f},
                timeout=1800,
                pin_spheres=pin,
            )
        )
    # the drum points restart from one bed settled at 0.15 t_R (20 ms of rotation, not charted)
    drum = ["run.dump_interval=0.02", "run.restart_interval=10", "run.force_timestep=true"]
    pts.append(
        Point(
            "drum_settle",
            case,
            [*drum, f"run.duration={settle_duration:g}", dt(0.15)],
            {"scene": "settle", "fraction": 0.15},
            timeout=3600,
            pin_spheres=pin,
        )
    )
    for f in fractions:
        pts.append(
            Point(
                f"drum_f{f:g}",
                case,
                [*drum, f"run.duration={duration}", dt(f)],
                {"scene": "drum", "fraction": f},
                settle_from="drum_settle",
                timeout=3600 * 4,
                pin_spheres=pin,
            )
        )
    return pts


def _kabsch(template: np.ndarray, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R and centre c with pos ≈ c + R template (least squares)."""
    pb, qb = template.mean(axis=0), pos.mean(axis=0)
    h = (template - pb).T @ (pos - qb)
    u, _s, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rot = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return rot, qb - rot @ pb


def _moduli(m: dict[str, Any]) -> tuple[float, float]:
    """Effective DEM moduli E* of sphere-sphere and sphere-wall contacts [Pa] (one kind)."""
    k = m["particle_types"]["1"]
    s = float(m.get("stiffness_scale", 1.0))
    e, nu = float(k["youngs_modulus"]) * s, float(k["poisson_ratio"])
    ew = float(m["drum"].get("youngs_modulus", 2.1e11)) * s
    nuw = float(m["drum"].get("poisson_ratio", 0.3))
    return 1.0 / (2 * (1 - nu**2) / e), 1.0 / ((1 - nu**2) / e + (1 - nuw**2) / ew)


def elastic_energy(
    x: np.ndarray,
    r: np.ndarray,
    mol: np.ndarray,
    moduli: tuple[float, float],
    drum: tuple[np.ndarray, np.ndarray],
) -> float:
    """Hertz elastic energy Σ (8/15) E* √R* δ^(5/2) of all contacts [J].

    Pairs of spheres of different bodies, and each sphere with each facet plane of the
    (convex) drum, ``drum`` = (normals, offsets) of :func:`drum_planes`. LIGGGHTS'
    ``hertz`` force is (4/3) E* √R* δ^(3/2), whose potential this is.
    """
    from scipy.spatial import cKDTree

    e_pair, e_wall = moduli
    tree = cKDTree(x)
    pairs = tree.query_pairs(2.0 * float(r.max()), output_type="ndarray")
    energy = 0.0
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        keep = mol[i] != mol[j]
        i, j = i[keep], j[keep]
        d = np.linalg.norm(x[i] - x[j], axis=1)
        delta = r[i] + r[j] - d
        c = delta > 0
        rs = r[i][c] * r[j][c] / (r[i][c] + r[j][c])
        energy += float(np.sum(8.0 / 15.0 * e_pair * np.sqrt(rs) * delta[c] ** 2.5))
    normals, offsets = drum
    # the drum is convex and the centres are inside it: distance to each facet plane
    delta = r[:, None] - (offsets[None, :] - x @ normals.T)
    c = delta > 0
    rr = np.broadcast_to(r[:, None], delta.shape)
    energy += float(np.sum(8.0 / 15.0 * e_wall * np.sqrt(rr[c]) * delta[c] ** 2.5))
    return energy


def drum_planes(stl: Path) -> tuple[np.ndarray, np.ndarray]:
    """Distinct outward facet planes (unit normals n, offsets d = n·v) of the drum mesh."""
    import trimesh

    mesh = trimesh.load_mesh(stl, process=True)
    n = np.asarray(mesh.face_normals)
    d = np.einsum("ij,ij->i", n, mesh.triangles[:, 0, :])
    key = np.round(np.column_stack([n, d / mesh.scale]), 9)
    _u, idx = np.unique(key, axis=0, return_index=True)
    return n[idx], d[idx]


def body_energies(run_dir: Path) -> tuple[np.ndarray, np.ndarray, float]:
    """Total mechanical energy of the rigid bodies per dump frame.

    E = Σ_b [½ m v_c² + ½ ωᵀ (R I Rᵀ) ω + m g z_c] + Σ_contacts (8/15) E* √R* δ^(5/2)
    [J], with gravity along −z (:func:`elastic_energy` for the contacts).

    Returns
    -------
    time : (n,) float
        t = (step − charge_start_step) · timestep [s].
    energy : (n,) float
        Total energy [J].
    scale : float
        N m g D, the energy scale of the drift [J].
    """
    from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths

    m = load_run_json(run_dir)
    kinds = {}
    for t, k in m["particle_types"].items():
        sph = np.loadtxt(run_dir / k["spheres_file"], ndmin=2)
        kinds[int(t)] = (float(k["mass"]), np.asarray(k["inertia"], dtype=float), sph[:, :3])
    start, dt = int(m["charge_start_step"]), float(m["timestep"])
    paths = sorted_dump_paths((run_dir / "post").glob("dump.*.txt"))
    cols = ["id", "mol", "type", "x", "y", "z", "vx", "vy", "vz", "radius"]
    mat = _moduli(m)
    drum = drum_planes(run_dir / "drum.stl")
    times, energies = [], []
    n_bodies = 0
    mass_total = 0.0
    for fr in iter_dump_frames(paths, columns=cols):
        if fr.step < start:
            continue
        ids, mol, typ = fr.ints("id"), fr.ints("mol"), fr.ints("type")
        x = np.column_stack([fr["x"], fr["y"], fr["z"]])
        v = np.column_stack([fr["vx"], fr["vy"], fr["vz"]])
        order = np.lexsort((ids, mol))
        ids, mol, typ, x, v = ids[order], mol[order], typ[order], x[order], v[order]
        fr_radius = np.asarray(fr["radius"])[order]
        bounds = np.flatnonzero(np.diff(mol)) + 1
        e = 0.0
        mt = 0.0
        for sl in np.split(np.arange(mol.size), bounds):
            mass, inertia, tmpl = kinds[int(typ[sl[0]])]
            if len(sl) == 1:
                vc, omega, rot, zc = v[sl[0]], np.zeros(3), np.eye(3), x[sl[0], 2]
            else:
                rot, c = _kabsch(tmpl, x[sl])
                d = x[sl] - c
                # v_i = v_c + ω × d_i = v_c − [d_i]× ω
                a = np.zeros((3 * len(sl), 6))
                for j, dj in enumerate(d):
                    a[3 * j : 3 * j + 3, :3] = np.eye(3)
                    a[3 * j : 3 * j + 3, 3:] = -np.array(
                        [[0, -dj[2], dj[1]], [dj[2], 0, -dj[0]], [-dj[1], dj[0], 0]]
                    )
                sol, *_ = np.linalg.lstsq(a, v[sl].ravel(), rcond=None)
                vc, omega, zc = sol[:3], sol[3:], c[2]
            i_world = rot @ inertia @ rot.T
            e += 0.5 * mass * vc @ vc + 0.5 * omega @ i_world @ omega + mass * GRAVITY * zc
            mt += mass
        e += elastic_energy(x, fr_radius, mol, mat, drum)
        times.append((fr.step - start) * dt)
        energies.append(e)
        n_bodies = len(bounds) + 1
        mass_total = mt
    diameter = float(m["drum"]["diameter"])
    del n_bodies
    return np.asarray(times), np.asarray(energies), mass_total * GRAVITY * diameter


def add_energy(rec: dict[str, Any], run_dir: Path) -> None:
    """Energy drift of an energy-scene point (in place)."""
    if rec.get("status") != "ok" or rec.get("scene") != "energy":
        return
    try:
        t, e, scale = body_energies(run_dir)
    except Exception as exc:
        rec["energy_error"] = str(exc)
        return
    if t.size < 2:
        return
    rel = (e - e[0]) / scale
    rec["energy_scale"] = scale
    rec["energy_drift_max"] = float(np.max(np.abs(rel)))
    rec["energy_drift_per_s"] = float((rel[-1]) / (t[-1] - t[0]))
    np.savetxt(
        run_dir / "energy.csv",
        np.column_stack([t, e, rel]),
        delimiter=",",
        header="time,energy,relative_drift",
        comments="",
    )


def judge(recs: list[dict[str, Any]], tol: float | None = None) -> dict[str, Any]:
    """Largest sound fraction by the rule of tribodem advise
    (:func:`tribodem.advise.largest_timestep`; ``tol`` default
    :func:`study_common.kc_tolerance`), the first failing fraction of each criterion, and
    ``judgement`` on the failing records."""
    tol = kc_tolerance() if tol is None else tol
    out: dict[str, Any] = {"tolerance": tol}
    en = sorted((r for r in recs if r.get("scene") == "energy"), key=lambda r: r["fraction"])
    bad_e = [
        r["fraction"]
        for r in en
        if r.get("status") != "ok"
        or not finite(r.get("energy_drift_per_s"))
        or abs(r["energy_drift_per_s"]) > DRIFT_LIMIT
    ]
    out["energy_first_failure"] = min(bad_e) if bad_e else None
    dr = sorted((r for r in recs if r.get("scene") == "drum"), key=lambda r: r["fraction"])
    ref = next((r for r in dr if r.get("status") == "ok" and finite(r.get("k_c_fixed"))), None)
    bad_d = []
    for r in dr:
        if r.get("status") != "ok" or not finite(r.get("k_c_fixed")):
            bad_d.append(r["fraction"])
            r["judgement"] = r.get("failure") or "no k_c"
        elif ref and abs(r["k_c_fixed"] / ref["k_c_fixed"] - 1) > tol:
            bad_d.append(r["fraction"])
            r["judgement"] = f"k_c off by > {tol:.0%}"
    out["drum_first_failure"] = min(bad_d) if bad_d else None
    out["k_c_reference"] = ref["k_c_fixed"] if ref else None
    out["k_c_reference_fraction"] = ref["fraction"] if ref else None
    drum = [
        {"fraction": r["fraction"], "k_c": r.get("k_c_fixed"), "status": r.get("status")}
        for r in dr
    ]
    energy = [
        {"fraction": r["fraction"], "drift_per_s": r.get("energy_drift_per_s"), "status": "ok"}
        if r.get("status") == "ok"
        else {"fraction": r["fraction"], "status": "failed", "failure": r.get("failure")}
        for r in en
    ]
    best, first, why = largest_timestep(drum, energy, tol, DRIFT_LIMIT)
    out.update(largest_sound_fraction=best, first_failure=first, failure_reason=why)
    return out


SCENE_TITLE = "40 × pei2015-dmax-III, 8 spheres, E×1e-4"
"""The scene named in the figure title (main sets it for --case / --set runs)."""


def plot(recs: list[dict[str, Any]], out: Path) -> None:
    """Energy drift, k_c and cost against dt / t_R, failures marked."""
    fig, axs = figure(3)
    tol = kc_tolerance(out.parent)
    en = sorted((r for r in recs if r.get("scene") == "energy"), key=lambda r: r["fraction"])
    dr = sorted((r for r in recs if r.get("scene") == "drum"), key=lambda r: r["fraction"])
    ok_e = [r for r in en if finite(r.get("energy_drift_per_s"))]
    ax = axs[0]
    ax.plot(
        [r["fraction"] for r in ok_e],
        [abs(r["energy_drift_per_s"]) for r in ok_e],
        "o-",
        label="|ΔE| / (N m g D) per s",
    )
    ax.plot(
        [r["fraction"] for r in ok_e],
        [r["energy_drift_max"] for r in ok_e],
        "s--",
        label="max |E(t) − E(0)| / (N m g D)",
    )
    ax.axhline(DRIFT_LIMIT, color="tab:red", ls="--", lw=0.8, label=f"limit {DRIFT_LIMIT:g}/s")
    ax.set(
        yscale="log",
        xlabel="dt / t_Rayleigh",
        ylabel="energy error [-]",
        title="energy (e = 1, μ = 0, drum at rest)",
    )
    ok_d = [r for r in dr if r.get("status") == "ok" and finite(r.get("k_c_fixed"))]
    ax = axs[1]
    ax.errorbar(
        [r["fraction"] for r in ok_d],
        [r["k_c_fixed"] for r in ok_d],
        yerr=[r.get("k_c_fixed_err") or 0 for r in ok_d],
        fmt="o-",
        label="k_c (σ_∞ fixed)",
    )
    if ok_d:
        k0 = ok_d[0]["k_c_fixed"]
        ax.axhspan(k0 * (1 - tol), k0 * (1 + tol), color="0.9", label=f"±{tol:.0%} of finest dt")
    ax.set(xlabel="dt / t_Rayleigh", ylabel="k_c [1/s]", title="charging drum, 30 rpm")
    ax = axs[2]
    ax.plot(
        [r["fraction"] for r in ok_d],
        [r.get("wall_per_sim_s") for r in ok_d],
        "o-",
        label="drum: wall s per simulated s",
    )
    ax.plot(
        [r["fraction"] for r in ok_d],
        [r.get("vmax_max") for r in ok_d],
        "s--",
        label="drum: largest sphere speed [m/s]",
    )
    ax.set(yscale="log", xlabel="dt / t_Rayleigh", title="cost and largest speed")
    verdict = judge(recs, tol)
    for a in axs:
        a.set_xscale("log")
        a.axvline(0.3, color="0.5", lw=0.8, ls="-.")
        for r in en + dr:
            if r.get("status") != "ok" or r.get("judgement"):
                a.axvline(r["fraction"], color="tab:red", lw=0.8, ls=":")
        a.legend(fontsize=7, loc="best")
    for r in en + dr:
        if r.get("status") != "ok" or r.get("judgement"):
            why = f"{r['scene']}: {r.get('failure') or r.get('judgement')}"
            mark_failures(axs[0 if r["scene"] == "energy" else 1], [r["fraction"]], 0.97, [why])
    m = (recs or [{}])[0].get("machine", machine_note())
    save_figure(
        fig,
        out,
        f"timestep sweep ({SCENE_TITLE}; grey line: "
        f"tribodem's 0.3 limit); largest sound fraction "
        f"{verdict['largest_sound_fraction']}; {m.get('cpu')}",
    )


def _scale(extra: list[str]) -> float:
    """The ``run.stiffness_scale`` of the ``--set`` overrides (1e-4, quick.toml's, if none)."""
    for item in extra:
        key, _, value = item.partition("=")
        if key.strip() == "run.stiffness_scale":
            return float(value)
    return 1e-4


def main(argv: list[str] | None = None) -> int:
    p = common_args(__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1.0, help="drum scene span [s] (1.0)")
    p.add_argument("--energy-duration", type=float, default=0.2, help="energy scene span [s] (0.2)")
    p.add_argument("--scene", choices=["both", "energy", "drum"], default="both")
    p.add_argument("--case", type=Path, default=QUICK, help="case file (cases/quick.toml)")
    p.add_argument(
        "--fractions",
        default=",".join(f"{f:g}" for f in FRACTIONS),
        help="dt / t_R of the points, comma-separated",
    )
    p.add_argument(
        "--settle-duration",
        type=float,
        default=0.02,
        help="rotation [s] of the shared settled bed before the drum points (0.02)",
    )
    p.add_argument(
        "--tag",
        default="",
        help="results as timestep_<tag>.* and runs under RUNS/timestep-<tag> (a stiff or "
        "other-case sweep beside the plain one)",
    )
    a = p.parse_args(argv)
    global SCENE_TITLE
    if a.case != QUICK or a.extra:
        SCENE_TITLE = f"{a.case.stem}, {' '.join(a.extra)}"
    fractions = tuple(float(v) for v in a.fractions.split(","))
    scale = _scale(a.extra)
    every = add_extra(
        points(a.duration, a.energy_duration, fractions, a.case, scale, a.settle_duration), a.extra
    )
    pts = every
    if a.scene != "both":
        keep = {a.scene, "settle"} if a.scene == "drum" else {a.scene}
        pts = [q for q in every if q.values["scene"] in keep]
    name = f"timestep_{a.tag}" if a.tag else "timestep"
    sweep = a.runs / (f"timestep-{a.tag}" if a.tag else "timestep")
    recs = run_or_collect(a, pts, sweep)
    if recs is None:
        return 0
    if a.scene != "both":
        others = [q for q in every if q.values["scene"] not in keep]
        recs += collect(others, sweep)
    recs = [r for r in recs if r.get("scene") != "settle"]
    for r in recs:
        add_energy(r, sweep / r["point"])
    recs.sort(key=lambda r: (r["scene"], r["fraction"]))
    verdict = judge(recs, kc_tolerance(a.out))
    summary = {
        "scene": "cases/quick.toml" if a.case == QUICK else str(a.case),
        "overrides": a.extra,
        **verdict,
        "drift_limit_per_s": DRIFT_LIMIT,
    }
    write_results(a.out, name, recs, COLUMNS, summary, plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
