"""Plots of a design: the reference against the open-loop 6-DOF flight, gains and poles against the velocity
fraction, and a Bode plot of the loop at every breakpoint."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_design"]


def plot_design(result, folder) -> list:
    """Write ``reference.png``, ``gains_poles.png`` and ``bode_<j>.png`` into ``folder``; the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import control
    import matplotlib.pyplot as plt

    out = []
    ref, ol = result.reference, result.open_loop
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    ax[0].plot(ol.planar[:, 0], ol.planar[:, 1], label="open loop (6-DOF)")
    ax[0].plot(ref["x"][:, 0], ref["x"][:, 1], "--", label="reference")
    ax[0].set(xlabel="distance along the heading, m", ylabel="height ASL, m")
    ax[1].plot(ol.t, np.degrees(ol.planar[:, 4]), label="open loop")
    ax[1].plot(ref["t"], np.degrees(ref["x"][:, 4]), "--", label="reference")
    ax[1].set(xlabel="t, s", ylabel="tilt θ, deg")
    ax[2].plot(ref["t"], np.degrees(ref["u"]))
    ax[2].set(xlabel="t, s", ylabel="yaw command, deg")
    ax[0].legend()
    fig.tight_layout()
    fig.savefig(folder / "reference.png", dpi=110)
    plt.close(fig)
    out.append(folder / "reference.png")
    f = [b["velocity_fraction"] for b in result.breakpoints]
    K = np.array([b["K"] for b in result.breakpoints])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(f, K[:, 0], "o-", label="K yaw_angle")
    ax[0].plot(f, K[:, 1], "s-", label="K yaw_rate")
    if all("roll" in b for b in result.breakpoints):
        Kr = np.array([b["roll"]["K"] for b in result.breakpoints])
        ax[0].plot(f, Kr[:, 0], "^-", label="K roll_angle")
        ax[0].plot(f, Kr[:, 1], "v-", label="K roll_rate")
        ax[0].set_yscale("log")
    ax[0].set(xlabel="velocity fraction", ylabel="gain")
    ax[0].legend()
    for b in result.breakpoints:
        p = np.array(b["poles"])
        ax[1].scatter(np.full(len(p), b["velocity_fraction"]), p[:, 0], s=12, c="C0")
        if "roll" in b:
            p = np.array(b["roll"]["poles"])
            ax[1].scatter(np.full(len(p), b["velocity_fraction"]), p[:, 0], s=12, c="C3", marker="^")
    ax[1].set(xlabel="velocity fraction", ylabel="closed-loop pole real part, 1/s")
    fig.tight_layout()
    fig.savefig(folder / "gains_poles.png", dpi=110)
    plt.close(fig)
    out.append(folder / "gains_poles.png")
    w = np.logspace(-1, 3, 300)
    for j, b in enumerate(result.breakpoints):
        lm = b["linear"]
        loop = control.ss(lm.A_att, lm.B_att, np.asarray([b["K"]]) @ lm.C_att, np.zeros((1, 1)))
        resp = control.frequency_response(loop, w)
        mag, phase = np.abs(resp.complex).ravel(), np.unwrap(np.angle(resp.complex).ravel())
        fig, ax = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
        ax[0].semilogx(w, 20 * np.log10(mag))
        ax[0].set(ylabel="|L|, dB", title=f"breakpoint {j}: f = {b['velocity_fraction']:.3f}, "
                                           f"GM {b['gain_margin_db']:.1f} dB, PM {b['phase_margin_deg']:.1f}°")
        ax[1].semilogx(w, np.degrees(phase))
        ax[1].set(xlabel="ω, rad/s", ylabel="phase, deg")
        fig.tight_layout()
        fig.savefig(folder / f"bode_{j:02d}.png", dpi=90)
        plt.close(fig)
        out.append(folder / f"bode_{j:02d}.png")
    return out
