"""Exceptions tribodem raises for bad input.

Only the CLI catches them: it prints the one-line message and exits non-zero.
Every message names the file (or option), the field, what was wrong and the fix.
"""


class TribodemError(Exception):
    """Base class: a user-facing error with a message that says how to fix it."""

    exit_code = 2


class MeshError(TribodemError):
    """A particle or wall mesh that cannot be used as given."""


class CaseError(TribodemError):
    """A case file (TOML) or override with a missing, unknown or invalid value."""


class ShapeError(TribodemError):
    """Target descriptors that no shape can meet, or a generator that failed."""


class SphereTreeError(TribodemError):
    """A sphere-tree request that cannot be met (e.g. bad N)."""


class EngineError(TribodemError):
    """The DEM engine (LIGGGHTS driver or plugin) is missing or a run failed."""


class DumpError(TribodemError):
    """A LIGGGHTS dump or log that cannot be parsed."""


class OutputError(TribodemError):
    """An output path (``-o``, ``--csv``, ``--workdir`` ...) that cannot be written as given,
    or a folder ``--force`` must not replace."""
