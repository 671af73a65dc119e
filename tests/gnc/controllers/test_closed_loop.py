"""Closed loop in the plant: a roll-rate PID through servo fins cancels Calisto's canted-fin spin."""

from __future__ import annotations

import math

import numpy as np

from gncsim.build import build_plant
from gncsim.dynamics import layout as L
from gncsim.flight.simulation import simulate
from gncsim.gnc.actuators import FinServoActuator
from gncsim.gnc.blocks import TruthNavigation
from gncsim.gnc.controllers import PIDController
from gncsim.gnc.software import FlightSoftware

P = L.LOG_COLUMNS.index("p_radps")


def _roll_rate(result):
    log = result.log[0, :result.log_rows[0]]
    return log[:, 0], log[:, P]


def test_roll_rate_pid_through_servo_fins_holds_the_roll_rate_near_zero(calisto_model):
    theta = calisto_model.rocket.geometry.fin_sets[0].angles
    fins = FinServoActuator("fins", 400.0, n_fins=4, panels=range(4), theta=theta, time_constant=0.01,
                            rate_limit=math.radians(300.0), max_deflection=math.radians(5.0))
    pid = PIDController("roll", 200.0, loops=[{"axis": "roll", "signal": "roll_rate", "kp": 3e-3, "ki": 0.05,
                                               "output_limit": math.radians(5.0)}])
    sw = FlightSoftware([TruthNavigation("navigation", 200.0), pid, fins], record=False)
    t, p = _roll_rate(simulate(build_plant(calisto_model), sw, t_end=20.0))
    t0, p0 = _roll_rate(simulate(build_plant(calisto_model), None, t_end=20.0))
    apogee = 15.0
    assert np.abs(p0[(t0 > 2.0) & (t0 < apogee)]).max() > 10.0     # uncontrolled: the 0.5° cant spins it up
    assert np.abs(p[(t > 2.0) & (t < apogee)]).max() < math.radians(5.0)
    # settled: the servo deflection cancels the cant
    assert np.abs(p[(t > 5.0) & (t < apogee)]).max() < 1e-3
