"""Control plots: actuator histories from the flight software's records, tilt from launch, the PNGs of fly --plots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.analysis.control_plots import actuator_history, plot_actuators, plot_control_comparison, tilt_from_launch_deg
from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.flight.simulation import simulate
from gncsim.gnc.messages import BodyForceMoment, ControlCommand, RcsState, WheelState
from tests.hostile_cases import ROCKETS, invoke

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _wheel_state(t, n=2):
    k = np.arange(n, dtype=float)
    return WheelState(t, commanded=(t + k)[:, None], actual=(2 * t + k)[:, None], speed=10 * t + k,
                      momentum=t + k, saturated=np.zeros(n, dtype=bool), force_moment=np.zeros((n, 6)))


@pytest.mark.parametrize("flight", [0, 1])
def test_history_gathers_every_actuator_state_field_of_one_flight(flight):
    records = {
        "wheel": [(t, {"force_moment": BodyForceMoment(t, np.zeros((2, 6))), "state": _wheel_state(t)})
                  for t in (0.0, 0.01, 0.02)],
        "roll": [(0.0, {"command": ControlCommand(0.0, np.ones((2, 3)))})],     # a controller: not an actuator
    }
    h = actuator_history(records, flight)
    assert list(h) == ["wheel"] and h["wheel"]["type"] == "WheelState"
    w = h["wheel"]
    np.testing.assert_array_equal(w["t"], [0.0, 0.01, 0.02])
    np.testing.assert_allclose(w["commanded"][:, 0], w["t"] + flight)
    np.testing.assert_allclose(w["actual"][:, 0], 2 * w["t"] + flight)
    np.testing.assert_allclose(w["speed"], 10 * w["t"] + flight)
    assert w["force_moment"].shape == (3, 6) and w["saturated"].shape == (3,)


@pytest.mark.parametrize("angle_deg", [0.5, 10.0, 90.0, 170.0])
@pytest.mark.parametrize("axis", [1, 2])
def test_tilt_from_launch_is_the_rotation_angle_of_the_nose(angle_deg, axis):
    a = math.radians(angle_deg)
    q = np.zeros((3, 4))
    q[0, 0] = 1.0
    q[1, 0], q[1, axis + 1] = math.cos(a / 2), math.sin(a / 2)
    q[2] = np.nan                                         # under the parachute: no attitude
    log = {f"q{j}": q[:, j] for j in range(4)}
    tilt = tilt_from_launch_deg(log)
    assert tilt[0] == 0.0 and tilt[1] == pytest.approx(angle_deg, abs=1e-9) and math.isnan(tilt[2])


@pytest.fixture(scope="module")
def tvc_flight():
    loaded = load_rocket_file(ROCKETS / "tvc_model.yaml")
    model = build_model(loaded)
    software = build_flight_software(loaded, model)
    software.record = True
    result = simulate(build_plant(model), software, t_end=4.0)
    return model, software, result


def test_the_recorded_gimbal_state_is_the_servo_at_every_sample(tvc_flight):
    model, software, result = tvc_flight
    gimbal = next(b for b in software.blocks if b.name == "gimbal")
    h = actuator_history(software.records)["gimbal"]
    assert h["type"] == "GimbalState"
    np.testing.assert_allclose(np.diff(h["t"]), 1.0 / gimbal.rate_hz, rtol=1e-9)
    assert np.abs(h["commanded"]).max() > math.radians(0.02)         # the controller worked the gimbal
    assert np.abs(h["actual"]).max() <= gimbal.servo.max_deflection + 1e-15
    # a first-order servo: over one period the actual angle closes 1 - exp(-h/τ) of its gap to the held command
    tau, period = gimbal.servo.tau, 1.0 / gimbal.rate_hz
    rate_ok = np.abs(h["rate"][:-1]) < gimbal.servo.rate_limit - 1e-9
    gap = h["commanded"][:-1] - h["actual"][:-1]
    moved = h["actual"][1:] - h["actual"][:-1]
    sel = rate_ok[:, :] & (np.abs(gap) > 1e-6)
    np.testing.assert_allclose(moved[sel], gap[sel] * (1.0 - math.exp(-period / tau)), rtol=1e-6, atol=1e-12)
    # the logged moment is T l sin(θ) of the tilt about the CG (pitch channel)
    assert np.abs(h["force_moment"][:, 4]).max() > 0.0


def test_the_control_plots_are_written(tvc_flight, tmp_path):
    model, software, result = tvc_flight
    paths = plot_actuators(software.records, tmp_path, title=model.rocket.name)
    passive = simulate(build_plant(model), None, t_end=4.0).flight_log()
    paths.append(plot_control_comparison(result.flight_log(), passive, tmp_path, title=model.rocket.name))
    assert [p.name for p in paths] == ["actuator_gimbal.png", "control_attitude.png"]
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC and p.stat().st_size > 20_000


def test_fly_plots_adds_the_control_plots_and_json_the_controller_metrics(tmp_path):
    out = invoke(["fly", ROCKETS / "rcs_roll.yaml", "--plots", "--no-log", "--json", "--out", tmp_path / "f"],
                 cwd=tmp_path)
    assert out.code == 0, out.stderr
    names = {p.name for p in (tmp_path / "f").iterdir()}
    assert {"actuator_rcs.png", "control_attitude.png", "attitude.png"} <= names
    import json

    summary = json.loads(out.stdout)
    roll = summary["controllers"]["roll"]
    # rail exit to apogee; the bound on the roll rate after activation
    assert 15.0 < roll["active_time_s"] < 25.0 and roll["roll_rate_max_dps"] < 5.0
    rcs = summary["actuators"]["rcs"]
    assert rcs["propellant_used_kg"] > 0.01 and rcs["firings"] > 10


def test_rcs_state_channels_are_the_valves():
    state = RcsState(0.0, commanded=np.array([[1.0, 0.0]]), actual=np.array([[0.0, 0.0]]),
                     force_moment=np.zeros((1, 6)), propellant_used=np.zeros(1))
    h = actuator_history({"rcs": [(0.0, {"state": state})]})
    assert h["rcs"]["commanded"].tolist() == [[1.0, 0.0]] and h["rcs"]["actual"].tolist() == [[0.0, 0.0]]
