"""Monte Carlo runs with flight software: dispersed sensor fields per flight, seeded noise, block metrics."""

from __future__ import annotations

import math

import numpy as np
import pyarrow.parquet as pq
import pytest

from gncsim.build import build_model
from gncsim.config.loader import load_rocket_file
from gncsim.dispersion.parameters import resolve_parameter
from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.software import (SOFTWARE_PARAMETERS, batch_flight_software, check_sample, sensor_seeds,
                                        software_parameter_table_markdown)
from gncsim.dispersion.study import load_study, make_study
from gncsim.errors import GncsimInputError

from dispersion_helpers import ROOT

SENSORS = ROOT / "rockets" / "calisto_sensors.yaml"
TABS = ROOT / "rockets" / "fin_tabs_114in.yaml"


@pytest.fixture(scope="module")
def sensors_rocket():
    loaded = load_rocket_file(SENSORS)
    return loaded, build_model(loaded)


@pytest.mark.parametrize("name, canonical, path, nominal, scale", [
    ("gps_horizontal_accuracy", "gps_horizontal_accuracy", ("sensors", "gps", "horizontal_accuracy_m"), 2.5, False),
    ("sensors.gps.horizontal_accuracy_m", "sensors.gps.horizontal_accuracy_m",
     ("sensors", "gps", "horizontal_accuracy_m"), 2.5, False),
    ("gps_output_probability", "gps_output_probability", ("sensors", "gps", "output_probability"), 0.95, False),
    ("gps_vertical_accuracy", "gps_vertical_accuracy", ("sensors", "gps", "vertical_accuracy_m"), 5.0, False),
    ("accelerometer_noise_scale", "accelerometer_noise_scale",
     ("sensors", "imu", "accelerometer", "vrw_mps_per_rt_h"), 1.0, True),
    ("sensors.imu.accelerometer.vrw_mps_per_rt_h[1]", "sensors.imu.accelerometer.vrw_mps_per_rt_h[1]",
     ("sensors", "imu", "accelerometer", "vrw_mps_per_rt_h", 1), 0.039, False),
    ("sensors.magnetometer.soft_iron[0][1]", "sensors.magnetometer.soft_iron[0][1]",
     ("sensors", "magnetometer", "soft_iron", 0, 1), 0.02, False),
])
def test_flight_software_fields_resolve_by_short_name_or_path(sensors_rocket, name, canonical, path, nominal, scale):
    loaded, model = sensors_rocket
    p = resolve_parameter(name, loaded, model)
    assert (p.name, p.kind, p.path, p.nominal, p.scale) == (canonical, "software", path, nominal, scale)


@pytest.mark.parametrize("rocket, name, message", [
    (SENSORS, "sensors.imu.rate_hz", "shapes the flight-software loop"),
    (SENSORS, "sensors.gps.station", "shapes the flight-software loop"),
    (SENSORS, "sensors.imu.offset[0]", "shapes the flight-software loop"),
    (SENSORS, "sensors.seed", "shapes the flight-software loop"),
    (SENSORS, "sensors.gps.nope_m", "not a field of the rocket file's flight software"),
    (SENSORS, "sensors.imu.accelerometer.vrw_mps_per_rt_h", "is a list: disperse one element"),
    (ROOT / "rockets" / "calisto.yaml", "gps_horizontal_accuracy", "not set in this rocket file"),
    (ROOT / "rockets" / "calisto.yaml", "accelerometer_noise_scale", "has no sensors.imu.accelerometer"),
    (TABS, "actuators[0].fin_set", "shapes the flight-software loop"),
    (TABS, "controller.loops[0].signal", "shapes the flight-software loop"),
    (TABS, "actuators[3].time_constant", "not set in this rocket file"),
])
def test_bad_flight_software_dispersions_are_refused(rocket, name, message):
    loaded = load_rocket_file(rocket)
    with pytest.raises(GncsimInputError, match=message):
        resolve_parameter(name, loaded, build_model(loaded))


