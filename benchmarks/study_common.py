"""Shared machinery of the speed-against-accuracy study (issue 8): render, run, analyse.

Every sweep driver (``benchmarks/study_*.py``) describes its points as :class:`Point`
(a case file plus ``--set`` overrides) and hands them to :func:`run_points`, which for
each point

1. renders the case into ``RUNS/<sweep>/<point>`` (``tribodem deck`` API),
2. optionally copies the settled bed of another point (``restart/settled.restart`` +
   ``charge_start.txt``) so that only the rotation phase is re-run (points that differ
   only in k_s or in the timestep share one settled bed),
3. runs ``tribodem simulate`` (engine ``liggghts``) or ``tribodem run --engine
   reference`` in a child process whose CPU time is measured with ``os.wait4``,
4. runs ``tribodem analyse RUN --no-figures`` and reads ``analysis/fit.json``,
5. reads the LIGGGHTS log for the largest transfer gain g (``f_tribo[5]``), the count
   of g > 1 transfers (``f_tribo[6]``), the largest sphere speed, the atom count, and the
   wall time of the rotation block (``Loop time``),

and writes one JSON record per point (``RUN/study.json``; a finished point is not
re-run). Failures are recorded, never hidden: ``status`` is ``ok`` or ``failed`` with the
reason (``lost atoms``, ``LIGGGHTS error``, ``timeout``, ``fit``).

Times are the machine's; :func:`machine_note` records CPU model, cores and load.
SI units throughout (s, C/m², 1/s).
"""

from __future__ import annotations

import argparse
import csv
import filecmp
import hashlib
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tribodem.run_layout import load_run_json

REPO = Path(__file__).resolve().parents[1]
"""Repository root (cases/ and docs/ are found from here)."""
DEFAULT_RUNS = Path("/work/runs/study")
"""Where run directories go (outside the repository: dumps are never committed)."""
DEFAULT_OUT = REPO / "docs" / "results"
"""Where the small result files (CSV, PNG, JSON) go."""
QUICK = REPO / "cases" / "quick.toml"
"""The small scene: 40 pei2015-dmax-III particles, 8 spheres, E × 1e-4 (cases/quick.toml)."""
QUICK_SPHERES = REPO / "docs" / "results" / "quick_p1.spheres"
"""The 8-sphere tree of the quick scene that the study's sweeps share (the sphere-tree fit
of the code of 01:53 UTC on the study day). Later changes of the fitting code change the
fit; points with ``pin_spheres`` get this file copied over ``RUN/particles/p1.spheres``
after rendering, so that every point of a chart has the same particles."""

_LOOP_RE = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps")


@dataclass
class Point:
    """One sweep point: a case file, its overrides and the swept values.

    Attributes
    ----------
    name : str
        Directory name of the run (unique within the sweep).
    case : Path
        Case file.
    overrides : list of str
        ``table.key=value`` strings (``--set``).
    values : dict
        The swept variables of this point (copied into the CSV row).
    settle_from : str, optional
        Name of another point of the same sweep whose settled bed this point restarts
        from (rotation phase only). That point must be run first.
    timeout : float, optional
        Wall seconds after which the run is stopped and recorded as failed.
    after_render : callable, optional
        Called with the run directory after rendering, before the run (e.g. to add a
        second ``fix tribocharge``, benchmarks/two_laws.py); an exception fails the point.
    """

    name: str
    case: Path
    overrides: list[str]
    values: dict[str, Any] = field(default_factory=dict)
    settle_from: str | None = None
    timeout: float | None = None
    pin_spheres: Path | None = None
    after_render: Callable[[Path], None] | None = None


