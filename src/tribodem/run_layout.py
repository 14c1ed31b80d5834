"""The run directory's schema, in one place: its file names, ``run.json`` and its columns.

A run directory (docs/architecture.md) holds what ``tribodem deck`` renders
(:data:`MANIFEST`, :data:`CASE_FILE`, :data:`DECK_NAME`, :data:`DRUM_STL`,
:data:`SLURM_SCRIPT`, ``particles/<kind>.spheres`` and ``particles/<kind>.stl``), what a
run writes (:data:`LOG_NAME`, :data:`STDOUT_NAME`, :data:`CHARGE_START_FILE`,
:data:`DONE_FILE`, ``post/dump.<step>.txt`` with :data:`DUMP_COLUMNS`, :data:`BED_DUMP`,
``post/vtk/``, ``restart/``) and what ``tribodem analyse`` writes (``analysis/``, the names
of :data:`ANALYSIS_FILES`). ``templates/drum.j2`` writes the same names (a test checks it).
Which of these files a run owns (``run.json["written"]``) is the rule of
:mod:`tribodem.deck.runfiles`; the ``f_tribo`` column names are :mod:`tribodem.tribo_columns`.

``run.json`` is a JSON object (:class:`RunJson`, every key optional on reading: older runs
and synthetic ones lack some) read only by :func:`load_run_json` and written only by
:func:`save_run_json` (:func:`update_run_json` merges changes). Both check the type of
every known field and raise :class:`RunJsonError`, a one-line message naming the file and
the field. Unknown keys are kept as they are.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, TypedDict

from tribodem.errors import CaseError
from tribodem.tribo_columns import dump_column_map, dump_columns, global_column

__all__ = [
    "ANALYSIS_DIR",
    "ANALYSIS_FILES",
    "BED_COLUMNS",
    "BED_DUMP",
    "CAPS_MESH",
    "CASE_FILE",
    "CHARGE_START_FILE",
    "DECK_NAME",
    "DEFAULT_DUMP_COLUMNS",
    "DEFAULT_THERMO_COLUMNS",
    "DONE_FILE",
    "DRUM_CAPS_STL",
    "DRUM_MESH",
    "DRUM_STL",
    "DRUM_WALL_STL",
    "DUMP_COLUMNS",
    "DUMP_GLOB",
    "FIT_FILE",
    "LOG_NAME",
    "MANIFEST",
    "PARTICLES_DIR",
    "PERIODIC_RESTART_GLOB",
    "POINT_STATUSES",
    "POST_DIR",
    "RESTART_DIR",
    "RUN_STATUSES",
    "SETTLED_RESTART",
    "SLURM_SCRIPT",
    "STATUS_ANALYSED",
    "STATUS_COMPLETE",
    "STATUS_FAILED",
    "STATUS_INTERRUPTED",
    "STATUS_MISSING",
    "STATUS_RENDERED",
    "STATUS_RUNNING",
    "STDOUT_NAME",
    "VTK_DIR",
    "VTK_GLOB",
    "RunJson",
    "RunJsonError",
    "dump_file",
    "load_run_json",
    "particle_stl",
    "save_run_json",
    "spheres_file",
    "update_run_json",
    "wall_meshes",
]

# --- file names (relative to the run directory, "/"-separated) ---------------------------

MANIFEST = "run.json"
"""The run's manifest (:class:`RunJson`)."""
CASE_FILE = "case.toml"
"""The resolved case, every key written (what the reference engine reads)."""
DECK_NAME = "in.tribodem"
"""The rendered LIGGGHTS deck."""
DRUM_STL = "drum.stl"
"""The whole drum, cylinder and end caps (ASCII STL): the deck's one wall mesh under
``[drum] end_caps = "merged"``; with separate caps kept for viewing."""
DRUM_WALL_STL = "drum_wall.stl"
"""The drum's cylinder alone (ASCII STL), the deck's mesh :data:`DRUM_MESH` under separate
end caps (docs/model.md#corners-of-a-mesh)."""
DRUM_CAPS_STL = "drum_caps.stl"
"""Both end caps of the drum (ASCII STL), the deck's mesh :data:`CAPS_MESH` under separate
end caps."""
DRUM_MESH = "drum"
"""The ``fix mesh/surface`` ID of the drum wall: the whole drum (merged) or its cylinder."""
CAPS_MESH = "caps"
"""The ``fix mesh/surface`` ID of the end caps under separate end caps."""
SLURM_SCRIPT = "job.slurm"
"""The SLURM batch script."""
LOG_NAME = "log.liggghts"
"""The thermo log (LIGGGHTS' ``-log``; the reference engine writes the same format)."""
STDOUT_NAME = "log.stdout"
"""LIGGGHTS' standard output, as ``tribodem simulate`` tees it."""
CHARGE_START_FILE = "charge_start.txt"
"""The step the charging starts at (one integer), written by the deck once settled."""
DONE_FILE = "done.txt"
"""The last step (one integer), written by the deck at its end."""
PARTICLES_DIR = "particles"
"""Particle templates: ``<kind>.spheres`` and ``<kind>.stl``."""
POST_DIR = "post"
"""Dumps."""
RESTART_DIR = "restart"
"""LIGGGHTS restart files."""
VTK_DIR = "post/vtk"
"""VTK dumps."""
ANALYSIS_DIR = "analysis"
"""What ``tribodem analyse`` writes (:data:`ANALYSIS_FILES`)."""
FIT_FILE = "analysis/fit.json"
"""The k_c fit ``tribodem analyse`` writes (one of :data:`ANALYSIS_FILES`)."""
DUMP_GLOB = "post/dump.*.txt"
"""The particle dumps (``run.json`` ``dump_glob`` of a rendered run)."""
VTK_GLOB = "post/vtk/particles_*.vtk"
"""The VTK dumps (``[run] vtk = true``)."""
SETTLED_RESTART = "restart/settled.restart"
"""The restart at the charge start."""
PERIODIC_RESTART_GLOB = "restart/tribodem.*.restart"
"""The periodic restarts, ``restart/tribodem.<step>.restart``."""
BED_DUMP = "post/bed.txt"
"""The settled bed at the charge start, every value at 17 significant digits (full double
precision): what ``tribodem run --engine reference`` takes over with ``start_from``."""
BED_COLUMNS = ("id", "mol", "type", "x", "y", "z", "vx", "vy", "vz", "radius")
"""Per-atom columns of :data:`BED_DUMP` (SI units)."""
DUMP_COLUMNS = (*BED_COLUMNS, *dump_columns())
"""Columns of ``post/dump.*.txt`` (``templates/drum.j2`` writes the same list). SI units;
the ``f_tribo`` columns are named in :mod:`tribodem.tribo_columns` (charge [C], wall and
pair collisions)."""
ANALYSIS_FILES = (
    "timeseries.csv",
    "polar_grid.csv",
    "polar_maps.csv",
    "radial_profile.csv",
    "charge_by_index.csv",
    "particle_charges.csv",
    "fit.json",
    "charge_maps.png",
    "sphere_maps.png",
    "charging.png",
    "tau.png",
    "primary_charge.png",
    "radial_profile.png",
)
"""What ``tribodem analyse`` writes into ``RUN/analysis/``."""
DEFAULT_THERMO_COLUMNS = {
    "time": "time",
    "wall_charge": global_column("wall_charge"),
    "particle_charge": global_column("particle_charge"),
}
"""Thermo columns of a ``run.json`` without ``thermo_columns``."""
DEFAULT_DUMP_COLUMNS = dump_column_map()
"""Dump columns of a ``run.json`` without ``dump_columns``."""


