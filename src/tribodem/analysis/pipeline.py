"""``tribodem analyse``: turn a finished run directory into tables, fits and figures.

Writes to ``RUN/analysis/``:

- ``timeseries.csv``: ``time, particle_charge, wall_charge, sigma_mean, charge_to_mass, tau``
  (then ``step, particle_charge_log, n_particles``) [s, C, C, C/m², C/kg, -];
- ``fit.json``: eq. 9 fit of σ_p(t) (``k_c, k_c_stderr, sigma_0, sigma_inf,
  sigma_inf_stderr, r2, t_span`` ...), the fit with σ_∞ fixed at ε0 ΔW/(ξ z) under
  ``fixed_sigma_inf``, and run-level checks (:mod:`tribodem.analysis.checks`:
  ``dumps_missing``, ``dump_frames_nonfinite``, ``thermo_rows_damaged``,
  ``thermo_rows_missing``, ``overshoots``, ``max_gain``, ``data_problems``; each problem is
  also a :class:`~tribodem.analysis.dump.DumpWarning`). ``ok`` is the fit's
  (:mod:`tribodem.analysis.fit`), and False whenever transfers overshot the equilibrium;
  ``message`` says why;
- ``polar_grid.csv`` (cell geometry), ``polar_maps.csv`` (every frame × cell: count,
  charge, σ_g), ``radial_profile.csv``, ``charge_by_index.csv``
  (q̄_si per frame), ``particle_charges.csv`` (charge per particle per frame);
- PNG figures ``charge_maps.png``, ``sphere_maps.png``, ``charging.png``, ``tau.png``,
  ``primary_charge.png``, ``radial_profile.png``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import pandas as pd

from tribodem.analysis.base import RunData, run_analyses
from tribodem.analysis.checks import check_run
from tribodem.analysis.dump import DumpWarning
from tribodem.analysis.fit import ChargingFit, fit_charging
from tribodem.analysis.maps import PolarChargeMaps, default_grid
from tribodem.analysis.polar import PolarGrid
from tribodem.analysis.reductions import particle_sums
from tribodem.analysis.snapshots import ChargeSnapshots
from tribodem.analysis.timeseries import ChargeTimeSeries

__all__ = [
    "PAPER_MAP_TIMES",
    "AnalysisSummary",
    "analyse_run",
    "analytic_sigma_inf",
    "choose_map_times",
]

PAPER_MAP_TIMES = (0.33, 1.6, 3.0, 5.0)
"""Times of the paper's charge maps, Figs 8 and 11 [s]."""

FIG17_TIME = 1.66
"""Time of the paper's intra-particle charge plot, Fig. 17 [s]."""


@dataclass
class AnalysisSummary:
    """What :func:`analyse_run` computed and where it wrote it."""

    out_dir: Path
    fit: ChargingFit
    fit_fixed: ChargingFit | None
    record: dict[str, Any]
    files: list[Path]
    timeseries: ChargeTimeSeries
    maps: PolarChargeMaps


def analytic_sigma_inf(run: RunData) -> float | None:
    """Equilibrium σ_∞ = ε0 ΔW/(ξ z) from run.json (docs/model.md#condenser-model) [C/m²], or None
    if incomplete.

    ΔW = drum ``work_function`` − particle ``work_function`` (first particle type),
    ξ = ``charge.image_factor``, z = ``charge.gap_wall``.
    """
    from tribodem.physics.charge import equilibrium_charge_density

    m = run.manifest
    first = m.particle_types[min(m.particle_types)]
    charge = m.section("charge")
    raw = (
        m.section("drum").get("work_function"),
        first.raw.get("work_function"),
        charge.get("gap_wall"),
        charge.get("image_factor"),
    )
    if not all(isinstance(v, (int, float)) for v in raw):
        return None
    w_drum, w_part, gap, xi = (float(v) for v in raw)  # type: ignore[arg-type]
    return float(equilibrium_charge_density(w_drum - w_part, gap, xi))


