"""Parameter sweeps: one run directory per point of a cross product, a manifest, a job array.

A sweep folder ``DIR`` holds

- ``sweep.json``: the case file, the varied ``--set`` keys and their values, the beds, the
  ranks per point and one record per point (``dir``, ``values``, ``overrides``, ``bed``,
  ``seed``, ``status``, ``estimate_seconds``; ``error`` when a point failed);
- ``sweep.slurm``: a SLURM job array, task i runs point i (``tribodem simulate RUN
  --resume``, which starts afresh when there is no restart yet and continues from the newest
  restart after a requeue or a time-out, then ``tribodem analyse RUN --no-figures``);
- one run directory per point, written by :func:`tribodem.deck.rundir.write_run_dir`;
- after :func:`gather`, ``sweep.csv``: one row per point with the varied keys as columns.

Points are the cross product of the ``--vary`` values (in the order given, the last key
varying fastest) times ``beds`` beds; bed b of a point sets ``case.seed`` to the case's
seed + b (shapes, sphere trees and insertion all follow the seed), so two beds of one
point differ only in the random bed. A point's status is ``rendered``, ``running``,
``interrupted``, ``failed``, ``complete`` (simulated) or ``analysed``; it is read from the
point's own ``run.json`` and ``analysis/fit.json`` (job-array tasks never write
``sweep.json``, so they cannot race on it).
"""

from __future__ import annotations

import datetime as _dt
import itertools
import json
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tribodem import __version__
from tribodem.errors import CaseError, OutputError, OverrideError, UsageError
from tribodem.run_layout import (
    DONE_FILE,
    FIT_FILE,
    STATUS_ANALYSED,
    STATUS_COMPLETE,
    STATUS_FAILED,
    STATUS_MISSING,
    STATUS_RENDERED,
)

__all__ = [
    "SWEEP_CSV",
    "SWEEP_JSON",
    "SWEEP_LOG",
    "SWEEP_SLURM",
    "Vary",
    "expand_sweeps",
    "gather",
    "job_array_script",
    "load_sweep",
    "parse_vary",
    "plan_points",
    "point_status",
    "render_sweep",
    "run_local",
]

SWEEP_JSON = "sweep.json"
SWEEP_SLURM = "sweep.slurm"
SWEEP_CSV = "sweep.csv"
SWEEP_LOG = "sweep.log"
"""Per point: the output of the simulate and analyse commands ``--local`` ran."""
DONE_STATUSES = (STATUS_COMPLETE, STATUS_ANALYSED)
"""Point states whose run reached its end (:func:`point_status`)."""


@dataclass(frozen=True)
class Vary:
    """One ``--vary KEY=V1,V2,...``: a ``--set`` key and its value texts."""

    key: str
    values: tuple[str, ...]


def parse_vary(text: str) -> Vary:
    """``table.key=v1,v2,...`` as a :class:`Vary` (values are TOML, as for ``--set``).

    Raises
    ------
    OverrideError
        No ``=``, an empty key or value, or a value given twice.
    """
    if "=" not in text:
        raise OverrideError(
            f"--vary {text!r}: expected TABLE.KEY=V1,V2,..., e.g. "
            "--vary run.stiffness_scale=1e-4,3e-4"
        )
    key, rhs = (s.strip() for s in text.split("=", 1))
    values = tuple(v.strip() for v in rhs.split(","))
    if not key or not all(values):
        raise OverrideError(
            f"--vary {text!r}: empty key or value; write TABLE.KEY=V1,V2,... (values "
            "separated by commas, none empty)"
        )
    dupes = sorted({v for v in values if values.count(v) > 1})
    if dupes:
        raise OverrideError(
            f"--vary {text!r}: value {dupes[0]!r} given twice; list each value once"
        )
    return Vary(key, values)


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._+-]+", "-", text).strip("-") or "x"