def dump_file(step: int) -> str:
    """The dump of step ``step``: ``post/dump.<step>.txt``."""
    return f"{POST_DIR}/dump.{int(step)}.txt"


def spheres_file(kind: str) -> str:
    """The primary spheres of particle kind ``kind``: ``particles/<kind>.spheres``."""
    return f"{PARTICLES_DIR}/{kind}.spheres"


def wall_meshes(separate_caps: bool) -> list[tuple[str, str]]:
    """The deck's wall meshes in the order of ``meshes`` (fix wall/gran, fix tribocharge:
    mesh m's charge is ``f_tribo[8 + m]``), each as (mesh ID, STL file of the run):
    ``[("drum", "drum.stl")]``, or with separate end caps ``[("drum", "drum_wall.stl"),
    ("caps", "drum_caps.stl")]`` (docs/model.md#corners-of-a-mesh)."""
    if separate_caps:
        return [(DRUM_MESH, DRUM_WALL_STL), (CAPS_MESH, DRUM_CAPS_STL)]
    return [(DRUM_MESH, DRUM_STL)]


def particle_stl(kind: str) -> str:
    """The polyhedron of particle kind ``kind``: ``particles/<kind>.stl``."""
    return f"{PARTICLES_DIR}/{kind}.stl"


# --- run.json ----------------------------------------------------------------------------

