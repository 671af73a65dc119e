"""IMU: eq. (22) gyro noise (Allan deviation), the lever arm of eq. (23), eq. (24) errors, saturation, seeds."""

from __future__ import annotations

import math

import allantools
import numpy as np
import pytest

from gncsim.gnc.sensors.base import dcm_bi_batch
from gncsim.gnc.sensors.imu import DEG, Imu, InertialErrors, imu_specific_force
from truth_factory import make_truth


def _run(imu, truth, steps, n=1):
    imu.reset(n)
    out_w, out_f = np.empty((steps, n, 3)), np.empty((steps, n, 3))
    for k in range(steps):
        s = imu.step(k * imu.period, {"truth": truth})["imu"]
        out_w[k], out_f[k] = s.angular_rate, s.specific_force
    return out_w, out_f


def test_gyro_at_rest_allan_deviation_recovers_arw_and_bias():
    """One simulated hour at 20 Hz: σ_A(τ) = ARW/√τ on the white-noise slope, and the mean is the bias."""
    arw_deg_rt_h = np.array([0.3, 0.5, 0.8])
    bias_dps = np.array([0.1, -0.05, 0.02])
    rate = 20.0
    imu = Imu("imu", rate, station=1.0, gyro={"arw_deg_per_rt_h": arw_deg_rt_h, "bias_deg_per_s": bias_dps}, seed=11)
    steps = int(3600 * rate)
    w, _ = _run(imu, make_truth(), steps)
    arw = arw_deg_rt_h * DEG / 60.0  # rad/√s
    for axis in range(3):
        taus, adev, _, _ = allantools.oadev(w[:, 0, axis], rate=rate, data_type="freq", taus=[1.0, 10.0])
        recovered = adev * np.sqrt(taus)  # white noise: σ_A(τ)·√τ = ARW
        np.testing.assert_allclose(recovered, arw[axis], rtol=0.10)
        sigma_mean = arw[axis] * math.sqrt(rate) / math.sqrt(steps)
        assert abs(w[:, 0, axis].mean() - bias_dps[axis] * DEG) < 4 * sigma_mean


def test_bias_instability_is_a_gauss_markov_bias_of_its_stated_sigma():
    bi = 10.0  # °/h
    imu = Imu("imu", 10.0, station=1.0, gyro={"bias_instability_deg_per_h": bi, "bias_correlation_time_s": 5.0},
              seed=np.arange(200))
    w, _ = _run(imu, make_truth(n=200), 200, n=200)
    # stationary process: every sample of every flight has σ = bias instability
    assert np.std(w[-1, :, :]) == pytest.approx(bi * DEG / 3600.0, rel=0.1)
    # correlation between samples 5 s apart is e^-1
    a, b = w[100, :, :].ravel(), w[150, :, :].ravel()
    assert np.corrcoef(a, b)[0, 1] == pytest.approx(math.exp(-1.0), abs=0.1)


@pytest.mark.parametrize("axis, r_axis", [(0, 1), (0, 2), (2, 0), (1, 0)])
def test_spinning_body_gives_centripetal_force_at_the_imu(axis, r_axis):
    """ω about one axis, r perpendicular to it: f_IMU − f_CG = −ω² r (centripetal, towards the spin axis)."""
    omega = 12.5
    w = np.zeros(3)
    w[axis] = omega
    station, offset = 1.5, [0.0, 0.0]
    xcg = 1.5
    if r_axis == 0:
        station = 1.1  # r_x = x_cg − station = 0.4
    else:
        offset[r_axis - 1] = 0.04
    truth = make_truth(omega_body=w, xcg=xcg, specific_force_body=[3.0, -1.0, 2.0])
    f = imu_specific_force(truth, station, offset)
    r = np.array([xcg - station, offset[0], offset[1]])
    expected = np.array([3.0, -1.0, 2.0]) - omega ** 2 * r
    np.testing.assert_allclose(f[0], expected, rtol=0, atol=1e-9)


