"""Pad alignment: TRIAD levelling and heading, and an error covariance that matches the errors it makes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.flight.truth import truth_sample
from gncsim.gnc.navigation.alignment import PadAlignment, triad
from gncsim.gnc.navigation.attitude import attitude_error, quat_from_dcm_bi_batch
from gncsim.gnc.sensors import Imu, Magnetometer
from gncsim.gnc.sensors.base import dcm_bi_batch

ROCKET = Path(__file__).resolve().parents[3] / "rockets" / "calisto_sensors.yaml"


def _random_attitudes(n, rng):
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.where(q[:, :1] < 0, -q, q)


def test_triad_recovers_any_attitude_from_exact_vectors():
    rng = np.random.default_rng(1)
    q = _random_attitudes(500, rng)
    c = dcm_bi_batch(q)
    field = np.array([2.4e4, 5.0e3, -4.2e4])
    up_b = np.einsum("nij,j->ni", c, [0.0, 0.0, 9.8])
    m_b = np.einsum("nij,j->ni", c, field)
    err = attitude_error(q, quat_from_dcm_bi_batch(triad(up_b, m_b, field)))
    assert np.max(np.linalg.norm(err, axis=1)) < 1e-12


@pytest.fixture(scope="module")
def pad():
    loaded = load_rocket_file(ROCKET)
    model = build_model(loaded)
    sw = build_flight_software(loaded, model)
    blocks = {b.name: b for b in sw.blocks}
    return model, blocks["imu"], blocks["magnetometer"]


def _align(model, imu, mag, n, **kw):
    """The alignment of ``n`` flights (seeds 0..n-1) at the plant's t = 0."""
    plant = build_plant(model, n)
    imu.seeds = np.arange(n)
    if mag is not None:
        mag.seeds = np.arange(n)
        mag.reset(n)
    imu.reset(n)
    s, ph, aux, _ = plant.initial_state()
    truth = truth_sample(plant, 0.0, s, ph, aux, np.zeros((n, plant.n_fins)))
    from gncsim.dynamics.frames import quat_from_dcm_bi
    from gncsim.flight.model import rail_attitude

    block = PadAlignment(imu=imu, magnetometer=mag, nominal_attitude=quat_from_dcm_bi(rail_attitude(model.environment.rail)), **kw)
    block.reset(n)
    sol = block.step(0.0, {"truth": truth})["alignment"]
    return block, sol, truth


def _noisy_imu(imu, bias=0.0):
    from dataclasses import replace

    out = Imu("imu", imu.rate_hz, station=imu.station, offset=imu.offset,
              gyro=replace(imu.gyro, random_walk=imu.gyro.random_walk * 300.0),
              accelerometer=replace(imu.accelerometer, bias=np.full(3, bias), random_walk=np.full(3, 0.02),
                                    scale_factor=np.zeros(3)))
    return out


def test_the_errors_are_noise_and_the_covariance_predicts_them(pad):
    """Zero bias: over 300 flights the NEES of the alignment is χ²(3) (95 % bounds of its mean), errors unbiased."""
    model, imu, mag = pad
    n = 300
    block, sol, _ = _align(model, _noisy_imu(imu), mag, n, pad_time_s=2.0, accel_bias_sigma=0.0,
                           magnetic_disturbance_sigma_nT=0.0)
    e = block.errors()
    nees = np.einsum("ni,nij,nj->n", e, np.linalg.inv(sol.attitude_covariance), e)
    lo, hi = stats.chi2.ppf([0.025, 0.975], 3 * n) / n
    assert lo < nees.mean() < hi
    # the errors scatter around zero: the mean is inside 3 standard errors on every axis
    se = np.sqrt(np.mean(np.diagonal(sol.attitude_covariance, axis1=1, axis2=2), axis=0) / n)
    assert np.all(np.abs(e.mean(axis=0)) < 3 * se)


def test_the_error_shrinks_as_one_over_root_pad_time(pad):
    model, imu, mag = pad
    rms = []
    for pad_time in (1.0, 16.0):
        block, _, _ = _align(model, _noisy_imu(imu), mag, 200, pad_time_s=pad_time, accel_bias_sigma=0.0,
                             magnetic_disturbance_sigma_nT=0.0)
        rms.append(np.sqrt(np.mean(np.sum(block.errors() ** 2, axis=1))))
    assert rms[0] / rms[1] == pytest.approx(4.0, rel=0.15)


def test_an_accelerometer_bias_tilts_the_levelling_by_bias_over_g(pad):
    """A bias b_a tilts the solution by the angle between f and f + b_a (≈ |b_a,h|/g); the prior covers it."""
    model, imu, mag = pad
    bias = 0.08
    block, sol, truth = _align(model, _noisy_imu(imu, bias=bias), mag, 4, pad_time_s=600.0, accel_bias_sigma=0.1,
                               magnetic_disturbance_sigma_nT=0.0)
    f = truth.specific_force_body
    measured = f + bias
    # the levelled vertical is the measured specific force: tilted from the true one by the angle between them
    cos = np.sum(f * measured, axis=1) / (np.linalg.norm(f, axis=1) * np.linalg.norm(measured, axis=1))
    expected = np.degrees(np.arccos(cos))
    assert expected[0] == pytest.approx(math.degrees(bias * math.sqrt(2) / model.environment.gravity), rel=0.05)
    tilt = np.array([block.metrics(i)["tilt_error_deg"] for i in range(4)])
    np.testing.assert_allclose(tilt, expected, rtol=0.01)
    assert all(block.metrics(i)["attitude_sigma_deg"] > expected[i] for i in range(4))


def test_without_a_magnetometer_the_heading_is_the_rail_s(pad):
    model, imu, _ = pad
    block, sol, _ = _align(model, _noisy_imu(imu), None, 50, pad_time_s=5.0, accel_bias_sigma=0.0,
                           heading_sigma_deg=3.0)
    # the rail attitude is the truth here: the heading error is zero but its σ is the one given
    heading = np.array([block.metrics(i)["heading_error_deg"] for i in range(50)])
    assert np.max(heading) < 0.05
    up = sol.specific_force / np.linalg.norm(sol.specific_force, axis=1, keepdims=True)
    sigma_h = np.sqrt(np.einsum("ni,nij,nj->n", up, sol.attitude_covariance, up))
    np.testing.assert_allclose(np.degrees(sigma_h), 3.0, rtol=1e-3)


def test_the_flight_noise_is_the_same_with_or_without_the_pad(pad):
    """The pad draws its own noise streams: the IMU's first flight sample is unchanged by the alignment."""
    model, imu, mag = pad
    plant = build_plant(model, 1)
    s, ph, aux, _ = plant.initial_state()
    truth = truth_sample(plant, 0.0, s, ph, aux, np.zeros((1, plant.n_fins)))
    imu.seeds = np.array([7])
    imu.reset(1)
    first = imu.step(0.0, {"truth": truth})["imu"].specific_force
    imu.reset(1)
    PadAlignment(imu=imu, magnetometer=None, nominal_attitude=truth.quaternion[0]).align(truth)
    again = imu.step(0.0, {"truth": truth})["imu"].specific_force
    np.testing.assert_array_equal(first, again)
