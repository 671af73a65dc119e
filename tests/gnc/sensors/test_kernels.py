"""The compiled sample kernels: the same numbers as the models they compile, noise drawn ahead in chunks, and
per-flight parameters that give each flight of a batch what it gets alone."""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest

from gncsim.gnc.sensors import Barometer, Gps, Imu, Magnetometer
from gncsim.gnc.sensors.base import FlightNoise, PerFlight, dcm_bi_batch, per_flight
from gncsim.gnc.sensors.imu import imu_specific_force
from gncsim.gnc.sensors.kernels import round_half_even
from truth_factory import make_truth

SITE = dict(latitude=32.99, longitude=-106.97, elevation=1400.0, date=dt.datetime(2019, 6, 20, 12))


@pytest.mark.parametrize("k, chunk, n", [(6, 256, 1), (12, 7, 3), (1, 1, 2), (3, 5, 4)])
def test_chunked_normal_draws_are_the_one_by_one_draws(k, chunk, n):
    seeds = list(range(40, 40 + n))
    stream = FlightNoise(seeds, "imu").stream(k, chunk)
    one_by_one = FlightNoise(seeds, "imu")
    for _ in range(3 * chunk + 2):
        np.testing.assert_array_equal(stream.next(), one_by_one.normal(k))


def test_round_half_even_is_numpys_rounding():
    x = np.concatenate([np.arange(-6.0, 6.0, 0.5), np.random.default_rng(1).normal(0, 100, 500)])
    np.testing.assert_array_equal([round_half_even(v) for v in x], np.round(x))


def _moving_truth(n, rng):
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return make_truth(n=n, omega_body=rng.normal(0, 3, (n, 3)), omega_dot_body=rng.normal(0, 10, (n, 3)),
                      specific_force_body=rng.normal(0, 50, (n, 3)), xcg=rng.uniform(1.3, 1.5, n),
                      xcg_rate=rng.uniform(-0.05, 0.0, n), quaternion=q, position_enu=rng.normal(0, 500, (n, 3)),
                      velocity_enu=rng.normal(0, 100, (n, 3)), accel_inertial=rng.normal(0, 30, (n, 3)),
                      pressure=rng.uniform(7e4, 9e4, n))


