"""The LIGGGHTS engine: run a rendered run directory through ``liggghts-tribo``, with live
progress and resume (:class:`LiggghtsEngine`, ``--engine liggghts``; the interface is
:mod:`tribodem.engine.interface`).

The deck prints marker lines this module reads from LIGGGHTS' stdout as they come:

- ``tribodem settle: time T s, largest speed V m/s`` (settling checks),
- ``tribodem: settled; charge starts at step K`` (also written to ``charge_start.txt``),
- ``tribodem: rotating from step K to E (D s)``,
- ``tribodem: done at step E`` (also written to ``done.txt``),

plus the thermo rows (step first). ``charge_start_step`` goes into ``run.json`` the
moment it is known. stdout is kept in ``log.stdout`` and LIGGGHTS writes
``log.liggghts`` (appended to on resume). A failed run raises
:class:`~tribodem.errors.EngineError` with LIGGGHTS' own ``ERROR`` lines, or the signal
that killed the engine and the resume command.

Signals: SIGINT (Ctrl-C) and SIGTERM (``kill``, a batch system's stop) terminate the
engine (SIGTERM to mpirun or the driver, SIGKILL after :data:`TERMINATE_WAIT` s; the
forced restart LIGGGHTS then writes is deleted: resume uses ``restart/``), set
``run.json`` ``status`` to ``interrupted`` and raise :class:`SimulationInterrupted`, whose
message names ``tribodem simulate RUN --resume`` (exit code 128 + signal number).
"""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tribodem.deck.rundir import read_manifest, rerender_command, update_manifest
from tribodem.engine.protocol import LIGGGHTS, EngineRun
from tribodem.engine.run import check_ranks, mpi_launcher
from tribodem.errors import EngineError
from tribodem.plugin import find_driver
from tribodem.run_layout import (
    DECK_NAME,
    LOG_NAME,
    STATUS_COMPLETE,
    STATUS_FAILED,
    STATUS_INTERRUPTED,
    STATUS_RUNNING,
    STDOUT_NAME,
)

__all__ = [
    "TERMINATE_WAIT",
    "LiggghtsEngine",
    "Progress",
    "SimulationInterrupted",
    "SimulationResult",
    "latest_restart",
    "print_progress",
    "restart_points",
    "resume_command",
    "simulate",
]

_SETTLE_RE = re.compile(r"^tribodem settle: time (\S+) s, largest speed (\S+) m/s")
_SETTLED_RE = re.compile(r"^tribodem: settled; charge starts at step (\d+)")
_ROTATE_RE = re.compile(r"^tribodem: rotating from step (\d+) to (\d+)")
_DONE_RE = re.compile(r"^tribodem: done at step (\d+)")
_RESTART_RE = re.compile(r"^tribodem\.(\d+)\.restart$")
_MPI_SIGNAL_RE = re.compile(r"exited on signal (\d+)")
FORCED_RESTART_GLOB = "restart_forced_liggghts_*.data"
"""Restart files LIGGGHTS 3.8's own SIGINT/SIGTERM handler writes into the working folder."""
TERMINATE_WAIT = 10.0
"""Seconds an interrupted engine gets to stop after SIGTERM before it is killed [s]."""


class SimulationInterrupted(EngineError):
    """``tribodem simulate`` stopped by SIGINT or SIGTERM; exit code 128 + the signal."""

    def __init__(self, message: str, signum: int) -> None:
        super().__init__(message)
        self.signum = signum
        self.exit_code = 128 + signum


class _Terminated(BaseException):
    """Raised in the main thread by the SIGTERM handler (like KeyboardInterrupt for SIGINT)."""


