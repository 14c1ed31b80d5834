"""Check a parsed case document against :data:`tribodem.case.schema.SCHEMA`.

Every problem gives one line naming the file, ``[table] key``, the value, what is
allowed and the fix; all problems of a file are reported together in one
:class:`~tribodem.errors.CaseError`. Checks that need the particle geometry (the
stable timestep, whether the particles fit the drum) are in
:mod:`tribodem.case.resolve`.
"""

from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import Any

from tribodem.case.model import Case, ChargeModel, Drum, ParticleKind, RunControl
from tribodem.case.schema import SCHEMA, TABLES, Field
from tribodem.errors import CaseError

__all__ = ["FALLBACK_PRESETS", "build_case", "known_presets", "parse_timestep", "suggest"]

FALLBACK_PRESETS = tuple(
    [f"pei2015-dmax-{r}" for r in ("I", "II", "III", "IV")]
    + [f"pei2015-dv-{r}" for r in ("I", "II", "III", "IV")]
    + ["sphere"]
)
"""Preset names of the shared contract, used when tribodem.mesh.shapes is not importable."""

_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_TIMESTEP_RE = re.compile(r"^\s*([0-9.eE+-]+)\s*(rayleigh|t_?r)\s*$", re.IGNORECASE)
_PROCESSORS_RE = re.compile(r"^\s*(auto|(?:[1-9][0-9]*|\*)(?:\s+(?:[1-9][0-9]*|\*)){2})\s*$")


def known_presets() -> tuple[str, ...]:
    """Shape preset names offered by :mod:`tribodem.mesh.shapes` (or the contract's list)."""
    try:
        from tribodem.mesh.shapes import PRESETS
    except ImportError:
        return FALLBACK_PRESETS
    return tuple(PRESETS)


def suggest(word: str, options: list[str] | tuple[str, ...]) -> str:
    """`` (did you mean 'x'?)`` for the nearest of ``options``, or ""."""
    near = difflib.get_close_matches(word, list(options), n=1, cutoff=0.5)
    return f" (did you mean {near[0]!r}?)" if near else ""


def parse_timestep(value: Any) -> tuple[float | None, float | None]:
    """Split a ``run.timestep`` value into (seconds, rayleigh fraction); ValueError if neither."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value), None
    if isinstance(value, str):
        m = _TIMESTEP_RE.match(value)
        if m:
            return None, float(m.group(1))
    raise ValueError(value)


class _Collector:
    """Accumulates problem lines for one file."""

    def __init__(self, source: str) -> None:
        self.source = source or "<case>"
        self.problems: list[str] = []

    def add(self, where: str, msg: str) -> None:
        self.problems.append(f"{self.source} {where}: {msg}")

    def raise_if_any(self) -> None:
        if self.problems:
            head = (
                f"{len(self.problems)} problems in the case:\n  " if len(self.problems) > 1 else ""
            )
            raise CaseError(head + "\n  ".join(self.problems))


def _fmt(value: Any) -> str:
    """A value as TOML writes it (strings quoted, booleans lower case)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


def _check_value(col: _Collector, where: str, key: str, value: Any, field: Field) -> Any:
    """Return the checked value (ints promoted to float), or None after recording a problem."""
    shown = f"{key} = {_fmt(value)}"
    if field.kind == "timestep":
        try:
            sec, frac = parse_timestep(value)
        except ValueError:
            col.add(where, f"{shown}: not a timestep; give {field.allowed()}")
            return None
        x = sec if sec is not None else frac
        if not (x is not None and x > 0):
            col.add(where, f"{shown}: must be > 0; give {field.allowed()}")
            return None
        if frac is not None and frac > 1.0:
            col.add(
                where,
                f"{shown}: a fraction of the Rayleigh time must be ≤ 1 "
                "(0.1-0.2 is usual); write e.g. '0.15 rayleigh'",
            )
            return None
        if sec is not None and sec > 1e-3:
            col.add(
                where,
                f"{shown}: {sec:g} s is far above any DEM timestep; write seconds "
                "(e.g. 6e-7) or a Rayleigh fraction as a string: '0.15 rayleigh'",
            )
            return None
        return value
    if field.kind == "bool":
        if not isinstance(value, bool):
            col.add(where, f"{shown}: must be true or false (no quotes)")
            return None
        return value
    if field.kind == "str":
        if not isinstance(value, str):
            col.add(where, f"{shown}: must be a string; put it in quotes")
            return None
        if field.choices and value not in field.choices:
            col.add(where, f"{shown}: must be {field.allowed()}{suggest(value, field.choices)}")
            return None
        return value
    # numbers
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = "remove the quotes" if isinstance(value, str) else f"write {field.allowed()}"
        col.add(where, f"{shown}: must be {field.allowed()}; {hint}")
        return None
    if field.kind == "int" and not isinstance(value, int):
        if float(value).is_integer():
            col.add(where, f"{shown}: must be an integer; write {int(value)}")
        else:
            col.add(where, f"{shown}: must be an integer; got a fraction")
        return None
    x = float(value)
    if x != x or x in (float("inf"), float("-inf")):
        col.add(where, f"{shown}: must be a finite number")
        return None
    bad_low = field.low is not None and (x <= field.low if field.low_open else x < field.low)
    bad_high = field.high is not None and x > field.high
    if bad_low or bad_high:
        col.add(where, f"{shown}: out of range; must be {field.allowed()}")
        return None
    if field.plausible is not None and not field.plausible[0] <= x <= field.plausible[1]:
        lo, hi = field.plausible
        hint = "check the units (SI)"
        if field.unit == "m" and lo <= x * 1e-3 <= hi:
            hint = f"this looks like millimetres; in metres it is {x * 1e-3:g}"
        elif field.unit == "Pa" and lo <= x * 1e9 <= hi:
            hint = f"this looks like GPa; in Pa it is {x * 1e9:g}"
        elif field.unit == "Pa" and lo <= x * 1e6 <= hi:
            hint = f"this looks like MPa; in Pa it is {x * 1e6:g}"
        elif field.unit == "kg/m³" and lo <= x * 1e3 <= hi:
            hint = f"this looks like g/cm³; in kg/m³ it is {x * 1e3:g}"
        col.add(
            where,
            f"{shown} {field.unit}: implausible, expected {lo:g} to {hi:g} {field.unit}; {hint}",
        )
        return None
    return x if field.kind == "float" else int(value)