STATUS_RENDERED = "rendered"
"""``run.json`` ``status`` written by ``tribodem deck``: rendered, not started."""
STATUS_RUNNING = "running"
"""``run.json`` ``status`` while an engine runs it."""
STATUS_INTERRUPTED = "interrupted"
"""``run.json`` ``status`` of a run stopped by Ctrl-C or SIGTERM (``simulate --resume``)."""
STATUS_FAILED = "failed"
"""``run.json`` ``status`` of a run whose engine failed."""
STATUS_COMPLETE = "complete"
"""``run.json`` ``status`` of a run that reached the end of its deck (both engines)."""
RUN_STATUSES = (
    STATUS_RENDERED,
    STATUS_RUNNING,
    STATUS_INTERRUPTED,
    STATUS_FAILED,
    STATUS_COMPLETE,
)
"""Every ``run.json`` ``status`` tribodem writes, in the order a run goes through them."""
STATUS_ANALYSED = "analysed"
"""State of a complete run that ``tribodem analyse`` fitted (``analysis/fit.json``): a
sweep point's state (:func:`tribodem.sweep.point_status`), never written to ``run.json``."""
STATUS_MISSING = "missing"
"""State of a sweep point whose ``run.json`` is missing or unreadable."""
POINT_STATUSES = (*RUN_STATUSES, STATUS_ANALYSED, STATUS_MISSING)
"""Every state :func:`tribodem.sweep.point_status` reports."""
_OLD_STATUS = {"done": STATUS_COMPLETE}
"""Older ``status`` words, read as today's: the reference engine wrote ``done`` before
session 5."""


class RunJson(TypedDict, total=False):
    """The keys of ``run.json`` (SI units). ``tribodem deck`` writes all but the run's own
    (``charge_start_step``, ``end_step``, ``nprocs``, ``wall_time``, ``reference``,
    ``force_gain``); older runs may lack any."""

    case_name: str
    engine: str
    """``liggghts`` or ``reference``."""
    status: str
    """One of :data:`RUN_STATUSES`: ``rendered``, ``running``, ``interrupted``, ``failed``
    or ``complete`` (:data:`STATUS_COMPLETE`; an older reference run's ``done`` is read as
    it)."""
    tribodem_version: str
    created: str
    source: str | None
    overrides: list[str]
    description: str
    deck: str
    dump_glob: str
    log: str
    timestep: float
    rayleigh_time: float
    timestep_limit: float
    stiffness_scale: float
    duration: float
    rotate_steps: int
    dump_steps: int
    restart_steps: int
    thermo_steps: int
    settle_velocity: float
    fill_ratio: float
    natoms: int
    thermo_columns: dict[str, str]
    dump_columns: dict[str, str]
    particle_types: dict[str, dict[str, Any]]
    """Atom type (a decimal string) -> ``name``, ``area`` A_p [m²], ``mass`` [kg], ..."""
    drum: dict[str, Any]
    charge: dict[str, Any]
    written: dict[str, list[str]]
    """What the run owns (:mod:`tribodem.deck.runfiles`)."""
    charge_start_step: int
    end_step: int
    nprocs: int
    wall_time: float
    force_gain: bool
    reference: dict[str, Any]


_NUMBER = (int, float)
_KINDS: dict[str, tuple[tuple[type, ...], str]] = {
    **dict.fromkeys(
        (
            "case_name",
            "engine",
            "status",
            "tribodem_version",
            "created",
            "description",
            "deck",
            "dump_glob",
            "log",
        ),
        ((str,), "a string"),
    ),
    "source": ((str, type(None)), "a string or null"),
    "overrides": ((list,), "a list"),
    **dict.fromkeys(
        (
            "timestep",
            "rayleigh_time",
            "timestep_limit",
            "stiffness_scale",
            "duration",
            "settle_velocity",
            "fill_ratio",
            "wall_time",
        ),
        (_NUMBER, "a number"),
    ),
    **dict.fromkeys(
        (
            "rotate_steps",
            "dump_steps",
            "restart_steps",
            "thermo_steps",
            "natoms",
            "charge_start_step",
            "end_step",
            "nprocs",
        ),
        ((int,), "an integer"),
    ),
    **dict.fromkeys(
        (
            "thermo_columns",
            "dump_columns",
            "particle_types",
            "drum",
            "charge",
            "written",
            "reference",
        ),
        ((dict,), "an object"),
    ),
    "force_gain": ((bool,), "true or false"),
}
"""Known ``run.json`` field -> (accepted Python types, what the message calls them)."""