def plan_points(vary: Sequence[Vary], beds: int, base_seed: int) -> list[dict[str, Any]]:
    """The points of a sweep: every combination of the ``vary`` values times ``beds`` beds.

    Each point: ``index``, ``dir`` (``p000-stiffness_scale-1e-4-bed0``: the point number,
    the last part of each key and its value), ``values`` (key → value text), ``bed``,
    ``seed`` (``base_seed + bed``) and ``overrides`` (the ``--set`` strings of the point;
    ``case.seed`` only when there are several beds).
    """
    keys = [v.key for v in vary]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise OverrideError(
            f"--vary: key {twice[0]!r} given twice; list all its values in one --vary"
        )
    if beds > 1 and "case.seed" in keys:
        raise OverrideError("--vary case.seed with --beds > 1: beds set the seed; use one of them")
    points: list[dict[str, Any]] = []
    combos = list(itertools.product(*(v.values for v in vary))) or [()]
    for combo in combos:
        for bed in range(beds):
            i = len(points)
            values = dict(zip(keys, combo, strict=True))
            overrides = [f"{k}={v}" for k, v in values.items()]
            seed = base_seed + bed
            if beds > 1:
                overrides.append(f"case.seed={seed}")
            parts = [f"p{i:03d}"] + [
                f"{_slug(k.split('.')[-1])}-{_slug(v)}" for k, v in values.items()
            ]
            if beds > 1:
                parts.append(f"bed{bed}")
            points.append(
                {
                    "index": i,
                    "dir": "-".join(parts)[:120],
                    "values": values,
                    "bed": bed,
                    "seed": seed,
                    "overrides": overrides,
                }
            )
    return points


def _check_new_dir(out: Path) -> bool:
    """Refuse an existing folder that is not empty; return whether ``out`` existed."""
    from tribodem.outpaths import check_output_dir

    check_output_dir(out, "-o")
    if out.is_dir() and any(out.iterdir()):
        what = "a sweep" if (out / SWEEP_JSON).is_file() else "files"
        raise OutputError(
            f"-o {out}: already holds {what}; choose a new folder (run the points of a "
            f"rendered sweep with `tribodem sweep {out} --local`)"
        )
    return out.is_dir()


