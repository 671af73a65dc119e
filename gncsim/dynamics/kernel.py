"""The compiled continuous plant: one call integrates a batch of flights to a common time.

:func:`advance` is the batch loop. For each flight it selects the flight's
tables (:func:`~gncsim.dynamics.tables.flight_tables`) and repeats, up to the
target time, the named steps of one integration step:

0. a watchdog on the number of steps, which ends a flight that stops advancing;
1. the step end, clipped to the events whose time is known
   (:func:`~gncsim.dynamics.phases.step_end`);
2. one RK4 step of eq. (1), eq. (2), eq. (3), eq. (4) and eq. (5) (:func:`~gncsim.dynamics.motion.rk4_step`),
   with the forces of eq. (14), eq. (15) and eq. (16) by source (:mod:`gncsim.dynamics.forces`);
3. event detection and location inside the step, lift-off included (:mod:`gncsim.dynamics.events`);
4. running maxima (:func:`~gncsim.dynamics.record.update_maxima`);
5. divergence checks and the phase machine of section III.B
   (:mod:`gncsim.dynamics.phases`);
6. the log row (:func:`~gncsim.dynamics.record.log_row`).

Frames (paper Fig. 2): the inertial frame is ENU; body x points out of the
nose. This module also re-exports the pieces other code and tests use.
"""

from __future__ import annotations

import numpy as np
from .jit import njit

from . import layout as L
from .bookkeeping import (A_AFTER_T, A_APOGEE, A_CDA, A_DONE, A_LAST_LOG, A_LIFTOFF, A_NEXT_CHUTE, A_PEND_IDX,
                          A_OPEN_IDX, A_PEND_T, A_RX, A_RY, A_RZ, A_STEPS, A_T, A_VZPREV, AUX_NAMES, N_AUX)
from .environment import atmosphere_at, wind_at
from .events import EVENT_NONE, EVENT_RAIL, detect_event, liftoff_in_step, locate, locate_liftoff
from .forces import thrust_at
from .frames import dcm_bi, quat_from_dcm_bi
from .interpolation import interp1, interp2
from .mass import mass_properties
from .motion import (D_A, D_AIRSPEED, D_ALPHA, D_AX, D_AY, D_AZ, D_FAX, D_FAY, D_FAZ, D_MACH, D_MAX, D_MAY,
                     D_MAZ, D_QBAR, D_RHO, D_THRUST, D_WX, D_WY, D_WZ, D_XCG, N_DIAG, derivatives, new_work, rk4_step,
                     rk4_step_work)
from .phases import FAILURE_STALLED, check_failure, max_steps, step_end, transitions
from .record import log_row, update_maxima
from .flight_view import flight_tables

__all__ = [
    "advance", "derivatives", "rk4_step", "interp1", "interp2", "dcm_bi", "quat_from_dcm_bi", "mass_properties",
    "wind_at", "atmosphere_at", "thrust_at", "flight_tables", "AUX_NAMES", "N_AUX", "N_DIAG",
    "A_T", "A_APOGEE", "A_NEXT_CHUTE", "A_PEND_IDX", "A_PEND_T", "A_AFTER_T", "A_CDA", "A_RX", "A_RY", "A_RZ",
    "A_LAST_LOG", "A_VZPREV", "A_STEPS", "A_DONE", "A_LIFTOFF", "A_OPEN_IDX", "FAILURE_STALLED",
    "D_MACH", "D_ALPHA", "D_QBAR", "D_THRUST", "D_FAX", "D_FAY", "D_FAZ", "D_MAX", "D_MAY", "D_MAZ", "D_AX", "D_AY",
    "D_AZ", "D_AIRSPEED", "D_WX", "D_WY", "D_WZ", "D_RHO", "D_A", "D_XCG",
]