class RunJsonError(CaseError):
    """A missing, unreadable or damaged ``run.json``.

    ``path`` is the file, ``field`` the bad field (None when the file as a whole is at
    fault), ``reason`` one of ``missing``, ``json`` (not JSON or not text), ``object`` (JSON
    but not an object) or ``field``, and ``problem`` the message without file and fix.
    """

    def __init__(
        self, message: str, path: Path, field: str | None, reason: str, problem: str
    ) -> None:
        super().__init__(message)
        self.path = path
        self.field = field
        self.reason = reason
        self.problem = problem


def _error(path: Path, field: str | None, problem: str, fix: str) -> RunJsonError:
    where = f"{path}: field {field!r}" if field is not None else f"{path}:"
    reason = "object" if field is None else "field"
    return RunJsonError(f"{where} {problem}; {fix}", path, field, reason, problem)


def _check(data: object, path: Path, fix: str) -> RunJson:
    """``data`` if it is a ``run.json`` object whose known fields have their types."""
    if not isinstance(data, dict):
        raise _error(path, None, f"holds a JSON {type(data).__name__}, not an object", fix)
    for key, value in data.items():
        if key not in _KINDS:
            continue
        types, what = _KINDS[key]
        bad = not isinstance(value, types) or (isinstance(value, bool) and bool not in types)
        if bad:
            raise _error(path, key, f"= {value!r} must be {what}", fix)
    for key in ("thermo_columns", "dump_columns"):
        for name, column in data.get(key, {}).items():
            if not isinstance(column, str):
                raise _error(path, f"{key}.{name}", f"= {column!r} must be a string", fix)
    for atom_type, entry in data.get("particle_types", {}).items():
        if not isinstance(entry, dict):
            raise _error(path, f"particle_types.{atom_type}", "must be an object", fix)
    return data  # type: ignore[return-value]


_FIX = "render the run again (`tribodem deck CASE -o RUN --force`)"


def load_run_json(run_dir: str | Path, fix: str = _FIX) -> RunJson:
    """Read and check ``run_dir/run.json`` (the one reader).

    ``fix`` ends every message (what the user should do). Every key is optional here;
    callers that need a key check it with the message of their use. An older ``status``
    word is returned as today's (``done`` as :data:`STATUS_COMPLETE`).

    Raises
    ------
    RunJsonError
        The file is missing, not JSON (or not text), not a JSON object, or a known field
        has the wrong type: ``<path>: field 'timestep' = 'x' must be a number; <fix>``.
    """
    path = Path(run_dir) / MANIFEST
    if not path.is_file():
        raise RunJsonError(f"{run_dir}: no {MANIFEST}; {fix}", path, None, "missing", "missing")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:  # binary: not text
        problem = f"not valid JSON ({exc})"
        raise RunJsonError(f"{path}: {problem}; {fix}", path, None, "json", problem) from None
    checked = _check(data, path, fix)
    status = checked.get("status")
    if status is not None and status in _OLD_STATUS:
        checked["status"] = _OLD_STATUS[status]
    return checked


def save_run_json(run_dir: str | Path, data: RunJson | dict[str, Any]) -> Path:
    """Write ``data`` as ``run_dir/run.json`` (the one writer): checked as on reading,
    indented by 2, atomically (``run.json.tmp`` renamed over it); return the path.

    Raises
    ------
    RunJsonError
        If a known field has the wrong type (a bug of the caller: nothing is written).
    """
    path = Path(run_dir) / MANIFEST
    _check(data, path, "this is a tribodem bug: please report it")
    tmp = path.with_name(MANIFEST + ".tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


def update_run_json(run_dir: str | Path, fix: str = _FIX, **changes: Any) -> RunJson:
    """Merge ``changes`` into ``run_dir/run.json`` (read, update, written atomically);
    return the new content."""
    data = load_run_json(run_dir, fix)
    data.update(changes)  # type: ignore[typeddict-item]
    save_run_json(run_dir, data)
    return data
