"""PNG plots of one flight: altitude, speed and Mach, attitude, 3-D trajectory, ground track.

The figures are drawn on :class:`matplotlib.figure.Figure` objects and written
with ``savefig``; this module never imports a GUI backend or changes
matplotlib's global state (the ``gncsim`` command chooses the Agg backend).

Rows where a column is NaN (the log leaves the attitude, the body rates and the
CG undefined under a parachute, where the descent is a point mass) are gaps
in the lines, not zeros.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_flight", "attitude_angles", "roll_angle", "unwrap_deg", "equal_scale_3d", "FLIGHT_PLOTS"]

#: Figures written by :func:`plot_flight`, in order.
FLIGHT_PLOTS = ("altitude", "speed_mach", "attitude", "trajectory_3d", "ground_track")


def unwrap_deg(angle_deg) -> np.ndarray:
    """An angle trace made continuous: steps of more than 180° between rows are taken as wraps.

    Parameters
    ----------
    angle_deg : array_like (N,)
        Angles in degrees, wrapped into any 360° interval; NaN rows are allowed.

    Returns
    -------
    ndarray (N,)
        The same angles plus multiples of 360° so that consecutive finite values
        differ by at most 180°; NaN rows stay NaN and are skipped, so a gap does
        not spoil the rows after it.

    Examples
    --------
    >>> unwrap_deg([170.0, -170.0, float("nan"), -150.0]).tolist()
    [170.0, 190.0, nan, 210.0]
    """
    a = np.array(angle_deg, dtype=float)
    ok = np.isfinite(a)
    a[ok] = np.degrees(np.unwrap(np.radians(a[ok])))
    return a


def roll_angle(time_s, p_radps) -> np.ndarray:
    """Roll angle about the body axis, deg: the integral of the body roll rate p from the first row.

    Unlike the roll of :func:`attitude_angles`, it has no singularity when the nose
    passes near the vertical (a rocket leaving a vertical rail), and it never wraps:
    a spinning rocket gives a steadily growing angle.

    Parameters
    ----------
    time_s : array_like (N,)
        Times of the rows, s.
    p_radps : array_like (N,)
        Body roll rate p, rad/s. NaN rows (no attitude under a parachute) are NaN in
        the result and add nothing; the angle carries on after a gap.

    Returns
    -------
    ndarray (N,)
        ∫ p dt by the trapezoidal rule over the rows, in degrees, 0 at the first
        finite row.

    Examples
    --------
    >>> import numpy as np
    >>> roll_angle([0.0, 1.0, 2.0, 3.0], np.radians([360.0, 360.0, np.nan, 360.0])).tolist()
    [0.0, 360.0, nan, 360.0]
    """
    t = np.asarray(time_s, dtype=float)
    p = np.asarray(p_radps, dtype=float)
    ok = np.flatnonzero(np.isfinite(p))
    out = np.full(p.shape, np.nan)
    if ok.size:
        tk, pk = t[ok], p[ok]
        steps = np.diff(tk) * (pk[1:] + pk[:-1]) / 2
        steps[np.diff(ok) > 1] = 0.0  # across a gap the rate is unknown: no step
        out[ok] = np.degrees(np.concatenate([[0.0], np.cumsum(steps)]))
    return out


def attitude_angles(q) -> np.ndarray:
    """Nose elevation, nose heading and roll angle of the body, deg, from q_IB.

    The angles are those of the launch rail: C_BI = R_x(roll) · C_rail(elevation, heading),
    where C_rail is the rail attitude of the README (body x along the nose, body y in
    the vertical plane of the nose, toward its heading, body z horizontal). On the
    rail they are the rail's ``elevation_deg`` and ``azimuth_deg`` and a roll of 0.
    The body axes come from the rows of C_BI(q) of eq. (6).

    Parameters
    ----------
    q : array_like (N, 4)
        Attitude quaternions q_IB, scalar first (the log columns ``q0``..``q3``).
        Rows may be NaN.

    Returns
    -------
    ndarray (N, 3)
        Columns: elevation of the nose above the horizon (+90° straight up);
        heading of the nose, clockwise from North like the rail azimuth; roll
        about body +x, positive by the right-hand rule (its rate is the body roll
        rate p when the nose does not move). Heading and roll are unwrapped
        (:func:`unwrap_deg`), so a spinning rocket gives a steadily growing roll,
        not a band between ±180°. With the nose straight up the heading of the
        nose is undefined; the heading is then that of body y and the roll 0,
        as on a vertical rail (and the first tilt after it sets the heading).
        NaN rows give NaN.

    Examples
    --------
    On a vertical rail of heading 0 (q_IB of its rail attitude):

    >>> import numpy as np
    >>> (np.round(attitude_angles([[np.sqrt(0.5), 0.0, -np.sqrt(0.5), 0.0]]), 9) + 0.0).tolist()
    [[90.0, 0.0, 0.0]]
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    q0, q1, q2, q3 = q.T
    # rows 1 and 2 of C_BI(q), eq. (6): the body x and y axes in ENU
    xb = np.column_stack([1 - 2 * (q2**2 + q3**2), 2 * (q1 * q2 + q0 * q3), 2 * (q1 * q3 - q0 * q2)])
    yb = np.column_stack([2 * (q1 * q2 - q0 * q3), 1 - 2 * (q1**2 + q3**2), 2 * (q2 * q3 + q0 * q1)])
    horizontal = np.hypot(xb[:, 0], xb[:, 1])
    elevation = np.arctan2(xb[:, 2], horizontal)
    # clockwise from North; with the nose straight up, the heading of body y (as on a vertical rail)
    heading = np.where(horizontal > 1e-9, np.arctan2(xb[:, 0], xb[:, 1]), np.arctan2(yb[:, 0], yb[:, 1]))
    d = np.column_stack([np.sin(heading), np.cos(heading), np.zeros_like(heading)])
    up = np.array([0.0, 0.0, 1.0])
    y_ref = np.sin(elevation)[:, None] * d - np.cos(elevation)[:, None] * up
    z_ref = np.cross(xb / np.linalg.norm(xb, axis=1, keepdims=True), y_ref)
    roll = np.arctan2(np.sum(yb * z_ref, axis=1), np.sum(yb * y_ref, axis=1))
    return np.column_stack([np.degrees(elevation), unwrap_deg(np.degrees(heading)), unwrap_deg(np.degrees(roll))])


