"""The truth the flight software sees at a sample instant, computed for the whole batch in compiled code.

:func:`truth_sample` evaluates, for every flight of a batch at once, what a
sensor model needs: the state, the CG's kinematic acceleration and the
specific force (what an accelerometer at the CG reads), the CG station and
its rate, the atmosphere and the wind at the flight, and the air data. It
returns a :class:`PlantTruth`, the message that sensor blocks read
(:mod:`gncsim.gnc.blocks`).

Frames: ENU inertial, body x out of the nose, q_IB scalar first (README).
Under the parachute (3-DOF descent, eq. (16)) the attitude is not modelled:
the body frame is held equal to ENU, ``omega_body`` and ``omega_dot_body``
are zero and ``alpha`` is NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..dynamics import layout as L
from ..dynamics.environment import atmosphere_at, wind_at
from ..dynamics.forces import fin_aero, gravity_at
from ..dynamics.interpolation import grid_bracket, interp1
from ..dynamics.kernel import advance
from ..dynamics.frames import body_to_inertial, dcm_bi, inertial_to_body
from ..dynamics.mass import cg_rate, mass_properties
from ..dynamics.motion import D_AX, D_AY, D_AZ, D_FAX, D_FAY, D_FAZ, D_THRUST, N_DIAG, derivatives
from ..dynamics.tables import flight_tables

__all__ = ["PlantTruth", "STATE_COLUMNS", "truth_sample", "specific_force_body", "advance_and_sample", "truth_from_block", "N_TRUTH",
           "entry_point", "truth_block", "TRUTH_COLUMNS"]

# columns of the compiled output
_POS, _VEL_I, _VEL_B, _QUAT, _OMEGA, _OMEGA_DOT, _ACC_I, _SF_B = 0, 3, 6, 9, 13, 16, 19, 22
_MASS, _XCG, _XCG_RATE, _AGL, _P, _T, _RHO, _A = 25, 26, 27, 28, 29, 30, 31, 32
_WIND, _AIRSPEED, _MACH, _QBAR, _ALPHA, _THRUST = 33, 36, 37, 38, 39, 40
_N_OUT = 41
#: Columns of the compiled truth block (:func:`advance_and_sample`).
N_TRUTH = _N_OUT


@dataclass(frozen=True)
class PlantTruth:
    """True state and derived quantities of every flight at one instant (leading axis N).

    Attributes
    ----------
    t : float
        Time, s.
    state : ndarray (N, 14)
        States (p_I, v_B, q_IB, ω_B, m).
    phase : ndarray (N,)
        Flight phases (:data:`gncsim.dynamics.layout.PHASE_NAMES`).
    position_enu : ndarray (N, 3)
        CG position, ENU, m (z above sea level).
    velocity_enu, velocity_body : ndarray (N, 3)
        CG velocity in ENU and in the body frame, m/s.
    quaternion : ndarray (N, 4)
        Attitude q_IB, scalar first.
    omega_body, omega_dot_body : ndarray (N, 3)
        Body rate ω_B, rad/s, and its derivative of eq. (5), rad/s².
    accel_inertial : ndarray (N, 3)
        Kinematic acceleration of the CG, ENU, m/s² (gravity included).
    specific_force_body : ndarray (N, 3)
        Non-gravitational force per unit mass at the CG, body frame, m/s²:
        what an ideal accelerometer at the CG reads (+g upward at rest).
    mass : ndarray (N,)
        Mass, kg.
    xcg, xcg_rate : ndarray (N,)
        CG station, m from the nose tip (eq. (17)), and its rate, m/s.
    altitude_agl : ndarray (N,)
        Height of the CG above the launch site, m.
    pressure, temperature, density, speed_of_sound : ndarray (N,)
        Atmosphere at the CG: Pa, K, kg/m³, m/s.
    wind_enu : ndarray (N, 3)
        Wind at the CG, ENU, m/s (eq. (8), eq. (9), eq. (10), eq. (11), eq. (12) and eq. (13)).
    airspeed, mach, dynamic_pressure, alpha : ndarray (N,)
        Air data: m/s, –, Pa, total angle of attack in rad (NaN under the parachute).
    thrust : ndarray (N,) or None
        Motor thrust along body +x, N (zero before ignition and after burnout); what a gimballed motor tilts.
    fin_normal_force : ndarray (N, n_fins) or None
        Normal force of each fin panel along its normal e_n = (0, −sin θ, cos θ), N, with the deflections held
        (section IV.B, the panel's part of eq. (14)); zero off the rail and free flight phases; None when not
        asked for (``truth_sample(..., fin_loads=False)``). A positive δ gives a positive force.
    fin_cp_station : ndarray (N, n_fins) or None
        Station of each panel's centre of pressure at the flight's Mach number, m from the nose tip.
    fin_deflection_force_moment : ndarray (N, n_fins, 6) or None
        What each panel's deflection adds to the force and moment about the CG (body frame, N and N·m, the
        moment scaled by the flight's k_cm as in eq. (15)): the panel's load with its δ less its load at δ = 0.
    """

    t: float
    state: np.ndarray
    phase: np.ndarray
    position_enu: np.ndarray
    velocity_enu: np.ndarray
    velocity_body: np.ndarray
    quaternion: np.ndarray
    omega_body: np.ndarray
    omega_dot_body: np.ndarray
    accel_inertial: np.ndarray
    specific_force_body: np.ndarray
    mass: np.ndarray
    xcg: np.ndarray
    xcg_rate: np.ndarray
    altitude_agl: np.ndarray
    pressure: np.ndarray
    temperature: np.ndarray
    density: np.ndarray
    speed_of_sound: np.ndarray
    wind_enu: np.ndarray
    airspeed: np.ndarray
    mach: np.ndarray
    dynamic_pressure: np.ndarray
    alpha: np.ndarray
    thrust: np.ndarray | None = None
    fin_normal_force: np.ndarray | None = None
    fin_cp_station: np.ndarray | None = None
    fin_deflection_force_moment: np.ndarray | None = None


@njit(cache=True)
def specific_force_body(phase, x, c, g, dx, diag, act):
    """Specific force at the CG in the body frame: (F_B − C_BI F_I^g)/m, from eq. (14).

    In free flight it is the aerodynamic, thrust and actuator force over the
    mass; on the rail the kinematic acceleration (ẍ along the rail) minus
    gravity, C_BI·(0, 0, g) added; at rest (pre-launch, landed) the ground's
    reaction, C_BI·(0, 0, g); under the parachute the canopy drag over the
    mass (body frame = ENU there, eq. (16)). ``c`` is C_BI of eq. (6).
    """
    m = x[13]
    if phase == L.POWERED or phase == L.COAST:
        return ((diag[D_FAX] + diag[D_THRUST] + act[0]) / m, (diag[D_FAY] + act[1]) / m,
                (diag[D_FAZ] + act[2]) / m)
    if phase == L.DESCENT:
        return diag[D_FAX] / m, diag[D_FAY] / m, diag[D_FAZ] / m
    ax = dx[3] if phase == L.RAIL else 0.0
    return ax + g * c[0, 2], g * c[1, 2], g * c[2, 2]


@njit(cache=True)
def _panel_loads(prm, tab, delta, u, v, w, p, q, r, xcg, mach, rho, a_snd, normal, station, control):
    """Each panel's normal force (along e_n), CP station and the force and moment its deflection adds, from
    :func:`~gncsim.dynamics.forces.fin_aero` itself (called on the one panel, with its δ and with δ = 0)."""
    fins, aero = tab.fins, tab.aero
    zero = np.zeros(1)
    kcm = prm[L.P_K_CM]
    mi, mf, mi1 = grid_bracket(aero.mach, mach)
    for j in range(fins.theta.shape[0]):
        s = fins.fin_set[j]
        fin_set, cos_t, sin_t, cant = (fins.fin_set[j:j + 1], fins.cos_theta[j:j + 1], fins.sin_theta[j:j + 1],
                                       fins.cant[j:j + 1])
        fy, fz, mx, my, mz = fin_aero(prm, aero.mach, mi, mf, mi1, aero.alpha, fin_set, cos_t, sin_t, cant,
                                      aero.fin_cn, aero.fin_xcp, aero.fin_rcp, delta[j:j + 1], u, v, w, p, q, r,
                                      xcg, rho, a_snd, 0.0, 0.0, 0.0, 0.0, 0.0)
        fy0, fz0, mx0, my0, mz0 = fin_aero(prm, aero.mach, mi, mf, mi1, aero.alpha, fin_set, cos_t, sin_t, cant,
                                           aero.fin_cn, aero.fin_xcp, aero.fin_rcp, zero, u, v, w, p, q, r,
                                           xcg, rho, a_snd, 0.0, 0.0, 0.0, 0.0, 0.0)
        normal[j] = -math.sin(fins.theta[j]) * fy + math.cos(fins.theta[j]) * fz
        station[j] = interp1(aero.mach, aero.fin_xcp[s], mach)
        control[j, 0] = 0.0
        control[j, 1] = fy - fy0
        control[j, 2] = fz - fz0
        control[j, 3] = kcm * (mx - mx0)
        control[j, 4] = kcm * (my - my0)
        control[j, 5] = kcm * (mz - mz0)


@njit(cache=True)
def _truth_batch(t, states, phases, aux, params, tables, deltas, actuator_fm, out, fin_out, fin_control,
                 fin_loads):
    dx = np.empty(14)
    diag = np.empty(N_DIAG)
    c = np.empty((3, 3))
    inertia = np.empty((3, 3))
    for i in range(states.shape[0]):
        x = states[i]
        phase = phases[i]
        prm = params[i]
        tab = flight_tables(tables, i)
        act = actuator_fm[i]
        derivatives(t, x, phase, aux[i], prm, tab, deltas[i], act, dx, diag)
        dcm_bi(x[6:10], c)
        r = out[i]
        r[_POS], r[_POS + 1], r[_POS + 2] = x[0], x[1], x[2]
        r[_VEL_I], r[_VEL_I + 1], r[_VEL_I + 2] = body_to_inertial(c, x[3], x[4], x[5])
        for k in range(3):
            r[_VEL_B + k] = x[3 + k]
            r[_OMEGA + k] = x[10 + k]
            r[_OMEGA_DOT + k] = dx[10 + k]
        for k in range(4):
            r[_QUAT + k] = x[6 + k]
        r[_ACC_I], r[_ACC_I + 1], r[_ACC_I + 2] = diag[D_AX], diag[D_AY], diag[D_AZ]
        g = gravity_at(prm, x[2])
        r[_SF_B], r[_SF_B + 1], r[_SF_B + 2] = specific_force_body(phase, x, c, g, dx, diag, act)
        m = x[13]
        r[_MASS] = m
        r[_XCG] = mass_properties(m, prm, inertia)
        r[_XCG_RATE] = cg_rate(m, dx[13], prm)
        r[_AGL] = x[2] - prm[L.P_Z_GROUND]
        r[_P], r[_T], r[_RHO], r[_A] = atmosphere_at(tab.atmosphere, x[2])
        wx, wy, wz = wind_at(x[2], prm, tab.atmosphere, tab.turb_grid, tab.turb_row)
        r[_WIND], r[_WIND + 1], r[_WIND + 2] = wx, wy, wz
        bwx, bwy, bwz = inertial_to_body(c, wx, wy, wz)
        u, v, w = x[3] - bwx, x[4] - bwy, x[5] - bwz
        vair = math.sqrt(u * u + v * v + w * w)
        r[_AIRSPEED] = vair
        r[_MACH] = vair / r[_A]
        r[_QBAR] = 0.5 * r[_RHO] * vair * vair
        r[_ALPHA] = math.nan if phase == L.DESCENT else math.atan2(math.sqrt(v * v + w * w), u)
        r[_THRUST] = diag[D_THRUST] if phase == L.POWERED or phase == L.RAIL else 0.0
        normal, station, control = fin_out[i, 0], fin_out[i, 1], fin_control[i]
        normal[:] = 0.0
        station[:] = 0.0
        control[:, :] = 0.0
        if fin_loads and (phase == L.RAIL or phase == L.POWERED or phase == L.COAST) and vair > 1.0e-6:
            _panel_loads(prm, tab, deltas[i], u, v, w, x[10], x[11], x[12], r[_XCG], r[_MACH], r[_RHO], r[_A],
                         normal, station, control)


@njit(cache=True)
def advance_and_sample(t_target, states, phases, aux, events, params, tables, deltas, actuator_fm, log, log_n,
                       log_interval, out):
    """:func:`gncsim.dynamics.kernel.advance` to ``t_target``, then the truth block of every flight there.

    One compiled call where the flight loop would make two (the plant's step to the next sample instant
    and the truth the blocks due there read); ``out`` (N, N_TRUTH) is filled as :func:`truth_sample` fills
    it. Returns the number of flights still running.
    """
    running = advance(t_target, states, phases, aux, events, params, tables, deltas, actuator_fm, log, log_n,
                      log_interval)
    n, n_fins = states.shape[0], deltas.shape[1]
    _truth_batch(t_target, states, phases, aux, params, tables, deltas, actuator_fm, out,
                 np.empty((n, 2, n_fins)), np.empty((n, n_fins, 6)), False)
    return running


def entry_point(dispatcher, *args):
    """The compiled function of ``dispatcher`` for arguments of the types of ``args``, without type dispatch.

    A compiled function called from Python first works out the types of its arguments; for the nested
    tables of the plant that costs more than the plant's step itself. A loop that calls it again and again
    with arguments of the same types (the same arrays, new arrays of the same dtype, shape kind and
    layout) resolves it once here. When numba cannot tell, the dispatcher itself is returned.
    """
    try:
        from numba import typeof

        return dispatcher.compile(tuple(typeof(a) for a in args))
    except Exception:  # any numba version that does not expose it: the ordinary call
        return dispatcher


#: Field of :class:`PlantTruth` → its first column in the truth block (vectors take the next ones).
TRUTH_COLUMNS = {"position_enu": _POS, "velocity_enu": _VEL_I, "velocity_body": _VEL_B, "quaternion": _QUAT,
                 "omega_body": _OMEGA, "omega_dot_body": _OMEGA_DOT, "accel_inertial": _ACC_I,
                 "specific_force_body": _SF_B, "mass": _MASS, "xcg": _XCG, "xcg_rate": _XCG_RATE,
                 "altitude_agl": _AGL, "pressure": _P, "temperature": _T, "density": _RHO, "speed_of_sound": _A,
                 "wind_enu": _WIND, "airspeed": _AIRSPEED, "mach": _MACH, "dynamic_pressure": _QBAR,
                 "alpha": _ALPHA, "thrust": _THRUST}

#: Field of :class:`PlantTruth` → its columns in the truth block.
_FIELD_COLUMNS = {
    "position_enu": slice(_POS, _POS + 3), "velocity_enu": slice(_VEL_I, _VEL_I + 3),
    "velocity_body": slice(_VEL_B, _VEL_B + 3), "quaternion": slice(_QUAT, _QUAT + 4),
    "omega_body": slice(_OMEGA, _OMEGA + 3), "omega_dot_body": slice(_OMEGA_DOT, _OMEGA_DOT + 3),
    "accel_inertial": slice(_ACC_I, _ACC_I + 3), "specific_force_body": slice(_SF_B, _SF_B + 3),
    "mass": _MASS, "xcg": _XCG, "xcg_rate": _XCG_RATE, "altitude_agl": _AGL, "pressure": _P, "temperature": _T,
    "density": _RHO, "speed_of_sound": _A, "wind_enu": slice(_WIND, _WIND + 3), "airspeed": _AIRSPEED,
    "mach": _MACH, "dynamic_pressure": _QBAR, "alpha": _ALPHA,
}


#: Columns of the truth block holding the state (p_I, v_B, q_IB, ω_B, m), in the order of ``PlantTruth.state``.
_STATE_COLUMNS = np.array([_POS, _POS + 1, _POS + 2, _VEL_B, _VEL_B + 1, _VEL_B + 2, _QUAT, _QUAT + 1, _QUAT + 2,
                           _QUAT + 3, _OMEGA, _OMEGA + 1, _OMEGA + 2, _MASS])
#: The truth block's columns of the plant's state (p_I, v_B, q_IB, ω_B, m), in the state's order.
STATE_COLUMNS = _STATE_COLUMNS


class _SampledTruth(PlantTruth):
    """A :class:`PlantTruth` whose fields are views of one truth block, each made when it is first read.

    A sample instant makes one of these; the blocks due there read a few of its fields. It is a
    PlantTruth in every other respect (fields, ``dataclasses.fields``/``replace``, repr, pickling).
    """

    def __getattr__(self, name):
        col = _FIELD_COLUMNS.get(name)
        block = self.__dict__.get("_block")
        if block is None or (col is None and name != "state"):
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        # the state is a copy (as the plant's state array at t, which the block was filled from); the rest views
        value = block[:, _STATE_COLUMNS] if col is None else block[:, col]
        self.__dict__[name] = value
        return value


def truth_block(truth) -> np.ndarray | None:
    """The truth block (N, N_TRUTH) a :class:`PlantTruth` of the flight loop reads its fields from, or None.

    Built-in sensors read it in one compiled call (columns :data:`TRUTH_COLUMNS`) instead of field by field;
    a PlantTruth made otherwise (a test's, a user's) has none, and they read its fields.
    """
    return truth.__dict__.get("_block") if type(truth) is _SampledTruth else None


def truth_from_block(t: float, states: np.ndarray, phases: np.ndarray, out: np.ndarray) -> PlantTruth:
    """The :class:`PlantTruth` of a truth block ``out`` (N, N_TRUTH) at ``t``: its fields are read-only views of it.

    ``states`` must be the plant's state at ``t``, the one ``out`` was filled from (``state`` is taken from
    ``out`` when it is first read).
    """
    out.flags.writeable = False  # the fields are views of one block: no block may edit what the others read
    truth = object.__new__(_SampledTruth)
    d = truth.__dict__
    d["t"] = float(t)
    d["phase"] = phases.copy()
    d["thrust"] = out[:, _THRUST]  # (a field with a default: the class attribute would hide the view)
    d["_block"] = out
    return truth


def truth_sample(plant, t: float, states: np.ndarray, phases: np.ndarray, aux: np.ndarray,
                 deltas: np.ndarray, actuator_fm: np.ndarray | None = None, fin_loads: bool = True) -> PlantTruth:
    """The truth of every flight of ``plant`` at time ``t``, computed in one compiled call.

    Parameters
    ----------
    plant : Plant
        The batch (:class:`gncsim.flight.plant.Plant`).
    t : float
        Time, s.
    states, phases, aux : ndarray
        The batch's state, phase and bookkeeping arrays (as :func:`gncsim.dynamics.kernel.advance` keeps them).
    deltas : ndarray (N, nF)
        Fin deflections being held, rad.
    actuator_fm : ndarray (N, 6), optional
        Actuator force and moment being held (body frame, about the CG); default zero.
    fin_loads : bool
        Compute each panel's loads (``fin_normal_force``, ``fin_cp_station``, ``fin_deflection_force_moment``;
        None otherwise): a look-up per panel and flight, which the flight loop asks for only when a block needs it.

    Returns
    -------
    PlantTruth
        Arrays over the batch; they do not alias the plant's arrays. The fields other than ``state`` and
        ``phase`` are read-only views of one array made for this sample.

    Examples
    --------
    >>> states, phases, aux, _ = plant.initial_state()            # doctest: +SKIP
    >>> truth = truth_sample(plant, 0.0, states, phases, aux, np.zeros((plant.n, plant.n_fins)))  # doctest: +SKIP
    >>> truth.specific_force_body[0]   # on the pad: g along body "up"   # doctest: +SKIP
    """
    n = states.shape[0]
    if actuator_fm is None:
        actuator_fm = np.zeros((n, 6))
    deltas, phases, actuator_fm = np.asarray(deltas), np.asarray(phases), np.asarray(actuator_fm)
    if deltas.dtype != np.float64 or not deltas.flags.c_contiguous:
        deltas = np.ascontiguousarray(deltas, dtype=float)
    if deltas.shape[1] < 1:
        deltas = np.zeros((n, 1))
    if phases.dtype != np.int64 or not phases.flags.c_contiguous:
        phases = np.ascontiguousarray(phases, dtype=np.int64)
    if actuator_fm.dtype != np.float64 or not actuator_fm.flags.c_contiguous:
        actuator_fm = np.ascontiguousarray(actuator_fm, dtype=float)
    out = np.empty((n, _N_OUT))
    fin_out = np.empty((n, 2, deltas.shape[1]))
    fin_control = np.empty((n, deltas.shape[1], 6))
    _truth_batch(float(t), states, phases, aux, plant.params, plant.tables, deltas, actuator_fm, out,
                 fin_out, fin_control, bool(fin_loads))
    truth = truth_from_block(t, states, phases, out)
    if fin_loads:  # per-panel loads, looked up only when asked (hinge moments, the deflections' force and moment)
        n_fins = plant.n_fins
        d = truth.__dict__
        d["fin_normal_force"] = fin_out[:, 0, :n_fins].copy()
        d["fin_cp_station"] = fin_out[:, 1, :n_fins].copy()
        d["fin_deflection_force_moment"] = fin_control[:, :n_fins].copy()
    return truth
