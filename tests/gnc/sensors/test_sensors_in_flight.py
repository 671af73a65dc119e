"""rockets/calisto_sensors.yaml flown: the sensors sample at their rates, read the flight's truth, and repeat."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.flight.simulation import simulate
from gncsim.flight.truth import PlantTruth
from gncsim.gnc.blocks import Block
from gncsim.gnc.sensors.base import dcm_bi_batch
from gncsim.gnc.sensors.magnetometer import compensate
from gncsim.gnc.software import FlightSoftware

ROCKET = "rockets/calisto_sensors.yaml"


class TruthRecorder(Block):
    """Keeps the truth at every sample instant of the fastest sensor (a test probe)."""

    kind = "sensor"
    inputs = {"truth": PlantTruth}
    outputs: dict = {}
    descent_rate_hz = math.inf  # its own rate under the parachute too

    def reset(self, n):
        self.truths = {}

    def step(self, t, inputs):
        self.truths[round(t, 9)] = inputs["truth"]
        return {}


@pytest.fixture(scope="module")
def flown():
    from pathlib import Path

    loaded = load_rocket_file(Path(__file__).resolve().parents[3] / ROCKET)
    model = build_model(loaded)
    sw = build_flight_software(loaded, model)
    probe = TruthRecorder("probe", 100.0)
    sw = FlightSoftware(sw.blocks + [probe])
    result = simulate(build_plant(model), sw)
    return loaded, model, sw, probe, result


def _series(sw, block, port, field):
    rec = sw.records[block]
    return np.array([t for t, _ in rec]), np.array([getattr(m[port], field)[0] for _, m in rec])


def test_the_sensors_do_not_change_the_flight(flown, calisto_result):
    """Sensors only read the plant: the apogee is Calisto's to 1e-8 (the loop stops RK4 on the sample instants)."""
    _, _, _, _, result = flown
    assert result.summary()["apogee_m"] == pytest.approx(calisto_result.summary()["apogee_m"], rel=1e-8)


def test_every_sensor_samples_at_its_rate(flown):
    """Each sensor samples at its rate up to the parachute (the last instant before the descent); under it, the
    3-DOF descent has no attitude: the magnetometer stops, the others sample every m-th instant of their own
    grid, at 10 Hz, to landing (GPS and barometer give navigation a position at landing)."""
    from gncsim.dynamics import layout as L

    _, _, sw, probe, result = flown
    t_end = result.summary()["landing_time_s"]
    t_descent = min(t for t, truth in probe.truths.items() if truth.phase[0] >= L.DESCENT)
    assert t_descent < t_end - 100.0
    for name, rate in (("imu", 100), ("barometer", 50), ("gps", 10), ("magnetometer", 50)):
        t = np.array([s for s, _ in sw.records[name]])
        ascent, descent = t[t < t_descent], t[t >= t_descent]
        np.testing.assert_allclose(np.diff(ascent), 1.0 / rate, atol=1e-9)
        assert t_descent - 1.0 / rate - 1e-9 <= ascent[-1] < t_descent
        if name == "magnetometer":
            assert descent.size == 0
            continue
        np.testing.assert_allclose(np.diff(descent), 0.1, atol=1e-9)
        np.testing.assert_allclose(descent * 10.0, np.round(descent * 10.0), atol=1e-7)  # on the 10 Hz grid
        assert descent[-1] == pytest.approx(t_end, abs=0.1 + 1e-9)


def test_accelerometer_on_the_rail_at_ignition_reads_gravity_with_its_errors(flown):
    _, model, sw, probe, _ = flown
    imu = next(b for b in sw.blocks if b.name == "imu")
    f = sw.records["imu"][0][1]["imu"].specific_force[0]
    g = model.environment.gravity
    el = model.environment.rail.elevation
    # at t = 0 the rocket rests on the rail: the reaction to gravity, g up, in body axes
    c_bi = dcm_bi_batch(probe.truths[0.0].quaternion)[0]
    expected = (1 + imu.accelerometer.scale_factor) * (c_bi @ [0, 0, g]) + imu.accelerometer.bias
    sigma = imu.accelerometer.white_sigma(imu.period)
    assert np.all(np.abs(f - expected) < 5 * sigma)
    assert (c_bi @ [0, 0, g])[0] == pytest.approx(g * math.sin(el), rel=1e-9)


