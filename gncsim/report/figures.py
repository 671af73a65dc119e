"""Figures of the HTML report, embedded as ``data:`` URIs so that the page needs no other file.

* :func:`png_file_uri` — a PNG written by a command (``--plots``, Monte Carlo plots), checked and embedded;
* :func:`figure_uri` — a matplotlib figure drawn for the report (thrust curve, aerodynamics, histograms);
* the figure builders :func:`thrust_figure`, :func:`aero_figure`, :func:`histogram_figure`.
"""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GncsimInputError

__all__ = ["Figure", "PNG_SIGNATURE", "png_file_uri", "figure_uri", "thrust_figure", "aero_figure",
           "histogram_figure"]

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_DPI = 100


@dataclass(frozen=True)
class Figure:
    """One embedded figure: its ``data:`` URI, caption and the file it came from (if any)."""

    uri: str
    caption: str
    source: str = ""


def png_file_uri(path: str | Path) -> str:
    """The PNG file ``path`` as a ``data:image/png;base64`` URI.

    Raises
    ------
    GncsimInputError
        If the file is not a PNG image (a truncated or corrupt plot would be a broken image in the report).
    """
    path = Path(path)
    data = path.read_bytes()
    if not data.startswith(PNG_SIGNATURE) or b"IEND" not in data[-32:]:
        raise GncsimInputError("not a complete PNG image", file=path)
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def figure_uri(fig) -> str:
    """Render a matplotlib figure to a PNG ``data:`` URI and close it."""
    plt = _plt()
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=_DPI)
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def thrust_figure(time_s: np.ndarray, thrust_n: np.ndarray, title: str) -> str:
    """Thrust curve (N against s) as a ``data:`` URI."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    ax.plot(time_s, thrust_n, color="tab:red", lw=1.5)
    ax.fill_between(time_s, thrust_n, color="tab:red", alpha=0.15)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("thrust [N]")
    ax.set_title(title, fontsize=10)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    return figure_uri(fig)


def aero_figure(mach: np.ndarray, cn_alpha: np.ndarray, cp_m: np.ndarray, ca_off: np.ndarray, ca_on: np.ndarray,
                cg_wet: float, cg_dry: float) -> str:
    """CNα, centre of pressure and axial coefficient against Mach, as a ``data:`` URI."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(10.5, 3.2))
    axes[0].plot(mach, cn_alpha, marker=".")
    axes[0].set_ylabel("CNα [1/rad]")
    axes[1].plot(mach, cp_m, marker=".", label="CP")
    axes[1].axhline(cg_wet, color="k", ls="--", lw=1, label="CG wet")
    axes[1].axhline(cg_dry, color="0.5", ls=":", lw=1, label="CG dry")
    axes[1].set_ylabel("station from nose tip [m]")
    axes[1].legend(fontsize=8)
    axes[2].plot(mach, ca_off, marker=".", label="power off")
    axes[2].plot(mach, ca_on, marker=".", label="power on")
    axes[2].set_ylabel("CA at α = 0")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("Mach")
        ax.grid(alpha=0.3)
    return figure_uri(fig)


def histogram_figure(values: np.ndarray, label: str) -> str:
    """Histogram of one Monte Carlo outcome with its mean and 5th/95th percentiles."""
    plt = _plt()
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    fig, ax = plt.subplots(figsize=(4.6, 2.9))
    if x.size:
        ax.hist(x, bins=max(8, min(50, int(np.sqrt(x.size)))), color="tab:blue", alpha=0.8)
        for v, ls in ((x.mean(), "-"), (np.percentile(x, 5), "--"), (np.percentile(x, 95), "--")):
            ax.axvline(v, color="k", ls=ls, lw=1)
    ax.set_xlabel(label)
    ax.set_ylabel("samples")
    ax.grid(alpha=0.3)
    return figure_uri(fig)
