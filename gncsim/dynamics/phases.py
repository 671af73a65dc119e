"""The phase machine of paper section III.B: step ends, divergence checks and transitions.

Phases (``layout.PHASE_NAMES``): pre-launch → rail → powered → coast →
descent → landed, or failed. Parachutes open in sequence: each one is armed
after the previous one opened, fires on its trigger (apogee, altitude or a
time after arming; apogee and altitude on the altimeter's altitude when the rocket has one) and opens after
its delay; the first opening switches the
flight to the 3-DOF descent of eq. (16).
"""

from __future__ import annotations

import math

from .jit import njit

from . import layout as L
from .bookkeeping import (A_AFTER_T, A_ALT_APOGEE, A_ALT_LAST_T, A_ALT_NEXT_T, A_APOGEE, A_CDA, A_CDA0, A_FILL_T,
                          A_NEXT_CHUTE, A_OPEN_IDX, A_OPEN_T, A_PEND_IDX, A_PEND_T, A_VOL0)
from .altimeter import altimeter_apogee, altimeter_height, altimeter_sample
from .environment import wind_at
from .events import EVENT_ALTITUDE, EVENT_APOGEE, EVENT_LANDING, EVENT_RAIL
from .forces import canopy, next_thrust_breakpoint
from .frames import body_to_inertial_t, dcm_bi_tuple
from .motion import D_ALPHA, D_AIRSPEED

__all__ = ["step_end", "arm_next_chute", "check_failure", "transitions", "FAILURE_STALLED", "max_steps"]

_INF = 1.0e300

#: ``failure`` event value of a flight stopped by the step-count watchdog (:data:`layout.FAILURE_REASONS`).
FAILURE_STALLED = 4


@njit(cache=True, inline="always")
def max_steps(prm):
    """Steps a flight may take before the watchdog stops it: four times ``t_max`` over the smaller step, plus 10⁵.

    Event location, thrust-curve points and parachute events add steps, but
    far fewer than this; a flight that needs more is not advancing in time.
    """
    h = prm[L.P_DT]
    if prm[L.P_DT_DESCENT] < h:
        h = prm[L.P_DT_DESCENT]
    return 4.0 * prm[L.P_T_MAX] / h + 1.0e5


@njit(cache=True, inline="always")
def step_end(t, t_target, phase, prm, aux, motor, t_burn):
    """End of the next step from ``t``: ``dt`` (``dt_descent`` under canopy), clipped to known-time events.

    The step stops at ``t_target``, ``t_max``, ignition, burnout, every point
    of the thrust curve (RK4 keeps its order on each linear piece), a pending
    parachute opening, an ``after`` trigger and the end of a canopy's inflation (during which
    the step is at most a hundredth of the filling time, less at its start, so that the peak opening load
    is resolved).
    """
    h = prm[L.P_DT_DESCENT] if phase == L.DESCENT else prm[L.P_DT]
    t_fill_end = aux[A_OPEN_T] + aux[A_FILL_T]
    if aux[A_OPEN_IDX] >= 0.0 and aux[A_FILL_T] > 0.0 and t < t_fill_end - 1e-12:
        # graded from a thousandth of the filling time at its start, where the added air's rate
        # goes as √τ, to a hundredth once the opening is under way (about 240 steps in all)
        h_fill = aux[A_FILL_T] * (0.001 + 0.01 * (t - aux[A_OPEN_T]) / aux[A_FILL_T])
        if h > h_fill:
            h = h_fill
        if t + h > t_fill_end:
            h = t_fill_end - t
    t_next = t + h
    if t_next > t_target:
        t_next = t_target
    if t_next > prm[L.P_T_MAX]:
        t_next = prm[L.P_T_MAX]
    if phase == L.PRELAUNCH and t_next > prm[L.P_T_IGNITION]:
        t_next = prm[L.P_T_IGNITION]
    if t < t_burn - 1e-12 and t_next > t_burn:
        t_next = t_burn
    if t < t_burn and phase != L.PRELAUNCH:
        tb = next_thrust_breakpoint(t, prm, motor)
        if t_next > tb:
            t_next = tb
    if aux[A_PEND_IDX] >= 0.0 and t_next > aux[A_PEND_T]:
        t_next = aux[A_PEND_T]
    if aux[A_AFTER_T] < _INF and t_next > aux[A_AFTER_T]:
        t_next = aux[A_AFTER_T]
    if prm[L.P_ALTIMETER_RATE] > 0.0 and t < aux[A_ALT_NEXT_T] - 1e-9 and t_next > aux[A_ALT_NEXT_T]:
        t_next = aux[A_ALT_NEXT_T]
    return t_next


