"""Equations of motion, eq. (1), eq. (2), eq. (3), eq. (4) and eq. (5), and the RK4 step of the compiled plant.

:func:`derivatives` sums the forces of eq. (14) and the moments of eq. (15)
by source (:mod:`gncsim.dynamics.forces`) and applies the phase's equations:
the 6-DOF rigid body of eq. (2), eq. (3), eq. (4) and eq. (5), the rail constraint, or the 3-DOF
parachute descent of eq. (16).
"""

from __future__ import annotations

import math

import numpy as np
from .jit import njit

from . import layout as L
from .environment import atmosphere_at, wind_at
from .forces import actuator_force, aero_forces, canopy, earth_rotation_accel, gravity_at, parachute_force, thrust_at
from .frames import body_to_inertial_t, dcm_bi_tuple, inertial_to_body_t, quaternion_rate
from .mass import mass_flow, mass_properties_tuple

__all__ = [
    "derivatives", "rk4_step", "rk4_step_work", "new_work", "N_WORK_ROWS", "N_DIAG", "D_MACH", "D_ALPHA", "D_QBAR", "D_THRUST", "D_FAX", "D_FAY", "D_FAZ",
    "D_MAX", "D_MAY", "D_MAZ", "D_AX", "D_AY", "D_AZ", "D_AIRSPEED", "D_WX", "D_WY", "D_WZ", "D_RHO", "D_A",
    "D_XCG", "D_RAIL_ACCEL",
]

#: Diagnostics returned by :func:`derivatives` (one float each).
#: ``D_RAIL_ACCEL`` is the along-rail acceleration before the pad holds the rocket (rail phase only).
N_DIAG = 21
(D_MACH, D_ALPHA, D_QBAR, D_THRUST, D_FAX, D_FAY, D_FAZ, D_MAX, D_MAY, D_MAZ, D_AX, D_AY, D_AZ, D_AIRSPEED,
 D_WX, D_WY, D_WZ, D_RHO, D_A, D_XCG, D_RAIL_ACCEL) = range(N_DIAG)