def choose_map_times(t: np.ndarray, requested: Sequence[float] | None = None) -> list[float]:
    """Times for the charge maps: ``requested``, else the paper's times within the run
    (Figs 8, 11), else four evenly spaced times."""
    if requested:
        return [float(x) for x in requested]
    if t.size == 0:
        return list(PAPER_MAP_TIMES)
    t_max = float(np.max(t))
    # a paper time up to half a frame past the last frame is shown at that frame (a 5 s run
    # whose last dump lands at 4.99 s still gets its 5 s map)
    frames = np.unique(t)
    half_frame = 0.5 * float(np.median(np.diff(frames))) if frames.size > 1 else 0.0
    paper = [x for x in PAPER_MAP_TIMES if x <= t_max * 1.001 + half_frame]
    if len(paper) >= 3:
        return paper
    return [float(x) for x in np.linspace(0.0, t_max, 5)[1:]]


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, np.generic):
        return _clean(value.item())
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    return value


def _estimated_times(run: RunData) -> np.ndarray:
    """Frame times [s] guessed without parsing: steps in file names, or first/last step of
    a single plain dump file (its tail); empty if unknown (e.g. one gzip file)."""
    from tribodem.analysis.dump import step_from_name

    m = run.manifest
    if len(run.paths) > 1:
        steps = [s for p in run.paths if (s := step_from_name(p)) is not None]
    else:
        last = last_step_of(run.paths[0])
        steps = [] if last is None else [m.charge_start_step, last]
    t = np.asarray(m.time(np.asarray(steps, dtype=np.float64)), dtype=np.float64)
    return t[t >= 0]


def last_step_of(path: Path) -> int | None:
    """The step of the last ``ITEM: TIMESTEP`` in the final MB of a plain dump file."""
    with path.open("rb") as fh:
        if fh.read(2) == b"\x1f\x8b":
            return None
        fh.seek(0, 2)
        size = fh.tell()
        fh.seek(max(0, size - (1 << 20)))
        tail = fh.read()
    key = b"ITEM: TIMESTEP\n"
    pos = tail.rfind(key)
    if pos < 0:
        return None
    try:
        return int(tail[pos + len(key) :].split(b"\n", 1)[0])
    except ValueError:
        return None


def _nearest(t: np.ndarray, times: Sequence[float]) -> np.ndarray:
    return np.array([int(np.argmin(np.abs(t - x))) for x in times], dtype=np.int64)