def _on_sigterm(signum: int, frame: object) -> None:
    raise _Terminated(signum)


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """While inside, SIGTERM raises :class:`_Terminated` (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


def resume_command(run_dir: Path, nprocs: int = 1) -> str:
    """The command that continues ``run_dir``: ``tribodem simulate RUN --resume [--np N]``."""
    np_arg = f" --np {nprocs}" if nprocs > 1 else ""
    return f"tribodem simulate {run_dir} --resume{np_arg}"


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


def _command(
    run_dir: Path, nprocs: int, resume: tuple[Path, int, int] | None, oversubscribe: bool = False
) -> list[str]:
    cmd = [*mpi_launcher(nprocs, oversubscribe), str(find_driver()), "-in", DECK_NAME]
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
    launched = time.time()
    try:
        with (
            open(run_dir / STDOUT_NAME, mode, buffering=1, encoding="utf-8") as out,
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
                            f"continue with `tribodem simulate {run_dir} --resume`"
                        )
                    if report is not None and now - last_report > report_every:
                        report(progress)
                        last_report = now
                rc = proc.wait()
            except BaseException:
                _stop(proc)
                _remove_forced_restarts(run_dir, launched)
                update_manifest(run_dir, status=STATUS_INTERRUPTED)
                raise
    except FileNotFoundError as exc:
        raise EngineError(
            f"{cmd[0]}: cannot start ({exc}); build the driver with `tribodem build-plugin`"
        ) from None
    return rc, errors, tail


def _stop(proc: subprocess.Popen[str]) -> None:
    """Stop the engine: SIGTERM (mpirun passes it to its ranks), SIGKILL if still running
    after :data:`TERMINATE_WAIT` s."""
    if proc.poll() is not None:
        return
    try:
        proc.terminate()
        proc.wait(timeout=TERMINATE_WAIT)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    except BaseException:  # a second Ctrl-C or SIGTERM while waiting
        proc.kill()
        proc.wait()
        raise


def _remove_forced_restarts(run_dir: Path, since: float) -> None:
    """Delete the ``restart_forced_liggghts_<step>.data`` LIGGGHTS 3.8 writes when it quits
    on SIGINT/SIGTERM (resume uses ``restart/``; these would be stray files in the run)."""
    for p in run_dir.glob(FORCED_RESTART_GLOB):
        try:
            if p.stat().st_mtime >= since - 1.0:
                p.unlink()
        except OSError:
            pass


def _engine_signal(rc: int, tail: list[str], nprocs: int) -> int | None:
    """The signal that killed the engine: a negative exit code (the driver), or mpirun's
    'exited on signal N' line / exit code 128 + N."""
    if rc < 0:
        return -rc
    for line in reversed(tail):
        if m := _MPI_SIGNAL_RE.search(line):
            return int(m.group(1))
    if nprocs > 1 and 128 < rc < 128 + 65:
        return rc - 128
    return None


def simulate(
    run_dir: str | Path,
    nprocs: int = 1,
    resume: bool = False,
    report: Callable[..., None] | None = print_progress,
    report_every: float = 2.0,
    timeout: float | None = None,
    oversubscribe: bool = False,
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
    oversubscribe : bool
        Allow more ranks than available cores (mpirun ``--oversubscribe``).

    Raises
    ------
    SimulationInterrupted
        On SIGINT or SIGTERM (the engine is stopped, run.json says ``interrupted``).
    EngineError
        If the run exists and is not resumed, ``nprocs`` exceeds the cores without
        ``oversubscribe``, the driver is missing, or LIGGGHTS fails or is killed.
    """
    run_dir = Path(run_dir).resolve()
    check_ranks(nprocs, oversubscribe, hint="lower --np or pass --oversubscribe")
    with _sigterm_raises():
        try:
            return _simulate(run_dir, nprocs, resume, report, report_every, timeout, oversubscribe)
        except (KeyboardInterrupt, _Terminated) as exc:
            signum = signal.SIGINT if isinstance(exc, KeyboardInterrupt) else signal.SIGTERM
            raise SimulationInterrupted(
                f"{run_dir}: interrupted by {_signal_name(signum)}; the engine was stopped and "
                f"run.json says 'interrupted'; continue with `{resume_command(run_dir, nprocs)}`",
                int(signum),
            ) from None


