"""Fixtures of the refdem tests: the LIGGGHTS driver of the parity tests."""

from __future__ import annotations

import pytest
from liggghts_scenes import liggghts_driver


@pytest.fixture(scope="module")
def driver():
    """The ``liggghts-tribo`` driver (the test is skipped where it is not built)."""
    return liggghts_driver()