def test_a_bad_path_in_a_monte_carlo_file_exits_2_with_its_line(tmp_path):
    from typer.testing import CliRunner

    from gncsim.cli import app

    mc = tmp_path / "mc.yaml"
    mc.write_text(f"rocket: {SENSORS}\ndispersions:\n  parameters:\n    k_ca: {{gaussian: 0.1}}\n"
                  "    sensors.gps.rate_hz: {gaussian: 1}\n")
    res = CliRunner().invoke(app, ["montecarlo", str(mc), "--n", "2", "--out", str(tmp_path / "out")])
    assert res.exit_code == 2
    assert f"{mc}:5: dispersions.parameters.sensors.gps.rate_hz:" in res.output
    assert "Traceback" not in res.output and not (tmp_path / "out").exists()


@pytest.mark.parametrize("values, message", [
    ({(("sensors", "gps", "output_probability"), False): 1.2}, r"sensors\.gps\.output_probability: .*less than or equal to 1"),
    ({(("sensors", "barometer", "noise_pa"), False): -1.0}, r"sensors\.barometer\.noise_pa"),
    ({(("sensors", "imu", "accelerometer", "vrw_mps_per_rt_h"), True): -2.0},
     r"sensors\.imu\.accelerometer\.vrw_mps_per_rt_h\[0\]: .*greater than or equal to 0"),
    ({(("sensors", "magnetometer", "soft_iron", 0, 0), False): 0.0, (("sensors", "magnetometer", "soft_iron", 0, 1),
                                                                    False): 0.0}, "singular"),
])
def test_a_sample_the_schema_refuses_is_named(sensors_rocket, values, message):
    loaded, _ = sensors_rocket
    import re

    assert re.search(message, check_sample(loaded.config, values))
    assert check_sample(loaded.config, {(("sensors", "gps", "output_probability"), False): 0.7}) == ""


def test_the_blocks_receive_each_flights_values(sensors_rocket):
    """Contract C3: the sampled values arrive in the blocks as per-flight arrays."""
    loaded, model = sensors_rocket
    study = make_study(loaded, {"gps_horizontal_accuracy": {"uniform": [1.0, 4.0]},
                                "accelerometer_noise_scale": {"uniform": [0.5, 2.0]},
                                "sensors.barometer.noise_pa": {"uniform": [1.0, 3.0]}}, model=model)
    values = np.array([[1.5, 0.5, 1.0], [3.0, 2.0, 2.5], [2.0, 1.0, 3.0]])
    sw = batch_flight_software(study, model, values, [11, 12, 13])
    blocks = {b.name: b for b in sw.blocks}
    np.testing.assert_array_equal(blocks["gps"].sigma_position, [[1.5, 1.5, 5.0], [3.0, 3.0, 5.0], [2.0, 2.0, 5.0]])
    vrw = np.array([0.033, 0.039, 0.039]) / 60.0
    np.testing.assert_allclose(blocks["imu"].accelerometer.random_walk, np.outer([0.5, 2.0, 1.0], vrw), rtol=1e-15)
    np.testing.assert_array_equal(blocks["barometer"].noise_pa, [1.0, 2.5, 3.0])
    assert sw.record is False
    seeds = sensor_seeds([11, 12, 13], loaded.config.sensors.seed)
    assert len(set(seeds)) == 3 and seeds == sensor_seeds([11, 12, 13], 2026)
    assert seeds != sensor_seeds([11, 12, 13], 7)  # the file's sensors.seed enters every flight's seed
    np.testing.assert_array_equal(blocks["imu"].seeds, seeds)


