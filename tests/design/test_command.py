"""``gncsim design``: outputs, the schedule it writes flown closed loop, bad input (exit 2), failures (exit 1)."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import yaml

from gncsim.gnc.controllers import load_schedule
from tests.hostile_cases import DATA, assert_refused, dump, invoke, key_lines, snapshot

from .conftest import FIN_TABS


def _data() -> dict:
    data = yaml.safe_load(FIN_TABS.read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    return data


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    """The example designed by the command line: (folder, summary)."""
    work = tmp_path_factory.mktemp("design")
    path = work / "rocket.yaml"
    path.write_text(dump(_data()))
    out = invoke(["design", path, "--json", "--plots", "--out", work / "out"], cwd=work)
    assert out.code == 0, out.stderr
    return work / "out", json.loads(out.stdout)


def test_design_writes_the_reference_the_schedule_the_summary_and_the_plots(designed):
    folder, summary = designed
    for name in ("reference.parquet", "reference.csv", "schedule.json", "summary.json", "controller.yaml",
                 "reference.png", "gains_poles.png", "bode_00.png", "bode_09.png"):
        assert (folder / name).is_file(), name
    assert summary["converged"] and summary["max_defect"] < 1e-6
    assert summary["segments"] == 80 and len(summary["breakpoints"]) == 10
    # the example's mesh: the continuous model flown with the optimal control stays within 1 % (0.0062 measured)
    assert summary["forward_integration_max_error"] < 0.01
    assert summary["drift_m"] < 0.3 * summary["open_loop_drift_m"]
    for b in summary["breakpoints"]:
        assert max(p[0] for p in b["poles"]) < 0.0
        assert len(b["hankel_kept"]) == 2 and len(b["hankel_dropped"]) == 1
        assert 0.99 < b["sampled_radius"] < 1.0            # stable with the 10 ms servo at 200 Hz
    fr = [b["velocity_fraction"] for b in summary["breakpoints"]]
    assert np.all(np.diff(fr) > 0) and fr[-1] == pytest.approx(0.95)
    # the reference table: V_acc rises to V at apogee, the fraction to 1
    csv = np.genfromtxt(folder / "reference.csv", delimiter=",", names=True)
    assert np.all(np.diff(csv["accumulated_velocity_mps"]) >= 0)
    assert csv["velocity_fraction"][-1] == pytest.approx(1.0)
    assert csv["accumulated_velocity_mps"][-1] == pytest.approx(summary["accumulated_velocity_total_mps"])


def test_the_schedule_is_contract_c4_and_its_gains_are_the_summary_s(designed):
    folder, summary = designed
    doc = json.loads((folder / "schedule.json").read_text())
    assert doc["format"] == "gncsim-gain-schedule" and doc["version"] == 1
    s = load_schedule(folder / "schedule.json")
    assert s.states == ("roll_angle", "roll_rate", "pitch_angle", "pitch_rate", "yaw_angle", "yaw_rate")
    assert s.axes == ("roll", "pitch", "yaw")
    for j, b in enumerate(summary["breakpoints"]):
        np.testing.assert_allclose(s.K[j, 2, 4:], b["K"])          # yaw: the designed gain
        np.testing.assert_allclose(s.K[j, 1, 2:4], b["K"])         # pitch: the same gain
        np.testing.assert_allclose(s.K[j, 0, :2], b["roll"]["K"])  # roll: the breakpoint's roll LQR
        np.testing.assert_allclose(s.u_ref[j, 0], b["roll"]["trim_rad"])
        assert max(p[0] for p in b["roll"]["poles"]) < 0.0
        assert b["roll"]["sampled_radius"] < 1.0 and b["roll"]["sampled_radius_delayed"] < 1.0
        assert b["roll"]["phase_margin_deg"] > 60.0
        # the trim cancels the canted fins' roll: about −0.9° of tab for the 0.2° of fin cant
        assert -1.0 < math.degrees(b["roll"]["trim_rad"]) < -0.8
    assert np.all(s.K[:, 0, 2:] == 0.0) and np.all(s.K[:, 1:, :2] == 0.0)     # roll decoupled from pitch and yaw


def _peak_roll_rate_deg_s(result):
    from gncsim.dynamics import layout as L

    log = result.log[0, :result.log_rows[0]]
    t = log[:, 0]
    k = (t > result.event("rail_exit_time", 0)) & (t < result.event("apogee_time", 0))
    return float(np.degrees(np.abs(log[k, L.LOG_COLUMNS.index("p_radps")])).max())


@pytest.mark.parametrize("wind", [False, True])
def test_the_designed_roll_gains_hold_the_roll_rate_against_the_fixed_ones_and_open_loop(designed, tmp_path, wind):
    from gncsim.build import build_flight_software, build_model, build_plant
    from gncsim.config.loader import load_rocket_file
    from gncsim.flight.simulation import simulate

    folder, _ = designed
    doc = json.loads((folder / "schedule.json").read_text())
    fixed = copy.deepcopy(doc)                      # what design.gains.roll: [0.5, 0.05] writes
    for b in fixed["breakpoints"]:
        b["K"][0][:2] = [0.5, 0.05]
        b["u_ref"][0] = 0.0
    (tmp_path / "fixed.json").write_text(json.dumps(fixed))
    peaks = {}
    for name, schedule in (("designed", folder / "schedule.json"), ("fixed", tmp_path / "fixed.json"), ("open", None)):
        data = _data()
        del data["design"]
        if not wind:
            del data["environment"]["wind"]
        if schedule is None:
            del data["controller"], data["actuators"]
        else:
            data["controller"] = yaml.safe_load((folder / "controller.yaml").read_text())["controller"]
            data["controller"]["schedule"] = str(schedule)
        path = tmp_path / f"{name}.yaml"
        path.write_text(dump(data))
        model = build_model(load_rocket_file(path))
        software = build_flight_software(load_rocket_file(path), model) if schedule is not None else None
        peaks[name] = _peak_roll_rate_deg_s(simulate(build_plant(model), software))
    # measured (°/s): still air 1.6 designed, 7.6 fixed, 282 open loop; turbulent wind 26.1, 16.1, 283 (the wind's
    # peak is a transient at 2.36 s; the rms is 1.7 designed against 1.9 fixed)
    assert peaks["open"] > 250.0
    if wind:
        assert peaks["designed"] < 30.0 and peaks["fixed"] < 30.0
    else:
        assert peaks["designed"] < 2.5 and peaks["designed"] < 0.3 * peaks["fixed"]


def test_on_a_navigation_estimate_the_roll_loop_must_survive_a_sample_of_delay(tmp_path):
    # the EKF variant with roll weights whose loop is stable sampled but not one sample late (radius 1.08): flown on
    # the estimate such gains lose the roll axis (peak |p| 560 °/s), so the design refuses them there
    ekf = FIN_TABS.parent / "fin_tabs_114in_ekf.yaml"
    data = yaml.safe_load(ekf.read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    gains = data["design"]["gains"]
    gains.pop("roll", None)
    gains["roll_weights"] = {"Q": [[1.0, 0.0], [0.0, 0.01]], "R": [[4.0]]}
    path = tmp_path / "rocket.yaml"
    path.write_text(dump(data))
    out = invoke(["design", path, "--out", tmp_path / "out"], cwd=tmp_path)
    assert out.code == 1, out.stderr
    assert "one sample late" in out.stderr and "spectral radius 1.0" in out.stderr and "Traceback" not in out.stderr


def test_on_a_navigation_estimate_the_pitch_and_yaw_loop_must_survive_a_sample_of_delay(tmp_path):
    # the EKF variant with the previous yaw weights (R = 1): stable sampled (radius 0.9999) but not one sample late
    # (1.037 at peak q̄); flown on the EKF such gains grow into a limit cycle that holds the shared tabs at their
    # limits (27 % of the burn and coast saturated) and lose roll (peak |p| 124 °/s), so the design refuses them there
    ekf = FIN_TABS.parent / "fin_tabs_114in_ekf.yaml"
    data = yaml.safe_load(ekf.read_text())
    data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
    data["design"]["gains"]["weights"]["R"] = [[1.0]]
    path = tmp_path / "rocket.yaml"
    path.write_text(dump(data))
    out = invoke(["design", path, "--out", tmp_path / "out"], cwd=tmp_path)
    assert out.code == 1, out.stderr
    assert "(yaw," in out.stderr and "one sample late" in out.stderr and "spectral radius 1.03" in out.stderr
    assert "Traceback" not in out.stderr


def _tilt_error_deg(result, reference_csv, heading):
    from gncsim.dynamics import layout as L
    from gncsim.gnc.controllers.signals import dcm_bi_batch

    ref = np.genfromtxt(reference_csv, delimiter=",", names=True)
    log = result.log[0, :result.log_rows[0]]
    t = log[:, 0]
    k = (t > result.event("rail_exit_time", 0)) & (t < result.event("apogee_time", 0))
    xb = dcm_bi_batch(log[k][:, [L.LOG_COLUMNS.index(c) for c in ("q0", "q1", "q2", "q3")]])[:, 0, :]
    th = np.interp(t[k], ref["time_s"], ref["theta_rad"])
    xr = np.sin(th)[:, None] * heading + np.cos(th)[:, None] * np.array([0.0, 0.0, 1.0])
    return np.degrees(np.arccos(np.clip(np.einsum("ni,ni->n", xb, xr), -1.0, 1.0)))


def test_the_designed_schedule_flies_and_tracks_the_reference_in_the_turbulent_wind(designed, tmp_path):
    from gncsim.build import build_flight_software, build_model, build_plant
    from gncsim.config.loader import load_rocket_file
    from gncsim.flight.simulation import simulate

    folder, _ = designed
    data = _data()
    del data["design"]
    data["controller"] = yaml.safe_load((folder / "controller.yaml").read_text())["controller"]
    data["controller"]["schedule"] = str(folder / "schedule.json")
    path = tmp_path / "scheduled.yaml"
    path.write_text(dump(data))
    loaded = load_rocket_file(path)
    model = build_model(loaded)
    closed = simulate(build_plant(model), build_flight_software(loaded, model))
    opened = simulate(build_plant(model), None)
    heading = np.array([1.0, 0.0, 0.0])                      # the rail points east
    e_closed = _tilt_error_deg(closed, folder / "reference.csv", heading)
    e_open = _tilt_error_deg(opened, folder / "reference.csv", heading)
    rms = lambda e: float(np.sqrt(np.mean(e ** 2)))          # noqa: E731
    # measured: 1.1° rms (4.8° peak) closed loop, 30.5° rms open loop
    assert rms(e_closed) < 2.0 and e_closed.max() < 8.0
    assert rms(e_open) > 10.0
    assert closed.summary()["apogee_m"] > 0.97 * opened.summary()["apogee_m"]


def _refuse(tmp_path, change, where, words):
    data = _data()
    change(data)
    text = dump(data)
    path = tmp_path / "rocket.yaml"
    path.write_text(text)
    work = tmp_path / "work"
    work.mkdir()
    before = snapshot(work)
    out = invoke(["design", path, "--json"], cwd=work)
    field = "".join(f"[{p}]" if isinstance(p, int) else ("." if i else "") + p for i, p in enumerate(where))
    msg = assert_refused(out, path, key_lines(text)[where], field, before=before, folder=work)
    assert words in msg, msg


def _set(path, value):
    def change(data):
        d = data
        for p in path[:-1]:
            d = d[p]
        if value is None:
            del d[path[-1]]
        else:
            d[path[-1]] = copy.deepcopy(value)
    return change


BAD = {
    "too few segments": (_set(("design", "segments"), 2), ("design", "segments"), "greater than or equal to 4"),
    "segments as text": (_set(("design", "segments"), "fifty"), ("design", "segments"), "integer"),
    "unknown key": (_set(("design", "segment"), 50), ("design", "segment"), "unknown key"),
    "negative weight": (_set(("design", "objective", "drift"), -1.0), ("design", "objective", "drift"), "greater"),
    "Q of the wrong shape": (_set(("design", "gains", "weights", "Q"), [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
                             ("design", "gains", "weights", "Q"), "Q must be 2x2"),
    "R of the wrong shape": (_set(("design", "gains", "weights", "R"), [[1, 0], [0, 1]]),
                             ("design", "gains", "weights", "R"), "R must be 1x1"),
    "Q not positive semi-definite": (_set(("design", "gains", "weights", "Q"), [[-1, 0], [0, 1]]),
                                     ("design", "gains", "weights", "Q"), "positive semi-definite"),
    "R zero": (_set(("design", "gains", "weights", "R"), [[0.0]]), ("design", "gains", "weights", "R"), "positive"),
    "alpha limit out of range": (_set(("design", "constraints", "max_alpha_deg"), 90),
                                 ("design", "constraints", "max_alpha_deg"), "less than or equal to 30"),
    "gain function that cannot be imported": (_set(("design", "gains", "python"), "no_such_team.gains:k"),
                                              ("design", "gains", "python"), "no_such_team"),
    "no design section": (_set(("design",), None), ("name",), "no design: section"),
    "no fin servos": (lambda d: (d.pop("actuators"), d.pop("controller")), ("design",), "fin servos"),
    "roll Q of the wrong shape": (_set(("design", "gains", "roll_weights", "Q"), [[1.0]]),
                                  ("design", "gains", "roll_weights", "Q"), "Q must be 2x2 (roll_angle, roll_rate)"),
    "roll R zero": (_set(("design", "gains", "roll_weights", "R"), [[0.0]]),
                    ("design", "gains", "roll_weights", "R"), "positive"),
    "roll Q not positive semi-definite": (_set(("design", "gains", "roll_weights", "Q"), [[1, 2], [2, 1]]),
                                          ("design", "gains", "roll_weights", "Q"), "positive semi-definite"),
    "fixed roll gains and roll weights": (_set(("design", "gains", "roll"), [0.5, 0.05]), ("design", "gains"),
                                          "not both"),
    "tabs with no roll authority": (_set(("actuators", 0, "mixer"), [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0],
                                                                    [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]),
                                    ("design", "gains", "roll_weights"), "no roll authority"),
    "negative fixed roll gain": (lambda d: (d["design"]["gains"].pop("roll_weights"),
                                            _set(("design", "gains", "roll"), [-0.5, 0.05])(d)),
                                 ("design", "gains", "roll", 0), "greater than or equal to 0"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_a_malformed_design_section_exits_2_at_its_line(tmp_path, case):
    change, where, words = BAD[case]
    if case == "no design section":
        # no section to point at: the message names the file and the missing section
        data = _data()
        change(data)
        path = tmp_path / "rocket.yaml"
        path.write_text(dump(data))
        out = invoke(["design", path], cwd=tmp_path)
        assert out.code == 2 and words in out.stderr and "Traceback" not in out.stderr
        return
    _refuse(tmp_path, change, where, words)


@pytest.mark.parametrize("change, words", [
    (_set(("design", "gains", "weights", "Q"), [[0.0, 0.0], [0.0, 0.0]]), "breakpoint 0"),
    # a roll-rate weight that makes the roll loop too fast for the 10 ms servo at 200 Hz (flown, it loses the roll)
    (_set(("design", "gains", "roll_weights", "Q"), [[1.0, 0.0], [0.0, 0.16]]), "roll, with the 10 ms servo lag"),
    (lambda d: (_set(("design", "target_apogee_m"), 20000.0)(d), _set(("design", "solver"), {"max_iterations": 60})(d)),
     "IPOPT"),
])
def test_an_unstable_breakpoint_or_an_infeasible_problem_exits_1_and_keeps_the_last_iterate(tmp_path, change,
                                                                                           words):
    data = _data()
    change(data)
    path = tmp_path / "rocket.yaml"
    path.write_text(dump(data))
    out = invoke(["design", path, "--out", tmp_path / "out"], cwd=tmp_path)
    assert out.code == 1, out.stderr
    assert words in out.stderr and "Traceback" not in out.stderr
    assert (tmp_path / "out" / "last_iterate.csv").is_file()
    if words == "IPOPT":
        assert "target_apogee_m" in out.stderr                 # the constraint that is active
    elif words == "breakpoint 0":
        assert "unstable" in out.stderr and "pole" in out.stderr
    else:
        assert "unstable" in out.stderr and "spectral radius" in out.stderr


def test_fixed_roll_gains_replace_the_roll_design(tmp_path):
    data = _data()
    gains = data["design"]["gains"]
    del gains["roll_weights"]
    gains["roll"] = [0.4, 0.03]
    path = tmp_path / "rocket.yaml"
    path.write_text(dump(data))
    out = invoke(["design", path, "--json", "--out", tmp_path / "out"], cwd=tmp_path)
    assert out.code == 0, out.stderr
    s = load_schedule(tmp_path / "out" / "schedule.json")
    np.testing.assert_array_equal(s.K[:, 0, :2], np.tile([0.4, 0.03], (s.K.shape[0], 1)))
    assert np.all(s.u_ref[:, 0] == 0.0)                        # no trim with fixed gains
    assert all("roll" not in b for b in json.loads(out.stdout)["breakpoints"])


def test_write_puts_the_scheduled_controller_into_the_rocket_file(tmp_path):
    from gncsim.config.loader import load_rocket_file
    from gncsim.design.pipeline import with_controller_section

    text = "name: x\ncontroller:\n  type: pid\n  loops:\n    - {axis: roll}\n# next\nsimulation: {dt: 0.01}\n"
    out = with_controller_section(text, "controller:\n  type: scheduled\n")
    assert out == "name: x\ncontroller:\n  type: scheduled\n\n# next\nsimulation: {dt: 0.01}\n"
    assert with_controller_section("name: x\n", "controller: {}\n") == "name: x\n\ncontroller: {}\n"
    path = tmp_path / "rocket.yaml"
    path.write_text(dump(_data()))
    out = invoke(["design", path, "--write", "--out", tmp_path / "designs"], cwd=tmp_path)
    assert out.code == 0, out.stderr
    c = load_rocket_file(path).config.controller
    assert c.type == "scheduled" and c.schedule == "designs/schedule.json" and c.rate_hz == 200


def test_the_designed_schedule_on_the_ekf_estimate_holds_roll_and_tracks_like_truth_navigation(designed, tmp_path):
    # the EKF variant with its controller replaced by the designed schedule at 200 Hz, exactly as
    # benchmarks/closed_loop_montecarlo.py builds it, in still air, against the same schedule on truth navigation
    from gncsim.build import build_flight_software, build_model, build_plant
    from gncsim.config.loader import load_rocket_file
    from gncsim.flight.simulation import simulate

    folder, summary = designed
    assert all(b["sampled_radius_delayed"] < 1.0 for b in summary["breakpoints"])
    flights = {}
    for nav in ("ekf", "truth"):
        data = yaml.safe_load((FIN_TABS.parent / "fin_tabs_114in_ekf.yaml").read_text())
        data["motor"]["file"] = str(DATA / data["motor"]["file"].removeprefix("data/"))
        del data["design"], data["environment"]["wind"]
        if nav == "truth":
            del data["sensors"], data["navigation"]
        data["controller"] = {"type": "scheduled", "name": "attitude", "rate_hz": 200, "enable": "rail_exit",
                              "disable": "apogee", "schedule": str(folder / "schedule.json")}
        path = tmp_path / f"{nav}.yaml"
        path.write_text(dump(data))
        loaded = load_rocket_file(path)
        model = build_model(loaded)
        flights[nav] = simulate(build_plant(model), build_flight_software(loaded, model))
    heading = np.array([1.0, 0.0, 0.0])
    tilt = {k: _tilt_error_deg(r, folder / "reference.csv", heading) for k, r in flights.items()}
    rms = {k: float(np.sqrt(np.mean(e ** 2))) for k, e in tilt.items()}
    peak_p = {k: _peak_roll_rate_deg_s(r) for k, r in flights.items()}
    # measured: peak |p| 39.9 °/s on the EKF (124 °/s with the previous yaw weights, R = 1), 1.3 °/s on truth; tilt
    # from the reference 1.21° rms (5.1° peak) on the EKF, 1.22° (5.2°) on truth navigation
    assert peak_p["truth"] < 2.5
    assert peak_p["ekf"] < 50.0
    assert rms["ekf"] < 2.0 and tilt["ekf"].max() < 8.0
    assert abs(rms["ekf"] - rms["truth"]) < 0.5
