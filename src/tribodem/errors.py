"""Exceptions tribodem raises for bad input.

Only the CLI catches them: it prints the one-line message and exits non-zero.
Every message names the file (or option), the field, what was wrong and the fix.

Exit codes (documented in the README):

- :data:`EXIT_FAILURE` (1): the command ran and failed (a bad case, mesh or dump, an engine
  failure): every :class:`TribodemError` but the usage errors;
- :data:`EXIT_USAGE` (2): the command line itself is wrong (argparse's own code, and
  :class:`UsageError`: a malformed ``--set``, an output path that cannot be written or
  exists without ``--force``, ``--np`` above the cores without ``--oversubscribe``);
- 128 + N: interrupted by signal N (130 Ctrl-C, 143 SIGTERM).
"""

EXIT_FAILURE = 1
"""Exit code of a command that ran and failed."""
EXIT_USAGE = 2
"""Exit code of a wrong command line (the code argparse uses)."""


class TribodemError(Exception):
    """Base class: a user-facing error with a message that says how to fix it."""

    exit_code = EXIT_FAILURE


class UsageError(TribodemError):
    """A command line that cannot be run as given (option values, output paths, ranks)."""

    exit_code = EXIT_USAGE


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


class OverrideError(UsageError, CaseError):
    """A ``--set table.key=value`` that is malformed or names no table, key or kind."""


class OutputError(UsageError):
    """An output path (``-o``, ``--csv``, ``--workdir`` ...) that cannot be written as given,
    or a folder ``--force`` must not replace."""
