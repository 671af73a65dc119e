"""PNG plots of a controlled flight: command against actual for every actuator, and the attitude and body
rates with and without control.

The actuator plots read the flight software's records (``FlightSoftware(record=True).records``:
``{block name: [(t, {port: message})]}``), where every actuator writes an
:class:`~gncsim.gnc.messages.ActuatorState` at each of its samples. The comparison plot reads two flight
logs: the controlled flight and the same rocket flown with no flight software (``gncsim fly --plots``
flies both). Figures are drawn on :class:`matplotlib.figure.Figure` objects (no GUI backend, no global
state), as in :mod:`gncsim.analysis.plots`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["actuator_history", "plot_actuators", "plot_control_comparison", "tilt_from_launch_deg"]


def actuator_history(records: dict, flight: int = 0) -> dict[str, dict]:
    """Every actuator's recorded state as time series of one flight.

    Parameters
    ----------
    records : dict
        :attr:`gncsim.gnc.software.FlightSoftware.records`.
    flight : int
        Flight of the batch.

    Returns
    -------
    dict
        Block name → ``{"type": state class name, "t": (T,), field: (T, ...)}`` for every field of its
        :class:`~gncsim.gnc.messages.ActuatorState` messages (``commanded``, ``actual`` and the type's own).
        Blocks that wrote no actuator state are left out.
    """
    from dataclasses import fields

    from ..gnc.messages import ActuatorState

    out = {}
    for name, rows in records.items():
        states = [(t, msg) for t, ports in rows for msg in ports.values() if isinstance(msg, ActuatorState)]
        if not states:
            continue
        first = states[0][1]
        series = {"type": type(first).__name__, "t": np.array([t for t, _ in states])}
        for f in fields(first):
            if f.name == "t":
                continue
            series[f.name] = np.array([np.asarray(getattr(m, f.name))[flight] for _, m in states], dtype=float)
        out[name] = series
    return out


_CHANNELS = {"GimbalState": ("pitch gimbal", "yaw gimbal"), "WheelState": ("motor torque",)}
_UNITS = {"FinServoState": ("deg", True), "GimbalState": ("deg", True), "WheelState": ("N·m", False),
          "RcsState": ("valve", False)}


def _channel_names(kind: str, k: int) -> list[str]:
    if kind in _CHANNELS:
        return list(_CHANNELS[kind])[:k]
    word = {"FinServoState": "panel", "RcsState": "thruster"}.get(kind, "channel")
    return [f"{word} {j}" for j in range(k)]


def plot_actuators(records: dict, out_dir: str | Path, title: str = "", flight: int = 0) -> list[Path]:
    """Command against actual of every channel of every actuator, one PNG per actuator.

    Parameters
    ----------
    records : dict
        :attr:`gncsim.gnc.software.FlightSoftware.records` of a flight flown with ``record=True``.
    out_dir : str or Path
        Folder for the files (created if needed).
    title : str
        Prefix of the titles (the rocket name).
    flight : int
        Flight of the batch.

    Returns
    -------
    list of Path
        ``actuator_<name>.png`` per actuator: up to four channels one axis each (more share two axes,
        commanded and actual); a wheel adds its speed, an RCS the gas used. Angles in degrees; the time
        axis spans the samples where the actuator was commanded or moved.
    """
    from matplotlib.figure import Figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, h in actuator_history(records, flight).items():
        kind, t = h["type"], h["t"]
        unit, angle = _UNITS.get(kind, ("", False))
        scale = np.degrees(1.0) if angle else 1.0
        cmd, act = h["commanded"] * scale, h["actual"] * scale
        k = cmd.shape[1]
        labels = _channel_names(kind, k)
        extra = [key for key in ("speed", "propellant_used") if key in h]
        rows = (k if k <= 4 else 2) + len(extra)
        fig = Figure(figsize=(8, 2.2 * rows + 0.8))
        axes = np.atleast_1d(fig.subplots(rows, 1, sharex=True))
        step = kind == "RcsState"
        draw = (lambda ax, x, y, **kw: ax.step(x, y, where="post", **kw)) if step else \
            (lambda ax, x, y, **kw: ax.plot(x, y, **kw))
        if k <= 4:
            for j in range(k):
                ax = axes[j]
                draw(ax, t, cmd[:, j], label="commanded", lw=1.0, color="C0")
                draw(ax, t, act[:, j], label="actual", lw=1.0, color="C1", ls="--")
                ax.set_ylabel(f"{labels[j]} [{unit}]")
                ax.legend(fontsize=8, loc="upper right")
                ax.grid(alpha=0.3)
        else:
            for ax, values, which in ((axes[0], cmd, "commanded"), (axes[1], act, "actual")):
                offset = 1.2 if step else 0.0     # valves: one on/off trace above the other
                for j in range(k):
                    draw(ax, t, values[:, j] + offset * j, lw=0.8, label=labels[j] if k <= 8 else None)
                ax.set_ylabel(f"{which} [{unit}]")
                ax.grid(alpha=0.3)
                if k <= 8:
                    ax.legend(fontsize=7, loc="upper right", ncol=2)
        base = k if k <= 4 else 2
        for j, key in enumerate(extra):
            ax = axes[base + j]
            ax.plot(t, h[key], color="C2", lw=1.0)
            ax.set_ylabel("wheel speed [rad/s]" if key == "speed" else "gas used [kg]")
            ax.grid(alpha=0.3)
        size = max(float(np.max(np.abs(cmd), initial=0.0)), float(np.max(np.abs(act), initial=0.0)))
        moving = np.flatnonzero(np.any(np.abs(cmd) > 1e-6 * size, axis=1) | np.any(np.abs(act) > 1e-6 * size, axis=1))
        if moving.size:  # the span where the actuator did something (not the descent under the parachute)
            end = t[min(moving[-1] + 1, t.size - 1)]
            axes[-1].set_xlim(t[0], end + 0.05 * max(end - t[0], 1e-3))
        axes[-1].set_xlabel("time [s]")
        fig.suptitle(f"{title} — actuator {name}" if title else f"actuator {name}")
        fig.tight_layout()
        p = out / f"actuator_{name}.png"
        fig.savefig(p, dpi=110)
        paths.append(p)
    return paths


def tilt_from_launch_deg(log) -> np.ndarray:
    """Angle of the body x axis from its direction at the first row (the launch attitude), deg, per row.

    NaN under the parachute, where the log has no attitude.
    """
    from ..gnc.controllers.base import body_x_axis

    q = np.column_stack([log["q0"], log["q1"], log["q2"], log["q3"]])
    ok = np.all(np.isfinite(q), axis=1)
    tilt = np.full(q.shape[0], np.nan)
    if ok.any():
        axis = body_x_axis(q[ok])
        tilt[ok] = np.degrees(np.arccos(np.clip(axis @ axis[0], -1.0, 1.0)))
    return tilt


def plot_control_comparison(controlled, passive, out_dir: str | Path, title: str = "") -> Path:
    """Attitude and body rates of the controlled flight against the same rocket with no control.

    Parameters
    ----------
    controlled, passive : FlightLog
        The two flights' logs (:meth:`~gncsim.flight.log.BatchResult.flight_log`).
    out_dir : str or Path
        Folder for the file (created if needed).
    title : str
        Prefix of the title.

    Returns
    -------
    Path
        ``control_attitude.png``: the tilt of body x from its launch direction, and p, q, r, each with
        and without control, over the controlled flight's ascent.
    """
    from matplotlib.figure import Figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(8, 9))
    axes = fig.subplots(4, 1, sharex=True)
    for log, label, style in ((passive, "without control", dict(color="0.55", lw=1.0)),
                              (controlled, "with control", dict(color="C0", lw=1.2))):
        t = log["time_s"]
        axes[0].plot(t, tilt_from_launch_deg(log), label=label, **style)
        for ax, col in zip(axes[1:], ("p_radps", "q_radps", "r_radps")):
            ax.plot(t, np.degrees(log[col]), label=label, **style)
    for ax, text in zip(axes, ("tilt from launch [deg]", "p (roll) [deg/s]", "q (pitch) [deg/s]",
                               "r (yaw) [deg/s]")):
        ax.set_ylabel(text)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    t = controlled["time_s"]
    defined = np.flatnonzero(np.isfinite(controlled["q0"]))
    if defined.size > 1:  # the ascent: the attitude is not defined under a parachute
        axes[-1].set_xlim(t[defined[0]], t[defined[-1]])
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{title} — attitude with and without control" if title else "attitude with and without control")
    fig.tight_layout()
    p = out / "control_attitude.png"
    fig.savefig(p, dpi=110)
    return p
