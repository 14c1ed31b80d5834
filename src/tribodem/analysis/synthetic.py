"""Synthetic run directories with known answers, for tests and benchmarks.

Writes ``run.json``, ``log.liggghts`` and LIGGGHTS-format ``dump custom`` text whose
mean surface charge density follows Pei et al. (2015) eq. 9 with chosen k_c, σ_0, σ_∞
(plus optional Gaussian noise). Nothing here runs LIGGGHTS.
"""

from __future__ import annotations

import gzip as _gzip
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tribodem.analysis.fit import charging_curve
from tribodem.case.schema import SCHEMA
from tribodem.run_layout import (
    DEFAULT_THERMO_COLUMNS,
    DUMP_COLUMNS,
    LOG_NAME,
    POST_DIR,
    RunJson,
    dump_file,
    save_run_json,
)
from tribodem.tribo_columns import dump_column_map, global_column

__all__ = ["DUMP_COLUMNS", "SyntheticRun", "format_frame", "write_synthetic_run"]

OVERSHOOT_COLUMN = global_column("overshoots")
"""The fix's counter of transfers with g > 1 (docs/fix_tribocharge.md, global vector)."""


def format_frame(
    step: int, data: np.ndarray, columns: tuple[str, ...] = DUMP_COLUMNS, box: float = 2e-3
) -> bytes:
    """One LIGGGHTS ``dump custom`` frame as bytes (ids, mol, type written as integers)."""
    out = io.StringIO()
    out.write(
        f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{data.shape[0]}\n"
        f"ITEM: BOX BOUNDS ff ff ff\n"
        + f"{-box:g} {box:g}\n" * 3
        + f"ITEM: ATOMS {' '.join(columns)} \n"
    )
    nint = sum(c in ("id", "mol", "type") for c in columns[:3])
    fmt = " ".join(["%d"] * nint + ["%.9g"] * (len(columns) - nint)) + " "
    if data.shape[0]:
        np.savetxt(out, data, fmt=fmt)
    return out.getvalue().encode()


@dataclass(frozen=True)
class SyntheticRun:
    """What :func:`write_synthetic_run` wrote, for checking an analysis against it.

    Attributes
    ----------
    run_dir : Path
    times : (n_frames,) float
        Analysis times t [s] of the dumped frames.
    steps : (n_frames,) int
    sigma : (n_frames,) float
        Σq / (n_particles A_p) written into each frame [C/m²].
    charges : (n_frames, n_particles, nspheres) float
        Sphere charges [C].
    positions : (n_particles, nspheres, 3) float
        Sphere centres [m] (fixed in time).
    area, mass : float
        A_p [m²] and mass [kg] of one particle.
    wall_charge : (n_log,) float and log_steps : (n_log,) int
        What the thermo log holds.
    """

    run_dir: Path
    times: np.ndarray
    steps: np.ndarray
    sigma: np.ndarray
    charges: np.ndarray
    positions: np.ndarray
    area: float
    mass: float
    log_steps: np.ndarray
    wall_charge: np.ndarray


