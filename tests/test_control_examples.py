"""The control examples of rockets/, flown closed loop against the same rocket without its controller,
and the sign of every actuator type as the rocket files build it."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.dynamics import layout as L
from gncsim.flight.simulation import simulate
from gncsim.gnc.controllers.base import body_x_axis
from tests.flight.test_truth import Run
from tests.gnc.actuators.test_actuators_in_the_plant import _command, _omega_dot
from tests.hostile_cases import DATA, ROCKETS

P = L.LOG_COLUMNS.index("p_radps")
Q0 = L.LOG_COLUMNS.index("q0")
ATTITUDE = ROCKETS / "fin_tabs_114in_attitude.yaml"
WHEEL = ROCKETS / "reaction_wheel_roll.yaml"
RCS = ROCKETS / "rcs_roll.yaml"


def _fly(path, control: bool, t_end: float):
    loaded = load_rocket_file(path) if not isinstance(path, dict) else _loaded(path)
    model = build_model(loaded)
    software = build_flight_software(loaded, model) if control else None
    return simulate(build_plant(model), software, t_end=t_end), software


def _history(result):
    """Time, true tilt of body x from its launch direction (deg) and roll rate (deg/s) from the log."""
    log = result.log[0, :result.log_rows[0]]
    axis = body_x_axis(log[:, Q0:Q0 + 4])
    tilt = np.degrees(np.arccos(np.clip(axis @ axis[0], -1.0, 1.0)))
    return log[:, 0], tilt, np.degrees(log[:, P])


@pytest.fixture(scope="module")
def attitude_flights():
    controlled, software = _fly(ATTITUDE, True, 23.0)
    passive, _ = _fly(ATTITUDE, False, 23.0)
    return controlled, passive, software


def test_the_attitude_example_holds_the_tilt_and_the_roll_rate_on_ascent(attitude_flights):
    controlled, passive, _ = attitude_flights
    s = controlled.summary()
    rail_exit, apogee = s["rail_exit_time_s"], s["apogee_time_s"]
    assert load_rocket_file(ATTITUDE).config.environment.wind.turbulence.intensity > 0.0
    t, tilt, p = _history(controlled)
    t0, tilt0, p0 = _history(passive)
    # ascent while the tabs have authority: rail exit to 3 s before apogee (the dynamic pressure fades after)
    on = (t > rail_exit) & (t < apogee - 3.0)
    on0 = (t0 > rail_exit) & (t0 < apogee - 3.0)
    rms = math.sqrt(np.mean(tilt[on] ** 2))
    rms0 = math.sqrt(np.mean(tilt0[on0] ** 2))
    assert tilt0[on0].max() > 20.0 and rms0 > 8.0       # uncontrolled: weathercocks into the wind, turns over
    assert tilt[on].max() < 5.0 and rms < 1.5            # held: the peak is the gust at rail exit, 25 m/s
    assert tilt[(t > rail_exit + 2.0) & (t < apogee - 3.0)].max() < 2.5
    # roll held at the same time, by the same tabs
    assert np.abs(p0[(t0 > rail_exit + 0.5) & (t0 < apogee)]).max() > 100.0
    assert np.abs(p[(t > rail_exit + 0.5) & (t < apogee)]).max() < 5.0


def test_the_controller_metrics_are_the_attitude_error_of_the_log(attitude_flights):
    controlled, _, software = attitude_flights
    ctl = next(b for b in software.blocks if b.kind == "controller")
    m = ctl.metrics(0)
    s = controlled.summary()
    t, tilt, p = _history(controlled)
    window = (t > s["rail_exit_time_s"]) & (t < s["apogee_time_s"])
    # the controller samples at 200 Hz, the log at its own interval: the same numbers within a sample
    assert m["active_time_s"] == pytest.approx(s["apogee_time_s"] - s["rail_exit_time_s"], abs=0.02)
    assert m["attitude_error_max_deg"] == pytest.approx(tilt[window].max(), rel=0.02)
    assert m["attitude_error_rms_deg"] == pytest.approx(math.sqrt(np.mean(tilt[window] ** 2)), rel=0.05)
    assert m["roll_rate_max_dps"] == pytest.approx(np.abs(p[window]).max(), rel=0.05, abs=0.1)


def _data(path) -> dict:
    data = yaml.safe_load(path.read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    return data


def _loaded(data: dict, folder=None):
    import tempfile
    from pathlib import Path

    folder = Path(folder or tempfile.mkdtemp())
    path = folder / "rocket.yaml"
    path.write_text(yaml.safe_dump(data))
    return load_rocket_file(path)


def _peak_roll_rate(result, start, stop):
    t, _, p = _history(result)
    return np.abs(p[(t > start) & (t < stop)]).max()


# ------------------------------------------------------------------------------------ reaction wheel
@pytest.fixture(scope="module")
def wheel_flights():
    return _fly(WHEEL, True, 23.0), _fly(WHEEL, False, 23.0)[0]


def test_the_reaction_wheel_example_holds_the_roll_rate_without_saturating(wheel_flights):
    (controlled, software), passive = wheel_flights
    s = controlled.summary()
    start, apogee = s["rail_exit_time_s"] + 0.5, s["apogee_time_s"]
    assert _peak_roll_rate(passive, start, apogee) > 5.0              # the misalignment spins it up
    assert _peak_roll_rate(controlled, start, apogee) < 1.0           # the wheel holds it
    wheel = next(b for b in software.blocks if b.name == "wheel")
    m = wheel.metrics(0)
    assert m["saturation_time_s"] == 0.0
    # the wheel took the misalignment's roll impulse: about half its capacity, all in one direction
    assert 0.3 * wheel.max_speed < m["peak_speed_radps"] < 0.8 * wheel.max_speed
    assert m["momentum_nms"] == pytest.approx(wheel.inertia * wheel.speed[0], rel=1e-12)
    assert m["effort_nms"] == pytest.approx(abs(m["momentum_nms"]), rel=0.02)


def test_a_wheel_too_small_for_the_disturbance_saturates_and_reports_it():
    data = _data(WHEEL)
    data["fins"][0]["cant_deg"] = 0.02                               # four times the roll torque
    (controlled, software) = _fly(data, True, 23.0)
    wheel = next(b for b in software.blocks if b.name == "wheel")
    m = wheel.metrics(0)
    s = controlled.summary()
    assert m["saturation_time_s"] > 2.0
    assert m["peak_speed_radps"] == pytest.approx(wheel.max_speed, rel=0.01)   # at its limit (relative to the body)
    # once saturated the wheel cannot hold the roll rate any more
    assert _peak_roll_rate(controlled, s["rail_exit_time_s"] + 0.5, s["apogee_time_s"]) > 5.0


# ------------------------------------------------------------------------------------------------ RCS
@pytest.fixture(scope="module")
def rcs_flights():
    return _fly(RCS, True, 23.0), _fly(RCS, False, 23.0)[0]


def test_the_rcs_example_holds_the_roll_rate_and_its_gas_leaves_the_mass(rcs_flights):
    (controlled, software), passive = rcs_flights
    s = controlled.summary()
    start, apogee = s["rail_exit_time_s"] + 0.5, s["apogee_time_s"]
    assert _peak_roll_rate(passive, start, apogee) > 10.0
    assert _peak_roll_rate(controlled, start, apogee) < 5.0
    rcs = next(b for b in software.blocks if b.name == "rcs")
    m = rcs.metrics(0)
    assert 0.01 < m["propellant_used_kg"] < 0.2 and m["firings"] > 10
    # the gas used is Σ F t_on / (Isp g0): 4 N per thruster, valve-open time summed over the thrusters
    assert m["propellant_used_kg"] == pytest.approx(4.0 * m["valve_open_time_s"] / (rcs.isp * 9.80665), rel=1e-9)
    # after burnout the passive rocket is at its dry mass; the controlled one lighter by the gas
    dry = controlled.plant.model.rocket.mass.dry_mass
    assert passive.states[0, 13] == pytest.approx(dry, abs=1e-9)
    assert controlled.states[0, 13] == pytest.approx(dry - m["propellant_used_kg"], abs=1e-9)


# ------------------------------------------------------------------------------------------- signs


def _with_canards(data: dict) -> dict:
    """The attitude example with four canards ahead of the CG as the moving panels (fin set 2)."""
    data = copy.deepcopy(data)
    data["fins"].append({"name": "canards", "count": 4, "root_chord": 0.08, "tip_chord": 0.05, "span": 0.06,
                         "sweep_length": 0.03, "thickness": 0.003, "profile": "square", "station": 0.95,
                         "theta_deg": 0})
    data["actuators"][0].update(fin_set=2, forward_of_cg=True)
    return data


def _block(tmp_path, data, name):
    path = tmp_path / "rocket.yaml"
    path.write_text(yaml.safe_dump(data))
    loaded = load_rocket_file(path)
    model = build_model(loaded)
    software = build_flight_software(loaded, model)
    return model, next(b for b in software.blocks if b.name == name)


SIGN_CASES = {
    # rocket, actuator name, axes it has authority on, command size
    "fin tabs aft of the CG": (lambda: _data(ATTITUDE), "tabs", ("roll", "pitch", "yaw"), math.radians(3.0)),
    "canards ahead of the CG": (lambda: _with_canards(_data(ATTITUDE)), "tabs", ("roll", "pitch", "yaw"),
                                math.radians(3.0)),
    "gimballed motor": (lambda: _data(ROCKETS / "tvc_model.yaml"), "gimbal", ("pitch", "yaw"), math.radians(2.0)),
    "reaction wheel on the roll axis": (lambda: _data(WHEEL), "wheel", ("roll",), 0.2),
    "RCS roll couples": (lambda: _data(RCS), "rcs", ("roll",), 0.3),
}


@pytest.mark.parametrize("case", list(SIGN_CASES))
def test_a_positive_command_gives_a_positive_acceleration_on_its_axis_as_built_from_the_rocket_file(tmp_path, case):
    make, name, axes, size = SIGN_CASES[case]
    model, block = _block(tmp_path, make(), name)
    t = 1.0
    run = Run(build_plant(model)).to(t)
    assert run.truth(t).phase[0] == L.POWERED
    for k, axis in enumerate(("roll", "pitch", "yaw")):
        wdot, _ = _omega_dot(run, t, block, _command(axis, size))
        if axis in axes:
            assert wdot[k] > 0.0, (axis, wdot)
            assert max(abs(wdot[j]) for j in range(3) if j != k) < 0.05 * wdot[k], (axis, wdot)
        else:
            assert np.all(np.abs(wdot) < 1e-9), (axis, wdot)     # no authority: the gimbal gives no roll


def test_a_recorded_flight_logs_the_tab_hinge_moments():
    loaded = load_rocket_file(ATTITUDE)
    model = build_model(loaded)
    software = build_flight_software(loaded, model)
    software.record = True
    simulate(build_plant(model), software, t_end=6.0)
    tabs = [(t, ports["state"]) for t, ports in software.records["tabs"]]
    hinge = np.array([s.hinge_moment[0] for _, s in tabs])
    actual = np.array([s.actual[0] for _, s in tabs])
    t = np.array([t for t, _ in tabs])
    powered = (t > 1.0) & (t < 3.9)
    assert np.all(np.isfinite(hinge[powered]))
    # a tab hinged at its leading edge: the moment opposes the tab's own deflection (restoring), and the
    # flow's incidence makes the rest; over the burn its magnitude follows the deflection
    slope = np.polyfit(actual[powered].ravel(), hinge[powered].ravel(), 1)[0]
    assert slope < 0.0
