"""Compiled kernels of the error-state EKF, each over the whole batch (arrays with leading axis N).

Nominal state row x (16): p (ENU, m, 0:3), v (ENU, m/s, 3:6), q_IB (scalar first, 6:10), gyro bias
b_g (rad/s, 10:13), accelerometer bias b_a (m/s², 13:16). Error state (15, the layout of
:data:`gncsim.gnc.sensors.base.ERROR_STATE`): δp, δv, δθ (body-frame small rotation,
q = q̂ ⊗ δq(δθ)), δb_g, δb_a. See :mod:`gncsim.gnc.navigation.ekf` for the equations.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["propagate", "update", "gps_update", "baro_update", "enter_descent", "write_estimate", "filter_step",
           "filter_output", "X_P", "X_V", "X_Q", "X_BG", "X_BA", "N_NOMINAL", "MODE_INERTIAL", "MODE_DESCENT",
           "T_Q_GYRO", "T_Q_ACCEL", "T_Q_GYRO_BIAS", "T_Q_ACCEL_BIAS", "T_Q_DESCENT", "T_SCALE", "N_TUNING",
           "C_GRAVITY", "C_GRAVITY_K1", "C_GRAVITY_K2", "C_LAUNCH_ACCEL", "C_DESCENT_DELAY", "C_GPS_LATENCY",
           "C_BARO_BETA", "C_BARO_LAG", "C_EARTH_RADIUS", "C_T0_OVER_LAPSE", "C_P0", "C_EXPONENT", "N_CONST",
           "I_GYRO_LAST", "I_ACCEL_LAST", "I_GYRO", "I_ACCEL", "B_PAD_ALTITUDE", "B_GEO_Z0", "B_VARIANCE",
           "STEP_ALL_LAUNCHED", "STEP_ENTERED_DESCENT"]

X_P, X_V, X_Q, X_BG, X_BA = 0, 3, 6, 10, 13
N_NOMINAL = 16
#: Strapdown propagation with the IMU (pad, rail, powered and coasting flight).
MODE_INERTIAL = 0
#: Under the parachute: position and velocity a random walk, the attitude integrated with the gyro only.
MODE_DESCENT = 1


@njit(cache=True, inline="always")
def _dcm_ib(q0, q1, q2, q3, c):
    """C_IB (body → ENU) of q_IB into ``c``."""
    c[0, 0] = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    c[1, 0] = 2.0 * (q1 * q2 + q0 * q3)
    c[2, 0] = 2.0 * (q1 * q3 - q0 * q2)
    c[0, 1] = 2.0 * (q1 * q2 - q0 * q3)
    c[1, 1] = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
    c[2, 1] = 2.0 * (q2 * q3 + q0 * q1)
    c[0, 2] = 2.0 * (q1 * q3 + q0 * q2)
    c[1, 2] = 2.0 * (q2 * q3 - q0 * q1)
    c[2, 2] = 1.0 - 2.0 * (q1 * q1 + q2 * q2)


@njit(cache=True, inline="always")
def _rotate_quat(x, i0, rx, ry, rz):
    """x[i0:i0+4] ← x[i0:i0+4] ⊗ exp(r), normalised."""
    a = math.sqrt(rx * rx + ry * ry + rz * rz)
    if a > 1e-12:
        s = math.sin(0.5 * a) / a
    else:
        s = 0.5
    d0, d1, d2, d3 = math.cos(0.5 * a), rx * s, ry * s, rz * s
    q0, q1, q2, q3 = x[i0], x[i0 + 1], x[i0 + 2], x[i0 + 3]
    n0 = q0 * d0 - q1 * d1 - q2 * d2 - q3 * d3
    n1 = q0 * d1 + q1 * d0 + q2 * d3 - q3 * d2
    n2 = q0 * d2 - q1 * d3 + q2 * d0 + q3 * d1
    n3 = q0 * d3 + q1 * d2 - q2 * d1 + q3 * d0
    norm = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2 + n3 * n3)
    x[i0], x[i0 + 1], x[i0 + 2], x[i0 + 3] = n0 / norm, n1 / norm, n2 / norm, n3 / norm


@njit(cache=True, inline="always")
def _nonzero_rows(a, count, col):
    """The columns of the non-zero entries of every row of ``a`` (m, n), in order: ``col[r, :count[r]]``.

    A product over them adds the same terms in the same order as the dense product that skips zeros.
    """
    for r in range(a.shape[0]):
        c = 0
        for k in range(a.shape[1]):
            if a[r, k] != 0.0:
                col[r, c] = k
                c += 1
        count[r] = c


@njit(cache=True, inline="always")
def _sparse_times(m, count, col, p, out):
    """``out = m p`` for ``m`` (15, 15) over the non-zero entries of its rows (:func:`_nonzero_rows`), in column order."""
    for a in range(15):
        for b in range(15):
            acc = 0.0
            for j in range(count[a]):
                k = col[a, j]
                acc += m[a, k] * p[k, b]
            out[a, b] = acc


@njit(cache=True)
def propagate(x, p, mode, gyro_start, gyro_end, accel_start, accel, dt, lever, gravity, grav_k1, grav_k2, q_gyro, q_accel,
              q_gyro_bias, q_accel_bias, q_descent, scale, nav_out, accel_out, launched, launch_accel):
    """One strapdown step of every filter (eqs. in :mod:`gncsim.gnc.navigation.ekf`), in place; launch detection.

    Parameters
    ----------
    x : (N, 16)
        Nominal states.
    p : (N, 15, 15)
        Error covariances.
    mode : (N,) int64
        :data:`MODE_INERTIAL` or :data:`MODE_DESCENT`.
    gyro_start, gyro_end : (N, 3)
        Angular rate at the start and at the end of the step, rad/s (the step uses their average, and their
        difference over Δt as the angular acceleration).
    accel_start, accel : (N, 3)
        Specific force at the IMU at the start and at the end of the step, m/s².
    dt : float
        Time since the last step, s.
    lever : (N, 3)
        Vector from the CG to the IMU, body frame, m.
    gravity, grav_k1, grav_k2 : float
        g(z) = gravity (1 − k₁ z + k₂ z²), z above sea level.
    q_gyro, q_accel, q_gyro_bias, q_accel_bias : (N, 3)
        Spectral densities: ARW² (rad²/s), VRW² (m²/s³), bias random walks ((rad/s)²/s, (m/s²)²/s).
    q_descent : (N,)
        Spectral density of the acceleration under the parachute, m²/s³.
    scale : (N,)
        Covariance scale of every filter (multiplies the process noise).
    nav_out : (N, 14)
        The estimate in the plant's layout (p, v_B, q_IB, ω_B; mass left to the caller).
    accel_out : (N, 3)
        The estimated acceleration of the CG at the end of the step, ENU, m/s² (zero in descent mode).
    launched : (N,) bool
        Set where the specific force at the end of the step exceeds ``launch_accel`` (m/s²).

    Returns
    -------
    bool
        Whether every flight is launched.
    """
    n = x.shape[0]
    all_launched = True
    gyro = np.empty((n, 3))
    gyro_rate = np.zeros((n, 3))
    for i in range(n):
        for k in range(3):
            gyro[i, k] = 0.5 * (gyro_start[i, k] + gyro_end[i, k])
            if dt > 0:
                gyro_rate[i, k] = (gyro_end[i, k] - gyro_start[i, k]) / dt
        if not launched[i]:
            launched[i] = accel[i, 0] * accel[i, 0] + accel[i, 1] * accel[i, 1] + accel[i, 2] * accel[i, 2] > launch_accel ** 2
            all_launched = all_launched and launched[i]
    c = np.empty((3, 3))
    qm = np.empty(4)
    f_mat = np.empty((15, 15))
    fp = np.empty((15, 15))
    nz_count = np.empty(15, dtype=np.int64)
    nz_col = np.empty((15, 15), dtype=np.int64)
    for i in range(n):
        xi = x[i]
        pi = p[i]
        wx, wy, wz = gyro[i, 0] - xi[X_BG], gyro[i, 1] - xi[X_BG + 1], gyro[i, 2] - xi[X_BG + 2]
        g = gravity * (1.0 - grav_k1 * xi[2] + grav_k2 * xi[2] * xi[2])
        s = scale[i]
        if mode[i] == MODE_DESCENT:
            accel_out[i, 0], accel_out[i, 1], accel_out[i, 2] = 0.0, 0.0, 0.0
            for k in range(3):
                xi[k] += xi[3 + k] * dt
            # P ← F P Fᵀ + Q with F = [[I, I dt], [0, I]] on (p, v); the rest is frozen
            for a in range(3):
                for b in range(15):
                    pi[a, b] += dt * pi[3 + a, b]
            for a in range(15):
                for b in range(3):
                    pi[a, b] += dt * pi[a, 3 + b]
            # the acceleration is unknown: a random walk of the velocity, widened by the specific force's
            # departure from 1 g (a canopy opening), whose direction is unknown, split over the three axes
            fn = math.sqrt(accel[i, 0] ** 2 + accel[i, 1] ** 2 + accel[i, 2] ** 2)
            jolt = (fn - g) * dt
            qd = q_descent[i] * s
            for k in range(3):
                pi[k, k] += qd * dt * dt * dt / 3.0
                pi[k, 3 + k] += qd * dt * dt / 2.0
                pi[3 + k, k] += qd * dt * dt / 2.0
                pi[3 + k, 3 + k] += qd * dt + jolt * jolt / 3.0 * s
            # the attitude is still integrated with the gyro (it means nothing once the plant is on its parachute)
            _rotate_quat(xi, X_Q, wx * dt, wy * dt, wz * dt)
        else:
            # lever arm, eq. (23): f_CG = f_IMU − ω̇×r − ω×(ω×r), the same at both ends of the step
            rx, ry, rz = lever[i, 0], lever[i, 1], lever[i, 2]
            cx, cy, cz = wy * rz - wz * ry, wz * rx - wx * rz, wx * ry - wy * rx
            dwx, dwy, dwz = gyro_rate[i, 0], gyro_rate[i, 1], gyro_rate[i, 2]
            lx = wy * cz - wz * cy + dwy * rz - dwz * ry + xi[X_BA]
            ly = wz * cx - wx * cz + dwz * rx - dwx * rz + xi[X_BA + 1]
            lz = wx * cy - wy * cx + dwx * ry - dwy * rx + xi[X_BA + 2]
            f0x, f0y, f0z = accel_start[i, 0] - lx, accel_start[i, 1] - ly, accel_start[i, 2] - lz
            fx, fy, fz = accel[i, 0] - lx, accel[i, 1] - ly, accel[i, 2] - lz
            # a = ½ (C(t₀) f(t₀) + C(t₁) f(t₁)) + g: each sample rotated with its own attitude (the body may roll
            # fast); the error dynamics use the mid-step attitude and the mean specific force
            _dcm_ib(xi[X_Q], xi[X_Q + 1], xi[X_Q + 2], xi[X_Q + 3], c)
            ax = c[0, 0] * f0x + c[0, 1] * f0y + c[0, 2] * f0z
            ay = c[1, 0] * f0x + c[1, 1] * f0y + c[1, 2] * f0z
            az = c[2, 0] * f0x + c[2, 1] * f0y + c[2, 2] * f0z
            qm[0], qm[1], qm[2], qm[3] = xi[X_Q], xi[X_Q + 1], xi[X_Q + 2], xi[X_Q + 3]
            _rotate_quat(qm, 0, wx * dt, wy * dt, wz * dt)
            _dcm_ib(qm[0], qm[1], qm[2], qm[3], c)
            e0 = c[0, 0] * fx + c[0, 1] * fy + c[0, 2] * fz
            e1 = c[1, 0] * fx + c[1, 1] * fy + c[1, 2] * fz
            e2 = c[2, 0] * fx + c[2, 1] * fy + c[2, 2] * fz - g
            accel_out[i, 0], accel_out[i, 1], accel_out[i, 2] = e0, e1, e2
            ax = 0.5 * (ax + e0)
            ay = 0.5 * (ay + e1)
            az = 0.5 * (az - g + e2)
            fx, fy, fz = 0.5 * (f0x + fx), 0.5 * (f0y + fy), 0.5 * (f0z + fz)
            qm[0], qm[1], qm[2], qm[3] = xi[X_Q], xi[X_Q + 1], xi[X_Q + 2], xi[X_Q + 3]
            _rotate_quat(qm, 0, 0.5 * wx * dt, 0.5 * wy * dt, 0.5 * wz * dt)
            _dcm_ib(qm[0], qm[1], qm[2], qm[3], c)
            xi[0] += xi[3] * dt + 0.5 * ax * dt * dt
            xi[1] += xi[4] * dt + 0.5 * ay * dt * dt
            xi[2] += xi[5] * dt + 0.5 * az * dt * dt
            xi[3] += ax * dt
            xi[4] += ay * dt
            xi[5] += az * dt
            # F = I + A dt: A[p,v] = I, A[v,θ] = −C_IB [f×], A[v,ba] = −C_IB, A[θ,θ] = −[ω×], A[θ,bg] = −I
            for a in range(15):
                for b in range(15):
                    f_mat[a, b] = 0.0
                f_mat[a, a] = 1.0
            for k in range(3):
                f_mat[k, 3 + k] = dt
            for a in range(3):
                # −C [f×] column by column: [f×] = [[0,−fz,fy],[fz,0,−fx],[−fy,fx,0]]
                f_mat[3 + a, 6] = -(c[a, 1] * fz - c[a, 2] * fy) * dt
                f_mat[3 + a, 7] = -(-c[a, 0] * fz + c[a, 2] * fx) * dt
                f_mat[3 + a, 8] = -(c[a, 0] * fy - c[a, 1] * fx) * dt
                for b in range(3):
                    f_mat[3 + a, 12 + b] = -c[a, b] * dt
                f_mat[6 + a, 9 + a] = -dt
            f_mat[6, 7], f_mat[6, 8] = wz * dt, -wy * dt
            f_mat[7, 6], f_mat[7, 8] = -wz * dt, wx * dt
            f_mat[8, 6], f_mat[8, 7] = wy * dt, -wx * dt
            # P ← F P Fᵀ, over the non-zero entries of F only (in column order: the same sums)
            _nonzero_rows(f_mat, nz_count, nz_col)
            _sparse_times(f_mat, nz_count, nz_col, pi, fp)
            for a in range(15):
                for b in range(a, 15):
                    acc = 0.0
                    for j in range(nz_count[b]):
                        k = nz_col[b, j]
                        acc += fp[a, k] * f_mat[b, k]
                    pi[a, b] = acc
                    pi[b, a] = acc
            # Q: velocity noise C diag(VRW² dt + (Δf Δt)²/12) Cᵀ, attitude ARW² dt + (Δω Δt)²/12, bias walks; the
            # (Δ Δt)²/12 terms are the sampling error of the trapezoid: a change between two samples at an unknown
            # (uniform) instant of the step
            d0 = (accel[i, 0] - accel_start[i, 0]) * dt
            d1 = (accel[i, 1] - accel_start[i, 1]) * dt
            d2 = (accel[i, 2] - accel_start[i, 2]) * dt
            qs0 = (q_accel[i, 0] * dt + d0 * d0 / 12.0) * s
            qs1 = (q_accel[i, 1] * dt + d1 * d1 / 12.0) * s
            qs2 = (q_accel[i, 2] * dt + d2 * d2 / 12.0) * s
            for a in range(3):
                for b in range(3):
                    pi[3 + a, 3 + b] += c[a, 0] * qs0 * c[b, 0] + c[a, 1] * qs1 * c[b, 1] + c[a, 2] * qs2 * c[b, 2]
                dw = gyro_rate[i, a] * dt * dt
                pi[6 + a, 6 + a] += (q_gyro[i, a] * dt + dw * dw / 12.0) * s
                pi[9 + a, 9 + a] += q_gyro_bias[i, a] * dt * s
                pi[12 + a, 12 + a] += q_accel_bias[i, a] * dt * s
            # rotation over the step, with the coning term of a rate varying linearly between the samples:
            # φ = ω̄Δt + (Δt²/12) ω₀ × ω₁ = ω̄Δt + (Δt³/12) ω̄ × ω̇
            k3 = dt * dt * dt / 12.0
            dwx, dwy, dwz = gyro_rate[i, 0], gyro_rate[i, 1], gyro_rate[i, 2]
            _rotate_quat(xi, X_Q, wx * dt + k3 * (wy * dwz - wz * dwy), wy * dt + k3 * (wz * dwx - wx * dwz),
                         wz * dt + k3 * (wx * dwy - wy * dwx))
        # the estimate in the plant's layout
        out = nav_out[i]
        _dcm_ib(xi[X_Q], xi[X_Q + 1], xi[X_Q + 2], xi[X_Q + 3], c)
        for k in range(3):
            out[k] = xi[k]
            out[3 + k] = c[0, k] * xi[3] + c[1, k] * xi[4] + c[2, k] * xi[5]
        for k in range(4):
            out[6 + k] = xi[X_Q + k]
        out[10], out[11], out[12] = wx, wy, wz
    return all_launched


@njit(cache=True)
def update(x, p, residual, h, r, use):
    """A measurement update of every filter with ``use[i]``, Joseph form, then the error injected and reset.

    Parameters
    ----------
    x : (N, 16)
        Nominal states, corrected in place.
    p : (N, 15, 15)
        Covariances, updated in place.
    residual : (N, m)
        z − h(x̂).
    h : (N, m, 15)
        Observation matrices.
    r : (N, m, m)
        Measurement covariances.
    use : (N,) bool
        Flights whose measurement is valid.

    Returns
    -------
    ndarray (N,)
        The normalised innovation squared νᵀ S⁻¹ ν of every flight (NaN where not used).
    """
    n = residual.shape[0]
    nis = np.full(n, np.nan)
    ws = _workspace(residual.shape[1])
    for i in range(n):
        if use[i]:
            nis[i] = _update_ws(x[i], p[i], residual[i], h[i], r[i], ws)
    return nis


@njit(cache=True)
def write_estimate(x, gyro, out):
    """The estimate in the plant's layout (p, v_B = Ĉ_BI v, q_IB, ω_B = ω̃ − b̂_g) of every filter into ``out`` (N, 14)."""
    c = np.empty((3, 3))
    for i in range(x.shape[0]):
        xi = x[i]
        _dcm_ib(xi[X_Q], xi[X_Q + 1], xi[X_Q + 2], xi[X_Q + 3], c)
        for k in range(3):
            out[i, k] = xi[k]
            out[i, 3 + k] = c[0, k] * xi[3] + c[1, k] * xi[4] + c[2, k] * xi[5]
            out[i, 10 + k] = gyro[i, k] - xi[X_BG + k]
        for k in range(4):
            out[i, 6 + k] = xi[X_Q + k]