def test_monte_carlo_with_sensors_is_bit_identical_across_worker_counts(tmp_path):
    """With a navigation that stops under the parachute (truth navigation), any batch size gives the same flights."""
    text = SENSORS.read_text().replace("navigation: {type: ekf}", "navigation: {type: truth, rate_hz: 100}")
    (tmp_path / "truth_nav.yaml").write_text(text.replace("data/", str(ROOT / "rockets" / "data") + "/"))
    loaded = load_rocket_file(tmp_path / "truth_nav.yaml")
    model = build_model(loaded)
    study = make_study(loaded, {"wet_mass": {"gaussian": 0.3}, "gps_horizontal_accuracy": {"uniform": [1.0, 4.0]},
                                "accelerometer_noise_scale": {"uniform": [0.5, 2.0]}}, model=model)
    one = run_montecarlo(study, 6, seed=21, out=tmp_path / "one", workers=1, progress=False)
    two = run_montecarlo(study, 6, seed=21, out=tmp_path / "two", workers=2, batch_size=2, progress=False)
    a = pq.read_table(one.results_path).sort_by("sample")
    b = pq.read_table(two.results_path).sort_by("sample")
    assert a.schema == b.schema
    for name in a.column_names:  # bit for bit; NaN where a value does not exist (attitude under the parachute)
        x, y = a.column(name).to_numpy(zero_copy_only=False), b.column(name).to_numpy(zero_copy_only=False)
        if x.dtype.kind == "f":
            assert np.array_equal(x, y, equal_nan=True), name
        else:
            assert list(x) == list(y), name
    assert set(a.column("status").to_pylist()) == {"ok"}


def test_monte_carlo_of_a_controlled_rocket_has_the_actuator_metrics(tmp_path):
    """Contract C1: the results table has ``<block>.<key>`` columns; the summary describes them."""
    from gncsim.dispersion.commands import montecarlo_outputs

    study = load_study(TABS)
    run = run_montecarlo(study, 2, seed=3, out=tmp_path / "tabs", workers=1, progress=False)
    cols = run.columns()
    assert list(cols["status"]) == ["ok", "ok"]
    limit = study.loaded.config.actuators[0].max_deflection_deg
    peak = cols["tabs.peak_deflection_deg"]
    assert np.all((peak > 0.0) & (peak <= limit + 1e-9))
    assert np.all(np.isfinite(cols["tabs.effort_deg_s"])) and np.all(cols["tabs.effort_deg_s"] > 0)
    summary = montecarlo_outputs(run, plots=False)
    assert summary["tabs.peak_deflection_deg"]["max"] == pytest.approx(float(peak.max()))


def test_the_documented_table_is_the_generated_one():
    text = (ROOT / "docs" / "montecarlo.md").read_text()
    assert software_parameter_table_markdown() in text
    for name in SOFTWARE_PARAMETERS:
        assert f"`{name}`" in text
    assert not math.isnan(len(SOFTWARE_PARAMETERS))


def test_a_navigation_under_the_parachute_makes_batches_by_sample_index(tmp_path):
    """Flights that stay in the loop to landing see their batch's instants: the batches are the same whatever
    the workers, and so are the results."""
    from gncsim.dispersion.runner import default_batch_size

    original = SENSORS.read_text().replace("data/", str(ROOT / "rockets" / "data") + "/")
    assert "navigation: {type: ekf}" in original

    def study_with(navigation, name):
        path = tmp_path / f"{name}.yaml"
        path.write_text(original.replace("navigation: {type: ekf}", navigation))
        return make_study(load_rocket_file(path), {"wet_mass": {"gaussian": 0.3}})

    nav = study_with("navigation: {type: 'tests.dispersion.descent_navigation:DescentNavigation', rate_hz: 100}",
                     "descent_nav")
    plain = study_with("navigation: {type: truth, rate_hz: 100}", "truth_nav")
    ekf = study_with("navigation: {type: ekf}", "ekf")
    assert default_batch_size(ekf, 400, 8) == 25  # the EKF navigates to landing too
    assert {default_batch_size(nav, 400, w) for w in (1, 2, 8)} == {25}
    assert default_batch_size(plain, 400, 1) == 25 and default_batch_size(plain, 400, 8) == 13
    run = run_montecarlo(nav, 2, seed=4, out=tmp_path / "nav", workers=1, progress=False)
    assert list(run.columns()["status"]) == ["ok", "ok"]
