"""The flight software's log (contract C2): one table per block at its rate, every field a column, and the
navigation error against the recorded truth; written by ``gncsim fly`` next to the flight log."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gncsim.build import build_plant, load_flight
from gncsim.flight.simulation import simulate
from gncsim.flight.software_log import software_tables
from gncsim.gnc.navigation.attitude import attitude_error
from gncsim.gnc.sensors.base import dcm_bi_batch

ROCKET = Path(__file__).resolve().parents[2] / "rockets" / "calisto_sensors.yaml"


@pytest.fixture(scope="module")
def flown():
    model, sw = load_flight(ROCKET)
    simulate(build_plant(model), sw, t_end=4.0)
    return sw, software_tables(sw.records)


def test_every_block_has_a_table_at_its_rate(flown):
    sw, tables = flown
    rates = {b.name: b.rate_hz for b in sw.blocks if b.outputs}
    assert set(tables) == set(rates)
    for name, rate in rates.items():
        np.testing.assert_allclose(np.diff(tables[name]["t"]), 1.0 / rate, atol=1e-9)


def test_the_columns_are_the_message_fields(flown):
    sw, tables = flown
    imu = tables["imu"]
    assert imu.columns == ["t"] + [f"imu.{f}_{a}" for f in ("angular_rate", "specific_force") for a in "xyz"]
    for k, (t, out) in enumerate(sw.records["imu"]):
        assert imu["t"][k] == t
        np.testing.assert_array_equal(imu.data[k, 4:7], out["imu"].specific_force[0])
    gps = tables["gps"]
    valid = np.array([m["fix"].valid[0] for _, m in sw.records["gps"]], dtype=float)
    np.testing.assert_array_equal(gps["fix.valid"], valid)
    assert 0 < valid.sum() < len(valid)                 # the example drops fixes (95 %)
    assert np.all(np.isnan(gps["fix.position_enu_x"][valid == 0]))
    assert tables["barometer"].columns == ["t", "baro.pressure", "baro.altitude"]


def test_the_estimate_error_and_sigma_columns(flown):
    sw, tables = flown
    nav = tables["navigation"]
    truths = dict(sw.records["plant"])
    for k in (0, 150, 399):
        t, out = sw.records["navigation"][k]
        est, truth = out["estimate"], truths[t]["truth"]
        v = dcm_bi_batch(est.state[:, 6:10])[0].T @ est.state[0, 3:6]
        np.testing.assert_allclose([nav[f"estimate.error_position_{a}"][k] for a in "xyz"],
                                   truth.position_enu[0] - est.state[0, 0:3], atol=1e-9)
        np.testing.assert_allclose([nav[f"estimate.error_velocity_{a}"][k] for a in "xyz"],
                                   truth.velocity_enu[0] - v, atol=1e-9)
        np.testing.assert_allclose([nav[f"estimate.error_attitude_{a}"][k] for a in "xyz"],
                                   attitude_error(truth.quaternion, est.state[:, 6:10])[0], atol=1e-12)
        np.testing.assert_allclose(nav["estimate.sigma_accel_bias_z"][k], np.sqrt(est.covariance[0, 14, 14]))
        np.testing.assert_allclose(nav["filter.gyro_bias_y"][k], out["filter"].gyro_bias[0, 1])
    # the error is small against the distance flown (the filter works), and inside a few sigma
    assert np.max(np.abs(nav["estimate.error_position_z"])) < 1.0 < np.max(nav["estimate.state_2"]) - 1400.0


@pytest.mark.slow
def test_fly_writes_the_tables_the_plots_and_the_navigation_summary(tmp_path):
    from hostile_cases import invoke

    out = invoke(["fly", ROCKET, "--json", "--plots", "--out", tmp_path / "f"], cwd=tmp_path)
    assert out.code == 0, out.stderr
    summary = json.loads(out.stdout)
    nav = summary["navigation"]
    assert 0 < nav["alignment"]["attitude_error_deg"] < 2.0
    err = nav["navigation_error"]
    assert 0 < err["apogee_attitude_error_deg"] < 2.0 and 0 < err["landing_position_error_m"] < 5.0
    assert err["landing_attitude_error_deg"] is None     # no attitude under the parachute
    import pyarrow.parquet as pq

    folder = tmp_path / "f"
    for block in ("imu", "barometer", "gps", "magnetometer", "alignment", "navigation"):
        table = pq.read_table(folder / f"software_{block}.parquet")
        header = (folder / f"software_{block}.csv").read_text().splitlines()[0].split(",")
        assert header == table.column_names and table.num_rows > 0
    for png in ("sensor_imu", "sensor_gps", "sensor_barometer", "sensor_magnetometer", "navigation_errors"):
        assert (folder / f"{png}.png").stat().st_size > 10_000
