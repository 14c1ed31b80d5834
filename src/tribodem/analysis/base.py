"""Run directory access and the analysis-class protocol (after MDAnalysis ``AnalysisBase``).

An analysis validates its inputs in ``__init__``; ``run()`` walks the dump frames,
calling ``_prepare()``, ``_single_frame(frame)`` and ``_conclude()``, stores outputs in
``self.results`` and returns ``self``. :func:`run_analyses` feeds several analyses from
one pass over the dump, which is what the CLI does (dumps are large).
"""

from __future__ import annotations

import sys
import time
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Self, TextIO

import numpy as np

from tribodem.analysis.dump import DumpFrame, DumpWarning, iter_dump_frames
from tribodem.analysis.manifest import RunManifest, load_manifest
from tribodem.analysis.reductions import particle_labels, primary_index
from tribodem.analysis.thermo import ThermoLog, read_thermo
from tribodem.errors import DumpError

__all__ = ["AnalysisBase", "Results", "RunData", "SphereFrame", "run_analyses"]


class Results(dict):
    """Dict of results with attribute access (``results.tau``)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name: str, value: Any) -> None:
        self[name] = value


@dataclass(frozen=True)
class SphereFrame:
    """Primary-sphere arrays of one frame, in SI units, shared by all analyses.

    Attributes
    ----------
    step : int
    time : float
        t = (step − charge_start_step) · timestep [s].
    ids, labels, index, types : (n,) int64
        Atom id, particle label (mol, or −id for a lone sphere), primary-sphere index
        (rank of id within the particle), atom type.
    x, y, z : (n,) float
        Sphere centres [m].
    q : (n,) float
        Sphere charges [C].
    source : str
        File and line of the frame, for messages.
    """

    step: int
    time: float
    ids: np.ndarray
    labels: np.ndarray
    index: np.ndarray
    types: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    q: np.ndarray
    source: str

    @classmethod
    def from_dump(cls, frame: DumpFrame, manifest: RunManifest) -> SphereFrame:
        """Extract the arrays the analyses need from a dump frame."""
        ids = frame.ints("id")
        labels = particle_labels(ids, frame.ints("mol") if frame.has("mol") else None)
        return cls(
            step=frame.step,
            time=float(manifest.time(frame.step)),
            ids=ids,
            labels=labels,
            index=primary_index(ids, labels),
            types=frame.ints("type"),
            x=frame["x"],
            y=frame["y"],
            z=frame["z"],
            q=frame[manifest.dump_columns["charge"]],
            source=f"{frame.source} line {frame.line}",
        )


class RunData:
    """A run directory opened for analysis: manifest, dump files and thermo log.

    Parameters
    ----------
    run_dir : path
        Directory holding ``run.json`` (see the run directory contract).

    Raises
    ------
    CaseError
        Bad or missing ``run.json``.
    DumpError
        No dump file matches ``dump_glob``.
    """

    def __init__(self, run_dir: str | Path) -> None:
        self.manifest = load_manifest(run_dir)
        self.run_dir = self.manifest.run_dir
        self.paths = self.manifest.dump_paths()
        self.nonfinite_frames: list[tuple[str, int, int]] = []
        """Frames :meth:`frames` skipped for NaN/inf values: (``file line N``, step, rows)."""
        if not self.paths:
            raise DumpError(
                f"{self.run_dir}: no dump file matches dump_glob "
                f"{self.manifest.dump_glob!r} (run.json); has the run dumped yet?"
            )

    @cached_property
    def thermo(self) -> ThermoLog | None:
        """The parsed log, or None (with a warning) if the log file is missing."""
        path = self.run_dir / self.manifest.log
        if not path.is_file():
            warnings.warn(
                f"{path}: no LIGGGHTS log; wall charge will be NaN", DumpWarning, stacklevel=2
            )
            return None
        return read_thermo(path)

    def thermo_at(self, key: str, steps: np.ndarray) -> np.ndarray:
        """Thermo column ``thermo_columns[key]`` linearly interpolated to ``steps``.

        NaN outside the logged steps, or (with a warning) when the log or column is missing.
        """
        steps = np.asarray(steps, dtype=np.float64)
        log = self.thermo
        name = self.manifest.thermo_columns.get(key, key)
        if log is None or not steps.size:
            return np.full(steps.shape, np.nan)
        if not log.has(name):
            warnings.warn(
                f"{log.path}: no thermo column {name!r} for {key}; it will be NaN",
                DumpWarning,
                stacklevel=2,
            )
            return np.full(steps.shape, np.nan)
        st, val = log.series(name)
        out = np.interp(steps, st.astype(np.float64), val)
        out[(steps < st[0]) | (steps > st[-1])] = np.nan
        return out

    def thermo_series(self, key: str) -> tuple[np.ndarray, np.ndarray] | None:
        """``(steps, values)`` of thermo column ``thermo_columns[key]`` from the charge start
        on, or None when the log or column is missing."""
        log = self.thermo
        name = self.manifest.thermo_columns.get(key, key)
        if log is None or not log.has(name):
            return None
        st, val = log.series(name)
        keep = st >= self.manifest.charge_start_step
        return st[keep], val[keep]

    def frames(self, progress: TextIO | None = None) -> Iterator[SphereFrame]:
        """Sphere frames from the charge start on, in step order, without repeated steps.

        A frame with NaN or infinite values in the columns read is skipped and listed in
        :attr:`nonfinite_frames` as (``file line N``, step, bad rows), for the caller to
        report (a blown-up run; its maps would be blank and its sums NaN).
        """
        prog = _Progress(progress, len(self.paths))
        last = None
        self.nonfinite_frames = []
        cols = ["id", "type", "x", "y", "z", self.manifest.dump_columns["charge"]]
        for frame in iter_dump_frames(self.paths, columns=cols, optional=["mol"]):
            prog.tick(frame)
            if frame.step < self.manifest.charge_start_step or (
                last is not None and frame.step <= last
            ):
                continue
            bad = frame.nonfinite_rows
            if bad:
                self.nonfinite_frames.append((f"{frame.source} line {frame.line}", frame.step, bad))
                continue
            last = frame.step
            yield SphereFrame.from_dump(frame, self.manifest)
        prog.done()


class _Progress:
    """Prints 'frame i/N' to a stream at most twice a second."""

    def __init__(self, stream: TextIO | None, nfiles: int) -> None:
        self.stream, self.nfiles, self.n = stream, nfiles, 0
        self.files: set[str] = set()
        self.t0 = self.last = time.monotonic()

    def tick(self, frame: DumpFrame) -> None:
        self.n += 1
        self.files.add(frame.source)
        now = time.monotonic()
        if self.stream is not None and now - self.last > 0.5:
            self.last = now
            of = f" (file {len(self.files)}/{self.nfiles})" if self.nfiles > 1 else ""
            print(
                f"\r  frame {self.n}, step {frame.step}{of}", end="", file=self.stream, flush=True
            )

    def done(self) -> None:
        if self.stream is not None:
            dt = time.monotonic() - self.t0
            print(f"\r  {self.n} frames read in {dt:.1f} s" + " " * 20, file=self.stream)


class AnalysisBase:
    """Base of the analysis classes: subclasses define the three hooks."""

    def __init__(self, run: RunData) -> None:
        if not isinstance(run, RunData):
            raise TypeError(f"expected a RunData, got {type(run).__name__}")
        self._run = run
        self.results = Results()

    def _prepare(self) -> None:
        """Set up per-frame accumulators."""

    def _single_frame(self, frame: SphereFrame) -> None:
        raise NotImplementedError

    def _conclude(self) -> None:
        """Turn accumulators into ``self.results``."""

    def run(self, progress: TextIO | None = None) -> Self:
        """Walk all frames of the run; return ``self``."""
        run_analyses(self._run, [self], progress)
        return self


def run_analyses(
    run: RunData, analyses: Sequence[AnalysisBase], progress: TextIO | None = None
) -> None:
    """Run several analyses on ``run`` in one pass over its dump files."""
    for a in analyses:
        if a._run is not run:
            raise ValueError("all analyses must be built on the same RunData")
        a._prepare()
    for frame in run.frames(progress):
        for a in analyses:
            a._single_frame(frame)
    for a in analyses:
        a._conclude()


def default_progress() -> TextIO | None:
    """stderr when it is a terminal, else None."""
    return sys.stderr if sys.stderr.isatty() else None
