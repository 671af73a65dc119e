"""Plots of the flight software: each sensor's raw output against the truth (paper Fig. 5), and the
navigation error with its ±3σ bounds (position, velocity, attitude, gyro and accelerometer biases).

Drawn on :class:`matplotlib.figure.Figure` objects (no GUI backend, no global state), from the flight
software's records (contract C2) and the tables of :func:`gncsim.flight.software_log.software_tables`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_sensors", "plot_navigation_errors", "plot_software"]

_AXES = ("x", "y", "z")


def _truth_series(records: dict, times, get) -> np.ndarray:
    """``get(truth)`` (flight 0) at every time of ``times`` (NaN where no truth was recorded)."""
    truths = {t: m["truth"] for t, m in records.get("plant", [])}
    out = []
    for t in times:
        tr = truths.get(float(t))
        out.append(np.asarray(get(tr), dtype=float).reshape(-1) if tr is not None else None)
    width = next((len(v) for v in out if v is not None), 1)
    return np.array([v if v is not None else np.full(width, np.nan) for v in out])


def _panels(fig, rows, cols):
    return fig.subplots(rows, cols, squeeze=False, sharex=True)


def plot_sensors(software, tables: dict, out_dir: Path, title: str = "") -> list[Path]:
    """One figure per sensor: its raw samples and the truth they measure, axis by axis (``sensor_<name>.png``)."""
    from matplotlib.figure import Figure

    from ..gnc.sensors import Barometer, Gps, Imu, Magnetometer
    from ..gnc.sensors.imu import imu_specific_force

    rec = software.records
    paths = []
    for block in software.blocks:
        table = tables.get(block.name)
        if table is None or not isinstance(block, (Imu, Gps, Barometer, Magnetometer)):
            continue
        t = table["t"]
        if isinstance(block, Imu):
            port = "imu"
            series = [("angular_rate", "body rate, deg/s", math.degrees(1.0), lambda tr: tr.omega_body[0]),
                      ("specific_force", "specific force, m/s²", 1.0,
                       lambda tr, b=block: imu_specific_force(tr, b.station, b.offset)[0])]
        elif isinstance(block, Gps):
            port = "fix"
            series = [("position_enu", "antenna position ENU, m", 1.0, lambda tr, b=block: b.antenna(tr)[0][0]),
                      ("velocity_enu", "antenna velocity ENU, m/s", 1.0, lambda tr, b=block: b.antenna(tr)[1][0])]
        elif isinstance(block, Magnetometer):
            port = "mag"
            series = [("field_body", "field in body axes, nT", 1.0, lambda tr, b=block: b.true_field_body(tr)[0])]
        else:
            port = "baro"
            series = [("altitude", "height above the pad, m", 1.0, lambda tr: tr.altitude_agl[:1])]
        fig = Figure(figsize=(12, 3.2 * len(series)))
        axs = _panels(fig, len(series), 3 if len(series[0]) and series[0][0] != "altitude" else 1)
        for r, (field, label, scale, get) in enumerate(series):
            truth = _truth_series(rec, t, get)
            cols = [f"{port}.{field}_{a}" for a in _AXES] if f"{port}.{field}_x" in table.columns else [f"{port}.{field}"]
            for k, col in enumerate(cols):
                ax = axs[r][k]
                ax.plot(t, table[col] * scale, ".", ms=1.5, label="measured")
                ax.plot(t, truth[:, k] * scale, "-", lw=0.8, color="k", label="truth")
                ax.set_ylabel(f"{label} ({_AXES[k]})" if len(cols) == 3 else label)
                ax.grid(alpha=0.3)
            axs[r][0].legend(loc="best", fontsize=8)
        for ax in axs[-1]:
            ax.set_xlabel("time, s")
        fig.suptitle(f"{title}: {block.name} raw output against truth".strip(": "))
        path = out_dir / f"sensor_{block.name}.png"
        fig.savefig(path, dpi=110)
        paths.append(path)
    return paths


def plot_navigation_errors(software, tables: dict, out_dir: Path, title: str = "") -> list[Path]:
    """Estimation error and ±3σ of position, velocity, attitude and the biases (``navigation_errors.png``)."""
    from matplotlib.figure import Figure

    from ..gnc.navigation import ErrorStateEkf

    ekf = next((b for b in software.blocks if isinstance(b, ErrorStateEkf)), None)
    if ekf is None or ekf.name not in tables:
        return []
    tab = tables[ekf.name]
    t = tab["t"]
    gyro_truth = ekf.imu.gyro.bias * ekf.gyro_gain
    accel_truth = ekf.imu.accelerometer.bias * ekf.accel_gain
    rows = [("position", "position error, m", 1.0, lambda a: tab[f"estimate.error_position_{a}"]),
            ("velocity", "velocity error, m/s", 1.0, lambda a: tab[f"estimate.error_velocity_{a}"]),
            ("attitude", "attitude error, deg", math.degrees(1.0), lambda a: tab[f"estimate.error_attitude_{a}"]),
            ("gyro_bias", "gyro bias error, deg/s", math.degrees(1.0),
             lambda a: gyro_truth[_AXES.index(a)] - tab[f"filter.gyro_bias_{a}"]),
            ("accel_bias", "accel. bias error, m/s²", 1.0,
             lambda a: accel_truth[_AXES.index(a)] - tab[f"filter.accel_bias_{a}"])]
    fig = Figure(figsize=(13, 14))
    axs = _panels(fig, len(rows), 3)
    for r, (key, label, scale, err) in enumerate(rows):
        for k, a in enumerate(_AXES):
            ax = axs[r][k]
            s = 3.0 * tab[f"estimate.sigma_{key}_{a}"] * scale
            ax.fill_between(t, -s, s, color="C0", alpha=0.2, lw=0, label="±3σ")
            ax.plot(t, err(a) * scale, lw=0.8, color="C3", label="error")
            ax.set_ylabel(f"{label} ({a})")
            ax.grid(alpha=0.3)
    axs[0][0].legend(loc="best", fontsize=8)
    for ax in axs[-1]:
        ax.set_xlabel("time, s")
    fig.suptitle(f"{title}: navigation error (truth − estimate) and ±3σ".strip(": ")
                 + " (bias truth: the IMU's constant bias)")
    path = out_dir / "navigation_errors.png"
    fig.savefig(path, dpi=110)
    return [path]


def plot_software(software, tables: dict, out_dir: str | Path, title: str = "") -> list[Path]:
    """The sensor figures and the navigation-error figure; returns the files written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return plot_sensors(software, tables, out, title) + plot_navigation_errors(software, tables, out, title)
