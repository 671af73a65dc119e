"""Gravity against published WGS 84 values, and the Coriolis deflection of a dropped body."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gncsim.build import build_plant, load_model
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.dynamics.bookkeeping import A_APOGEE, A_NEXT_CHUTE, A_PEND_IDX, A_PEND_T
from gncsim.environment.gravity import WGS84_OMEGA, earth_rate_enu, somigliana, wgs84_gravity
from gncsim.vehicle.parachute import Parachute


@pytest.mark.parametrize("latitude, published", [
    (0.0, 9.7803253359),    # γ_e, NIMA TR8350.2 Table 3.4
    (90.0, 9.8321849378),   # γ_p
    (-90.0, 9.8321849378),
])
def test_somigliana_gives_the_published_normal_gravity(latitude, published):
    assert somigliana(latitude) == pytest.approx(published, abs=1e-9)


def test_somigliana_s_formula_gives_grs80_s_published_gravity_at_45_degrees():
    """GRS 80 (Moritz, Bulletin Géodésique 1980): γ_e 9.7803267715, k 0.001931851353, e² 0.00669438002290
    give the published γ(45°) = 9.806199203 m/s²."""
    assert somigliana(45.0, 9.7803267715, 0.001931851353, 0.00669438002290) == pytest.approx(9.806199203, abs=2e-9)


def test_the_free_air_gradient_is_the_textbook_minus_3_086e_minus_6_per_metre():
    """The normal free-air gradient at 45°, −0.3086 mGal/m (Heiskanen & Moritz, Physical Geodesy, eq. 2-124)."""
    g = wgs84_gravity(45.0)
    assert (g.at(1.0) - g.at(-1.0)) / 2.0 == pytest.approx(-3.086e-6, abs=2e-9)
    # second order: 30 km up, TR8350.2 eq. (4-3) against the inverse square with the gradient's own scale
    assert g.at(30_000.0) == pytest.approx(g.g0 * (1 - g.k1 * 3e4 + 3 * (3e4 / 6378137.0) ** 2))


def test_calisto_s_pad_gravity_is_the_value_its_reference_run_used(calisto_model):
    """rockets/calisto.yaml's 9.79133 m/s² is RocketPy's WGS 84 gravity at 32.99° N, 1400 m."""
    site = calisto_model.environment.site
    assert wgs84_gravity(site.latitude).at(1400.0) == pytest.approx(9.79133, abs=2e-5)


def test_wgs84_gravity_reaches_the_kernel_and_lowers_a_high_apogee(write_rocket, rocket_text, calisto_result):
    text = rocket_text.replace("  gravity: 9.79133\n", "  gravity: {model: wgs84}\n")
    result = _fly(load_model(write_rocket(text)))
    # g falls 0.1 % over Calisto's 3.3 km against the constant pad value; apogee rises by about that share
    dz = result.event("apogee_altitude") - calisto_result.event("apogee_altitude")
    assert 0.5 < dz < 3.0


def _fly(model):
    from gncsim.flight.simulation import simulate

    return simulate(build_plant(model))


def test_a_body_dropped_in_vacuum_lands_east_by_the_coriolis_deflection(calisto_model):
    """Drop from H with no drag: x_east = (1/3) ω g cos φ t³, t = √(2H/g) (first order in ω; Goldstein,
    Classical Mechanics, sect. 4.10)."""
    lat, height = 40.0, 2000.0
    env = replace(calisto_model.environment, earth_rate=earth_rate_enu(lat), gravity_k1=0.0, gravity_k2=0.0)
    model = replace(calisto_model, environment=env,
                    rocket=replace(calisto_model.rocket, parachutes=(Parachute("none", 1e-12),)))
    plant = build_plant(model)
    plant.params[0, L.P_WIND_U0] = 0.0
    plant.params[0, L.P_TURB_INTENSITY] = 0.0
    plant.params[0, L.P_DT_DESCENT] = 0.01
    states, phases, aux, events = plant.initial_state()
    z0 = plant.params[0, L.P_Z_GROUND]
    states[0, 0:3] = (0.0, 0.0, z0 + height)
    states[0, 3:6] = 0.0
    states[0, 6:10] = (1.0, 0.0, 0.0, 0.0)
    phases[0] = L.COAST
    aux[0, A_APOGEE] = 1.0
    aux[0, A_NEXT_CHUTE] = 1.0
    aux[0, A_PEND_IDX] = 0.0
    aux[0, A_PEND_T] = 0.0
    K.advance(100.0, states, phases, aux, events, plant.params, plant.tables, np.zeros((1, max(plant.n_fins, 1))),
              np.zeros((1, 6)), np.zeros((1, 0, L.N_LOG)), np.zeros(1, dtype=np.int64), 0.0)
    g = plant.params[0, L.P_GRAVITY]
    t = math.sqrt(2.0 * height / g)
    assert events[0, L.E_LANDING_TIME] == pytest.approx(t, rel=1e-6)
    east = WGS84_OMEGA * g * math.cos(math.radians(lat)) * t**3 / 3.0
    assert events[0, L.E_LANDING_X] == pytest.approx(east, rel=1e-3)
    # second order in ω, southward: the centrifugal term −Ω×(Ω×r) over the fall and the Coriolis
    # term of the eastward drift, y = −ω² sin φ cos φ (5/12 H t² + g t⁴ / 6)
    s, c = math.sin(math.radians(lat)), math.cos(math.radians(lat))
    south = -WGS84_OMEGA**2 * s * c * (5.0 / 12.0 * height * t**2 + g * t**4 / 6.0)
    assert events[0, L.E_LANDING_Y] == pytest.approx(south, rel=1e-2)
