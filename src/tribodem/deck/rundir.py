"""Write a run directory: deck, particle templates, drum STL, resolved case, run.json, SLURM.

Layout (shared contract): ``run.json``, ``case.toml``, ``in.tribodem``, ``drum.stl``,
``particles/<kind>.spheres`` (one ``x y z r`` line per primary sphere, centre-of-mass
frame) and ``particles/<kind>.stl`` (the polyhedron), ``job.slurm``, and the empty
``post/`` and ``restart/`` the run fills.
"""

from __future__ import annotations

import datetime as _dt
import json
import shutil
from pathlib import Path
from typing import Any

from tribodem import __version__
from tribodem.case.resolve import ResolvedCase
from tribodem.case.to_toml import case_to_toml
from tribodem.deck.render import DECK_NAME, DRUM_STL, deck_context, render_deck
from tribodem.deck.slurm import slurm_script
from tribodem.errors import CaseError
from tribodem.mesh.drum import write_ascii_stl

__all__ = [
    "LOG_NAME",
    "MANIFEST",
    "RUN_OUTPUTS",
    "check_run_dir",
    "manifest",
    "read_manifest",
    "rerender_command",
    "update_manifest",
    "write_run_dir",
]

MANIFEST = "run.json"
LOG_NAME = "log.liggghts"
RUN_OUTPUTS = (
    "post",
    "restart",
    "analysis",
    LOG_NAME,
    "log.stdout",
    "charge_start.txt",
    "done.txt",
)
"""What a run writes into its directory (removed by ``--force`` before re-rendering)."""
_RENDERED = (MANIFEST, "case.toml", DECK_NAME, DRUM_STL, "particles", "job.slurm")


def _spheres_text(res_kind) -> str:
    g, k = res_kind.geometry, res_kind.kind
    lines = [
        f"# tribodem primary spheres of kind {k.name}: x y z r [m], centre-of-mass frame",
        f"# {g.nspheres} spheres, polyhedron V_p = {g.descriptors.volume!r} m^3, "
        f"A_p = {g.descriptors.area!r} m^2",
    ]
    lines += [" ".join(repr(float(v)) for v in row) for row in g.spheres]
    return "\n".join(lines) + "\n"


def manifest(res: ResolvedCase) -> dict[str, Any]:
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
            "spheres_file": f"particles/{k.kind.name}.spheres",
            "inertia": k.inertia.tolist(),
        }
    return {
        "case_name": c.name,
        "engine": "liggghts",
        "status": "rendered",
        "tribodem_version": __version__,
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "source": c.source,
        "overrides": list(c.overrides),
        "description": c.description,
        "deck": DECK_NAME,
        "dump_glob": "post/dump.*.txt",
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
        "thermo_columns": {
            "time": "time",
            "wall_charge": "f_tribo[1]",
            "particle_charge": "f_tribo[2]",
            "wall_collisions": "f_tribo[3]",
            "pair_collisions": "f_tribo[4]",
            "max_gain": "f_tribo[5]",
            "overshoots": "f_tribo[6]",
            "charge_time": "v_tcharge",
            "max_speed": "c_vmax",
        },
        "dump_columns": {
            "charge": "f_tribo[1]",
            "wall_collisions": "f_tribo[2]",
            "pair_collisions": "f_tribo[3]",
        },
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
        },
        "charge": {
            "k_s": c.charge.k_s,
            "gap_wall": c.charge.gap_wall,
            "gap_particle": c.charge.gap_particle,
            "image_factor": c.charge.image_factor,
            "stiffness_correction": c.area_correction,
            "gain_cap": c.charge.gain_cap,
            "rolling_renewal": c.charge.rolling_renewal,
        },
    }


def read_manifest(run_dir: str | Path) -> dict[str, Any]:
    """``run_dir/run.json`` as a dict (CaseError if missing or not JSON)."""
    path = Path(run_dir) / MANIFEST
    if not path.is_file():
        raise CaseError(
            f"{run_dir}: no {MANIFEST}; render the run first with `tribodem deck CASE -o {run_dir}`"
        )
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise CaseError(
            f"{path}: not valid JSON ({exc}); re-render it with `tribodem deck CASE -o "
            f"{run_dir} --force`"
        ) from None