def test_compiled_imu_is_eqs_22_to_24_with_the_lever_arm_of_eq_23():
    """Bias instability, saturation and resolution on: the kernel gives what the formulas give, to round-off."""
    n = 5
    truth = _moving_truth(n, np.random.default_rng(3))
    gyro = dict(scale_factor=[0.01, -0.02, 0.005], bias_deg_per_s=[0.1, 0.0, -0.2], arw_deg_per_rt_h=0.3,
                bias_instability_deg_per_h=20.0, bias_correlation_time_s=4.0, range_deg_per_s=150.0,
                resolution_deg_per_s=0.01)
    accel = dict(scale_factor=0.01, bias_mps2=0.05, vrw_mps_per_rt_h=0.5, bias_instability_mps2=0.02,
                 range_mps2=60.0, resolution_mps2=0.005)
    imu = Imu("imu", 100.0, station=1.0, offset=(0.03, -0.02), gyro=gyro, accelerometer=accel, seed=range(n))
    imu.reset(n)
    noise = FlightNoise(list(range(n)), "imu")
    walks = [noise.normal(3) * imu.gyro.bias_instability, noise.normal(3) * imu.accelerometer.bias_instability]
    for k in range(4):
        out = imu.step(k * imu.period, {"truth": truth})["imu"]
        eta = noise.normal(12)
        expected = []
        for j, (e, x) in enumerate(((imu.gyro, truth.omega_body),
                                    (imu.accelerometer, imu_specific_force(truth, 1.0, (0.03, -0.02))))):
            phi = math.exp(-imu.period / e.bias_correlation_time)
            walks[j] = walks[j] * phi + e.bias_instability * math.sqrt(1 - phi * phi) * eta[:, 6 + 3 * j:9 + 3 * j]
            y = (1 + e.scale_factor) * x + e.bias + e.white_sigma(imu.period) * eta[:, 3 * j:3 * j + 3] + walks[j]
            y = np.clip(y, -e.range, e.range)
            expected.append(np.round(y / e.resolution) * e.resolution)
        np.testing.assert_allclose(out.angular_rate, expected[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(out.specific_force, expected[1], rtol=0, atol=1e-9)
    assert np.any(np.abs(out.angular_rate) == imu.gyro.range)  # the range is reached: saturation is exercised


def test_compiled_magnetometer_is_eq_25():
    n = 4
    truth = _moving_truth(n, np.random.default_rng(4))
    s_i = np.array([[1.05, 0.02, 0.0], [0.02, 0.98, 0.01], [0.0, 0.01, 1.03]])
    mag = Magnetometer("mag", 50.0, soft_iron=s_i, hard_iron_nT=[30, -20, 15], disturbance_nT=[5, 0, -5],
                       noise_nT=10.0, seed=range(n), **SITE)
    mag.reset(n)
    noise = FlightNoise(list(range(n)), "mag")
    out = mag.step(0.0, {"truth": truth})["mag"].field_body
    m_e = mag.earth.field_enu(truth.position_enu)
    body = np.einsum("nij,nj->ni", dcm_bi_batch(truth.quaternion), m_e) + [5, 0, -5]
    expected = np.linalg.solve(s_i, body.T).T + [30, -20, 15] + 10.0 * noise.normal(3)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-8)


def _fly_sensor(make, truths, n, **per_flight_values):
    """Outputs of a sensor over a sequence of truths, for a batch with the given per-flight parameters."""
    block = make(seed=np.arange(10, 10 + n), **per_flight_values)
    block.reset(n)
    port = next(iter(block.outputs))
    return [block.step(k / block.rate_hz, {"truth": tr})[port] for k, tr in enumerate(truths)]


@pytest.mark.parametrize("make, values, fields", [
    (lambda **kw: Imu("imu", 100.0, station=1.0, **kw),
     {"accelerometer": {"vrw_mps_per_rt_h": PerFlight.of([0.02, 0.5, 3.0]), "bias_mps2": np.full((3, 3), 0.1),
                        "range_mps2": PerFlight.of([20.0, 50.0, 80.0])},
      "gyro": {"arw_deg_per_rt_h": np.array([[0.1, 0.2, 0.3], [1, 2, 3], [0, 0, 0]])}},
     ("angular_rate", "specific_force")),
    (lambda **kw: Gps("gps", 10.0, station=0.4, **kw),
     {"horizontal_accuracy_m": np.array([1.0, 2.5, 9.0]), "vertical_accuracy_m": np.array([3.0, 5.0, 0.0]),
      "output_probability": np.array([1.0, 0.5, 0.9]), "latency_s": np.array([0.0, 0.1, 0.3])},
     ("position_enu", "velocity_enu", "valid")),
    (lambda **kw: Barometer("baro", 50.0, **kw),
     {"noise_pa": np.array([0.5, 2.0, 20.0]), "lag_s": np.array([0.0, 0.05, 0.5]),
      "resolution_pa": np.array([0.0, 1.0, 4.0]), "bias_pa": np.array([-3.0, 0.0, 7.0])},
     ("pressure", "altitude")),
    (lambda **kw: Magnetometer("mag", 50.0, **SITE, **kw),
     {"noise_nT": PerFlight.of([1.0, 10.0, 100.0]), "hard_iron_nT": np.array([[1, 2, 3], [0, 0, 0], [-5, 5, 9]]),
      "soft_iron": np.stack([np.eye(3), np.diag([1.1, 0.9, 1.0]), np.eye(3) + 0.01])},
     ("field_body",)),
])
def test_per_flight_parameters_give_each_flight_what_it_gets_alone(make, values, fields):
    """Contract C3: flight k of a batch with per-flight arrays reads exactly what flight k alone reads with its
    own values (same seed)."""
    rng = np.random.default_rng(9)
    truths = [_moving_truth(3, rng) for _ in range(6)]
    batch = _fly_sensor(make, truths, 3, **values)
    for k in range(3):
        def one(v):
            if isinstance(v, dict):
                return {key: one(x) for key, x in v.items()}
            return np.asarray(v)[k]
        alone = make(seed=[10 + k], **one(values))
        alone.reset(1)
        port = next(iter(alone.outputs))
        for j, tr in enumerate(truths):
            row = type(tr)(**{f: (getattr(tr, f)[k:k + 1] if isinstance(getattr(tr, f), np.ndarray) else getattr(tr, f))
                              for f in tr.__dataclass_fields__})
            single = alone.step(j / alone.rate_hz, {"truth": row})[port]
            for f in fields:
                np.testing.assert_array_equal(getattr(single, f)[0], getattr(batch[j], f)[k])


@pytest.mark.parametrize("value, shape, n, expected", [
    (2.0, (3,), 4, np.full((4, 3), 2.0)), ([1, 2, 3], (3,), 3, np.tile([1.0, 2, 3], (3, 1))),
    (PerFlight.of([1, 2, 3]), (3,), 3, np.repeat([[1.0], [2], [3]], 3, axis=1)),
    (np.arange(6.0).reshape(2, 3), (3,), 2, np.arange(6.0).reshape(2, 3)), ([4.0, 5.0], (), 2, np.array([4.0, 5.0]))])
def test_per_flight_broadcasts_a_parameter_to_the_batch(value, shape, n, expected):
    np.testing.assert_array_equal(per_flight(value, shape, n, "x"), expected)


@pytest.mark.parametrize("value, shape, n", [([1.0, 2.0], (3,), 4), (np.ones((3, 3)), (3,), 2), ([1, 2, 3], (), 2),
                                             (PerFlight.of([1.0, 2.0]), (3,), 3)])
def test_per_flight_refuses_a_shape_that_is_neither_shared_nor_per_flight(value, shape, n):
    with pytest.raises(ValueError, match="shape"):
        per_flight(value, shape, n, "x")