def _phase_marks(ax, log) -> None:
    """Dashed lines at the phase changes, labelled without overlap.

    Labels that would collide with the previous one are moved one line down
    (up to four lines, then back to the top).
    """
    from ..dynamics.layout import PHASE_NAMES

    t, ph = log["time_s"], log["phase"].astype(int)
    t0, t1 = float(t[0]), float(t[-1])
    span = max(t1 - t0, 1e-9)
    last_end, level = -np.inf, 0
    for k in np.nonzero(np.diff(ph))[0]:
        tk = float(t[k + 1])
        name = PHASE_NAMES[ph[k + 1]]
        ax.axvline(tk, color="0.7", lw=0.8, ls="--", zorder=0)
        x, width = (tk - t0) / span, 0.011 * (len(name) + 2)  # label width, axes fraction
        right = x > 1.0 - width  # near the right edge the label goes left of its line
        left = x - width if right else x
        level = level + 1 if left < last_end and level < 3 else 0
        ax.annotate(f" {name} " if right else f" {name}", (tk, 0.98 - 0.075 * level),
                    xycoords=("data", "axes fraction"), va="top", ha="right" if right else "left",
                    fontsize=7, color="0.35")
        last_end = x if right else x + width


def equal_scale_3d(ax, x, y, z) -> None:
    """Give the three axes of a 3-D plot one scale, so that a small drift looks small.

    Parameters
    ----------
    ax : Axes3D
        The axes.
    x, y, z : array_like
        The plotted east, north and height values, m (NaN rows are ignored).
        The height axis starts at the ground (0) or below it.
    """
    pts = np.column_stack([x, y, z])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    half = max(float(np.max(hi - lo)) / 2, 1.0)
    mid = (lo + hi) / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    z0 = min(float(lo[2]), 0.0)  # the ground at the bottom
    ax.set_zlim(z0, z0 + 2 * half)
    ax.set_box_aspect((1, 1, 1))


