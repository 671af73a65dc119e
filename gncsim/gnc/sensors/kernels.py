"""Compiled sample kernels of the built-in sensors: one call computes a sample of every flight of the batch.

Each kernel loops over the flights (the leading axis N) and does, per flight, exactly
what the sensor's docstring states; the sensor blocks hold the per-flight parameters
as arrays broadcast to the batch, so a parameter may differ from flight to flight
(a Monte Carlo dispersion) at no extra cost. A flight's numbers do not depend on the
other flights of its batch: nothing is shared between rows.

Rounding to a resolution is to the nearest multiple, ties to even (as ``numpy.round``).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["round_half_even", "imu_sample", "magnetometer_sample", "barometer_sample", "gps_sample", "imu_sample_block",
           "gps_sample_block",
           "IMU_GAIN", "IMU_BIAS", "IMU_SIGMA", "IMU_BIAS_INSTABILITY", "IMU_CORRELATION_TIME", "IMU_RANGE",
           "IMU_RESOLUTION", "IMU_N_COEF"]

#: Rows of an IMU triad's coefficient block (N, IMU_N_COEF, 3): 1 + SF, bias, white σ, Gauss–Markov σ,
#: its correlation time, range, resolution.
IMU_GAIN, IMU_BIAS, IMU_SIGMA, IMU_BIAS_INSTABILITY, IMU_CORRELATION_TIME, IMU_RANGE, IMU_RESOLUTION = range(7)
IMU_N_COEF = 7


@njit(cache=True)
def round_half_even(x):
    """The integer nearest ``x`` (as a float), ties to the even one (``numpy.rint``)."""
    f = math.floor(x)
    d = x - f
    if d > 0.5 or (d == 0.5 and f % 2.0 != 0.0):
        return f + 1.0
    return f


@njit(cache=True)
def _quantise(x, q):
    if q > 0.0:
        return round_half_even(x / q) * q
    return x


@njit(cache=True)
def _triad(i, x0, x1, x2, coef, eta, e_white, walk, e_walk, dt, out, o0):
    """Eqs. (22) / (24) for flight ``i``: gain·x + b + σ·η, plus the Gauss–Markov bias when ``e_walk`` ≥ 0,
    clipped to ±range and quantised, into ``out[i, o0:o0 + 3]``."""
    phi = 0.0
    g = 0.0
    if e_walk >= 0:
        phi = math.exp(-dt / coef[i, IMU_CORRELATION_TIME, 0])
        g = math.sqrt(1.0 - phi * phi)
    for k in range(3):
        x = x0 if k == 0 else (x1 if k == 1 else x2)
        y = coef[i, IMU_GAIN, k] * x + coef[i, IMU_BIAS, k] + coef[i, IMU_SIGMA, k] * eta[i, e_white + k]
        if e_walk >= 0:
            w = walk[i, k] * phi
            w += coef[i, IMU_BIAS_INSTABILITY, k] * g * eta[i, e_walk + k]
            walk[i, k] = w
            y = y + w
        r = coef[i, IMU_RANGE, k]
        if y > r:
            y = r
        elif y < -r:
            y = -r
        out[i, o0 + k] = _quantise(y, coef[i, IMU_RESOLUTION, k])


@njit(cache=True)
def imu_sample(omega, omega_dot, f_cg, xcg, xcg_rate, station, offset_y, offset_z, gyro, accel, eta,
               gyro_walk, accel_walk, has_gyro_walk, has_accel_walk, dt, out):
    """One IMU sample of every flight: rates in ``out[:, :3]``, specific force in ``out[:, 3:]``.

    Lever arm, eq. (23): f_IMU = f_CG + ω̇×r + ω×(ω×r + 2 ṙ), r = (x_cg − station, y, z) from the
    current CG to the IMU and ṙ = (ẋ_cg, 0, 0) (:mod:`gncsim.gnc.sensors.imu`). Gyroscope eq. (22),
    accelerometer eq. (24): ``gain·x + b + σ·η``, the Gauss–Markov bias (φ = e^(−Δt/τ)) added,
    clipped to ±range and rounded to the resolution.

    ``eta`` (N, k) holds the sample's standard normal draws in the order gyro white (3),
    accelerometer white (3), then gyro walk (3) and accelerometer walk (3) when they exist.
    """
    e_gyro_walk = 6 if has_gyro_walk else -1
    e_accel_walk = (9 if has_gyro_walk else 6) if has_accel_walk else -1
    for i in range(omega.shape[0]):
        w0, w1, w2 = omega[i, 0], omega[i, 1], omega[i, 2]
        r0, r1, r2 = xcg[i] - station, offset_y, offset_z
        # ω×r + 2ṙ, with ṙ = (ẋ_cg, 0, 0)
        a0 = (w1 * r2 - w2 * r1) + 2.0 * xcg_rate[i]
        a1 = w2 * r0 - w0 * r2
        a2 = w0 * r1 - w1 * r0
        d0, d1, d2 = omega_dot[i, 0], omega_dot[i, 1], omega_dot[i, 2]
        f0 = f_cg[i, 0] + (d1 * r2 - d2 * r1) + (w1 * a2 - w2 * a1)
        f1 = f_cg[i, 1] + (d2 * r0 - d0 * r2) + (w2 * a0 - w0 * a2)
        f2 = f_cg[i, 2] + (d0 * r1 - d1 * r0) + (w0 * a1 - w1 * a0)
        _triad(i, w0, w1, w2, gyro, eta, 0, gyro_walk, e_gyro_walk, dt, out, 0)
        _triad(i, f0, f1, f2, accel, eta, 3, accel_walk, e_accel_walk, dt, out, 3)


@njit(cache=True)
def magnetometer_sample(field_enu, quaternion, disturbance, soft_iron_inverse, hard_iron, sigma, resolution, eta,
                        out):
    """One raw sample of eq. (25) for every flight: S_I⁻¹ (C_BI m_E + m_e) + b_HI + σ·η, quantised.

    C_BI(q_IB) is eq. (6) (scalar-first quaternion); per-flight arrays: ``disturbance``, ``hard_iron``,
    ``sigma`` (N, 3), ``soft_iron_inverse`` (N, 3, 3), ``resolution`` (N,).
    """
    for i in range(field_enu.shape[0]):
        q0, q1, q2, q3 = quaternion[i, 0], quaternion[i, 1], quaternion[i, 2], quaternion[i, 3]
        e, n, u = field_enu[i, 0], field_enu[i, 1], field_enu[i, 2]
        b0 = (1.0 - 2.0 * (q2 * q2 + q3 * q3)) * e + 2.0 * (q1 * q2 + q0 * q3) * n + 2.0 * (q1 * q3 - q0 * q2) * u
        b1 = 2.0 * (q1 * q2 - q0 * q3) * e + (1.0 - 2.0 * (q1 * q1 + q3 * q3)) * n + 2.0 * (q2 * q3 + q0 * q1) * u
        b2 = 2.0 * (q1 * q3 + q0 * q2) * e + 2.0 * (q2 * q3 - q0 * q1) * n + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * u
        b0 += disturbance[i, 0]
        b1 += disturbance[i, 1]
        b2 += disturbance[i, 2]
        for k in range(3):
            m = (soft_iron_inverse[i, k, 0] * b0 + soft_iron_inverse[i, k, 1] * b1 + soft_iron_inverse[i, k, 2] * b2
                 + hard_iron[i, k])
            out[i, k] = _quantise(m + sigma[i, k] * eta[i, k], resolution[i])


_T0, _LAPSE, _P0 = 288.15, 0.0065, 101_325.0


@njit(cache=True)
def _pressure_altitude(p, exponent):
    return (_T0 / _LAPSE) * (1.0 - (p / _P0) ** exponent)


@njit(cache=True)
def barometer_sample(p, filtered, first, lag_gain, bias, noise, resolution, eta, use_for_reference, ref_sum,
                     ref_count, reference, exponent, out_pressure, out_altitude):
    """One barometer sample of every flight: lag, bias, noise, quantisation, and the pressure altitude.

    p_f ← p on the first sample or without lag (``lag_gain`` 1), else p_f + g (p − p_f) with
    g = 1 − e^(−Δt/τ); measured = quantise(p_f + bias + σ η); the pad reference is the mean of the first
    samples (``use_for_reference``; ``ref_count`` counts them, this one included); altitude =
    h_p(measured) − h_p(reference), h_p the troposphere formula of :mod:`gncsim.gnc.sensors.barometer`.
    """
    for i in range(p.shape[0]):
        if first or lag_gain[i] == 1.0:
            filtered[i] = p[i]
        else:
            filtered[i] = filtered[i] + lag_gain[i] * (p[i] - filtered[i])
        m = _quantise(filtered[i] + bias[i] + noise[i] * eta[i, 0], resolution[i])
        out_pressure[i] = m
        if use_for_reference:
            ref_sum[i] += m
            reference[i] = ref_sum[i] / ref_count
        out_altitude[i] = _pressure_altitude(m, exponent) - _pressure_altitude(reference[i], exponent)


@njit(cache=True)
def gps_sample(position, velocity, quaternion, omega, xcg, accel, has_antenna, station, offset_y, offset_z,
               latency, sigma_position, sigma_velocity, output_probability, max_speed, max_altitude, eta, u,
               out_position, out_velocity, out_valid):
    """One GPS fix of every flight: the antenna's lagged position and velocity with noise, or NaN when dropped.

    p_ant = p + C_IB r, v_ant = v + C_IB (ω × r) with r = (x_cg − station, y, z); with latency L,
    p − vL + ½aL² and v − aL; noise σ_h, σ_h, σ_v and σ_vel; valid when u < the output probability,
    the CG speed ≤ ``max_speed`` and its height ≤ ``max_altitude``.
    """
    for i in range(position.shape[0]):
        px, py, pz = position[i, 0], position[i, 1], position[i, 2]
        vx, vy, vz = velocity[i, 0], velocity[i, 1], velocity[i, 2]
        if has_antenna:
            q0, q1, q2, q3 = quaternion[i, 0], quaternion[i, 1], quaternion[i, 2], quaternion[i, 3]
            c00 = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
            c01 = 2.0 * (q1 * q2 + q0 * q3)
            c02 = 2.0 * (q1 * q3 - q0 * q2)
            c10 = 2.0 * (q1 * q2 - q0 * q3)
            c11 = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
            c12 = 2.0 * (q2 * q3 + q0 * q1)
            c20 = 2.0 * (q1 * q3 + q0 * q2)
            c21 = 2.0 * (q2 * q3 - q0 * q1)
            c22 = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
            r0, r1, r2 = xcg[i] - station, offset_y, offset_z
            w0, w1, w2 = omega[i, 0], omega[i, 1], omega[i, 2]
            s0, s1, s2 = w1 * r2 - w2 * r1, w2 * r0 - w0 * r2, w0 * r1 - w1 * r0
            # C_IB = C_BIᵀ
            px += c00 * r0 + c10 * r1 + c20 * r2
            py += c01 * r0 + c11 * r1 + c21 * r2
            pz += c02 * r0 + c12 * r1 + c22 * r2
            vx += c00 * s0 + c10 * s1 + c20 * s2
            vy += c01 * s0 + c11 * s1 + c21 * s2
            vz += c02 * s0 + c12 * s1 + c22 * s2
        lat = latency[i]
        if lat > 0.0:
            ax, ay, az = accel[i, 0], accel[i, 1], accel[i, 2]
            px = px - vx * lat + 0.5 * ax * lat * lat
            py = py - vy * lat + 0.5 * ay * lat * lat
            pz = pz - vz * lat + 0.5 * az * lat * lat
            vx = vx - ax * lat
            vy = vy - ay * lat
            vz = vz - az * lat
        speed = math.sqrt(velocity[i, 0] ** 2 + velocity[i, 1] ** 2 + velocity[i, 2] ** 2)
        valid = u[i] < output_probability[i] and speed <= max_speed[i] and position[i, 2] <= max_altitude[i]
        out_valid[i] = valid
        if valid:
            out_position[i, 0] = px + sigma_position[i, 0] * eta[i, 0]
            out_position[i, 1] = py + sigma_position[i, 1] * eta[i, 1]
            out_position[i, 2] = pz + sigma_position[i, 2] * eta[i, 2]
            out_velocity[i, 0] = vx + sigma_velocity[i] * eta[i, 3]
            out_velocity[i, 1] = vy + sigma_velocity[i] * eta[i, 4]
            out_velocity[i, 2] = vz + sigma_velocity[i] * eta[i, 5]
        else:
            for k in range(3):
                out_position[i, k] = math.nan
                out_velocity[i, k] = math.nan


@njit(cache=True)
def imu_sample_block(truth, cols, station, offset_y, offset_z, gyro, accel, eta, gyro_walk, accel_walk, has_gyro_walk,
                     has_accel_walk, dt, out):
    """:func:`imu_sample` reading the flight loop's truth block ``truth`` (N, N_TRUTH) itself.

    ``cols`` holds the first columns of ω_B, ω̇_B, f_CG, x_cg and ẋ_cg in it
    (:data:`gncsim.flight.truth.TRUTH_COLUMNS`).
    """
    w, wd, f, x, xr = cols[0], cols[1], cols[2], cols[3], cols[4]
    imu_sample(truth[:, w:w + 3], truth[:, wd:wd + 3], truth[:, f:f + 3], truth[:, x], truth[:, xr], station, offset_y,
               offset_z, gyro, accel, eta, gyro_walk, accel_walk, has_gyro_walk, has_accel_walk, dt, out)


@njit(cache=True)
def gps_sample_block(truth, cols, has_antenna, station, offset_y, offset_z, latency, sigma_position, sigma_velocity,
                     output_probability, max_speed, max_altitude, eta, u, out_position, out_velocity, out_valid):
    """:func:`gps_sample` reading the truth block ``truth`` itself; ``cols``: the first columns of the CG's
    position, velocity (ENU), q_IB, ω_B, x_cg and acceleration (ENU)."""
    p, v, q, w, x, a = cols[0], cols[1], cols[2], cols[3], cols[4], cols[5]
    gps_sample(truth[:, p:p + 3], truth[:, v:v + 3], truth[:, q:q + 4], truth[:, w:w + 3], truth[:, x],
               truth[:, a:a + 3], has_antenna, station, offset_y, offset_z, latency, sigma_position, sigma_velocity,
               output_probability, max_speed, max_altitude, eta, u, out_position, out_velocity, out_valid)
