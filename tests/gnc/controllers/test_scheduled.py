"""The gain-scheduled controller: interpolation, the on-board velocity fraction, the schedule file, closed loop."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import yaml

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.dynamics import layout as L
from gncsim.errors import GncsimInputError
from gncsim.flight.simulation import simulate
from gncsim.gnc.blocks import TruthNavigation
from gncsim.gnc.controllers import AccumulatedVelocity, GainSchedule, ScheduledController, load_schedule
from gncsim.gnc.messages import ImuSample, NavEstimate
from gncsim.gnc.software import FlightSoftware
from tests.gnc.sensors.truth_factory import make_truth
from tests.hostile_cases import DATA, ROCKETS, assert_refused, dump, invoke, key_lines, snapshot

FIN_TABS = ROCKETS / "fin_tabs_114in.yaml"
P = L.LOG_COLUMNS.index("p_radps")


def _schedule(fractions=(0.0, 0.4, 1.0)):
    b = len(fractions)
    rng = np.random.default_rng(3)
    return GainSchedule(("pitch_angle", "pitch_rate"), ("pitch", "yaw"), 300.0, np.array(fractions, float),
                        rng.normal(size=(b, 2)), rng.normal(size=(b, 2)), rng.normal(size=(b, 2, 2)))


def test_interpolation_is_exact_at_the_breakpoints_linear_between_and_held_outside():
    s = _schedule()
    x, u, k = s.at(s.fractions)
    np.testing.assert_array_equal(x, s.x_ref)
    np.testing.assert_array_equal(u, s.u_ref)
    np.testing.assert_array_equal(k, s.K)
    w = np.array([0.0, 0.25, 0.5, 0.9, 1.0])
    f = 0.4 + w * 0.6                                  # between breakpoints 1 and 2
    x, u, k = s.at(f)
    np.testing.assert_allclose(x, (1 - w)[:, None] * s.x_ref[1] + w[:, None] * s.x_ref[2], rtol=0, atol=1e-14)
    np.testing.assert_allclose(u, (1 - w)[:, None] * s.u_ref[1] + w[:, None] * s.u_ref[2], rtol=0, atol=1e-14)
    np.testing.assert_allclose(k, (1 - w)[:, None, None] * s.K[1] + w[:, None, None] * s.K[2], rtol=0, atol=1e-14)
    x, u, k = s.at([-0.5, 3.0])
    np.testing.assert_array_equal(k, s.K[[0, -1]])
    np.testing.assert_array_equal(x, s.x_ref[[0, -1]])


def test_the_law_is_u_ref_minus_k_times_the_state_error():
    s = _schedule()
    ctl = ScheduledController("c", 100.0, schedule=s, enable="liftoff", disable={"time": 100.0})
    ctl.reset(2)
    ctl.fraction = np.array([0.2, 0.7])
    x = np.array([[0.1, -0.2], [0.3, 0.05]])
    signals = {"pitch_angle": x[:, 0], "pitch_rate": x[:, 1]}
    out = ctl.law(1.0, signals, np.ones(2, bool))
    xr, ur, k = s.at(ctl.fraction)
    want = ur - np.einsum("nij,nj->ni", k, x - xr)
    np.testing.assert_allclose(out[:, 1:], want, rtol=1e-14)
    assert np.all(out[:, 0] == 0.0)


def test_accumulated_velocity_equals_the_closed_form_integral_of_the_specific_force():
    # constant thrust T from a mass m0 burning at mdot: ‖f‖ = T / (m0 − mdot t), ∫ = (T/mdot) ln(m0 / m)
    thrust, m0, mdot, rate = 1700.0, 22.0, 1.0, 200.0
    ctl = ScheduledController("c", rate, schedule=_schedule(), specific_force="truth")
    ctl.reset(1)
    times = np.arange(0.0, 2.0 + 1e-9, 1.0 / rate)
    for t in times:
        f = thrust / (m0 - mdot * t)
        sf = np.array([f * 0.6, 0.0, f * 0.8])                 # direction does not matter, its magnitude does
        truth = make_truth(1, t, phase=L.POWERED, specific_force_body=sf, quaternion=[1, 0, 0, 0])
        ctl.step(t, {"estimate": NavEstimate(t, truth.state), "truth": truth})
    exact = thrust / mdot * math.log(m0 / (m0 - mdot * times[-1]))
    assert ctl.accumulated.value[0] == pytest.approx(exact, rel=1e-7)
    assert ctl.fraction[0] == pytest.approx(exact / 300.0, rel=1e-7)


def test_accumulated_velocity_starts_at_lift_off_and_reads_the_imu_when_told():
    acc = AccumulatedVelocity()
    acc.reset(2)
    acc.update(0.0, np.array([[0, 0, 9.81]] * 2), np.array([False, True]))
    acc.update(1.0, np.array([[0, 0, 9.81], [0, 0, 30.0]]), np.array([False, True]))
    acc.update(2.0, np.array([[0, 0, 20.0], [0, 0, 30.0]]), np.array([True, True]))
    np.testing.assert_allclose(acc.value, [0.0, 0.5 * (9.81 + 30.0) + 30.0])
    ctl = ScheduledController("c", 100.0, schedule=_schedule(), specific_force="imu")
    assert ctl.inputs["imu"] is ImuSample
    ctl.reset(1)
    for t in (0.0, 0.5):
        truth = make_truth(1, t, phase=L.POWERED, specific_force_body=[0, 0, 1000.0])
        imu = ImuSample(t, np.zeros((1, 3)), np.array([[4.0, 0.0, 3.0]]))
        ctl.step(t, {"estimate": NavEstimate(t, truth.state), "truth": truth, "imu": imu})
    assert ctl.accumulated.value[0] == pytest.approx(2.5)      # the IMU's 5 m/s² for 0.5 s, not the truth's


def _fin_tabs_data() -> dict:
    data = yaml.safe_load(FIN_TABS.read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    return data


#: A hand-written roll-rate schedule: softer gain mid-flight where the dynamic pressure is highest.
HAND_WRITTEN = {
    "format": "gncsim-gain-schedule", "version": 1, "variable": "velocity_fraction",
    "accumulated_velocity_total_mps": 330.0, "states": ["roll_rate"], "axes": ["roll"],
    "breakpoints": [
        {"velocity_fraction": 0.0, "x_ref": [0.0], "u_ref": [0.0], "K": [[0.05]]},
        {"velocity_fraction": 0.5, "x_ref": [0.0], "u_ref": [0.0], "K": [[0.02]]},
        {"velocity_fraction": 1.0, "x_ref": [0.0], "u_ref": [0.0], "K": [[0.05]]},
    ],
}


def test_a_hand_written_schedule_file_flies_closed_loop_and_damps_the_roll(tmp_path):
    (tmp_path / "schedule.json").write_text(json.dumps(HAND_WRITTEN, indent=2))
    data = _fin_tabs_data()
    data["controller"] = {"type": "scheduled", "name": "roll", "rate_hz": 200, "schedule": "schedule.json"}
    path = tmp_path / "rocket.yaml"
    path.write_text(dump(data))
    loaded = load_rocket_file(path)
    model = build_model(loaded)
    software = build_flight_software(loaded, model)
    ctl = next(b for b in software.blocks if isinstance(b, ScheduledController))
    assert ctl.specific_force == "truth" and "imu" not in ctl.inputs
    controlled = simulate(build_plant(model), software, t_end=30.0)
    passive = simulate(build_plant(model), None, t_end=30.0)
    apogee = passive.summary()["apogee_time_s"]

    def peak(result):
        log = result.log[0, :result.log_rows[0]]
        t = log[:, 0]
        return np.degrees(np.abs(log[(t > 1.0) & (t < apogee), P]).max())

    assert peak(passive) > 100.0
    assert peak(controlled) < 0.5 * peak(passive)
    # on board, V_acc reaches about the 330 m/s the schedule was written for, and keeps rising to the drogue
    assert 0.9 < ctl.fraction[0] < 1.1


def test_an_inline_schedule_flies_like_the_file():
    data = _fin_tabs_data()
    data["controller"] = {"type": "scheduled", "name": "roll", "rate_hz": 200,
                          "schedule": {k: v for k, v in HAND_WRITTEN.items() if k not in ("format", "version")}}
    from gncsim.config.loader import validate_rocket_data, read_yaml_with_lines

    text = dump(data)
    d, lines = read_yaml_with_lines(text, "inline.yaml")
    loaded = validate_rocket_data(d, lines, "inline.yaml")
    software = build_flight_software(loaded, build_model(loaded))
    ctl = next(b for b in software.blocks if isinstance(b, ScheduledController))
    np.testing.assert_array_equal(ctl.schedule.K[:, 0, 0], [0.05, 0.02, 0.05])


def _bp(**change):
    doc = copy.deepcopy(HAND_WRITTEN)
    for key, value in change.items():
        where = doc
        parts = key.split(".")
        for p in parts[:-1]:
            where = where[int(p)] if p.isdigit() else where[p]
        if value is _DELETE:
            del where[parts[-1]]
        else:
            where[parts[-1]] = value
    return doc


_DELETE = object()

#: Bad schedule files by class: (document, field path, words in the message, (text on the line, occurrence)).
BAD_FILES = {
    "wrong format": (_bp(format="gncsim-schedule"), "format", "gncsim-gain-schedule", ('"format"', 0)),
    "no format": (_bp(format=_DELETE), None, "format", None),
    "future version": (_bp(version=2), "version", "less than or equal to 1", ('"version"', 0)),
    "wrong variable": (_bp(variable="time"), "variable", "velocity_fraction", ('"variable"', 0)),
    "unknown signal": (_bp(states=["roll_speed"]), "states[0]", "roll_rate", ('"roll_speed"', 0)),
    "unknown axis": (_bp(axes=["spin"]), "axes[0]", "roll", ('"spin"', 0)),
    "K of the wrong shape": (_bp(**{"breakpoints.1.K": [[0.1, 0.2]]}), "breakpoints[1].K", "K must be 1x1",
                             ('"K"', 1)),
    "x_ref of the wrong length": (_bp(**{"breakpoints.2.x_ref": [0.0, 1.0]}), "breakpoints[2].x_ref", "1 states",
                                  ('"x_ref"', 2)),
    "u_ref of the wrong length": (_bp(**{"breakpoints.0.u_ref": [0.0, 1.0]}), "breakpoints[0].u_ref", "1 axes",
                                  ('"u_ref"', 0)),
    "fractions that fall": (_bp(**{"breakpoints.2.velocity_fraction": 0.3}), "breakpoints[2].velocity_fraction",
                            "must rise", ('"velocity_fraction"', 3)),
    "repeated fraction": (_bp(**{"breakpoints.1.velocity_fraction": 0.0}), "breakpoints[1].velocity_fraction",
                          "must rise", ('"velocity_fraction"', 2)),
    "gain as text": (_bp(**{"breakpoints.1.K": [["0.1"]]}), "breakpoints[1].K[0][0]", "number", ('"0.1"', 0)),
    "no breakpoints": (_bp(breakpoints=[]), "breakpoints", "at least 1", ('"breakpoints"', 0)),
    "unknown key": (_bp(**{"breakpoints.0.gain": 1.0}), "breakpoints[0].gain", "unknown key", ('"gain"', 0)),
    "zero total velocity": (_bp(accumulated_velocity_total_mps=0.0), "accumulated_velocity_total_mps", "greater",
                            ('"accumulated_velocity_total_mps"', 0)),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_a_bad_schedule_file_is_refused_at_its_line_and_field(tmp_path, case):
    doc, field, words, needle = BAD_FILES[case]
    text = json.dumps(doc, indent=2)
    path = tmp_path / "schedule.json"
    path.write_text(text)
    with pytest.raises(GncsimInputError) as info:
        load_schedule(path)
    err = info.value
    assert err.file == str(path)
    assert err.field == field, err.format()
    assert words in err.message, err.format()
    if needle is not None:
        token, occurrence = needle
        want = [i + 1 for i, line in enumerate(text.splitlines()) if token in line][occurrence]
        assert err.line == want, (err.format(), want)


@pytest.mark.parametrize("text, words", [("{\"format\": ", "not valid JSON"), ('{"a": NaN}', "NaN"),
                                         ("[1, 2]", "mapping")])
def test_a_schedule_that_is_not_a_json_mapping_is_refused(tmp_path, text, words):
    path = tmp_path / "schedule.json"
    path.write_text(text)
    with pytest.raises(GncsimInputError, match=words):
        load_schedule(path)


@pytest.mark.parametrize("case", ["K of the wrong shape", "unknown signal", "missing file"])
def test_fly_with_a_bad_schedule_exits_2_with_one_line(tmp_path, case):
    data = _fin_tabs_data()
    data["controller"] = {"type": "scheduled", "name": "roll", "schedule": "schedule.json"}
    path = tmp_path / "rocket.yaml"
    text = dump(data)
    path.write_text(text)
    work = tmp_path / "work"
    work.mkdir()
    before = snapshot(work)
    if case == "missing file":
        out = invoke(["fly", path, "--json"], cwd=work)
        msg = assert_refused(out, path, key_lines(text)[("controller", "schedule")], "controller.schedule",
                             before=before, folder=work)
        assert "does not exist" in msg
        return
    doc, field, words, _ = BAD_FILES[case]
    (tmp_path / "schedule.json").write_text(json.dumps(doc, indent=2))
    out = invoke(["fly", path, "--json"], cwd=work)
    msg = assert_refused(out, tmp_path / "schedule.json", None, field, before=before, folder=work)
    assert words in msg


def test_an_inline_schedule_with_a_gain_of_the_wrong_shape_is_refused_at_its_line(tmp_path):
    data = _fin_tabs_data()
    inline = copy.deepcopy(HAND_WRITTEN)
    inline["breakpoints"][1]["K"] = [[0.1], [0.2]]
    data["controller"] = {"type": "scheduled", "name": "roll", "schedule": inline}
    path = tmp_path / "rocket.yaml"
    text = dump(data)
    path.write_text(text)
    work = tmp_path / "work"
    work.mkdir()
    where = ("controller", "schedule", "breakpoints", 1, "K")
    out = invoke(["fly", path, "--json"], cwd=work)
    msg = assert_refused(out, path, key_lines(text)[where], "controller.schedule.breakpoints[1].K",
                         before=snapshot(work), folder=work)
    assert "K must be 1x1" in msg


def test_with_an_imu_the_velocity_fraction_comes_from_its_accelerometer_in_flight(tmp_path):
    (tmp_path / "schedule.json").write_text(json.dumps(HAND_WRITTEN))
    imu = {"rate_hz": 100, "station": 1.6, "accelerometer": {"scale_factor": [0.01, 0.01, 0.01],
                                                            "bias_mps2": [0.05, 0.05, 0.05]}}
    values = {}
    for source in ("auto", "truth"):
        data = _fin_tabs_data()
        data["sensors"] = {"seed": 3, "imu": imu}
        data["controller"] = {"type": "scheduled", "name": "roll", "rate_hz": 200, "schedule": "schedule.json",
                              "specific_force": source, "disable": {"time": 15.0}}
        path = tmp_path / f"{source}.yaml"
        path.write_text(dump(data))
        loaded = load_rocket_file(path)
        model = build_model(loaded)
        software = build_flight_software(loaded, model)
        ctl = next(b for b in software.blocks if isinstance(b, ScheduledController))
        assert ctl.specific_force == ("imu" if source == "auto" else "truth")
        if source == "auto":
            assert any(c.consumer == "roll" and c.input == "imu" and c.producer == "imu"
                       for c in software.connections)
        simulate(build_plant(model), software, t_end=15.0)
        values[source] = ctl.accumulated.value[0]
    # a 1 % scale factor and a 0.05 m/s² bias: the IMU's V_acc within 1.5 % of the truth's
    assert values["auto"] == pytest.approx(values["truth"], rel=0.015)
    assert values["auto"] != values["truth"]