def write_synthetic_run(
    run_dir: str | Path,
    rng: np.random.Generator,
    *,
    n_particles: int = 40,
    nspheres: int = 8,
    n_frames: int = 60,
    t_end: float = 5.0,
    k_c: float = 0.8,
    sigma_0: float = 0.0,
    sigma_inf: float = 6.13e-6,
    noise: float = 0.0,
    index_bias: np.ndarray | None = None,
    compress: bool = False,
    single_file: bool = False,
    timestep: float = 1e-5,
    charge_start_step: int = 5000,
    drum_radius: float = 0.5 * SCHEMA["drum"]["diameter"].default,
    settle_frames: int = 2,
    case_name: str = "synthetic",
    overshoots: int = 0,
    resumed_at: int | None = None,
) -> SyntheticRun:
    """Write a synthetic run directory.

    Particles are clusters of spheres in a bed at the bottom of the drum. Sphere charges
    are q = σ(t) N A_p w_ij(t), with weights w_ij > 0 summing to 1 over all spheres
    (scaled by ``index_bias`` per sphere index, larger near the wall early on), so
    Σq = σ(t) N A_p exactly.
    ``settle_frames`` uncharged frames are dumped before ``charge_start_step``.

    Parameters
    ----------
    noise : float
        Standard deviation of Gaussian noise added to σ(t) [C/m²].
    index_bias : (nspheres,) float, optional
        Relative charge weight of each primary-sphere index (default: random).
    compress, single_file : bool
        Write ``.gz`` dumps; write all frames to one ``post/dump.all.txt``.
    overshoots : int
        Transfers with gain g > 1 the log's ``f_tribo[6]`` counter reaches at the end
        (it rises linearly from 0 at the charge start).
    resumed_at : int, optional
        Log row (index into ``log_steps``) of a restart the run was resumed from: the log
        then holds a killed segment whose rows after that one are off by 10 % (an
        abandoned trajectory, its last row cut short), followed by the resumed run from
        that row on with the true values (``wall_charge``), as ``tribodem simulate
        --resume`` appends it.

    The manifest records ``dump_steps`` (the stride) and ``thermo_steps`` (half of it when
    the stride is even, else the stride: every dump step has a thermo row), as ``tribodem
    deck`` does.
    """
    run_dir = Path(run_dir)
    (run_dir / POST_DIR).mkdir(parents=True, exist_ok=True)
    area, mass = 3.63e-7, 1.84e-11 * SCHEMA["particles"]["density"].default
    stride = max(1, round(t_end / max(n_frames - 1, 1) / timestep))
    steps = charge_start_step + stride * np.arange(n_frames)
    times = (steps - charge_start_step) * timestep
    sigma = charging_curve(times, k_c, sigma_0, sigma_inf) + noise * rng.standard_normal(n_frames)
    pos = _bed_positions(rng, n_particles, nspheres, drum_radius)
    bias = rng.uniform(0.5, 1.5, nspheres) if index_bias is None else np.asarray(index_bias)
    w0 = rng.uniform(0.8, 1.2, (n_particles, nspheres)) * bias
    # charge starts at the drum wall and spreads inwards (Pei et al. 2015 Figs 8, 11):
    # weight exp(-(R - r)/λ(t)) with λ growing in time; normalised so Σq = σ N A_p
    depth = drum_radius - np.hypot(pos[..., 1], pos[..., 2])
    lam = drum_radius * (0.05 + 0.6 * times / max(t_end, 1e-12))
    w = w0[None] * np.exp(-depth[None] / lam[:, None, None])
    w /= w.sum(axis=(1, 2), keepdims=True)
    charges = sigma[:, None, None] * area * n_particles * w
    n_atoms = n_particles * nspheres
    ids = np.arange(1, n_atoms + 1)
    # shuffle row order: the parser must not rely on sorted ids
    perm = rng.permutation(n_atoms)
    base = np.zeros((n_atoms, len(DUMP_COLUMNS)))
    base[:, 0] = ids
    base[:, 1] = (ids - 1) // nspheres + 1
    base[:, 2] = 1
    base[:, 3:6] = pos.reshape(-1, 3)
    base[:, 9] = 5e-5
    frames = [
        (int(s), np.zeros(n_atoms))
        for s in charge_start_step - stride * np.arange(settle_frames, 0, -1)
    ]
    frames += [(int(s), charges[k].ravel()) for k, s in enumerate(steps)]
    suffix = ".gz" if compress else ""
    opener = _gzip.open if compress else open
    big = opener(run_dir / POST_DIR / f"dump.all.txt{suffix}", "wb") if single_file else None
    try:
        for s, q in frames:
            data = base.copy()
            data[:, 10] = q
            data[:, 6:9] = rng.normal(0, 1e-2, (n_atoms, 3))
            text = format_frame(s, data[perm])
            if big is not None:
                big.write(text)
            else:
                with opener(run_dir / f"{dump_file(s)}{suffix}", "wb") as fh:
                    fh.write(text)
    finally:
        if big is not None:
            big.close()
    log_steps, wall = _write_log(
        run_dir / LOG_NAME,
        steps,
        charge_start_step,
        stride,
        timestep,
        sigma * area * n_particles,
        n_atoms,
        overshoots,
        resumed_at,
    )
    drum, charge = SCHEMA["drum"], SCHEMA["charge"]
    manifest: RunJson = {
        "case_name": case_name,
        "engine": "reference",
        "dump_glob": f"post/dump.*.txt{suffix}",
        "log": LOG_NAME,
        "timestep": timestep,
        "charge_start_step": charge_start_step,
        "thermo_columns": {**DEFAULT_THERMO_COLUMNS, "overshoots": OVERSHOOT_COLUMN},
        "dump_columns": dump_column_map(),
        "particle_types": {
            "1": {
                "name": "synthetic",
                "shape": "pei2015-dmax-III",
                "count": n_particles,
                "nspheres": nspheres,
                "area": area,
                "volume": 1.84e-11,
                "mass": mass,
                "d32": 3.04e-4,
                "sphericity": 0.928,
                "d_max": 4e-4,
                "dv": 3.27e-4,
                "a_sp": area / nspheres,
                "work_function": SCHEMA["particles"]["work_function"].default,
            }
        },
        "drum": {
            "diameter": 2 * drum_radius,
            **{k: drum[k].default for k in ("length", "triangles", "rpm", "work_function")},
        },
        "charge": {
            k: charge[k].default for k in ("k_s", "gap_wall", "gap_particle", "image_factor")
        },
        "dump_steps": int(stride),
        "thermo_steps": _thermo_stride(int(stride)),
    }
    save_run_json(run_dir, manifest)
    return SyntheticRun(run_dir, times, steps, sigma, charges, pos, area, mass, log_steps, wall)


