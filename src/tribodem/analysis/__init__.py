"""Charge analysis of tribodem runs: dump/log parsing, reductions, fits and figures.

Public surface (docs/model.md#analyses; Pei, Wu & Adams 2015 §§3-4):

- parsing: :func:`iter_dump_frames`, :func:`read_dump`, :func:`read_thermo`,
  :func:`load_manifest`;
- reductions: :func:`intra_particle_deviation`, :func:`primary_index`,
  :class:`PolarGrid`, :func:`polar_charge_map`;
- analysis classes (MDAnalysis style, ``X(run).run().results``): :class:`RunData`,
  :class:`ChargeTimeSeries`, :class:`PolarChargeMaps`, :class:`ChargeSnapshots`,
  :func:`run_analyses`;
- fit: :func:`fit_charging` (eq. 9) returning :class:`ChargingFit`;
- the whole pipeline behind ``tribodem analyse``: :func:`analyse_run`.

Plotting lives in :mod:`tribodem.analysis.plot` (imports matplotlib; not imported here).
"""

from tribodem.analysis.base import AnalysisBase, Results, RunData, SphereFrame, run_analyses
from tribodem.analysis.dump import DumpFrame, DumpWarning, iter_dump_frames, read_dump
from tribodem.analysis.fit import ChargingFit, charging_curve, fit_charging
from tribodem.analysis.manifest import RunManifest, load_manifest
from tribodem.analysis.maps import PolarChargeMaps
from tribodem.analysis.pipeline import AnalysisSummary, analyse_run
from tribodem.analysis.polar import PolarGrid, PolarMap, polar_charge_map
from tribodem.analysis.reductions import (
    intra_particle_deviation,
    particle_labels,
    particle_sums,
    primary_index,
)
from tribodem.analysis.snapshots import ChargeSnapshots
from tribodem.analysis.thermo import ThermoLog, read_thermo
from tribodem.analysis.timeseries import ChargeTimeSeries

__all__ = [
    "AnalysisBase",
    "AnalysisSummary",
    "ChargeSnapshots",
    "ChargeTimeSeries",
    "ChargingFit",
    "DumpFrame",
    "DumpWarning",
    "PolarChargeMaps",
    "PolarGrid",
    "PolarMap",
    "Results",
    "RunData",
    "RunManifest",
    "SphereFrame",
    "ThermoLog",
    "analyse_run",
    "charging_curve",
    "fit_charging",
    "intra_particle_deviation",
    "iter_dump_frames",
    "load_manifest",
    "particle_labels",
    "particle_sums",
    "polar_charge_map",
    "primary_index",
    "read_dump",
    "read_thermo",
    "run_analyses",
]