def _check_table(col: _Collector, table: str, where: str, raw: Any) -> dict[str, Any]:
    """Checked values of one table with defaults filled in (missing on error)."""
    schema = SCHEMA[table]
    out: dict[str, Any] = {}
    if not isinstance(raw, dict):
        col.add(where, f"must be a table ([{table}]), got {_fmt(raw)}")
        return out
    for key, value in raw.items():
        if key not in schema:
            col.add(
                where,
                f"unknown key {key!r}{suggest(key, list(schema))}; known keys: {', '.join(schema)}",
            )
            continue
        checked = _check_value(col, where, key, value, schema[key])
        if checked is not None:
            out[key] = checked
    for key, field in schema.items():
        if key not in raw:
            if field.required:
                col.add(
                    where,
                    f"missing required key {key!r} ({field.doc}); add "
                    f"`{key} = ...` ({field.allowed()})",
                )
            else:
                out[key] = field.default
    return out


def _resolve_shape(col: _Collector, where: str, kind: dict[str, Any], base_dir: Path) -> None:
    shape = kind.get("shape")
    if shape is None:
        return
    probe = ParticleKind(**{**_dummy_kind(), "shape": shape})
    if probe.is_preset:
        presets = known_presets()
        if shape not in presets:
            col.add(
                where,
                f"shape = {shape!r}: not a preset{suggest(shape, presets)} nor a mesh "
                f"file (.stl/.obj/.ply/.off); presets: {', '.join(presets)}",
            )
        return
    path = Path(shape).expanduser()
    if not path.is_absolute():
        path = (base_dir / path).resolve()
    if not path.is_file():
        col.add(
            where,
            f"shape = {shape!r}: mesh file {path} does not exist; give a path "
            "relative to the case file or a preset name",
        )
        return
    kind["shape"] = str(path)


def _dummy_kind() -> dict[str, Any]:
    return {f: None for f in ParticleKind.__dataclass_fields__}


def _check_law(col: _Collector, charge_t: dict[str, Any]) -> None:
    """The fresh-area law's combinations (docs/model.md#fresh-area-law): it uses the impact
    correction while loading (and a from the force at the real modulus), and rolling
    renewal is a device of the collision law."""
    if charge_t.get("law") != "fresh_area":
        travel = charge_t.get("fresh_travel")
        if travel is not None and travel != "path":
            col.add(
                "[charge]",
                f'fresh_travel = "{travel}" with law = "{charge_t.get("law", "collision")}": the '
                'travel rule belongs to the fresh-area law; set law = "fresh_area" or leave '
                "fresh_travel out",
            )
        return
    renewal = charge_t.get("rolling_renewal")
    if renewal is not None and renewal > 0.0:
        col.add(
            "[charge]",
            f'law = "fresh_area" with rolling_renewal = {renewal:g}: renewal belongs to the '
            "collision law (the fresh area already counts rolling); set rolling_renewal = 0 "
            'or law = "collision"',
        )
    corr = charge_t.get("stiffness_correction")
    if corr is not None and corr != "impact":
        col.add(
            "[charge]",
            f'law = "fresh_area" with stiffness_correction = "{corr}": the law uses the impact '
            "correction while loading and a from the force at the real modulus; set "
            'stiffness_correction = "impact" (or leave it out)',
        )


def _check_contact_radius(col: _Collector, charge_t: dict[str, Any]) -> None:
    """``contact_radius = "particle"`` sizes the fresh-area law's contacts
    (docs/model.md#contact-radius-of-the-fresh-area-law); the collision law has none."""
    rule = charge_t.get("contact_radius")
    if rule == "particle" and charge_t.get("law", "collision") != "fresh_area":
        col.add(
            "[charge]",
            f'contact_radius = "particle" with law = "{charge_t.get("law", "collision")}": the '
            'contact radius belongs to the fresh-area law; set law = "fresh_area" or '
            'contact_radius = "sphere"',
        )