@njit(cache=True)
def _workspace(m):
    """Scratch arrays of :func:`_update_ws` for a measurement of size ``m`` (allocated once per batch call)."""
    return (np.empty((15, m)), np.empty((m, 2 * m)), np.empty((15, m)), np.empty(15), np.empty((15, 15)),
            np.empty((15, 15)), np.empty((15, m)), np.empty((15, 15)), np.empty(15, dtype=np.int64),
            np.empty((15, 15), dtype=np.int64), np.empty(m, dtype=np.int64), np.empty((m, 15), dtype=np.int64),
            np.empty(15, dtype=np.bool_))


@njit(cache=True)
def _update_one(xi, pi, nu, hi, ri):
    """The Joseph-form update of one filter (``xi`` (16,), ``pi`` (15, 15) in place); returns its NIS.

    K = P Hᵀ S⁻¹ with S = H P Hᵀ + R; P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ, symmetrised; the error state K ν is
    injected into the nominal state (the attitude as a rotation of the body frame).
    """
    return _update_ws(xi, pi, nu, hi, ri, _workspace(nu.shape[0]))


@njit(cache=True)
def _update_ws(xi, pi, nu, hi, ri, ws):
    """:func:`_update_one` with its scratch arrays ``ws`` (:func:`_workspace`).

    The products skip the zero entries of H and of I − K H (they add nothing); they add the other terms in
    the order of the dense products.
    """
    ph, aug, k, dx, ikh, ap, kr, pn, nz_count, nz_col, h_count, h_col, h_used = ws
    m = nu.shape[0]
    _nonzero_rows(hi, h_count, h_col)
    for b in range(15):
        h_used[b] = False
    for j in range(m):
        for q in range(h_count[j]):
            h_used[h_col[j, q]] = True
    for a in range(15):
        for j in range(m):
            acc = 0.0
            for q in range(h_count[j]):
                b = h_col[j, q]
                acc += pi[a, b] * hi[j, b]
            ph[a, j] = acc
    # S and its inverse (Gauss-Jordan with partial pivoting; m ≤ 6)
    for j in range(m):
        for l in range(m):
            acc = ri[j, l]
            for q in range(h_count[j]):
                b = h_col[j, q]
                acc += hi[j, b] * ph[b, l]
            aug[j, l] = acc
        for l in range(m):
            aug[j, m + l] = 0.0
        aug[j, m + j] = 1.0
    for col in range(m):
        piv = col
        for r in range(col + 1, m):
            if abs(aug[r, col]) > abs(aug[piv, col]):
                piv = r
        if piv != col:
            for c in range(2 * m):
                aug[col, c], aug[piv, c] = aug[piv, c], aug[col, c]
        d = 1.0 / aug[col, col]
        for c in range(2 * m):
            aug[col, c] *= d
        for r in range(m):
            if r != col:
                f = aug[r, col]
                if f != 0.0:
                    for c in range(2 * m):
                        aug[r, c] -= f * aug[col, c]
    s_inv = aug[:, m:]
    for a in range(15):
        for j in range(m):
            acc = 0.0
            for l in range(m):
                acc += ph[a, l] * s_inv[l, j]
            k[a, j] = acc
    nis = 0.0
    for j in range(m):
        for l in range(m):
            nis += nu[j] * s_inv[j, l] * nu[l]
    for a in range(15):
        acc = 0.0
        for j in range(m):
            acc += k[a, j] * nu[j]
        dx[a] = acc
    # Joseph form; I − K H is the identity in the columns H does not touch
    for a in range(15):
        for b in range(15):
            if h_used[b]:
                acc = 0.0
                for j in range(m):
                    acc += k[a, j] * hi[j, b]
                ikh[a, b] = -acc
            else:
                ikh[a, b] = 0.0
        ikh[a, a] += 1.0
    _nonzero_rows(ikh, nz_count, nz_col)
    _sparse_times(ikh, nz_count, nz_col, pi, ap)
    for a in range(15):
        for j in range(m):
            acc = 0.0
            for l in range(m):
                acc += k[a, l] * ri[l, j]
            kr[a, j] = acc
    for a in range(15):
        for b in range(15):
            acc = 0.0
            for q in range(nz_count[b]):
                c = nz_col[b, q]
                acc += ap[a, c] * ikh[b, c]
            for j in range(m):
                acc += kr[a, j] * k[b, j]
            pn[a, b] = acc
    for a in range(15):
        for b in range(a, 15):
            v = 0.5 * (pn[a, b] + pn[b, a])
            pi[a, b] = v
            pi[b, a] = v
    for a in range(6):
        xi[a] += dx[a]
    _rotate_quat(xi, X_Q, dx[6], dx[7], dx[8])
    for a in range(6):
        xi[X_BG + a] += dx[9 + a]
    return nis


