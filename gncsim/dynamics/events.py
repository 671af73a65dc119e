"""Events located inside a step: lift-off, rail exit, apogee, parachute altitude trigger and landing.

Each event is the zero crossing of a scalar function of the state
(:func:`event_value`). :func:`detect_event` tells whether one crossed during
a step, and :func:`locate` finds the step size that lands on it, so that the
reported values do not move with the step size.
"""

from __future__ import annotations

from .jit import njit

from . import layout as L
from .bookkeeping import A_APOGEE, A_LIFTOFF, A_NEXT_CHUTE, A_PEND_IDX, A_RX, A_RY, A_RZ
from .frames import up_velocity
from .motion import D_RAIL_ACCEL, derivatives, rk4_step_work

__all__ = ["EVENT_NONE", "EVENT_RAIL", "EVENT_APOGEE", "EVENT_ALTITUDE", "EVENT_LANDING", "event_value",
           "detect_event", "locate", "liftoff_in_step", "locate_liftoff"]

EVENT_NONE, EVENT_RAIL, EVENT_APOGEE, EVENT_ALTITUDE, EVENT_LANDING = 0, 1, 2, 3, 4


@njit(cache=True, inline="always")
def event_value(kind, x, prm, aux, value):
    """The function whose zero is event ``kind``: rail travel left, vertical speed, height above a trigger, height.

    ``aux`` is the flight's bookkeeping row; ``value`` the trigger height of
    an altitude event, m above ground.
    """
    if kind == EVENT_RAIL:
        s = ((x[0] - aux[A_RX]) * prm[L.P_RAIL_EX] + (x[1] - aux[A_RY]) * prm[L.P_RAIL_EY]
             + (x[2] - aux[A_RZ]) * prm[L.P_RAIL_EZ])
        return s - prm[L.P_RAIL_LENGTH]
    if kind == EVENT_APOGEE:
        return up_velocity(x)
    if kind == EVENT_ALTITUDE:
        return x[2] - prm[L.P_Z_GROUND] - value
    return x[2] - prm[L.P_Z_GROUND]


@njit(cache=True, inline="always")
def detect_event(phase, x, x_new, prm, aux):
    """The event that happened between states ``x`` and ``x_new`` of one step, and its trigger value.

    At most one per step, in the order rail exit, apogee, parachute altitude
    trigger, landing. Returns ``(kind, value)``.
    """
    kind = EVENT_NONE
    value = 0.0
    if phase == L.RAIL:
        if event_value(EVENT_RAIL, x_new, prm, aux, 0.0) >= 0.0:
            kind = EVENT_RAIL
    elif phase == L.POWERED or phase == L.COAST or phase == L.DESCENT:
        if aux[A_APOGEE] == 0.0 and phase != L.DESCENT and up_velocity(x) > 0.0 and up_velocity(x_new) <= 0.0:
            kind = EVENT_APOGEE
        k_next = int(aux[A_NEXT_CHUTE])
        # with an altimeter, its samples fire the altitude triggers (gncsim.dynamics.altimeter), not this event
        if (kind == EVENT_NONE and aux[A_APOGEE] > 0.0 and aux[A_PEND_IDX] < 0.0 and prm[L.P_ALTIMETER_RATE] <= 0.0
                and k_next < int(prm[L.P_N_CHUTES])
                and int(prm[L.P_CHUTE0 + L.CHUTE_STRIDE * k_next + 1]) == L.TRIGGER_ALTITUDE):
            hv = prm[L.P_CHUTE0 + L.CHUTE_STRIDE * k_next + 2]
            if event_value(EVENT_ALTITUDE, x, prm, aux, hv) > 0.0 and event_value(EVENT_ALTITUDE, x_new, prm, aux, hv) <= 0.0:
                kind = EVENT_ALTITUDE
                value = hv
        if kind == EVENT_NONE and x_new[2] < prm[L.P_Z_GROUND] and x[2] >= prm[L.P_Z_GROUND]:
            kind = EVENT_LANDING
    return kind, value


