"""GPS: accuracies, output probability, latency, loss of lock, the antenna lever arm, R and H."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.gnc.sensors.gps import Gps
from truth_factory import make_truth


def test_accuracies_and_r():
    n = 4000
    gps = Gps("gps", 10.0, horizontal_accuracy_m=2.0, vertical_accuracy_m=4.0, velocity_accuracy_mps=0.2,
              seed=np.arange(n))
    gps.reset(n)
    fix = gps.step(0.0, {"truth": make_truth(n=n, position_enu=[1.0, 2.0, 1500.0])})["fix"]
    assert fix.valid.all()
    np.testing.assert_allclose(fix.position_enu.std(axis=0), [2.0, 2.0, 4.0], rtol=0.05)
    np.testing.assert_allclose(fix.velocity_enu.std(axis=0), 0.2, rtol=0.05)
    np.testing.assert_allclose(np.sqrt(np.diag(gps.measurement_covariance())), [2, 2, 4, 0.2, 0.2, 0.2])
    h = gps.observation_matrix()
    assert np.array_equal(h[:, :6], np.eye(6)) and not h[:, 6:].any()


def test_output_probability():
    n = 20_000
    gps = Gps("gps", 10.0, output_probability=0.8, seed=np.arange(n))
    gps.reset(n)
    fix = gps.step(0.0, {"truth": make_truth(n=n)})["fix"]
    assert fix.valid.mean() == pytest.approx(0.8, abs=4 * math.sqrt(0.16 / n))
    assert np.isnan(fix.position_enu[~fix.valid]).all() and np.isfinite(fix.position_enu[fix.valid]).all()


def test_latency_reports_the_position_of_latency_seconds_before():
    """Constant acceleration: p(t − L) = p − vL + ½aL² is exact."""
    a, v0 = np.array([1.0, -2.0, 30.0]), np.array([5.0, 0.0, 50.0])
    t, lat = 3.0, 0.25
    p = lambda s: v0 * s + 0.5 * a * s * s  # noqa: E731
    v = lambda s: v0 + a * s  # noqa: E731
    gps = Gps("gps", 10.0, horizontal_accuracy_m=0, vertical_accuracy_m=0, velocity_accuracy_mps=0, latency_s=lat)
    gps.reset(1)
    fix = gps.step(t, {"truth": make_truth(position_enu=p(t), velocity_enu=v(t), accel_inertial=a)})["fix"]
    np.testing.assert_allclose(fix.position_enu[0], p(t - lat), atol=1e-12)
    np.testing.assert_allclose(fix.velocity_enu[0], v(t - lat), atol=1e-12)


@pytest.mark.parametrize("speed, z, valid", [(514.0, 1000.0, True), (516.0, 1000.0, False),
                                              (100.0, 17_999.0, True), (100.0, 18_001.0, False)])
def test_loss_of_lock_above_the_cocom_limits(speed, z, valid):
    gps = Gps("gps", 10.0)
    gps.reset(1)
    fix = gps.step(0.0, {"truth": make_truth(position_enu=[0, 0, z], velocity_enu=[0, 0, speed])})["fix"]
    assert bool(fix.valid[0]) is valid


def test_antenna_lever_arm():
    """Antenna 0.5 m ahead of the CG on a vertical rocket spinning in pitch: position and ω×r velocity."""
    q = np.array([math.cos(-math.pi / 4), 0.0, math.sin(-math.pi / 4), 0.0])  # body x up
    gps = Gps("gps", 10.0, horizontal_accuracy_m=0, vertical_accuracy_m=0, velocity_accuracy_mps=0, station=1.0)
    gps.reset(1)
    truth = make_truth(position_enu=[0, 0, 100.0], quaternion=q, xcg=1.5, omega_body=[0, 0, 2.0])
    fix = gps.step(0.0, {"truth": truth})["fix"]
    from gncsim.gnc.sensors.base import dcm_bi_batch

    c_ib = dcm_bi_batch(q[None])[0].T
    np.testing.assert_allclose(c_ib @ [1, 0, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(fix.position_enu[0], [0, 0, 100.5], atol=1e-12)
    np.testing.assert_allclose(fix.velocity_enu[0], c_ib @ np.cross([0, 0, 2.0], [0.5, 0, 0]), atol=1e-12)


@pytest.mark.parametrize("kw", [{"horizontal_accuracy_m": -1}, {"velocity_accuracy_mps": -0.1},
                                {"output_probability": 1.5}, {"latency_s": -1}, {"max_speed_mps": 0}])
def test_bad_parameters_are_refused(kw):
    with pytest.raises(ValueError):
        Gps("gps", 10.0, **kw)