def plot_flight(log, out_dir: str | Path, title: str = "") -> list[Path]:
    """Write the five flight plots of :data:`FLIGHT_PLOTS` as PNG files.

    Parameters
    ----------
    log : FlightLog
        The flight's time history (:meth:`~gncsim.flight.log.BatchResult.flight_log`).
    out_dir : str or Path
        Folder for the files; it is created if needed.
    title : str
        Prefix of each figure's title (the rocket name).

    Returns
    -------
    list of Path
        ``altitude.png`` (with the phases), ``speed_mach.png``, ``attitude.png``
        (nose elevation and heading of :func:`attitude_angles`, angle of attack,
        the roll angle of :func:`roll_angle` in turns, body rates), ``trajectory_3d.png``
        (equal scales on the three axes) and ``ground_track.png``.
    """
    from matplotlib.figure import Figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t = log["time_s"]
    paths = []

    def save(fig, name):
        fig.suptitle(f"{title} — {name.replace('_', ' ')}" if title else name.replace("_", " "))
        fig.tight_layout()
        p = out / f"{name}.png"
        fig.savefig(p, dpi=110)
        paths.append(p)

    fig = Figure(figsize=(8, 4.5))
    ax = fig.subplots()
    ax.plot(t, log["altitude_agl_m"], lw=1.5)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("altitude above ground [m]")
    ax.grid(alpha=0.3)
    _phase_marks(ax, log)
    save(fig, "altitude")

    fig = Figure(figsize=(8, 6))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    a1.plot(t, log["speed_mps"], label="speed")
    a1.plot(t, log["vz_up_mps"], label="vertical speed", lw=1)
    a1.set_ylabel("m/s")
    a1.legend(loc="center right")
    a1.grid(alpha=0.3)
    a2.plot(t, log["mach"], color="C2")
    a2.set_ylabel("Mach")
    a2.set_xlabel("time [s]")
    a2.grid(alpha=0.3)
    _phase_marks(a1, log)
    save(fig, "speed_mach")

    fig = Figure(figsize=(8, 8))
    a1, a2, a3 = fig.subplots(3, 1, sharex=True)
    ang = attitude_angles(np.column_stack([log["q0"], log["q1"], log["q2"], log["q3"]]))
    a1.plot(t, ang[:, 0], label="nose elevation above horizon", lw=1)
    a1.plot(t, ang[:, 1], label="nose heading (clockwise from North)", lw=1)
    a1.plot(t, log["alpha_deg"], label="angle of attack", lw=1, color="k")
    a1.set_ylabel("deg")
    a1.legend(fontsize=8, loc="best")
    a1.grid(alpha=0.3)
    a2.plot(t, roll_angle(t, log["p_radps"]) / 360.0, color="C4", lw=1)
    a2.set_ylabel("roll angle ∫p dt [turns]")
    a2.grid(alpha=0.3)
    for col, name in (("p_radps", "p (roll)"), ("q_radps", "q (pitch)"), ("r_radps", "r (yaw)")):
        a3.plot(t, np.degrees(log[col]), label=name, lw=1)
    a3.set_ylabel("body rate [deg/s]")
    a3.set_xlabel("time [s]")
    a3.legend(fontsize=8)
    a3.grid(alpha=0.3)
    defined = np.flatnonzero(np.isfinite(ang[:, 0]))
    if defined.size > 1:  # the attitude is not defined under a parachute: show where it is
        a1.set_xlim(t[defined[0]], t[defined[-1]])
    save(fig, "attitude")

    fig = Figure(figsize=(7, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(log["x_east_m"], log["y_north_m"], log["altitude_agl_m"], label="trajectory")
    ax.plot(log["x_east_m"], log["y_north_m"], np.zeros(len(t)), color="0.6", lw=0.8, label="ground track")
    ax.legend(fontsize=8, loc="upper left")
    equal_scale_3d(ax, log["x_east_m"], log["y_north_m"], log["altitude_agl_m"])
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_zlabel("altitude [m]")
    save(fig, "trajectory_3d")

    fig = Figure(figsize=(6, 6))
    ax = fig.subplots()
    ax.plot(log["x_east_m"], log["y_north_m"])
    ax.plot([0], [0], "k^", label="launch")
    ax.plot(log["x_east_m"][-1:], log["y_north_m"][-1:], "rx", label="landing")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend()
    save(fig, "ground_track")
    return paths
