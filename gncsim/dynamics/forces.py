"""Forces and moments by source, eq. (14), eq. (15) and eq. (16): gravity, thrust, body and fin aerodynamics, actuator, parachute.

Every function works on one flight: ``prm`` is its parameter row
(:mod:`gncsim.dynamics.layout`) and ``aero``/``fins``/``motor`` its
:class:`~gncsim.dynamics.tables.FlightTables` members. Body-frame vectors are
returned as tuples of floats. Stations are metres from the nose tip, positive
aft, so a station ``s`` sits at body-x coordinate ``x_cg - s``.
"""

from __future__ import annotations

import math

from .jit import njit

from . import layout as L
from .bookkeeping import A_CDA, A_CDA0, A_FILL_T, A_OPEN_IDX, A_OPEN_T, A_VOL0
from .interpolation import bracket, bracket_near, grid_bracket, interp1, lerp1, lerp2

__all__ = [
    "thrust_at", "next_thrust_breakpoint", "gravity_at", "gravity_body", "body_aero", "fin_aero", "aero_forces",
    "actuator_force", "parachute_force", "canopy", "earth_rotation_accel",
]

_INF = 1.0e300


# ----------------------------------------------------------------- thrust F_B^T
@njit(cache=True, inline="always")
def thrust_at(t, prm, motor):
    """Thrust T(t) along body +x, N: the curve scaled in magnitude and time (section VII); F_B^T of eq. (14)."""
    tau = t - prm[L.P_T_IGNITION]
    if tau < 0.0 or tau > prm[L.P_BURN_TIME]:
        return 0.0
    return prm[L.P_THRUST_SCALE] * interp1(motor.time, motor.thrust, tau / prm[L.P_TIME_SCALE])


@njit(cache=True)
def next_thrust_breakpoint(t, prm, motor):
    """First thrust-curve point strictly after ``t`` (in simulation time); 1e300 past the last one."""
    tt = motor.time
    tau = (t - prm[L.P_T_IGNITION]) / prm[L.P_TIME_SCALE]
    lo, hi = 0, tt.shape[0] - 1
    if tau >= tt[hi]:
        return _INF
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if tt[mid] <= tau + 1e-12:
            lo = mid
        else:
            hi = mid
    k = lo if tt[lo] > tau + 1e-12 else hi
    return prm[L.P_T_IGNITION] + prm[L.P_TIME_SCALE] * tt[k]


# ----------------------------------------------------------------- gravity C_BI F_I^g
@njit(cache=True, inline="always")
def gravity_at(prm, z):
    """Gravity at height ``z`` above sea level, g₀ (1 − k₁ z + k₂ z²), m/s² (:mod:`gncsim.environment.gravity`).

    With k₁ = k₂ = 0 (a constant gravity) this is g₀ exactly.
    """
    return prm[L.P_GRAVITY] * (1.0 - prm[L.P_GRAVITY_K1] * z + prm[L.P_GRAVITY_K2] * z * z)


@njit(cache=True)
def gravity_body(c, m, g):
    """Weight in the body frame, C_BI·(0, 0, −m g), the first term of eq. (14)."""
    return c[0, 2] * (-m * g), c[1, 2] * (-m * g), c[2, 2] * (-m * g)


# ----------------------------------------------------------------- aerodynamics F_B^a, M_B^a
@njit(cache=True, inline="always")
def body_aero(prm, mi, mf, mi1, alpha_g, ca_tab, cn_tab, xcp_tab, cmq_tab, u, v, w, vair, vperp, alpha, qbar, xcg,
              q_rate, r_rate):
    """Body axial and normal force and its moment about the CG, with pitch damping (section IV.B).

    The part of F_B^a and M_B^a of eq. (14) and eq. (15) that the body (nose, tube,
    transitions) carries: an axial force from CA (power on or off), a normal
    force in the plane of the total angle of attack α at the body CP, and the
    damping moment of C_mq. ``ca_tab`` is the power-on or power-off CA table,
    ``cn_tab``/``xcp_tab``/``cmq_tab`` the body CN, CP station and C_mq tables of
    the flight's :class:`~gncsim.dynamics.tables.AeroSet`; ``(mi, mf, mi1)`` the flight's Mach
    number on their Mach grid (:func:`~gncsim.dynamics.interpolation.grid_bracket`), shared by
    every table. Returns ``(fx, fy, fz, mx, my, mz)`` in the body frame.
    """
    sref = prm[L.P_REF_AREA]
    dref = prm[L.P_REF_LENGTH]
    fax = 0.0
    fay = 0.0
    faz = 0.0
    max_ = 0.0
    may = 0.0
    maz = 0.0
    a_tab = alpha if alpha <= math.pi / 2 else math.pi - alpha
    aj, af = bracket(alpha_g, a_tab)
    ca = lerp2(ca_tab, mi, mf, mi1, aj, af)
    fax = -prm[L.P_K_CA] * qbar * sref * ca * (1.0 if u >= 0.0 else -1.0)
    if vperp > 1.0e-9:
        cn = lerp2(cn_tab, mi, mf, mi1, aj, af) * prm[L.P_K_CN]
        xcp = lerp2(xcp_tab, mi, mf, mi1, aj, af)
        fn = qbar * sref * cn
        fny = -fn * v / vperp
        fnz = -fn * w / vperp
        arm = xcg - xcp  # body-x coordinate of the CP relative to the CG
        fay += fny
        faz += fnz
        may += -arm * fnz
        maz += arm * fny
    # body pitch damping
    cmq = lerp1(cmq_tab, mi, mf, mi1)
    kd = qbar * sref * dref * cmq * dref / (2.0 * vair)
    may += kd * q_rate
    maz += kd * r_rate
    return fax, fay, faz, max_, may, maz


