"""The ``run.json`` manifest of a run directory, as the analysis needs it.

The file is read by :func:`tribodem.run_layout.load_run_json` (the one reader; the keys:
:class:`tribodem.run_layout.RunJson`); this module checks what the analysis needs:
``dump_glob``, ``log``, ``timestep`` [s], ``charge_start_step``, ``thermo_columns``,
``dump_columns`` and ``particle_types`` (atom type -> ``area`` A_p [m²], ``mass`` [kg],
``nspheres`` ...). Analysis time is t = (step − charge_start_step) · timestep [s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tribodem.errors import CaseError
from tribodem.run_layout import (
    DEFAULT_DUMP_COLUMNS,
    DEFAULT_THERMO_COLUMNS,
    DUMP_GLOB,
    LOG_NAME,
    MANIFEST,
    load_run_json,
)

__all__ = ["ParticleType", "RunManifest", "load_manifest"]


@dataclass(frozen=True)
class ParticleType:
    """One particle type of ``run.json`` ``particle_types`` (SI units)."""

    atom_type: int
    name: str
    area: float
    """Surface area A_p of one particle [m²]."""
    mass: float
    """Mass of one particle [kg]."""
    nspheres: int
    raw: dict[str, Any]
    """The whole entry (``d32``, ``sphericity``, ``work_function`` ... when present)."""

    def get(self, key: str, default: float = math.nan) -> float:
        """A numeric field of the entry, or ``default``."""
        value = self.raw.get(key, default)
        return float(value) if isinstance(value, (int, float)) else default


@dataclass(frozen=True)
class RunManifest:
    """Validated view of ``RUN/run.json``."""

    run_dir: Path
    raw: dict[str, Any]
    case_name: str
    dump_glob: str
    log: str
    timestep: float
    charge_start_step: int
    thermo_columns: dict[str, str]
    dump_columns: dict[str, str]
    particle_types: dict[int, ParticleType]

    def time(self, step: np.ndarray | int) -> np.ndarray | float:
        """Analysis time t = (step − charge_start_step) · timestep [s]."""
        return (np.asarray(step, dtype=np.float64) - self.charge_start_step) * self.timestep

    def dump_paths(self) -> list[Path]:
        """Dump files matching ``dump_glob``, sorted by step number."""
        from tribodem.analysis.dump import sorted_dump_paths

        return sorted_dump_paths(self.run_dir.glob(self.dump_glob))

    def section(self, name: str) -> dict[str, Any]:
        """A sub-dictionary such as ``drum`` or ``charge`` (empty if absent)."""
        value = self.raw.get(name, {})
        return value if isinstance(value, dict) else {}


def _need(obj: dict[str, Any], key: str, where: str, kind: type | tuple[type, ...]) -> Any:
    if key not in obj:
        raise CaseError(f"{where}: missing key {key!r}; regenerate run.json with tribodem run")
    value = obj[key]
    if not isinstance(value, kind) or isinstance(value, bool):
        raise CaseError(
            f"{where}: {key!r} = {value!r} has the wrong type; "
            f"expected {getattr(kind, '__name__', kind)}"
        )
    return value


def load_manifest(run_dir: str | Path) -> RunManifest:
    """Load and validate ``run_dir/run.json``.

    Raises
    ------
    CaseError
        If the file is missing, not JSON, or lacks a key the analysis needs.
    """
    run_dir = Path(run_dir)
    path = run_dir / MANIFEST
    raw: dict[str, Any] = dict(
        load_run_json(run_dir, fix="point tribodem at a run directory, or render it again")
    )
    where = str(path)
    timestep = float(_need(raw, "timestep", where, (int, float)))
    if "charge_start_step" not in raw:
        raise CaseError(
            f"{where}: no 'charge_start_step' yet; the run has not reached the "
            "charge phase (tribodem simulate records it when rotation starts)"
        )
    charge_start = _need(raw, "charge_start_step", where, int)
    if not timestep > 0:
        raise CaseError(f"{where}: 'timestep' = {timestep} must be > 0 s")
    ptypes_raw = _need(raw, "particle_types", where, dict)
    if not ptypes_raw:
        raise CaseError(f"{where}: 'particle_types' is empty; it must describe each atom type")
    ptypes = {}
    for key, entry in ptypes_raw.items():
        w = f"{where} particle_types[{key!r}]"
        try:
            atom_type = int(key)
        except ValueError:
            raise CaseError(f"{w}: key must be an atom type number") from None
        if not isinstance(entry, dict):
            raise CaseError(f"{w}: must be an object")
        area = float(_need(entry, "area", w, (int, float)))
        mass = float(_need(entry, "mass", w, (int, float)))
        if not (area > 0 and mass > 0):
            raise CaseError(f"{w}: area = {area} m², mass = {mass} kg must both be > 0")
        nsph = int(entry.get("nspheres", 1))
        ptypes[atom_type] = ParticleType(
            atom_type, str(entry.get("name", key)), area, mass, nsph, entry
        )
    return RunManifest(
        run_dir=run_dir,
        raw=raw,
        case_name=str(raw.get("case_name", run_dir.name)),
        dump_glob=str(raw.get("dump_glob", DUMP_GLOB)),
        log=str(raw.get("log", LOG_NAME)),
        timestep=timestep,
        charge_start_step=int(charge_start),
        thermo_columns={**DEFAULT_THERMO_COLUMNS, **raw.get("thermo_columns", {})},
        dump_columns={**DEFAULT_DUMP_COLUMNS, **raw.get("dump_columns", {})},
        particle_types=ptypes,
    )
