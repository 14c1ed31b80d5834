"""The SLURM job script ``job.slurm`` of a run directory: ``mpirun liggghts-tribo``."""

from __future__ import annotations

import math
import shlex
import sys
from pathlib import Path

from tribodem.case.resolve import ResolvedCase
from tribodem.deck.cost import estimate
from tribodem.errors import EngineError
from tribodem.plugin import find_driver
from tribodem.run_layout import DECK_NAME

__all__ = ["slurm_script", "slurm_time"]


def slurm_time(seconds: float) -> str:
    """``HH:MM:SS`` of ``seconds`` rounded up to whole minutes (at least 10 minutes)."""
    minutes = max(10, math.ceil(seconds / 60.0))
    return f"{minutes // 60:02d}:{minutes % 60:02d}:00"


def render_time_driver() -> Path | None:
    """The driver :func:`tribodem.plugin.find_driver` finds now (absolute), or None."""
    try:
        return find_driver().resolve()
    except EngineError:
        return None


def slurm_script(
    res: ResolvedCase, run_dir: Path, nprocs: int = 4, driver: Path | None = None
) -> str:
    """Job script that runs the deck in ``run_dir`` on ``nprocs`` MPI ranks.

    The time limit is twice the wall time of :func:`tribodem.deck.cost.estimate` plus 30 min,
    the memory per CPU 1.5 × its memory per rank plus 100 MB; a comment names the processor
    grid the deck takes at ``nprocs`` ranks (``run.processors``, :mod:`tribodem.deck.grid`).
    The driver is ``$TRIBODEM_DRIVER`` if set in the job, else ``driver`` (default: the
    absolute path :func:`render_time_driver` finds when the deck is rendered), else, when
    that is missing at job time, what ``python -m tribodem build-plugin --where`` (the
    Python that rendered the deck) finds; the job stops with a message when none exists.
    """
    if driver is None:
        driver = render_time_driver()
    found = shlex.quote(str(driver)) if driver is not None else "''"
    lookup = f"{shlex.quote(sys.executable)} -m tribodem build-plugin --where"
    cost = estimate(res, nprocs)
    limit = slurm_time(2.0 * cost.wall_seconds + 1800.0)
    mem_mb = math.ceil(1.5 * cost.memory_per_rank / 1e6 + 100)
    grid = res.case.run.processors if res.case.run.processors != "auto" else cost.grid
    per_rank = f"{cost.atoms_per_rank:,.0f}"
    name = "tribodem-" + "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in res.case.name)
    rd = shlex.quote(str(run_dir))
    return f"""#!/bin/bash
#SBATCH --job-name={name}
#SBATCH --ntasks={nprocs}
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu={mem_mb}M
#SBATCH --time={limit}
#SBATCH --output=slurm-%j.out
# tribodem run {res.case.name}: {res.natoms} primary spheres, {res.rotate_steps} rotation steps
# of {res.timestep:.4g} s. Submit with `sbatch job.slurm` (from any directory).
# Processor grid at {nprocs} ranks: {grid} (run.processors = "{res.case.run.processors}",
# {per_rank} spheres per rank, modelled efficiency {cost.grid_efficiency:.2f}: docs/scaling.md);
# with "auto" the deck takes the grid of mpirun's rank count: another --ntasks needs no new deck.
# To resume after a time-out, run `tribodem simulate {rd} --resume --np {nprocs}` in a job.
set -euo pipefail
cd {rd}
RENDERED_DRIVER={found}  # found when the deck was rendered; $TRIBODEM_DRIVER overrides
DRIVER="${{TRIBODEM_DRIVER:-$RENDERED_DRIVER}}"
if [ ! -x "$DRIVER" ]; then
  if ! DRIVER="$({lookup})"; then
    echo "job.slurm: no liggghts-tribo driver; build it with 'tribodem build-plugin'" >&2
    exit 1
  fi
fi
mpirun -np "${{SLURM_NTASKS:-{nprocs}}}" "$DRIVER" -in {DECK_NAME} -log log.liggghts > log.stdout
"""