@njit(cache=True)
def gps_update(x, p, mode, position, velocity, valid, gyro, antenna, has_antenna, latency, accel, r, nis):
    """The GPS update of every filter (:meth:`ErrorStateEkf._gps_update`; equations in its module), in place.

    Parameters
    ----------
    x, p, mode
        Nominal states (N, 16), covariances (N, 15, 15) and modes (N,).
    position, velocity : (N, 3)
        The fixes, ENU, m and m/s.
    valid : (N,) bool
        Fixes delivered.
    gyro : (N, 3)
        Calibrated angular rate of the current IMU sample, rad/s.
    antenna : (3,)
        The antenna from the CG, body frame, m (used where ``has_antenna`` and in strapdown mode).
    latency : float
        Age of the fix, s.
    accel : (N, 3)
        The estimated acceleration of the CG, ENU, m/s².
    r : (N, 6, 6)
        Measurement covariances.
    nis : (N,)
        Written: the normalised innovation squared (NaN where not used).
    """
    n = x.shape[0]
    h = np.zeros((6, 15))
    nu = np.empty(6)
    c = np.empty((3, 3))
    ws = _workspace(6)
    r0, r1, r2 = antenna[0], antenna[1], antenna[2]
    for i in range(n):
        xi = x[i]
        for a in range(6):
            for b in range(15):
                h[a, b] = 0.0
            h[a, a] = 1.0
        px, py, pz = xi[0], xi[1], xi[2]
        vx, vy, vz = xi[3], xi[4], xi[5]
        if has_antenna and mode[i] == MODE_INERTIAL:
            _dcm_ib(xi[X_Q], xi[X_Q + 1], xi[X_Q + 2], xi[X_Q + 3], c)
            wx, wy, wz = gyro[i, 0] - xi[X_BG], gyro[i, 1] - xi[X_BG + 1], gyro[i, 2] - xi[X_BG + 2]
            # ω × r
            ux, uy, uz = wy * r2 - wz * r1, wz * r0 - wx * r2, wx * r1 - wy * r0
            px += c[0, 0] * r0 + c[0, 1] * r1 + c[0, 2] * r2
            py += c[1, 0] * r0 + c[1, 1] * r1 + c[1, 2] * r2
            pz += c[2, 0] * r0 + c[2, 1] * r1 + c[2, 2] * r2
            vx += c[0, 0] * ux + c[0, 1] * uy + c[0, 2] * uz
            vy += c[1, 0] * ux + c[1, 1] * uy + c[1, 2] * uz
            vz += c[2, 0] * ux + c[2, 1] * uy + c[2, 2] * uz
            # −C_IB [r×], [r×] = [[0, −r2, r1], [r2, 0, −r0], [−r1, r0, 0]]
            for a in range(3):
                h[a, 6] = -(c[a, 1] * r2 - c[a, 2] * r1)
                h[a, 7] = -(-c[a, 0] * r2 + c[a, 2] * r0)
                h[a, 8] = -(c[a, 0] * r1 - c[a, 1] * r0)
        if latency > 0.0:
            ax, ay, az = accel[i, 0], accel[i, 1], accel[i, 2]
            half = 0.5 * latency * latency
            px += -vx * latency + half * ax
            py += -vy * latency + half * ay
            pz += -vz * latency + half * az
            vx -= ax * latency
            vy -= ay * latency
            vz -= az * latency
            for a in range(3):
                h[a, 3 + a] -= latency
        nu[0], nu[1], nu[2] = position[i, 0] - px, position[i, 1] - py, position[i, 2] - pz
        nu[3], nu[4], nu[5] = velocity[i, 0] - vx, velocity[i, 1] - vy, velocity[i, 2] - vz
        ok = valid[i]
        for a in range(6):
            if not math.isfinite(nu[a]):
                ok = False
        if not ok:
            nis[i] = np.nan
            continue
        nis[i] = _update_ws(xi, p[i], nu, h, r[i], ws)


