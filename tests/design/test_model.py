"""The casadi design model against the compiled 6-DOF plant: derivatives, and the whole zero-control flight."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gncsim.design.linearise import plant_derivative
from gncsim.design.model import embed_state, project_state

from .conftest import FIN_TABS

STATES = [  # (s, h, u, v, θ, r, m), command, time, powered
    ([100.0, 1800.0, 250.0, 3.0, 0.06, 0.1, 21.0], 0.02, 1.5, True),
    ([20.0, 1450.0, 60.0, -1.0, 0.05, -0.3, 22.2], -0.1, 0.6, True),
    ([300.0, 3000.0, 100.0, 1.3, 0.1, 0.01, 19.6], -0.01, 10.0, False),
    ([350.0, 3600.0, 20.0, 1.3, 0.9, 0.01, 19.5], 0.05, 20.0, False),
]


@pytest.mark.parametrize("x, u, t, powered", STATES)
def test_the_casadi_model_is_the_compiled_plant_in_the_plane(fin_tabs, x, u, t, powered):
    _, _, plant, pm, _ = fin_tabs
    want = plant_derivative(plant, pm, x, u, t, powered)
    got = pm.derivative(x, u, t, powered)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


def test_embedding_and_projection_are_inverse(fin_tabs):
    _, _, plant, pm, _ = fin_tabs
    for x, *_ in STATES:
        np.testing.assert_allclose(project_state(embed_state(x, plant.params[0], pm.heading), pm.heading)[0], x,
                                   rtol=0, atol=1e-10)


def _fly_model(pm, ol):
    """The casadi model from rail exit with zero command: burn, then coast to apogee (vertical velocity zero)."""
    x0 = ol.state_at(ol.rail_exit_time)
    burn = solve_ivp(lambda t, y: pm.derivative(y, 0.0, t, True), (ol.rail_exit_time, pm.burnout), x0,
                     method="DOP853", rtol=1e-9, atol=1e-9, dense_output=True)
    apogee = lambda t, y: y[2] * math.cos(y[4]) - y[3] * math.sin(y[4])  # noqa: E731
    apogee.terminal, apogee.direction = True, -1
    coast = solve_ivp(lambda t, y: pm.derivative(y, 0.0, t, False), (pm.burnout, pm.burnout + 100.0),
                      burn.y[:, -1], method="DOP853", rtol=1e-9, atol=1e-9, events=apogee, dense_output=True)
    return burn, coast


def test_with_zero_control_the_model_and_the_6dof_plant_agree_on_apogee_and_trajectory(fin_tabs):
    _, _, _, pm, ol = fin_tabs
    burn, coast = _fly_model(pm, ol)
    t_apo = coast.t_events[0][0]
    h_apo = coast.y_events[0][0][1]
    ground = ol.states[0, 2]
    # apogee height above the site within 1 % (measured: 0.3 mm of 2272 m) and its time within 1 % (1 ms)
    assert abs((h_apo - ground) - (ol.apogee_height - ground)) < 1e-4 * (ol.apogee_height - ground)
    assert abs(t_apo - ol.apogee_time) < 1e-3 * ol.apogee_time
    # the trajectory up to 90 % of the time to apogee: height within 5 cm, distance along the heading within
    # 1 cm, tilt within 0.001° (measured 0.3 mm, 4 µm, 3e-5°: the spin of the canted fins, which the planar
    # model leaves out, does not couple into the plane)
    t = ol.t[(ol.t > ol.rail_exit_time) & (ol.t < 0.9 * t_apo)]
    x = np.vstack([burn.sol(tt) if tt <= pm.burnout else coast.sol(tt) for tt in t])
    ref = np.array([ol.state_at(tt) for tt in t])
    assert np.abs(x[:, 1] - ref[:, 1]).max() < 0.05
    assert np.abs(x[:, 0] - ref[:, 0]).max() < 0.01
    assert np.degrees(np.abs(x[:, 4] - ref[:, 4]).max()) < 1e-3


def test_the_thrust_curves_corners_are_the_motor_files_breakpoints_where_the_slope_changes(fin_tabs):
    _, _, _, pm, _ = fin_tabs
    # rockets/data/Cesaroni_M1670.eng (time s, thrust N), scale factors 1: the slope changes at every row
    eng = np.loadtxt(FIN_TABS.parent / "data" / "Cesaroni_M1670.eng", skiprows=1)
    t, thr = np.concatenate([[0.0], eng[:, 0]]), np.concatenate([[0.0], eng[:, 1]])
    slope = np.diff(thr) / np.diff(t)
    times, kinks = pm.thrust_corners(0.3, pm.burnout)
    inside = (t[1:-1] > 0.3) & (t[1:-1] < pm.burnout)
    np.testing.assert_allclose(times, t[1:-1][inside], rtol=0, atol=1e-12)
    np.testing.assert_allclose(kinks, np.abs(np.diff(slope))[inside], rtol=1e-12)
    assert times.size == 9 and times[-1] == pytest.approx(3.4)        # 0.5 … 3.4 s; burnout (3.9 s) excluded
    # min_fraction: a corner whose slope change is below that fraction of the sharpest (3233 N/s at 3 s) is left out
    few, _ = pm.thrust_corners(0.3, pm.burnout, min_fraction=0.2)
    assert set(np.round(few, 6)) == {3.0, 3.3, 3.4}
