"""Keep the frames nearest to chosen times (for charge maps and Fig. 17-style plots)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from tribodem.analysis.base import AnalysisBase, RunData, SphereFrame

__all__ = ["ChargeSnapshots"]


class ChargeSnapshots(AnalysisBase):
    """The frame nearest each requested time, kept whole (bounded: one frame per time).

    Parameters
    ----------
    run : RunData
    times : sequence of float
        Requested times t [s] since the charge start.

    Results
    -------
    requested : (k,) float
    frames : list of SphereFrame or None
        Nearest frame to each requested time (None if the run has no frame).
    """

    def __init__(self, run: RunData, times: Sequence[float]) -> None:
        super().__init__(run)
        self.times = np.asarray(list(times), dtype=np.float64)
        if self.times.ndim != 1 or not np.all(np.isfinite(self.times)):
            raise ValueError(f"times must be finite numbers, got {list(times)!r}")

    def _prepare(self) -> None:
        self._best: list[SphereFrame | None] = [None] * self.times.size

    def _single_frame(self, f: SphereFrame) -> None:
        for k, t in enumerate(self.times):
            cur = self._best[k]
            if cur is None or abs(f.time - t) < abs(cur.time - t):
                self._best[k] = f

    def _conclude(self) -> None:
        self.results.requested = self.times
        self.results.frames = list(self._best)
