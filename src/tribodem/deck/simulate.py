"""Run a rendered run directory through ``liggghts-tribo``, with live progress and resume.

The deck prints marker lines this module reads from LIGGGHTS' stdout as they come:

- ``tribodem settle: time T s, largest speed V m/s`` (settling checks),
- ``tribodem: settled; charge starts at step K`` (also written to ``charge_start.txt``),
- ``tribodem: rotating from step K to E (D s)``,
- ``tribodem: done at step E`` (also written to ``done.txt``),

plus the thermo rows (step first). ``charge_start_step`` goes into ``run.json`` the
moment it is known. stdout is kept in ``log.stdout`` and LIGGGHTS writes
``log.liggghts`` (appended to on resume). A failed run raises
:class:`~tribodem.errors.EngineError` with LIGGGHTS' own ``ERROR`` lines.
"""

from __future__ import annotations

import re
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tribodem.deck.render import DECK_NAME
from tribodem.deck.rundir import LOG_NAME, read_manifest, rerender_command, update_manifest
from tribodem.errors import EngineError

__all__ = [
    "Progress",
    "SimulationResult",
    "latest_restart",
    "print_progress",
    "restart_points",
    "simulate",
]

_SETTLE_RE = re.compile(r"^tribodem settle: time (\S+) s, largest speed (\S+) m/s")
_SETTLED_RE = re.compile(r"^tribodem: settled; charge starts at step (\d+)")
_ROTATE_RE = re.compile(r"^tribodem: rotating from step (\d+) to (\d+)")
_DONE_RE = re.compile(r"^tribodem: done at step (\d+)")
_RESTART_RE = re.compile(r"^tribodem\.(\d+)\.restart$")
STDOUT_NAME = "log.stdout"


@dataclass
class Progress:
    """Live state of a run, updated from each stdout line."""

    phase: str = "starting"
    step: int = 0
    settle_time: float = 0.0
    settle_speed: float = float("nan")
    charge_start: int | None = None
    end_step: int | None = None
    timestep: float = 0.0
    wall_start: float = 0.0
    rate_step0: int | None = None
    rate_wall0: float = 0.0

    def steps_per_second(self) -> float:
        """Steps per wall-clock second since the rotation (or resume) began."""
        if self.rate_step0 is None:
            return 0.0
        dt = time.monotonic() - self.rate_wall0
        return (self.step - self.rate_step0) / dt if dt > 0 else 0.0

    def text(self) -> str:
        """One status line: simulated time of total, steps/s, ETA."""
        if self.phase == "settling":
            return (
                f"settling: t = {self.settle_time:.4g} s, largest speed {self.settle_speed:.3g} m/s"
            )
        if self.phase == "rotating" and self.charge_start is not None and self.end_step:
            total = (self.end_step - self.charge_start) * self.timestep
            done = max(0, self.step - self.charge_start) * self.timestep
            rate = self.steps_per_second()
            eta = (self.end_step - self.step) / rate if rate > 0 else float("nan")
            pct = 100.0 * done / total if total > 0 else 100.0
            return (
                f"rotating: {done:.4g} of {total:.4g} s ({pct:4.1f} %), {rate:,.0f} steps/s, "
                f"ETA {_hms(eta)}"
            )
        return f"{self.phase}: step {self.step}"


