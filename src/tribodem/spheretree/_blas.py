"""Run a block with single-threaded OpenBLAS (numpy's and scipy's copies).

L-BFGS-B makes thousands of tiny BLAS calls; on a shared 2-core machine the
OpenBLAS worker threads spin-wait and slow the volume refinement 2-3× (measured:
ellipsoid N=8, 6.7 s → 3.0 s). This is what ``threadpoolctl`` does, reduced to
the two scipy-openblas builds that numpy and scipy wheels ship; if neither is
found it does nothing.
"""

from __future__ import annotations

import ctypes
import re
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["single_thread_blas"]

_SUFFIXES = ("64_", "")


def _handles() -> list[tuple[ctypes.CDLL, str]]:
    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split()[-1] for line in fh if "openblas" in line.lower()}
    except OSError:
        return []
    found = []
    for path in sorted(p for p in paths if re.search(r"\.so", p)):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for suffix in _SUFFIXES:
            name = f"scipy_openblas_get_num_threads{suffix}"
            if hasattr(lib, name) and hasattr(lib, f"scipy_openblas_set_num_threads{suffix}"):
                found.append((lib, suffix))
                break
    return found


@contextmanager
def single_thread_blas() -> Iterator[None]:
    """Context manager: OpenBLAS uses one thread inside, the old count after."""
    saved = []
    for lib, suffix in _handles():
        try:
            n = int(getattr(lib, f"scipy_openblas_get_num_threads{suffix}")())
            getattr(lib, f"scipy_openblas_set_num_threads{suffix}")(1)
            saved.append((lib, suffix, n))
        except (AttributeError, OSError, ValueError):
            continue
    try:
        yield
    finally:
        for lib, suffix, n in saved:
            getattr(lib, f"scipy_openblas_set_num_threads{suffix}")(n)
