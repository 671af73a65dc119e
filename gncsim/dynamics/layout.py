"""Index layout of the arrays the compiled plant works on.

The builder packs every per-flight parameter into one row of a float array
``params[N, N_PARAMS]``; the kernels read it through these constants (numba
treats module-level integers as compile-time constants). Keeping the layout in
one place is what lets the plant stay batch-first: a single flight is a batch
of one, and a Monte Carlo run perturbs rows of the same array.
"""

from __future__ import annotations

__all__ = [
    "STATE_NAMES", "N_STATE", "PARAM_NAMES", "N_PARAMS", "EVENT_NAMES", "N_EVENTS",
    "LOG_COLUMNS", "N_LOG", "PHASE_NAMES", "MAX_CHUTES", "FAILURE_REASONS", "param_index",
]

# ----------------------------------------------------------------- state
#: State vector of eqs. (1)–(5): position p_I (ENU, m, CG), body velocity v_B,
#: attitude quaternion q_IB (scalar first), body rate ω_B and mass m.
STATE_NAMES = ("px", "py", "pz", "vx", "vy", "vz", "q0", "q1", "q2", "q3", "wx", "wy", "wz", "m")
N_STATE = len(STATE_NAMES)

# ----------------------------------------------------------------- phases (section III.B)
PHASE_NAMES = ("pre-launch", "rail", "powered", "coast", "descent", "landed", "failed")
PRELAUNCH, RAIL, POWERED, COAST, DESCENT, LANDED, FAILED = range(7)

#: Largest number of parachutes in one sequence.
MAX_CHUTES = 4

# ----------------------------------------------------------------- parameters
_PARAMS = [
    # mass model, eqs. (17)–(18)
    "m_wet", "m_dry", "xcg_wet", "xcg_dry",
    "Ixx_wet", "Iyy_wet", "Izz_wet", "Ixy_wet", "Ixz_wet", "Iyz_wet",
    "Ixx_dry", "Iyy_dry", "Izz_dry", "Ixy_dry", "Ixz_dry", "Iyz_dry",
    # motor, eq. (1)
    "t_ignition", "thrust_scale", "time_scale", "impulse", "burn_time",
    # launch rail
    "rail_length", "rail_ex", "rail_ey", "rail_ez",
    # environment
    "z_ground", "gravity", "wind_u0", "wind_zref", "wind_alpha", "wind_theta0", "wind_veer", "wind_veer_limit",
    "turb_kw", "turb_intensity",
    # aerodynamics
    "k_ca", "k_cn", "k_cm", "ref_area", "ref_length",
    # integration
    "dt", "dt_descent", "t_max", "stop_at_apogee",
    "n_chutes",
]
for _k in range(MAX_CHUTES):
    _PARAMS += [f"chute{_k}_cda", f"chute{_k}_trigger", f"chute{_k}_value", f"chute{_k}_delay"]
# canopy inflation and added mass (gncsim.vehicle.parachute.Inflation); zeros: an instant opening
for _k in range(MAX_CHUTES):
    _PARAMS += [f"chute{_k}_fill_time", f"chute{_k}_fill_distance", f"chute{_k}_fill_exponent",
                f"chute{_k}_added_volume"]
# gravity against height, g(z) = gravity · (1 − gravity_k1 z + gravity_k2 z²) (gncsim.environment.gravity),
# and the Earth's rotation rate in the launch-site ENU frame (zeros: a non-rotating Earth)
_PARAMS += ["gravity_k1", "gravity_k2", "earth_rate_e", "earth_rate_n", "earth_rate_u"]
# the altimeter that fires the apogee and altitude triggers (gncsim.dynamics.altimeter; rate 0: the true state)
_PARAMS += ["altimeter_rate", "altimeter_noise", "altimeter_lag", "altimeter_seed", "altimeter_margin"]

PARAM_NAMES = tuple(_PARAMS)
N_PARAMS = len(PARAM_NAMES)


def param_index(name: str) -> int:
    """Column of parameter ``name`` in the ``params`` array."""
    return PARAM_NAMES.index(name)


