"""Case files: the TOML schema, validation, ``--set`` overrides and the frozen :class:`Case`.

Public API::

    case = load_case("cases/quick.toml", overrides=["drum.rpm=20"])   # Case (frozen, SI)
    res = resolve_case(case)        # ResolvedCase: geometry, timestep [s], steps, fill
    text = case_to_toml(case)       # the resolved case.toml

See ``cases/README.md`` for every key.
"""

from tribodem.case.load import load_case, loads_case
from tribodem.case.model import Case, ChargeModel, Drum, ParticleKind, RunControl
from tribodem.case.overrides import apply_overrides
from tribodem.case.resolve import ResolvedCase, ResolvedKind, check_resolved, resolve_case
from tribodem.case.schema import SCHEMA
from tribodem.case.to_toml import case_to_toml

__all__ = [
    "SCHEMA",
    "Case",
    "ChargeModel",
    "Drum",
    "ParticleKind",
    "ResolvedCase",
    "ResolvedKind",
    "RunControl",
    "apply_overrides",
    "case_to_toml",
    "check_resolved",
    "load_case",
    "loads_case",
    "resolve_case",
]
