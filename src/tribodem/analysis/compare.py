"""Compare analysed runs: σ_p(t) overlay and the Table 4/5 layout (Pei et al. 2015).

A run may hold several particle types (``run.json`` ``particle_types``). Its size and
shape in the table are those of the whole bed (:func:`bed_descriptors`): the
area-weighted Sauter diameter D_32 = 6 Σ N_i V_i / Σ N_i A_i and the area-weighted
sphericity ζ = Σ N_i ζ_i A_i / Σ N_i A_i (the area of the volume-equivalent spheres over
the particles' area; docs/model.md#particle-shape), both equal to the single type's values for one
type.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import pandas as pd

from tribodem.analysis.fit import ChargingFit
from tribodem.analysis.manifest import ParticleType, load_manifest
from tribodem.analysis.paper import PAPER_SIGMA_INF, PaperCase, paper_case
from tribodem.errors import DumpError

__all__ = [
    "RunSummary",
    "TypeSummary",
    "bed_descriptors",
    "comparison_table",
    "format_table",
    "load_run_summary",
]


@dataclass(frozen=True)
class TypeSummary:
    """One particle type of a run (SI units; NaN where ``run.json`` lacks the field)."""

    atom_type: int
    name: str
    shape: str
    count: int
    area: float
    """A_p of one particle [m²]."""
    volume: float
    """V_p of one particle [m³]."""
    d32: float
    """6 V_p / A_p [m]."""
    sphericity: float
    """ζ = π^(1/3) (6 V_p)^(2/3) / A_p [-]."""

    def label(self) -> str:
        """``name (shape) × count``."""
        return f"{self.name} ({self.shape}) × {self.count}"


def _type_summary(pt: ParticleType) -> TypeSummary:
    """A :class:`TypeSummary` from a manifest entry (V_p from D_32 A_p / 6 when absent)."""
    count = pt.raw.get("count", 1)
    volume, d32 = pt.get("volume"), pt.get("d32")
    if not math.isfinite(volume) and math.isfinite(d32):
        volume = d32 * pt.area / 6.0
    if not math.isfinite(d32) and math.isfinite(volume):
        d32 = 6.0 * volume / pt.area
    return TypeSummary(
        atom_type=pt.atom_type,
        name=pt.name,
        shape=str(pt.raw.get("shape", "?")),
        count=int(count) if isinstance(count, (int, float)) and count > 0 else 1,
        area=pt.area,
        volume=volume,
        d32=d32,
        sphericity=pt.get("sphericity"),
    )


def bed_descriptors(types: Sequence[TypeSummary]) -> tuple[float, float]:
    """Area-weighted D_32 [m] and sphericity [-] of a bed of several particle types.

    D_32 = 6 Σ N_i V_i / Σ N_i A_i (Sauter diameter of all the particles together) and
    ζ = Σ N_i ζ_i A_i / Σ N_i A_i, with N_i particles of volume V_i, area A_i and
    sphericity ζ_i per type (docs/model.md#particle-shape). One type gives its own 6 V/A and ζ.
    """
    area = sum(t.count * t.area for t in types)
    d32 = 6.0 * sum(t.count * t.volume for t in types) / area
    zeta = sum(t.count * t.sphericity * t.area for t in types) / area
    return d32, zeta


@dataclass(frozen=True)
class RunSummary:
    """One analysed run, as ``compare`` needs it."""

    run_dir: Path
    case_name: str
    d32: float
    """Area-weighted D_32 of the bed [m] (:func:`bed_descriptors`)."""
    sphericity: float
    """Area-weighted sphericity of the bed [-] (:func:`bed_descriptors`)."""
    fit: ChargingFit
    fit_fixed: ChargingFit | None
    time: np.ndarray
    sigma: np.ndarray
    tau: np.ndarray
    paper_key: str | None
    paper: PaperCase | None
    engine: str = "unknown"
    """``run.json`` ``engine``: ``liggghts`` or ``reference`` (``unknown`` if absent)."""
    types: tuple[TypeSummary, ...] = ()
    """Every particle type, in atom-type order."""


def _fit_from_json(rec: dict[str, Any]) -> ChargingFit:
    """Rebuild a ChargingFit from fit.json (None back to NaN)."""
    kw: dict[str, Any] = {}
    for f in fields(ChargingFit):
        v = rec.get(f.name)
        if f.name in ("extrapolated", "sigma_inf_fixed", "ok"):
            kw[f.name] = bool(v)
        elif f.name == "n_points":
            kw[f.name] = int(v or 0)
        elif f.name == "message":
            kw[f.name] = str(v or "")
        else:
            kw[f.name] = math.nan if v is None else float(v)
    return ChargingFit(**kw)


def load_run_summary(
    run_dir: str | Path, reanalyse: bool = False, progress: TextIO | None = None
) -> RunSummary:
    """Read ``RUN/analysis/{fit.json,timeseries.csv}``, running the analysis (tables only)
    first when they are missing or ``reanalyse`` is set.

    Raises
    ------
    CaseError, DumpError
        As :func:`tribodem.analysis.analyse_run`, or an unreadable ``fit.json``.
    """
    run_dir = Path(run_dir)
    m = load_manifest(run_dir)
    fit_path, ts_path = run_dir / "analysis/fit.json", run_dir / "analysis/timeseries.csv"
    if reanalyse or not (fit_path.is_file() and ts_path.is_file()):
        from tribodem.analysis.pipeline import analyse_run

        analyse_run(run_dir, figures=False, progress=progress)
    try:
        rec = json.loads(fit_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:  # binary: not text either
        raise DumpError(f"{fit_path}: not valid JSON ({exc}); re-run tribodem analyse") from None
    ts = pd.read_csv(ts_path)
    types = tuple(_type_summary(m.particle_types[k]) for k in sorted(m.particle_types))
    d32, zeta = bed_descriptors(types)
    match = paper_case(m.case_name)
    fixed = rec.get("fixed_sigma_inf")
    return RunSummary(
        run_dir,
        m.case_name,
        d32,
        zeta,
        _fit_from_json(rec),
        _fit_from_json(fixed) if fixed else None,
        ts["time"].to_numpy(),
        ts["sigma_mean"].to_numpy(),
        ts["tau"].to_numpy(),
        match[0] if match else None,
        match[1] if match else None,
        engine=str(m.raw.get("engine") or "unknown"),
        types=types,
    )


def comparison_table(runs: list[RunSummary]) -> pd.DataFrame:
    """One row per run: engine, D_32 [m] and ζ of the bed (:func:`bed_descriptors`),
    k_c ± stderr [1/s], σ_∞ ± stderr [C/m²], R², the particle types (``types``: every
    ``name (shape) × count``, ``; ``-separated; ``n_types``), and the paper's D_32, ζ,
    k_c (Tables 4-5) where the case is one of the paper's."""
    rows = []
    for r in runs:
        p = r.paper
        rows.append(
            {
                "case": r.case_name,
                "engine": r.engine,
                "n_types": len(r.types),
                "types": "; ".join(t.label() for t in r.types),
                "d32": r.d32,
                "sphericity": r.sphericity,
                "k_c": r.fit.k_c,
                "k_c_stderr": r.fit.k_c_stderr,
                "sigma_inf": r.fit.sigma_inf,
                "sigma_inf_stderr": r.fit.sigma_inf_stderr,
                "r2": r.fit.r2,
                "t_span": r.fit.t_span,
                "extrapolated": bool(r.fit.extrapolated),
                "ok": bool(r.fit.ok),
                "k_c_fixed": r.fit_fixed.k_c if r.fit_fixed else math.nan,
                "k_c_fixed_stderr": r.fit_fixed.k_c_stderr if r.fit_fixed else math.nan,
                "paper_table": p.table if p else None,
                "paper_d32": p.d32 if p else math.nan,
                "paper_sphericity": p.sphericity if p else math.nan,
                "paper_k_c": p.k_c if p else math.nan,
                "paper_sigma_inf": PAPER_SIGMA_INF if p else math.nan,
            }
        )
    return pd.DataFrame(rows)


def _f(x: float, fmt: str) -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, fmt)


