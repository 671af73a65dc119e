"""The flight loop's compiled runs through the servo-only instants fly the Python loop's flights bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.flight import servo_stretch as S
from gncsim.flight.simulation import simulate
from gncsim.gnc.software import FlightSoftware

from tests.conftest import ROCKETS


def _rocket(tmp_path, name, edit=None, sections=None):
    """A rocket of ``rockets/`` (its actuator edited by ``edit``, top-level ``sections`` set), loaded, with its model."""
    path = ROCKETS / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    data["motor"]["file"] = str(path.parent / data["motor"]["file"])
    if edit:
        data["actuators"][0].update(edit)
    data.update(sections or {})
    out = tmp_path / f"{name}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    loaded = load_rocket_file(out)
    return loaded, build_model(loaded)


class _Spy:
    """Counts the compiled runs, their servo steps, and the runs that ended at an instant only the servos were due
    (a step the run left to the Python loop)."""

    def __init__(self, monkeypatch):
        self.runs = self.steps = self.handed_back = 0
        real = S.ServoStretch.run

        def run(stretch, *args):
            t, running = real(stretch, *args)
            self.runs += 1
            self.steps += int(stretch._result[S.R_STEPS])
            if running and t < args[1] - 1e-9 and stretch.schedule.next_time <= t + 1e-9 < stretch._t_other():
                self.handed_back += 1
            return t, running

        monkeypatch.setattr(S.ServoStretch, "run", run)


def _fly(loaded, model, n=1, record=False):
    software = build_flight_software(loaded, model)
    if record:
        software = FlightSoftware(software.blocks, record=True)
    result = simulate(build_plant(model, n), software, log=True)
    return result, software


def _same(a, b):
    (ra, sa), (rb, sb) = a, b
    for name in ("states", "phases", "events", "log", "log_rows"):
        x, y = getattr(ra, name), getattr(rb, name)
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), f"{name} differs"
    for i in range(ra.states.shape[0]):
        assert sa.metrics(i) == sb.metrics(i)


def _without_stretch(monkeypatch):
    monkeypatch.setattr(S.ServoStretch, "for_loop", classmethod(lambda cls, *a: None))


#: IMU, barometer, GPS and EKF, roll PID at 200 Hz, tabs at 400 Hz: every other servo instant is the servo's alone
EKF_ROCKET = "fin_tabs_114in_ekf"


@pytest.mark.parametrize("edit", [
    None,
    {"rate_limit_deg": 5.0},       # a slow servo: it slews, and stops slewing within steps
    {"time_constant": 0.0},        # an ideal servo (its rate limit only)
    {"backlash_deg": 0.3},         # play in the output shaft
])
def test_the_compiled_runs_fly_the_python_loops_flight_bit_for_bit(edit, tmp_path, monkeypatch):
    loaded, model = _rocket(tmp_path, EKF_ROCKET, edit)
    spy = _Spy(monkeypatch)
    fast = _fly(loaded, model)
    assert spy.steps > 4000  # nearly half the 8900 servo instants were flown in the compiled runs
    with monkeypatch.context() as m:
        _without_stretch(m)
        slow = _fly(loaded, model)
    _same(fast, slow)
    if edit == {"rate_limit_deg": 5.0}:
        assert spy.handed_back > 0  # the steps whose decay NumPy alone gives went to the Python loop


@pytest.mark.parametrize("name, navigation", [
    ("fin_tabs_114in", None),             # truth navigation at the servos' 400 Hz, the roll PID at 200 Hz
    ("fin_tabs_114in_attitude", None),    # three PID loops
    # at 75 Hz the navigation samples between the servos. and the controller.s instants: the controller reads
    # an estimate made within a run
    ("fin_tabs_114in", {"type": "truth", "rate_hz": 75}),
])
def test_a_truth_navigation_samples_within_the_runs_bit_for_bit(name, navigation, tmp_path, monkeypatch):
    """The runs take the servo and truth-navigation samples between the controller's, and the controller reads
    the estimate the Python loop would give it."""
    loaded, model = _rocket(tmp_path, name, sections={"navigation": navigation} if navigation else None)
    spy = _Spy(monkeypatch)
    fast = _fly(loaded, model)
    assert spy.steps > 4000
    with monkeypatch.context() as m:
        _without_stretch(m)
        slow = _fly(loaded, model)
    _same(fast, slow)


def test_a_batch_of_different_flights_is_flown_alike(tmp_path, monkeypatch):
    """Three flights of one batch, each with its own wind, going under their parachutes at their own instants."""
    from gncsim.dispersion.batch import evaluate_batch
    from gncsim.dispersion.runner import design
    from gncsim.dispersion.study import load_study

    study = load_study(ROCKETS / "fin_tabs_114in_ekf_montecarlo.yaml")
    values, seeds = design(study, 3, 8)
    spy = _Spy(monkeypatch)
    fast = evaluate_batch(study, np.arange(3), values, seeds)
    assert spy.steps > 3000
    with monkeypatch.context() as m:
        _without_stretch(m)
        slow = evaluate_batch(study, np.arange(3), values, seeds)
    assert len(set(np.asarray(fast["apogee_m"]).tolist())) == 3
    for key in slow:
        np.testing.assert_array_equal(np.asarray(fast[key]), np.asarray(slow[key]), err_msg=key)


@pytest.mark.parametrize("edit", [{"deadband_deg": 0.05}, {"order": 2}])
def test_servos_the_runs_do_not_model_take_the_python_loop(edit, tmp_path):
    loaded, model = _rocket(tmp_path, EKF_ROCKET, edit)
    software = build_flight_software(loaded, model)
    assert S.ServoStretch.for_loop(software, software.start(1), fin_loads=False) is None


def test_records_take_the_python_loop(tmp_path, monkeypatch):
    loaded, model = _rocket(tmp_path, EKF_ROCKET)
    software = FlightSoftware(build_flight_software(loaded, model).blocks, record=True)
    assert S.ServoStretch.for_loop(software, software.start(1), fin_loads=False) is None
    software = build_flight_software(loaded, model)
    assert S.ServoStretch.for_loop(software, software.start(1), fin_loads=False) is not None


def test_a_wrapped_servo_step_takes_the_python_loop(tmp_path):
    loaded, model = _rocket(tmp_path, EKF_ROCKET)
    software = build_flight_software(loaded, model)
    tabs = next(b for b in software.blocks if b.name == "tabs")
    real = tabs.step
    tabs.step = lambda t, inputs: real(t, inputs)  # a team's wrapper, say, logging the servo
    assert S.ServoStretch.for_loop(software, software.start(1), fin_loads=False) is None


def test_a_full_table_of_step_lengths_hands_the_unknown_steps_to_the_python_loop(tmp_path, monkeypatch):
    """With room for one step length only, the steps of the others are the Python loop's, and the flight is the same."""
    loaded, model = _rocket(tmp_path, EKF_ROCKET)
    monkeypatch.setattr(S, "TABLE_SIZE", 1)
    spy = _Spy(monkeypatch)
    fast = _fly(loaded, model)
    assert spy.runs > 1000 and spy.handed_back > 1000
    with monkeypatch.context() as m:
        _without_stretch(m)
        slow = _fly(loaded, model)
    _same(fast, slow)