# One constant per column, written out so that grep, editors and type checkers see them
# (tests/dynamics/test_layout.py checks them against PARAM_NAMES).
P_M_WET = 0
P_M_DRY = 1
P_XCG_WET = 2
P_XCG_DRY = 3
P_IXX_WET = 4
P_IYY_WET = 5
P_IZZ_WET = 6
P_IXY_WET = 7
P_IXZ_WET = 8
P_IYZ_WET = 9
P_IXX_DRY = 10
P_IYY_DRY = 11
P_IZZ_DRY = 12
P_IXY_DRY = 13
P_IXZ_DRY = 14
P_IYZ_DRY = 15
P_T_IGNITION = 16
P_THRUST_SCALE = 17
P_TIME_SCALE = 18
P_IMPULSE = 19
P_BURN_TIME = 20
P_RAIL_LENGTH = 21
P_RAIL_EX = 22
P_RAIL_EY = 23
P_RAIL_EZ = 24
P_Z_GROUND = 25
P_GRAVITY = 26
P_WIND_U0 = 27
P_WIND_ZREF = 28
P_WIND_ALPHA = 29
P_WIND_THETA0 = 30
P_WIND_VEER = 31
P_WIND_VEER_LIMIT = 32
P_TURB_KW = 33
P_TURB_INTENSITY = 34
P_K_CA = 35
P_K_CN = 36
P_K_CM = 37
P_REF_AREA = 38
P_REF_LENGTH = 39
P_DT = 40
P_DT_DESCENT = 41
P_T_MAX = 42
P_STOP_AT_APOGEE = 43
P_N_CHUTES = 44
P_CHUTE0_CDA = 45
P_CHUTE0_TRIGGER = 46
P_CHUTE0_VALUE = 47
P_CHUTE0_DELAY = 48
P_CHUTE1_CDA = 49
P_CHUTE1_TRIGGER = 50
P_CHUTE1_VALUE = 51
P_CHUTE1_DELAY = 52
P_CHUTE2_CDA = 53
P_CHUTE2_TRIGGER = 54
P_CHUTE2_VALUE = 55
P_CHUTE2_DELAY = 56
P_CHUTE3_CDA = 57
P_CHUTE3_TRIGGER = 58
P_CHUTE3_VALUE = 59
P_CHUTE3_DELAY = 60
#: First column of parachute 0; parachute k starts CHUTE_STRIDE·k columns later.
P_CHUTE0 = P_CHUTE0_CDA
CHUTE_STRIDE = 4
P_CHUTE0_FILL_TIME = 61
P_CHUTE0_FILL_DISTANCE = 62
P_CHUTE0_FILL_EXPONENT = 63
P_CHUTE0_ADDED_VOLUME = 64
P_CHUTE1_FILL_TIME = 65
P_CHUTE1_FILL_DISTANCE = 66
P_CHUTE1_FILL_EXPONENT = 67
P_CHUTE1_ADDED_VOLUME = 68
P_CHUTE2_FILL_TIME = 69
P_CHUTE2_FILL_DISTANCE = 70
P_CHUTE2_FILL_EXPONENT = 71
P_CHUTE2_ADDED_VOLUME = 72
P_CHUTE3_FILL_TIME = 73
P_CHUTE3_FILL_DISTANCE = 74
P_CHUTE3_FILL_EXPONENT = 75
P_CHUTE3_ADDED_VOLUME = 76
P_GRAVITY_K1 = 77
P_GRAVITY_K2 = 78
P_EARTH_RATE_E = 79
P_EARTH_RATE_N = 80
P_EARTH_RATE_U = 81
P_ALTIMETER_RATE = 82
P_ALTIMETER_NOISE = 83
P_ALTIMETER_LAG = 84
P_ALTIMETER_SEED = 85
P_ALTIMETER_MARGIN = 86
#: First inflation column of parachute 0 (fill time, fill distance, exponent, added-air volume);
#: parachute k starts INFLATION_STRIDE·k columns later.
P_INFLATION0 = P_CHUTE0_FILL_TIME
INFLATION_STRIDE = 4

#: Parachute trigger kinds.
TRIGGER_APOGEE, TRIGGER_ALTITUDE, TRIGGER_AFTER = 0, 1, 2

# ----------------------------------------------------------------- events and summary values
EVENT_NAMES = (
    "rail_exit_time", "rail_exit_speed", "rail_exit_mach", "rail_exit_mass",
    "burnout_time", "burnout_altitude", "burnout_speed",
    "apogee_time", "apogee_altitude", "apogee_x", "apogee_y",
    "landing_time", "landing_x", "landing_y", "landing_speed", "landing_vz",
    "max_speed", "max_speed_time", "max_mach", "max_accel", "max_q",
    "end_time", "failure",
) + tuple(f"chute{k}_trigger_time" for k in range(MAX_CHUTES)) + tuple(f"chute{k}_open_time" for k in range(MAX_CHUTES)) + tuple(
    f"chute{k}_peak_force" for k in range(MAX_CHUTES)) + tuple(f"chute{k}_peak_deceleration" for k in range(MAX_CHUTES))
