"""Plots of Monte Carlo runs and sweeps (matplotlib, written to files).

* :func:`plot_landing` — landing points with the 50/95/99 % dispersion ellipses;
* :func:`plot_apogee_histogram` — apogee histogram with its mean and 5th/95th percentiles;
* :func:`plot_trajectories` — 3-D trajectories of a subset of samples;
* :func:`plot_sweep` — an outcome against one swept parameter (line) or two (heat map).

The figures are :class:`matplotlib.figure.Figure` objects written with
``savefig``: no GUI backend and no change to matplotlib's global state.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from matplotlib.figure import Figure

from .plots import equal_scale_3d
from .statistics import Ellipse, ellipse_points

__all__ = ["plot_landing", "plot_apogee_histogram", "plot_trajectories", "plot_sweep"]


def plot_landing(east, north, ellipses, path: str | Path, title: str = "Landing dispersion") -> Path:
    """Landing points (m, ENU, from the pad) with dispersion ellipses (dicts or :class:`Ellipse`)."""
    fig = Figure(figsize=(6.5, 6.0))
    ax = fig.subplots()
    ax.scatter(east, north, s=6, alpha=0.5, color="tab:blue", label="landing points")
    ax.plot([0], [0], marker="^", color="k", ms=9, ls="none", label="pad")
    colors = {0.5: "tab:green", 0.95: "tab:orange", 0.99: "tab:red"}
    for el in ellipses:
        el = el if isinstance(el, Ellipse) else Ellipse(**el)
        x, y = ellipse_points(el)
        ax.plot(x, y, color=colors.get(round(el.probability, 2), "tab:purple"),
                label=f"{el.probability:.0%} ellipse ({el.semi_major:.0f} × {el.semi_minor:.0f} m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)


def plot_apogee_histogram(apogee, path: str | Path, title: str = "Apogee") -> Path:
    """Histogram of apogees above ground (m) with the mean and the 5th/95th percentiles."""
    a = np.asarray(apogee, dtype=float)
    a = a[np.isfinite(a)]
    fig = Figure(figsize=(6.5, 4.0))
    ax = fig.subplots()
    ax.hist(a, bins=max(10, min(60, int(np.sqrt(a.size)) if a.size else 10)), color="tab:blue", alpha=0.8)
    if a.size:
        for v, ls, lab in ((a.mean(), "-", "mean"), (np.percentile(a, 5), "--", "p05"), (np.percentile(a, 95), "--", "p95")):
            ax.axvline(v, color="k", ls=ls, lw=1)
            ax.text(v, ax.get_ylim()[1] * 0.95, f" {lab} {v:.0f} m", fontsize=8, va="top")
    ax.set_xlabel("apogee above ground (m)")
    ax.set_ylabel("samples")
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)


def plot_trajectories(logs: dict, path: str | Path, title: str = "Trajectories") -> Path:
    """3-D trajectories (east, north, height above ground) of ``{sample: FlightLog}``."""
    fig = Figure(figsize=(7.0, 6.0))
    ax = fig.add_subplot(projection="3d")
    for i, log in sorted(logs.items()):
        ax.plot(log["x_east_m"], log["y_north_m"], log["altitude_agl_m"], lw=0.8, alpha=0.7)
    if logs:
        equal_scale_3d(ax, *(np.concatenate([log[c] for log in logs.values()])
                             for c in ("x_east_m", "y_north_m", "altitude_agl_m")))
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_zlabel("height (m)")
    ax.set_title(f"{title} ({len(logs)} samples)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)


def plot_sweep(result, path: str | Path, outcomes=("apogee_m", "landing_radius_m")) -> Path:
    """A line per outcome against one swept parameter, or a heat map per outcome for two."""
    axes = result.axes
    fig = Figure(figsize=(5.5 * len(outcomes), 4.2))
    subs = fig.subplots(1, len(outcomes), squeeze=False)
    for ax, name in zip(subs[0], outcomes):
        z = result.grid(name)
        if len(axes) == 1:
            ax.plot(axes[0].values, z, marker="o")
            ax.set_xlabel(axes[0].name)
            ax.set_ylabel(name)
            ax.grid(alpha=0.3)
        else:
            x, y = axes[1].values, axes[0].values
            mesh = ax.pcolormesh(x, y, z, shading="nearest", cmap="viridis")
            fig.colorbar(mesh, ax=ax, label=name)
            ax.set_xlabel(axes[1].name)
            ax.set_ylabel(axes[0].name)
        ax.set_title(name)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return Path(path)