@njit(cache=True, inline="always")
def _solve3(a, b0, b1, b2):
    """Solve the 3×3 system a·x = b by Cramer's rule; ``a`` row-major as a 9-tuple."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = a
    det = (a00 * (a11 * a22 - a12 * a21)
           - a01 * (a10 * a22 - a12 * a20)
           + a02 * (a10 * a21 - a11 * a20))
    inv = 1.0 / det
    x0 = inv * (b0 * (a11 * a22 - a12 * a21)
                - a01 * (b1 * a22 - a12 * b2)
                + a02 * (b1 * a21 - a11 * b2))
    x1 = inv * (a00 * (b1 * a22 - a12 * b2)
                - b0 * (a10 * a22 - a12 * a20)
                + a02 * (a10 * b2 - b1 * a20))
    x2 = inv * (a00 * (a11 * b2 - b1 * a21)
                - a01 * (a10 * b2 - b1 * a20)
                + b0 * (a10 * a21 - a11 * a20))
    return x0, x1, x2


@njit(cache=True, inline="always")
def _descent(t, x, m, g, rho, a_snd, wx, wy, wz, prm, aux, dx, diag):
    """3-DOF parachute descent, eq. (16), with the canopy's inflation and added mass: v_B = v_I.

    The canopy carries an added (apparent) air mass m_a = ρ V (:func:`~gncsim.dynamics.forces.canopy`).
    Air taken in from the wind (velocity w) is brought to the canopy's velocity v, so with
    ṁ_a = ρ dV/dt the momentum balance of rocket and air is::

        (m + m_a) dv/dt = F_D + m g − (v − w) max(ṁ_a, 0)

    (the weight and the buoyancy of the carried air cancel; air let go keeps its momentum, and
    the change of ρ with height during the opening is left out). The diagnostics' force is the riser
    force on the rocket, m (dv/dt − g): the parachute drag itself once the canopy is steady.
    """
    cda, vol, dvol = canopy(t, prm, aux)
    fx, fy, fz, vr = parachute_force(x[3], x[4], x[5], wx, wy, wz, rho, cda)
    ma = rho * vol
    mdot = rho * dvol if dvol > 0.0 else 0.0
    fx -= (x[3] - wx) * mdot
    fy -= (x[4] - wy) * mdot
    fz -= (x[5] - wz) * mdot
    mt = m + ma
    ex, ey, ez = earth_rotation_accel(prm, x[0], x[1], x[2], x[3], x[4], x[5])
    dx[0], dx[1], dx[2] = x[3], x[4], x[5]
    dx[3], dx[4], dx[5] = fx / mt + ex, fy / mt + ey, (fz - m * g) / mt + ez
    diag[D_AX], diag[D_AY], diag[D_AZ] = dx[3], dx[4], dx[5]
    diag[D_AIRSPEED] = vr
    diag[D_MACH] = vr / a_snd
    diag[D_QBAR] = 0.5 * rho * vr * vr
    diag[D_FAX], diag[D_FAY], diag[D_FAZ] = m * dx[3], m * dx[4], m * (dx[5] + g)


@njit(cache=True, _nrt=False)
def derivatives(t, x, phase, aux, prm, tab, delta, act, dx, diag):
    """State derivative, eq. (1), eq. (2), eq. (3), eq. (4) and eq. (5) with the forces of eq. (14) and moments of eq. (15).

    Parameters
    ----------
    t : float
        Time, s.
    x : ndarray (14,)
        State (p_I, v_B, q_IB, ω_B, m).
    phase : int
        Flight phase (layout.PHASE_NAMES). The rail phase keeps the attitude
        and applies only the body-x force; the descent phase is the 3-DOF
        parachute model of eq. (16); pre-launch, landed and failed do not move.
        Thrust acts in the rail and powered phases only (the powered phase
        ends at the burnout instant).
    aux : ndarray (N_AUX,)
        The flight's bookkeeping row (:mod:`gncsim.dynamics.bookkeeping`): the open
        parachute and its opening (descent phase), read only.
    prm : ndarray (N_PARAMS,)
        The flight's parameter row.
    tab : FlightTables
        The flight's tables (:func:`gncsim.dynamics.tables.flight_tables`).
    delta : ndarray (nF,)
        Commanded fin deflections, rad (held between flight-software samples).
    act : ndarray (6,)
        Actuator force and moment about the CG in the body frame, F_B^d and
        M_B^d of eq. (14) and eq. (15) (not applied in the descent phase).
    dx : ndarray (14,)
        Output: the derivative.
    diag : ndarray (N_DIAG,)
        Output: Mach, α, dynamic pressure, thrust, aero force and moment,
        inertial acceleration, airspeed, wind, density, speed of sound, CG.
    """
    for k in range(14):
        dx[k] = 0.0
    for k in range(N_DIAG):
        diag[k] = 0.0
    if phase == L.PRELAUNCH or phase == L.LANDED or phase == L.FAILED:
        return
    g = gravity_at(prm, x[2])
    m = x[13]
    # ---------------------------------------------------------- environment at the CG
    _, _, rho, a_snd = atmosphere_at(tab.atmosphere, x[2])
    wx, wy, wz = wind_at(x[2], prm, tab.atmosphere, tab.turb_grid, tab.turb_row)
    diag[D_WX], diag[D_WY], diag[D_WZ] = wx, wy, wz
    diag[D_RHO], diag[D_A] = rho, a_snd

    if phase == L.DESCENT:
        _descent(t, x, m, g, rho, a_snd, wx, wy, wz, prm, aux, dx, diag)
        return

    c = dcm_bi_tuple(x[6], x[7], x[8], x[9])
    xcg, ixx, iyy, izz, ixy, ixz, iyz = mass_properties_tuple(m, prm)
    inertia = (ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)
    diag[D_XCG] = xcg

    # ---------------------------------------------------------- air-relative velocity in the body frame
    bwx, bwy, bwz = inertial_to_body_t(c, wx, wy, wz)
    u = x[3] - bwx
    v = x[4] - bwy
    w = x[5] - bwz
    vair = math.sqrt(u * u + v * v + w * w)
    mach = vair / a_snd
    qbar = 0.5 * rho * vair * vair
    vperp = math.sqrt(v * v + w * w)
    alpha = math.atan2(vperp, u)
    diag[D_MACH], diag[D_ALPHA], diag[D_QBAR], diag[D_AIRSPEED] = mach, alpha, qbar, vair

    # ---------------------------------------------------------- eq. (14) and (15), by source
    # thrust only before burnout: the coast phase starts at the burnout instant, so no RK4 stage
    # of a step after burnout samples the curve's last point
    thrust = thrust_at(t, prm, tab.motor) if phase == L.RAIL or phase == L.POWERED else 0.0
    diag[D_THRUST] = thrust
    fax, fay, faz, max_, may, maz = aero_forces(prm, tab.aero, tab.fins, delta, u, v, w, vair, vperp, alpha,
                                                mach, qbar, rho, a_snd, xcg, x[10], x[11], x[12], thrust > 0.0)
    diag[D_FAX], diag[D_FAY], diag[D_FAZ] = fax, fay, faz
    diag[D_MAX], diag[D_MAY], diag[D_MAZ] = max_, may, maz
    gx, gy, gz = c[2] * (-m * g), c[5] * (-m * g), c[8] * (-m * g)  # weight C_BI·(0, 0, −m g)
    dfx, dfy, dfz, dmx, dmy, dmz = actuator_force(act)
    fx = fax + thrust + gx + dfx
    fy = fay + gy + dfy
    fz = faz + gz + dfz
    mx = max_ + dmx
    my = may + dmy
    mz = maz + dmz

    dx[13] = mass_flow(thrust, prm)  # eq. (1)

    # Coriolis and centrifugal terms of the rotating Earth (zeros without earth_rotation), body frame
    vix, viy, viz = body_to_inertial_t(c, x[3], x[4], x[5])
    eix, eiy, eiz = earth_rotation_accel(prm, x[0], x[1], x[2], vix, viy, viz)
    ebx, eby, ebz = inertial_to_body_t(c, eix, eiy, eiz)
    if phase == L.RAIL:
        # attitude held to the rail, body-x force only
        ax = fx / m + ebx
        diag[D_RAIL_ACCEL] = ax
        if x[3] <= 0.0 and ax < 0.0:
            ax = 0.0
        dx[3] = ax
        fy = 0.0
        fz = 0.0
        vx, vy, vz = x[3], 0.0, 0.0
    else:
        vx, vy, vz = x[3], x[4], x[5]
        wbx, wby, wbz = x[10], x[11], x[12]
        # eq. (3)
        dx[3] = fx / m - (wby * vz - wbz * vy) + ebx
        dx[4] = fy / m - (wbz * vx - wbx * vz) + eby
        dx[5] = fz / m - (wbx * vy - wby * vx) + ebz
        # eq. (5)
        iw0 = inertia[0] * wbx + inertia[1] * wby + inertia[2] * wbz
        iw1 = inertia[3] * wbx + inertia[4] * wby + inertia[5] * wbz
        iw2 = inertia[6] * wbx + inertia[7] * wby + inertia[8] * wbz
        dx[10], dx[11], dx[12] = _solve3(inertia, mx - (wby * iw2 - wbz * iw1), my - (wbz * iw0 - wbx * iw2),
                                         mz - (wbx * iw1 - wby * iw0))
        # eq. (4) with Ω(ω) of eq. (7)
        # the attitude is to the ENU frame, which turns with the Earth at Ω: the rate relative to it is ω − C_BI Ω
        obx, oby, obz = inertial_to_body_t(c, prm[L.P_EARTH_RATE_E], prm[L.P_EARTH_RATE_N], prm[L.P_EARTH_RATE_U])
        dx[6], dx[7], dx[8], dx[9] = quaternion_rate(x[6], x[7], x[8], x[9], wbx - obx, wby - oby, wbz - obz)
    # eq. (2): position rate is the body velocity rotated to the inertial frame (C_BI transposed)
    dx[0], dx[1], dx[2] = body_to_inertial_t(c, vx, vy, vz)
    # inertial acceleration a_I = C_BI^T F_B / m
    if phase == L.RAIL:
        bx, by, bz = dx[3], 0.0, 0.0
    else:
        bx, by, bz = fx / m + ebx, fy / m + eby, fz / m + ebz
    diag[D_AX], diag[D_AY], diag[D_AZ] = body_to_inertial_t(c, bx, by, bz)


#: Rows of the scratch array of :func:`rk4_step_work`: k1 to k4, the stage state and the stage diagnostics.
N_WORK_ROWS = 6


@njit(cache=True, _nrt=False)
def rk4_step_work(t, x, h, phase, aux, prm, tab, delta, act, out, diag0, work):
    """:func:`rk4_step` with its scratch in ``work`` (``(N_WORK_ROWS, max(14, N_DIAG))``, reused between steps)."""
    n = x.shape[0]
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    tmp = work[4]
    dg = work[5]
    derivatives(t, x, phase, aux, prm, tab, delta, act, k1, diag0)
    for k in range(n):
        tmp[k] = x[k] + 0.5 * h * k1[k]
    derivatives(t + 0.5 * h, tmp, phase, aux, prm, tab, delta, act, k2, dg)
    for k in range(n):
        tmp[k] = x[k] + 0.5 * h * k2[k]
    derivatives(t + 0.5 * h, tmp, phase, aux, prm, tab, delta, act, k3, dg)
    for k in range(n):
        tmp[k] = x[k] + h * k3[k]
    derivatives(t + h, tmp, phase, aux, prm, tab, delta, act, k4, dg)
    for k in range(n):
        out[k] = x[k] + h / 6.0 * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k])
    qn = math.sqrt(out[6] ** 2 + out[7] ** 2 + out[8] ** 2 + out[9] ** 2)
    if qn > 0.0:
        for k in range(6, 10):
            out[k] /= qn


@njit(cache=True)
def new_work():
    """Scratch array for :func:`rk4_step_work`."""
    return np.empty((N_WORK_ROWS, max(14, N_DIAG)))


@njit(cache=True)
def rk4_step(t, x, h, phase, aux, prm, tab, delta, act, out, diag0):
    """One classical fourth-order Runge–Kutta step of size ``h`` of eq. (1), eq. (2), eq. (3), eq. (4) and eq. (5); renormalises the quaternion.

    ``diag0`` receives the diagnostics at the start of the step.
    """
    rk4_step_work(t, x, h, phase, aux, prm, tab, delta, act, out, diag0, new_work())