@njit(cache=True, _nrt=False)
def locate(kind, value, t, x, h, phase, prm, aux, tab, delta, act, out, diag0, work):
    """Step size in (0, h] at which event ``kind`` crosses zero (Illinois false position).

    Leaves the state at that instant in ``out`` and returns the step size. ``work`` is the RK4
    scratch (:func:`~gncsim.dynamics.motion.new_work`).
    """
    g_lo = event_value(kind, x, prm, aux, value)
    lo, hi = 0.0, h
    rk4_step_work(t, x, h, phase, aux, prm, tab, delta, act, out, diag0, work)
    g_hi = event_value(kind, out, prm, aux, value)
    side = 0
    hm = hi
    for _ in range(60):
        if g_hi == g_lo:
            hm = hi
        else:
            hm = (lo * g_hi - hi * g_lo) / (g_hi - g_lo)
        if hm <= lo or hm >= hi:
            hm = 0.5 * (lo + hi)
        rk4_step_work(t, x, hm, phase, aux, prm, tab, delta, act, out, diag0, work)
        gm = event_value(kind, out, prm, aux, value)
        if abs(gm) < 1e-10 or hi - lo < 1e-10:
            break
        if (gm > 0.0) == (g_hi > 0.0):
            hi, g_hi = hm, gm
            if side == -1:
                g_lo *= 0.5
            side = -1
        else:
            lo, g_lo = hm, gm
            if side == 1:
                g_hi *= 0.5
            side = 1
    return hm


@njit(cache=True, _nrt=False)
def liftoff_in_step(t, x, h, prm, aux, tab, delta, act, x_new, diag0, dx, diag):
    """Whether the rocket, held on the pad at the step start, lifts off inside the step.

    Lift-off is the instant the along-rail force (thrust minus the weight
    component and drag) first becomes positive. ``diag0`` holds the
    diagnostics at the step start, ``x_new`` the state at its end.
    """
    if aux[A_LIFTOFF] == aux[A_LIFTOFF] or x[3] > 0.0 or not (diag0[D_RAIL_ACCEL] < 0.0):
        return False
    derivatives(t + h, x_new, L.RAIL, aux, prm, tab, delta, act, dx, diag)
    return diag[D_RAIL_ACCEL] > 0.0


@njit(cache=True, _nrt=False)
def locate_liftoff(t, x, h, prm, aux, tab, delta, act, out, diag0, dx, diag, work):
    """Step size in (0, h] at which the held rocket's along-rail acceleration crosses zero (Illinois).

    Leaves the state at that instant in ``out`` and returns the step size. ``work`` is the RK4
    scratch (:func:`~gncsim.dynamics.motion.new_work`).
    """
    lo, hi = 0.0, h
    g_lo = -1.0
    rk4_step_work(t, x, h, L.RAIL, aux, prm, tab, delta, act, out, diag0, work)
    derivatives(t + h, out, L.RAIL, aux, prm, tab, delta, act, dx, diag)
    g_hi = diag[D_RAIL_ACCEL]
    # the start value: the unclamped acceleration at the step start
    derivatives(t, x, L.RAIL, aux, prm, tab, delta, act, dx, diag)
    g_lo = diag[D_RAIL_ACCEL]
    side = 0
    hm = hi
    for _ in range(80):
        hm = (lo * g_hi - hi * g_lo) / (g_hi - g_lo) if g_hi != g_lo else 0.5 * (lo + hi)
        if hm <= lo or hm >= hi:
            hm = 0.5 * (lo + hi)
        rk4_step_work(t, x, hm, L.RAIL, aux, prm, tab, delta, act, out, diag0, work)
        derivatives(t + hm, out, L.RAIL, aux, prm, tab, delta, act, dx, diag)
        gm = diag[D_RAIL_ACCEL]
        if abs(gm) < 1e-12 or hi - lo < 1e-12:
            break
        if gm > 0.0:
            hi, g_hi = hm, gm
            if side == -1:
                g_lo *= 0.5
            side = -1
        else:
            lo, g_lo = hm, gm
            if side == 1:
                g_hi *= 0.5
            side = 1
    return hm
