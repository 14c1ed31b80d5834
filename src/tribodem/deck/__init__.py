"""Decks and run directories: render ``templates/drum.j2``, write RUN, run it.

Public API::

    deck = write_run_dir(resolve_case(case), "runs/quick", force=False)
    result = simulate("runs/quick", nprocs=2, resume=False)

See ``cases/README.md`` for the run directory layout.
"""

from tribodem.deck.render import deck_context, num, render_deck
from tribodem.deck.rundir import manifest, read_manifest, update_manifest, write_run_dir

__all__ = [
    "deck_context",
    "manifest",
    "num",
    "read_manifest",
    "render_deck",
    "update_manifest",
    "write_run_dir",
]
