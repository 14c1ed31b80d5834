"""Write a run directory: deck, particle templates, drum STL, resolved case, run.json, SLURM.

Layout (shared contract): ``run.json``, ``case.toml``, ``in.tribodem``, ``drum.stl`` (and
with separate end caps the deck's two wall meshes ``drum_wall.stl``, ``drum_caps.stl``),
``particles/<kind>.spheres`` (one ``x y z r`` line per primary sphere, centre-of-mass
frame) and ``particles/<kind>.stl`` (the polyhedron), ``job.slurm``, and the empty
``post/`` and ``restart/`` the run fills. ``run.json["written"]`` names the files the run
owns; a run is rendered into a temporary folder and swapped in whole, and ``--force``
replaces only the files the run wrote (the rule: :mod:`tribodem.deck.runfiles`).
"""

from __future__ import annotations

import datetime as _dt
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tribodem import __version__
from tribodem.case.resolve import ResolvedCase
from tribodem.case.to_toml import case_to_toml
from tribodem.deck.render import deck_context, render_deck
from tribodem.deck.runfiles import GENERATED, publish_run, run_dir_owned, written_record
from tribodem.deck.slurm import slurm_script
from tribodem.errors import CaseError
from tribodem.mesh.io import write_ascii_stl
from tribodem.run_layout import (
    CASE_FILE,
    DECK_NAME,
    DRUM_CAPS_STL,
    DRUM_STL,
    DRUM_WALL_STL,
    DUMP_GLOB,
    LOG_NAME,
    MANIFEST,
    PARTICLES_DIR,
    POST_DIR,
    RESTART_DIR,
    SLURM_SCRIPT,
    STATUS_RENDERED,
    VTK_DIR,
    RunJson,
    load_run_json,
    particle_stl,
    save_run_json,
    spheres_file,
    update_run_json,
    wall_meshes,
)
from tribodem.tribo_columns import dump_column_map, thermo_column_map

__all__ = [
    "GENERATED",
    "LOG_NAME",
    "MANIFEST",
    "check_run_dir",
    "manifest",
    "read_manifest",
    "rerender_command",
    "update_manifest",
    "write_run_dir",
]


def _spheres_text(res_kind) -> str:
    g, k = res_kind.geometry, res_kind.kind
    lines = [
        f"# tribodem primary spheres of kind {k.name}: x y z r [m], centre-of-mass frame",
        f"# {g.nspheres} spheres, polyhedron V_p = {g.descriptors.volume!r} m^3, "
        f"A_p = {g.descriptors.area!r} m^2",
    ]
    lines += [" ".join(repr(float(v)) for v in row) for row in g.spheres]
    return "\n".join(lines) + "\n"


def manifest(res: ResolvedCase) -> RunJson:
    """The ``run.json`` content of a freshly rendered run (before any simulation)."""
    c = res.case
    ptypes = {}
    for k in res.kinds:
        d = k.geometry.descriptors
        ptypes[str(k.atom_type)] = {
            "name": k.kind.name,
            "shape": k.kind.shape,
            "count": k.kind.count,
            "nspheres": k.geometry.nspheres,
            "area": d.area,
            "volume": d.volume,
            "mass": k.mass,
            "d32": d.d32,
            "sphericity": d.sphericity,
            "d_max": d.d_max,
            "dv": d.dv,
            "a_sp": k.geometry.a_sp,
            "work_function": k.kind.work_function,
            "density": k.kind.density,
            "youngs_modulus": k.kind.youngs_modulus,
            "poisson_ratio": k.kind.poisson_ratio,
            "r_min": k.geometry.r_min,
            "spheres_file": spheres_file(k.kind.name),
            "inertia": k.inertia.tolist(),
        }
    return {
        "case_name": c.name,
        "engine": "liggghts",
        "status": STATUS_RENDERED,
        "tribodem_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "source": c.source,
        "overrides": list(c.overrides),
        "description": c.description,
        "deck": DECK_NAME,
        "dump_glob": DUMP_GLOB,
        "log": LOG_NAME,
        "timestep": res.timestep,
        "rayleigh_time": res.rayleigh_time,
        "timestep_limit": res.timestep_limit,
        "stiffness_scale": c.run.stiffness_scale,
        "duration": c.run.duration,
        "rotate_steps": res.rotate_steps,
        "dump_steps": res.dump_steps,
        "restart_steps": res.restart_steps,
        "thermo_steps": res.thermo_steps,
        "settle_velocity": c.run.settle_velocity,
        "fill_ratio": res.fill_ratio,
        "natoms": res.natoms,
        "thermo_columns": thermo_column_map(renewal=c.charge.rolling_renewal > 0),
        "dump_columns": dump_column_map(),
        "particle_types": ptypes,
        "drum": {
            "diameter": c.drum.diameter,
            "length": c.drum.length,
            "triangles": c.drum.triangles,
            "rpm": c.drum.rpm,
            "omega": c.drum.omega,
            "work_function": c.drum.work_function,
            "youngs_modulus": c.drum.youngs_modulus,
            "poisson_ratio": c.drum.poisson_ratio,
            "volume": res.drum_mesh.volume,
            "atom_type": c.drum_type,
            # the deck's wall meshes (docs/model.md#corners-of-a-mesh): "separate" (cylinder
            # and end caps, two meshes) or "merged" (one), as resolved from [drum] end_caps;
            # meshes: mesh ID -> STL file in the order of `meshes` (mesh charge f_tribo[8+m])
            "end_caps": "separate" if c.separate_caps else "merged",
            "meshes": dict(wall_meshes(c.separate_caps)),
        },
        "charge": {
            "k_s": c.charge.k_s,
            "gap_wall": c.charge.gap_wall,
            "gap_particle": c.charge.gap_particle,
            "image_factor": c.charge.image_factor,
            "stiffness_correction": c.area_correction,
            "gain_cap": c.charge.gain_cap,
            "rolling_renewal": c.charge.rolling_renewal,
            "law": c.charge.law,
            "area_share": c.charge.area_share,
            "fresh_travel": c.charge.fresh_travel,
            "contact_radius": c.charge.contact_radius,
            "wall_travel": c.charge.wall_travel,
        },
    }