@njit(cache=True)
def baro_update(x, p, lagged, first, beta, lag, earth_radius, pad_altitude, geo_z0, pressure, variance_pa,
                t0_over_lapse, p0, exponent, nis):
    """The barometer's update of every filter (:meth:`ErrorStateEkf._baro_update`), in place.

    ``lagged`` (N,) is the sensor's lag replayed on the predicted geopotential height (set to it when
    ``first``); the pressure altitude is (T₀/L)(1 − (p/p₀)^exponent), its variance (dh/dp)² ``variance_pa``
    (N,) (the noise and the quantisation, Pa²); ``nis`` (N,) is written (NaN where the pressure is not finite).
    """
    h = np.zeros((1, 15))
    nu = np.empty(1)
    r = np.empty((1, 1))
    ws = _workspace(1)
    for i in range(x.shape[0]):
        xi = x[i]
        z = xi[2]
        predicted = earth_radius * z / (earth_radius + z)
        lagged[i] = predicted if first else beta * lagged[i] + (1.0 - beta) * predicted
        slope = (earth_radius / (earth_radius + z)) ** 2
        h[0, 2] = slope
        h[0, 5] = -slope * lag
        measured = t0_over_lapse * (1.0 - (pressure[i] / p0) ** exponent) - pad_altitude[i]
        nu[0] = measured - (lagged[i] - geo_z0[i])
        if not math.isfinite(nu[0]):
            nis[i] = np.nan
            continue
        dh = -t0_over_lapse * exponent * (pressure[i] / p0) ** (exponent - 1.0) / p0
        r[0, 0] = dh * dh * variance_pa[i]
        nis[i] = _update_ws(xi, p[i], nu, h, r, ws)