N_EVENTS = len(EVENT_NAMES)
# one constant per event column (checked against EVENT_NAMES by the tests)
E_RAIL_EXIT_TIME = 0
E_RAIL_EXIT_SPEED = 1
E_RAIL_EXIT_MACH = 2
E_RAIL_EXIT_MASS = 3
E_BURNOUT_TIME = 4
E_BURNOUT_ALTITUDE = 5
E_BURNOUT_SPEED = 6
E_APOGEE_TIME = 7
E_APOGEE_ALTITUDE = 8
E_APOGEE_X = 9
E_APOGEE_Y = 10
E_LANDING_TIME = 11
E_LANDING_X = 12
E_LANDING_Y = 13
E_LANDING_SPEED = 14
E_LANDING_VZ = 15
E_MAX_SPEED = 16
E_MAX_SPEED_TIME = 17
E_MAX_MACH = 18
E_MAX_ACCEL = 19
E_MAX_Q = 20
E_END_TIME = 21
E_FAILURE = 22
E_CHUTE0_TRIGGER_TIME = 23
E_CHUTE1_TRIGGER_TIME = 24
E_CHUTE2_TRIGGER_TIME = 25
E_CHUTE3_TRIGGER_TIME = 26
E_CHUTE0_OPEN_TIME = 27
E_CHUTE1_OPEN_TIME = 28
E_CHUTE2_OPEN_TIME = 29
E_CHUTE3_OPEN_TIME = 30
#: Columns of parachute 0's trigger and opening times; parachute k is k columns later.
E_CHUTE_TRIGGER0 = E_CHUTE0_TRIGGER_TIME
E_CHUTE_OPEN0 = E_CHUTE0_OPEN_TIME
E_CHUTE0_PEAK_FORCE = 31
E_CHUTE1_PEAK_FORCE = 32
E_CHUTE2_PEAK_FORCE = 33
E_CHUTE3_PEAK_FORCE = 34
E_CHUTE0_PEAK_DECELERATION = 35
E_CHUTE1_PEAK_DECELERATION = 36
E_CHUTE2_PEAK_DECELERATION = 37
E_CHUTE3_PEAK_DECELERATION = 38
#: Peak riser force (N) and the deceleration it gives the rocket (m/s², the force over the
#: rocket's mass) from the start of parachute k's opening until the next one opens.
E_CHUTE_PEAK_FORCE0 = E_CHUTE0_PEAK_FORCE
E_CHUTE_PEAK_DECEL0 = E_CHUTE0_PEAK_DECELERATION

#: Why a flight stopped early (``failure`` event value).
FAILURE_REASONS = {
    0: "",
    1: "state became NaN or infinite",
    2: "tumbling on ascent (angle of attack above 90 degrees)",
    3: "time limit reached before landing",
    4: "integrator stalled: step limit reached before the time limit",
}

# ----------------------------------------------------------------- log columns
LOG_COLUMNS = (
    "time_s", "phase",
    "x_east_m", "y_north_m", "z_asl_m", "altitude_agl_m",
    "vx_east_mps", "vy_north_mps", "vz_up_mps",
    "u_body_mps", "v_body_mps", "w_body_mps",
    "q0", "q1", "q2", "q3",
    "p_radps", "q_radps", "r_radps",
    "mass_kg", "xcg_m",
    "speed_mps", "airspeed_mps", "mach", "alpha_deg", "dynamic_pressure_pa",
    "ax_east_mps2", "ay_north_mps2", "az_up_mps2", "accel_mps2",
    "thrust_n", "aero_fx_n", "aero_fy_n", "aero_fz_n",
    "aero_mx_nm", "aero_my_nm", "aero_mz_nm",
    "wind_east_mps", "wind_north_mps", "wind_up_mps",
    "density_kgpm3", "speed_of_sound_mps",
)
N_LOG = len(LOG_COLUMNS)
# one constant per log column (checked against LOG_COLUMNS by the tests)
L_TIME_S = 0
L_PHASE = 1
L_X_EAST_M = 2
L_Y_NORTH_M = 3
L_Z_ASL_M = 4
L_ALTITUDE_AGL_M = 5
L_VX_EAST_MPS = 6
L_VY_NORTH_MPS = 7
L_VZ_UP_MPS = 8
L_U_BODY_MPS = 9
L_V_BODY_MPS = 10
L_W_BODY_MPS = 11
L_Q0 = 12
L_Q1 = 13
L_Q2 = 14
L_Q3 = 15
L_P_RADPS = 16
L_Q_RADPS = 17
L_R_RADPS = 18
L_MASS_KG = 19
L_XCG_M = 20
L_SPEED_MPS = 21
L_AIRSPEED_MPS = 22
L_MACH = 23
L_ALPHA_DEG = 24
L_DYNAMIC_PRESSURE_PA = 25
L_AX_EAST_MPS2 = 26
L_AY_NORTH_MPS2 = 27
L_AZ_UP_MPS2 = 28
L_ACCEL_MPS2 = 29
L_THRUST_N = 30
L_AERO_FX_N = 31
L_AERO_FY_N = 32
L_AERO_FZ_N = 33
L_AERO_MX_NM = 34
L_AERO_MY_NM = 35
L_AERO_MZ_NM = 36
L_WIND_EAST_MPS = 37
L_WIND_NORTH_MPS = 38
L_WIND_UP_MPS = 39
L_DENSITY_KGPM3 = 40
L_SPEED_OF_SOUND_MPS = 41
