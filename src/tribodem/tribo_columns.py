"""Names and indices of ``fix tribocharge``'s outputs, in one place.

Every deck template, run-directory manifest, reader and engine takes its
``f_tribo[k]`` names from here (docs/fix_tribocharge.md, Output).

Global vector, thermo ``f_tribo[k]``; the layout does not depend on the number of
meshes M (``n_meshes``):

=====  ===================  ==============================================  =====
k      name                 value                                           unit
=====  ===================  ==============================================  =====
1      ``wall_charge``      total wall charge (all meshes)                  C
2      ``particle_charge``  total particle charge                           C
3      ``wall_collisions``  cumulative sphere-wall collisions               count
4      ``pair_collisions``  cumulative sphere-sphere collisions (pairs)     count
5      ``max_gain``         largest transfer gain g so far                  1
6      ``overshoots``       transfers with g > 1 so far                     count
7      ``wall_renewals``    cumulative sphere-wall renewals (in [3])        count
8      ``pair_renewals``    cumulative sphere-sphere renewals (in [4])      count
8+m    mesh charge          charge of mesh m = 1..M (order of ``meshes``)   C
=====  ===================  ==============================================  =====

Per-atom array, dump ``f_tribo[k]``: 1 ``charge`` [C], 2 ``wall_collisions``,
3 ``pair_collisions`` [count], 4 ``last_wall_area`` [m²], 5 ``last_wall_overlap`` [m].
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "DRUM_THERMO_FIELDS",
    "DUMP_FIELDS",
    "GLOBAL_INDEX",
    "MESH_CHARGE_OFFSET",
    "PERATOM_INDEX",
    "RENEWAL_FIELDS",
    "drum_thermo_fields",
    "drum_thermo_keywords",
    "dump_column_map",
    "dump_columns",
    "f_tribo",
    "global_column",
    "global_size",
    "log_header",
    "mesh_charge_column",
    "peratom_column",
    "printed",
    "thermo_column_map",
]

FIX_ID = "tribo"
"""The fix ID of every tribodem deck."""

GLOBAL_INDEX: dict[str, int] = {
    "wall_charge": 1,
    "particle_charge": 2,
    "wall_collisions": 3,
    "pair_collisions": 4,
    "max_gain": 5,
    "overshoots": 6,
    "wall_renewals": 7,
    "pair_renewals": 8,
}
"""Global-vector index k of each named column (1-based, as ``f_tribo[k]``)."""

MESH_CHARGE_OFFSET = 8
"""The charge of mesh m (1-based) is ``f_tribo[MESH_CHARGE_OFFSET + m]``."""

PERATOM_INDEX: dict[str, int] = {
    "charge": 1,
    "wall_collisions": 2,
    "pair_collisions": 3,
    "last_wall_area": 4,
    "last_wall_overlap": 5,
}
"""Per-atom column index k of each named value (1-based, as dump ``f_tribo[k]``)."""

DUMP_FIELDS = ("charge", "wall_collisions", "pair_collisions")
"""Per-atom values a run directory's ``post/dump.*.txt`` holds, in column order."""

DRUM_THERMO_FIELDS = (
    "wall_charge",
    "particle_charge",
    "wall_collisions",
    "pair_collisions",
    "max_gain",
    "overshoots",
)
"""Global values the drum deck prints every thermo step."""

RENEWAL_FIELDS = ("wall_renewals", "pair_renewals")
"""Global values the drum deck prints too when rolling renewal is on."""

_DRUM_LEAD = ("step", "time", "atoms", "ke", "c_vmax")
_DRUM_TAIL = ("v_tcharge",)
_LOG_NAMES = {"step": "Step", "time": "Time", "atoms": "Atoms", "ke": "KinEng"}


def f_tribo(k: int) -> str:
    """``f_tribo[k]``, the deck name of output k (1-based)."""
    if k < 1:
        raise ValueError(f"f_tribo index {k}: outputs count from 1")
    return f"f_{FIX_ID}[{k}]"


def printed(column: str) -> str:
    """The header LIGGGHTS prints for a thermo keyword: ``f_tribo[1]`` -> ``tribo[1]``,
    ``v_tcharge`` -> ``tcharge``, ``c_vmax`` -> ``vmax``; other keywords unchanged."""
    for prefix in ("f_", "v_", "c_"):
        if column.startswith(prefix):
            return column[len(prefix) :]
    return column


def global_column(name: str) -> str:
    """Thermo name of a global value of :data:`GLOBAL_INDEX`, e.g. ``f_tribo[7]``."""
    return f_tribo(GLOBAL_INDEX[name])


def mesh_charge_column(m: int) -> str:
    """Thermo name of the charge [C] of mesh ``m`` (1-based, the order of ``meshes``)."""
    if m < 1:
        raise ValueError(f"mesh {m}: meshes count from 1")
    return f_tribo(MESH_CHARGE_OFFSET + m)


def global_size(nmesh: int) -> int:
    """Length of the global vector for ``nmesh`` meshes."""
    return MESH_CHARGE_OFFSET + nmesh


def peratom_column(name: str) -> str:
    """Dump name of a per-atom value of :data:`PERATOM_INDEX`, e.g. ``f_tribo[1]``."""
    return f_tribo(PERATOM_INDEX[name])


def dump_columns() -> tuple[str, ...]:
    """The ``f_tribo`` columns of a run directory's dumps, in order."""
    return tuple(peratom_column(n) for n in DUMP_FIELDS)


def dump_column_map() -> dict[str, str]:
    """``run.json`` ``dump_columns``: per-atom value name -> dump column."""
    return {n: peratom_column(n) for n in DUMP_FIELDS}


def drum_thermo_fields(renewal: bool) -> tuple[str, ...]:
    """Names of the global values the drum deck prints (``renewal``: rolling renewal on)."""
    return DRUM_THERMO_FIELDS + (RENEWAL_FIELDS if renewal else ())


def drum_thermo_keywords(renewal: bool) -> list[str]:
    """``thermo_style custom`` keywords of the drum deck's rotation phase (``renewal``:
    rolling renewal on, the renewal counts are printed before ``v_tcharge``)."""
    return [*_DRUM_LEAD, *(global_column(n) for n in drum_thermo_fields(renewal)), *_DRUM_TAIL]


def log_header(keywords: Iterable[str]) -> list[str]:
    """Thermo header names as a log shows them for ``keywords`` (``step`` -> ``Step``,
    ``ke`` -> ``KinEng`` ...); computed columns keep their prefixed names, which the
    thermo reader matches with or without the prefix."""
    return [_LOG_NAMES.get(k, k) for k in keywords]


def thermo_column_map(renewal: bool) -> dict[str, str]:
    """``run.json`` ``thermo_columns``: value name -> thermo column of the drum deck."""
    cols = {"time": "time"}
    cols.update({n: global_column(n) for n in drum_thermo_fields(renewal)})
    cols.update({"charge_time": "v_tcharge", "max_speed": "c_vmax"})
    return cols
