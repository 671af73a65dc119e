"""Magnetometer: the World Magnetic Model field at the site (pygeomag), eq. (25) and its compensation (26)."""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest
from pygeomag import GeoMag

from gncsim.gnc.sensors.magnetometer import (Magnetometer, WorldMagneticField, check_magnetic_model, compensate,
                                             decimal_year, magnetic_model_for)
from truth_factory import make_truth

# rockets/calisto.yaml's site and date
LAT, LON, ELEV = 32.990254, -106.974998, 1400.0
DATE = dt.datetime(2019, 6, 20, 12, tzinfo=dt.timezone.utc)
S_I = np.array([[1.05, 0.02, 0.00], [0.02, 0.98, 0.01], [0.00, 0.01, 1.03]])  # the paper's, after eq. (26)
B_HI = np.array([30.0, -20.0, 15.0])


def _reference_enu(height_m):
    """pygeomag's North-East-Down field turned into ENU (the independent reference)."""
    r = GeoMag(coefficients_file="wmm/WMM_2015v2.COF").calculate(glat=LAT, glon=LON, alt=height_m / 1000.0,
                                                                  time=2019 + (170.5 / 365.0))
    return np.array([r.y, r.x, -r.z])


def test_decimal_year_and_model_choice():
    assert decimal_year(DATE) == pytest.approx(2019 + 170.5 / 365.0, abs=1e-12)
    assert magnetic_model_for(DATE) == "WMM_2015v2.COF"
    assert magnetic_model_for(dt.datetime(2026, 12, 16)) == "WMM_2025.COF"


@pytest.mark.parametrize("up", [0.0, 3000.0])
def test_field_at_the_calisto_site_equals_pygeomag_within_1_nt(up):
    mag = Magnetometer("mag", 50.0, latitude=LAT, longitude=LON, elevation=ELEV, date=DATE)
    mag.reset(1)
    m = mag.step(0.0, {"truth": make_truth(position_enu=[0.0, 0.0, ELEV + up])})["mag"].field_body[0]
    ref = _reference_enu(ELEV + up)
    assert np.max(np.abs(m - ref)) < 1.0
    assert 40_000 < np.linalg.norm(ref) < 55_000 and ref[2] < 0  # northern hemisphere: the field dips down


def test_the_field_is_rotated_into_the_body():
    """Body x out of the nose pointing up (rocket on a vertical rail): body x reads the Up component."""
    mag = Magnetometer("mag", 50.0, latitude=LAT, longitude=LON, elevation=ELEV, date=DATE)
    mag.reset(1)
    # q_IB rotating ENU by -90° about East: body x = Up, body y = North, body z = -East... checked by C_BI itself
    q = np.array([math.cos(-math.pi / 4), math.sin(-math.pi / 4), 0.0, 0.0])  # about x (East) by -90°
    m = mag.step(0.0, {"truth": make_truth(position_enu=[0, 0, ELEV], quaternion=q)})["mag"].field_body[0]
    e, n, u = _reference_enu(ELEV)
    # C_BI for a rotation of the frame by θ about x: (x, y cosθ + z sinθ, −y sinθ + z cosθ) with θ = −90°
    np.testing.assert_allclose(m, [e, -u, n], atol=1.0)


def test_eq_26_recovers_the_field_to_the_noise_level():
    n = 4000
    sigma = 10.0
    mag = Magnetometer("mag", 50.0, latitude=LAT, longitude=LON, elevation=ELEV, date=DATE, soft_iron=S_I,
                       hard_iron_nT=B_HI, noise_nT=sigma, seed=np.arange(n))
    mag.reset(n)
    truth = make_truth(n=n, position_enu=[0.0, 0.0, ELEV])
    raw = mag.step(0.0, {"truth": truth})["mag"].field_body
    true = mag.true_field_body(truth)
    assert np.min(np.linalg.norm(raw - true, axis=1)) > 20.0  # the raw field is distorted well beyond the noise
    err = compensate(raw, S_I, B_HI) - true
    # eq. (26) leaves S_I·m_i: zero mean, covariance S_I σ² S_Iᵀ (= the sensor's R)
    assert np.all(np.abs(err.mean(axis=0)) < 4 * sigma * 1.1 / math.sqrt(n))
    np.testing.assert_allclose(np.cov(err.T), mag.measurement_covariance(), rtol=0.1, atol=5.0)
    np.testing.assert_allclose(np.sqrt(np.diag(mag.measurement_covariance())), sigma * np.linalg.norm(S_I, axis=1))


def test_observation_matrix_predicts_the_change_of_a_small_rotation():
    mag = Magnetometer("mag", 50.0, latitude=LAT, longitude=LON, elevation=ELEV, date=DATE)
    m_hat = mag.earth.at_enu(0, 0, 0)
    dtheta = np.array([1e-4, -2e-4, 3e-4])
    # C_BI = (I − [δθ×]) Ĉ_BI with Ĉ = I
    skew = np.array([[0, -dtheta[2], dtheta[1]], [dtheta[2], 0, -dtheta[0]], [-dtheta[1], dtheta[0], 0]])
    m_true = (np.eye(3) - skew) @ m_hat
    h = mag.observation_matrix(m_hat)[0]
    np.testing.assert_allclose(m_hat + h[:, 6:9] @ dtheta, m_true, atol=1e-9)


@pytest.mark.parametrize("site, message", [
    ((LAT, LON, ELEV, dt.datetime(2009, 12, 31)), "outside the World Magnetic Model"),
    ((LAT, LON, ELEV, dt.datetime(2030, 1, 1)), "outside the World Magnetic Model"),
    ((LAT, LON, ELEV, None), "needs the launch date"),
    ((LAT, LON, -2000.0, DATE), "elevation"),
])
def test_sites_and_dates_outside_the_model_are_refused(site, message):
    with pytest.raises(ValueError, match=message):
        check_magnetic_model(*site)


@pytest.mark.parametrize("soft_iron", [np.zeros((3, 3)), [[1, 2, 3], [2, 4, 6], [0, 0, 1]], np.eye(2)])
def test_singular_soft_iron_is_refused(soft_iron):
    with pytest.raises(ValueError, match="soft_iron|soft-iron"):
        Magnetometer("mag", 50.0, latitude=LAT, longitude=LON, elevation=ELEV, date=DATE, soft_iron=soft_iron)


def test_the_held_field_stays_within_1_nt_of_the_exact_one():
    wmm = WorldMagneticField(LAT, LON, ELEV, DATE)
    pts = np.array([[e, n, ELEV + u] for e in (-260.0, 13.0, 777.0) for n in (0.0, 1234.0) for u in (24.0, 2987.0)])
    held = wmm.field_enu(pts)
    exact = np.array([wmm.at_enu(p[0], p[1], p[2] - ELEV) for p in pts])
    assert np.max(np.abs(held - exact)) < 1.0
