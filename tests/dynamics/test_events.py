"""Integrator and events: every parachute trigger fires, thrust stops at burnout, lift-off is located."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gncsim.build import build_plant, load_model
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.flight.simulation import simulate

THREE_FIN = Path(__file__).resolve().parents[1] / "data" / "rockets" / "three_fin_m.yaml"


def _advance(plant, t, arrays, deltas=None):
    states, phases, aux, events = arrays
    n = plant.n
    deltas = np.zeros((n, max(plant.n_fins, 1))) if deltas is None else deltas
    return K.advance(t, states, phases, aux, events, plant.params, plant.tables, deltas, np.zeros((n, 6)),
                     np.zeros((n, 0, L.N_LOG)), np.zeros(n, dtype=np.int64), 0.0)


def _main_trigger_sweep(model, altitudes):
    """Fly the ascent once, then every main-trigger altitude as one batch from under the drogue."""
    one = build_plant(model)
    arrays = one.initial_state()
    _advance(one, 60.0, arrays)  # past apogee and the drogue opening, far above every main trigger
    assert arrays[1][0] == L.DESCENT
    n = len(altitudes)
    plant = build_plant(model, n)
    plant.params[:, L.param_index("chute1_value")] = altitudes
    batch = tuple(np.ascontiguousarray(np.repeat(a, n, axis=0)) for a in arrays)
    running = _advance(plant, float(plant.params[0, L.param_index("t_max")]), batch)
    return running, batch


@pytest.mark.slow
@pytest.mark.parametrize("path, centre", [(None, 800.0), (THREE_FIN, 457.2)], ids=["calisto", "three_fin_m"])
def test_every_main_trigger_altitude_of_a_fine_sweep_fires_and_the_flight_lands(calisto_model, path, centre):
    model = calisto_model if path is None else load_model(path)
    assert model.settings.dt_descent == 0.05
    altitudes = centre + np.linspace(-0.5, 0.5, 1001)  # 1 mm apart
    t0 = time.perf_counter()
    running, (states, phases, aux, events) = _main_trigger_sweep(model, altitudes)
    assert time.perf_counter() - t0 < 60.0
    assert running == 0
    assert np.all(phases == L.LANDED), np.unique(phases, return_counts=True)
    assert np.all(events[:, L.E_FAILURE] == 0)
    trig = events[:, L.E_CHUTE_TRIGGER0 + 1]
    assert np.all(np.isfinite(trig)) and np.all(np.isfinite(events[:, L.E_CHUTE_OPEN0 + 1]))
    # a higher trigger fires earlier on the way down
    assert np.all(np.diff(trig) <= 1e-9)


def test_a_flight_that_stops_advancing_is_ended_by_the_watchdog(calisto_model):
    """With a step limit below what the flight needs, it ends failed with its reason, not in a hang."""
    plant = build_plant(calisto_model)
    plant.params[:, L.param_index("dt_descent")] = 1e-5  # 10^8 steps to land: far over the limit
    plant.params[:, L.param_index("t_max")] = 1.0
    arrays = plant.initial_state()
    arrays[2][:, K.A_STEPS] = 4.0 * 1.0 / 1e-5 + 1e5 - 10  # ten steps short of the limit
    _advance(plant, 1.0, arrays)
    assert arrays[1][0] == L.FAILED
    assert arrays[3][0, L.E_FAILURE] == K.FAILURE_STALLED
    assert "stalled" in L.FAILURE_REASONS[K.FAILURE_STALLED]


@pytest.fixture(scope="module")
def clipped(tmp_path_factory, calisto_path):
    text = calisto_path.read_text().replace("data/", str(calisto_path.parent / "data") + "/")
    text = text.replace("motor:\n", "motor:\n  clip_time: 3.0\n", 1)
    p = tmp_path_factory.mktemp("clip") / "clipped.yaml"
    p.write_text(text)
    return load_model(p)


def test_thrust_stops_at_burnout_so_the_apogee_does_not_move_with_dt(clipped):
    """A curve cut at 3 s ends at full thrust: no RK4 stage after burnout may sample that last point."""
    apogees = []
    for dt in (0.02, 0.01, 0.005, 0.0025):
        res = simulate(build_plant(replace(clipped, settings=replace(clipped.settings, dt=dt))))
        apogees.append(res.event("apogee_altitude"))
        log = res.flight_log()
        coast = (log["phase"] == L.COAST) & (log["time_s"] > res.event("burnout_time"))
        assert np.all(log["thrust_n"][coast] == 0.0)
        # mass never goes below the dry mass, and is dry at burnout (eq. 1 integrated exactly)
        assert log["mass_kg"].min() >= clipped.rocket.mass.dry_mass - 1e-9
    # fourth-order convergence: the spread is millimetres (it was 3.9 m)
    assert max(apogees) - min(apogees) < 0.03
    assert abs(apogees[1] - apogees[3]) < 0.003


def test_lift_off_is_located_where_thrust_first_exceeds_the_weight(calisto_model):
    plant = build_plant(calisto_model)
    arrays = plant.initial_state()
    _advance(plant, 0.2, arrays)
    t_lift = arrays[2][0, K.A_LIFTOFF]
    assert 0.0 < t_lift < 0.2
    prm = plant.params[0]
    states, phases, aux, _ = plant.initial_state()
    # at the located instant the along-rail force balances: T = m g sin(elevation) (no drag at rest)
    thrust = K.thrust_at(t_lift, prm, plant.motor)
    m_lift = calisto_model.rocket.mass.wet_mass - (calisto_model.rocket.mass.wet_mass
                                                  - calisto_model.rocket.mass.dry_mass) * _impulse_fraction(plant, t_lift)
    g = prm[L.param_index("gravity")]
    sin_e = prm[L.param_index("rail_ez")]
    assert thrust == pytest.approx(m_lift * g * sin_e, rel=1e-6)


def _impulse_fraction(plant, t):
    """Fraction of the total impulse delivered by time t (trapezoid on the piecewise-linear curve)."""
    tt, ff = plant.motor.time, plant.motor.thrust
    grid = np.union1d(tt[tt < t], [t])
    return np.trapezoid(np.interp(grid, tt, ff), grid) / plant.params[0, L.param_index("impulse")]


def test_rail_exit_speed_converges_monotonically_with_dt(calisto_model):
    speeds = [simulate(build_plant(replace(calisto_model, settings=replace(calisto_model.settings, dt=dt))),
                       log=False).event("rail_exit_speed") for dt in (0.02, 0.01, 0.005, 0.0025)]
    diffs = np.abs(np.diff(speeds))
    assert np.all(diffs[1:] <= diffs[:-1] + 1e-12)
    assert diffs[-1] < 1e-6