def _hms(seconds: float) -> str:
    if seconds != seconds:
        return "--:--"
    s = round(seconds)
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}"


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of :func:`simulate`."""

    run_dir: Path
    command: list[str]
    charge_start_step: int
    end_step: int
    wall_time: float
    resumed_from: str | None


def restart_points(run_dir: Path) -> list[tuple[Path, int]]:
    """Restart files to resume from, newest first: periodic ones, then ``settled.restart``."""
    points = []
    for p in (run_dir / "restart").glob("tribodem.*.restart"):
        m = _RESTART_RE.match(p.name)
        if m:
            points.append((p, int(m.group(1))))
    points.sort(key=lambda pt: -pt[1])
    start = _read_int(run_dir / "charge_start.txt")
    if (run_dir / "restart" / "settled.restart").is_file() and start is not None:
        points.append((run_dir / "restart" / "settled.restart", start))
    return points


def latest_restart(run_dir: Path) -> tuple[Path, int] | None:
    """The newest restart to resume from (see :func:`restart_points`), or None."""
    points = restart_points(run_dir)
    return points[0] if points else None


def _read_int(path: Path) -> int | None:
    try:
        return int(path.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _thermo_step(line: str) -> int | None:
    toks = line.split()
    if len(toks) < 3 or not toks[0].isdigit():
        return None
    try:
        float(toks[1])
    except ValueError:
        return None
    return int(toks[0])


def _command(run_dir: Path, nprocs: int, resume: tuple[Path, int, int] | None) -> list[str]:
    from tribodem.engine import find_driver, mpi_launcher

    cmd = [*mpi_launcher(nprocs), str(find_driver()), "-in", DECK_NAME]
    if resume is None:
        return [*cmd, "-log", LOG_NAME]
    restart, _step, charge_start = resume
    return [
        *cmd,
        "-log",
        "none",
        "-var",
        "resume",
        "1",
        "-var",
        "restart_file",
        str(restart.relative_to(run_dir)),
        "-var",
        "charge_start",
        str(charge_start),
    ]


def print_progress(progress: Progress, final: bool = False) -> None:
    end = "\n" if final or not sys.stderr.isatty() else ""
    prefix = "\r\033[K" if sys.stderr.isatty() else ""
    print(f"{prefix}{progress.text()}", end=end, file=sys.stderr, flush=True)


def _unreadable_restart(errors: list[str]) -> bool:
    """Whether LIGGGHTS' errors say the restart file could not be read."""
    return any("restart" in e.lower() for e in errors)


def _launch(
    cmd: list[str],
    run_dir: Path,
    mode: str,
    progress: Progress,
    report: Callable[..., None] | None,
    report_every: float,
    timeout: float | None,
) -> tuple[int, list[str], list[str]]:
    """Run ``cmd`` in ``run_dir``, tee stdout to log.stdout, parse it; (exit code, errors, tail)."""
    errors: list[str] = []
    tail: list[str] = []
    last_report = 0.0
    try:
        with (
            open(run_dir / STDOUT_NAME, mode, encoding="utf-8") as out,
            subprocess.Popen(
                cmd,
                cwd=run_dir,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                text=True,
                bufsize=1,
                errors="replace",
            ) as proc,
        ):
            assert proc.stdout is not None
            try:
                for line in proc.stdout:
                    out.write(line)
                    line = line.strip()
                    tail = [*tail, line][-8:]
                    _parse_line(line, progress, errors, run_dir)
                    now = time.monotonic()
                    if timeout is not None and now - progress.wall_start > timeout:
                        raise EngineError(
                            f"{run_dir}: stopped after the {timeout} s timeout; "
                            "continue with tribodem simulate --resume"
                        )
                    if report is not None and now - last_report > report_every:
                        report(progress)
                        last_report = now
                rc = proc.wait()
            except BaseException:
                proc.kill()
                proc.wait()
                update_manifest(run_dir, status="interrupted")
                raise
    except FileNotFoundError as exc:
        raise EngineError(
            f"{cmd[0]}: cannot start ({exc}); build the driver with `tribodem build-plugin`"
        ) from None
    return rc, errors, tail