@njit(cache=True, inline="always")
def _fire_chute(k, t, prm, aux, ev):
    """Trigger parachute ``k`` at ``t``: it opens after its delay."""
    base = L.P_CHUTE0 + L.CHUTE_STRIDE * k
    ev[L.E_CHUTE_TRIGGER0 + k] = t
    aux[A_PEND_IDX] = k
    aux[A_PEND_T] = t + prm[base + 3]
    aux[A_NEXT_CHUTE] = k + 1
    aux[A_AFTER_T] = _INF


@njit(cache=True, inline="always")
def arm_next_chute(t, x, prm, aux, ev):
    """Arm parachute ``next_chute``: fire its trigger now if its condition already holds."""
    k = int(aux[A_NEXT_CHUTE])
    if k >= int(prm[L.P_N_CHUTES]) or aux[A_PEND_IDX] >= 0.0:
        return
    base = L.P_CHUTE0 + L.CHUTE_STRIDE * k
    kind = int(prm[base + 1])
    value = prm[base + 2]
    fire = False
    if kind == L.TRIGGER_APOGEE:
        fire = altimeter_apogee(prm, aux)
    elif kind == L.TRIGGER_ALTITUDE:
        fire = altimeter_apogee(prm, aux) and altimeter_height(x, prm, aux) <= value
    if kind == L.TRIGGER_AFTER and aux[A_AFTER_T] >= _INF:
        aux[A_AFTER_T] = t + value
        if value <= 0.0:
            fire = True
    if fire:
        _fire_chute(k, t, prm, aux, ev)


@njit(cache=True, inline="always")
def check_failure(x, phase, aux, diag0, ev):
    """Phase after the divergence checks: a NaN or infinite state, or tumbling on ascent (α > 90°).

    Sets the ``failure`` event (``layout.FAILURE_REASONS``). Returns ``(phase, failed)``.
    """
    for k in range(14):
        if not math.isfinite(x[k]):
            ev[L.E_FAILURE] = 1
            return L.FAILED, True
    if ((phase == L.POWERED or phase == L.COAST) and aux[A_APOGEE] == 0.0
            and diag0[D_ALPHA] > 0.5 * math.pi and diag0[D_AIRSPEED] > 10.0):
        ev[L.E_FAILURE] = 2
        return L.FAILED, True
    return phase, False


@njit(cache=True, inline="always")
def _open_chute(t, x, phase, prm, aux, ev, tab):
    """Open the pending parachute: on the first one the attitude and rates are dropped (section III.B).

    The opening starts here and lasts the parachute's filling time, or its filling distance over
    the airspeed now (0: an instant step, :func:`~gncsim.dynamics.forces.canopy`); the canopy it
    replaces is where its drag area and added air start from.
    """
    k = int(aux[A_PEND_IDX])
    ev[L.E_CHUTE_OPEN0 + k] = t
    cda_now, vol_now, _ = canopy(t, prm, aux)
    aux[A_CDA0] = cda_now
    aux[A_VOL0] = vol_now
    aux[A_CDA] = prm[L.P_CHUTE0 + L.CHUTE_STRIDE * k]
    aux[A_OPEN_IDX] = k
    aux[A_OPEN_T] = t
    aux[A_PEND_IDX] = -1.0
    if phase != L.DESCENT:
        # body frame = inertial frame from here on (eq. (16))
        c = dcm_bi_tuple(x[6], x[7], x[8], x[9])
        x[3], x[4], x[5] = body_to_inertial_t(c, x[3], x[4], x[5])
        x[6], x[7], x[8], x[9] = 1.0, 0.0, 0.0, 0.0
        x[10] = x[11] = x[12] = 0.0
        phase = L.DESCENT
    base = L.P_INFLATION0 + L.INFLATION_STRIDE * k
    fill = prm[base]
    if fill <= 0.0 and prm[base + 1] > 0.0:
        wx, wy, wz = wind_at(x[2], prm, tab.atmosphere, tab.turb_grid, tab.turb_row)
        vr = math.sqrt((x[3] - wx) ** 2 + (x[4] - wy) ** 2 + (x[5] - wz) ** 2)
        fill = prm[base + 1] / vr if vr > 1e-6 else 0.0
    aux[A_FILL_T] = fill
    arm_next_chute(t, x, prm, aux, ev)
    return phase