def analyse_run(
    run_dir: str | Path,
    *,
    map_times: Sequence[float] | None = None,
    grid: PolarGrid | None = None,
    figures: bool = True,
    progress: TextIO | None = None,
    seed: int = 0,
) -> AnalysisSummary:
    """Analyse a run directory and write ``RUN/analysis/`` (see module docstring).

    Parameters
    ----------
    run_dir : path
    map_times : sequence of float, optional
        Times [s] of the charge-map figures (default :func:`choose_map_times`).
    grid : PolarGrid, optional
        Polar grid (default 5 × 20 cells over the drum radius).
    figures : bool
        Write the PNG figures.
    progress : text stream, optional
        Where to print frame progress (e.g. ``sys.stderr``).
    seed : int
        Seed of the random choice of particles drawn in ``primary_charge.png``.

    Raises
    ------
    CaseError, DumpError
        Bad run.json, missing or malformed dumps.
    """
    run = RunData(run_dir)
    ts = ChargeTimeSeries(run)
    maps = PolarChargeMaps(run, grid if grid is not None else default_grid(run))
    # Snapshot frames are kept during the single pass, so their times are chosen from
    # the steps in the dump file names (or the tail of a single plain dump) beforehand.
    times = choose_map_times(_estimated_times(run), map_times)
    snaps = ChargeSnapshots(run, [*times, FIG17_TIME])
    run_analyses(run, [ts, maps, snaps], progress)
    r = ts.results
    t = r.time
    out = run.run_dir / "analysis"
    out.mkdir(exist_ok=True)
    files: list[Path] = []

    def save_csv(df: pd.DataFrame, name: str, float_format: str = "%.9g") -> None:
        df.to_csv(out / name, index=False, float_format=float_format)
        files.append(out / name)

    # 12 digits: particle_charge (dump, 10 digits per sphere) and wall_charge (thermo, 16)
    # of one row cancel to ~1e-10 of the charge; 9 digits would round that away unevenly
    save_csv(r.table, "timeseries.csv", "%.12g")
    save_csv(maps.grid_table(), "polar_grid.csv")
    save_csv(maps.cells_table(), "polar_maps.csv")
    save_csv(maps.radial_table(), "radial_profile.csv")
    by_index = pd.DataFrame(
        r.q_by_index, columns=[f"q_index_{i}" for i in range(r.q_by_index.shape[1])]
    )
    by_index.insert(0, "time", t)
    save_csv(by_index, "charge_by_index.csv")
    nf, npart = r.particle_charges.shape
    save_csv(
        pd.DataFrame(
            {
                "time": np.repeat(t, npart),
                "particle": np.tile(r.particle_labels, nf),
                "charge": r.particle_charges.ravel(),
            }
        ).dropna(),
        "particle_charges.csv",
    )

    fit = fit_charging(t, r.sigma_mean)
    s_inf = analytic_sigma_inf(run)
    fit_fixed = fit_charging(t, r.sigma_mean, sigma_inf=s_inf) if s_inf is not None else None
    checks = check_run(run, r.step)
    for problem in checks.problems:
        warnings.warn(problem, DumpWarning, stacklevel=2)
    if checks.overshoot:  # transfers overshot: not the model's charging, neither fit is ok
        fit = _not_ok(fit, checks.overshoot)
        fit_fixed = _not_ok(fit_fixed, checks.overshoot) if fit_fixed is not None else None
    record = _fit_record(run, ts, fit, fit_fixed, s_inf)
    record.update(checks.counts, data_problems=checks.problems)
    (out / "fit.json").write_text(json.dumps(_clean(record), indent=2) + "\n")
    files.append(out / "fit.json")

    if figures and t.size:
        files += _write_figures(run, out, ts, maps, snaps, fit, fit_fixed, map_times, seed)
    return AnalysisSummary(out, fit, fit_fixed, record, files, ts, maps)


def _not_ok(fit: ChargingFit, reason: str) -> ChargingFit:
    """``fit`` with ``ok`` False and ``reason`` first in its message (values kept)."""
    return dataclasses.replace(
        fit, ok=False, message=f"{reason}; {fit.message}" if fit.message else reason
    )


def _fit_record(
    run: RunData,
    ts: ChargeTimeSeries,
    fit: ChargingFit,
    fit_fixed: ChargingFit | None,
    s_inf: float | None,
) -> dict[str, Any]:
    r, m = ts.results, run.manifest
    first = m.particle_types[min(m.particle_types)]
    rec: dict[str, Any] = {k: v for k, v in fit.to_dict().items()}
    rec["case_name"] = m.case_name
    rec["model"] = "sigma_p(t) = sigma_0 exp(-k_c t) + sigma_inf (1 - exp(-k_c t))"
    rec["units"] = {"k_c": "1/s", "sigma": "C/m^2", "t_span": "s", "charge": "C"}
    rec["fixed_sigma_inf"] = (
        dict(fit_fixed.to_dict(), sigma_inf_analytic=s_inf) if fit_fixed is not None else None
    )
    rec["d32"] = first.get("d32")
    rec["sphericity"] = first.get("sphericity")
    rec["n_frames"] = int(r.time.size)
    rec["n_particles"] = int(r.n_particles[-1]) if r.n_particles.size else 0
    if r.time.size:
        rec["sigma_final"] = float(r.sigma_mean[-1])
        rec["charge_to_mass_final"] = float(r.charge_to_mass[-1])
        tau = r.tau
        rec["tau_max"] = float(np.nanmax(tau)) if np.isfinite(tau).any() else None
        rec["tau_final"] = float(tau[-1])
        peak = int(np.nanargmax(tau)) if np.isfinite(tau).any() else 0
        below = np.nonzero(tau[peak:] < 0.05)[0]
        rec["t_tau_below_5pct"] = float(r.time[peak + below[0]]) if below.size else None
        rec.update(_charge_checks(run, r.step, r.particle_charge))
    return rec