def machine_note() -> dict[str, Any]:
    """CPU model, logical cores and 1-minute load average of this machine."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "load1": round(os.getloadavg()[0], 2),
        "python": platform.python_version(),
    }


def _child(
    cmd: list[str], log: Path, timeout: float | None, cwd: Path | None = None
) -> tuple[int, float, float]:
    """Run ``cmd`` with output to ``log``; return (exit code, wall s, CPU s of the child tree)."""
    t0 = time.monotonic()
    with open(log, "a", encoding="utf-8") as fh:
        fh.write(f"$ {' '.join(cmd)}\n")
        fh.flush()
        proc = subprocess.Popen(
            cmd, stdout=fh, stderr=subprocess.STDOUT, cwd=cwd, stdin=subprocess.DEVNULL
        )
        rc: int | None = None
        usage = None
        while rc is None:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid == proc.pid:
                rc = os.waitstatus_to_exitcode(status)
                break
            if timeout is not None and time.monotonic() - t0 > timeout:
                proc.terminate()
                _pid, status, usage = os.wait4(proc.pid, 0)
                rc = -9
                break
            time.sleep(0.5)
        proc.returncode = rc
    cpu = (usage.ru_utime + usage.ru_stime) if usage is not None else float("nan")
    return rc, time.monotonic() - t0, cpu


def _tribodem() -> list[str]:
    return [sys.executable, "-m", "tribodem"]


def log_summary(run_dir: Path) -> dict[str, Any]:
    """Largest gain, g > 1 count, largest speed, atoms and rotation wall time from the log.

    Columns are read through ``run.json``'s ``thermo_columns`` (the deck's names,
    :func:`tribodem.tribo_columns.thermo_column_map`, without one), so the view of a second
    fix (``benchmarks/two_laws.py``, ``f_tribo_b[k]``) reports its own fix's counters."""
    from tribodem.analysis.thermo import read_thermo
    from tribodem.run_layout import LOG_NAME, RunJsonError, load_run_json
    from tribodem.tribo_columns import thermo_column_map

    out: dict[str, Any] = {}
    cols = thermo_column_map(renewal=False)
    try:
        man = load_run_json(run_dir)
    except RunJsonError:
        man = {}
    cols.update(man.get("thermo_columns") or {})
    log = run_dir / str(man.get("log") or LOG_NAME)
    if not log.is_file():
        return out
    try:
        th = read_thermo(log)
    except Exception as exc:
        out["log_error"] = str(exc)
        return out
    for key in ("max_gain", "overshoots", "wall_collisions", "pair_collisions"):
        if th.has(cols[key]):
            out[key] = float(th.series(cols[key])[1][-1])
    if th.has(cols["particle_charge"]):
        steps, _ = th.series(cols["particle_charge"])
        out["rotation_rows"] = int(steps.size)
    speed, gain = cols["max_speed"], cols["max_gain"]
    if th.has(speed) and th.has(gain):
        st_rot = set(th.series(gain)[0].tolist())
        st, v = th.series(speed)
        rot = [x for s, x in zip(st.tolist(), v.tolist(), strict=True) if s in st_rot]
        if rot:
            out["vmax_max"] = float(max(rot))
            out["vmax_final"] = float(rot[-1])
    if th.has("atoms"):
        out["atoms_final"] = int(th.series("atoms")[1][-1])
    loops = [
        m
        for line in log.read_text(errors="replace").splitlines()
        if (m := _LOOP_RE.match(line.strip()))
    ]
    if loops:
        # the rotation phase is one `run ... upto`: the longest block after the charge start
        last = max(loops, key=lambda m: int(m.group(3)))
        out["rotation_wall_s"] = float(last.group(1))
        out["rotation_steps_block"] = int(last.group(3))
    return out


def _classify(text: str) -> str:
    """Short failure reason from a run's output."""
    low = text.lower()
    if "lost atoms" in low:
        return "lost atoms"
    m = re.search(r"ERROR:?[^\n]*", text)
    if m:
        return f"LIGGGHTS error: {' '.join(m.group(0).split())[:160]}"
    if re.search(r"\b(nan|inf)\b", low):
        return "non-finite values"
    return "engine error"


def _same_bed(sweep_dir: Path, a: str | None, b: str | None) -> bool:
    """Whether two points' settled beds are the same: same name, or byte-identical
    ``restart/settled.restart`` files (LIGGGHTS on one rank is deterministic)."""
    if a == b:
        return True
    if a is None or b is None:
        return False
    fa, fb = (sweep_dir / x / "restart" / "settled.restart" for x in (a, b))
    return fa.is_file() and fb.is_file() and filecmp.cmp(fa, fb, shallow=False)


