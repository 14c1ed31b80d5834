"""The LIGGGHTS engine: building and finding the ``liggghts-tribo`` driver, running decks.

``liggghts-tribo`` is Debian's LIGGGHTS 3.8 with ``fix tribocharge`` registered
(``liggghts_plugin/``, documented in ``docs/fix_tribocharge.md``).
"""

from tribodem.engine.plugin import build_plugin, default_build_dir, find_driver, plugin_source_dir
from tribodem.engine.run import RunResult, liggghts_errors, mpi_launcher, run_deck

__all__ = [
    "RunResult",
    "build_plugin",
    "default_build_dir",
    "find_driver",
    "liggghts_errors",
    "mpi_launcher",
    "plugin_source_dir",
    "run_deck",
]