@njit(cache=True)
def enter_descent(x, p, mode, launched, falling_since, t, delay):
    """Descent mode for the flights whose estimated vertical speed has been negative for ``delay`` s, in place.

    ``falling_since`` (N,) keeps when each launched, strapdown flight's estimated v_z turned negative (∞ while
    it is not); a flight entering descent mode has its position and velocity decoupled from the attitude and
    the biases (the plant no longer has them). Returns whether some flight entered it.
    """
    entered = False
    for i in range(x.shape[0]):
        if launched[i] and x[i, 5] < 0.0 and mode[i] == MODE_INERTIAL:
            if t < falling_since[i]:
                falling_since[i] = t
            if t - falling_since[i] >= delay:
                pi = p[i]
                for a in range(6):
                    for b in range(6, 15):
                        pi[a, b] = 0.0
                        pi[b, a] = 0.0
                mode[i] = MODE_DESCENT
                entered = True
        else:
            falling_since[i] = np.inf
    return entered


#: Columns of the filters' tuning block (N, N_TUNING): spectral densities ARW², VRW², gyro and accelerometer bias
#: walks (3 each), the descent acceleration density and the covariance scale (the arguments of :func:`propagate`).
T_Q_GYRO, T_Q_ACCEL, T_Q_GYRO_BIAS, T_Q_ACCEL_BIAS, T_Q_DESCENT, T_SCALE = 0, 3, 6, 9, 12, 13
N_TUNING = 14
#: Entries of the filters' constants (N_CONST,): gravity model, launch threshold, descent delay, GPS latency,
#: the barometer's lag (β, τ), the Earth radius of the geopotential height and the pressure-altitude formula.
(C_GRAVITY, C_GRAVITY_K1, C_GRAVITY_K2, C_LAUNCH_ACCEL, C_DESCENT_DELAY, C_GPS_LATENCY, C_BARO_BETA, C_BARO_LAG,
 C_EARTH_RADIUS, C_T0_OVER_LAPSE, C_P0, C_EXPONENT) = range(12)
