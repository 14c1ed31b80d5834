"""Run a LIGGGHTS deck through ``liggghts-tribo``, optionally under ``mpirun -np N``.

The driver line-buffers stdout, so LIGGGHTS' ``ERROR:`` lines survive an
``MPI_Abort``; on failure they are raised as :class:`tribodem.errors.EngineError`.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from tribodem.errors import EngineError, UsageError
from tribodem.plugin import find_driver

__all__ = [
    "RunResult",
    "available_cores",
    "check_ranks",
    "liggghts_errors",
    "mpi_launcher",
    "run_deck",
]

_ERROR_RE = re.compile(r"^(ERROR[^:]*:.*)$", re.MULTILINE)


@dataclass(frozen=True)
class RunResult:
    """Outcome of a successful run.

    Attributes
    ----------
    command : list of str
        The command line that ran.
    workdir : Path
        Working directory of the run.
    stdout : str
        Everything LIGGGHTS wrote to stdout (also saved as ``stdout_file``).
    stdout_file : Path
        File holding ``stdout``.
    log : Path
        LIGGGHTS log file.
    """

    command: list[str]
    workdir: Path
    stdout: str
    stdout_file: Path
    log: Path


def liggghts_errors(text: str) -> list[str]:
    """Return the ``ERROR...: message`` lines of LIGGGHTS output, in order, deduplicated."""
    seen: list[str] = []
    for line in _ERROR_RE.findall(text):
        line = line.strip()
        if line not in seen:
            seen.append(line)
    return seen


def available_cores() -> int:
    """Cores this process may run on (``os.sched_getaffinity``; ``os.cpu_count`` elsewhere),
    or the tasks of a SLURM allocation (``$SLURM_NTASKS``, which may span nodes) if more."""
    try:
        local = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        local = os.cpu_count() or 1
    tasks = os.environ.get("SLURM_NTASKS", "")
    return max(local, int(tasks)) if tasks.isdigit() else local


def check_ranks(nprocs: int, oversubscribe: bool = False, hint: str = "lower --np") -> str | None:
    """Refuse more MPI ranks than :func:`available_cores` unless ``oversubscribe``.

    Returns
    -------
    str or None
        A warning to show when ranks will share cores (``oversubscribe`` given), else None.

    Raises
    ------
    UsageError
        ``nprocs`` < 1, or above the available cores without ``oversubscribe``; the message
        ends with ``hint``.
    """
    if nprocs < 1:
        raise UsageError(f"--np {nprocs}: must be >= 1")
    cores = available_cores()
    if nprocs <= cores:
        return None
    text = (
        f"--np {nprocs}: more MPI ranks than the {cores} core(s) this process may use "
        "(os.sched_getaffinity); ranks would share cores and run slower than "
        f"--np {cores}"
    )
    if not oversubscribe:
        raise UsageError(f"{text}; {hint}")
    return text


def mpi_launcher(nprocs: int, oversubscribe: bool = False) -> list[str]:
    """Return the ``mpirun`` prefix for ``nprocs`` ranks ([] for one rank).

    Adds ``--allow-run-as-root`` when running as root and, when ``oversubscribe``, mpirun's
    ``--oversubscribe`` (more ranks than cores; see :func:`check_ranks`).
    """
    if nprocs < 1:
        raise EngineError(f"nprocs={nprocs}: must be >= 1")
    if nprocs == 1:
        return []
    mpirun = shutil.which("mpirun")
    if mpirun is None:
        raise EngineError("mpirun not found; install it with `apt-get install openmpi-bin`")
    cmd = [mpirun]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    if oversubscribe:
        cmd.append("--oversubscribe")
    cmd += ["-np", str(nprocs)]
    return cmd


def run_deck(
    deck: str | Path,
    workdir: str | Path | None = None,
    nprocs: int = 1,
    log: str = "log.liggghts",
    variables: Mapping[str, str | float | int] | None = None,
    extra_args: Sequence[str] = (),
    timeout: float | None = None,
    driver: Path | None = None,
    oversubscribe: bool = False,
) -> RunResult:
    """Run ``deck`` with ``liggghts-tribo -in deck -log log`` in ``workdir``.

    Parameters
    ----------
    deck : path
        LIGGGHTS input file.
    workdir : path, optional
        Working directory (default: the deck's directory); relative paths in the
        deck resolve from here.
    nprocs : int
        MPI ranks; > 1 runs under ``mpirun -np nprocs``.
    log : str
        LIGGGHTS log file name (relative to ``workdir``).
    variables : mapping, optional
        ``-var NAME VALUE`` pairs.
    extra_args : sequence of str
        More driver arguments.
    timeout : float, optional
        Seconds before the run is killed.
    driver : Path, optional
        Driver executable; default :func:`tribodem.engine.find_driver`.
    oversubscribe : bool
        Allow more ranks than available cores (:func:`check_ranks`).

    Raises
    ------
    EngineError
        If ``nprocs`` exceeds the cores (without ``oversubscribe``), the driver is
        missing, the run times out, or LIGGGHTS fails; the message carries LIGGGHTS' own
        ``ERROR`` text.
    """
    deck = Path(deck).resolve()
    if not deck.is_file():
        raise EngineError(f"deck {deck}: no such file")
    cwd = Path(workdir).resolve() if workdir else deck.parent
    check_ranks(nprocs, oversubscribe)
    exe = driver or find_driver()
    cmd = [*mpi_launcher(nprocs, oversubscribe), str(exe), "-in", str(deck), "-log", log]
    for name, value in (variables or {}).items():
        cmd += ["-var", str(name), str(value)]
    cmd += list(extra_args)
    stdout_file = cwd / (Path(log).stem + ".stdout")
    try:
        with open(stdout_file, "w", encoding="utf-8") as out:
            proc = subprocess.run(
                cmd,
                cwd=cwd,
                stdout=out,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                timeout=timeout,
                check=False,
            )
    except subprocess.TimeoutExpired as exc:
        raise EngineError(
            f"deck {deck}: LIGGGHTS run exceeded {timeout} s; see {stdout_file}"
        ) from exc
    text = stdout_file.read_text(encoding="utf-8", errors="replace")
    errors = liggghts_errors(text)
    if proc.returncode != 0 or errors:
        logpath = cwd / log
        if not errors and logpath.is_file():
            errors = liggghts_errors(logpath.read_text(encoding="utf-8", errors="replace"))
        detail = "; ".join(errors) if errors else " | ".join(text.strip().splitlines()[-5:])
        raise EngineError(
            f"deck {deck}: LIGGGHTS failed (exit {proc.returncode}): {detail}; see {stdout_file}"
        )
    return RunResult(command=cmd, workdir=cwd, stdout=text, stdout_file=stdout_file, log=cwd / log)
