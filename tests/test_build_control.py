"""The actuators: and controller: sections: built into flight software, flown by `gncsim fly`, refused when wrong."""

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
from tests.hostile_cases import DATA, ROCKETS, assert_refused, dump, invoke, key_lines, snapshot

FIN_TABS = ROCKETS / "fin_tabs_114in.yaml"
P = L.LOG_COLUMNS.index("p_radps")


def _fin_tabs_data() -> dict:
    data = yaml.safe_load(FIN_TABS.read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    return data


def test_the_fin_tab_example_holds_the_roll_rate_below_5_deg_per_s_in_its_turbulent_wind():
    loaded = load_rocket_file(FIN_TABS)
    model = build_model(loaded)
    assert loaded.config.environment.wind.turbulence.intensity > 0.0
    software = build_flight_software(loaded, model)
    assert [b.name for b in software.order] == ["navigation", "roll", "tabs"]
    controlled = simulate(build_plant(model), software, t_end=25.0)
    passive = simulate(build_plant(model), None, t_end=25.0)
    rail_exit = controlled.summary()["rail_exit_time_s"]
    apogee = controlled.summary()["apogee_time_s"]

    def peak(result, start):
        log = result.log[0, :result.log_rows[0]]
        t = log[:, 0]
        return np.degrees(np.abs(log[(t > start) & (t < apogee), P]).max())

    assert peak(passive, rail_exit + 0.5) > 100.0           # the fins' 0.2° misalignment spins it up
    assert peak(controlled, rail_exit + 0.5) < 5.0           # the tabs hold it, in the turbulent wind
    assert abs(controlled.summary()["apogee_m"] - passive.summary()["apogee_m"]) < 0.05 * passive.summary()["apogee_m"]


def test_fly_flies_the_closed_loop_and_writes_its_summary(tmp_path):
    out = invoke(["fly", FIN_TABS, "--json", "--no-log"], cwd=tmp_path)
    assert out.code == 0, out.stderr
    import json
    summary = json.loads(out.stdout)
    assert summary["status"] == "ok"
    tabs = summary["actuators"]["tabs"]
    # the tabs cancel a 0.2° misalignment of four larger fins: a deflection above it, inside the 10° limit
    assert 0.2 < tabs["peak_deflection_deg"] < 10.0 and tabs["effort_deg_s"] > 0.0
    assert 0.0 <= tabs["saturation_time_s"] < 1.0


def _mutate(data, change):
    data = copy.deepcopy(data)
    change(data)
    return data


def _set(path, value):
    def change(data):
        node = data
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return change


LQR = {"type": "lqr", "name": "roll", "states": ["roll_angle", "roll_rate"], "axes": ["roll"],
       "A": [[0, 1], [0, -1]], "B": [[0], [10]], "Q": [[1, 0], [0, 1]], "R": [[1]]}
LTI = {"type": "lti", "name": "roll", "inputs_from": ["roll_rate"], "axes": ["roll"], "num": [1.0],
       "den": [1.0, 2000.0], "method": "euler"}

BAD = {
    "panel that does not exist": (_set(("actuators", 0, "panels"), [0, 4]), ("actuators", 0, "panels", 1),
                                  "panel 4 does not exist"),
    "fin set that does not exist": (_set(("actuators", 0, "fin_set"), 2), ("actuators", 0, "fin_set"),
                                    "fin set 2 does not exist"),
    "mixer of the wrong shape": (_set(("actuators", 0, "mixer"), [[1, 0, 0]] * 3), ("actuators", 0, "mixer"),
                                 "mixer must be 4x3"),
    "mixer row of the wrong length": (_set(("actuators", 0, "mixer"), [[1, 0]] * 4), ("actuators", 0, "mixer"),
                                      "mixer must be 4x3"),
    "unstable discretisation": (_set(("controller",), LTI), ("controller", "method"), "unstable"),
    "negative time constant": (_set(("actuators", 0, "time_constant"), -0.01), ("actuators", 0, "time_constant"),
                               "greater than or equal to 0"),
    "negative deflection limit": (_set(("actuators", 0, "max_deflection_deg"), -5), ("actuators", 0,
                                                                                    "max_deflection_deg"), "greater"),
    "unknown actuator type": (_set(("actuators", 0, "type"), "air_brakes"), ("actuators", 0), "type"),
    "controller without actuators": (_set(("actuators",), []), ("controller",), "needs an actuator"),
    "bad window event": (_set(("controller", "enable"), "landing"), ("controller", "enable"), "got 'landing'"),
}


@pytest.mark.parametrize("case", list(BAD))
@pytest.mark.parametrize("command", ["fly"])
def test_bad_control_input_exits_2_with_the_file_line_and_field(tmp_path, case, command):
    change, where, words = BAD[case]
    text = dump(_mutate(_fin_tabs_data(), change))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    work = tmp_path / "work"
    work.mkdir()
    before = snapshot(work)
    out = invoke([command, path, "--json"], cwd=work)
    field = "".join(f"[{p}]" if isinstance(p, int) else ("." if i else "") + p for i, p in enumerate(where))
    msg = assert_refused(out, path, key_lines(text)[where], field, before=before, folder=work)
    assert words in msg, msg


def test_a_user_class_flies_the_loop_by_its_python_path(tmp_path):
    text = dump(_mutate(_fin_tabs_data(), _set(("controller",), {
        "type": "python", "python": "tests.gnc.controllers.flight_code:BatchRollDamper", "params": {"gain": 0.03},
        "rate_hz": 200})))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    loaded = load_rocket_file(path)
    model = build_model(loaded)
    result = simulate(build_plant(model), build_flight_software(loaded, model), t_end=15.0)
    log = result.log[0, :result.log_rows[0]]
    t = log[:, 0]
    # a pure rate damper leaves a steady roll rate of about 1/(1 + loop gain) of the passive one
    assert np.degrees(np.abs(log[(t > 3.0) & (t < 15.0), P]).max()) < 30.0


def _tilt_deg(result):
    from gncsim.gnc.controllers.signals import measure

    log = result.log[0, :result.log_rows[0]]
    q0 = L.LOG_COLUMNS.index("q0")
    state = np.zeros((log.shape[0], 14))
    state[:, 6:10] = log[:, q0:q0 + 4]
    s = measure(state, state[:1, 6:10])
    return log[:, 0], np.degrees(np.hypot(s["pitch_angle"], s["yaw_angle"]))


def test_the_tvc_example_holds_vertical_within_2_deg_during_the_burn():
    loaded = load_rocket_file(ROCKETS / "tvc_model.yaml")
    model = build_model(loaded)
    controlled = simulate(build_plant(model), build_flight_software(loaded, model), t_end=3.5)
    passive = simulate(build_plant(model), None, t_end=3.5)
    burnout = controlled.summary()["burnout_time_s"]
    assert burnout == pytest.approx(3.0, abs=1e-6)
    t, tilt = _tilt_deg(controlled)
    t0, tilt0 = _tilt_deg(passive)
    assert tilt0[t0 < burnout].max() > 25.0          # unstable: without the gimbal it tilts over
    assert tilt[t < burnout].max() < 2.0
    assert model.rocket.static_margin(0.1, model.rocket.mass.wet_mass) < 0.0


def test_the_tvc_example_flies_to_landing():
    out = invoke(["fly", ROCKETS / "tvc_model.yaml", "--json", "--no-log"], cwd=ROCKETS.parent)
    assert out.code == 0, out.stderr
    import json
    summary = json.loads(out.stdout)
    assert summary["status"] == "ok" and summary["apogee_m"] > 100.0
    assert summary["controllers"]["attitude"]["attitude_error_max_deg"] < 2.0


# ----------------------------------------------------------------------- gain matrices, generated by field
LQR_SHAPES = {"A": (2, 2), "B": (2, 1), "Q": (2, 2), "R": (1, 1)}
LTI_SS = {"type": "lti", "name": "roll", "inputs_from": ["roll_rate", "roll_angle"], "axes": ["roll"],
          "A": [[-50.0]], "B": [[1.0, 0.5]], "C": [[1.0]], "D": [[0.0, 0.0]]}
LTI_SHAPES = {"B": (1, 2), "C": (1, 1), "D": (1, 2)}


def _wrong_shapes(rows, cols):
    """Matrices one row or one column off ``rows x cols`` (the shapes a slip of the pen gives)."""
    return {f"{rows + 1}x{cols}": [[0.5] * cols for _ in range(rows + 1)],
            f"{rows}x{cols + 1}": [[0.5] * (cols + 1) for _ in range(rows)]}


MATRIX_CASES = [(LQR, name, shape, label, m) for name, shape in LQR_SHAPES.items()
                for label, m in _wrong_shapes(*shape).items()]
MATRIX_CASES += [(LTI_SS, name, shape, label, m) for name, shape in LTI_SHAPES.items()
                 for label, m in _wrong_shapes(*shape).items()]


@pytest.mark.parametrize("base,name,shape,label,value", MATRIX_CASES,
                         ids=[f"{c[0]['type']}-{c[1]}-{c[3]}" for c in MATRIX_CASES])
def test_a_gain_or_model_matrix_of_the_wrong_size_exits_2_at_its_field(tmp_path, base, name, shape, label, value):
    text = dump(_mutate(_fin_tabs_data(), _set(("controller",), {**base, name: value})))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    msg = assert_refused(out, path, key_lines(text)[("controller", name)], f"controller.{name}")
    assert f"{name} must be {shape[0]}x{shape[1]}, got {label}" in msg


@pytest.mark.parametrize("base,field,n", [(LQR, "reference", 2), (LTI_SS, "setpoint", 2)])
@pytest.mark.parametrize("length", [1, 3])
def test_a_reference_of_the_wrong_length_exits_2_at_its_field(tmp_path, base, field, n, length):
    text = dump(_mutate(_fin_tabs_data(), _set(("controller",), {**base, field: [0.0] * length})))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    msg = assert_refused(out, path, key_lines(text)[("controller", field)], f"controller.{field}")
    assert f"{field} must be 1x{n}, got 1x{length}" in msg


@pytest.mark.parametrize("system", [{"num": [1.0], "den": [1.0, 2000.0]},
                                    {"A": [[-2000.0]], "B": [[1.0]], "C": [[1.0]], "D": [[0.0]]}],
                         ids=["transfer function", "state space"])
@pytest.mark.parametrize("rate_hz", [100, 500])
def test_an_unstable_discretisation_exits_2_at_the_method(tmp_path, system, rate_hz):
    ctl = {"type": "lti", "name": "roll", "inputs_from": ["roll_rate"], "axes": ["roll"], "method": "euler",
           "rate_hz": rate_hz, **system}
    text = dump(_mutate(_fin_tabs_data(), _set(("controller",), ctl)))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    msg = assert_refused(out, path, key_lines(text)[("controller", "method")], "controller.method")
    # Euler maps the pole s = -2000 to z = 1 - 2000 T: outside the unit circle at these rates
    assert f"method euler at {rate_hz} Hz gives an unstable discretisation" in msg
    assert f"|z| = {abs(1 - 2000.0 / rate_hz):.4g}" in msg


# ------------------------------------------------------------------ the team's own class, generated by class
RUNTIME_FAULTS = {
    "WrongShape": "command returned shape (2,); the interface wants (3,)",
    "NotNumbers": "command returned str, not numbers",
    "NonFinite": "command returned a non-finite command",
    "BatchWrongShape": "command returned shape (3,); the interface wants (1, 3)",
    "Raises": "command raised KeyError at t = ",
}


@pytest.mark.parametrize("cls", list(RUNTIME_FAULTS))
def test_user_code_that_breaks_its_interface_in_flight_exits_2_naming_the_class(tmp_path, cls):
    text = dump(_mutate(_fin_tabs_data(), _set(("controller",), {
        "type": "python", "python": f"tests.gnc.controllers.flight_code:{cls}"})))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    msg = assert_refused(out, path, key_lines(text)[("controller",)], "controller")
    assert f"tests.gnc.controllers.flight_code:{cls}.{RUNTIME_FAULTS[cls]}" in msg


@pytest.mark.parametrize("python,params,field,words", [
    ("no_such_team.flight:Roll", None, "python", "cannot import module 'no_such_team.flight'"),
    ("tests.gnc.controllers.flight_code:Missing", None, "python", "has no"),
    ("tests.gnc.controllers.flight_code:NoCommand", None, "python", "command"),
    ("tests.gnc.controllers.flight_code:RefusesParams", {"gain": -1.0}, "params",
     "RefusesParams refused them: ValueError: gain must be positive"),
    ("tests.gnc.controllers.flight_code:RollDamper", {"gian": 0.1}, "params", "RollDamper refused them: TypeError"),
])
def test_user_code_that_cannot_be_used_exits_2_at_its_field(tmp_path, python, params, field, words):
    ctl = {"type": "python", "python": python, **({"params": params} if params else {})}
    text = dump(_mutate(_fin_tabs_data(), _set(("controller",), ctl)))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    msg = assert_refused(out, path, key_lines(text)[("controller", field)], f"controller.{field}")
    assert words in msg, msg


# ------------------------------------------------------------------ actuator geometry, generated by field
def _example_data(name: str) -> dict:
    data = yaml.safe_load((ROCKETS / name).read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    return data


ZERO_VECTORS = [("reaction_wheel_roll.yaml", ("actuators", 0, "axis"), "axis must be a non-zero 3-vector")]
ZERO_VECTORS += [("rcs_roll.yaml", ("actuators", 0, "thrusters", j, "direction"), "direction must be a non-zero vector")
                 for j in range(4)]


@pytest.mark.parametrize("rocket,where,words", ZERO_VECTORS, ids=[".".join(map(str, z[1])) for z in ZERO_VECTORS])
def test_a_zero_axis_or_thrust_direction_exits_2_at_its_field(tmp_path, rocket, where, words):
    text = dump(_mutate(_example_data(rocket), _set(where, [0.0, 0.0, 0.0])))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    field = "".join(f"[{p}]" if isinstance(p, int) else ("." if i else "") + p for i, p in enumerate(where))
    msg = assert_refused(out, path, key_lines(text)[where], field)
    assert words in msg


@pytest.mark.parametrize("panels,bad", [([4], 4), ([0, 5], 5), ([1, 2, 7], 7)])
def test_every_panel_index_past_the_fin_set_exits_2_at_its_item(tmp_path, panels, bad):
    text = dump(_mutate(_fin_tabs_data(), _set(("actuators", 0, "panels"), panels)))
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    out = invoke(["fly", path, "--no-log"], cwd=tmp_path)
    j = panels.index(bad)
    msg = assert_refused(out, path, key_lines(text)[("actuators", 0, "panels", j)], f"actuators[0].panels[{j}]")
    assert f"panel {bad} does not exist: fin set 1 has 4 panels (0 to 3)" in msg