def _bed_positions(rng: np.random.Generator, n: int, nsph: int, radius: float) -> np.ndarray:
    """(n, nsph, 3) sphere centres: particles in the lower part of the drum, under a bed
    surface tilted by ~30°, spheres within 0.15 mm of their particle centre."""
    centres: list[tuple[float, float, float]] = []
    while len(centres) < n:
        y, z = rng.uniform(-radius, radius, 2) * 0.85
        if np.hypot(y, z) < 0.85 * radius and z < -0.1 * radius + 0.55 * y:
            centres.append((rng.uniform(-2.3e-3, 2.3e-3), y, z))
    c = np.asarray(centres)[:, None, :]
    pos = c + rng.uniform(-1.5e-4, 1.5e-4, (n, nsph, 3))
    r = np.hypot(pos[..., 1], pos[..., 2])
    shrink = np.minimum(1.0, 0.97 * radius / r)
    pos[..., 1] *= shrink
    pos[..., 2] *= shrink
    return pos


def _thermo_stride(stride: int) -> int:
    """Thermo rows every half dump stride when it is even, else every stride."""
    return stride // 2 if stride % 2 == 0 else stride


def _write_log(
    path: Path,
    steps: np.ndarray,
    start: int,
    stride: int,
    dt: float,
    particle_q: np.ndarray,
    natoms: int,
    overshoots: int = 0,
    resumed_at: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """A LIGGGHTS-like log: a settling run, then the charging run sampled at half stride
    (wall charge, particle charge and the overshoot counter); with ``resumed_at``, a killed
    segment and the resumed run (see :func:`write_synthetic_run`)."""
    lines = [
        "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)",
        "units si",
        "Setting up run ...",
        "Memory usage per processor = 5.9 Mbytes",
        "    Step    Atoms         KinEng            1 ",
        "       0        0             -0            0 ",
        f"{start:8d} {natoms:8d}  1.2e-10 0 ",
        "Loop time of 3.1 on 1 procs for 5000 steps with 320 atoms",
        "",
        "Setting up run ...",
        "    Step     Time    Atoms   "
        + "   ".join(global_column(n) for n in ("wall_charge", "particle_charge"))
        + " ",
    ]
    lines[-1] += f"  {OVERSHOOT_COLUMN} "
    half = _thermo_stride(stride)
    log_steps = np.arange(start, steps[-1] + 1, half)
    span = max(int(steps[-1]) - start, 1)
    count = np.rint(overshoots * (log_steps - start) / span).astype(np.int64)
    pq = np.interp(log_steps, steps, particle_q)
    wall = -pq
    header = lines[-1]

    def row(k: int, off: float = 1.0) -> str:
        s, w, q = log_steps[k], wall[k] * off, pq[k] * off
        return f"{s:8d} {s * dt:10.6g} {natoms:8d} {w:.9g} {q:.9g} {count[k]} "

    if resumed_at is not None:
        kill = min(resumed_at + 4, len(log_steps) - 1)
        lines += [row(k) for k in range(resumed_at + 1)]
        lines += [row(k, 1.1) for k in range(resumed_at + 1, kill)]
        lines.append(row(kill, 1.1)[:20])  # the row being written when the run was killed
        lines += [f"Reading restart file ... (step {log_steps[resumed_at]})", "", header]
    for k in range(resumed_at or 0, len(log_steps)):
        lines.append(row(k))
        if k == 2:
            lines.append("WARNING: fix tribocharge: transfer gain g = 1.2 > 1 (overshoot)")
    lines.append(f"Loop time of 12.0 on 1 procs for {steps[-1] - start} steps with {natoms} atoms")
    path.write_text("\n".join(lines) + "\n")
    return log_steps, wall