@njit(cache=True, inline="always")
def transitions(kind, t, x, phase, sp, mach, t_burn, prm, aux, ev, tab):
    """Phase after a step that ended at ``t`` in state ``x`` with event ``kind``; records the events.

    Ignition, rail exit, burnout, apogee (and stop at apogee), parachute
    triggers (with an altimeter, on its sample due at ``t``: :mod:`gncsim.dynamics.altimeter`) and openings, the end of a canopy's inflation, landing and the time limit, in that order. ``sp``
    is the speed at ``t`` and ``mach`` the Mach number there (used at rail
    exit only); ``tab`` the flight's tables (the wind at a parachute opening). Returns ``(phase, logged)`` where ``logged`` says the instant
    must be written to the log.
    """
    logged = False
    if phase == L.PRELAUNCH and t >= prm[L.P_T_IGNITION] - 1e-12:
        phase = L.RAIL
        logged = True
    if kind == EVENT_RAIL:
        ev[L.E_RAIL_EXIT_TIME] = t
        ev[L.E_RAIL_EXIT_SPEED] = sp
        ev[L.E_RAIL_EXIT_MACH] = mach
        ev[L.E_RAIL_EXIT_MASS] = x[13]
        phase = L.POWERED if t < t_burn - 1e-12 else L.COAST
    if abs(t - t_burn) <= 1e-9 and math.isnan(ev[L.E_BURNOUT_TIME]) and phase != L.FAILED:
        ev[L.E_BURNOUT_TIME] = t
        ev[L.E_BURNOUT_ALTITUDE] = x[2] - prm[L.P_Z_GROUND]
        ev[L.E_BURNOUT_SPEED] = sp
        if phase == L.POWERED:
            phase = L.COAST
        logged = True
    if kind == EVENT_APOGEE:
        aux[A_APOGEE] = 1.0
        ev[L.E_APOGEE_TIME] = t
        ev[L.E_APOGEE_ALTITUDE] = x[2] - prm[L.P_Z_GROUND]
        ev[L.E_APOGEE_X] = x[0]
        ev[L.E_APOGEE_Y] = x[1]
        if prm[L.P_STOP_AT_APOGEE] > 0.0:
            phase = L.LANDED
    if kind == EVENT_APOGEE and prm[L.P_ALTIMETER_RATE] <= 0.0:
        arm_next_chute(t, x, prm, aux, ev)
    armed_before = aux[A_NEXT_CHUTE]
    if phase != L.LANDED and phase != L.FAILED and altimeter_sample(t, x, prm, aux, ev, tab.atmosphere):
        arm_next_chute(t, x, prm, aux, ev)  # the altimeter's apogee: arm the first parachute
    elif (prm[L.P_ALTIMETER_RATE] > 0.0 and aux[A_ALT_LAST_T] == t and aux[A_ALT_APOGEE] > 0.0
          and aux[A_AFTER_T] >= _INF):
        arm_next_chute(t, x, prm, aux, ev)  # a new altimeter sample: an armed altitude trigger may fire
    if aux[A_NEXT_CHUTE] != armed_before:
        logged = True  # a trigger fired on the altimeter: the instant is a row of the log
    if kind == EVENT_ALTITUDE:
        # the located instant is the trigger, whichever side of the threshold round-off left the state
        _fire_chute(int(aux[A_NEXT_CHUTE]), t, prm, aux, ev)
    if aux[A_AFTER_T] < _INF and t >= aux[A_AFTER_T] - 1e-12:
        _fire_chute(int(aux[A_NEXT_CHUTE]), t, prm, aux, ev)
        logged = True
    if aux[A_PEND_IDX] >= 0.0 and t >= aux[A_PEND_T] - 1e-12 and phase != L.FAILED and phase != L.LANDED:
        phase = _open_chute(t, x, phase, prm, aux, ev, tab)
        logged = True
    if aux[A_FILL_T] > 0.0 and t >= aux[A_OPEN_T] + aux[A_FILL_T] - 1e-12:
        aux[A_FILL_T] = 0.0  # the canopy is fully open
    if kind == EVENT_LANDING:
        ev[L.E_LANDING_TIME] = t
        ev[L.E_LANDING_X] = x[0]
        ev[L.E_LANDING_Y] = x[1]
        ev[L.E_LANDING_SPEED] = sp
        c = dcm_bi_tuple(x[6], x[7], x[8], x[9])
        ev[L.E_LANDING_VZ] = body_to_inertial_t(c, x[3], x[4], x[5])[2]
        phase = L.LANDED
    if phase != L.LANDED and phase != L.FAILED and t >= prm[L.P_T_MAX] - 1e-12:
        phase = L.FAILED
        ev[L.E_FAILURE] = 3
        logged = True
    return phase, logged
