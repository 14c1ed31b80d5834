"""Reference-engine outputs in LIGGGHTS' formats, so one analysis reads both engines.

- ``post/dump.<step>.txt``: ``dump custom`` text, one file per dumped step, columns
  ``id mol type x y z vx vy vz radius f_tribo[1] f_tribo[2] f_tribo[3]`` (atom ids
  consecutive within a body, in template order; ``mol`` = body id);
- ``log.liggghts``: thermo blocks (a ``Step ...`` header, numeric rows, a ``Loop time``
  line) as LIGGGHTS prints them.
"""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

import numpy as np

from tribodem.refdem.engine import Simulation
from tribodem.run_layout import DUMP_COLUMNS

__all__ = ["DUMP_COLUMNS", "ThermoLog", "write_dump"]


def write_dump(sim: Simulation, path: str | Path, box: np.ndarray) -> None:
    """Write the current state as one ``dump custom`` frame.

    ``box`` (3, 2) are the box bounds [m] printed in ``ITEM: BOX BOUNDS ff ff ff``.
    """
    n = sim.nspheres
    v = sim.sphere_velocities()
    tr = sim.tracker
    q = tr.q if tr is not None else np.zeros(n)
    nw = tr.n_wall if tr is not None else np.zeros(n)
    npair = tr.n_pair if tr is not None else np.zeros(n)
    ints = np.column_stack([np.arange(1, n + 1), sim.body + 1, sim.atom_type])
    floats = np.column_stack([sim.x, v, sim.radius, q, nw, npair])
    lines = [
        f"{a} {b} {c} " + " ".join(f"{x:.10g}" for x in row)
        for (a, b, c), row in zip(ints.tolist(), floats.tolist(), strict=True)
    ]
    head = [
        "ITEM: TIMESTEP",
        str(sim.step_count),
        "ITEM: NUMBER OF ATOMS",
        str(n),
        "ITEM: BOX BOUNDS ff ff ff",
    ] + [f"{lo:.10g} {hi:.10g}" for lo, hi in box]
    head.append("ITEM: ATOMS " + " ".join(DUMP_COLUMNS))
    Path(path).write_text("\n".join(head + lines) + "\n")


class ThermoLog:
    """Writes thermo blocks to a LIGGGHTS-style log file."""

    def __init__(self, fh: TextIO) -> None:
        self.fh = fh
        self._rows = 0
        self._start = 0

    def line(self, text: str) -> None:
        self.fh.write(text + "\n")
        self.fh.flush()

    def begin(self, columns: list[str], step: int) -> None:
        """Start a run block (``Step`` header)."""
        self.line("Setting up run ...")
        self.line(" ".join(columns))
        self._rows, self._start = 0, step

    def row(self, values: list[float]) -> None:
        step = int(values[0])
        rest = " ".join(f"{v:.10g}" for v in values[1:])
        self.line(f"{step:d} {rest}")
        self._rows += 1

    def end(self, seconds: float, step: int, natoms: int) -> None:
        self.line(
            f"Loop time of {seconds:.6g} on 1 procs for {step - self._start} steps "
            f"with {natoms} atoms"
        )
        self.line("")
