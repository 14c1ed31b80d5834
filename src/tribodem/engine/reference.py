"""The reference engine: run a rendered run directory with the pure-numpy DEM of
:mod:`tribodem.refdem` (:class:`ReferenceEngine`, ``--engine reference``; the interface is
:mod:`tribodem.engine.interface`).

Reads ``case.toml`` of the run directory (written by ``tribodem deck``), follows the
deck's two phases, and writes what the LIGGGHTS engine writes:

1. settle with the drum at rest until the largest sphere speed is below
   ``run.settle_velocity`` (checked every ``settle_check_steps`` after
   ``settle_min_time``; gives up at ``settle_max_time``);
2. rotate at the case's rpm (``drum.motion``: the mesh turns, as the deck's ``fix
   move/mesh``, or stays put with the surface velocity of ``surface_ang_vel``) with the
   charge model on, for ``rotate_steps``.

Outputs: ``log.liggghts`` (thermo blocks; the rotation block has the deck's columns
``Step Time Atoms KinEng c_vmax f_tribo[1..6] v_tcharge``, with ``f_tribo[7..8]``, the
wall and pair renewals, before ``v_tcharge`` when ``[charge] rolling_renewal`` > 0; names
from :mod:`tribodem.tribo_columns`),
``post/dump.<step>.txt`` every ``dump_steps`` (absolute step multiples, plus the first
rotation step, as ``dump_modify first yes``, and the last; settling runs on to a multiple
of ``dump_steps``, so the charge starts on a dump step and every dump has a thermo row),
``charge_start.txt``, ``done.txt`` and
``run.json`` with ``engine = "reference"``, ``charge_start_step``, ``end_step`` and
``status`` :data:`~tribodem.run_layout.STATUS_COMPLETE` at the end (under the fresh-area
law also ``fresh_area_budget``: :meth:`tribodem.refdem.charging.ChargeTracker.fresh_area_budget`,
counters only). KinEng is the
bodies' kinetic energy (translational + rotational) [J]. The simulation box of the dumps is
the deck's (:func:`tribodem.deck.box.deck_box`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tribodem.deck.box import deck_box
from tribodem.engine.protocol import REFERENCE, EngineRun
from tribodem.errors import CaseError, UsageError
from tribodem.refdem.case_scene import scene_from_case, scene_from_dump
from tribodem.refdem.engine import Simulation
from tribodem.refdem.output import ThermoLog, write_dump
from tribodem.run_layout import (
    BED_DUMP,
    CASE_FILE,
    CHARGE_START_FILE,
    DONE_FILE,
    DUMP_GLOB,
    LOG_NAME,
    POST_DIR,
    STATUS_COMPLETE,
    STATUS_RUNNING,
    dump_file,
    load_run_json,
    update_run_json,
)
from tribodem.tribo_columns import (
    GLOBAL_INDEX,
    drum_thermo_fields,
    drum_thermo_keywords,
    log_header,
)

__all__ = ["SKIN_FACTOR", "ReferenceEngine", "ReferenceResult", "simulate_reference"]

SKIN_FACTOR = 0.25
"""Neighbour skin as a fraction of the smallest primary-sphere radius [-]: the lists are
checked every step, so the skin only trades rebuild frequency against candidate count
(the deck's LIGGGHTS skin, 0.5 r_max, made the reference ~1.5x slower in a rotating bed)."""


@dataclass(frozen=True)
class ReferenceResult:
    """Outcome of :func:`simulate_reference`."""

    run_dir: Path
    charge_start_step: int
    end_step: int
    wall_time: float
    sphere_steps_per_second: float


def _status(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _thermo_row(sim: Simulation, charging: bool, charge_start: int) -> list[float]:
    ke = sum(sim.kinetic_energy())
    row = [float(sim.step_count), sim.time, float(sim.nspheres), ke, sim.max_sphere_speed()]
    if charging and sim.tracker is not None:
        gv = sim.tracker.global_vector()  # f_tribo[k] is gv[k - 1]
        fields = drum_thermo_fields(renewal=sim.tracker.renewal > 0.0)
        row += [gv[GLOBAL_INDEX[name] - 1] for name in fields]
        row.append((sim.step_count - charge_start) * sim.dt)
    return row


def _first_rotation_frame(run: Path):
    """The frame of another run at its charge start (its settled bed): its full-precision
    ``post/bed.txt`` when it has one, else its charge-start dump (10 digits)."""
    from tribodem.analysis.dump import iter_dump_frames, sorted_dump_paths

    man = load_run_json(run, fix="pass --start-from a run directory tribodem rendered")
    if "charge_start_step" not in man:
        raise CaseError(
            f"--start-from {run}: run.json has no charge_start_step; the run has not settled yet"
        )
    start = int(man["charge_start_step"])
    bed = run / BED_DUMP
    if bed.is_file():  # the same instant at full precision
        frame = next(iter_dump_frames([bed]), None)
        if frame is not None and frame.step == start:
            return frame
    for frame in iter_dump_frames(sorted_dump_paths(run.glob(man.get("dump_glob", DUMP_GLOB)))):
        if frame.step == start:
            return frame
    raise CaseError(f"--start-from {run}: no dump at its charge start step {start}")


def simulate_reference(
    run_dir: str | Path,
    report: Callable[[str], None] | None = _status,
    report_every: float = 5.0,
    start_from: str | Path | None = None,
) -> ReferenceResult:
    """Run the case of ``run_dir`` with the reference engine; see the module docstring.

    With ``start_from`` (another run directory of the same case, e.g. a LIGGGHTS run)
    the settling phase is skipped: the bed of that run's charge-start dump is taken
    (poses and velocities fitted to its primary spheres, tangential histories zero)
    and the rotation starts at the same step number, so the two runs' dumps pair up.

    Raises
    ------
    CaseError
        If ``run_dir`` holds no rendered case.
    """
    from tribodem.case import load_case, resolve_case

    run_dir = Path(run_dir)
    case_file = run_dir / CASE_FILE
    if not case_file.is_file():
        raise CaseError(
            f"{run_dir}: no case.toml; render the run first with `tribodem deck CASE -o {run_dir}`"
        )
    res = resolve_case(load_case(case_file), check=False)
    c = res.case
    r_min = min(float(k.geometry.spheres[:, 3].min()) for k in res.kinds)
    if start_from is not None:
        frame = _first_rotation_frame(Path(start_from))
        sim = Simulation(scene_from_dump(res, frame), skin=SKIN_FACTOR * r_min, charging=False)
        sim.step_count, sim.time = frame.step, frame.step * sim.dt
    else:
        sim = Simulation(scene_from_case(res), skin=SKIN_FACTOR * r_min, charging=False)
    box = np.array(deck_box(res)).reshape(3, 2)
    update_run_json(run_dir, engine=REFERENCE, status=STATUS_RUNNING, nprocs=1)
    (run_dir / POST_DIR).mkdir(exist_ok=True)
    thermo, check = res.thermo_steps, res.settle_check_steps
    wall0 = time.monotonic()
    last_report = wall0

    with open(run_dir / LOG_NAME, "w", encoding="utf-8") as fh:
        log = ThermoLog(fh)
        log.line(f"tribodem reference DEM (pure numpy), case {c.name}, units si")
        if start_from is not None:
            log.line(f"tribodem: bed taken from {start_from} at step {sim.step_count}")
        log.begin(["Step", "Time", "Atoms", "KinEng", "c_vmax"], sim.step_count)
        log.row(_thermo_row(sim, False, 0))
        t_phase = time.monotonic()
        while start_from is None:
            for _ in range(max(1, check // thermo)):
                sim.step(thermo)
                log.row(_thermo_row(sim, False, 0))
            vmax = sim.max_sphere_speed()
            log.line(f"tribodem settle: time {sim.time!r} s, largest speed {vmax!r} m/s")
            if report and time.monotonic() - last_report > report_every:
                report(f"settling: t = {sim.time:.4g} s, largest speed {vmax:.3g} m/s")
                last_report = time.monotonic()
            if sim.time >= res.settle_min_time and vmax < c.run.settle_velocity:
                break
            if sim.time > c.run.settle_max_time:
                log.line(
                    f"WARNING: tribodem: not settled after {c.run.settle_max_time!r} s "
                    f"(largest speed {vmax!r} m/s); rotating anyway"
                )
                break
        if start_from is None:  # settle on to a dump step, as the deck: one instant per row
            for _ in range(-sim.step_count % res.dump_steps // thermo):
                sim.step(thermo)
                log.row(_thermo_row(sim, False, 0))
        log.end(time.monotonic() - t_phase, sim.step_count, sim.nspheres)

        start = sim.step_count
        (run_dir / CHARGE_START_FILE).write_text(f"{start}\n")
        update_run_json(run_dir, charge_start_step=start)
        log.line(f"tribodem: settled; charge starts at step {start}")
        for mesh in range(sim.walls.n):  # every wall mesh: the drum, and its caps if separate
            sim.set_wall_rotation(c.drum.omega, mesh)
        sim.start_charging()
        end = start + res.rotate_steps
        log.line(f"tribodem: rotating from step {start} to {end} ({c.run.duration!r} s)")
        renewal = sim.tracker is not None and sim.tracker.renewal > 0.0
        log.begin(log_header(drum_thermo_keywords(renewal)), start)  # the deck's columns
        log.row(_thermo_row(sim, True, start))
        write_dump(sim, run_dir / dump_file(start), box)
        t_phase = time.monotonic()
        cpu_phase = time.process_time()
        dump = res.dump_steps
        while sim.step_count < end:
            s = sim.step_count
            nxt = min(end, (s // thermo + 1) * thermo, (s // dump + 1) * dump)
            sim.step(nxt - s)
            s = sim.step_count
            if s % thermo == 0 or s == end:
                log.row(_thermo_row(sim, True, start))
            if s % dump == 0 or s == end:
                write_dump(sim, run_dir / dump_file(s), box)
            if report and time.monotonic() - last_report > report_every:
                frac = (s - start) / max(1, end - start)
                rate = (s - start) / max(1e-9, time.monotonic() - t_phase)
                report(
                    f"rotating: {(s - start) * sim.dt:.4g} of {c.run.duration:.4g} s "
                    f"({100 * frac:4.1f} %), {rate:,.0f} steps/s"
                )
                last_report = time.monotonic()
        rot_time = time.monotonic() - t_phase
        rot_cpu = time.process_time() - cpu_phase
        log.end(rot_time, sim.step_count, sim.nspheres)
        log.line(f"tribodem: done at step {end}")
    (run_dir / DONE_FILE).write_text(f"{end}\n")
    wall = time.monotonic() - wall0
    rate = sim.nspheres * (end - start) / rot_time if rot_time > 0 else float("nan")
    tr = sim.tracker  # fresh-area law: where the fresh area and charge came from (counters)
    budget: dict[str, Any] = {}
    if tr is not None and tr.law == "fresh_area":
        budget["fresh_area_budget"] = tr.fresh_area_budget()
    update_run_json(
        run_dir,
        status=STATUS_COMPLETE,
        end_step=end,
        **budget,
        reference={
            "wall_time": wall,
            "sphere_steps_per_second": rate,
            "rotation_seconds": rot_time,
            "rotation_cpu_seconds": rot_cpu,
            "rotation_steps": end - start,
            "pair_rebuilds": sim.rebuilds,
            "wall_rebuilds": sim.wall_rebuilds,
        },
    )
    return ReferenceResult(
        run_dir=run_dir,
        charge_start_step=start,
        end_step=end,
        wall_time=wall,
        sphere_steps_per_second=rate,
    )


class ReferenceEngine:
    """``--engine reference``: :func:`simulate_reference` behind
    :class:`tribodem.engine.interface.Engine` (one core; ``--np`` only shapes the deck)."""

    name = REFERENCE

    def check_ranks(self, nprocs: int, oversubscribe: bool = False) -> str | None:
        """None: the reference engine runs on one core whatever ``--np`` says (the rendered
        deck keeps its ``--np`` grid for a LIGGGHTS run of the same directory)."""
        return None

    def run(
        self,
        run_dir: str | Path,
        nprocs: int = 1,
        resume: bool = False,
        oversubscribe: bool = False,
        progress: bool = True,
    ) -> EngineRun:
        """:func:`simulate_reference` from the start, progress lines on stderr.

        Raises
        ------
        UsageError
            ``resume``: the reference engine writes no restart files.
        """
        if resume:
            raise UsageError(
                f"{run_dir}: the reference engine cannot resume (it writes no restart files); "
                "run it again from the start"
            )
        res = simulate_reference(run_dir, report=_status if progress else None)
        return EngineRun(
            run_dir=str(run_dir),
            engine=self.name,
            charge_start_step=res.charge_start_step,
            end_step=res.end_step,
            wall_time=res.wall_time,
            nprocs=1,
        )

    def summary(self, result: EngineRun) -> str:
        """``simulated RUN with the reference engine: charge from step K to E, W s wall
        time``."""
        return (
            f"simulated {result.run_dir} with the reference engine: charge from step "
            f"{result.charge_start_step} to {result.end_step}, {result.wall_time:.1f} s "
            "wall time"
        )
