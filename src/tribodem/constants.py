"""Physical constants (SI units).

Sources: CODATA 2018 for ε0 (see docs/model.md). The paper's default values (Pei, Wu &
Adams 2015, Table 3) live in the case schema only (:data:`tribodem.case.schema.SCHEMA`).
"""

from tribodem.run_layout import DUMP_COLUMNS

__all__ = ["DUMP_COLUMNS", "EPSILON_0", "GRAVITY"]
# DUMP_COLUMNS is re-exported from its owner, tribodem.run_layout (the run directory's schema)

EPSILON_0 = 8.8541878128e-12
"""Vacuum permittivity ε0 [F/m] (CODATA 2018)."""

GRAVITY = 9.81
"""Standard gravity [m/s²], acting along -z in every deck."""


def __getattr__(name: str) -> float:
    """``DEFAULT_DENSITY`` is gone: it read the case schema from the package's lowest module,
    which the schema's package imports (an import circle); say where the value lives."""
    if name == "DEFAULT_DENSITY":
        raise AttributeError(
            f"{__name__}.DEFAULT_DENSITY was removed: the default density is the case "
            'schema\'s, tribodem.case.schema.SCHEMA["particles"]["density"].default'
        )
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