def _simulate(
    run_dir: Path,
    nprocs: int,
    resume: bool,
    report: Callable[..., None] | None,
    report_every: float,
    timeout: float | None,
    oversubscribe: bool,
) -> SimulationResult:
    """:func:`simulate` without the signal handling."""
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
            f"`{resume_command(run_dir, nprocs)}`, or re-render with "
            f"`{rerender_command(run_dir, info)}`"
        )
    start = _read_int(run_dir / "charge_start.txt")
    points = restart_points(run_dir) if resume and start is not None else []
    progress = Progress(timestep=float(info["timestep"]), wall_start=time.monotonic())
    while True:
        point = (points[0][0], points[0][1], start) if points and start is not None else None
        if point is not None:
            progress.charge_start, progress.phase = point[2], "rotating"
        cmd = _command(run_dir, nprocs, point, oversubscribe)
        update_manifest(run_dir, status=STATUS_RUNNING, nprocs=nprocs)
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
    if rc != 0 and not errors and (signum := _engine_signal(rc, tail, nprocs)) is not None:
        update_manifest(run_dir, status=STATUS_FAILED)
        raise EngineError(
            f"{run_dir}: LIGGGHTS was killed by {_signal_name(signum)} (exit {rc}); continue "
            f"with `{resume_command(run_dir, nprocs)}`; output in {run_dir / STDOUT_NAME}"
        )
    if rc != 0 or errors:
        update_manifest(run_dir, status=STATUS_FAILED)
        detail = "; ".join(errors) if errors else " | ".join(tail[-4:])
        raise EngineError(
            f"{run_dir}: LIGGGHTS failed (exit {rc}): {detail}; full output in "
            f"{run_dir / STDOUT_NAME}"
        )
    start = _read_int(run_dir / "charge_start.txt")
    end = progress.end_step if progress.phase == "done" else None
    if start is None or end is None:
        update_manifest(run_dir, status=STATUS_FAILED)
        raise EngineError(
            f"{run_dir}: LIGGGHTS exited without reaching the end of the deck "
            f"(last output: {' | '.join(tail[-3:])}); continue with "
            f"`{resume_command(run_dir, nprocs)}`"
        )
    if report is not None:
        report(progress, final=True)
    update_manifest(
        run_dir, status=STATUS_COMPLETE, charge_start_step=start, end_step=end, wall_time=wall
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


class LiggghtsEngine:
    """``--engine liggghts``: :func:`simulate` behind :class:`tribodem.engine.interface.Engine`."""

    name = LIGGGHTS

    def check_ranks(self, nprocs: int, oversubscribe: bool = False) -> str | None:
        """:func:`tribodem.engine.run.check_ranks` (no more ranks than cores without
        ``oversubscribe``)."""
        return check_ranks(nprocs, oversubscribe, hint="lower --np or pass --oversubscribe")

    def run(
        self,
        run_dir: str | Path,
        nprocs: int = 1,
        resume: bool = False,
        oversubscribe: bool = False,
        progress: bool = True,
    ) -> EngineRun:
        """:func:`simulate`, progress on stderr (every 1 s on a terminal, else 15 s: a
        redirected log gets fewer lines)."""
        every = 1.0 if sys.stderr.isatty() else 15.0
        res = simulate(
            run_dir,
            nprocs=nprocs,
            resume=resume,
            report=print_progress if progress else None,
            report_every=every,
            oversubscribe=oversubscribe,
        )
        return EngineRun(
            run_dir=str(run_dir),
            engine=self.name,
            charge_start_step=res.charge_start_step,
            end_step=res.end_step,
            wall_time=res.wall_time,
            nprocs=nprocs,
            resumed_from=res.resumed_from,
        )

    def summary(self, result: EngineRun) -> str:
        """``simulated RUN[ (resumed from F)]: charge from step K to E, W s wall time on N
        rank(s)``."""
        how = f" (resumed from {result.resumed_from})" if result.resumed_from else ""
        return (
            f"simulated {result.run_dir}{how}: charge from step {result.charge_start_step} "
            f"to {result.end_step}, {result.wall_time:.1f} s wall time on {result.nprocs} rank(s)"
        )
