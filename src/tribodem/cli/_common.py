"""Helpers shared by subcommand modules: output-file safety and JSON printing."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from tribodem.errors import TribodemError

__all__ = ["check_output", "dump_json", "to_jsonable"]


def check_output(path: str | Path, force: bool, option: str = "-o") -> Path:
    """Refuse to overwrite an existing file unless ``force``; return the path."""
    path = Path(path)
    if path.exists() and not force:
        raise TribodemError(f"{option} {path}: exists; pass --force to overwrite it")
    if not path.parent.exists():
        raise TribodemError(f"{option} {path}: directory {path.parent} does not exist")
    return path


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
