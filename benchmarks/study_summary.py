"""Collect the study charts into the table ``tribodem advise`` reads (issue 8 item 3).

Reads ``docs/results/{spheres,stiffness,timestep}.csv``, ``gain.csv`` and the
convergence charts ``convergence_{stiffness,spheres}.json`` of
``benchmarks/study_convergence.py`` (whichever exist) and writes the package's
``src/tribodem/data/advise_table.json`` (what ``tribodem advise`` reads, shipped in the
wheel) in the layout documented in :mod:`tribodem.advise`. k_c is the fit with σ_∞
fixed (over the common span for the stiffness sweep). The gain calibration is the
measured largest g of the k_s = 0.02 point divided by g_Hertz of the same scene
(:func:`tribodem.advise.settings_from_case`). The convergence charts go in per charge
law (``convergence``: law → chart → one series per scene, each point with the bed mean
of k_c over the common span, the paired ratio to the series' cheap reference and the
bed count).

    python benchmarks/study_summary.py
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import pandas as pd
from study_common import DEFAULT_OUT, QUICK, REPO, machine_note

from tribodem.advise import KC_TOLERANCE

TABLE = REPO / "src" / "tribodem" / "data" / "advise_table.json"
"""The advise table of the package (tribodem.resources.advise_table)."""


def _num(x: Any) -> float | None:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _read(path: Path) -> pd.DataFrame | None:
    return pd.read_csv(path) if path.is_file() else None


def build(out: Path) -> dict[str, Any]:
    """The advise table from the CSVs in ``out``."""
    table: dict[str, Any] = {
        "tolerance": KC_TOLERANCE,
        "scene": "cases/quick.toml (40 pei2015-dmax-III particles, drum 3 mm x 5 mm, 30 rpm)",
        "machine": machine_note(),
    }
    noise = out / "noise.json"
    if noise.is_file():
        table["noise_relative_std"] = json.loads(noise.read_text()).get("relative_std")
    sp = _read(out / "spheres.csv")
    if sp is not None:
        table["spheres"] = [
            {
                "n": int(r.nspheres),
                "k_c": _num(r.k_c_fixed),
                "k_c_err": _num(r.k_c_fixed_err),
                "status": r.status,
                "failure": "" if pd.isna(r.failure) else r.failure,
                "wall_per_sim_s": _num(r.wall_per_sim_s),
                "volume_error": _num(r.volume_error),
            }
            for r in sp.itertuples()
        ]
    for key, name in (
        ("stiffness", "stiffness.csv"),
        ("stiffness_renewal", "renewal_stiffness.csv"),
    ):
        _stiffness(table, key, _read(out / name))
    ts = _read(out / "timestep.csv")
    if ts is not None:
        drum = ts[ts.scene == "drum"]
        en = ts[ts.scene == "energy"]
        table["timestep"] = {
            "drum": [
                {
                    "fraction": float(r.fraction),
                    "k_c": _num(r.k_c_fixed),
                    "k_c_err": _num(r.k_c_fixed_err),
                    "status": r.status,
                    "failure": "" if pd.isna(r.failure) else r.failure,
                    "wall_per_sim_s": _num(r.wall_per_sim_s),
                }
                for r in drum.itertuples()
            ],
            "energy": [
                {
                    "fraction": float(r.fraction),
                    "drift_per_s": _num(r.energy_drift_per_s),
                    "status": r.status,
                    "failure": "" if pd.isna(r.failure) else r.failure,
                }
                for r in en.itertuples()
            ],
            "drift_limit_per_s": json.loads((out / "timestep.json").read_text()).get(
                "drift_limit_per_s", 0.25
            )
            if (out / "timestep.json").is_file()
            else 0.25,
        }
    gn = _read(out / "gain.csv")
    if gn is not None:
        from tribodem.advise import settings_from_case
        from tribodem.case import load_case, resolve_case

        base = gn[(gn.k_s_factor == 1.0) & (gn.status == "ok")]
        if len(base):
            k_s = float(base.k_s.iloc[0])
            g_meas = float(base.max_gain.iloc[0])
            res = resolve_case(load_case(QUICK, overrides=[f"charge.k_s={k_s}"]), check=False)
            g_h = settings_from_case(res).wall_gain
            table["gain"] = {
                "scene_k_s": k_s,
                "measured_max_gain": g_meas,
                "hertz_wall_gain": g_h,
                "calibration": g_meas / g_h,
                "points": [
                    {
                        "k_s": float(r.k_s),
                        "max_gain": _num(r.max_gain),
                        "k_c": _num(r.k_c_fixed),
                        "status": r.status,
                    }
                    for r in gn.itertuples()
                ],
            }
    _convergence(table, out)
    return table


def _convergence(table: dict[str, Any], out: Path) -> None:
    """``table["convergence"][law][chart]``: the series of ``convergence_<chart>.json``,
    those with the most values first."""
    for chart, key, vary in (
        ("stiffness", "scale", "stiffness_scale"),
        ("spheres", "n", "nspheres"),
    ):
        path = out / f"convergence_{chart}.json"
        if not path.is_file():
            continue
        doc = json.loads(path.read_text())
        for s in sorted(doc.get("series", []), key=lambda s: -len(s.get("points", []))):
            if s.get("area_share", "equal") != "equal":
                continue  # advise models A_sp = A_p/N (charge.area_share "exposed": §2i)
            entry = {
                "scene": s.get("scene"),
                "sphere_shape": bool(s.get("sphere_shape")),
                "held": s.get("held"),
                "span": _num(s.get("span")),
                "scatter": _num(s.get("scatter")),
                "reference": s.get("reference"),
                "converged": (s.get("verdict") or {}).get("converged"),
                "command": doc.get("command"),
                "points": [
                    {
                        key: p[vary],
                        "k_c": _num(p.get("k_c_common")),
                        "k_c_sd": _num(p.get("k_c_common_sd")),
                        "beds": p.get("beds"),
                        "ratio": _num(p.get("ratio_common")),
                        "ratio_sem": _num(p.get("ratio_common_sem")),
                        "pairs": p.get("pairs_common"),
                        "status": "ok" if _num(p.get("ratio_common")) is not None else "no ratio",
                        "wall_time": _num(p.get("wall_time")),
                    }
                    for p in s.get("points", [])
                ],
            }
            law = table.setdefault("convergence", {}).setdefault(s.get("law"), {})
            law.setdefault(chart, []).append(entry)


def _stiffness(table: dict[str, Any], key: str, st: pd.DataFrame | None) -> None:
    """``table[key]``: per correction, the stiffness points refitted over the common span."""
    if st is None:
        return
    table[key] = {}
    for c, g in st.groupby("correction"):
        table[key][c] = [
            {
                "scale": float(r.stiffness_scale),
                "k_c": _num(r.k_c_common),
                "k_c_err": _num(r.k_c_common_err),
                "span": _num(r.common_span),
                "status": r.status,
                "wall_per_sim_s": _num(r.wall_per_sim_s),
            }
            for r in g.itertuples()
        ]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder of the study CSVs")
    p.add_argument("--table", type=Path, default=TABLE, help="table to write")
    a = p.parse_args(argv)
    table = build(a.out)
    path = a.table
    path.write_text(json.dumps(table, indent=1) + "\n")
    parts = [
        k
        for k in ("spheres", "stiffness", "stiffness_renewal", "timestep", "gain", "convergence")
        if k in table
    ]
    print(f"wrote {path}: {', '.join(parts)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
