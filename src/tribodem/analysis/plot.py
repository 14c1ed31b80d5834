"""Figures in the spirit of Pei, Wu & Adams (2015) Figs 8, 11-18 (matplotlib, Agg).

Plot functions take results and an ``Axes`` and draw; they compute nothing beyond unit
scaling for display (C → nC, C/m² → µC/m², C/kg → µC/kg) and never call ``show()``.
The ``figure_*`` helpers compose them into the figures ``tribodem analyse`` saves: each is
a :class:`matplotlib.figure.Figure` with its own Agg canvas, so ``savefig`` works headless
and importing this module leaves the process's matplotlib backend alone (no
``matplotlib.use``, no pyplot).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Normalize, TwoSlopeNorm
from matplotlib.figure import Figure

from tribodem.analysis.base import SphereFrame
from tribodem.analysis.fit import ChargingFit
from tribodem.analysis.polar import PolarGrid

__all__ = [
    "figure_charge_maps",
    "figure_charging",
    "figure_compare",
    "figure_primary_charge",
    "figure_radial_profile",
    "figure_sphere_maps",
    "figure_tau",
    "plot_charging",
    "plot_polar_map",
    "plot_primary_charge",
    "plot_radial_profile",
    "plot_sphere_map",
    "plot_tau",
]

NANO, MICRO = 1e9, 1e6
CMAP = "viridis"
_PREFIXES = ((1e-15, "f"), (1e-12, "p"), (1e-9, "n"), (1e-6, "µ"), (1e-3, "m"), (1.0, ""))


def _figure(**kwargs: Any) -> Figure:
    """A :class:`~matplotlib.figure.Figure` drawn by its own Agg canvas (headless, no pyplot)."""
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def si_scale(values: np.ndarray, unit: str) -> tuple[float, str]:
    """Display factor and unit label with an SI prefix that keeps |values| in [1, 1000)."""
    finite = np.abs(np.asarray(values, dtype=np.float64))
    finite = finite[np.isfinite(finite)]
    top = float(finite.max()) if finite.size else 0.0
    factor, prefix = _PREFIXES[-1]
    for f, p in _PREFIXES:
        if top < f * 1000:
            factor, prefix = f, p
            break
    return 1.0 / factor, prefix + unit


def _norm(values: np.ndarray) -> Normalize:
    """A colour norm for charge: diverging about 0 when values have both signs."""
    finite = np.asarray(values)[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if lo < 0 < hi and min(-lo, hi) > 0.05 * max(-lo, hi):
        m = max(-lo, hi)
        return TwoSlopeNorm(0.0, -m, m)
    if lo == hi:
        hi = lo + (abs(lo) or 1.0)
    return Normalize(min(lo, 0.0) if lo >= 0 else lo, hi)


def plot_polar_map(
    ax: Axes,
    grid: PolarGrid,
    sigma: np.ndarray,
    norm: Normalize | None = None,
    title: str = "",
    cmap: str = CMAP,
):
    """Draw σ_g (n_radial, n_angular) [C/m²] on a polar ``ax``, in µC/m² (Figs 11-12).

    θ = 0 points along +y (right), +z is up: the view along the drum axis x.
    Returns the QuadMesh, for a colour bar.
    """
    theta, r = np.meshgrid(grid.theta_edges, grid.r_edges * 1e3)
    mesh = ax.pcolormesh(
        theta,
        r,
        np.asarray(sigma) * MICRO,
        cmap=cmap,
        norm=norm or _norm(np.asarray(sigma) * MICRO),
        shading="flat",
    )
    ax.set_ylim(0, grid.radius * 1e3)
    ax.set_yticks(grid.r_edges[1:] * 1e3)
    ax.set_yticklabels([])
    ax.set_xticks(np.deg2rad([0, 90, 180, 270]))
    ax.set_xticklabels(["+y", "+z", "−y", "−z"], fontsize=8)
    ax.grid(True, color="0.6", lw=0.5, alpha=0.6)
    if title:
        ax.set_title(title, fontsize=10, pad=8)
    return mesh


def plot_sphere_map(
    ax: Axes,
    frame: SphereFrame,
    radius: float,
    norm: Normalize | None = None,
    title: str = "",
    cmap: str = CMAP,
):
    """Primary-sphere centres projected on y-z, coloured by charge in fC (Fig. 8 A-A view)."""
    q = frame.q * 1e15
    order = np.argsort(q)
    sc = ax.scatter(
        frame.y[order] * 1e3,
        frame.z[order] * 1e3,
        c=q[order],
        s=6,
        cmap=cmap,
        norm=norm or _norm(q),
        linewidths=0,
    )
    circle = np.linspace(0, 2 * np.pi, 200)
    ax.plot(radius * 1e3 * np.cos(circle), radius * 1e3 * np.sin(circle), color="0.3", lw=1)
    ax.set_aspect("equal")
    lim = radius * 1e3 * 1.05
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("y (mm)")
    ax.set_ylabel("z (mm)")
    if title:
        ax.set_title(title, fontsize=10)
    return sc


def plot_charging(
    ax: Axes,
    t: np.ndarray,
    values: np.ndarray,
    *,
    scale: float = 1.0,
    ylabel: str = "",
    label: str | None = None,
    fit: ChargingFit | None = None,
    fit_scale: float | None = None,
    fit_label: str = "fit, eq. 9",
    style: str = "o",
    color: str | None = None,
    fit_style: str = "-",
) -> None:
    """A charging curve (Figs 13-16): ``values`` × ``scale`` vs t, with an optional eq. 9 fit."""
    t = np.asarray(t)
    every = max(1, t.size // 60)
    line = ax.plot(
        t[::every],
        np.asarray(values)[::every] * scale,
        style,
        ms=3.5,
        mfc="none",
        label=label,
        color=color,
    )[0]
    if fit is not None and fit.ok:
        tt = np.linspace(0.0, float(t.max()), 300)
        ax.plot(
            tt,
            fit.predict(tt) * (fit_scale or scale),
            fit_style,
            lw=1.5,
            color=line.get_color(),
            label=fit_label,
        )
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.set_xlim(left=0)
    ax.grid(True, alpha=0.3)


def plot_tau(ax: Axes, t: np.ndarray, tau: np.ndarray, label: str | None = None) -> None:
    """τ(t) in % (Fig. 18), with the paper's 5 % line."""
    ax.plot(t, np.asarray(tau) * 100, "-", lw=1.2, label=label)
    ax.axhline(5, color="0.4", ls=":", lw=1, label="5 %")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("τ (%)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)


def plot_primary_charge(
    ax: Axes,
    frame: SphereFrame,
    mean_by_index: np.ndarray | None = None,
    labels: Sequence[int] | None = None,
) -> None:
    """Charge of each primary sphere vs its index for some particles (Fig. 17), in fC.

    ``labels`` are the particles to draw (default: the first six); ``mean_by_index``
    (q̄_si of this frame [C], from ``ChargeTimeSeries``) is drawn as a thick line.
    """
    pick = np.unique(frame.labels)[:6] if labels is None else labels
    for lab in pick:
        sel = frame.labels == lab
        order = np.argsort(frame.index[sel])
        ax.plot(
            frame.index[sel][order] + 1,
            frame.q[sel][order] * 1e15,
            "o-",
            ms=3,
            lw=0.8,
            alpha=0.8,
            label=f"particle {lab}",
        )
    if mean_by_index is not None:
        idx = np.arange(1, len(mean_by_index) + 1)
        ax.plot(idx, np.asarray(mean_by_index) * 1e15, "k-", lw=2.5, label="mean q̄_si")
    ax.set_xlabel("primary-sphere index i")
    ax.set_ylabel("q_si (fC)")
    ax.set_xticks(np.arange(1, int(frame.index.max(initial=0)) + 2))
    ax.grid(True, alpha=0.3)


def plot_radial_profile(
    ax: Axes,
    grid: PolarGrid,
    times: Sequence[float],
    values: np.ndarray,
    scale: float = MICRO,
    ylabel: str = "ring σ (µC/m²)",
) -> None:
    """A per-ring quantity (n_times, n_radial) × ``scale`` vs ring-centre radius at several
    times: drum wall on the right, drum axis on the left."""
    rc = 0.5 * (grid.r_edges[1:] + grid.r_edges[:-1]) * 1e3
    for t, prof in zip(times, values, strict=True):
        ax.plot(rc, np.asarray(prof) * scale, "o-", ms=4, label=f"t = {t:.2f} s")
    ax.axvline(grid.radius * 1e3, color="0.4", lw=1)
    ax.set_xlim(0, grid.radius * 1e3 * 1.02)
    ax.set_xlabel("ring centre radius (mm); drum wall at right edge")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


# ---------------------------------------------------------------------------- figures


def _map_grid(n: int) -> tuple[int, int]:
    cols = min(n, 4) if n != 4 else 2
    return -(-n // cols), cols


def figure_charge_maps(
    grid: PolarGrid, times: Sequence[float], sigma: np.ndarray, title: str = ""
) -> Figure:
    """Polar σ_g maps at chosen times sharing one colour scale (Figs 11-12)."""
    n = len(times)
    rows, cols = _map_grid(n)
    fig = _figure(figsize=(3.4 * cols + 1.2, 3.4 * rows + 0.6), layout="constrained")
    norm = _norm(np.asarray(sigma) * MICRO)
    mesh = None
    for k, (t, s) in enumerate(zip(times, sigma, strict=True)):
        ax = fig.add_subplot(rows, cols, k + 1, projection="polar")
        mesh = plot_polar_map(ax, grid, s, norm=norm, title=f"t = {t:.2f} s")
    if mesh is not None:
        fig.colorbar(mesh, ax=fig.axes, shrink=0.8, label="σ_g (µC/m²)")
    fig.suptitle(title or "charge density in the drum cross-section (view along x)")
    return fig


def figure_sphere_maps(frames: Sequence[SphereFrame], radius: float, title: str = "") -> Figure:
    """Primary-sphere charge scatter at chosen times (Fig. 8), one colour scale."""
    n = len(frames)
    rows, cols = _map_grid(n)
    fig = _figure(figsize=(3.3 * cols + 1.2, 3.3 * rows + 0.6), layout="constrained")
    norm = _norm(np.concatenate([f.q for f in frames]) * 1e15)
    sc = None
    for k, f in enumerate(frames):
        ax = fig.add_subplot(rows, cols, k + 1)
        sc = plot_sphere_map(ax, f, radius, norm=norm, title=f"t = {f.time:.2f} s")
    if sc is not None:
        fig.colorbar(sc, ax=fig.axes, shrink=0.8, label="primary-sphere charge (fC)")
    fig.suptitle(title or "primary-sphere charge, centres projected on y-z")
    return fig


def figure_charging(
    table, fit: ChargingFit | None, fit_fixed: ChargingFit | None = None, title: str = ""
) -> Figure:
    """Total charge, q/m and σ_p with the eq. 9 fit (Figs 13, 14, 15)."""
    fig = _figure(figsize=(13, 4), layout="constrained")
    axs = fig.subplots(1, 3)
    t = table["time"].to_numpy()
    q = table["particle_charge"].to_numpy()
    qs, qunit = si_scale(q, "C")
    plot_charging(axs[0], t, q, scale=qs, ylabel=f"charge ({qunit})", label="particles (dump)")
    wall = table["wall_charge"].to_numpy()
    if np.isfinite(wall).any():
        plot_charging(
            axs[0], t, -wall, scale=qs, ylabel=f"charge ({qunit})", label="−drum (log)", style="-"
        )
    axs[0].legend(fontsize=8)
    axs[0].set_title("charge accumulation (Fig. 13)", fontsize=10)
    qm = table["charge_to_mass"].to_numpy()
    ms, munit = si_scale(qm, "C/kg")
    plot_charging(axs[1], t, qm, scale=ms, ylabel=f"charge-to-mass ratio ({munit})")
    axs[1].set_title("charge-to-mass ratio (Fig. 14)", fontsize=10)
    plot_charging(
        axs[2],
        t,
        table["sigma_mean"].to_numpy(),
        scale=MICRO,
        ylabel="σ_p (µC/m²)",
        label="σ_p",
        fit=fit,
        fit_label=_fit_label(fit),
    )
    if fit_fixed is not None and fit_fixed.ok:
        tt = np.linspace(0.0, float(t.max()), 300)
        axs[2].plot(
            tt,
            fit_fixed.predict(tt) * MICRO,
            "--",
            color="0.35",
            lw=1.2,
            label=_fit_label(fit_fixed, fixed=True),
        )
        axs[2].axhline(fit_fixed.sigma_inf * MICRO, color="0.6", ls=":", lw=1, label="ε0 ΔW/(ξ z)")
    if fit is not None and not fit.ok:
        axs[2].text(
            0.03,
            0.88,
            "free eq. 9 fit not ok\n(why: fit.json message)",
            transform=axs[2].transAxes,
            va="top",
            fontsize=8,
            color="0.3",
        )
    axs[2].legend(fontsize=8, loc="best")
    axs[2].set_title("mean surface charge density (Fig. 15)", fontsize=10)
    if title:
        fig.suptitle(title)
    return fig


def _fit_label(fit: ChargingFit | None, fixed: bool = False) -> str:
    if fit is None or not fit.ok:
        return "fit not ok"
    s = f"k_c = {fit.k_c:.3g} ± {fit.k_c_stderr:.2g} s⁻¹"
    s += ", σ_∞ fixed" if fixed else f", σ_∞ = {fit.sigma_inf * MICRO:.3g} µC/m²"
    return s + (" (extrap.)" if fit.extrapolated else "")


def figure_tau(t: np.ndarray, tau: np.ndarray, title: str = "") -> Figure:
    """τ(t) (Fig. 18)."""
    fig = _figure(figsize=(6, 4), layout="constrained")
    ax = fig.subplots()
    plot_tau(ax, t, tau, label="τ")
    ax.legend(fontsize=8)
    ax.set_title(title or "relative intra-particle charge deviation (Fig. 18)", fontsize=10)
    return fig


def figure_primary_charge(
    frame: SphereFrame,
    mean_by_index: np.ndarray | None = None,
    labels: Sequence[int] | None = None,
    title: str = "",
) -> Figure:
    """Charge per primary-sphere index for a few particles (Fig. 17)."""
    fig = _figure(figsize=(6.5, 4.2), layout="constrained")
    ax = fig.subplots()
    plot_primary_charge(ax, frame, mean_by_index, labels)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(title or f"intra-particle charge at t = {frame.time:.2f} s (Fig. 17)", fontsize=10)
    return fig


def figure_radial_profile(
    grid: PolarGrid,
    times: Sequence[float],
    radial_sigma: np.ndarray,
    radial_mean_charge: np.ndarray,
    title: str = "",
) -> Figure:
    """Radial profiles at several times: ring σ and mean charge per primary sphere."""
    fig = _figure(figsize=(11, 4), layout="constrained")
    axs = fig.subplots(1, 2)
    plot_radial_profile(axs[0], grid, times, radial_sigma)
    axs[0].set_title("Σq per ring / ring area", fontsize=10)
    plot_radial_profile(
        axs[1],
        grid,
        times,
        radial_mean_charge,
        scale=1e15,
        ylabel="mean primary-sphere charge (fC)",
    )
    axs[1].set_title("mean charge of the primary spheres in each ring", fontsize=10)
    axs[1].legend(fontsize=8)
    fig.suptitle(title or "radial charge profile (near wall vs centre)")
    return fig


def figure_compare(
    series: Sequence[tuple[str, np.ndarray, np.ndarray, ChargingFit | None]],
    tau: Sequence[np.ndarray] | None = None,
    title: str = "",
) -> Figure:
    """σ_p(t) of several runs with their fits (Figs 15-16) and, given ``tau`` (one array
    per run, same times), their τ(t) beside it (Fig. 18)."""
    fig = _figure(figsize=(13 if tau is not None else 7, 4.5), layout="constrained")
    axs = fig.subplots(1, 2 if tau is not None else 1, squeeze=False)[0]
    markers = "osd^v<>ph*"
    for k, (label, t, sigma, fit) in enumerate(series):
        kc = f" (k_c = {fit.k_c:.3g} s⁻¹)" if fit is not None and fit.ok else ""
        plot_charging(
            axs[0],
            t,
            sigma,
            scale=MICRO,
            ylabel="σ_p (µC/m²)",
            label=label + kc,
            fit=fit,
            fit_label="_nolegend_",
            style=markers[k % len(markers)],
            color=f"C{k % 10}",
        )
    axs[0].legend(fontsize=8, loc="lower right")
    axs[0].set_title("mean surface charge density, lines: eq. 9 fits (Figs 15-16)", fontsize=10)
    if tau is not None:
        for k, ((label, t, _, _), tk) in enumerate(zip(series, tau, strict=True)):
            axs[1].plot(t, np.asarray(tk) * 100, "-", lw=1.2, color=f"C{k % 10}", label=label)
        axs[1].axhline(5, color="0.4", ls=":", lw=1, label="5 %")
        axs[1].set_xlabel("t (s)")
        axs[1].set_ylabel("τ (%)")
        axs[1].set_xlim(left=0)
        axs[1].set_ylim(bottom=0)
        axs[1].grid(True, alpha=0.3)
        axs[1].legend(fontsize=8)
        axs[1].set_title("intra-particle charge deviation τ (Fig. 18)", fontsize=10)
    if title:
        fig.suptitle(title)
    return fig
