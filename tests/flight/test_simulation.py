"""The flight loop with flight software: the parachute rules, and a flight's result whatever its batch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.dynamics import layout as L
from gncsim.flight.parameters import apply_values
from gncsim.flight.simulation import simulate
from gncsim.flight.truth import PlantTruth
from gncsim.gnc.blocks import Block, Schedule
from gncsim.gnc.messages import NavEstimate
from gncsim.gnc.software import FlightSoftware, descent_rate

from tests.conftest import ROCKETS


@pytest.fixture(scope="module")
def sensors_rocket():
    loaded = load_rocket_file(ROCKETS / "calisto_sensors.yaml")
    return loaded, build_model(loaded)


@pytest.fixture(scope="module")
def truth_navigation_rocket(sensors_rocket):
    """The sensor rocket with truth navigation, which stops at the parachute (an EKF keeps navigating to landing)."""
    loaded, model = sensors_rocket
    nav = loaded.config.navigation.model_copy(update={"type": "truth", "rate_hz": 100.0})
    loaded = dataclasses.replace(loaded, config=loaded.config.model_copy(update={"navigation": nav}))
    return loaded, model


def _two_masses(model):
    plant = build_plant(model, 2)
    assert apply_values(plant.params[1], {"wet_mass": 19.8}, model) == ""
    return plant


def test_a_flight_of_a_batch_flies_as_it_flies_alone(truth_navigation_rocket):
    """Without records each flight leaves the loop at its own parachute: the other flight's later descent does
    not change its trajectory, to the last bit."""
    loaded, model = truth_navigation_rocket
    assert not build_flight_software(loaded, model).runs_under_parachute()
    plant = _two_masses(model)
    sw = build_flight_software(loaded, model, seeds=[3, 4])
    sw.record = False
    batch = simulate(plant, sw, log=False)
    apogee = [batch.summary(k)["apogee_time_s"] for k in range(2)]
    assert abs(apogee[1] - apogee[0]) > 0.05  # the two flights reach their parachutes at different instants
    for k, seed in enumerate((3, 4)):
        sw = build_flight_software(loaded, model, seeds=[seed])
        sw.record = False
        alone = simulate(plant.select([k]), sw, log=False)
        np.testing.assert_array_equal(alone.states[0], batch.states[k])
        np.testing.assert_array_equal(alone.events[0], batch.events[k])


def test_the_gps_and_barometer_give_a_position_at_landing(sensors_rocket):
    """With records (as ``gncsim fly`` flies), GPS and barometer sample to landing; the last fix is where the
    rocket lands, within its accuracy, and the barometer reads the pad height (within noise and the ISA)."""
    loaded, model = sensors_rocket
    sw = build_flight_software(loaded, model)
    result = simulate(build_plant(model), sw, log=False)
    s = result.summary()
    t_fix, fix = sw.records["gps"][-1]
    assert t_fix == pytest.approx(s["landing_time_s"], abs=0.1 + 1e-9)
    valid = [out["fix"] for _, out in sw.records["gps"][-40:] if out["fix"].valid[0]]
    assert len(valid) > 30
    east, north = np.median([f.position_enu[0, :2] for f in valid], axis=0)
    assert math.hypot(east - s["landing_east_m"], north - s["landing_north_m"]) < 5.0  # σ_h = 2.5 m
    _, baro = sw.records["barometer"][-1]
    assert abs(baro["baro"].altitude[0]) < 5.0
    plant_t = [t for t, _ in sw.records["plant"]]
    assert plant_t == sorted(set(plant_t)) and plant_t[-1] == pytest.approx(t_fix, abs=0.02)


class DescentNavigation(Block):
    """A navigation probe that runs under the parachute at 5 Hz."""

    kind = "navigation"
    inputs = {"truth": PlantTruth}
    outputs = {"estimate": NavEstimate}
    descent_rate_hz = 5.0

    def reset(self, n):
        self.times = []

    def step(self, t, inputs):
        self.times.append(t)
        return {"estimate": NavEstimate(t, inputs["truth"].state.copy())}


def test_a_navigation_block_that_runs_under_the_parachute_keeps_the_loop_to_landing(sensors_rocket):
    _, model = sensors_rocket
    nav = DescentNavigation("navigation", 100.0)
    sw = FlightSoftware([nav], record=False)
    assert sw.runs_under_parachute()
    result = simulate(build_plant(model), sw, log=False)
    t = np.array(nav.times)
    landing = result.summary()["landing_time_s"]
    assert t[-1] == pytest.approx(landing, abs=0.2 + 1e-9)
    gaps = np.diff(t)
    assert np.allclose(gaps[:100], 0.01) and np.allclose(gaps[-100:], 0.2)  # its own rate, then its descent rate


def test_descent_rates_by_kind():
    from gncsim.gnc.blocks import IdealFinActuator, TruthNavigation
    from gncsim.gnc.sensors import Barometer, Gps, Imu

    for sensor in (Imu(station=1.0), Gps(), Barometer()):
        assert descent_rate(sensor) == 10.0
    assert descent_rate(TruthNavigation()) == 0.0
    assert descent_rate(DescentNavigation("nav", 100.0)) == 5.0
    assert descent_rate(IdealFinActuator(n_fins=4)) == 0.0  # nothing acts under a parachute
    assert not FlightSoftware([TruthNavigation(), Gps()]).runs_under_parachute()


@pytest.mark.parametrize("rate, count, thin, expected", [
    (100.0, 7, 10.0, [0.1, 0.2, 0.3]), (100.0, 10, 10.0, [0.1, 0.2]), (50.0, 3, None, [0.06, 0.08]),
    (50.0, 3, 50.0, [0.06, 0.08]), (10.0, 1, 3.0, [0.3, 0.6])])
def test_a_thinned_schedule_keeps_the_grid_of_its_rate(rate, count, thin, expected):
    s = Schedule(rate)
    for _ in range(count):
        s.advance(s.next_time)
    s.thin(thin)
    got = []
    for _ in range(len(expected)):
        got.append(s.next_time)
        s.advance(s.next_time)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)


def test_a_stopped_schedule_is_never_due():
    s = Schedule(100.0)
    s.thin(0.0)
    assert s.next_time == math.inf and not s.is_due(1e9)
    s.advance(5.0)
    assert s.next_time == math.inf


def test_truth_fields_are_read_only_views(sensors_rocket):
    _, model = sensors_rocket
    from gncsim.flight.truth import truth_sample

    plant = build_plant(model)
    states, phases, aux, _ = plant.initial_state()
    truth = truth_sample(plant, 0.0, states, phases, aux, np.zeros((1, plant.n_fins)))
    with pytest.raises(ValueError, match="read-only"):
        truth.pressure[0] = 0.0
    truth.state[0, 0] = 123.0  # the state is the truth's own copy
    assert states[0, 0] != 123.0
    assert truth.phase[0] == L.RAIL or truth.phase[0] == L.PRELAUNCH