def rerender_command(run_dir: str | Path, info: dict[str, Any] | None = None) -> str:
    """The ``tribodem deck ... --force`` command that renders ``run_dir`` again.

    It repeats the case file and the ``--set`` overrides of ``run.json``, and adds
    ``--force-timestep`` when the run's timestep is above its stable limit without the
    override (runs rendered before ``--force`` stopped implying it). Falls back to
    ``CASE`` when the manifest does not name the case file.
    """
    import shlex

    if info is None:
        try:
            info = read_manifest(run_dir)
        except CaseError:
            info = {}
    overrides = [str(o) for o in info.get("overrides") or []]
    words = ["tribodem", "deck", str(info.get("source") or "CASE"), "-o", str(run_dir), "--force"]
    for o in overrides:
        words += ["--set", o]
    dt, limit = info.get("timestep"), info.get("timestep_limit")
    forced = any(o.replace(" ", "").lower() == "run.force_timestep=true" for o in overrides)
    if isinstance(dt, (int, float)) and isinstance(limit, (int, float)) and dt > limit:
        if not forced:
            words.append("--force-timestep")
    return " ".join(shlex.quote(w) for w in words)


def update_manifest(run_dir: str | Path, **changes: Any) -> dict[str, Any]:
    """Merge ``changes`` into ``run.json`` (written atomically); return the new content."""
    data = read_manifest(run_dir)
    data.update(changes)
    path = Path(run_dir) / MANIFEST
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    tmp.replace(path)
    return data


def check_run_dir(run_dir: str | Path, force: bool) -> list[str]:
    """Refuse ``run_dir`` if it holds a run (unless ``force``); return what it holds.

    Raises
    ------
    CaseError
        If the directory holds a run and ``force`` is false, or is a file.
    """
    run_dir = Path(run_dir)
    if run_dir.exists() and not run_dir.is_dir():
        raise CaseError(f"-o {run_dir}: exists and is not a directory; choose another path")
    existing = [n for n in _RENDERED + RUN_OUTPUTS if (run_dir / n).exists()]
    if existing and not force:
        raise CaseError(
            f"-o {run_dir}: already holds a run ({', '.join(existing[:4])}); "
            "pass --force to replace it, or choose another directory"
        )
    return existing


def _prepare_dir(run_dir: Path, force: bool) -> None:
    existing = check_run_dir(run_dir, force)
    for name in existing:
        p = run_dir / name
        if p.is_dir():
            shutil.rmtree(p)
        else:
            p.unlink()


def write_run_dir(
    res: ResolvedCase, run_dir: str | Path, force: bool = False, nprocs: int = 4
) -> Path:
    """Write every input of a run into ``run_dir``; return the deck's path.

    Parameters
    ----------
    res : ResolvedCase
    run_dir : path
        Created with its parents if missing.
    force : bool
        Replace an existing run (its outputs are deleted).
    nprocs : int
        MPI ranks the SLURM script asks for.

    Raises
    ------
    CaseError
        If ``run_dir`` already holds a run and ``force`` is false.
    """
    run_dir = Path(run_dir)
    _prepare_dir(run_dir, force)
    for sub in ("post", "restart", "particles"):
        (run_dir / sub).mkdir(parents=True, exist_ok=True)
    if res.case.run.vtk:
        (run_dir / "post" / "vtk").mkdir(exist_ok=True)
    spheres_files = []
    for k in res.kinds:
        rel = f"particles/{k.kind.name}.spheres"
        (run_dir / rel).write_text(_spheres_text(k))
        write_ascii_stl(
            k.geometry.mesh, run_dir / "particles" / f"{k.kind.name}.stl", name=k.kind.name
        )
        spheres_files.append(rel)
    write_ascii_stl(res.drum_mesh.mesh, run_dir / DRUM_STL)
    (run_dir / "case.toml").write_text(
        case_to_toml(
            res.case, header=f"tribodem {__version__}: resolved case (every key, defaults included)"
        )
    )
    deck = run_dir / DECK_NAME
    deck.write_text(render_deck(deck_context(res, spheres_files, log_file=LOG_NAME)))
    (run_dir / "job.slurm").write_text(slurm_script(res, run_dir.resolve(), nprocs=nprocs))
    (run_dir / MANIFEST).write_text(json.dumps(manifest(res), indent=2) + "\n")
    return deck
