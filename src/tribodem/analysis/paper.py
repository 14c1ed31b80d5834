"""Reference values of Pei, Wu & Adams (2015), Tables 1, 2, 4 and 5 (docs/model.md§1, 5).

Keyed by tribodem's case names. k_c [1/s], D_32 [m], sphericity ζ [-]. Table 5 gives no
sphericity (NaN). The paper reports no fitted σ_∞; every case should approach the
analytic ε0 ΔW/(ξ z) = 6.13e-6 C/m² (docs/model.md#condenser-model).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

__all__ = ["PAPER", "PAPER_SIGMA_INF", "PaperCase", "paper_case"]

PAPER_SIGMA_INF = 6.13e-6
"""Equilibrium mean surface charge density ε0 ΔW/(ξ z) of the paper's set-up [C/m²]."""


@dataclass(frozen=True)
class PaperCase:
    """One row of Table 4 or 5."""

    table: int
    label: str
    d32: float
    sphericity: float
    k_c: float


PAPER: dict[str, PaperCase] = {
    "pei2015-dmax-I": PaperCase(4, "I", 3.72e-4, 0.987, 0.29),
    "pei2015-dmax-II": PaperCase(4, "II", 3.45e-4, 0.966, 0.36),
    "pei2015-dmax-III": PaperCase(4, "III", 3.04e-4, 0.928, 0.43),
    "pei2015-dmax-IV": PaperCase(4, "IV", 2.71e-4, 0.913, 0.54),
    "pei2015-sphere": PaperCase(4, "sphere", 4.00e-4, 1.0, 1.28),
    "pei2015-dv-I": PaperCase(5, "I", 3.16e-4, math.nan, 0.50),
    "pei2015-dv-II": PaperCase(5, "II", 3.15e-4, math.nan, 0.48),
    "pei2015-dv-III": PaperCase(5, "III", 3.04e-4, math.nan, 0.43),
    "pei2015-dv-IV": PaperCase(5, "IV", 2.99e-4, math.nan, 0.49),
}
"""Pei et al. (2015) Table 4 (same D_max, with the sphere) and Table 5 (same D_v)."""


def paper_case(case_name: str) -> tuple[str, PaperCase] | None:
    """The paper row for a case name: exact key, or a key followed by ``-``, ``_`` or ``.``
    (``pei2015-dmax-I-short`` matches ``pei2015-dmax-I``, never ``-II``)."""
    if case_name in PAPER:
        return case_name, PAPER[case_name]
    for key in sorted(PAPER, key=len, reverse=True):
        if re.match(re.escape(key) + r"[-_.]", case_name):
            return key, PAPER[key]
    return None
