"""Helpers shared by subcommand modules: JSON printing (output paths: :mod:`tribodem.outpaths`)."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stdout
from typing import Any, TextIO

import numpy as np

__all__ = ["dump_json", "stdout_for_json", "to_jsonable"]


def to_jsonable(value: Any) -> Any:
    """Numpy arrays and scalars to lists and floats (full precision), recursively."""
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def dump_json(value: Any) -> str:
    """JSON text of ``value`` with numpy types converted (repr precision)."""
    return json.dumps(to_jsonable(value), indent=2)


@contextmanager
def stdout_for_json(enabled: bool) -> Iterator[TextIO]:
    """Yield the real stdout; with ``enabled`` (``--json``), everything the block prints on
    stdout (summaries, the lines of the steps it runs) goes to stderr instead, so the caller
    prints its one JSON object alone on the yielded stream."""
    real = sys.stdout
    if not enabled:
        yield real
        return
    with redirect_stdout(sys.stderr):
        yield real
