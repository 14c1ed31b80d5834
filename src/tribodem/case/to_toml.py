"""Write a :class:`~tribodem.case.model.Case` back as TOML (the resolved ``case.toml``).

Every key is written, defaults included, so the file alone reproduces the run.
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

from tribodem.case.model import Case
from tribodem.case.schema import SCHEMA

__all__ = ["case_to_toml"]


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _table(values: dict[str, Any], table: str) -> list[str]:
    out = []
    for key, field in SCHEMA[table].items():
        unit = f" [{field.unit}]" if field.unit not in ("", "-") else ""
        out.append(f"{key} = {_value(values[key])}  # {field.doc}{unit}")
    return out


def case_to_toml(case: Case, header: str = "") -> str:
    """TOML text of ``case`` with every key, one comment per key giving meaning and unit."""
    lines = [f"# {line}" for line in header.splitlines()]
    if case.source:
        lines.append(f"# resolved from {case.source}")
    for opt in case.overrides:
        lines.append(f"# override: --set {opt}")
    lines += ["", "[case]"]
    lines += _table({"name": case.name, "seed": case.seed, "description": case.description}, "case")
    for kind in case.particles:
        lines += ["", "[[particles]]", *_table(asdict(kind), "particles")]
    lines += ["", "[drum]", *_table(asdict(case.drum), "drum")]
    lines += ["", "[charge]", *_table(asdict(case.charge), "charge")]
    run = asdict(case.run)
    run["timestep"] = case.run.timestep_spec
    lines += ["", "[run]", *_table(run, "run")]
    return "\n".join(lines) + "\n"