@njit(cache=True, _nrt=False)
def _advance_flight(i, t_target, x, phase, aux, ev, prm, tab, delta, act, log, log_n, log_interval, do_log,
                    x_new, x_evt, diag0, diag_tmp, work):
    """Integrate flight ``i`` up to ``t_target`` or until it ends; returns its phase."""
    t = aux[A_T]
    t_burn = prm[L.P_T_IGNITION] + prm[L.P_BURN_TIME]
    motor = tab.motor
    steps_limit = max_steps(prm)
    while t < t_target - 1e-12:
        h = step_end(t, t_target, phase, prm, aux, motor, t_burn) - t
        if h <= 0.0:
            h = 0.0
        if phase == L.PRELAUNCH:
            for k in range(14):
                x_new[k] = x[k]
            derivatives(t, x, phase, aux, prm, tab, delta, act, x_evt, diag0)
        else:
            rk4_step_work(t, x, h, phase, aux, prm, tab, delta, act, x_new, diag0, work)
        kind, value = detect_event(phase, x, x_new, prm, aux)
        if kind != EVENT_NONE:
            h = locate(kind, value, t, x, h, phase, prm, aux, tab, delta, act, x_new, diag_tmp, work)
        lifted = False
        if phase == L.RAIL and kind == EVENT_NONE and liftoff_in_step(t, x, h, prm, aux, tab, delta, act,
                                                                       x_new, diag0, x_evt, diag_tmp):
            h = locate_liftoff(t, x, h, prm, aux, tab, delta, act, x_new, diag_tmp, x_evt, diag_tmp, work)
            lifted = True
        t_new = t + h
        sp = update_maxima(ev, phase, diag0, x_new, t_new, aux)
        for k in range(14):
            x[k] = x_new[k]
        t = t_new
        if lifted:
            aux[A_LIFTOFF] = t
        aux[A_STEPS] += 1.0
        phase, failed = check_failure(x, phase, aux, diag0, ev)
        if not failed and aux[A_STEPS] > steps_limit:
            phase = L.FAILED
            ev[L.E_FAILURE] = FAILURE_STALLED
            failed = True
        mach = 0.0
        if kind == EVENT_RAIL:
            derivatives(t, x, phase, aux, prm, tab, delta, act, x_evt, diag_tmp)
            mach = diag_tmp[D_MACH]
        phase, logged = transitions(kind, t, x, phase, sp, mach, t_burn, prm, aux, ev, tab)
        logged = logged or failed or lifted or kind != EVENT_NONE
        if do_log and (logged or t - aux[A_LAST_LOG] >= log_interval - 1e-12
                       or phase == L.LANDED or phase == L.FAILED):
            dphase = phase
            if phase == L.LANDED or phase == L.FAILED:
                dphase = L.DESCENT if aux[A_CDA] > 0.0 else L.COAST
            elif phase == L.COAST and t == ev[L.E_BURNOUT_TIME]:
                dphase = L.POWERED  # the burnout row shows the thrust just before burnout
            derivatives(t, x, dphase, aux, prm, tab, delta, act, x_evt, diag_tmp)
            log_n[i] = log_row(log, log_n[i], t, x, phase, prm, diag_tmp, dphase == L.DESCENT)
            aux[A_LAST_LOG] = t
        if phase == L.LANDED or phase == L.FAILED:
            ev[L.E_END_TIME] = t
            aux[A_DONE] = 1.0
            break
    aux[A_T] = t
    return phase


@njit(cache=True)
def advance(t_target, states, phases, aux, events, params, tables, deltas, actuator_fm, log, log_n, log_interval):
    """Integrate every flight of the batch up to ``t_target`` (or until it ends).

    Parameters
    ----------
    t_target : float
        Common time to stop at (the next flight-software sample, or the end).
    states : ndarray (N, 14)
        Truth states, updated in place.
    phases : ndarray (N,) int64
        Flight phases, updated in place.
    aux : ndarray (N, N_AUX)
        Per-flight bookkeeping (time, armed parachutes, rail origin), updated in place.
    events : ndarray (N, N_EVENTS)
        Event times and values, updated in place (NaN until they happen).
    params : ndarray (N, N_PARAMS)
        Packed parameters.
    tables : PlantTables
        Aerodynamic table sets and each flight's set, fins, motor, atmosphere, turbulence
        (:mod:`gncsim.dynamics.tables`).
    deltas : ndarray (N, nF)
        Fin deflection commands, rad, held constant over this call.
    actuator_fm : ndarray (N, 6)
        Actuator force (N) and moment about the CG (N·m) in the body frame, F_B^d and
        M_B^d of eq. (14) and eq. (15), held constant over this call.
    log : ndarray (N, rows, N_LOG)
        Time-history log (rows may be 0 to log nothing).
    log_n : ndarray (N,) int64
        Rows used in ``log`` per flight.
    log_interval : float
        Minimum time between logged rows, s (0 logs every step). Events are always logged.

    Returns
    -------
    int
        Number of flights still running.
    """
    running = 0
    x_new = np.empty(14)
    x_evt = np.empty(14)
    diag0 = np.empty(N_DIAG)
    diag_tmp = np.empty(N_DIAG)
    work = new_work()
    do_log = log.shape[1] > 0
    for i in range(states.shape[0]):
        if aux[i, A_DONE] > 0.0:
            continue
        tab = flight_tables(tables, i)
        phases[i] = _advance_flight(i, t_target, states[i], phases[i], aux[i], events[i], params[i], tab, deltas[i],
                                    actuator_fm[i], log[i], log_n, log_interval, do_log, x_new, x_evt, diag0,
                                    diag_tmp, work)
        if aux[i, A_DONE] == 0.0:
            running += 1
    return running
