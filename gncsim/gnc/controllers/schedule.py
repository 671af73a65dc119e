"""A gain schedule on the fraction of accumulated velocity: read, checked, and interpolated (paper section V.B–V.C).

The schedule is a list of breakpoints at rising velocity fractions f_j, each
with a reference state x_ref, a reference command u_ref and a gain K
(contract C4, :mod:`gncsim.config.schedule`). Between breakpoints every
array is interpolated linearly in f; outside them it is held at the first or
the last breakpoint. The interpolation is independent of the control law
that uses it (section V.C).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit
from pydantic import ValidationError

from ...errors import GncsimInputError

__all__ = ["GainSchedule", "schedule_from_data", "load_schedule", "MAX_SCHEDULE_BYTES"]

#: Largest schedule file read (8 MiB: a thousand breakpoints of 6×6 models).
MAX_SCHEDULE_BYTES = 8 * 1024 * 1024


@dataclass(frozen=True)
class GainSchedule:
    """Breakpoints of a gain schedule.

    Attributes
    ----------
    states : tuple of str
        The n signals of x (:data:`~gncsim.gnc.controllers.signals.SIGNALS`).
    axes : tuple of str
        The m command axes of u.
    total_velocity : float
        V, m/s: the reference's accumulated velocity at apogee (f = V_acc / V).
    fractions : ndarray (B,)
        Velocity fraction of each breakpoint, strictly rising.
    x_ref : ndarray (B, n)
    u_ref : ndarray (B, m)
    K : ndarray (B, m, n)
    """

    states: tuple
    axes: tuple
    total_velocity: float
    fractions: np.ndarray
    x_ref: np.ndarray
    u_ref: np.ndarray
    K: np.ndarray

    def weights(self, f) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Lower breakpoint index, upper index and the upper's weight for fractions ``f`` (N,).

        Linear in f between breakpoints; held at the end breakpoints outside them.
        """
        f = np.asarray(f, dtype=float)
        fr = self.fractions
        if fr.size == 1:
            z = np.zeros(f.shape, dtype=int)
            return z, z, np.zeros(f.shape)
        hi = np.clip(np.searchsorted(fr, f, side="right"), 1, fr.size - 1)
        lo = hi - 1
        w = np.clip((f - fr[lo]) / (fr[hi] - fr[lo]), 0.0, 1.0)
        return lo, hi, w

    def at(self, f) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x_ref ``(N, n)``, u_ref ``(N, m)`` and K ``(N, m, n)`` at velocity fractions ``f`` ``(N,)``."""
        f = np.ascontiguousarray(np.atleast_1d(np.asarray(f, dtype=float)))
        x_ref = np.empty((f.shape[0],) + self.x_ref.shape[1:])
        u_ref = np.empty((f.shape[0],) + self.u_ref.shape[1:])
        gain = np.empty((f.shape[0],) + self.K.shape[1:])
        arrays = (np.ascontiguousarray(a, dtype=float) for a in (self.fractions, self.x_ref, self.u_ref, self.K))
        _interpolate(f, *arrays, x_ref, u_ref, gain)
        return x_ref, u_ref, gain


@njit(cache=True)
def _interpolate(f, fractions, x_ref, u_ref, gain, out_x, out_u, out_gain):
    """:meth:`GainSchedule.at` in one pass: (1 − w) a[lo] + w a[hi] of every array, w as in `weights`."""
    size = fractions.shape[0]
    for i in range(f.shape[0]):
        fi = f[i]
        if size == 1:
            lo, hi, w = 0, 0, 0.0
        else:
            if fi != fi:                                # NaN sorts last (np.searchsorted)
                hi = size
            else:
                hi = 0
                while hi < size and fractions[hi] <= fi:
                    hi += 1
            hi = min(max(hi, 1), size - 1)
            lo = hi - 1
            w = (fi - fractions[lo]) / (fractions[hi] - fractions[lo])
            if w < 0.0:
                w = 0.0
            elif w > 1.0:
                w = 1.0
        v = 1.0 - w
        for a in range(x_ref.shape[1]):
            out_x[i, a] = v * x_ref[lo, a] + w * x_ref[hi, a]
        for a in range(u_ref.shape[1]):
            out_u[i, a] = v * u_ref[lo, a] + w * u_ref[hi, a]
        for a in range(gain.shape[1]):
            for b in range(gain.shape[2]):
                out_gain[i, a, b] = v * gain[lo, a, b] + w * gain[hi, a, b]


def _error(message, file, lines, path) -> GncsimInputError:
    from ...config.loader import format_path, line_of

    return GncsimInputError(message, file=file, line=line_of(lines, path), field=format_path(path) or None)


def schedule_from_data(data, lines: dict | None = None, file=None, prefix: tuple = (),
                       inline: bool = False) -> GainSchedule:
    """A :class:`GainSchedule` from the data of a schedule file (or of an inline schedule).

    Parameters
    ----------
    data : dict
        The document.
    lines : dict, optional
        ``{path tuple: line}`` of the document (paths start with ``prefix``).
    file : str or Path, optional
        Where the document came from (for the messages).
    prefix : tuple
        Path of the document inside its file (``("controller", "schedule")`` inline).
    inline : bool
        Inline in a rocket file: ``format`` and ``version`` may be left out.

    Raises
    ------
    GncsimInputError
        ``file:line: field.path: message`` for the wrong format or version, an unknown signal or axis, a
        reference or gain of the wrong shape, a non-finite number or fractions that do not rise.
    """
    from ...config.loader import pydantic_location, pydantic_message
    from ...config.schedule import SCHEDULE_FORMAT, ScheduleFile

    lines = lines or {}
    if not isinstance(data, dict):
        raise _error("a gain schedule is a mapping (format, version, states, axes, breakpoints, ...)",
                     file, lines, prefix)
    if not inline:
        for key, want in (("format", SCHEDULE_FORMAT), ("version", 1)):
            if key not in data:
                raise _error(f"a gain-schedule file must say {key}: {want!r} (contract C4)", file, lines, prefix)
    try:
        doc = ScheduleFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise _error(pydantic_message(err), file, lines, prefix + tuple(pydantic_location(err["loc"], data))) from None
    n, m = len(doc.states), len(doc.axes)
    if len(set(doc.states)) != n:
        raise _error("a state signal is listed twice", file, lines, prefix + ("states",))
    if len(set(doc.axes)) != m:
        raise _error("an axis is listed twice", file, lines, prefix + ("axes",))
    x_ref, u_ref, gains, fractions = [], [], [], []
    for j, bp in enumerate(doc.breakpoints):
        where = prefix + ("breakpoints", j)
        if len(bp.x_ref) != n:
            raise _error(f"x_ref has {len(bp.x_ref)} values; the schedule has {n} states ({', '.join(doc.states)})",
                         file, lines, where + ("x_ref",))
        if len(bp.u_ref) != m:
            raise _error(f"u_ref has {len(bp.u_ref)} values; the schedule has {m} axes ({', '.join(doc.axes)})",
                         file, lines, where + ("u_ref",))
        if len(bp.K) != m or any(len(row) != n for row in bp.K):
            shape = f"{len(bp.K)}x{'/'.join(sorted({str(len(r)) for r in bp.K}))}"
            raise _error(f"K must be {m}x{n} (one row per axis, one column per state), got {shape}",
                         file, lines, where + ("K",))
        if j and bp.velocity_fraction <= fractions[-1]:
            raise _error(f"the velocity fractions must rise: {bp.velocity_fraction:g} follows {fractions[-1]:g}",
                         file, lines, where + ("velocity_fraction",))
        fractions.append(bp.velocity_fraction)
        x_ref.append(bp.x_ref)
        u_ref.append(bp.u_ref)
        gains.append(bp.K)
    return GainSchedule(tuple(doc.states), tuple(doc.axes), float(doc.accumulated_velocity_total_mps),
                        np.array(fractions), np.array(x_ref, dtype=float).reshape(-1, n),
                        np.array(u_ref, dtype=float).reshape(-1, m), np.array(gains, dtype=float).reshape(-1, m, n))


def load_schedule(path) -> GainSchedule:
    """Read and check a ``schedule.json`` (:func:`schedule_from_data`).

    Raises
    ------
    GncsimInputError
        If the file cannot be read, is not JSON (at its line), or is refused by :func:`schedule_from_data`.
    """
    from ...config.loader import read_yaml_with_lines
    from ...textfile import read_user_text

    path = Path(path)
    text = read_user_text(path, "gain-schedule file", max_bytes=MAX_SCHEDULE_BYTES)
    try:
        data = json.loads(text, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(f"{c} is not a number")))
    except json.JSONDecodeError as exc:
        raise GncsimInputError(f"not valid JSON: {exc.msg}", file=path, line=exc.lineno) from None
    except ValueError as exc:
        raise GncsimInputError(f"not valid JSON: {exc}", file=path) from None
    try:
        _, lines = read_yaml_with_lines(text, path)      # JSON is YAML: the line of every key
    except GncsimInputError:
        lines = {}
    return schedule_from_data(data, lines, path)
