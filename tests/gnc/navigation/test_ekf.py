"""The error-state EKF on closed-form cases: strapdown in vacuum, convergence from a wrong start, the covariance scale."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from gncsim.gnc.messages import NavEstimate
from gncsim.gnc.navigation import ErrorStateEkf, MassProfile
from gncsim.gnc.navigation.alignment import AlignmentSolution
from gncsim.gnc.navigation.attitude import attitude_error, quat_from_rotation_vector, quat_multiply
from gncsim.gnc.sensors import Gps, Imu
from gncsim.gnc.sensors.base import dcm_bi_batch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sensors"))
from truth_factory import make_truth  # noqa: E402

G = 9.81
A_I = np.array([1.0, 2.0, 20.0])          # constant acceleration of the CG, ENU, m/s²
P0 = np.array([0.0, 0.0, 1400.0])
Q0 = quat_from_rotation_vector(np.array([0.0, -np.pi / 2 + 0.1, 0.0]))  # nose up, tilted
XCG = 1.5


def _vacuum_truth(t, omega, n=1):
    """Truth at ``t`` of a body rolling at ``omega`` (body axes) whose CG accelerates at A_I, in vacuum."""
    q = quat_multiply(Q0, quat_from_rotation_vector(np.asarray(omega) * t))
    c = dcm_bi_batch(q[None, :])[0]
    f_b = c @ (A_I + [0.0, 0.0, G])
    return make_truth(n, t, position_enu=P0 + 0.5 * A_I * t * t, velocity_enu=A_I * t, quaternion=q,
                      omega_body=omega, specific_force_body=f_b, accel_inertial=A_I, xcg=XCG)


def _ekf(n=1, gps=None, **kw):
    imu = Imu("imu", 100.0, station=XCG)
    profile = MassProfile([0.0, 1.0], [0.0, 0.0], 20.0, 20.0, XCG, XCG)
    ekf = ErrorStateEkf("navigation", 100.0, imu=imu, gps=gps, mass_profile=profile,
                        initial_position=kw.pop("initial_position", P0), gravity=G, **kw)
    ekf.reset(n)
    imu.reset(n)
    if gps is not None:
        gps.reset(n)
    return imu, ekf


def _alignment(n, sigma=1e-4):
    return AlignmentSolution(0.0, np.tile(Q0, (n, 1)), np.tile(np.eye(3) * sigma ** 2, (n, 1, 1)),
                             np.zeros((n, 3, 3)), np.zeros((n, 3)), np.full((n, 3), 1e-12),
                             np.zeros((n, 3)), np.zeros((n, 3)), 1)


def _fly(imu, ekf, seconds, omega=(0.0, 0.0, 0.0), gps=None, n=1, align=None):
    align = _alignment(n) if align is None else align
    out = []
    for k in range(int(round(seconds * 100)) + 1):
        t = k / 100.0
        truth = _vacuum_truth(t, omega, n)
        inputs = {"imu": imu.step(t, {"truth": truth})["imu"], "alignment": align}
        if gps is not None and k % 10 == 0:
            inputs["gps"] = gps.step(t, {"truth": truth})["fix"]
        elif gps is not None:
            inputs["gps"] = last_fix
        if gps is not None:
            last_fix = inputs["gps"]
        est = ekf.step(t, inputs)["estimate"]
        out.append((t, truth, est))
    return out


@pytest.mark.parametrize("omega", [(0.0, 0.0, 0.0), (6.0, 0.0, 0.0), (3.0, 0.2, -0.1)])
def test_strapdown_in_vacuum_follows_the_closed_form_trajectory(omega):
    """A perfect IMU on a rolling, accelerating body: p = p₀ + ½at², v = at, q = q₀ ⊗ exp(ωt) after 10 s."""
    imu, ekf = _ekf()
    t, truth, est = _fly(imu, ekf, 10.0, omega)[-1]
    assert t == 10.0
    assert np.linalg.norm(est.state[0, 0:3] - truth.position_enu[0]) < 2e-3      # of 1000 m travelled
    v = dcm_bi_batch(est.state[:, 6:10])[0].T @ est.state[0, 3:6]
    assert np.linalg.norm(v - A_I * 10.0) < 2e-4
    assert np.linalg.norm(attitude_error(truth.quaternion, est.state[:, 6:10])) < 1e-6
    np.testing.assert_allclose(est.state[0, 10:13], omega, atol=1e-12)


def test_gps_pulls_a_wrong_start_in_and_the_covariance_follows():
    """Start 38 m off with σ 20 m: after 30 s of 10 Hz fixes (σ 2.5/5 m) the error is inside 3σ and below 2 m."""
    gps = Gps("gps", 10.0, horizontal_accuracy_m=2.5, vertical_accuracy_m=5.0, velocity_accuracy_mps=0.1, seed=3)
    imu, ekf = _ekf(gps=gps, initial_position=P0 + [30.0, -20.0, 10.0], initial_position_sigma_m=20.0,
                    initial_velocity_sigma_mps=1.0)
    run = _fly(imu, ekf, 30.0, gps=gps)
    _, truth, est = run[-1]
    err = est.state[0, 0:3] - truth.position_enu[0]
    sigma = np.sqrt(np.diagonal(est.covariance[0])[0:3])
    assert np.all(np.abs(err) < 3 * sigma)
    assert np.linalg.norm(err) < 2.0 and np.all(sigma < 1.5)
    assert ekf.metrics(0)["gps_nis_mean"] == pytest.approx(6.0, rel=0.35)


def test_covariance_scale_multiplies_the_process_noise_per_flight():
    """covariance_scale (N,): from an exact start, the covariance of flight 2 is 100× that of flight 1."""
    imu = Imu("imu", 100.0, station=XCG, accelerometer={"vrw_mps_per_rt_h": 0.05})
    profile = MassProfile([0.0, 1.0], [0.0, 0.0], 20.0, 20.0, XCG, XCG)
    ekf = ErrorStateEkf("navigation", 100.0, imu=imu, mass_profile=profile, initial_position=P0, gravity=G,
                        covariance_scale=[1.0, 100.0], initial_position_sigma_m=0.0, initial_velocity_sigma_mps=0.0,
                        initial_accel_bias_sigma_mps2=0.0)
    ekf.reset(2)
    imu.reset(2)
    align = _alignment(2, sigma=0.0)
    align = AlignmentSolution(0.0, align.quaternion, align.attitude_covariance, align.attitude_accel_bias_covariance,
                              align.gyro_bias, np.zeros((2, 3)), align.specific_force, align.field_body, 1)
    est = _fly(imu, ekf, 5.0, n=2, align=align)[-1][2]
    p1, p2 = est.covariance[0], est.covariance[1]
    assert np.trace(p1) > 0
    np.testing.assert_allclose(p2, 100.0 * p1, rtol=1e-9, atol=1e-12 * np.max(np.abs(p2)))
    # the velocity variance is VRW² t on each axis, and the sampling term (Δf Δt)²/12 of the noise of two
    # samples, 2 (VRW²/Δt) Δt²/12 = VRW² Δt / 6 a step
    vrw = 0.05 / 60.0
    assert np.trace(p1[3:6, 3:6]) == pytest.approx(3 * vrw ** 2 * 5.0 * (1 + 1 / 6), rel=0.05)


def test_the_estimate_is_a_nav_estimate_in_the_plant_layout():
    imu, ekf = _ekf()
    est = _fly(imu, ekf, 0.5, (1.0, 0.0, 0.0))[-1][2]
    assert isinstance(est, NavEstimate) and est.state.shape == (1, 14) and est.covariance.shape == (1, 15, 15)
    assert est.state[0, 13] == 20.0
    np.testing.assert_allclose(np.linalg.norm(est.state[0, 6:10]), 1.0, atol=1e-12)
