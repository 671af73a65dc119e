"""navigation: {type: ekf}: every class of bad input exits 2 at its field and line, nothing written."""

from __future__ import annotations

import pytest
from hostile_cases import assert_refused, calisto_sensors_data, invoke, snapshot, write_rocket

from gncsim.config.sensors import EKF_FIELDS, NavigationConfig

_VALUES = {"apply_scale_factor_calibration": False}


def _refused(tmp_path, data, where, field, words):
    rocket, lines = write_rocket(tmp_path, data)
    work = tmp_path / "work"
    work.mkdir()
    before = snapshot(work)
    for command in (["validate", rocket], ["fly", rocket, "--json"]):
        out = invoke(command, cwd=work)
        msg = assert_refused(out, rocket, lines[where], field, before=before, folder=work)
        assert words in msg, msg


def test_an_ekf_without_an_imu_is_refused_at_the_navigation_type(tmp_path):
    data = calisto_sensors_data()
    del data["sensors"]["imu"]
    _refused(tmp_path, data, ("navigation", "type"), "navigation.type", "IMU")


@pytest.mark.parametrize("field", EKF_FIELDS)
def test_an_ekf_field_on_another_navigation_type_is_refused(tmp_path, field):
    data = calisto_sensors_data()
    default = NavigationConfig.model_fields[field].default
    value = _VALUES.get(field, 2.0 if default is None else (default * 2 if default else 1.0))
    data["navigation"] = {"type": "truth", field: value}
    _refused(tmp_path, data, ("navigation",), "navigation", f"{field} is a field of navigation type 'ekf'")


def test_an_ekf_rate_other_than_the_imu_s_is_refused(tmp_path):
    data = calisto_sensors_data()
    data["navigation"]["rate_hz"] = 50.0
    _refused(tmp_path, data, ("navigation", "rate_hz"), "navigation.rate_hz", "IMU's 100 Hz")


def test_user_params_on_the_ekf_are_refused(tmp_path):
    data = calisto_sensors_data()
    data["navigation"]["params"] = {"gain": 1.0}
    _refused(tmp_path, data, ("navigation",), "navigation", "params is for a user class")
