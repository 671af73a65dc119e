"""An error-state (multiplicative) extended Kalman filter: strapdown IMU, GPS, barometer, magnetometer.

Nominal state: position p (ENU from the launch point, z above sea level, m), velocity v (ENU,
m/s), attitude q_IB (scalar first), gyro bias b_g (rad/s) and accelerometer bias b_a (m/s²).
Error state (15, :data:`gncsim.gnc.sensors.base.ERROR_STATE`): δx = (δp, δv, δθ, δb_g, δb_a), the
attitude error a small rotation of the body frame, q = q̂ ⊗ δq(δθ).

Propagation with every IMU sample (ω̃, f̃, divided by the IMU's calibrated 1 + SF), over Δt = t₁ − t₀
since the last one (ω̂ the average of the gyro samples at both ends, each specific force rotated with
the attitude of its instant):

    ω̂ = ω̃ − b̂_g,   f̂ = f̃ − b̂_a − ω̂̇ × r − ω̂ × (ω̂ × r)    (the IMU's lever arm r from the CG, eq. (23);
                                                   ω̂̇ the difference of two gyro samples over Δt)
    p ← p + v Δt + ½ a Δt²,  v ← v + a Δt,  a = ½ (Ĉ_IB(t₀) f̂(t₀) + Ĉ_IB(t₁) f̂(t₁)) + (0, 0, −g(z))
    q ← q ⊗ exp(ω̂ Δt + (Δt³/12) ω̂ × ω̂̇)                  (with the coning term of a linearly varying rate)
    δẋ = A δx + w:  δṗ = δv,  δv̇ = −Ĉ_IB [f̂×] δθ − Ĉ_IB δb_a,  δθ̇ = −[ω̂×] δθ − δb_g,  δḃ = 0
    P ← F P Fᵀ + s Q,  F = I + A Δt,  Q = diag(Ĉ (VRW² Δt + (Δf Δt)²/12) Ĉᵀ, ARW² Δt + (Δω Δt)²/12, q_bg Δt, q_ba Δt)

with s the covariance scale (a number or one per flight), the ARW and VRW the IMU's own by default, Δf and
Δω the changes between the two samples (the trapezoid's sampling error: a change at an unknown instant of
the step, uniform, has the variance (Δ Δt)²/12; it also counts the white noise of the two samples, which
adds VRW²Δt/6 and ARW²Δt/6: a 17 % margin),
and q_b = 2σ_b²/τ from the IMU's bias instability (or a floor). Under the parachute the plant has no
attitude (3-DOF descent): the filter then drops the accelerometer and keeps position and velocity, the
velocity a random walk of density ``descent_accel_sigma``², widened at each step by ((|f̃| − g) Δt)²/3 per
axis (a canopy opening); the attitude is only integrated with the gyro, and no longer corrected (descent
mode, entered when the estimated vertical speed has been negative for ``descent_delay_s``; the parachute
opens at apogee plus its delay).

Updates (Joseph form), each with the sensor's own R and H (:meth:`measurement_covariance`,
:meth:`observation_matrix` of the sensor blocks):

* GPS (position and velocity, when ``valid``): the antenna at r_a from the CG, the fix ``latency_s`` old,
  h = p̂ + Ĉ_IB r_a − v̂ L + ½ â L², v̂ + Ĉ_IB(ω̂ × r_a) − â L; H adds −Ĉ_IB [r_a×] on δθ and −L on δv.
* Barometer: the height above the pad from the pressure, h_p(p) − h_p(p_pad), with p_pad the pressure
  averaged on the pad (the alignment's; a constant bias cancels), against y − H(z₀): H(z) = R_E z/(R_E + z) the
  geopotential height the pressure altitude measures, z₀ the pad, and y the sensor's discrete first-order lag
  (time constant T, sampled every Δt, β = e^(−Δt/T)) run on the predicted H(ẑ), y ← βy + (1 − β)H(ẑ);
  H of the update: the delay τ = Δt β/(1 − β), ∂h/∂z = H'(ẑ), ∂h/∂v_z = −H'(ẑ) τ.
* Magnetometer (compensated, eq. (26)), on the pad only (before launch is detected).

The filter starts from :class:`~gncsim.gnc.navigation.alignment.PadAlignment` (attitude, its covariance and
correlation with the accelerometer bias, gyro bias), at the launch point at rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..blocks import Block
from ..messages import BarometerSample, GpsFix, ImuSample, MagnetometerSample, Message, NavEstimate
from ..sensors.barometer import _EXPONENT, _LAPSE, _P0, _T0, pressure_altitude
from ..sensors.base import ERROR_STATE, N_ERROR_STATE, dcm_bi_batch
from .alignment import AlignmentSolution
from . import kernels as K
from .kernels import MODE_DESCENT, MODE_INERTIAL, N_NOMINAL, X_BA, X_BG, X_Q, update

__all__ = ["ErrorStateEkf", "EkfState", "MassProfile", "EARTH_RADIUS"]

EARTH_RADIUS = 6_356_766.0
"""Earth radius of the standard atmosphere's geopotential height, m."""

