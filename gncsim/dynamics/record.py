"""What the compiled plant records: running maxima into the event row and time-history rows into the log."""

from __future__ import annotations

import math

from .jit import njit

from . import layout as L
from .bookkeeping import A_OPEN_IDX
from .frames import body_to_inertial_t, dcm_bi_tuple
from .motion import (D_A, D_AIRSPEED, D_ALPHA, D_AX, D_AY, D_AZ, D_FAX, D_FAY, D_FAZ, D_MACH, D_MAX, D_MAY, D_MAZ,
                     D_QBAR, D_RHO, D_THRUST, D_WX, D_WY, D_WZ, D_XCG)

__all__ = ["speed", "update_maxima", "log_row"]


@njit(cache=True, inline="always")
def speed(x):
    """Speed ‖v_B‖ of state ``x``, m/s."""
    return math.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])


@njit(cache=True, inline="always")
def update_maxima(ev, phase, diag0, x_new, t_new, aux):
    """Raise the running maxima of acceleration, Mach and q (from the step-start diagnostics ``diag0``),
    of speed (at the step end, ascent only) and, under canopy, the open parachute's riser force and
    the deceleration it gives the rocket. Returns the speed at the step end."""
    if phase != L.PRELAUNCH:
        acc = math.sqrt(diag0[D_AX] ** 2 + diag0[D_AY] ** 2 + diag0[D_AZ] ** 2)
        if not (acc <= ev[L.E_MAX_ACCEL]):
            ev[L.E_MAX_ACCEL] = acc
        if not (diag0[D_MACH] <= ev[L.E_MAX_MACH]):
            ev[L.E_MAX_MACH] = diag0[D_MACH]
        if not (diag0[D_QBAR] <= ev[L.E_MAX_Q]):
            ev[L.E_MAX_Q] = diag0[D_QBAR]
    if phase == L.DESCENT and aux[A_OPEN_IDX] >= 0.0:
        k = int(aux[A_OPEN_IDX])
        force = math.sqrt(diag0[D_FAX] ** 2 + diag0[D_FAY] ** 2 + diag0[D_FAZ] ** 2)
        if not (force <= ev[L.E_CHUTE_PEAK_FORCE0 + k]):
            ev[L.E_CHUTE_PEAK_FORCE0 + k] = force
            ev[L.E_CHUTE_PEAK_DECEL0 + k] = force / x_new[13]
    sp = speed(x_new)
    if phase != L.DESCENT and not (sp <= ev[L.E_MAX_SPEED]):
        ev[L.E_MAX_SPEED] = sp
        ev[L.E_MAX_SPEED_TIME] = t_new
    return sp


@njit(cache=True, _nrt=False)
def log_row(log, n, t, x, phase, prm, diag, three_dof):
    """Write row ``n`` of one flight's ``log`` (layout ``LOG_COLUMNS``); returns the rows used.

    The ENU velocity is C_BIᵀ v_B (eq. (2) and eq. (6)). Nothing is written once the buffer is full.
    With ``three_dof`` (under a parachute, eq. (16)) the columns the point-mass
    descent does not define are NaN: attitude, body rates, body-frame
    velocity, angle of attack, aerodynamic moments and the CG station.
    """
    if n >= log.shape[0]:
        return n
    r = log[n]
    r[L.L_TIME_S] = t
    r[L.L_PHASE] = phase
    r[L.L_X_EAST_M], r[L.L_Y_NORTH_M], r[L.L_Z_ASL_M] = x[0], x[1], x[2]
    r[L.L_ALTITUDE_AGL_M] = x[2] - prm[L.P_Z_GROUND]
    c = dcm_bi_tuple(x[6], x[7], x[8], x[9])
    vx, vy, vz = body_to_inertial_t(c, x[3], x[4], x[5])
    r[L.L_VX_EAST_MPS], r[L.L_VY_NORTH_MPS], r[L.L_VZ_UP_MPS] = vx, vy, vz
    r[L.L_U_BODY_MPS], r[L.L_V_BODY_MPS], r[L.L_W_BODY_MPS] = x[3], x[4], x[5]
    r[L.L_Q0], r[L.L_Q1], r[L.L_Q2], r[L.L_Q3] = x[6], x[7], x[8], x[9]
    r[L.L_P_RADPS], r[L.L_Q_RADPS], r[L.L_R_RADPS] = x[10], x[11], x[12]
    r[L.L_MASS_KG] = x[13]
    r[L.L_XCG_M] = diag[D_XCG]
    r[L.L_SPEED_MPS] = math.sqrt(vx * vx + vy * vy + vz * vz)
    r[L.L_AIRSPEED_MPS] = diag[D_AIRSPEED]
    r[L.L_MACH] = diag[D_MACH]
    r[L.L_ALPHA_DEG] = math.degrees(diag[D_ALPHA])
    r[L.L_DYNAMIC_PRESSURE_PA] = diag[D_QBAR]
    r[L.L_AX_EAST_MPS2], r[L.L_AY_NORTH_MPS2], r[L.L_AZ_UP_MPS2] = diag[D_AX], diag[D_AY], diag[D_AZ]
    r[L.L_ACCEL_MPS2] = math.sqrt(diag[D_AX] ** 2 + diag[D_AY] ** 2 + diag[D_AZ] ** 2)
    r[L.L_THRUST_N] = diag[D_THRUST]
    r[L.L_AERO_FX_N], r[L.L_AERO_FY_N], r[L.L_AERO_FZ_N] = diag[D_FAX], diag[D_FAY], diag[D_FAZ]
    r[L.L_AERO_MX_NM], r[L.L_AERO_MY_NM], r[L.L_AERO_MZ_NM] = diag[D_MAX], diag[D_MAY], diag[D_MAZ]
    r[L.L_WIND_EAST_MPS], r[L.L_WIND_NORTH_MPS], r[L.L_WIND_UP_MPS] = diag[D_WX], diag[D_WY], diag[D_WZ]
    r[L.L_DENSITY_KGPM3] = diag[D_RHO]
    r[L.L_SPEED_OF_SOUND_MPS] = diag[D_A]
    if three_dof:
        for col in (L.L_U_BODY_MPS, L.L_V_BODY_MPS, L.L_W_BODY_MPS, L.L_Q0, L.L_Q1, L.L_Q2, L.L_Q3, L.L_P_RADPS,
                    L.L_Q_RADPS, L.L_R_RADPS, L.L_XCG_M, L.L_ALPHA_DEG, L.L_AERO_MX_NM, L.L_AERO_MY_NM,
                    L.L_AERO_MZ_NM):
            r[col] = math.nan
    return n + 1
