"""The SLURM job script ``job.slurm`` of a run directory: ``mpirun liggghts-tribo``."""

from __future__ import annotations

import math
import shlex
from pathlib import Path

from tribodem.case.resolve import ResolvedCase
from tribodem.deck.cost import estimate_seconds
from tribodem.deck.render import DECK_NAME

__all__ = ["slurm_script", "slurm_time"]


def slurm_time(seconds: float) -> str:
    """``HH:MM:SS`` of ``seconds`` rounded up to whole minutes (at least 10 minutes)."""
    minutes = max(10, math.ceil(seconds / 60.0))
    return f"{minutes // 60:02d}:{minutes % 60:02d}:00"


def slurm_script(res: ResolvedCase, run_dir: Path, nprocs: int = 4) -> str:
    """Job script that runs the deck in ``run_dir`` on ``nprocs`` MPI ranks.

    The time limit is twice :func:`tribodem.deck.cost.estimate_seconds` plus 30 min.
    The driver is ``$TRIBODEM_DRIVER`` or ``liggghts-tribo`` on the PATH.
    """
    limit = slurm_time(2.0 * estimate_seconds(res, nprocs) + 1800.0)
    name = "tribodem-" + "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in res.case.name)
    rd = shlex.quote(str(run_dir))
    return f"""#!/bin/bash
#SBATCH --job-name={name}
#SBATCH --ntasks={nprocs}
#SBATCH --cpus-per-task=1
#SBATCH --time={limit}
#SBATCH --output=slurm-%j.out
# tribodem run {res.case.name}: {res.natoms} primary spheres, {res.rotate_steps} rotation steps
# of {res.timestep:.4g} s. Submit with `sbatch job.slurm` (from any directory).
# To resume after a time-out, run `tribodem simulate {rd} --resume --np {nprocs}` in a job.
set -euo pipefail
cd {rd}
DRIVER="${{TRIBODEM_DRIVER:-liggghts-tribo}}"
mpirun -np "${{SLURM_NTASKS:-{nprocs}}}" "$DRIVER" -in {DECK_NAME} -log log.liggghts > log.stdout
"""