def read_manifest(run_dir: str | Path) -> RunJson:
    """``run_dir/run.json`` (:func:`tribodem.run_layout.load_run_json`; CaseError if it is
    missing, not JSON or has a field of the wrong type)."""
    return load_run_json(
        run_dir, fix=f"render the run first with `tribodem deck CASE -o {run_dir}`"
    )


def rerender_command(run_dir: str | Path, info: Mapping[str, Any] | None = None) -> str:
    """The ``tribodem deck ... --force`` command that renders ``run_dir`` again.

    It repeats the case file and the ``--set`` overrides of ``run.json``, and adds
    ``--force-timestep`` when the run's timestep is above its stable limit without the
    override (runs rendered before ``--force`` stopped implying it), and ``--force-gain``
    when ``run.json`` says the run was rendered with it (``force_gain``). Falls back to
    ``CASE`` when the manifest does not name the case file.
    """
    import shlex

    if info is None:
        try:
            info = read_manifest(run_dir)
        except CaseError:
            info = {}
    assert info is not None
    overrides = [str(o) for o in info.get("overrides") or []]
    words = ["tribodem", "deck", str(info.get("source") or "CASE"), "-o", str(run_dir), "--force"]
    for o in overrides:
        words += ["--set", o]
    dt, limit = info.get("timestep"), info.get("timestep_limit")
    forced = any(o.replace(" ", "").lower() == "run.force_timestep=true" for o in overrides)
    if isinstance(dt, (int, float)) and isinstance(limit, (int, float)) and dt > limit:
        if not forced:
            words.append("--force-timestep")
    if info.get("force_gain"):  # rendered with --force-gain (a predicted gain above 2)
        words.append("--force-gain")
    return " ".join(shlex.quote(w) for w in words)


def update_manifest(run_dir: str | Path, **changes: Any) -> RunJson:
    """Merge ``changes`` into ``run.json`` (written atomically); return the new content."""
    return update_run_json(
        run_dir, fix=f"render the run first with `tribodem deck CASE -o {run_dir}`", **changes
    )


def check_run_dir(run_dir: str | Path, force: bool) -> list[str]:
    """Refuse ``run_dir`` unless a run may be rendered there; return the files ``force``
    replaces (relative paths; ``[]`` for a new or empty folder).

    Raises
    ------
    OutputError
        A bad path, a run without ``force``, or a folder that is not empty and not a
        tribodem run (see :func:`tribodem.deck.runfiles.run_dir_owned`).
    """
    return run_dir_owned(run_dir, force)


def _render(res: ResolvedCase, out: Path, final: Path, nprocs: int) -> None:
    """Write every file of the run into the empty folder ``out``; ``final`` is where the
    run will live (named in ``job.slurm``); ``run.json`` last, with the files written."""
    for sub in (POST_DIR, RESTART_DIR, PARTICLES_DIR):
        (out / sub).mkdir()
    if res.case.run.vtk:
        (out / VTK_DIR).mkdir()
    spheres_files = []
    for k in res.kinds:
        rel = spheres_file(k.kind.name)
        (out / rel).write_text(_spheres_text(k))
        write_ascii_stl(k.geometry.mesh, out / particle_stl(k.kind.name), name=k.kind.name)
        spheres_files.append(rel)
    write_ascii_stl(res.drum_mesh.mesh, out / DRUM_STL)
    if res.case.separate_caps:  # the deck's two wall meshes; drum.stl stays the whole drum
        write_ascii_stl(res.drum_mesh.wall(), out / DRUM_WALL_STL, name="drum_wall")
        write_ascii_stl(res.drum_mesh.caps(), out / DRUM_CAPS_STL, name="drum_caps")
    (out / CASE_FILE).write_text(
        case_to_toml(
            res.case, header=f"tribodem {__version__}: resolved case (every key, defaults included)"
        )
    )
    (out / DECK_NAME).write_text(render_deck(deck_context(res, spheres_files, log_file=LOG_NAME)))
    (out / SLURM_SCRIPT).write_text(slurm_script(res, final.resolve(), nprocs=nprocs))
    files = [p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()]
    data = manifest(res)
    data["written"] = written_record([*files, MANIFEST])
    save_run_json(out, data)


def write_run_dir(
    res: ResolvedCase, run_dir: str | Path, force: bool = False, nprocs: int = 4
) -> Path:
    """Write every input of a run into ``run_dir``; return the deck's path.

    The run is rendered into a temporary folder and swapped in only when complete; on
    any failure ``run_dir`` is left as it was (:mod:`tribodem.deck.runfiles`).

    Parameters
    ----------
    res : ResolvedCase
    run_dir : path
        Created with its parents if missing; an existing empty folder is filled.
    force : bool
        Replace the run tribodem rendered in ``run_dir``: only the files its ``run.json``
        says the run wrote are removed, every other file is kept.
    nprocs : int
        MPI ranks the SLURM script asks for.

    Raises
    ------
    OutputError
        If ``run_dir`` is a bad path, holds a run and ``force`` is false, or is a folder
        that is not empty and not a tribodem run.
    """
    run_dir = Path(run_dir)
    owned = check_run_dir(run_dir, force)
    final = Path(os.path.abspath(run_dir))
    publish_run(run_dir, owned, lambda out: _render(res, out, final, nprocs))
    return run_dir / DECK_NAME
