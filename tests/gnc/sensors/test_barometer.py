"""Barometer: pressure altitude against the atmosphere, lag, noise, quantisation, R."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.environment.atmosphere import EARTH_RADIUS, isa
from gncsim.gnc.sensors.barometer import Barometer, pressure_altitude
from truth_factory import make_truth

ELEV = 1400.0


def test_pressure_altitude_inverts_the_standard_troposphere():
    z = np.array([0.0, 1400.0, 5000.0, 10_000.0])
    h_geopotential = EARTH_RADIUS * z / (EARTH_RADIUS + z)
    np.testing.assert_allclose(pressure_altitude(isa(z).pressure), h_geopotential, atol=1e-6)


def test_altitude_above_the_pad_in_the_standard_atmosphere():
    """Noise-free: the height above the pad differs from the truth only by the geopotential correction."""
    baro = Barometer("baro", 50.0, reference_samples=5)
    baro.reset(1)
    for k in range(5):
        out = baro.step(k * 0.02, {"truth": make_truth(pressure=isa(ELEV).pressure)})["baro"]
        assert out.altitude[0] == pytest.approx(0.0, abs=1e-9)
    for agl in (10.0, 500.0, 3000.0, 8000.0):
        z = ELEV + agl
        out = baro.step(1.0, {"truth": make_truth(pressure=isa(z).pressure)})["baro"]
        geo = EARTH_RADIUS * z / (EARTH_RADIUS + z) - EARTH_RADIUS * ELEV / (EARTH_RADIUS + ELEV)
        assert out.altitude[0] == pytest.approx(geo, abs=1e-6)
        assert abs(out.altitude[0] - agl) < 1.2 * z * z / EARTH_RADIUS  # within the geopotential difference


def test_lag_is_first_order_with_its_time_constant():
    tau, rate = 0.2, 50.0
    baro = Barometer("baro", rate, lag_s=tau, reference_samples=1)
    baro.reset(1)
    p0, p1 = 90_000.0, 85_000.0
    baro.step(0.0, {"truth": make_truth(pressure=p0)})
    for k in range(1, 26):
        p = baro.step(k / rate, {"truth": make_truth(pressure=p1)})["baro"].pressure[0]
        assert p == pytest.approx(p1 + (p0 - p1) * math.exp(-k / rate / tau), rel=1e-12)


def test_noise_bias_and_quantisation():
    n = 5000
    baro = Barometer("baro", 50.0, noise_pa=3.0, bias_pa=12.0, resolution_pa=2.0, seed=np.arange(n))
    baro.reset(n)
    p = baro.step(0.0, {"truth": make_truth(n=n, pressure=86_000.0)})["baro"].pressure
    np.testing.assert_allclose(p / 2.0, np.round(p / 2.0), atol=1e-9)
    assert p.mean() == pytest.approx(86_012.0, abs=4 * 3.0 / math.sqrt(n) + 0.1)
    assert p.std() == pytest.approx(math.sqrt(9.0 + 4.0 / 12.0), rel=0.05)


def test_r_is_the_altitude_variance():
    n = 5000
    baro = Barometer("baro", 50.0, noise_pa=5.0, reference_samples=1, seed=np.arange(n))
    baro.reset(n)
    baro.step(0.0, {"truth": make_truth(n=n, pressure=isa(ELEV).pressure)})
    p = isa(ELEV + 2000.0).pressure
    h = baro.step(0.02, {"truth": make_truth(n=n, pressure=p)})["baro"].altitude
    # the altitude carries the noise of this sample and of the one-sample reference
    expected = 2 * baro.measurement_covariance(np.full(1, p))[0, 0, 0]
    assert h.var() == pytest.approx(expected, rel=0.15)
    assert baro.observation_matrix()[0].tolist() == [0, 0, 1] + [0] * 12


@pytest.mark.parametrize("kw", [{"noise_pa": -1.0}, {"resolution_pa": -1.0}, {"lag_s": -0.1}, {"reference_samples": 0}])
def test_bad_parameters_are_refused(kw):
    with pytest.raises(ValueError):
        Barometer("baro", 50.0, **kw)