N_CONST = 12
#: Columns of the IMU buffer (N, 12): calibrated rate and specific force of the last sample, then of this one.
I_GYRO_LAST, I_ACCEL_LAST, I_GYRO, I_ACCEL = 0, 3, 6, 9
#: Columns of the barometer's references (N, 3): the pad's pressure altitude, the pad's geopotential height and
#: the variance of the pressure (noise and quantisation), Pa².
B_PAD_ALTITUDE, B_GEO_Z0, B_VARIANCE = 0, 1, 2
#: Bits of :func:`filter_step`'s result.
STEP_ALL_LAUNCHED, STEP_ENTERED_DESCENT = 1, 2


@njit(cache=True)
def filter_output(x, p, imu, nav, updated, mass, nav_out, p_out, gyro_bias, accel_bias):
    """The filters' outputs after :func:`filter_step` (and any update): the estimate (:func:`write_estimate` when
    ``updated``, the mass column set to ``mass``) into ``nav_out`` (N, 14), P into ``p_out``, the biases."""
    if updated:
        write_estimate(x, imu[:, I_GYRO:I_GYRO + 3], nav)
    for i in range(x.shape[0]):
        for k in range(13):
            nav_out[i, k] = nav[i, k]
        nav_out[i, 13] = mass
        for a in range(15):
            for b in range(15):
                p_out[i, a, b] = p[i, a, b]
        for k in range(3):
            gyro_bias[i, k] = x[i, X_BG + k]
            accel_bias[i, k] = x[i, X_BA + k]