def render_sweep(
    case_path: str | Path,
    vary: Sequence[Vary],
    out: str | Path,
    beds: int = 1,
    base_overrides: Sequence[str] = (),
    nprocs: int = 1,
    force_gain: bool = False,
    report: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Render every point of the sweep into ``out``; write ``sweep.json`` and ``sweep.slurm``.

    Every point is loaded, resolved and checked (timestep, fill, gain) before anything is
    written; a point the deck would refuse stops the sweep with its values named. On a
    failure while writing, the point folders already written are removed again.

    Raises
    ------
    OverrideError
        A bad ``--vary``/``--set`` key (a usage error).
    CaseError
        A bad value, or a point the deck refuses.
    OutputError
        ``out`` is not a new or empty folder.
    """
    from tribodem.case import load_case, resolve_case
    from tribodem.cli.deck import check_case
    from tribodem.deck.cost import estimate

    if beds < 1:
        raise UsageError(f"--beds {beds}: must be >= 1")
    out = Path(out)
    existed = _check_new_dir(out)
    base = load_case(case_path, overrides=list(base_overrides))
    points = plan_points(vary, beds, base.seed)
    resolved = []
    for pt in points:
        sets = [*base_overrides, *pt["overrides"]]
        try:
            res = resolve_case(load_case(case_path, overrides=sets), check=False)
            check_case(res, force_gain=force_gain)
        except CaseError as exc:
            # same class (a bad --vary key stays a usage error), the point named
            raise type(exc)(f"sweep point {pt['dir']} ({', '.join(sets)}): {exc}") from None
        resolved.append(res)
        pt["overrides"] = sets
        pt["estimate_seconds"] = estimate(res, nprocs).wall_seconds
        pt["status"] = STATUS_RENDERED
    out.mkdir(parents=True, exist_ok=True)
    try:
        for pt, res in zip(points, resolved, strict=True):
            _render_point(res, out / pt["dir"], nprocs, force_gain)
            if report is not None:
                report(f"rendered {out / pt['dir']}: {', '.join(pt['overrides']) or 'the case'}")
        manifest = {
            "format": 1,
            "tribodem_version": __version__,
            "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
            "case": str(Path(case_path).resolve()),
            "case_name": base.name,
            "base_overrides": list(base_overrides),
            "vary": {v.key: list(v.values) for v in vary},
            "beds": beds,
            "nprocs": nprocs,
            "force_gain": force_gain,
            "points": points,
        }
        _write_manifest(out, manifest)
        script = out / SWEEP_SLURM
        script.write_text(job_array_script(out, manifest, resolved))
        script.chmod(0o755)
    except BaseException:
        for pt in points:
            shutil.rmtree(out / pt["dir"], ignore_errors=True)
        for name in (SWEEP_JSON, SWEEP_SLURM):
            (out / name).unlink(missing_ok=True)
        if not existed:
            shutil.rmtree(out, ignore_errors=True)
        raise
    return manifest


def _render_point(res: Any, run_dir: Path, nprocs: int, force_gain: bool) -> None:
    """Write one point with the deck writer (and ``force_gain`` in run.json, as deck does)."""
    from tribodem.deck.rundir import update_manifest, write_run_dir

    write_run_dir(res, run_dir, nprocs=nprocs)
    if force_gain:
        from tribodem.advise import gain_problem

        if gain_problem(res) is not None:
            update_manifest(run_dir, force_gain=True)


def _write_manifest(out: Path, manifest: dict[str, Any]) -> None:
    tmp = out / (SWEEP_JSON + ".tmp")
    tmp.write_text(json.dumps(manifest, indent=2) + "\n")
    tmp.replace(out / SWEEP_JSON)


def load_sweep(sweep_dir: str | Path) -> dict[str, Any]:
    """``sweep_dir/sweep.json`` (CaseError when missing or not a sweep manifest)."""
    path = Path(sweep_dir) / SWEEP_JSON
    if not path.is_file():
        raise CaseError(
            f"{sweep_dir}: no {SWEEP_JSON}; render a sweep first with "
            f"`tribodem sweep CASE --vary KEY=V1,V2 -o {sweep_dir}`"
        )
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise CaseError(f"{path}: not valid JSON ({exc}); render the sweep again") from None
    if not isinstance(data, dict) or not isinstance(data.get("points"), list):
        raise CaseError(f"{path}: not a tribodem sweep manifest (no 'points' list)")
    return data


def job_array_script(
    sweep_dir: Path, manifest: dict[str, Any], resolved: Sequence[Any] | None = None
) -> str:
    """The SLURM job array of a sweep: task i runs point i on ``nprocs`` ranks (one node).

    Resources per task: ``--time`` is twice the longest point's estimate plus 30 min
    (:func:`tribodem.deck.slurm.slurm_time`), ``--mem-per-cpu`` 1.5 × the estimated memory
    per rank (:func:`tribodem.deck.cost.estimate`) plus 256 MB for the Python that drives it.
    The driver is found as in ``job.slurm`` (:func:`tribodem.deck.slurm.render_time_driver`,
    ``$TRIBODEM_DRIVER`` overrides) and handed to ``tribodem simulate`` in
    ``$TRIBODEM_DRIVER``. ``--requeue`` and ``--resume``: a requeued task continues its
    point from the newest restart; a point already done is only analysed.
    """
    from tribodem.deck.cost import estimate
    from tribodem.deck.slurm import render_time_driver, slurm_time

    points = manifest["points"]
    nprocs = int(manifest.get("nprocs", 1))
    seconds = max(float(p.get("estimate_seconds", 0.0)) for p in points)
    memory = 0.0
    if resolved:
        memory = max(estimate(r, nprocs).memory_per_rank for r in resolved)
    mem_mb = math.ceil(1.5 * memory / 1e6 + 256)
    driver = render_time_driver()
    found = shlex.quote(str(driver)) if driver is not None else "''"
    py = shlex.quote(sys.executable)
    name = "tribodem-sweep-" + _slug(str(manifest.get("case_name", "case")))
    sd = shlex.quote(str(Path(os.path.abspath(sweep_dir))))
    dirs = " ".join(shlex.quote(p["dir"]) for p in points)
    n = len(points)
    return f"""#!/bin/bash
#SBATCH --job-name={name}
#SBATCH --array=0-{n - 1}
#SBATCH --nodes=1
#SBATCH --ntasks={nprocs}
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu={mem_mb}M
#SBATCH --time={slurm_time(2.0 * seconds + 1800.0)}
#SBATCH --output=slurm-%A_%a.out
#SBATCH --open-mode=append
#SBATCH --requeue
# tribodem sweep of {manifest.get("case_name")}: {n} point(s), {nprocs} rank(s) each; task i runs
# point i of sweep.json. Submit with `sbatch sweep.slurm` (from any directory); a subset with
# `sbatch --array=1,3 sweep.slurm`. A requeued or resubmitted task continues its point from
# its newest restart (tribodem simulate --resume); a finished point is only analysed.
set -euo pipefail
cd {sd}
POINTS=({dirs})
TASK="${{SLURM_ARRAY_TASK_ID:?sweep.slurm: run it with sbatch (a job array)}}"
if [ "$TASK" -ge "${{#POINTS[@]}}" ]; then
  echo "sweep.slurm: task $TASK: the sweep has ${{#POINTS[@]}} points (0-{n - 1})" >&2
  exit 1
fi
RUN="${{POINTS[$TASK]}}"
RENDERED_DRIVER={found}  # found when the sweep was rendered; $TRIBODEM_DRIVER overrides
DRIVER="${{TRIBODEM_DRIVER:-$RENDERED_DRIVER}}"
if [ ! -x "$DRIVER" ]; then
  if ! DRIVER="$({py} -m tribodem build-plugin --where)"; then
    echo "sweep.slurm: no liggghts-tribo driver; build it with 'tribodem build-plugin'" >&2
    exit 1
  fi
fi
export TRIBODEM_DRIVER="$DRIVER"
if [ ! -f "$RUN/done.txt" ]; then
  {py} -m tribodem simulate "$RUN" --resume --quiet --np "${{SLURM_NTASKS:-{nprocs}}}"
fi
{py} -m tribodem analyse "$RUN" --no-figures --quiet
"""


def point_status(run_dir: Path) -> str:
    """The state of a point (one of :data:`~tribodem.run_layout.POINT_STATUSES`):
    ``analysed``, ``complete``, or the ``run.json`` status (``missing`` if none)."""
    from tribodem.run_layout import RunJsonError, load_run_json

    try:
        status = str(load_run_json(run_dir).get("status", STATUS_RENDERED))
    except RunJsonError:
        return STATUS_MISSING
    if (run_dir / DONE_FILE).is_file():
        status = STATUS_COMPLETE
    if status == STATUS_COMPLETE and (run_dir / FIT_FILE).is_file():
        return STATUS_ANALYSED
    return status


def _last_error(log: Path) -> str:
    """The last ``error`` line of a point's sweep.log (or its last line)."""
    try:
        lines = [ln.strip() for ln in log.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return "no output"
    errs = [ln for ln in lines if "error" in ln.lower()]
    return (errs or lines or ["no output"])[-1][:400]


def _run_point(
    sweep_dir: Path,
    pt: dict[str, Any],
    nprocs: int,
    oversubscribe: bool,
    procs: dict[int, subprocess.Popen[bytes]],
) -> tuple[str, str, float]:
    """Simulate (``--resume``) and analyse one point in child processes; (status, error, s)."""
    run = sweep_dir / pt["dir"]
    log = run / SWEEP_LOG
    t0 = time.monotonic()
    cmds = []
    if point_status(run) != STATUS_COMPLETE:
        sim = ["simulate", str(run), "--resume", "--quiet", "--np", str(nprocs)]
        cmds.append([*sim, "--oversubscribe"] if oversubscribe else sim)
    cmds.append(["analyse", str(run), "--no-figures", "--quiet"])
    with open(log, "a", encoding="utf-8") as fh:
        for cmd in cmds:
            full = [sys.executable, "-m", "tribodem", *cmd]
            fh.write(f"$ {shlex.join(full)}\n")
            fh.flush()
            proc = subprocess.Popen(
                full, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL
            )
            procs[pt["index"]] = proc
            rc = proc.wait()
            procs.pop(pt["index"], None)
            if rc != 0:
                elapsed = time.monotonic() - t0
                return STATUS_FAILED, f"{cmd[0]} exited {rc}: {_last_error(log)}", elapsed
    return STATUS_ANALYSED, "", time.monotonic() - t0


def run_local(
    sweep_dir: str | Path,
    jobs: int = 1,
    nprocs: int = 1,
    oversubscribe: bool = False,
    report: Callable[[str], None] = print,
) -> dict[str, int]:
    """Run the points of a sweep here, ``jobs`` at a time; return the count per status.

    Each point is ``tribodem simulate RUN --resume`` then ``tribodem analyse RUN
    --no-figures`` in child processes (output in ``RUN/sweep.log``); analysed points are
    skipped, simulated ones only analysed. A failed point is recorded in ``sweep.json``
    (``status`` ``failed``, ``error``) and the others go on. Ctrl-C stops the running
    points (SIGTERM: they can be resumed) and re-raises.
    """
    sweep_dir = Path(sweep_dir)
    manifest = load_sweep(sweep_dir)
    points = manifest["points"]
    lock = threading.Lock()
    procs: dict[int, subprocess.Popen[bytes]] = {}
    todo = []
    for pt in points:
        status = point_status(sweep_dir / pt["dir"])
        if status == STATUS_MISSING:
            raise CaseError(
                f"{sweep_dir / pt['dir']}: the point's run directory or run.json is missing; "
                "render the sweep again into a new folder"
            )
        pt["status"] = status
        if status == STATUS_ANALYSED:
            report(f"[{pt['index'] + 1}/{len(points)}] {pt['dir']}: already analysed, skipped")
        else:
            todo.append(pt)
    _write_manifest(sweep_dir, manifest)
    done = len(points) - len(todo)

    def finish(pt: dict[str, Any], status: str, error: str, wall: float) -> None:
        nonlocal done
        with lock:
            done += 1
            pt["status"] = status
            if error:
                pt["error"] = error
            else:
                pt.pop("error", None)
            _write_manifest(sweep_dir, manifest)
            tail = f": {error}" if error else ""
            report(f"[{done}/{len(points)}] {pt['dir']}: {status} ({wall:.1f} s){tail}")

    pool = ThreadPoolExecutor(max_workers=max(1, jobs))
    futures: dict[Any, dict[str, Any]] = {}
    try:
        for pt in todo:
            futures[pool.submit(_run_point, sweep_dir, pt, nprocs, oversubscribe, procs)] = pt
        for fut in as_completed(futures):
            finish(futures[fut], *fut.result())
    except BaseException:
        for fut in futures:
            fut.cancel()
        for proc in list(procs.values()):
            proc.terminate()  # simulate stops the engine and marks the run interrupted
        pool.shutdown(wait=True)
        for pt in todo:
            pt["status"] = point_status(sweep_dir / pt["dir"])
        _write_manifest(sweep_dir, manifest)
        raise
    pool.shutdown(wait=True)
    counts: dict[str, int] = {}
    for pt in points:
        counts[pt["status"]] = counts.get(pt["status"], 0) + 1
    return counts


def expand_sweeps(paths: Sequence[str | Path]) -> list[Path]:
    """``paths`` with every sweep folder replaced by its simulated points, in order.

    Raises
    ------
    CaseError
        A sweep folder none of whose points is simulated yet.
    """
    out: list[Path] = []
    for path in map(Path, paths):
        if not (path / SWEEP_JSON).is_file():
            out.append(path)
            continue
        points = [path / p["dir"] for p in load_sweep(path)["points"]]
        done = [run for run in points if point_status(run) in DONE_STATUSES]
        if not done:
            raise CaseError(
                f"{path}: no point of this sweep is simulated yet; run them with "
                f"`tribodem sweep {path} --local` or `sbatch {path / SWEEP_SLURM}`"
            )
        out += done
    return out


def gather(sweep_dir: str | Path, progress: Any = None) -> Any:
    """One row per point (a pandas DataFrame): ``point``, ``bed``, ``seed``, the varied keys
    (as TOML values), ``status``, then the columns of
    :func:`tribodem.analysis.compare.comparison_table` (``k_c``, ``k_c_stderr``,
    ``sigma_inf``, ``sigma_inf_stderr``, ``r2``, ``ok``, ...), ``data_problems``
    (``; ``-separated) and ``fit_message`` from ``analysis/fit.json``; NaN (``ok`` False)
    where a point is not analysed.
    Statuses in ``sweep.json`` are refreshed from the run directories.
    """
    import numpy as np
    import pandas as pd

    from tribodem.analysis.compare import comparison_table, load_run_summary
    from tribodem.case.overrides import parse_value
    from tribodem.errors import TribodemError

    sweep_dir = Path(sweep_dir)
    manifest = load_sweep(sweep_dir)
    rows = []
    for pt in manifest["points"]:
        run = sweep_dir / pt["dir"]
        status = point_status(run)
        row: dict[str, Any] = {"point": pt["dir"], "bed": pt.get("bed", 0), "seed": pt.get("seed")}
        row.update({k: parse_value(str(v)) for k, v in pt.get("values", {}).items()})
        if status in DONE_STATUSES:
            try:
                table = comparison_table([load_run_summary(run, progress=progress)])
                row.update(table.iloc[0].to_dict())
                fit = json.loads((run / FIT_FILE).read_text())
                row["data_problems"] = "; ".join(str(p) for p in fit.get("data_problems") or [])
                row["fit_message"] = str(fit.get("message") or "")
                status = STATUS_ANALYSED
            except (TribodemError, OSError, ValueError) as exc:
                pt["error"] = str(exc).splitlines()[0][:400]
                status = STATUS_FAILED
        pt["status"] = status
        row["status"] = status
        rows.append(row)
    _write_manifest(sweep_dir, manifest)
    front = ["point", "bed", "seed", *manifest.get("vary", {}), "status"]
    table = pd.DataFrame(rows)
    for col in ("k_c", "k_c_stderr", "sigma_inf", "sigma_inf_stderr", "ok", "data_problems"):
        if col not in table.columns:
            table[col] = math.nan
    table["ok"] = [bool(v) if isinstance(v, (bool, np.bool_)) else False for v in table["ok"]]
    table["data_problems"] = [v if isinstance(v, str) else "" for v in table["data_problems"]]
    rest = [c for c in table.columns if c not in front]
    return table[front + rest]
