"""Comparing a simulated flight with a measured one (``gncsim compare``).

After every launch a team overlays the simulation on what the altimeter
recorded and reads off the differences at the moments that matter. This
module does both:

* :func:`compare_flight` gives the errors at apogee (altitude and time), at
  the largest vertical speed (value and time), at the largest acceleration
  (over the span of the measured acceleration) and at landing (time, and
  vertical speed when the log has a vertical speed);
* :func:`comparison_table` prints them as a text table (rich, as every
  table of the commands) and
  :meth:`ComparisonResult.to_dict` as JSON-ready data;
* :func:`plot_comparison` writes a PNG with three stacked panels against
  time: altitude, vertical speed and acceleration, simulation and log
  overlaid.

Every error is *simulated minus measured*; the relative error divides it by
the magnitude of the measured value.

Measured landing. Altimeters often keep logging on the ground, so the last
sample is not the landing. The measured landing is the first sample after
apogee whose altitude is within ``landing_margin_m`` (1 m) of the final
altitude of the log (or of the ground, if the log ends below it); its
vertical speed is the mean of the five vertical-speed samples up to that
instant.

Acceleration. A log's acceleration is either derived from its vertical speed
(a vertical acceleration) or read from an accelerometer (a specific force
along the body axis: it reads about +1 g on the pad and counts no gravity).
The simulated series is chosen to match: ``az_up_mps2`` for the first, the
axial specific force ``(thrust + axial aerodynamic force) / mass`` for the
second (under a parachute, the drag over the mass). ``acceleration="auto"``
takes the first when the log's mapping derived the acceleration and the
second otherwise.

Time offset. ``time_offset_s`` must be finite and at most
:data:`MAX_TIME_OFFSET_S` (a day) either way (:func:`check_time_offset`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from gncsim.analysis.measured_log import MeasuredLog
from gncsim.dynamics import layout as L
from gncsim.errors import GncsimInputError

__all__ = [
    "QUANTITIES",
    "MAX_TIME_OFFSET_S",
    "QuantityComparison",
    "ComparisonResult",
    "compare_flight",
    "comparison_table",
    "measured_landing",
    "plot_comparison",
    "simulated_acceleration",
    "check_time_offset",
]

#: Largest time offset between a log's zero and ignition, either way (one day).
MAX_TIME_OFFSET_S = 86400.0


def check_time_offset(time_offset_s, option: str = "--time-offset") -> float:
    """``time_offset_s`` as a float, refused unless finite and within ±:data:`MAX_TIME_OFFSET_S`.

    Raises
    ------
    GncsimInputError
        For NaN, an infinity, a non-number or an offset of more than a day.
    """
    try:
        off = float(time_offset_s)
    except (TypeError, ValueError):
        off = math.nan
    if not (math.isfinite(off) and abs(off) <= MAX_TIME_OFFSET_S):
        raise GncsimInputError(f"the time offset must be a finite number of seconds from {-MAX_TIME_OFFSET_S:g} to "
                               f"{MAX_TIME_OFFSET_S:g} (a day either way), got {time_offset_s!r}", field=option)
    return off

#: (key, label, unit) of the compared quantities, in the order of the table.
QUANTITIES = (
    ("apogee_m", "apogee (AGL)", "m"),
    ("apogee_time_s", "apogee time", "s"),
    ("max_vertical_speed_mps", "max vertical speed", "m/s"),
    ("max_vertical_speed_time_s", "max vertical speed time", "s"),
    ("max_acceleration_mps2", "max acceleration", "m/s²"),
    ("max_acceleration_time_s", "max acceleration time", "s"),
    ("landing_time_s", "landing time", "s"),
    ("landing_vertical_speed_mps", "landing vertical speed", "m/s"),
)
_LABELS = {k: (label, unit) for k, label, unit in QUANTITIES}

AccelerationKind = Literal["auto", "vertical", "axial"]


@dataclass(frozen=True)
class QuantityComparison:
    """One compared quantity.

    Parameters
    ----------
    key : str
        Name of the quantity (one of :data:`QUANTITIES`).
    label : str
        Human-readable name.
    unit : str
        SI unit.
    measured, simulated : float or None
        The two values; ``None`` when one side does not have it.
    """

    key: str
    label: str
    unit: str
    measured: float | None
    simulated: float | None

    @property
    def error(self) -> float | None:
        """Simulated minus measured, or ``None`` if either is missing."""
        if self.measured is None or self.simulated is None:
            return None
        return self.simulated - self.measured

    @property
    def relative_error(self) -> float | None:
        """:attr:`error` over ``|measured|``, or ``None`` (missing value or measured 0)."""
        e = self.error
        if e is None or self.measured == 0.0:
            return None
        return e / abs(self.measured)

    def to_dict(self) -> dict:
        """JSON-ready mapping of the values and errors."""
        return {
            "label": self.label,
            "unit": self.unit,
            "measured": self.measured,
            "simulated": self.simulated,
            "error": self.error,
            "relative_error": self.relative_error,
        }


@dataclass(frozen=True)
class ComparisonResult:
    """The outcome of :func:`compare_flight`.

    Parameters
    ----------
    quantities : tuple of QuantityComparison
        The compared quantities, in the order of :data:`QUANTITIES`.
    measured_source : str
        The log file and the column mapping that read it.
    rocket : str
        Name of the simulated rocket ('' if unknown).
    acceleration : {"vertical", "axial"}
        Which simulated acceleration was compared with the log's.
    time_offset_s : float
        Offset that was added to the log's times.
    """

    quantities: tuple[QuantityComparison, ...]
    measured_source: str = ""
    rocket: str = ""
    acceleration: str = "vertical"
    time_offset_s: float = 0.0
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __getitem__(self, key: str) -> QuantityComparison:
        for q in self.quantities:
            if q.key == key:
                return q
        raise KeyError(key)

    def __contains__(self, key: object) -> bool:
        return any(q.key == key for q in self.quantities)

    def keys(self) -> list[str]:
        """Keys of the compared quantities."""
        return [q.key for q in self.quantities]

    def to_dict(self) -> dict:
        """JSON-ready mapping: the sources and one entry per quantity.

        Returns
        -------
        dict
            ``{"rocket", "measured_source", "acceleration", "time_offset_s",
            "notes", "quantities": {key: {label, unit, measured, simulated,
            error, relative_error}}}``; missing values are ``None``.
        """
        return {
            "rocket": self.rocket,
            "measured_source": self.measured_source,
            "acceleration": self.acceleration,
            "time_offset_s": self.time_offset_s,
            "notes": list(self.notes),
            "quantities": {q.key: q.to_dict() for q in self.quantities},
        }


def _finite(x) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _unpack(flight) -> tuple[object, dict | None, str]:
    """(FlightLog, summary or None, rocket name) from a FlightLog or a BatchResult."""
    from gncsim.flight.log import BatchResult, FlightLog

    if isinstance(flight, BatchResult):
        name = getattr(getattr(getattr(flight.plant, "model", None), "rocket", None), "name", "")
        return flight.flight_log(0), flight.summary(0), name or ""
    if isinstance(flight, FlightLog):
        return flight, None, ""
    raise TypeError(f"expected a FlightLog or a BatchResult, got {type(flight).__name__}")


def _check_log(log) -> None:
    if len(log) < 2:
        raise GncsimInputError("the simulated flight has fewer than two log rows; fly it with the log kept")


def _acceleration_kind(measured: MeasuredLog, kind: str) -> str:
    if kind in ("vertical", "axial"):
        return kind
    if kind != "auto":
        raise GncsimInputError(f"unknown acceleration kind {kind!r}; use auto, vertical or axial", field="acceleration")
    # load_measured_log records its mapping in ``source`` as key=value pairs
    derived = "acceleration=derive" in measured.source.replace(" ", "").lower()
    return "vertical" if derived else "axial"


def simulated_acceleration(flight_log, kind: Literal["vertical", "axial"]) -> np.ndarray:
    """The simulated acceleration that matches a log's acceleration.

    Parameters
    ----------
    flight_log : FlightLog
        Simulated time history.
    kind : {"vertical", "axial"}
        ``"vertical"``: the inertial vertical acceleration ``az_up_mps2``.
        ``"axial"``: what an axial accelerometer reads, the specific force
        ``(thrust + aerodynamic axial force) / mass`` along the body axis (the
        x components of the non-gravitational forces of eq. (14)); under a
        parachute (the point-mass descent of eq. (16)) the drag magnitude over
        the mass.

    Returns
    -------
    ndarray
        One value per log row, m/s².
    """
    if kind == "vertical":
        return np.asarray(flight_log["az_up_mps2"], dtype=float)
    if kind != "axial":
        raise GncsimInputError(f"unknown acceleration kind {kind!r}; use vertical or axial", field="acceleration")
    m = np.asarray(flight_log["mass_kg"], dtype=float)
    axial = (flight_log["thrust_n"] + flight_log["aero_fx_n"]) / m
    drag = np.sqrt(flight_log["aero_fx_n"] ** 2 + flight_log["aero_fy_n"] ** 2 + flight_log["aero_fz_n"] ** 2) / m
    phase = flight_log["phase"].astype(int)
    return np.where(phase >= L.DESCENT, drag, axial)


def measured_landing(measured: MeasuredLog, landing_margin_m: float = 1.0) -> tuple[float, float | None]:
    """Landing time and vertical speed of a measured flight.

    Parameters
    ----------
    measured : MeasuredLog
        The log.
    landing_margin_m : float
        The landing is the first sample after apogee whose altitude is at
        most this far above ``max(final altitude, 0)``.

    Returns
    -------
    (float, float or None)
        Landing time (s, on the log's time base) and the mean of the five
        vertical-speed samples up to it (``None`` if the log has no vertical
        speed).
    """
    t, h = measured.time_s, measured.altitude_agl_m
    i_apo = int(np.argmax(h))
    ground = max(float(h[-1]), 0.0)
    below = np.nonzero(h[i_apo:] <= ground + landing_margin_m)[0]
    k = i_apo + int(below[0]) if below.size else h.size - 1
    t_land = float(t[k])
    vz = measured.series("vertical_speed")
    if vz is None:
        return t_land, None
    tv, v = vz
    j = int(np.searchsorted(tv, t_land, side="right"))
    window = v[max(j - 5, 0):max(j, 1)]
    return t_land, float(np.mean(window))


def compare_flight(
    flight,
    measured: MeasuredLog,
    *,
    acceleration: AccelerationKind = "auto",
    time_offset_s: float = 0.0,
    landing_margin_m: float = 1.0,
) -> ComparisonResult:
    """Errors of a simulated flight against a measured log.

    Parameters
    ----------
    flight : FlightLog or BatchResult
        The simulated flight. With a :class:`~gncsim.flight.log.BatchResult`
        (flight 0) the apogee and landing come from its exact event times;
        with a bare :class:`~gncsim.flight.log.FlightLog` from its rows.
    measured : MeasuredLog
        The log (:func:`~gncsim.analysis.measured_log.load_measured_log`).
    acceleration : {"auto", "vertical", "axial"}
        Which simulated acceleration to compare with the log's (see the
        module docstring).
    time_offset_s : float
        Added to every measured time before comparing (use it when the log's
        zero is not ignition).
    landing_margin_m : float
        See :func:`measured_landing`.

    Returns
    -------
    ComparisonResult
        All quantities of :data:`QUANTITIES`; those that one side lacks have
        ``None`` values (the log has no vertical speed or acceleration, or the
        simulation stopped before landing).

    Raises
    ------
    GncsimInputError
        If the simulated flight has no time history or ``acceleration`` is
        unknown.
    """
    log, summary, rocket = _unpack(flight)
    _check_log(log)
    kind = _acceleration_kind(measured, acceleration)
    off = check_time_offset(time_offset_s, "time_offset_s")
    t = np.asarray(log["time_s"], dtype=float)
    h = np.asarray(log["altitude_agl_m"], dtype=float)
    vz = np.asarray(log["vz_up_mps"], dtype=float)
    phase = log["phase"].astype(int)
    notes: list[str] = []

    values: dict[str, tuple[float | None, float | None]] = {}

    # apogee
    i = int(np.argmax(h))
    sim_apo, sim_apo_t = float(h[i]), float(t[i])
    if summary is not None and summary.get("apogee_m") is not None:
        sim_apo, sim_apo_t = float(summary["apogee_m"]), float(summary["apogee_time_s"])
    k = int(np.argmax(measured.altitude_agl_m))
    values["apogee_m"] = (float(measured.altitude_agl_m[k]), sim_apo)
    values["apogee_time_s"] = (float(measured.time_s[k]) + off, sim_apo_t)

    # largest vertical speed
    j = int(np.argmax(vz))
    sim_vmax, sim_vmax_t = float(vz[j]), float(t[j])
    mv = measured.series("vertical_speed")
    if mv is not None:
        tv, v = mv
        kv = int(np.argmax(v))
        values["max_vertical_speed_mps"] = (float(v[kv]), sim_vmax)
        values["max_vertical_speed_time_s"] = (float(tv[kv]) + off, sim_vmax_t)
    else:
        values["max_vertical_speed_mps"] = (None, sim_vmax)
        values["max_vertical_speed_time_s"] = (None, sim_vmax_t)

    # largest acceleration, over the time span of the measured series
    ma = measured.series("acceleration")
    a_sim = simulated_acceleration(log, kind)
    if ma is not None:
        ta, a = ma
        ka = int(np.argmax(a))
        lo, hi = float(ta[0]) + off, float(ta[-1]) + off
        span = (t >= lo - 1e-9) & (t <= hi + 1e-9)
        if span.any():
            ks = int(np.flatnonzero(span)[np.argmax(a_sim[span])])
            sim_a, sim_a_t = float(a_sim[ks]), float(t[ks])
        else:
            sim_a = sim_a_t = None
            notes.append("the simulation does not cover the time span of the measured acceleration")
        values["max_acceleration_mps2"] = (float(a[ka]), sim_a)
        values["max_acceleration_time_s"] = (float(ta[ka]) + off, sim_a_t)
    else:
        ks = int(np.argmax(a_sim))
        values["max_acceleration_mps2"] = (None, float(a_sim[ks]))
        values["max_acceleration_time_s"] = (None, float(t[ks]))

    # landing
    landed = np.flatnonzero(phase == L.LANDED)
    if summary is not None and summary.get("landing_time_s") is not None:
        sim_land, sim_land_vz = float(summary["landing_time_s"]), _finite(summary.get("landing_vertical_speed_mps"))
    elif landed.size:
        sim_land, sim_land_vz = float(t[landed[0]]), float(vz[landed[0]])
    else:
        sim_land = sim_land_vz = None
        notes.append("the simulation stopped before landing")
    t_land, vz_land = measured_landing(measured, landing_margin_m)
    values["landing_time_s"] = (t_land + off, sim_land)
    values["landing_vertical_speed_mps"] = (vz_land, sim_land_vz)

    quantities = tuple(
        QuantityComparison(key, label, unit, _finite(values[key][0]), _finite(values[key][1]))
        for key, label, unit in QUANTITIES
    )
    return ComparisonResult(quantities, measured.source, rocket, kind, off, tuple(notes))


def _fmt(v: float | None, unit: str) -> str:
    if v is None:
        return "—"
    if unit == "s":
        return f"{v:.3f}"
    return f"{v:.2f}"


def comparison_table(result: ComparisonResult, title: str = "") -> str:
    """The comparison as a text table (:func:`gncsim.console.text_table`, full width, never cut).

    Parameters
    ----------
    result : ComparisonResult
        From :func:`compare_flight`.
    title : str
        Optional first line.

    Returns
    -------
    str
        One row per quantity: label, measured, simulated, error and relative
        error (``—`` where a value is missing), then any notes.
    """
    from gncsim.console import render_text, text_table

    rows = []
    for q in result.quantities:
        rel = q.relative_error
        rows.append((q.label, _fmt(q.measured, q.unit), _fmt(q.simulated, q.unit),
                     "—" if q.error is None else f"{q.error:+.3f}" if q.unit == "s" else f"{q.error:+.2f}",
                     "—" if rel is None else f"{100 * rel:+.2f} %", q.unit))
    columns = [("quantity", "left"), ("measured", "right"), ("gncsim", "right"), ("error", "right"),
               ("rel. error", "right"), ("unit", "left")]
    lines = [render_text(text_table(columns, rows, title=title or None))]
    lines.append(f"acceleration compared: {'vertical' if result.acceleration == 'vertical' else 'axial specific force'}")
    if result.measured_source:
        lines.append(f"measured: {result.measured_source}")
    for note in result.notes:
        lines.append(f"note: {note}")
    return "\n".join(lines)


def plot_comparison(
    flight,
    measured: MeasuredLog,
    path: str | Path,
    *,
    title: str = "",
    acceleration: AccelerationKind = "auto",
    time_offset_s: float = 0.0,
) -> Path:
    """Overlay a simulated flight on a measured log and write a PNG.

    Three stacked panels share the time axis: altitude above ground,
    vertical speed and acceleration. The simulation is a line, the log a
    thinner line in another colour; a panel whose measured series is missing
    shows the simulation alone. The apogees are marked.

    Parameters
    ----------
    flight : FlightLog or BatchResult
        The simulated flight.
    measured : MeasuredLog
        The log.
    path : str or Path
        PNG file to write (its folder is created), or an existing folder, in
        which ``comparison.png`` is written.
    title : str
        Figure title.
    acceleration : {"auto", "vertical", "axial"}
        As in :func:`compare_flight`.
    time_offset_s : float
        Added to every measured time.

    Returns
    -------
    Path
        The file written.
    """
    from matplotlib.figure import Figure  # no pyplot: no GUI backend, no global state

    log, _, rocket = _unpack(flight)
    _check_log(log)
    kind = _acceleration_kind(measured, acceleration)
    path = Path(path)
    if path.is_dir():
        path = path / "comparison.png"
    off = check_time_offset(time_offset_s, "time_offset_s")
    path.parent.mkdir(parents=True, exist_ok=True)
    t = log["time_s"]

    fig = Figure(figsize=(8, 9))
    axes = fig.subplots(3, 1, sharex=True)
    sim_style = {"color": "C0", "lw": 1.6, "label": "gncsim"}
    meas_style = {"color": "C3", "lw": 1.0, "alpha": 0.85, "label": "measured"}
    acc_label = "vertical acceleration [m/s²]" if kind == "vertical" else "axial specific force [m/s²]"
    panels = (
        ("altitude", log["altitude_agl_m"], "altitude above ground [m]"),
        ("vertical_speed", log["vz_up_mps"], "vertical speed [m/s]"),
        ("acceleration", simulated_acceleration(log, kind), acc_label),
    )
    for ax, (quantity, sim, ylabel) in zip(axes, panels):
        ax.plot(t, sim, **sim_style)
        series = measured.series(quantity)
        if series is not None:
            ax.plot(series[0] + off, series[1], **meas_style)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.axhline(0.0, color="0.6", lw=0.6)
    i = int(np.argmax(log["altitude_agl_m"]))
    k = int(np.argmax(measured.altitude_agl_m))
    axes[0].plot([t[i]], [log["altitude_agl_m"][i]], "o", color="C0", ms=5)
    axes[0].plot([measured.time_s[k] + off], [measured.altitude_agl_m[k]], "o", color="C3", ms=5)
    axes[0].legend(loc="best")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or (f"{rocket}: simulated and measured flight" if rocket else "simulated and measured flight"))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path