@njit(cache=True)
def filter_step(x, p, mode, launched, falling_since, any_falling, t, dt, first, rate, force, gain, imu, lever,
                lever_x, tuning, const, nav, accel_out, use_gps, fix_position, fix_velocity, fix_valid, antenna,
                has_antenna, gps_r, gps_nis, use_baro, baro_first, baro_lagged, baro_ref, pressure, baro_nis,
                outputs, mass, nav_out, p_out, gyro_bias, accel_bias):
    """One step of every filter (:meth:`ErrorStateEkf.step <gncsim.gnc.navigation.ekf.ErrorStateEkf.step>`) in one
    call: the IMU sample calibrated, :func:`propagate`, descent mode (:func:`enter_descent`), then the GPS and
    barometer updates when their samples are new (:func:`gps_update`, :func:`baro_update`), in place.

    ``rate``, ``force`` (N, 3) are the raw IMU sample, ``gain`` (N, 6) the calibration 1/(1 + SF) of both triads;
    ``imu`` (N, 12) keeps the calibrated samples (:data:`I_GYRO_LAST`, ...); ``lever[:, 0]`` is set to
    ``lever_x``; ``tuning`` (N, :data:`N_TUNING`) and ``const`` (:data:`N_CONST`,) hold the parameters;
    ``any_falling`` (1,) bool is set once every flight is launched and some estimated v_z is negative (the
    descent-mode test runs from then on). With ``outputs`` set, :func:`filter_output` follows in the same call
    (``mass``, ``nav_out``, ... are its arguments; otherwise the caller calls it after an update of its own).
    Returns the bits :data:`STEP_ALL_LAUNCHED` and :data:`STEP_ENTERED_DESCENT`.
    """
    n = x.shape[0]
    for i in range(n):
        for k in range(3):
            if not first:
                imu[i, I_GYRO_LAST + k] = imu[i, I_GYRO + k]
                imu[i, I_ACCEL_LAST + k] = imu[i, I_ACCEL + k]
            imu[i, I_GYRO + k] = rate[i, k] * gain[i, k]
            imu[i, I_ACCEL + k] = force[i, k] * gain[i, 3 + k]
            if first:
                imu[i, I_GYRO_LAST + k] = imu[i, I_GYRO + k]
                imu[i, I_ACCEL_LAST + k] = imu[i, I_ACCEL + k]
        lever[i, 0] = lever_x
    gyro = imu[:, I_GYRO:I_GYRO + 3]
    all_launched = propagate(x, p, mode, imu[:, I_GYRO_LAST:I_GYRO_LAST + 3], gyro,
                             imu[:, I_ACCEL_LAST:I_ACCEL_LAST + 3], imu[:, I_ACCEL:I_ACCEL + 3], dt, lever,
                             const[C_GRAVITY], const[C_GRAVITY_K1], const[C_GRAVITY_K2],
                             tuning[:, T_Q_GYRO:T_Q_GYRO + 3], tuning[:, T_Q_ACCEL:T_Q_ACCEL + 3],
                             tuning[:, T_Q_GYRO_BIAS:T_Q_GYRO_BIAS + 3], tuning[:, T_Q_ACCEL_BIAS:T_Q_ACCEL_BIAS + 3],
                             tuning[:, T_Q_DESCENT], tuning[:, T_SCALE], nav, accel_out, launched,
                             const[C_LAUNCH_ACCEL])
    result = STEP_ALL_LAUNCHED if all_launched else 0
    if not any_falling[0] and all_launched:
        for i in range(n):
            if x[i, 5] < 0.0:
                any_falling[0] = True
    if any_falling[0]:
        if enter_descent(x, p, mode, launched, falling_since, t, const[C_DESCENT_DELAY]):
            result |= STEP_ENTERED_DESCENT
    if use_gps:
        gps_update(x, p, mode, fix_position, fix_velocity, fix_valid, gyro, antenna, has_antenna,
                   const[C_GPS_LATENCY], accel_out, gps_r, gps_nis)
    if use_baro:
        baro_update(x, p, baro_lagged, baro_first, const[C_BARO_BETA], const[C_BARO_LAG], const[C_EARTH_RADIUS],
                    baro_ref[:, B_PAD_ALTITUDE], baro_ref[:, B_GEO_Z0], pressure, baro_ref[:, B_VARIANCE],
                    const[C_T0_OVER_LAPSE], const[C_P0], const[C_EXPONENT], baro_nis)
    if outputs:
        filter_output(x, p, imu, nav, use_gps or use_baro, mass, nav_out, p_out, gyro_bias, accel_bias)
    return result