def run_point(
    p: Point, sweep_dir: Path, engine: str = "liggghts", nprocs: int = 1, force: bool = False
) -> dict[str, Any]:
    """Render, run and analyse one point; return (and store) its record."""
    run_dir = sweep_dir / p.name
    rec_path = run_dir / "study.json"
    if rec_path.is_file() and not force:
        rec = json.loads(rec_path.read_text())
        ran = rec.get("status") == "ok" or "sim_wall_s" in rec  # a real result, not a skip
        if (
            ran
            and sorted(rec.get("overrides", [])) == sorted(p.overrides)
            and rec.get("engine") == engine
            and _same_bed(sweep_dir, rec.get("settle_from"), p.settle_from)
        ):
            return rec
    sweep_dir.mkdir(parents=True, exist_ok=True)
    if p.settle_from and not (sweep_dir / p.settle_from / "restart" / "settled.restart").is_file():
        # checked before rendering: `deck --force` would wipe this point's earlier results
        print(f"{p.name}: skipped, no settled bed in {sweep_dir / p.settle_from}", flush=True)
        return {
            "point": p.name,
            **p.values,
            "status": "failed",
            "failure": f"no settled bed (point {p.settle_from} failed)",
        }
    log = sweep_dir / f"{p.name}.log"
    log.write_text("")
    rec: dict[str, Any] = {
        "point": p.name,
        "case": str(p.case),
        "overrides": p.overrides,
        "engine": engine,
        "nprocs": nprocs,
        **p.values,
        "settle_from": p.settle_from,
        "machine": machine_note(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    # a sweep point picks its timestep and its gain on purpose (dt_fraction, timestep_limit,
    # max_gain and overshoots are recorded): accept a timestep above the stable limit and a
    # predicted gain above 2, as `--force` alone did before
    deck = [*_tribodem(), "deck", str(p.case), "-o", str(run_dir), "--force", "--force-timestep"]
    deck.append("--force-gain")
    for o in p.overrides:
        deck += ["--set", o]
    rc, wall, _cpu = _child(deck, log, None)
    if rc != 0:
        return _finish(rec, rec_path, run_dir, "failed", "case refused: " + _tail(log), log)
    if p.pin_spheres is not None:
        target = run_dir / "particles" / "p1.spheres"
        if len(np.loadtxt(p.pin_spheres, ndmin=2)) != len(np.loadtxt(target, ndmin=2)):
            return _finish(
                rec,
                rec_path,
                run_dir,
                "failed",
                f"pinned sphere tree {p.pin_spheres} has another sphere count",
                log,
            )
        shutil.copy2(p.pin_spheres, target)
    if p.after_render is not None:
        try:
            p.after_render(run_dir)
        except Exception as exc:
            return _finish(rec, rec_path, run_dir, "failed", f"after render: {exc}", log)
    rec["spheres_md5"] = hashlib.md5(
        (run_dir / "particles" / "p1.spheres").read_bytes()
    ).hexdigest()[:8]
    manifest = load_run_json(run_dir)
    rec.update(
        timestep=manifest["timestep"],
        rayleigh_time=manifest["rayleigh_time"],
        dt_fraction=manifest["timestep"] / manifest["rayleigh_time"],
        timestep_limit=manifest["timestep_limit"],
        natoms=manifest["natoms"],
        duration=manifest["duration"],
        rotate_steps=manifest["rotate_steps"],
        stiffness_scale=manifest.get("stiffness_scale"),
        k_s=manifest.get("charge", {}).get("k_s"),
    )
    if p.settle_from:
        src = sweep_dir / p.settle_from
        restart = src / "restart" / "settled.restart"
        if not restart.is_file():
            return _finish(
                rec,
                rec_path,
                run_dir,
                "failed",
                f"no settled bed in {src} (run point {p.settle_from} first)",
                log,
            )
        shutil.copy2(restart, run_dir / "restart" / "settled.restart")
        shutil.copy2(src / "charge_start.txt", run_dir / "charge_start.txt")
    if engine == "reference":
        sim = [
            *_tribodem(),
            "run",
            str(p.case),
            "-o",
            str(run_dir),
            "--force",
            "--force-timestep",
            "--force-gain",
            "--engine",
            "reference",
            "--quiet",
        ]
        for o in p.overrides:
            sim += ["--set", o]
    else:
        sim = [*_tribodem(), "simulate", str(run_dir), "--np", str(nprocs), "--quiet"]
        if p.settle_from:
            sim.append("--resume")
    rc, wall, cpu = _child(sim, log, p.timeout)
    rec.update(sim_wall_s=wall, sim_cpu_s=cpu, load1_end=round(os.getloadavg()[0], 2))
    rec.update(log_summary(run_dir))
    if rc != 0:
        text = _tail(log, 4000)
        if (run_dir / "log.stdout").is_file():
            text += (run_dir / "log.stdout").read_text(errors="replace")[-4000:]
        reason = "timeout" if rc == -9 else _classify(text)
        return _finish(rec, rec_path, run_dir, "failed", reason, log)
    if engine == "reference":
        return _read_fit(rec, rec_path, run_dir, log)
    rc, _w, _c = _child(
        [*_tribodem(), "analyse", str(run_dir), "--no-figures", "--quiet"], log, None
    )
    if rc != 0:
        return _finish(rec, rec_path, run_dir, "failed", "analysis: " + _tail(log), log)
    return _read_fit(rec, rec_path, run_dir, log)


def _read_fit(rec: dict[str, Any], rec_path: Path, run_dir: Path, log: Path) -> dict[str, Any]:
    fit_path = run_dir / "analysis" / "fit.json"
    if not fit_path.is_file():
        return _finish(rec, rec_path, run_dir, "failed", "no analysis/fit.json", log)
    fit = json.loads(fit_path.read_text())
    fixed = fit.get("fixed_sigma_inf") or {}
    rec.update(
        k_c=fit.get("k_c"),
        k_c_err=fit.get("k_c_stderr"),
        sigma_inf=fit.get("sigma_inf"),
        sigma_inf_err=fit.get("sigma_inf_stderr"),
        fit_ok=fit.get("ok"),
        extrapolated=fit.get("extrapolated"),
        k_c_fixed=fixed.get("k_c"),
        k_c_fixed_err=fixed.get("k_c_stderr"),
        r2_fixed=fixed.get("r2"),
        sigma_inf_analytic=fixed.get("sigma_inf_analytic"),
        t_span=fit.get("t_span"),
        n_particles=fit.get("n_particles"),
        sigma_final=fit.get("sigma_final"),
        tau_max=fit.get("tau_max"),
        tau_final=fit.get("tau_final"),
        charge_conservation_error=fit.get("charge_conservation_error"),
    )
    rot = rec.get("rotation_wall_s")
    if rot and rec.get("duration"):
        rec["wall_per_sim_s"] = rot / rec["duration"]
    return _finish(rec, rec_path, run_dir, "ok", "", log)


def _tail(log: Path, n: int = 300) -> str:
    text = log.read_text(errors="replace") if log.is_file() else ""
    return " ".join(text[-n:].split())


def _finish(
    rec: dict[str, Any], rec_path: Path, run_dir: Path, status: str, reason: str, log: Path
) -> dict[str, Any]:
    rec["status"] = status
    rec["failure"] = reason
    rec["finished"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    if run_dir.is_dir():
        rec_path.write_text(json.dumps(rec, indent=2, default=str) + "\n")
    print(
        f"[{rec['finished']}] {rec['point']}: {status} {reason} "
        f"(k_c fixed = {rec.get('k_c_fixed')}, sim wall {rec.get('sim_wall_s', 0):.0f} s)",
        flush=True,
    )
    return rec


def run_points(
    points: list[Point],
    sweep_dir: Path,
    engine: str = "liggghts",
    jobs: int = 1,
    force: bool = False,
) -> list[dict[str, Any]]:
    """Run the points (``jobs`` at a time; a point with ``settle_from`` waits for it)."""
    by_name = {p.name: p for p in points}
    done: dict[str, dict[str, Any]] = {}
    bases = [p for p in points if p.settle_from is None]
    followers = [p for p in points if p.settle_from is not None]
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        for p, rec in zip(
            bases, pool.map(lambda q: run_point(q, sweep_dir, engine, 1, force), bases), strict=True
        ):
            done[p.name] = rec
        for p, rec in zip(
            followers,
            pool.map(lambda q: run_point(q, sweep_dir, engine, 1, force), followers),
            strict=True,
        ):
            done[p.name] = rec
    return [done[p.name] for p in points if p.name in by_name]


CSV_FIRST = ["point", "status", "failure"]


def write_csv(records: list[dict[str, Any]], path: Path, columns: list[str]) -> None:
    """Write ``columns`` of the records (machine info flattened) to ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for r in records:
            row = []
            for c in columns:
                v = r.get(c)
                if c.startswith("machine."):
                    v = (r.get("machine") or {}).get(c.split(".", 1)[1])
                if isinstance(v, float):
                    v = f"{v:.6g}"
                row.append("" if v is None else v)
            w.writerow(row)


def finite(x: Any) -> bool:
    """Whether ``x`` is a finite number."""
    return isinstance(x, (int, float)) and math.isfinite(x)


def common_args(description: str) -> argparse.ArgumentParser:
    """The options every sweep driver takes."""
    p = argparse.ArgumentParser(description=description)
    p.add_argument(
        "--runs",
        type=Path,
        default=DEFAULT_RUNS,
        help=f"parent of the run directories (default {DEFAULT_RUNS})",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        help="where CSV/PNG/JSON results go (default docs/results)",
    )
    p.add_argument("--engine", choices=["liggghts", "reference"], default="liggghts")
    p.add_argument("--jobs", type=int, default=1, help="points run at once (1 core each)")
    p.add_argument("--force", action="store_true", help="re-run points already done")
    p.add_argument(
        "--plot-only", action="store_true", help="only collect the finished points and redraw"
    )
    p.add_argument("--dry-run", action="store_true", help="list the points and exit")
    p.add_argument(
        "--set",
        dest="extra",
        action="append",
        default=[],
        metavar="TABLE.KEY=VALUE",
        help="an extra case override for every point (repeatable), e.g. "
        "charge.rolling_renewal=1; give another --runs and --out so the results do not mix "
        "with the plain sweep's",
    )
    return p


def add_extra(points: list[Point], extra: list[str]) -> list[Point]:
    """``points`` with the ``--set`` strings of ``extra`` appended to each one's overrides."""
    for q in points:
        q.overrides = [*q.overrides, *extra]
        q.values = {**q.values, **({"extra": " ".join(extra)} if extra else {})}
    return points


def collect(points: list[Point], sweep_dir: Path) -> list[dict[str, Any]]:
    """Records of the points already finished (for ``--plot-only``)."""
    out = []
    for p in points:
        f = sweep_dir / p.name / "study.json"
        if f.is_file():
            out.append(json.loads(f.read_text()))
    return out


def kc_tolerance(out: Path = DEFAULT_OUT) -> float:
    """The k_c tolerance of ``tribodem advise``: max(KC_TOLERANCE, 2 × the relative
    run-to-run scatter of ``out/noise.json``) (:func:`tribodem.advise.effective_tolerance`)."""
    from tribodem.advise import KC_TOLERANCE, effective_tolerance

    noise = out / "noise.json"
    scatter = json.loads(noise.read_text()).get("relative_std") if noise.is_file() else None
    return effective_tolerance(KC_TOLERANCE, scatter)


def run_or_collect(
    a: argparse.Namespace, pts: list[Point], sweep: Path, every: bool = False
) -> list[dict[str, Any]] | None:
    """The records of a driver's points (the options of :func:`common_args`).

    ``--dry-run``: list the points, return None. ``--plot-only``: the finished points;
    else run them. ``every``: add every other finished point of the sweep folder (other
    values or spans from earlier calls).
    """
    if a.dry_run:
        for q in pts:
            print(q.name, q.overrides, q.settle_from or "")
        return None
    recs = collect(pts, sweep) if a.plot_only else run_points(pts, sweep, a.engine, a.jobs, a.force)
    if every and sweep.is_dir():
        seen = {r["point"] for r in recs}
        for f in sorted(sweep.glob("*/study.json")):
            r = json.loads(f.read_text())
            if r["point"] not in seen:
                recs.append(r)
    return recs


def write_results(
    out: Path,
    name: str,
    recs: list[dict[str, Any]],
    columns: list[str],
    summary: dict[str, Any],
    plot: Any = None,
) -> None:
    """``out/name.csv`` (``columns`` of the records), ``out/name.json`` (``summary`` and the
    machine) and, with ``plot(recs, path)``, ``out/name.png``; print what was written."""
    out.mkdir(parents=True, exist_ok=True)
    write_csv(recs, out / f"{name}.csv", columns)
    doc = {**summary, "machine": machine_note()}
    (out / f"{name}.json").write_text(json.dumps(doc, indent=2, default=str) + "\n")
    files = [f"{name}.csv", f"{name}.json"]
    if plot is not None:
        plot(recs, out / f"{name}.png")
        files.append(f"{name}.png")
    print(f"wrote {out}/{', '.join(files)}: {summary}")


def refit(run_dir: Path, t_max: float, sigma_inf: float | None) -> dict[str, Any]:
    """Refit eq. 9 to the first ``t_max`` seconds of a run's σ_p(t) (analysis/timeseries.csv).

    Used to compare points of different spans over a common span.
    """
    import numpy as np
    import pandas as pd

    from tribodem.analysis.fit import fit_charging

    ts = pd.read_csv(run_dir / "analysis" / "timeseries.csv")
    keep = ts["time"].to_numpy() <= t_max + 1e-12
    t = ts["time"].to_numpy()[keep]
    s = ts["sigma_mean"].to_numpy()[keep]
    f = fit_charging(np.asarray(t), np.asarray(s), sigma_inf=sigma_inf)
    return {
        "k_c": f.k_c,
        "k_c_err": f.k_c_stderr,
        "sigma_inf": f.sigma_inf,
        "t_span": f.t_span,
        "ok": f.ok,
    }


def figure(ncols: int, size: tuple[float, float] = (13, 4.2), nrows: int = 1) -> tuple[Any, Any]:
    """``nrows`` × ``ncols`` axes of a :class:`matplotlib.figure.Figure` drawn by its own Agg
    canvas, as ``tribodem analyse``'s figures (headless; the process's matplotlib backend is
    left alone, no pyplot): (figure, axes), the axes as ``plt.subplots`` returns them."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols)


def save_figure(fig: Any, out: Path, title: str, footnote: str | None = None) -> None:
    """Title, optional footnote (e.g. the command that made the figure), tight layout,
    write ``out`` at 110 dpi (a figure of :func:`figure`: nothing to close)."""
    fig.suptitle(title, fontsize=9)
    if footnote:
        fig.text(0.005, 0.005, footnote, fontsize=6.5, color="0.35", ha="left", va="bottom")
    fig.tight_layout(rect=(0, 0.035 if footnote else 0, 1, 1))
    fig.savefig(out, dpi=110)


def mark_off(ax: Any, x: float, y: float) -> None:
    """A red ✗ on the point (x, y) of a chart: k_c off by more than the tolerance."""
    ax.annotate("✗", (x, y), color="tab:red", fontsize=12, ha="center", va="center")


def mark_failures(ax: Any, xs: list[float], ys_at: float, reasons: list[str]) -> None:
    """Draw a red cross at each failed x with its reason (axes coordinates for y)."""
    for x, why in zip(xs, reasons, strict=True):
        ax.axvline(x, color="tab:red", lw=0.8, ls=":")
        ax.annotate(
            f"✗ {why}"[:40],
            xy=(x, ys_at),
            xycoords=("data", "axes fraction"),
            rotation=90,
            fontsize=7,
            color="tab:red",
            ha="right",
            va="top",
        )
