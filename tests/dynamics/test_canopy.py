"""Canopy opening against textbook cases: Pflanz's opening shock, the steady drag of an instant step,
and the momentum the captured air takes from the rocket."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.dynamics.bookkeeping import A_APOGEE, A_NEXT_CHUTE, A_PEND_IDX, A_PEND_T
from gncsim.vehicle.parachute import Inflation, Parachute

Z0 = 2000.0  # m above sea level: a horizontal opening at constant density


def pflanz_opening_factor(n: float, ballistic: float) -> float:
    """Pflanz's force reduction factor X1 = F_max / (½ ρ v0² C_D S), gravity neglected.

    For C_D S(t) = C_D S (t/t_f)^n and A = 2 m / (ρ C_D S v0 t_f) (Knacke, Parachute Recovery Systems
    Design Manual, NWC TP 6575, 1991, sect. 5; Pflanz 1942) the speed is v0 / (1 + c τ^{n+1}) with
    c = 1 / (A (n+1)); the force peaks where c τ^{n+1} = n / (n+2) if that is inside the opening.
    """
    c = 1.0 / (ballistic * (n + 1.0))
    tau = (n / ((n + 2.0) * c)) ** (1.0 / (n + 1.0))
    if tau >= 1.0:
        return 1.0 / (1.0 + c) ** 2
    return tau**n * ((n + 2.0) / (2.0 * n + 2.0)) ** 2


def _open_horizontally(model, chute: Parachute, mass: float, v0: float, t_end: float):
    """Open ``chute`` at t = 0 on a body of ``mass`` flying East at ``v0`` without gravity or wind."""
    model = replace(model, rocket=replace(model.rocket, parachutes=(chute,)))
    plant = build_plant(model)
    plant.params[0, L.P_GRAVITY] = 0.0
    plant.params[0, L.P_WIND_U0] = 0.0
    plant.params[0, L.P_TURB_INTENSITY] = 0.0
    plant.params[0, L.P_DT_DESCENT] = 0.01
    states, phases, aux, events = plant.initial_state()
    states[0, 0:3] = (0.0, 0.0, Z0)
    states[0, 3:6] = (v0, 0.0, 0.0)
    states[0, 6:10] = (1.0, 0.0, 0.0, 0.0)
    states[0, 13] = mass
    phases[0] = L.COAST
    aux[0, A_APOGEE] = 1.0
    aux[0, A_NEXT_CHUTE] = 1.0
    aux[0, A_PEND_IDX] = 0.0
    aux[0, A_PEND_T] = 0.0
    n = 1
    K.advance(t_end, states, phases, aux, events, plant.params, plant.tables, np.zeros((n, max(plant.n_fins, 1))),
              np.zeros((n, 6)), np.zeros((n, 0, L.N_LOG)), np.zeros(n, dtype=np.int64), 0.0)
    rho = K.atmosphere_at(plant.tables.atmosphere, Z0)[2]
    return states[0], phases[0], events[0], rho


CDS, V0 = 8.0, 40.0


@pytest.mark.parametrize("n", [1.0, 2.0, 6.0])
@pytest.mark.parametrize("mass", [5.0, 30.0, 300.0])
def test_peak_opening_force_is_pflanz_s(calisto_model, n, mass):
    tf = 0.8
    chute = Parachute("main", CDS, inflation=Inflation(fill_time=tf, exponent=n))
    x, phase, ev, rho = _open_horizontally(calisto_model, chute, mass, V0, 4.0)
    assert phase == L.DESCENT and ev[L.E_CHUTE_OPEN0] == 0.0
    ballistic = 2.0 * mass / (rho * CDS * V0 * tf)
    expected = pflanz_opening_factor(n, ballistic) * 0.5 * rho * V0**2 * CDS
    assert ev[L.E_CHUTE_PEAK_FORCE0] == pytest.approx(expected, rel=2e-3)
    assert ev[L.E_CHUTE_PEAK_DECEL0] == pytest.approx(expected / mass, rel=2e-3)
    # the speed at the end of the opening is Pflanz's v0 / (1 + 1 / A(n+1)) until then: check it at 4 s
    c = 1.0 / (ballistic * (n + 1.0))
    v_tf = V0 / (1.0 + c)
    v_end = 1.0 / (1.0 / v_tf + rho * CDS * (4.0 - tf) / (2.0 * mass))
    assert x[3] == pytest.approx(v_end, rel=1e-5)


def test_a_filling_distance_is_a_filling_time_at_the_opening_airspeed(calisto_model):
    mass, d = 30.0, 32.0
    chute = Parachute("main", CDS, inflation=Inflation(fill_distance=d, exponent=1.0))
    _, _, ev, rho = _open_horizontally(calisto_model, chute, mass, V0, 3.0)
    expected = pflanz_opening_factor(1.0, 2.0 * mass / (rho * CDS * V0 * (d / V0))) * 0.5 * rho * V0**2 * CDS
    assert ev[L.E_CHUTE_PEAK_FORCE0] == pytest.approx(expected, rel=2e-3)


def test_an_instant_opening_peaks_at_the_full_drag_at_the_opening_speed(calisto_model):
    mass = 30.0
    _, _, ev, rho = _open_horizontally(calisto_model, Parachute("main", CDS), mass, V0, 1.0)
    assert ev[L.E_CHUTE_PEAK_FORCE0] == pytest.approx(0.5 * rho * V0**2 * CDS, rel=1e-9)


@pytest.mark.parametrize("radius", [0.5, 1.0, 1.5])
def test_the_captured_air_takes_its_share_of_the_momentum(calisto_model, radius):
    """With a negligible drag area the opening is an inelastic capture: v = m v0 / (m + k_a ρ (4/3) π R³)."""
    mass, ka = 10.0, 1.2
    chute = Parachute("main", 1e-7, inflation=Inflation(fill_time=0.5, exponent=1.0, added_mass_coefficient=ka,
                                                         radius=radius))
    x, _, _, rho = _open_horizontally(calisto_model, chute, mass, V0, 1.0)
    ma = ka * rho * 4.0 / 3.0 * math.pi * radius**3
    assert x[3] == pytest.approx(mass * V0 / (mass + ma), rel=1e-5)

