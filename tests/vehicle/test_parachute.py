"""Parachutes from the rocket file: the inflation block reaches the model and the packed row."""

from __future__ import annotations

import math

import pytest

from gncsim.build import build_plant, load_model
from gncsim.dynamics import layout as L
from gncsim.flight.simulation import simulate
from gncsim.vehicle.parachute import HEMISPHERICAL_CD, Inflation


def _with_main_inflation(write_rocket, rocket_text, inflation: str):
    return load_model(write_rocket(rocket_text.replace("    cd_area: 10.0\n", f"    cd_area: 10.0\n    inflation: {inflation}\n")))


def test_the_inflation_block_reaches_the_packed_row(write_rocket, rocket_text):
    model = _with_main_inflation(write_rocket, rocket_text, "{distance: 20, exponent: 2, added_mass_coefficient: 0.8}")
    main = model.rocket.parachutes[1]
    radius = math.sqrt(10.0 / (HEMISPHERICAL_CD * math.pi))
    assert main.inflation == Inflation(0.0, 20.0, 2.0, 0.8, pytest.approx(radius))
    row = build_plant(model).params[0]
    base = L.P_INFLATION0 + L.INFLATION_STRIDE * 1
    assert tuple(row[base:base + 4]) == pytest.approx((0.0, 20.0, 2.0, 0.8 * 4.0 / 3.0 * math.pi * radius**3))
    # the drogue opens as a step: no filling, no added air
    assert tuple(row[L.P_INFLATION0:L.P_INFLATION0 + 4]) == (0.0, 0.0, 1.0, 0.0)


def test_a_gradual_opening_lowers_the_main_s_peak_load_and_keeps_the_descent_rate(write_rocket, rocket_text,
                                                                                     calisto_result):
    """Pflanz: a filling time much longer than the deceleration time (A ≪ 1) divides the opening load.

    Under the steady canopy the descent rate √(2 m g / (ρ C_D S)) does not depend on how it opened.
    """
    step = calisto_result.summary()["parachutes"][1]
    model = _with_main_inflation(write_rocket, rocket_text, "{time: 1.0, added_mass_coefficient: 0}")
    result = simulate(build_plant(model))
    gradual = result.summary()["parachutes"][1]
    assert gradual["peak_opening_force_n"] < 0.5 * step["peak_opening_force_n"]
    # the deceleration is the riser force over the burnt-out rocket's mass
    assert gradual["peak_opening_deceleration_mps2"] == pytest.approx(
        gradual["peak_opening_force_n"] / result.plant.params[0, L.P_M_DRY], rel=1e-6)
    assert result.summary()["landing_vertical_speed_mps"] == pytest.approx(
        calisto_result.summary()["landing_vertical_speed_mps"], rel=1e-3)
