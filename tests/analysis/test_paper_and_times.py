"""Paper reference rows (Tables 4-5) and the choice of charge-map times."""

from __future__ import annotations

import numpy as np

from tribodem.analysis.paper import PAPER, paper_case
from tribodem.analysis.pipeline import PAPER_MAP_TIMES, choose_map_times


def test_paper_rows_match_spec():
    # docs/model.md#analyses: Table 4 (same D_max) and Table 5 (same D_v)
    assert [PAPER[f"pei2015-dmax-{i}"].k_c for i in ("I", "II", "III", "IV")] == [
        0.29,
        0.36,
        0.43,
        0.54,
    ]
    assert PAPER["pei2015-sphere"].k_c == 1.28 and PAPER["pei2015-sphere"].d32 == 4.00e-4
    assert [PAPER[f"pei2015-dv-{i}"].k_c for i in ("I", "II", "III", "IV")] == [
        0.50,
        0.48,
        0.43,
        0.49,
    ]
    assert [PAPER[f"pei2015-dv-{i}"].d32 for i in ("I", "II", "III", "IV")] == [
        3.16e-4,
        3.15e-4,
        3.04e-4,
        2.99e-4,
    ]


def test_paper_case_matching():
    assert paper_case("pei2015-dmax-I")[0] == "pei2015-dmax-I"
    assert paper_case("pei2015-dmax-II")[0] == "pei2015-dmax-II"
    assert paper_case("pei2015-dmax-III-short")[0] == "pei2015-dmax-III"
    assert paper_case("pei2015-dv-IV_E1e-3")[0] == "pei2015-dv-IV"
    assert paper_case("pei2015-dmax-IIx") is None
    assert paper_case("quick") is None


def test_map_times():
    assert choose_map_times(np.linspace(0, 5, 11)) == list(PAPER_MAP_TIMES)
    assert choose_map_times(np.linspace(0, 3, 11)) == [0.33, 1.6, 3.0]
    np.testing.assert_allclose(choose_map_times(np.linspace(0, 2, 11)), [0.5, 1.0, 1.5, 2.0])
    assert choose_map_times(np.linspace(0, 2, 11), [0.1, 0.2]) == [0.1, 0.2]
    assert choose_map_times(np.empty(0)) == list(PAPER_MAP_TIMES)
    # a 5 s run whose last dump is at 4.99 s (frames every 0.05 s, offset by the
    # charge-start rounding) still gets the 5 s map, at its last frame; 4.9 s does not
    assert choose_map_times(np.arange(101) * 0.05 - 0.01) == list(PAPER_MAP_TIMES)
    assert choose_map_times(np.arange(99) * 0.05 - 0.01) == [0.33, 1.6, 3.0]