_LAUNCH_ACCEL = 2.0 * 9.80665  # |f| above which the filter considers the rocket launched


def _per_flight(value, n: int, what: str) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{what} has {a.size} values for a batch of {n} flights")
    return a.copy()


@dataclass(frozen=True)
class EkfState(Message):
    """What the filter estimates beyond the navigation solution (logged; controllers need not read it).

    Attributes
    ----------
    gyro_bias : ndarray (N, 3)
        Estimated gyro bias, rad/s (of the calibrated rate, ω̃/(1 + SF)).
    accel_bias : ndarray (N, 3)
        Estimated accelerometer bias, m/s² (of the calibrated specific force).
    mode : ndarray (N,)
        0 strapdown, 1 under the parachute (position and velocity only).
    """

    gyro_bias: np.ndarray
    accel_bias: np.ndarray
    mode: np.ndarray


class MassProfile:
    """The nominal mass and CG station against time a flight computer carries (from the motor's curve).

    Parameters
    ----------
    time, thrust : array_like
        The thrust curve, s from ignition and N.
    wet_mass, dry_mass : float
        Mass at ignition and burnout, kg (the mass falls with the impulse delivered, eq. (1)).
    wet_cg, dry_cg : float
        CG stations at those masses, m (eq. (17): linear in mass between them).
    ignition_time : float
        Ignition, s.
    """

    def __init__(self, time, thrust, wet_mass, dry_mass, wet_cg, dry_cg, ignition_time=0.0):
        t = np.asarray(time, dtype=float)
        f = np.asarray(thrust, dtype=float)
        impulse = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(t))])
        total = impulse[-1] if impulse[-1] > 0 else 1.0
        self.time = t + float(ignition_time)
        self.mass = float(wet_mass) - (float(wet_mass) - float(dry_mass)) * impulse / total
        self.wet_mass, self.dry_mass = float(wet_mass), float(dry_mass)
        self.wet_cg, self.dry_cg = float(wet_cg), float(dry_cg)
        self._t_end = float(self.time[-1]) if impulse[-1] > 0 else math.inf
        self._t_start = float(self.time[0])

    def at(self, t: float) -> tuple[float, float]:
        """Mass (kg) and CG station (m) at time ``t``."""
        if t >= self._t_end:
            return self.dry_mass, self.dry_cg
        if t <= self._t_start:
            return self.wet_mass, self.wet_cg
        m = float(np.interp(t, self.time, self.mass, left=self.wet_mass, right=self.dry_mass))
        span = self.wet_mass - self.dry_mass
        frac = (m - self.dry_mass) / span if span > 0 else 0.0
        return m, self.dry_cg + frac * (self.wet_cg - self.dry_cg)