def _charge_checks(run: RunData, steps: np.ndarray, dump_q: np.ndarray) -> dict[str, Any]:
    """Charge bookkeeping, relative to the largest particle charge.

    ``charge_conservation_error``: max |Q_wall + Q_particles| over the thermo rows
    (docs/model.md#condenser-model,
    the drum loses what the particles gain); ``dump_vs_log_charge_error``: max |Σq(dump) −
    Q_particles(log)| over dump steps that are also thermo steps (no interpolation).
    """
    out: dict[str, Any] = {}
    wall = run.thermo_series("wall_charge")
    part = run.thermo_series("particle_charge")
    if part is None:
        return out
    p_steps, p_q = part
    scale = max(float(np.max(np.abs(p_q), initial=0.0)), float(np.max(np.abs(dump_q), initial=0.0)))
    if scale == 0:
        return out
    if wall is not None:
        common, iw, ip = np.intersect1d(wall[0], p_steps, return_indices=True)
        if common.size:
            out["charge_conservation_error"] = float(np.max(np.abs(wall[1][iw] + p_q[ip])) / scale)
    common, idump, ilog = np.intersect1d(steps, p_steps, return_indices=True)
    out["dump_steps_in_log"] = int(common.size)
    if common.size:
        out["dump_vs_log_charge_error"] = float(np.max(np.abs(dump_q[idump] - p_q[ilog])) / scale)
    return out


def _typical_particles(frame, seed: int, n: int = 6) -> list[int]:
    """``n`` particles drawn at random among the charged ones (all if too few are)."""
    labels, q = particle_sums(frame.labels, frame.q)
    pool = labels[q != 0] if np.count_nonzero(q) >= n else labels
    rng = np.random.default_rng(seed)
    return sorted(int(x) for x in rng.choice(pool, min(n, pool.size), replace=False))


def _write_figures(
    run: RunData,
    out: Path,
    ts: ChargeTimeSeries,
    maps: PolarChargeMaps,
    snaps: ChargeSnapshots,
    fit: ChargingFit,
    fit_fixed: ChargingFit | None,
    map_times: Sequence[float] | None,
    seed: int,
) -> list[Path]:
    from tribodem.analysis import plot

    r, mr = ts.results, maps.results
    t, name = r.time, run.manifest.case_name
    times = [float(x) for x in snaps.results.requested[:-1]]
    idx = np.unique(_nearest(t, times))  # a short run may map two times to one frame
    files = []

    def save(fig, fname: str) -> None:
        fig.savefig(out / fname, dpi=130)
        files.append(out / fname)

    save(
        plot.figure_charge_maps(
            mr.grid, t[idx], mr.sigma[idx], title=f"{name}: charge density σ_g (view along x)"
        ),
        "charge_maps.png",
    )
    frames = [f for f in snaps.results.frames if f is not None]
    picks = list({f.step: f for f in frames[:-1]}.values())
    if picks:
        save(
            plot.figure_sphere_maps(
                picks, mr.grid.radius, title=f"{name}: primary-sphere charge (view along x)"
            ),
            "sphere_maps.png",
        )
    save(plot.figure_charging(r.table, fit, fit_fixed, title=name), "charging.png")
    save(
        plot.figure_tau(t, r.tau, title=f"{name}: intra-particle charge deviation τ (Fig. 18)"),
        "tau.png",
    )
    f17 = frames[-1]
    k17 = int(np.argmin(np.abs(t - f17.time)))
    save(
        plot.figure_primary_charge(
            f17,
            r.q_by_index[k17],
            _typical_particles(f17, seed),
            title=f"{name}: charge per primary sphere, t = {f17.time:.2f} s (Fig. 17)",
        ),
        "primary_charge.png",
    )
    save(
        plot.figure_radial_profile(
            mr.grid,
            t[idx],
            mr.radial_sigma[idx],
            mr.radial_mean_charge[idx],
            title=f"{name}: radial charge profile (wall vs centre)",
        ),
        "radial_profile.png",
    )
    return files
