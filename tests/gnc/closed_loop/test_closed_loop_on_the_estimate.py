"""The control examples closed on the EKF's estimate instead of the truth (rockets/*_ekf.yaml).

Each variant is the example with an IMU, a barometer and a GPS and ``navigation: {type: ekf}``; its
controller reads the filter's estimate. The same rocket without flight software shows what the
controller removes, and the estimate is checked against the truth the plant recorded, so a broken
filter (or a controller fed the truth by mistake) fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.flight.simulation import simulate
from gncsim.gnc.navigation import ErrorStateEkf
from tests.hostile_cases import ROCKETS
from tests.test_control_examples import _history  # time, true tilt and roll rate from the log

OMEGA = slice(10, 13)          # body rates in the plant's (and the estimate's) state layout


def _fly(name: str, control: bool, t_end: float):
    loaded = load_rocket_file(ROCKETS / f"{name}.yaml")
    model = build_model(loaded)
    software = build_flight_software(loaded, model) if control else None
    if software is not None:
        software.record = True
    return simulate(build_plant(model), software, t_end=t_end), software


def _estimated_and_true_rates(software):
    """Times, estimated and true body rates (deg/s) at every sample of the navigation block."""
    truth = {t: m["truth"] for t, m in software.records["plant"]}
    rows = [(t, m["estimate"].state[0, OMEGA], truth[t].state[0, OMEGA])
            for t, m in software.records["navigation"] if t in truth]
    t = np.array([r[0] for r in rows])
    return t, np.degrees(np.array([r[1] for r in rows])), np.degrees(np.array([r[2] for r in rows]))


def _navigation(software):
    return next(b for b in software.blocks if b.kind == "navigation")


@pytest.fixture(scope="module")
def fin_tab_flights():
    controlled, software = _fly("fin_tabs_114in_ekf", True, 22.0)
    passive, _ = _fly("fin_tabs_114in_ekf", False, 22.0)
    return controlled, passive, software


@pytest.mark.slow
def test_the_fin_tab_roll_controller_holds_the_roll_rate_on_the_ekf_estimate(fin_tab_flights):
    controlled, passive, software = fin_tab_flights
    assert isinstance(_navigation(software), ErrorStateEkf)
    assert load_rocket_file(ROCKETS / "fin_tabs_114in_ekf.yaml").config.environment.wind.turbulence.intensity > 0
    s, s0 = controlled.summary(), passive.summary()
    t, _, p = _history(controlled)
    t0, _, p0 = _history(passive)
    after = (t > s["rail_exit_time_s"] + 0.5) & (t < s["apogee_time_s"])
    after0 = (t0 > s0["rail_exit_time_s"] + 0.5) & (t0 < s0["apogee_time_s"])
    assert np.abs(p0[after0]).max() > 100.0          # open loop: the 0.2° build cant spins it up
    assert np.abs(p[after]).max() < 5.0              # closed on the estimate: held
    assert np.sqrt(np.mean(p[after & (t > 5.0)] ** 2)) < 1.0


@pytest.mark.slow
def test_the_roll_rate_the_fin_tab_controller_reads_is_the_filters_and_tracks_the_truth(fin_tab_flights):
    controlled, _, software = fin_tab_flights
    s = controlled.summary()
    t, est, true = _estimated_and_true_rates(software)
    ascent = (t > s["rail_exit_time_s"]) & (t < s["apogee_time_s"])
    error = est[ascent, 0] - true[ascent, 0]
    # the gyro's 0.05 °/s bias is estimated on the pad; what is left is its white noise (0.07 °/s a sample at
    # 200 Hz), its quantum and the filter's bias residual: small against the 5 °/s the loop holds
    assert np.abs(error).max() < 1.5 and np.sqrt(np.mean(error ** 2)) < 0.3
    assert 0.0 < np.abs(error).mean()                # an estimate, not the truth passed through
    m = software.blocks[[b.name for b in software.blocks].index("navigation_error")].metrics(0)
    assert m["apogee_attitude_error_deg"] < 2.0 and m["apogee_position_error_m"] < 5.0


@pytest.fixture(scope="module")
def tvc_flights():
    controlled, software = _fly("tvc_model_ekf", True, 8.0)
    passive, _ = _fly("tvc_model_ekf", False, 8.0)
    return controlled, passive, software


@pytest.mark.slow
def test_the_tvc_holds_the_attitude_within_2_degrees_during_the_burn_on_the_ekf_estimate(tvc_flights):
    controlled, passive, software = tvc_flights
    assert isinstance(_navigation(software), ErrorStateEkf)
    burnout = controlled.plant.model.rocket.motor.burn_time
    t, tilt, _ = _history(controlled)
    t0, tilt0, _ = _history(passive)
    assert tilt0[t0 < burnout].max() > 20.0           # open loop: unstable, it tilts over in the burn
    burn = t < burnout
    assert tilt[burn].max() < 2.0
    ctl = next(b for b in software.blocks if b.kind == "controller")
    assert ctl.metrics(0)["attitude_error_max_deg"] < 2.0
    # the tilt the controller closed on is the filter's: its attitude error at apogee is small but not zero
    m = next(b for b in software.blocks if b.name == "navigation_error").metrics(0)
    assert 0.0 < m["apogee_attitude_error_deg"] < 2.0
