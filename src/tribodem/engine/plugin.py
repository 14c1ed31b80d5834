"""Shim: the old import path of :mod:`tribodem.plugin` (building and finding the
``liggghts-tribo`` driver moved beside the deck and the engines, which both need it, so
that the deck imports no engine; issue 17 item 4).

Kept for the names tests (``tests/plugin/test_plugin_locate.py``, also the private
``_forget_other_source``; ``test_plugin_errors.py``) and scripts import from it; new code imports
:mod:`tribodem.plugin` (or the re-exports of :mod:`tribodem.engine`).
"""

from tribodem.plugin import (
    DRIVER_NAME,
    STAMP_NAME,
    _forget_other_source,
    build_plugin,
    default_build_dir,
    find_driver,
    plugin_source_dir,
    sources_digest,
)

__all__ = [
    "DRIVER_NAME",
    "STAMP_NAME",
    "_forget_other_source",
    "build_plugin",
    "default_build_dir",
    "find_driver",
    "plugin_source_dir",
    "sources_digest",
]
