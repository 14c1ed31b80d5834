"""Physical constants and the paper's reference numbers (SI units).

Sources: CODATA 2018 for ε0; Pei, Wu & Adams (2015), Powder Technol. 285:110-122,
Tables 1-5 (see docs/model.md).
"""

from tribodem.tribo_columns import dump_columns

EPSILON_0 = 8.8541878128e-12
"""Vacuum permittivity ε0 [F/m] (CODATA 2018)."""

GRAVITY = 9.81
"""Standard gravity [m/s²], acting along -z in every deck."""

DEFAULT_DENSITY = 1500.0
"""Particle density of the paper [kg/m³] (Table 3)."""

DUMP_COLUMNS = (
    "id",
    "mol",
    "type",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "radius",
    *dump_columns(),
)
"""Columns of a run directory's ``post/dump.*.txt`` (the run-directory contract;
``templates/drum.j2`` writes the same list). SI units; the ``f_tribo`` columns are
named in :mod:`tribodem.tribo_columns` (charge [C], wall and pair collisions)."""