@njit(cache=True, inline="always")
def fin_aero(prm, mach_g, mi, mf, mi1, alpha_g, fin_set, fin_cos, fin_sin, fin_cant, fin_cn, fin_xcp, fin_rcp, delta,
             u, v, w, p_rate, q_rate, r_rate, xcg, rho, a_snd, fy, fz, mx, my, mz):
    """Adds every fin panel's normal force and moment to the sums ``fy, fz, mx, my, mz`` (section IV.B).

    Each panel i at roll position θ_i (``fin_cos``, ``fin_sin``: cos θ_i, sin θ_i) gets its own
    local velocity at its CP (air-relative velocity plus ω × r), its local angle of attack minus
    its cant and deflection δ_i, and its local Mach number; its normal force acts
    along e_n = (0, −sin θ, cos θ). This is the fin part of F_B^a and M_B^a of
    eq. (14) and eq. (15). The fin arrays are those of the flight's
    :class:`~gncsim.dynamics.tables.FlightFins` and
    :class:`~gncsim.dynamics.tables.AeroSet`; ``(mi, mf, mi1)`` the flight's Mach number on
    ``mach_g`` (:func:`~gncsim.dynamics.interpolation.grid_bracket`). Returns the updated ``(fy, fz, mx, my, mz)``.
    """
    sref = prm[L.P_REF_AREA]
    aj = 0
    for j in range(fin_cos.shape[0]):
        s = fin_set[j]
        ct, st = fin_cos[j], fin_sin[j]
        rcp = fin_rcp[s]
        xf = xcg - lerp1(fin_xcp[s], mi, mf, mi1)
        ry, rz = rcp * ct, rcp * st
        # local velocity at the fin CP: v_air + ω × r
        lu = u + q_rate * rz - r_rate * ry
        lv = v + r_rate * xf - p_rate * rz
        lw = w + p_rate * ry - q_rate * xf
        wn = -st * lv + ct * lw  # along the fin normal e_n = (0, -sinθ, cosθ)
        lspeed = math.sqrt(lu * lu + lv * lv + lw * lw)
        if lspeed < 1.0e-9:
            continue
        alf = math.atan2(wn, abs(lu)) - (fin_cant[j] + delta[j])
        sgn = 1.0 if alf >= 0.0 else -1.0
        aa = abs(alf)
        if aa > math.pi / 2:
            aa = math.pi / 2
        qf = 0.5 * rho * lspeed * lspeed
        # the panel's local Mach number is near the flight's: its interval is tried first
        if mi1 == mi:
            li, lf, li1 = mi, mf, mi1
        else:
            li, lf = bracket_near(mach_g, lspeed / a_snd, mi)
            li1 = li + 1
        aj, af = bracket_near(alpha_g, aa, aj)
        cnf = lerp2(fin_cn[s], li, lf, li1, aj, af) * prm[L.P_K_CN]
        fmag = -sgn * qf * sref * cnf  # along e_n
        fyj = -st * fmag
        fzj = ct * fmag
        fy += fyj
        fz += fzj
        # moment r × F with r = (xf, ry, rz), F = (0, fy, fz)
        mx += ry * fzj - rz * fyj
        my += -xf * fzj
        mz += xf * fyj
    return fy, fz, mx, my, mz


@njit(cache=True, inline="always")
def aero_forces(prm, aero, fins, delta, u, v, w, vair, vperp, alpha, mach, qbar, rho, a_snd, xcg,
                p_rate, q_rate, r_rate, powered):
    """Total aerodynamic force F_B^a and moment M_B^a about the CG, eq. (14) and eq. (15) (section IV.B).

    Body (:func:`body_aero`) plus fins (:func:`fin_aero`) for the flight's
    :class:`~gncsim.dynamics.tables.AeroSet` ``aero`` and
    :class:`~gncsim.dynamics.tables.FlightFins` ``fins``; the moment is scaled
    by the flight's ``k_cm``. Zero below 1 µm/s of airspeed.
    Returns ``(fx, fy, fz, mx, my, mz)``.
    """
    mach_g, alpha_g = aero.mach, aero.alpha
    fax = 0.0
    fay = 0.0
    faz = 0.0
    max_ = 0.0
    may = 0.0
    maz = 0.0
    if vair > 1.0e-6:
        mi, mf, mi1 = grid_bracket(mach_g, mach)  # one search for every table on the Mach grid
        fax, fay, faz, max_, may, maz = body_aero(prm, mi, mf, mi1, alpha_g, aero.ca_on if powered else aero.ca_off,
                                                  aero.body_cn, aero.body_xcp, aero.body_cmq, u, v, w, vair, vperp,
                                                  alpha, qbar, xcg, q_rate, r_rate)
        fay, faz, max_, may, maz = fin_aero(prm, mach_g, mi, mf, mi1, alpha_g, fins.fin_set, fins.cos_theta,
                                            fins.sin_theta, fins.cant, aero.fin_cn, aero.fin_xcp, aero.fin_rcp,
                                            delta, u, v, w, p_rate, q_rate, r_rate, xcg, rho, a_snd,
                                            fay, faz, max_, may, maz)
    kcm = prm[L.P_K_CM]
    return fax, fay, faz, max_ * kcm, may * kcm, maz * kcm