def format_table(table: pd.DataFrame) -> str:
    """Text table in the layout of Pei et al. (2015) Tables 4-5, paper values beside."""
    head = (
        f"{'case':<22} {'engine':<9} {'D32 (1e-4 m)':>12} {'zeta':>6} {'k_c (1/s)':>16} "
        f"{'sigma_inf (uC/m2)':>19} {'R2':>6} {'k_c fixed':>9} | {'paper D32':>9} "
        f"{'zeta':>6} {'k_c':>5}"
    )
    lines = [head, "-" * len(head)]
    for _, r in table.iterrows():
        kc = f"{_f(r.k_c, '.3f')} ± {_f(r.k_c_stderr, '.3f')}"
        si = f"{_f(r.sigma_inf * 1e6, '.3f')} ± {_f(r.sigma_inf_stderr * 1e6, '.3f')}"
        mark = "!" if not r.ok else "*" if r.extrapolated else " "
        lines.append(
            f"{r.case:<22} {r.engine:<9} {_f(r.d32 * 1e4, '.3f'):>12} "
            f"{_f(r.sphericity, '.3f'):>6} "
            f"{kc:>15}{mark} {si:>19} {_f(r.r2, '.3f'):>6} {_f(r.k_c_fixed, '.3f'):>9} | "
            f"{_f(r.paper_d32 * 1e4, '.2f'):>9} {_f(r.paper_sphericity, '.3f'):>6} "
            f"{_f(r.paper_k_c, '.2f'):>5}"
        )
    lines.append("particles (name (shape) × count):")
    for _, r in table.iterrows():
        lines.append(f"  {r.case} [{r.engine}]: {r.types}")
    if (table["n_types"] > 1).any():
        lines.append("D32, zeta of several types: area-weighted, 6 sum(N V) / sum(N A)")
    if table["extrapolated"].any():
        lines.append("* series shorter than 3/k_c: k_c and sigma_inf are extrapolated")
    if not table["ok"].all():
        lines.append(
            "! fit not ok (transfers overshot, k_c undetermined or the charge flipped sign): "
            "why in RUN/analysis/fit.json 'message'"
        )
    lines.append("k_c fixed: fit with sigma_inf held at eps0 dW/(xi z) from run.json")
    if table["paper_k_c"].notna().any():
        lines.append(
            f"paper: Pei, Wu & Adams (2015) Tables 4 (same D_max) and 5 (same D_v); "
            f"analytic sigma_inf = {PAPER_SIGMA_INF * 1e6:.2f} uC/m2"
        )
    return "\n".join(lines)
