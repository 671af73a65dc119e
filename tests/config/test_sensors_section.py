"""The `sensors:` and `navigation:` sections: every class of bad input exits 2 at its field and line."""

from __future__ import annotations

import datetime as dt

import pytest
from hostile_cases import assert_refused, calisto_sensors_data, field_name, invoke, set_path, snapshot, write_rocket

from gncsim.build import build_flight_software, build_model
from gncsim.config.loader import parse_rocket_text

SINGULAR = [[[1, 2, 3], [2, 4, 6], [0, 0, 1]], [[0, 0, 0], [0, 0, 0], [0, 0, 0]], [[1, 0], [0, 1], [0, 0]]]

# (field path, bad value, words of the message); the error is reported at that field's line
CASES = [
    *[(("sensors", k, "rate_hz"), 200.0, "rate limit") for k in ("imu", "barometer", "magnetometer")],
    (("navigation", "rate_hz"), 101.0, "rate limit"),
    *[(("sensors", k, "rate_hz"), 0, "greater") for k in ("imu", "barometer", "gps", "magnetometer")],
    (("sensors", "barometer", "noise_pa"), -1.0, "greater"),
    (("sensors", "magnetometer", "noise_nT"), -10.0, "greater"),
    (("sensors", "gps", "horizontal_accuracy_m"), -2.5, "greater"),
    (("sensors", "imu", "accelerometer", "vrw_mps_per_rt_h", 0), -0.1, "greater"),
    (("sensors", "imu", "gyro", "arw_deg_per_rt_h", 0), -0.3, "greater"),
    (("sensors", "gps", "output_probability"), 1.2, "less"),
    *[(("sensors", "magnetometer", "soft_iron"), m, "3×3" if len(m[0]) == 2 else "singular") for m in SINGULAR],
    (("sensors", "imu", "station"), 3.0, "outside the body"),
    (("sensors", "gps", "station"), 2.6, "outside the body"),
    (("sensors", "imu", "offset"), [0.07, 0.0], "outside the body"),
    (("sensors", "imu", "offset"), [0.05, 0.05], "outside the body"),
    (("environment", "site", "date"), dt.datetime(2009, 6, 1, 12, tzinfo=dt.timezone.utc), "World Magnetic Model"),
    (("environment", "site", "date"), dt.datetime(2030, 6, 1, 12, tzinfo=dt.timezone.utc), "World Magnetic Model"),
    (("sensors", "imu", "type"), "no_such_team_module:Imu", "import"),
    (("sensors", "imu", "type"), "json:dumps", "lacks"),
    (("sensors", "imu", "type"), "gyro9000", "unknown sensor type"),
    (("navigation", "type"), "no_such_team_module:Filter", "import"),
    (("navigation", "type"), "collections:OrderedDict", "lacks"),
    (("sensors", "imu", "type"), "gncsim.gnc.sensors.gps:Gps", "cannot be built"),
    (("sensors", "custom"), [{"name": "sun", "type": "no_such_team_module:Sun", "rate_hz": 10}], "import"),
    (("sensors", "custom"), [{"name": "sun", "type": "imu", "rate_hz": 10, "params": {"station": [1, 2]}}],
     "cannot be built"),
    (("sensors", "custom"), [{"name": "sun", "type": "imu", "rate_hz": 10, "params": {"station": float("nan")}}],
     "finite number"),
]


def _where(path, value):
    """Where the message points: the custom entry's type for a build failure, else the field itself."""
    if path == ("sensors", "custom"):
        entry = value[0]
        if "params" in entry and isinstance(next(iter(entry["params"].values())), float):
            return path + (0, "params", "station")
        return path + (0, "type")
    return path


@pytest.mark.parametrize("path, value, words", CASES, ids=[f"{field_name(p)}={str(v)[:24]}" for p, v, _ in CASES])
def test_bad_sensor_or_navigation_input_exits_2_at_its_field(tmp_path, path, value, words):
    data = set_path(calisto_sensors_data(), path, value)
    rocket, lines = write_rocket(tmp_path, data)
    work = tmp_path / "work"
    work.mkdir()
    before = snapshot(work)
    for command in (["validate", rocket], ["fly", rocket, "--json"]):
        out = invoke(command, cwd=work)
        where = _where(path, value)
        msg = assert_refused(out, rocket, lines[where], field_name(where), before=before, folder=work)
        assert words in msg, msg


def test_a_magnetometer_needs_the_launch_date(tmp_path):
    data = calisto_sensors_data()
    del data["environment"]["site"]["date"]
    rocket, _ = write_rocket(tmp_path, data)
    out = invoke(["validate", rocket], cwd=tmp_path)
    msg = assert_refused(out, rocket, None, "environment.site.date")
    assert "launch date" in msg


def test_the_example_builds_every_sensor_with_its_values(tmp_path):
    from hostile_cases import dump

    loaded = parse_rocket_text(dump(calisto_sensors_data()), tmp_path / "r.yaml")
    model = build_model(loaded)
    sw = build_flight_software(loaded, model)
    blocks = {b.name: b for b in sw.blocks}
    assert list(blocks) == ["imu", "barometer", "gps", "magnetometer", "alignment", "navigation", "navigation_error"]
    imu = blocks["imu"]
    assert imu.accelerometer.random_walk.tolist() == pytest.approx([0.033 / 60, 0.039 / 60, 0.039 / 60])
    assert imu.accelerometer.bias.tolist() == [0.05] * 3 and imu.station == 1.0
    assert blocks["magnetometer"].hard_iron.tolist() == [30, -20, 15]
    assert blocks["gps"].output_probability == 0.95
    assert int(imu.seeds[0]) == 2026


def test_fly_flies_the_example_with_its_flight_software(tmp_path):
    from hostile_cases import ROCKETS
    import json

    out = invoke(["fly", ROCKETS / "calisto_sensors.yaml", "--json", "--out", tmp_path / "flight"], cwd=tmp_path)
    assert out.code == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary["status"] == "ok" and 3000 < summary["apogee_m"] < 3600