def simulate(
    run_dir: str | Path,
    nprocs: int = 1,
    resume: bool = False,
    report: Callable[..., None] | None = print_progress,
    report_every: float = 2.0,
    timeout: float | None = None,
) -> SimulationResult:
    """Run ``run_dir/in.tribodem`` and record the charge start in ``run.json``.

    Parameters
    ----------
    run_dir : path
        A directory written by :func:`tribodem.deck.write_run_dir`.
    nprocs : int
        MPI ranks (> 1 runs under ``mpirun``).
    resume : bool
        Continue from the last restart file (fresh start if there is none yet).
    report : callable, optional
        ``report(progress, final=False)`` called at most every ``report_every`` s.
    timeout : float, optional
        Wall seconds after which the run is stopped (EngineError).

    Raises
    ------
    EngineError
        If the run exists and is not resumed, the driver is missing, or LIGGGHTS fails.
    """
    run_dir = Path(run_dir).resolve()
    info = read_manifest(run_dir)
    if (run_dir / "done.txt").is_file():
        raise EngineError(
            f"{run_dir}: this run is complete (done.txt); analyse it with "
            f"`tribodem analyse {run_dir}` or re-render with "
            f"`{rerender_command(run_dir, info)}`"
        )
    started = (run_dir / LOG_NAME).exists()
    if started and not resume:
        raise EngineError(
            f"{run_dir}: already started ({LOG_NAME} exists); continue it with "
            f"--resume, or re-render with `{rerender_command(run_dir, info)}`"
        )
    start = _read_int(run_dir / "charge_start.txt")
    points = restart_points(run_dir) if resume and start is not None else []
    progress = Progress(timestep=float(info["timestep"]), wall_start=time.monotonic())
    while True:
        point = (points[0][0], points[0][1], start) if points and start is not None else None
        if point is not None:
            progress.charge_start, progress.phase = point[2], "rotating"
        cmd = _command(run_dir, nprocs, point)
        update_manifest(run_dir, status="running", nprocs=nprocs)
        rc, errors, tail = _launch(
            cmd, run_dir, "a" if point is not None else "w", progress, report, report_every, timeout
        )
        if point is not None and rc != 0 and len(points) > 1 and _unreadable_restart(errors):
            # a run killed while writing a restart leaves it truncated: fall back to the one before
            bad = point[0]
            bad.rename(bad.with_name(bad.name + ".unreadable"))
            print(
                f"tribodem: {bad.name} is unreadable ({errors[0]}); resuming from "
                f"{points[1][0].name}",
                file=sys.stderr,
            )
            points.pop(0)
            continue
        break
    wall = time.monotonic() - progress.wall_start
    if rc != 0 or errors:
        update_manifest(run_dir, status="failed")
        detail = "; ".join(errors) if errors else " | ".join(tail[-4:])
        raise EngineError(
            f"{run_dir}: LIGGGHTS failed (exit {rc}): {detail}; full output in "
            f"{run_dir / STDOUT_NAME}"
        )
    start = _read_int(run_dir / "charge_start.txt")
    end = progress.end_step if progress.phase == "done" else None
    if start is None or end is None:
        update_manifest(run_dir, status="failed")
        raise EngineError(
            f"{run_dir}: LIGGGHTS exited without reaching the end of the deck "
            f"(last output: {' | '.join(tail[-3:])})"
        )
    if report is not None:
        report(progress, final=True)
    update_manifest(
        run_dir, status="complete", charge_start_step=start, end_step=end, wall_time=wall
    )
    return SimulationResult(
        run_dir=run_dir,
        command=cmd,
        charge_start_step=start,
        end_step=end,
        wall_time=wall,
        resumed_from=str(point[0].name) if point else None,
    )


def _parse_line(line: str, progress: Progress, errors: list[str], run_dir: Path) -> None:
    """Update ``progress`` (and run.json, once the charge start is known) from one line."""
    if line.startswith("ERROR"):
        if line not in errors:
            errors.append(line)
        return
    step = _thermo_step(line)
    if step is not None:
        progress.step = step
        if progress.phase == "rotating" and progress.rate_step0 is None:
            progress.rate_step0, progress.rate_wall0 = step, time.monotonic()
        return
    if m := _SETTLE_RE.match(line):
        progress.phase = "settling"
        progress.settle_time, progress.settle_speed = float(m.group(1)), float(m.group(2))
    elif m := _SETTLED_RE.match(line):
        progress.charge_start = int(m.group(1))
        update_manifest(run_dir, charge_start_step=progress.charge_start)
    elif m := _ROTATE_RE.match(line):
        progress.phase = "rotating"
        progress.charge_start, progress.end_step = int(m.group(1)), int(m.group(2))
        update_manifest(
            run_dir, charge_start_step=progress.charge_start, end_step=progress.end_step
        )
    elif m := _DONE_RE.match(line):
        progress.phase = "done"
        progress.end_step = int(m.group(1))