class ErrorStateEkf(Block):
    """The error-state EKF of N flights at once (``navigation: {type: ekf}``; equations in the module docstring).

    Parameters
    ----------
    name : str
        Block name (default ``'navigation'``).
    rate_hz : float
        Rate, Hz: the IMU's (the filter propagates with every IMU sample).
    imu : Imu
        The IMU block (its lever arm, ARW and VRW).
    gps, barometer, magnetometer : sensor blocks, optional
        Aiding sensors; each is used with its own R and H.
    mass_profile : MassProfile
        Nominal mass and CG against time (the estimate's mass; the IMU's and antenna's lever arms).
    initial_position : array_like (3,) or (N, 3)
        The launch point's CG position, ENU, m (z above sea level): the filter's start and the altimeter's zero.
    gravity, gravity_k1, gravity_k2 : float
        g(z) = gravity (1 − k₁ z + k₂ z²), z above sea level.
    covariance_scale : float or array_like (N,)
        Multiplies the process noise (the paper's navigation covariance scale).
    initial_position_sigma_m, initial_velocity_sigma_mps : float
        Initial σ of the position (each axis) and velocity.
    initial_accel_bias_sigma_mps2 : float
        Initial σ of the accelerometer bias (the alignment uses the same prior).
    gyro_bias_sigma_deg_per_s : float
        Floor of the initial gyro-bias σ (added to the pad average's).
    gyro_noise_deg_per_rt_h, accel_noise_mps_per_rt_h : float, optional
        Process noise ARW and VRW; default the IMU's own.
    gyro_bias_walk_deg_per_h_rt_h, accel_bias_walk_mps2_rt_h : float, optional
        Bias random walks (°/h/√h, m/s²/√h); default from the IMU's bias instability (2σ²/τ), at least 1e-3 of it.
    descent_accel_sigma_mps2 : float
        Acceleration density under the parachute, m/s²/√Hz.
    descent_delay_s : float
        Time the estimated vertical speed must stay negative before descent mode.
    apply_scale_factor_calibration : bool
        Divide the IMU's samples by its calibrated scale factors, 1 + SF (the ``scale_factor`` of the sensors
        section, as a flight computer applies its IMU's calibration, like eq. (26) for the magnetometer).
    """

    kind = "navigation"
    outputs = {"estimate": NavEstimate, "filter": EkfState}

    def __init__(self, name: str = "navigation", rate_hz: float = 100.0, *, imu, gps=None, barometer=None,
                 magnetometer=None, mass_profile: MassProfile, initial_position, gravity: float = 9.80665,
                 gravity_k1: float = 0.0, gravity_k2: float = 0.0, covariance_scale=1.0,
                 initial_position_sigma_m: float = 1.0, initial_velocity_sigma_mps: float = 0.05,
                 initial_accel_bias_sigma_mps2: float = 0.1, gyro_bias_sigma_deg_per_s: float = 0.0,
                 gyro_noise_deg_per_rt_h=None, accel_noise_mps_per_rt_h=None, gyro_bias_walk_deg_per_h_rt_h=None,
                 accel_bias_walk_mps2_rt_h=None, descent_accel_sigma_mps2: float = 1.0,
                 descent_delay_s: float = 0.5, apply_scale_factor_calibration: bool = True, sources=None):
        super().__init__(name, rate_hz, sources)
        self.imu, self.gps, self.barometer, self.magnetometer = imu, gps, barometer, magnetometer
        ins = {"imu": ImuSample, "alignment": AlignmentSolution}
        if gps is not None:
            ins["gps"] = GpsFix
        if barometer is not None:
            ins["baro"] = BarometerSample
        if magnetometer is not None:
            ins["mag"] = MagnetometerSample
        self.inputs = ins
        self.sources = {"imu": imu.name, **({"gps": gps.name} if gps is not None else {}),
                        **({"baro": barometer.name} if barometer is not None else {}),
                        **({"mag": magnetometer.name} if magnetometer is not None else {}), **self.sources}
        self.apply_calibration = bool(apply_scale_factor_calibration)
        unit = np.ones(3)
        self.gyro_gain = 1.0 / (1.0 + imu.gyro.scale_factor) if self.apply_calibration else unit
        self.accel_gain = 1.0 / (1.0 + imu.accelerometer.scale_factor) if self.apply_calibration else unit
        self.mass_profile = mass_profile
        self.initial_position = np.asarray(initial_position, dtype=float)
        self.gravity, self.gravity_k1, self.gravity_k2 = float(gravity), float(gravity_k1), float(gravity_k2)
        self.covariance_scale = covariance_scale
        self.sigma_p0, self.sigma_v0 = float(initial_position_sigma_m), float(initial_velocity_sigma_mps)
        self.sigma_ba0 = float(initial_accel_bias_sigma_mps2)
        self.sigma_bg0 = math.radians(float(gyro_bias_sigma_deg_per_s))
        arw = imu.gyro.random_walk if gyro_noise_deg_per_rt_h is None else np.full(
            3, math.radians(float(gyro_noise_deg_per_rt_h)) / 60.0)
        vrw = imu.accelerometer.random_walk if accel_noise_mps_per_rt_h is None else np.full(
            3, float(accel_noise_mps_per_rt_h) / 60.0)
        self.q_gyro, self.q_accel = np.asarray(arw, float) ** 2, np.asarray(vrw, float) ** 2
        self.q_gyro_bias = self._bias_walk(imu.gyro, gyro_bias_walk_deg_per_h_rt_h, math.radians(1.0) / 3600.0)
        self.q_accel_bias = self._bias_walk(imu.accelerometer, accel_bias_walk_mps2_rt_h, 1.0)
        self.q_descent = float(descent_accel_sigma_mps2) ** 2
        self.descent_delay_s = float(descent_delay_s)
        values = [self.sigma_p0, self.sigma_v0, self.sigma_ba0, self.sigma_bg0, self.q_descent, self.descent_delay_s]
        if not all(math.isfinite(v) and v >= 0 for v in values):
            raise ValueError("the initial sigmas, the descent noise and delay must be finite and not negative")
        self.x = np.zeros((0, N_NOMINAL))
        self.P = np.zeros((0, N_ERROR_STATE, N_ERROR_STATE))

    @staticmethod
    def _bias_walk(errors, given, unit) -> np.ndarray:
        """Bias random-walk density, (unit/s)²·s: the given walk (per √h), else 2σ²/τ of the bias instability."""
        if given is not None:
            return np.full(3, (float(given) * unit / 60.0) ** 2)
        q = 2.0 * errors.bias_instability ** 2 / errors.bias_correlation_time
        return np.maximum(q, 1e-6 * (errors.random_walk ** 2))

    # ------------------------------------------------------------------ running
    def reset(self, n):
        """Empty filters for ``n`` flights (they start at the first sample, from the alignment)."""
        self.n = int(n)
        self.scale = _per_flight(self.covariance_scale, self.n, "covariance_scale")
        if np.any(~np.isfinite(self.scale) | (self.scale <= 0)):
            raise ValueError("covariance_scale must be finite and positive")
        self.x = np.zeros((n, N_NOMINAL))
        self.P = np.zeros((n, N_ERROR_STATE, N_ERROR_STATE))
        self.mode = np.full(n, MODE_INERTIAL, dtype=np.int64)
        self.launched = np.zeros(n, dtype=bool)
        self.falling_since = np.full(n, np.inf)
        self._nav = np.zeros((n, 14))
        self._accel = np.zeros((n, 3))
        self._t_last = None
        self._all_launched = False
        self._any_falling = np.zeros(1, dtype=np.bool_)
        self._lever_buf = np.zeros((n, 3))
        self._lever_buf[:, 1], self._lever_buf[:, 2] = self.imu.offset
        self._imu_buf = np.zeros((n, 12))  # calibrated IMU samples, the last and this one (kernels.I_GYRO_LAST, ...)
        self._gain = np.ascontiguousarray(np.concatenate(np.broadcast_arrays(
            np.broadcast_to(self.gyro_gain, (n, 3)), np.broadcast_to(self.accel_gain, (n, 3))), axis=1), dtype=float)
        self._gps_r = None
        self._has_antenna = self.gps is not None and self.gps.station is not None
        self._last_fix_t = -math.inf
        self._last_baro_t = -math.inf
        self._last_mag_t = -math.inf
        self.pad_pressure = np.full(n, np.nan)
        self._baro_lagged = None
        self.innovations: dict[str, list] = {"gps": [], "baro": [], "mag": []}
        # per axis (3,), or per flight and axis (N, 3) when the IMU's noise is dispersed (contract C3)
        self._tuning = np.zeros((n, K.N_TUNING))
        for col, q in ((K.T_Q_GYRO, self.q_gyro), (K.T_Q_ACCEL, self.q_accel), (K.T_Q_GYRO_BIAS, self.q_gyro_bias),
                       (K.T_Q_ACCEL_BIAS, self.q_accel_bias)):
            self._tuning[:, col:col + 3] = np.broadcast_to(q, (n, 3))
        self._tuning[:, K.T_Q_DESCENT] = self.q_descent
        self._tuning[:, K.T_SCALE] = self.scale
        # the densities as propagate() takes them (views of the tuning block)
        self._q = tuple(self._tuning[:, c:c + 3] for c in (K.T_Q_GYRO, K.T_Q_ACCEL, K.T_Q_GYRO_BIAS, K.T_Q_ACCEL_BIAS))
        self._q_descent = self._tuning[:, K.T_Q_DESCENT]
        self._const = np.zeros(K.N_CONST)
        self._const[[K.C_GRAVITY, K.C_GRAVITY_K1, K.C_GRAVITY_K2]] = self.gravity, self.gravity_k1, self.gravity_k2
        self._const[K.C_LAUNCH_ACCEL], self._const[K.C_DESCENT_DELAY] = _LAUNCH_ACCEL, self.descent_delay_s
        self._const[[K.C_EARTH_RADIUS, K.C_T0_OVER_LAPSE, K.C_P0, K.C_EXPONENT]] = EARTH_RADIUS, _T0 / _LAPSE, _P0, _EXPONENT
        # stand-ins of a sensor that has no new sample (their types are those of a real one)
        self._no_fix = (np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n, dtype=np.bool_), np.zeros(3), np.zeros((n, 6, 6)),
                        np.zeros(n))
        self._no_baro = (np.zeros(n), np.zeros((n, 3)), np.zeros(n), np.zeros(n))
        self._mode_out = self.mode.copy()  # the mode as the filter outputs it (a new array when it changes)

    def _start(self, al: AlignmentSolution) -> None:
        n = self.n
        self.x[:, 0:3] = self.initial_position
        self._z0 = self.x[:, 2].copy()
        self.x[:, X_Q:X_Q + 4] = al.quaternion
        self.x[:, X_BG:X_BG + 3] = al.gyro_bias * self.gyro_gain
        p = np.zeros((n, 15, 15))
        s = ERROR_STATE
        p[:, s["position"], s["position"]] = np.eye(3) * self.sigma_p0 ** 2
        p[:, s["velocity"], s["velocity"]] = np.eye(3) * self.sigma_v0 ** 2
        p[:, s["attitude"], s["attitude"]] = al.attitude_covariance
        p[:, s["attitude"], s["accel_bias"]] = al.attitude_accel_bias_covariance
        p[:, s["accel_bias"], s["attitude"]] = np.transpose(al.attitude_accel_bias_covariance, (0, 2, 1))
        gb = al.gyro_bias_variance * self.gyro_gain ** 2 + self.sigma_bg0 ** 2
        for k in range(3):
            p[:, 9 + k, 9 + k] = gb[:, k]
            p[:, 12 + k, 12 + k] = self.sigma_ba0 ** 2
        self.P = np.ascontiguousarray(p)
        if al.pressure is not None:
            self.pad_pressure = np.asarray(al.pressure, dtype=float).copy()

    def step(self, t, inputs):
        """Propagate with the IMU sample, then the updates of the sensors that have a new sample.

        The calibration, the propagation, the descent-mode test, the GPS and barometer updates and the outputs
        are one compiled call (:func:`~.kernels.filter_step`); on the pad, a magnetometer update runs between it
        and the outputs (:func:`~.kernels.filter_output`).
        """
        raw: ImuSample = inputs["imu"]
        mass, xcg = self.mass_profile.at(t)
        first = self._t_last is None
        if first:
            self._start(inputs["alignment"])
            dt = 0.0
        else:
            dt = t - self._t_last
        self._t_last = t
        n = self.n
        gps = inputs.get("gps")
        use_gps = gps is not None and gps.t > self._last_fix_t
        if use_gps:
            self._last_fix_t = gps.t
            fix = self._gps_inputs(gps, xcg)
        else:
            fix = self._no_fix
        baro = inputs.get("baro")
        use_baro = baro is not None and baro.t > self._last_baro_t
        baro_first = False
        if use_baro:
            self._last_baro_t = baro.t
            baro_first = self._baro_lagged is None
            if baro_first:
                self._baro_setup()
            lagged, ref = self._baro_lagged, self._baro_ref
            pressure, baro_nis = np.ascontiguousarray(baro.pressure, dtype=float), np.empty(n)
        else:
            lagged, ref, pressure, baro_nis = self._no_baro
        # a magnetometer update (on the pad, until every flight is launched) comes before the outputs
        mag = inputs.get("mag")
        mag_new = mag is not None and mag.t > self._last_mag_t
        fused = not (mag_new and not self._all_launched)
        nav, p = np.empty((n, 14)), np.empty((n, N_ERROR_STATE, N_ERROR_STATE))
        gyro_bias, accel_bias = np.empty((n, 3)), np.empty((n, 3))
        flags = K.filter_step(self.x, self.P, self.mode, self.launched, self.falling_since, self._any_falling,
                              float(t), float(dt), first, np.ascontiguousarray(raw.angular_rate, dtype=float),
                              np.ascontiguousarray(raw.specific_force, dtype=float), self._gain, self._imu_buf,
                              self._lever_buf, float(xcg - self.imu.station), self._tuning, self._const, self._nav,
                              self._accel, use_gps, *fix[:3], fix[3], self._has_antenna, fix[4], fix[5], use_baro,
                              baro_first, lagged, ref, pressure, baro_nis, fused, float(mass), nav, p, gyro_bias,
                              accel_bias)
        self._all_launched = bool(flags & K.STEP_ALL_LAUNCHED)
        if flags & K.STEP_ENTERED_DESCENT:
            self._mode_out = self.mode.copy()
        if use_gps:
            self.innovations["gps"].append((gps.t, fix[5]))
        if use_baro:
            self.innovations["baro"].append((baro.t, baro_nis))
        if not fused:
            updated = use_gps or use_baro
            if mag_new and not self._all_launched:
                self._last_mag_t = mag.t
                self._mag_update(mag)
                updated = True
            K.filter_output(self.x, self.P, self._imu_buf, self._nav, updated, float(mass), nav, p, gyro_bias,
                            accel_bias)
        return {"estimate": NavEstimate(t, nav, p), "filter": EkfState(t, gyro_bias, accel_bias, self._mode_out)}

    def _gps_inputs(self, fix: GpsFix, xcg: float) -> tuple:
        """The arguments of the GPS update: the fix, the antenna's lever arm, R and the NIS array to fill."""
        gps = self.gps
        if self._gps_r is None:
            self._gps_r = np.ascontiguousarray(np.broadcast_to(gps.measurement_covariance(), (self.n, 6, 6)), dtype=float)
            self._gps_antenna = np.zeros(3)
            if gps.station is not None:
                self._gps_antenna[1:] = gps.offset[0], gps.offset[1]
            self._const[K.C_GPS_LATENCY] = float(gps.latency_s)
        if gps.station is not None:
            self._gps_antenna[0] = xcg - gps.station
        return (np.ascontiguousarray(fix.position_enu, dtype=float), np.ascontiguousarray(fix.velocity_enu, dtype=float),
                np.ascontiguousarray(fix.valid, dtype=np.bool_), self._gps_antenna, self._gps_r, np.empty(self.n))

    def _baro_setup(self) -> None:
        """The barometer update's constants, at its first sample (the pad pressure is the alignment's)."""
        b = self.barometer
        n = self.n
        # the sensor's discrete first-order lag, y ← βy + (1 − β)x with β = e^(−Δt/T) at every sample, run on
        # the predicted height; against the current state it is a delay τ = Δt β/(1 − β) of the height
        beta = math.exp(-b.period / b.lag_s) if b.lag_s > 0 else 0.0
        self._const[K.C_BARO_BETA], self._const[K.C_BARO_LAG] = beta, b.period * beta / (1.0 - beta)
        ref = np.zeros((n, 3))
        # height above the pad from pressure, zeroed on the pad's average (a constant bias cancels)
        ref[:, K.B_PAD_ALTITUDE] = pressure_altitude(self.pad_pressure)
        ref[:, K.B_GEO_Z0] = EARTH_RADIUS * self._z0 / (EARTH_RADIUS + self._z0)
        # the noise and the quantisation of the pressure, Pa² (R = (dh/dp)² of it)
        ref[:, K.B_VARIANCE] = np.broadcast_to(np.asarray(b.noise_pa) ** 2 + np.asarray(b.resolution_pa) ** 2 / 12.0,
                                               (n,))
        self._baro_ref = ref
        self._baro_lagged = np.zeros(n)

    def _mag_update(self, mag: MagnetometerSample) -> None:
        m = self.magnetometer
        n = self.n
        field_i = m.earth.field_enu(self.x[:, 0:3])
        c_bi = dcm_bi_batch(self.x[:, X_Q:X_Q + 4])
        m_hat = np.einsum("nij,nj->ni", c_bi, field_i)
        resid = m.compensate(mag.field_body) - m_hat
        h = m.observation_matrix(m_hat)
        r = np.broadcast_to(m.measurement_covariance(), (n, 3, 3)).copy()
        use = ~self.launched
        resid[~use] = 0.0
        self.innovations["mag"].append((mag.t, update(self.x, self.P, resid, h, r, use)))

    # ------------------------------------------------------------------ after the flight
    def metrics(self, i: int = 0) -> dict[str, float]:
        """Mean normalised innovation squared of every aiding sensor for flight ``i`` (≈ its dimension if consistent)."""
        out = {}
        for key, rows in self.innovations.items():
            vals = np.array([v[i] for _, v in rows]) if rows else np.array([])
            vals = vals[np.isfinite(vals)]
            if vals.size:
                out[f"{key}_nis_mean"] = float(vals.mean())
        return out