def test_barometer_altitude_follows_the_flight(flown):
    _, _, sw, probe, result = flown
    t, h = _series(sw, "barometer", "baro", "altitude")
    truth_h = np.array([probe.truths[round(s, 9)].altitude_agl[0] for s in t])
    apogee = result.summary()["apogee_m"]
    # ISA pressure altitude: geopotential, with noise, resolution and a 50 ms lag (fast climb: up to ~15 m)
    assert abs(h.max() - apogee) < 10.0
    assert np.max(np.abs(h - truth_h)) < 20.0
    assert np.median(np.abs(h - truth_h)) < 5.0


def test_gps_drops_fixes_at_its_output_probability(flown):
    _, _, sw, _, _ = flown
    _, valid = _series(sw, "gps", "fix", "valid")
    n = valid.size
    assert valid.mean() == pytest.approx(0.95, abs=4 * math.sqrt(0.95 * 0.05 / n))


def test_magnetometer_compensated_recovers_the_field_in_flight(flown):
    _, _, sw, probe, _ = flown
    mag = next(b for b in sw.blocks if b.name == "magnetometer")
    err = []
    for t, out in sw.records["magnetometer"][:500]:
        truth = probe.truths[round(t, 9)]
        err.append(compensate(out["mag"].field_body, mag.soft_iron, mag.hard_iron)[0] - mag.true_field_body(truth)[0])
    err = np.array(err)
    np.testing.assert_allclose(err.std(axis=0), np.sqrt(np.diag(mag.measurement_covariance())), rtol=0.15)


def test_a_flight_reads_the_same_noise_alone_and_in_a_batch(flown):
    loaded, model, sw, _, _ = flown
    # the same blocks as the single flight (its probe too: the sample instants of the descent are the same)
    batch_sw = FlightSoftware(build_flight_software(loaded, model, seeds=[7, 2026]).blocks + [TruthRecorder("probe", 100.0)])
    simulate(build_plant(model, 2), batch_sw, log=False)
    for name, port, field in (("imu", "imu", "specific_force"), ("gps", "fix", "position_enu"),
                              ("barometer", "baro", "pressure")):
        single = np.array([getattr(m[port], field)[0] for _, m in sw.records[name]])
        in_batch = np.array([getattr(m[port], field)[1] for _, m in batch_sw.records[name]])
        np.testing.assert_array_equal(single, in_batch)


@pytest.mark.parametrize("sensor, port", [("imu", "imu"), ("gps", "fix"), ("barometer", "baro")])
def test_the_sensors_read_the_loops_truth_block_as_they_read_a_truth_made_of_its_fields(flown, sensor, port):
    """In the loop a sensor reads the truth block in one compiled call; fed the same truth as a plain PlantTruth
    (a test's or a team's), a fresh copy of it gives every recorded sample again, bit for bit."""
    import copy
    import dataclasses

    from gncsim.flight.truth import truth_block

    _, _, sw, probe, _ = flown
    block = next(b for b in sw.blocks if b.name == sensor)
    fresh = copy.deepcopy(block)
    fresh.reset(1)
    rows = sw.records[sensor]
    assert len(rows) > 100
    for t, msgs in rows:
        truth = probe.truths[round(t, 9)]
        assert truth_block(truth) is not None
        plain = PlantTruth(**{f.name: getattr(truth, f.name) for f in dataclasses.fields(PlantTruth)})
        assert truth_block(plain) is None
        again = fresh.step(t, {"truth": plain})[port]
        for f in dataclasses.fields(again):
            np.testing.assert_array_equal(getattr(again, f.name), getattr(msgs[port], f.name),
                                          err_msg=f"{sensor}.{f.name} at t = {t}")


def test_the_navigation_monitor_reads_the_truth_block_as_it_reads_a_truth_made_of_its_fields(flown):
    import copy
    import dataclasses

    _, _, sw, probe, _ = flown
    monitor = next(b for b in sw.blocks if b.name == "navigation_error")
    fresh = copy.deepcopy(monitor)
    fresh.reset(1)
    estimates = dict(sw.records["navigation"])
    truths = dict(sw.records["plant"])
    for t, _ in sw.records["navigation_error"]:
        truth = truths[t]["truth"]
        plain = PlantTruth(**{f.name: getattr(truth, f.name) for f in dataclasses.fields(PlantTruth)})
        fresh.step(t, {"truth": plain, "estimate": estimates[t]["estimate"]})
    np.testing.assert_equal(fresh.metrics(0), monitor.metrics(0))  # (NaN where undefined, in both)
    assert math.isfinite(monitor.metrics(0)["apogee_attitude_error_deg"])
