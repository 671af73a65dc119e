"""The navigation error of every flight at apogee and at landing, against the plant's truth (contract C1).

:class:`NavigationErrorMonitor` is an evaluation block, not flight software: it reads the
navigation estimate and the plant's truth, and keeps the estimation error at the first sample
after apogee (the true vertical speed turns negative) and at the last sample before touchdown.
Under the parachute the plant has no attitude (3-DOF descent), so the landing attitude error
is not defined (NaN).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...dynamics import layout as L
from ...flight.truth import TRUTH_COLUMNS, PlantTruth, truth_block
from ..blocks import Block
from ..messages import NavEstimate
from .attitude import attitude_error

__all__ = ["NavigationErrorMonitor", "estimation_errors"]

_LANDING_HEIGHT_M = 10.0
_VZ, _AGL = TRUTH_COLUMNS["velocity_enu"] + 2, TRUTH_COLUMNS["altitude_agl"]


@njit(cache=True)
def _events(vz, phase, agl, apogee_done, powered, landed, landing_height, apogee, landing):
    """Flights that have just passed apogee (first sample with v_z ≤ 0 in flight) and that are about to land.

    Writes ``apogee`` and ``landing`` (N,) bool and marks the apogees done; returns whether any is set.
    """
    any_event = False
    for i in range(vz.shape[0]):
        descending = vz[i] <= 0.0 and phase[i] >= powered
        apogee[i] = descending and not apogee_done[i]
        # the last sample before touchdown: kept over the last metres (the loop ends at touchdown)
        landing[i] = descending and agl[i] < landing_height and phase[i] < landed
        if apogee[i]:
            apogee_done[i] = True
        any_event = any_event or apogee[i] or landing[i]
    return any_event


@njit(cache=True)
def _events_block(truth, vz_col, agl_col, phase, apogee_done, powered, landed, landing_height, apogee, landing):
    """:func:`_events` reading v_z and the height above the pad from the flight loop's truth block ``truth``."""
    return _events(truth[:, vz_col], phase, truth[:, agl_col], apogee_done, powered, landed, landing_height, apogee,
                   landing)


def estimation_errors(estimate: NavEstimate, truth: PlantTruth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position (ENU, m), velocity (ENU, m/s) and attitude (body, rad) errors truth − estimate, (N, 3) each.

    The attitude error is NaN where the truth is under the parachute or down (no attitude there).
    """
    from ..sensors.base import dcm_bi_batch

    q = estimate.state[:, 6:10]
    v_est = np.einsum("nji,nj->ni", dcm_bi_batch(q), estimate.state[:, 3:6])
    e_att = attitude_error(truth.quaternion, q)
    e_att[np.asarray(truth.phase) >= L.DESCENT] = np.nan
    return truth.position_enu - estimate.state[:, 0:3], truth.velocity_enu - v_est, e_att


class NavigationErrorMonitor(Block):
    """Keeps the navigation error at apogee and at landing for :meth:`metrics`.

    Parameters
    ----------
    name : str
        Block name (default ``'navigation_error'``).
    rate_hz : float
        Rate, Hz (the navigation's).
    """

    kind = "monitor"
    inputs = {"estimate": NavEstimate, "truth": PlantTruth}
    outputs: dict = {}

    def reset(self, n):
        """No errors kept yet."""
        self.errors = {key: np.full((n, 3), np.nan) for key in ("apogee", "landing")}
        self.attitude = {key: np.full((n, 3), np.nan) for key in ("apogee", "landing")}
        self.done = {"apogee": np.zeros(n, dtype=bool)}
        self._events = {key: np.zeros(n, dtype=bool) for key in ("apogee", "landing")}

    def step(self, t, inputs):
        """Keep the errors of the flights that have just passed apogee or landed (computed only then)."""
        truth = inputs["truth"]
        events = self._events
        block = truth_block(truth)
        if block is not None:  # the flight loop's truth: read in the compiled call
            any_event = _events_block(block, _VZ, _AGL, truth.phase, self.done["apogee"], L.POWERED, L.LANDED,
                                      _LANDING_HEIGHT_M, events["apogee"], events["landing"])
        else:
            any_event = _events(truth.velocity_enu[:, 2], np.asarray(truth.phase), truth.altitude_agl,
                                self.done["apogee"], L.POWERED, L.LANDED, _LANDING_HEIGHT_M, events["apogee"],
                                events["landing"])
        if not any_event:
            return {}
        e_p, e_v, e_a = estimation_errors(inputs["estimate"], truth)
        for key, new in events.items():
            if new.any():
                self.errors[key][new] = np.stack([np.linalg.norm(e_p, axis=1), np.linalg.norm(e_v, axis=1),
                                                  np.zeros(len(e_p))], axis=1)[new]
                self.attitude[key][new] = e_a[new]
        return {}

    def metrics(self, i: int = 0) -> dict[str, float]:
        """Position (m), velocity (m/s) and attitude (deg) errors of flight ``i`` at apogee and at landing."""
        out = {}
        for key in ("apogee", "landing"):
            e = self.errors[key][i]
            out[f"{key}_position_error_m"] = float(e[0])
            out[f"{key}_velocity_error_mps"] = float(e[1])
            a = self.attitude[key][i]
            out[f"{key}_attitude_error_deg"] = math.degrees(float(np.linalg.norm(a))) if np.all(np.isfinite(a)) else math.nan
        return out