# ----------------------------------------------------------------- Earth rotation
@njit(cache=True, inline="always")
def earth_rotation_accel(prm, x, y, z, vx, vy, vz):
    """Coriolis and centrifugal accelerations in the launch-site ENU frame, −2 Ω×v − Ω×(Ω×r), m/s².

    Ω is the Earth's rate in ENU (zeros without ``earth_rotation``); v the velocity relative to the
    Earth; r the position from the launch point (the centrifugal acceleration there is part of g).
    """
    ox, oy, oz = prm[L.P_EARTH_RATE_E], prm[L.P_EARTH_RATE_N], prm[L.P_EARTH_RATE_U]
    rz = z - prm[L.P_Z_GROUND]
    cx = oy * rz - oz * y
    cy = oz * x - ox * rz
    cz = ox * y - oy * x
    ax = -2.0 * (oy * vz - oz * vy) - (oy * cz - oz * cy)
    ay = -2.0 * (oz * vx - ox * vz) - (oz * cx - ox * cz)
    az = -2.0 * (ox * vy - oy * vx) - (ox * cy - oy * cx)
    return ax, ay, az


# ----------------------------------------------------------------- actuator F_B^d, M_B^d
@njit(cache=True)
def actuator_force(act):
    """Actuator force F_B^d and moment M_B^d about the CG, body frame, eq. (14) and eq. (15).

    ``act`` is the flight's ``(Fx, Fy, Fz, Mx, My, Mz)``, held between
    flight-software samples. Returns it as a tuple.
    """
    return act[0], act[1], act[2], act[3], act[4], act[5]


# ----------------------------------------------------------------- parachute, eq. (16)
@njit(cache=True, inline="always")
def parachute_force(vx, vy, vz, wx, wy, wz, rho, cda):
    """Parachute drag −½ ρ C_D A ‖v_rel‖ v_rel in ENU, the aerodynamic term of eq. (16).

    Returns ``(fx, fy, fz, airspeed)``.
    """
    vrx, vry, vrz = vx - wx, vy - wy, vz - wz
    vr = math.sqrt(vrx * vrx + vry * vry + vrz * vrz)
    k = -0.5 * rho * cda * vr
    return k * vrx, k * vry, k * vrz, vr


@njit(cache=True, inline="always")
def canopy(t, prm, aux):
    """Drag area (m²), added-air volume (m³) and its rate (m³/s) of the open canopy at ``t``.

    The opening of parachute k starts at ``aux[A_OPEN_T]`` and lasts the filling time
    t_f = ``aux[A_FILL_T]`` (0: an instant step, or an opening that is over). With τ = (t − t_open)/t_f clipped to [0, 1]
    and the inflation fraction φ = τⁿ (n the parachute's filling exponent), the drag area
    and the volume of air the canopy carries grow from those of the canopy it replaces
    (S₀, V₀) to its own (S₁, V₁)::

        C_D S(t) = S₀ + (S₁ − S₀) φ,    V(t) = V₀ + (V₁ − V₀) φ^{3/2}

    (the volume goes as the cube of the inflated diameter, the drag area as its square).
    """
    cda1 = aux[A_CDA]
    k = int(aux[A_OPEN_IDX])
    if k < 0:
        return cda1, 0.0, 0.0
    base = L.P_INFLATION0 + L.INFLATION_STRIDE * k
    vol1 = prm[base + 3]
    tf = aux[A_FILL_T]
    if tf <= 0.0:
        return cda1, vol1, 0.0
    # the phase machine ends the opening (fill time set to 0) at the step that reaches its end, so
    # the last step of the opening sees the growth law up to τ = 1 and the next one the open canopy
    tau = (t - aux[A_OPEN_T]) / tf
    if tau > 1.0:
        tau = 1.0
    if tau < 0.0:
        tau = 0.0
    n = prm[base + 2]
    phi = tau ** n
    cda0 = aux[A_CDA0]
    vol0 = aux[A_VOL0]
    cda = cda0 + (cda1 - cda0) * phi
    vol = vol0 + (vol1 - vol0) * phi ** 1.5
    # dV/dt = 1.5 n (V1 − V0) τ^(1.5 n − 1) / t_f, finite at τ = 0 for n ≥ 2/3
    dvol = 1.5 * n * (vol1 - vol0) * tau ** (1.5 * n - 1.0) / tf
    return cda, vol, dvol
