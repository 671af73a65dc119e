"""The recovery altimeter: triggers on the altimeter's altitude against closed forms of its lag and noise."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from gncsim.build import build_plant
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.dynamics.altimeter import normal_sample, standard_pressure_altitude
from gncsim.flight.simulation import simulate
from gncsim.gnc.sensors.barometer import pressure_altitude
from gncsim.vehicle.parachute import Altimeter, Parachute

MAIN_M = 800.0  # calisto.yaml's main trigger height, m AGL


def _with(model, altimeter, main_m=MAIN_M):
    chutes = tuple(replace(c, trigger_value=main_m) if c.trigger == "altitude" else c for c in model.rocket.parachutes)
    return replace(model, rocket=replace(model.rocket, altimeter=altimeter, parachutes=chutes))


def _fly(model, n=1, seeds=None, log=False):
    plant = build_plant(model, n)
    if seeds is not None:
        plant.params[:, L.P_ALTIMETER_SEED] = seeds
    return simulate(plant, log=log)


def _height_at(result, t, i=0):
    """True height above ground at the logged instant ``t`` and the vertical speed there."""
    log = result.flight_log(i)
    k = int(np.nonzero(log["time_s"] == t)[0][0])
    return log["altitude_agl_m"][k], log["vz_up_mps"][k]


@pytest.fixture(scope="module")
def truth(calisto_model):
    return _fly(calisto_model)


def test_conversion_is_the_barometers():
    p = np.array([101_325.0, 95_000.0, 80_000.0])
    assert np.array_equal(standard_pressure_altitude(p), pressure_altitude(p))
    assert standard_pressure_altitude(89_874.6) == pytest.approx(1000.0, abs=0.05)  # ISA table: 1000 m


def test_noise_stream_is_standard_normal_and_counter_based():
    x = np.array([normal_sample(7, k) for k in range(20_000)])
    assert abs(x.mean()) < 4 / math.sqrt(x.size)
    assert x.std() == pytest.approx(1.0, rel=0.03)
    assert abs(np.corrcoef(x[:-1], x[1:])[0, 1]) < 0.03
    assert normal_sample(7, 123) == x[123]
    assert normal_sample(8, 123) != x[123]


def test_without_noise_and_lag_the_triggers_are_the_truths_within_a_sample(calisto_model, truth):
    """1 kHz, no noise, no lag, no margin: apogee and the main within 1 ms of the truth triggers.

    The altimeter's 800 m is a pressure altitude: the true height it stands for, h*, solves
    h_p(p(z_g + h*)) − h_p(p(z_g)) = 800 on the flight's atmosphere; the truth flight triggers at h*.
    """
    plant = build_plant(calisto_model)
    atm, zg = plant.tables.atmosphere, plant.params[0, L.P_Z_GROUND]
    hp = lambda h: (standard_pressure_altitude(K.atmosphere_at(atm, zg + h)[0])  # noqa: E731
                    - standard_pressure_altitude(K.atmosphere_at(atm, zg)[0]))
    h_star = brentq(lambda h: hp(h) - MAIN_M, 500.0, 1100.0)
    ref = _fly(_with(calisto_model, None, h_star))
    r = _fly(_with(calisto_model, Altimeter(1000.0, 0.0, 0.0, 0.0, 0)))
    for name in ("chute0_trigger_time", "chute1_trigger_time"):
        assert 0.0 <= r.event(name) - ref.event(name) <= 1e-3 + 1e-9, name
    assert r.event("apogee_time") == pytest.approx(truth.event("apogee_time"), abs=1e-3)


def test_a_lag_delays_the_main_by_the_descent_over_tau(calisto_model):
    """First-order lag τ on a constant descent rate v: the lagged altitude trails by v·τ.

    Sampled at Δt, the discrete filter's lag on a ramp is Δt·e^(−Δt/τ)/(1 − e^(−Δt/τ)) (≈ τ − Δt/2);
    the main opens v·lag lower than without the lag (both read at the logged trigger instants).
    """
    rate = 1000.0
    h0, _ = (lambda r: _height_at(r, r.event("chute1_trigger_time")))(
        _fly(_with(calisto_model, Altimeter(rate, 0.0, 0.0, 0.0, 0)), log=True))
    for tau in (0.5, 2.0):
        r = _fly(_with(calisto_model, Altimeter(rate, 0.0, tau, 0.0, 0)), log=True)
        h, vz = _height_at(r, r.event("chute1_trigger_time"))
        dt = 1.0 / rate
        lag = dt * math.exp(-dt / tau) / (1.0 - math.exp(-dt / tau))
        assert h0 - h == pytest.approx(-vz * lag, rel=0.02, abs=0.1), tau


def test_noise_scatters_the_deployment_height_by_the_filtered_sigma(calisto_model):
    """σ_p of white pressure noise through the lag: σ_h = σ_p/(ρ g) · √(a/(2 − a)), a = 1 − e^(−Δt/τ).

    (The variance of the first-order filter's output for white input is a/(2 − a) of the input's.) The
    sample grid adds a uniform (v Δt)²/12. Over 300 seeded flights the spread of the true height at the
    main's trigger matches within 15 % (the estimate's own standard error is 4 %).
    """
    rate, tau, sigma_p, n = 100.0, 2.0, 200.0, 300
    model = _with(calisto_model, Altimeter(rate, sigma_p, tau, 5.0, 0))
    r = _fly(model, n, seeds=np.arange(1, n + 1), log=True)
    hs, vs = np.array([_height_at(r, r.event("chute1_trigger_time", i), i) for i in range(n)]).T
    plant = build_plant(model)
    rho = K.atmosphere_at(plant.tables.atmosphere, plant.params[0, L.P_Z_GROUND] + hs.mean())[2]
    a = 1.0 - math.exp(-1.0 / (rate * tau))
    sigma_h = sigma_p / (rho * plant.params[0, L.P_GRAVITY]) * math.sqrt(a / (2.0 - a))
    expected = math.sqrt(sigma_h**2 + (vs.mean() / rate) ** 2 / 12.0)
    assert hs.std(ddof=1) == pytest.approx(expected, rel=0.15)
    assert 0.5 < expected < 3.0  # the case is one where the noise, not the sampling, sets the spread


def test_noise_is_reproducible_per_flight_and_independent_of_the_batch(calisto_model):
    model = _with(calisto_model, Altimeter(50.0, 100.0, 0.2, 5.0, 0))
    alone = _fly(model, 1, seeds=[42])
    batch = _fly(model, 3, seeds=[7, 9, 42])
    for name in ("chute0_trigger_time", "chute1_trigger_time", "landing_time"):
        assert batch.event(name, 2) == alone.event(name)
    assert batch.event("chute1_trigger_time", 0) != batch.event("chute1_trigger_time", 2)


def test_apogee_is_declared_by_the_margin(calisto_model, truth):
    """With a margin, the drogue fires when the altitude is that far below its maximum: about √(2Δh/g) late."""
    margin = 20.0
    r = _fly(_with(calisto_model, Altimeter(1000.0, 0.0, 0.0, margin, 0)))
    late = r.event("chute0_trigger_time") - truth.event("apogee_time")
    assert late == pytest.approx(math.sqrt(2.0 * margin / 9.79), rel=0.05)
    # the apogee event stays the true one (located on a 1 ms step grid here)
    assert r.event("apogee_time") == pytest.approx(truth.event("apogee_time"), abs=1e-4)


def test_flights_with_their_own_seeds_get_their_own_noise(calisto_model):
    """A Monte Carlo sample's seed (Plant.from_model's ``seeds``) reaches its altimeter noise, reproducibly."""
    from gncsim.flight.plant import Plant

    model = _with(calisto_model, Altimeter(50.0, 100.0, 0.2, 5.0, 3))
    plant = Plant.from_model(model, 2, seeds=[11, 12])
    assert plant.params[0, L.P_ALTIMETER_SEED] != plant.params[1, L.P_ALTIMETER_SEED]
    assert plant.params[0, L.P_TURB_INTENSITY] == 0.0  # the triggers differ by the altimeter noise alone
    two = simulate(plant, log=False)
    one = simulate(Plant.from_model(model, 1, seeds=[12]), log=False)
    assert two.event("chute1_trigger_time", 1) == one.event("chute1_trigger_time")
    assert two.event("chute1_trigger_time", 0) != two.event("chute1_trigger_time", 1)
