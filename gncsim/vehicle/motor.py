"""Solid-motor thrust curves: RASP ``.eng`` files and (t, N) CSV files.

A :class:`ThrustCurve` holds the curve as given (with a (0, 0) point put in
front when the file starts later), its total impulse and burn time. Scaling
for dispersions (paper section VII) keeps the specific impulse: the curve is
stretched in time by ``burn_time / burn_time0`` and in magnitude so that the
impulse becomes ``total_impulse``; eq. (1) then makes the propellant mass
follow the impulse.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import GncsimInputError
from ..textfile import check_user_file, read_numeric_table, read_user_text

__all__ = ["MAX_THRUST_N", "MAX_BURN_TIME_S", "ThrustCurve", "load_thrust_curve", "parse_eng", "parse_thrust_csv"]


@dataclass(frozen=True)
class ThrustCurve:
    """A thrust curve.

    Parameters
    ----------
    time : ndarray
        Time since ignition, s, strictly increasing, starting at 0.
    thrust : ndarray
        Thrust, N, non-negative.
    name : str
        Motor designation.
    source : str
        The file it came from.
    propellant_mass : float or None
        Propellant mass stated by the file (RASP header), kg.
    """

    time: np.ndarray
    thrust: np.ndarray
    name: str = ""
    source: str = ""
    propellant_mass: float | None = None

    @property
    def total_impulse(self) -> float:
        """Total impulse (trapezoid rule), N·s."""
        return float(np.trapezoid(self.thrust, self.time))

    @property
    def burn_time(self) -> float:
        """Time of the last point of the curve, s."""
        return float(self.time[-1])

    @property
    def max_thrust(self) -> float:
        """Peak thrust, N."""
        return float(np.max(self.thrust))

    def __call__(self, t):
        """Thrust at time ``t`` since ignition (0 outside the curve)."""
        t = np.asarray(t, dtype=float)
        return np.where((t >= 0) & (t <= self.time[-1]), np.interp(t, self.time, self.thrust), 0.0)

    def clipped(self, t_end: float) -> "ThrustCurve":
        """The curve cut at ``t_end`` (interpolated there), as RocketPy's burn-time clip."""
        if t_end >= self.time[-1]:
            return self
        keep = self.time < t_end
        t = np.append(self.time[keep], t_end)
        f = np.append(self.thrust[keep], float(np.interp(t_end, self.time, self.thrust)))
        return ThrustCurve(t, f, self.name, self.source, self.propellant_mass)


MAX_THRUST_N = 1e8
"""Largest thrust accepted in a thrust curve, N (the largest solid motors give about 1.6e7 N)."""
MAX_BURN_TIME_S = 600.0
"""Latest time accepted in a thrust curve, s."""


def _check(time: np.ndarray, thrust: np.ndarray, path: Path, lines: list[int]) -> ThrustCurve:
    if len(time) < 2:
        raise GncsimInputError("a thrust curve needs at least two points", file=path)
    for k in range(len(time)):
        if not np.isfinite(time[k]) or not 0.0 <= time[k] <= MAX_BURN_TIME_S:
            raise GncsimInputError(f"thrust curve time must be finite, non-negative and at most {MAX_BURN_TIME_S:g} s",
                                   file=path, line=lines[k])
        if k and time[k] <= time[k - 1]:
            raise GncsimInputError(
                f"thrust curve time does not increase ({time[k - 1]:g} s then {time[k]:g} s)",
                file=path, line=lines[k])
    for k, f in enumerate(thrust):
        if not np.isfinite(f) or not 0.0 <= f <= MAX_THRUST_N:
            raise GncsimInputError(f"thrust must be finite, non-negative and at most {MAX_THRUST_N:g} N", file=path, line=lines[k])
    if time[0] > 0:
        time = np.insert(time, 0, 0.0)
        thrust = np.insert(thrust, 0, 0.0)
    if np.trapezoid(thrust, time) <= 0:
        raise GncsimInputError("thrust curve has zero total impulse", file=path)
    return ThrustCurve(time, thrust)


def parse_eng(text: str, path: Path | str = "<eng>") -> ThrustCurve:
    """Parse a RASP ``.eng`` file.

    The format is ``;`` comment lines, one header line
    ``name diameter_mm length_mm delays propellant_kg total_kg maker``, then
    ``time thrust`` pairs.
    """
    path = Path(path)
    header = None
    times, forces, lines = [], [], []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        if header is None:
            header = line.split()
            if len(header) < 7:
                raise GncsimInputError("RASP header needs 7 fields: name diameter length delays propellant_mass total_mass maker",
                                       file=path, line=n)
            continue
        parts = line.split()
        if len(parts) < 2:
            raise GncsimInputError("expected two numbers 'time thrust' on this line", file=path, line=n)
        try:
            times.append(float(parts[0]))
            forces.append(float(parts[1]))
        except ValueError:
            raise GncsimInputError("expected two numbers 'time thrust' on this line", file=path, line=n) from None
        lines.append(n)
    if header is None:
        raise GncsimInputError("no RASP header line found", file=path)
    curve = _check(np.array(times), np.array(forces), path, lines)
    try:
        prop = float(header[4])
    except ValueError:
        prop = None
    if prop is not None and not (math.isfinite(prop) and prop > 0):
        prop = None
    return ThrustCurve(curve.time, curve.thrust, header[0], str(path), prop)


def parse_thrust_csv(text: str, path: Path | str = "<csv>") -> ThrustCurve:
    """Parse a two-column CSV of time (s) and thrust (N); one header line is allowed."""
    path = Path(path)
    rows = read_numeric_table(path, "thrust curve", ("time", "thrust"), text=text)
    curve = _check(np.array([r.values[0] for r in rows]), np.array([r.values[1] for r in rows]), path,
                   [r.line for r in rows])
    return ThrustCurve(curve.time, curve.thrust, path.stem, str(path))


def load_thrust_curve(path: str | Path) -> ThrustCurve:
    """Load a ``.eng`` or ``.csv`` thrust curve, raising :class:`GncsimInputError` on any problem."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".eng", ".csv", ".txt"):
        check_user_file(path, "motor file")
        raise GncsimInputError("unknown thrust-curve format (use a RASP .eng or a time,thrust .csv)", file=path)
    text = read_user_text(path, "motor file")
    if suffix == ".eng":
        return parse_eng(text, path)
    return parse_thrust_csv(text, path)