def test_lever_arm_matches_the_second_derivative_of_the_imu_position():
    """Angular acceleration and a moving CG: f_IMU equals C_BI·d²p_IMU/dt² of the exact kinematics.

    The body turns about an axis n with θ(t) = ω0 t + ½ α t², its CG is at rest in ENU (no
    force, no gravity), and the CG travels forward in the structure at a constant rate, so
    ω̇×r, ω×(ω×r) and 2 ω×ṙ are all present and r̈ = 0.
    """
    n_axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    w0, alpha = 3.0, 2.0
    station, offset = 0.9, (0.03, -0.02)
    xcg0, xcg_rate = 1.6, -0.05

    def quat(t):
        th = w0 * t + 0.5 * alpha * t * t
        return np.concatenate([[math.cos(th / 2)], math.sin(th / 2) * n_axis])

    def imu_position(t):
        c_bi = dcm_bi_batch(quat(t)[None])[0]
        r = np.array([xcg0 + xcg_rate * t - station, offset[0], offset[1]])
        return c_bi.T @ r

    t, h = 0.7, 1e-4
    acc_i = (imu_position(t + h) - 2 * imu_position(t) + imu_position(t - h)) / h ** 2
    c_bi = dcm_bi_batch(quat(t)[None])[0]
    # the body rate of a rotation about a fixed axis is the same vector in the body
    truth = make_truth(quaternion=quat(t), omega_body=(w0 + alpha * t) * n_axis, omega_dot_body=alpha * n_axis,
                       xcg=xcg0 + xcg_rate * t, xcg_rate=xcg_rate)
    f = imu_specific_force(truth, station, offset)[0]
    np.testing.assert_allclose(f, c_bi @ acc_i, atol=2e-6)
    # without the Coriolis term of the moving CG the answer is wrong by 2 ω×ṙ
    assert np.linalg.norm(2 * np.cross(truth.omega_body[0], [xcg_rate, 0, 0])) > 1e-2


def test_errors_of_eq_24_scale_factor_bias_saturation_and_resolution():
    imu = Imu("imu", 100.0, station=1.5,
              accelerometer={"scale_factor": [0.01, 0.02, -0.01], "bias_mps2": [0.05, 0.05, -0.1],
                             "range_mps2": 16 * 9.80665, "resolution_mps2": 0.01})
    f_true = np.array([[9.81, 200.0, -1.0]])
    _, f = _run(imu, make_truth(specific_force_body=f_true), 1)
    expected = (1 + np.array([0.01, 0.02, -0.01])) * f_true[0] + [0.05, 0.05, -0.1]
    expected[1] = 16 * 9.80665  # a ±16 g part saturates
    expected = np.round(expected / 0.01) * 0.01
    np.testing.assert_allclose(f[0, 0], expected, atol=1e-12)


def test_white_noise_sigma_is_random_walk_over_root_period_and_is_r():
    vrw = [0.033, 0.039, 0.039]  # the paper's VRW after eq. (24), m/s/√h
    imu = Imu("imu", 100.0, station=1.5, accelerometer={"vrw_mps_per_rt_h": vrw}, seed=np.arange(500))
    _, f = _run(imu, make_truth(n=500), 40, n=500)
    sigma = np.array(vrw) / 60.0 / math.sqrt(0.01)
    np.testing.assert_allclose(f.reshape(-1, 3).std(axis=0), sigma, rtol=0.03)
    np.testing.assert_allclose(np.diag(imu.measurement_covariance())[3:], sigma ** 2)
    h = imu.observation_matrix()
    assert h.shape == (6, 15) and np.array_equal(h[:, 9:15], np.eye(6))


def test_a_flight_draws_the_same_noise_alone_or_in_a_batch():
    kw = dict(station=1.0, gyro={"arw_deg_per_rt_h": 1.0}, accelerometer={"vrw_mps_per_rt_h": 0.1})
    batch = _run(Imu("imu", 100.0, seed=[4, 5, 6], **kw), make_truth(n=3), 5, n=3)
    single = _run(Imu("imu", 100.0, seed=5, **kw), make_truth(n=1), 5, n=1)
    np.testing.assert_array_equal(batch[0][:, 1], single[0][:, 0])
    np.testing.assert_array_equal(batch[1][:, 1], single[1][:, 0])
    other_name = _run(Imu("imu2", 100.0, seed=5, **kw), make_truth(n=1), 5, n=1)
    assert not np.array_equal(other_name[0], single[0])


@pytest.mark.parametrize("kwargs", [{"random_walk": [-1, 0, 0]}, {"bias_instability": [0, -1, 0]},
                                    {"range": 0.0}, {"resolution": -0.1}, {"bias_correlation_time": 0.0}])
def test_invalid_errors_are_refused(kwargs):
    base = dict(scale_factor=0.0, bias=0.0, random_walk=0.0, bias_instability=0.0)
    base.update(kwargs)
    with pytest.raises(ValueError):
        InertialErrors(**base)
