"""``tribodem compare``: engine column, runs with several particle types (bed D_32, ζ),
table/CSV/JSON on synthetic runs with known answers."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from tribodem.analysis import plot
from tribodem.analysis.compare import (
    TypeSummary,
    bed_descriptors,
    comparison_table,
    format_table,
    load_run_summary,
)
from tribodem.analysis.synthetic import write_synthetic_run
from tribodem.cli import main

K_C = 0.9


def _zeta(v: float, a: float) -> float:
    """Sphericity π^(1/3) (6 V)^(2/3) / A (docs/model.md#particle-shape)."""
    return math.pi ** (1 / 3) * (6 * v) ** (2 / 3) / a


# a second kind: a sphere of D = 0.3 mm (ζ = 1), 15 particles
D2 = 3e-4
V2, A2, N2 = math.pi * D2**3 / 6, math.pi * D2**2, 15


def _edit(run_dir, **changes):
    path = run_dir / "run.json"
    rec = json.loads(path.read_text())
    for key, value in changes.items():
        if value is None:
            rec.pop(key, None)
        else:
            rec[key] = value
    path.write_text(json.dumps(rec))
    return rec


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("cmp")
    out = {}
    for name, seed, k_c in (("single", 1, K_C), ("mixed", 2, 1.2), ("old", 3, 0.7)):
        run = write_synthetic_run(
            base / name,
            np.random.default_rng(seed),
            n_particles=12,
            nspheres=2,
            n_frames=25,
            k_c=k_c,
            case_name=f"cmp-{name}",
        )
        assert main(["analyse", str(run.run_dir), "--quiet", "--no-figures"]) == 0
        out[name] = run
    # "mixed": the synthetic type 1 plus a sphere type 2, rendered by LIGGGHTS
    rec = json.loads((out["mixed"].run_dir / "run.json").read_text())
    t1 = rec["particle_types"]["1"]
    t1["sphericity"] = _zeta(t1["volume"], t1["area"])
    t2 = {
        **t1,
        "name": "ball",
        "shape": "sphere",
        "count": N2,
        "nspheres": 1,
        "area": A2,
        "volume": V2,
        "d32": D2,
        "sphericity": 1.0,
        "mass": 1500 * V2,
    }
    _edit(out["mixed"].run_dir, engine="liggghts", particle_types={"1": t1, "2": t2})
    # "old": a run.json without engine, nor volume (D_32 A / 6 stands in)
    rec = json.loads((out["old"].run_dir / "run.json").read_text())
    del rec["particle_types"]["1"]["volume"]
    _edit(out["old"].run_dir, engine=None, particle_types=rec["particle_types"])
    return out


def test_bed_descriptors_by_hand():
    a = TypeSummary(1, "a", "pei2015-dmax-I", 40, 3.6e-7, 1.8e-11, 6 * 1.8e-11 / 3.6e-7, 0.9)
    b = TypeSummary(2, "b", "sphere", 10, A2, V2, D2, 1.0)
    d32, zeta = bed_descriptors([a, b])
    assert d32 == pytest.approx(
        6 * (40 * 1.8e-11 + 10 * V2) / (40 * 3.6e-7 + 10 * A2), rel=1e-12, abs=0
    )
    assert zeta == pytest.approx(
        (40 * 0.9 * 3.6e-7 + 10 * A2) / (40 * 3.6e-7 + 10 * A2), rel=1e-6, abs=0
    )
    # one type: its own 6 V / A and ζ; the count does not matter
    assert bed_descriptors([a]) == pytest.approx((a.d32, 0.9), rel=1e-12, abs=0)
    # spheres of two sizes: 6 Σ N V / Σ N A is the Sauter mean Σ N d³ / Σ N d²
    c = TypeSummary(3, "c", "sphere", 30, math.pi * 1e-8, math.pi * 1e-12 / 6, 1e-4, 1.0)
    d32, zeta = bed_descriptors([b, c])
    assert d32 == pytest.approx(
        (10 * D2**3 + 30 * 1e-12) / (10 * D2**2 + 30 * 1e-8), rel=1e-12, abs=0
    )
    assert zeta == pytest.approx(1.0, rel=1e-12, abs=0)


def test_table_engine_types_and_bed_values(runs):
    summaries = [load_run_summary(runs[k].run_dir) for k in ("single", "mixed", "old")]
    table = comparison_table(summaries)
    assert list(table["engine"]) == ["reference", "liggghts", "unknown"]
    assert list(table["n_types"]) == [1, 2, 1]
    single = json.loads((runs["single"].run_dir / "run.json").read_text())["particle_types"]["1"]
    v1, a1, n1 = single["volume"], single["area"], single["count"]
    assert table["d32"][0] == pytest.approx(6 * v1 / a1, rel=1e-12, abs=0)
    assert table["sphericity"][0] == single["sphericity"]
    assert table["d32"][1] == pytest.approx(
        6 * (n1 * v1 + N2 * V2) / (n1 * a1 + N2 * A2), rel=1e-6, abs=0
    )
    zeta1 = _zeta(v1, a1)
    assert table["sphericity"][1] == pytest.approx(
        (n1 * zeta1 * a1 + N2 * 1.0 * A2) / (n1 * a1 + N2 * A2), rel=1e-12, abs=0
    )
    assert table["d32"][2] == pytest.approx(
        single["d32"], rel=1e-12, abs=0
    )  # no volume: D_32 itself
    assert table["types"][1] == ("synthetic (pei2015-dmax-III) × 12; ball (sphere) × 15")
    assert table["k_c"][1] == pytest.approx(1.2, rel=1e-3, abs=0)
    text = format_table(table)
    rows = {ln.split()[0]: ln.split() for ln in text.splitlines() if ln.startswith("cmp-")}
    assert rows["cmp-mixed"][1] == "liggghts" and rows["cmp-old"][1] == "unknown"
    assert float(rows["cmp-mixed"][2]) == pytest.approx(table["d32"][1] * 1e4, abs=6e-4)
    assert "  cmp-mixed [liggghts]: synthetic (pei2015-dmax-III) × 12; ball (sphere) × 15" in text
    assert "area-weighted" in text


def test_cli_csv_and_json_agree(runs, tmp_path, capsys, monkeypatch):
    labels = []
    original = plot.figure_compare

    def spy(series, tau=None, title=""):
        labels.extend(s[0] for s in series)
        return original(series, tau=tau, title=title)

    monkeypatch.setattr(plot, "figure_compare", spy)
    dirs = [str(runs[k].run_dir) for k in ("single", "mixed")]
    png, csv = tmp_path / "c.png", tmp_path / "c.csv"
    argv = ["compare", *dirs, "-o", str(png), "--csv", str(csv), "--json"]
    assert main(argv) == 0
    recs = json.loads(capsys.readouterr().out)
    assert [r["engine"] for r in recs] == ["reference", "liggghts"]
    assert recs[1]["types"] == "synthetic (pei2015-dmax-III) × 12; ball (sphere) × 15"
    back = pd.read_csv(csv)
    assert list(back["engine"]) == ["reference", "liggghts"]
    assert list(back["types"]) == [r["types"] for r in recs]
    np.testing.assert_allclose(back["d32"], [r["d32"] for r in recs], rtol=1e-12)
    np.testing.assert_allclose(back["k_c"], [r["k_c"] for r in recs], rtol=1e-12)
    assert labels == ["cmp-single (reference)", "cmp-mixed (liggghts)"]  # engines differ
    # the CSV is an output like the PNG: not overwritten without --force
    assert main(["compare", dirs[0], "-o", str(tmp_path / "d.png"), "--csv", str(csv)]) == 2
    assert "--force" in capsys.readouterr().err
    labels.clear()
    assert main(["compare", dirs[0], "-o", str(png), "--force"]) == 0
    assert labels == ["cmp-single"]  # one engine: no engine in the label
