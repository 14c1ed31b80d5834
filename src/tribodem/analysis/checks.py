"""What is missing or wrong in a run's outputs, counted for ``tribodem analyse`` to report.

- **Dumps**: a dump is written every ``dump_steps`` (``run.json``) from the charge start;
  a gap in the steps of the frames read means ceil(Δ / dump_steps) − 1 dumps are missing
  (:func:`tribodem.analysis.dump.step_gaps`; without ``dump_steps`` the median spacing of
  the frames is the interval). Frames with NaN or infinite values are skipped by
  :meth:`tribodem.analysis.base.RunData.frames` and counted here (they are present, not
  missing). Both are reported by a warning naming the files.
- **Thermo rows** (``thermo_steps``): damaged rows are reported by
  :func:`tribodem.analysis.thermo.read_thermo`; rows missing from the step sequence after
  the charge start (a log overwritten in place loses rows without a damaged line) are
  counted here with a warning: ``wall_charge`` is interpolated across such a gap.
- **Overshoots**: the fix counts transfers with gain g > 1 (``f_tribo[6]``, run.json
  ``thermo_columns.overshoots``; docs/fix_tribocharge.md). A transfer with g > 1 moves the
  charge past its equilibrium: the run is not the model's and its fit is not ok. With
  ``charge.gain_cap`` G ≤ 1 the applied gain is at most G, so counted transfers did not
  overshoot; with G > 1 (or no cap) every counted transfer did.

None of these is an error: the analysis goes on with the data that are sound and says what
was left out (``fit.json``: ``dumps_missing``, ``dump_frames_nonfinite``,
``thermo_rows_damaged``, ``thermo_rows_missing``, ``overshoots``, ``max_gain``,
``data_problems``). More than 5 % damaged thermo rows is an error of ``read_thermo``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tribodem.analysis.base import RunData
from tribodem.analysis.dump import step_from_name, step_gaps
from tribodem.run_layout import STATUS_COMPLETE

__all__ = ["RunChecks", "check_run", "overshoot_reason"]

SHOWN = 3
"""Gaps or frames listed by name in one warning (then '+N more')."""


@dataclass
class RunChecks:
    """Counts of :func:`check_run` and one line per problem (for warnings and fit.json)."""

    counts: dict[str, Any] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)
    overshoot: str = ""
    """Why the fit is not ok because transfers overshot ('' if they did not)."""


def _int(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else None


def _more(items: Sequence[str]) -> str:
    extra = f", +{len(items) - SHOWN} more" if len(items) > SHOWN else ""
    return ", ".join(items[:SHOWN]) + extra


def _end_step(run: RunData) -> int | None:
    """The last step of a finished run (run.json ``end_step`` with ``status``
    :data:`~tribodem.run_layout.STATUS_COMPLETE`; an older reference run's ``done`` is read
    as it by :func:`~tribodem.run_layout.load_run_json`), else None."""
    raw = run.manifest.raw
    return _int(raw.get("end_step")) if raw.get("status") == STATUS_COMPLETE else None


def _dump_checks(run: RunData, steps: np.ndarray, out: RunChecks) -> None:
    bad = run.nonfinite_frames
    out.counts["dump_frames_nonfinite"] = len(bad)
    if bad:
        where = [f"{src} (step {st}, {n} atom rows)" for src, st, n in bad]
        out.problems.append(
            f"{len(bad)} dump frame(s) with NaN or infinite values left out of the analysis "
            f"(the run blew up or the files are damaged): {_more(where)}"
        )
    seen = np.unique(np.concatenate([np.asarray(steps, np.int64), [b[1] for b in bad]]))
    interval = _int(run.manifest.raw.get("dump_steps"))
    if interval is None and seen.size > 2:
        interval = int(np.median(np.diff(seen)))
    end = _end_step(run)
    gaps = step_gaps(seen, interval or 0, end)
    out.counts["dumps_missing"] = sum(n for *_, n in gaps)
    if not gaps:
        return
    by_step = {s: p for p in run.paths if (s := step_from_name(p)) is not None}

    def name(step: int) -> str:
        p = by_step.get(step)
        if p is not None:
            return Path(p).name
        return f"the end of the run (step {step})" if step == end else f"step {step}"

    spans = [f"{n} between {name(a)} and {name(b)}" for a, b, n in gaps]
    folder = Path(run.paths[0]).parent
    out.problems.append(
        f"{folder}: {out.counts['dumps_missing']} dump(s) missing (one every {interval} "
        f"steps expected): {_more(spans)}; the time series and maps skip those instants"
    )


def _thermo_checks(run: RunData, out: RunChecks) -> None:
    log = run.thermo
    if log is None:
        return
    out.counts["thermo_rows_damaged"] = len(log.damaged)
    interval = _int(run.manifest.raw.get("thermo_steps"))
    series = run.thermo_series("particle_charge") or run.thermo_series("wall_charge")
    if interval is None or series is None:
        return
    gaps = step_gaps(series[0], interval, _end_step(run))
    out.counts["thermo_rows_missing"] = sum(n for *_, n in gaps)
    if gaps:
        spans = [f"{n} between steps {a} and {b}" for a, b, n in gaps]
        out.problems.append(
            f"{log.path}: {out.counts['thermo_rows_missing']} thermo row(s) missing after "
            f"the charge start (one every {interval} steps expected): {_more(spans)}; "
            "wall_charge is interpolated across them"
        )


def overshoot_reason(count: int, max_gain: float | None, gain_cap: float, column: str) -> str:
    """Why a run whose fix counted ``count`` transfers with g > 1 is not ok ('' if none
    overshot: no count, or ``charge.gain_cap`` ≤ 1 applied)."""
    if count <= 0 or 0 < gain_cap <= 1:
        return ""
    g = f", largest g = {max_gain:.3g}" if max_gain is not None else ""
    return (
        f"{count} charge transfers overshot the equilibrium (gain g > 1{g}; fix counter "
        f"{column}): the charging is not the model's; lower charge.k_s or set "
        "charge.gain_cap = 1"
    )


def _overshoot_checks(run: RunData, out: RunChecks) -> None:
    over = run.thermo_series("overshoots")
    if over is None or not over[1].size or not np.isfinite(over[1]).any():
        return
    count = int(np.nanmax(over[1]))
    gains = run.thermo_series("max_gain")
    max_gain = (
        float(np.nanmax(gains[1]))
        if gains is not None and gains[1].size and np.isfinite(gains[1]).any()
        else None
    )
    cap = run.manifest.section("charge").get("gain_cap") or 0.0
    out.counts["overshoots"] = count
    out.counts["max_gain"] = max_gain
    column = run.manifest.thermo_columns.get("overshoots", "overshoots")
    out.overshoot = overshoot_reason(count, max_gain, float(cap), column)


def check_run(run: RunData, steps: np.ndarray) -> RunChecks:
    """Count what is missing or wrong in ``run`` (the module docstring), after its frames
    were read; ``steps`` are the steps of the frames the analysis used."""
    out = RunChecks()
    _dump_checks(run, steps, out)
    _thermo_checks(run, out)
    _overshoot_checks(run, out)
    return out