def _check_wall_travel(col: _Collector, charge_t: dict[str, Any]) -> None:
    """``wall_travel = "either"`` is a travel rule of the fresh-area law
    (docs/model.md#travel-over-the-wall); the collision law has no travel."""
    rule = charge_t.get("wall_travel")
    law = charge_t.get("law", "collision")
    if rule == "either" and law != "fresh_area":
        col.add(
            "[charge]",
            f'wall_travel = "either" with law = "{law}": the wall travel belongs to the '
            'fresh-area law; set law = "fresh_area" or wall_travel = "sphere"',
        )


def build_case(
    doc: dict[str, Any],
    source: str = "",
    base_dir: str | Path = ".",
    overrides: tuple[str, ...] = (),
) -> Case:
    """Validate a parsed case document and return the :class:`Case`.

    Parameters
    ----------
    doc : dict
        The TOML document (after overrides).
    source : str
        File name used in messages.
    base_dir : path
        Directory that relative mesh paths are relative to.
    overrides : tuple of str
        Overrides already applied, recorded on the case.

    Raises
    ------
    CaseError
        Listing every problem found, one per line.
    """
    col = _Collector(source)
    base = Path(base_dir)
    for table in doc:
        if table not in SCHEMA:
            col.add(
                f"[{table}]",
                f"unknown table{suggest(table, TABLES)}; known tables: "
                f"{', '.join(f'[{t}]' for t in TABLES)}",
            )
    if "case" not in doc:
        col.add("[case]", 'missing table; add [case] with at least name = "..."')
    if "particles" not in doc:
        col.add(
            "[particles]",
            "missing table; add [particles] (or [[particles]] per kind) with shape and count",
        )
    case_t = _check_table(col, "case", "[case]", doc.get("case", {}))
    if case_t.get("name") is not None and not _NAME_RE.match(case_t["name"]):
        col.add(
            "[case]",
            f"name = {case_t['name']!r}: use letters, digits, '-', '_' or '.' "
            "only (it names the run directory and the SLURM job)",
        )
        case_t.pop("name")
    raw_particles = doc.get("particles", [])
    if isinstance(raw_particles, dict):
        raw_particles = [raw_particles]
    kinds_raw: list[dict[str, Any]] = []
    many = len(raw_particles) > 1
    for i, raw in enumerate(raw_particles):
        where = f"[[particles]] #{i + 1}" if many else "[particles]"
        kind = _check_table(col, "particles", where, raw)
        _resolve_shape(col, where, kind, base)
        if "name" in kind and not kind["name"]:
            kind["name"] = f"p{i + 1}"
        elif kind.get("name") and not _NAME_RE.match(kind["name"]):
            col.add(
                where,
                f"name = {kind['name']!r}: use letters, digits, '-', '_' or '.' only "
                "(it names files in the run directory)",
            )
        kinds_raw.append(kind)
    names = [k.get("name") for k in kinds_raw]
    for name in {n for n in names if n and names.count(n) > 1}:
        col.add(
            "[[particles]]",
            f"name = {name!r} is used by more than one kind; give each a different name",
        )
    drum_t = _check_table(col, "drum", "[drum]", doc.get("drum", {}))
    charge_t = _check_table(col, "charge", "[charge]", doc.get("charge", {}))
    run_t = _check_table(col, "run", "[run]", doc.get("run", {}))
    _check_law(col, charge_t)
    _check_contact_radius(col, charge_t)
    _check_wall_travel(col, charge_t)
    if "processors" in run_t and not _PROCESSORS_RE.match(run_t["processors"]):
        col.add(
            "[run]",
            f'processors = {_fmt(run_t.pop("processors"))}: must be "auto" or three '
            'grid counts Px Py Pz (positive integers or *), e.g. "4 1 1" or "* * 1"',
        )
    if {"settle_min_time", "settle_max_time"} <= run_t.keys() and run_t["settle_min_time"] >= run_t[
        "settle_max_time"
    ]:
        col.add(
            "[run]",
            f"settle_min_time = {run_t['settle_min_time']} s must be below "
            f"settle_max_time = {run_t['settle_max_time']} s; raise settle_max_time",
        )
    if {"dump_interval", "duration"} <= run_t.keys() and run_t["dump_interval"] > run_t["duration"]:
        col.add(
            "[run]",
            f"dump_interval = {run_t['dump_interval']} s exceeds duration = "
            f"{run_t['duration']} s: no dump would be written; lower dump_interval",
        )
    col.raise_if_any()
    sec, frac = parse_timestep(run_t.pop("timestep"))
    return Case(
        name=case_t["name"],
        seed=case_t["seed"],
        description=case_t["description"],
        particles=tuple(ParticleKind(**k) for k in kinds_raw),
        drum=Drum(**drum_t),
        charge=ChargeModel(**charge_t),
        run=RunControl(timestep_seconds=sec, timestep_rayleigh=frac, **run_t),
        source=source,
        overrides=tuple(overrides),
    )
