"""Controllers against closed forms: the window, the signals, PID, LQR (Riccati), LTI (discretised), user code."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.linalg

from gncsim.dynamics import layout as L
from gncsim.gnc.controllers import (ActivationWindow, LQRController, LTIController, PIDController, UserController,
                                    measure)
from gncsim.gnc.messages import NavEstimate
from gncsim.registry import RegistryError

N = 3


def _truth(phase, z_ground=100.0, agl=None):
    phase = np.asarray(phase, dtype=np.int64)
    agl = np.zeros(phase.shape) if agl is None else np.asarray(agl, dtype=float)
    return SimpleNamespace(phase=phase, position_enu=np.column_stack([np.zeros((phase.size, 2)), z_ground + agl]),
                           altitude_agl=agl, quaternion=np.tile([1.0, 0.0, 0.0, 0.0], (phase.size, 1)),
                           omega_body=np.zeros((phase.size, 3)))


def _quat_axis(axis, angle):
    q = np.zeros(4)
    q[0] = math.cos(angle / 2)
    q[1 + axis] = math.sin(angle / 2)
    return q


def _qmul(a, b):
    a0, av, b0, bv = a[0], a[1:], b[0], b[1:]
    return np.concatenate([[a0 * b0 - av @ bv], a0 * bv + b0 * av + np.cross(av, bv)])




VERTICAL = _quat_axis(1, -math.pi / 2)   # body x up: rotation of -90° about y (C_BI maps up to body +x)


def _state(n=N, p=0.0, q=0.0, r=0.0, vz=10.0, quat=None, z=100.0):
    """Estimates of ``n`` flights; by default vertical (body x up) and climbing at ``vz``."""
    s = np.zeros((n, 14))
    s[:, 6:10] = VERTICAL if quat is None else quat
    s[:, 10], s[:, 11], s[:, 12] = p, q, r
    s[:, 2] = z
    s[:, 3] = vz
    s[:, 13] = 10.0
    return s


def test_the_vertical_reference_quaternion_points_body_x_up():
    from gncsim.gnc.controllers.signals import dcm_bi_batch
    c = dcm_bi_batch(VERTICAL[None, :])[0]
    np.testing.assert_allclose(c @ [0, 0, 1], [1, 0, 0], atol=1e-15)


@pytest.mark.parametrize("angle", [-2.5, -0.3, 0.0, 0.01, 1.2, 3.0])
def test_roll_angle_is_the_rotation_about_body_x_since_the_reference(angle):
    q = _qmul(VERTICAL, _quat_axis(0, angle))        # then roll about the body x axis
    s = _state(1, quat=q)
    sig = measure(s, VERTICAL[None, :])
    assert sig["roll_angle"][0] == pytest.approx(angle, abs=1e-12)
    assert sig["pitch_angle"][0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("axis,name", [(1, "pitch_angle"), (2, "yaw_angle")])
@pytest.mark.parametrize("angle", [-0.4, 0.05, 0.7])
def test_tilt_angles_are_the_rotations_about_body_y_and_z(axis, name, angle):
    q = _qmul(VERTICAL, _quat_axis(axis, angle))
    sig = measure(_state(1, quat=q), VERTICAL[None, :])
    assert sig[name][0] == pytest.approx(angle, abs=1e-12)
    other = "yaw_angle" if name == "pitch_angle" else "pitch_angle"
    assert sig[other][0] == pytest.approx(0.0, abs=1e-12)


def test_window_opens_at_rail_exit_and_closes_at_apogee_per_flight():
    w = ActivationWindow()
    w.reset(N)
    up, down = _state(vz=0.0), _state(vz=0.0)
    up[:, 6:10] = VERTICAL
    down[:, 6:10] = VERTICAL
    up[:, 3] = 50.0           # body x is up: v_B x is the climb rate
    down[:, 3] = -1.0
    assert not w.update(0.0, _truth([L.RAIL] * 3), up).any()
    assert w.update(1.0, _truth([L.POWERED, L.RAIL, L.COAST]), up).tolist() == [True, False, True]
    mixed = up.copy()
    mixed[0] = down[0]
    assert w.update(2.0, _truth([L.COAST, L.POWERED, L.COAST]), mixed).tolist() == [False, True, True]
    # a closed window does not reopen
    assert w.update(3.0, _truth([L.COAST] * 3), up).tolist() == [False, True, True]
    assert not w.update(4.0, _truth([L.DESCENT] * 3), up).any()


def test_window_on_time_and_altitude_events():
    w = ActivationWindow(enable={"altitude": 300.0}, disable={"time": 5.0})
    w.reset(2)
    s = _state(2)
    s[:, 2] = 100.0 + np.array([299.0, 301.0])        # the estimate's altitude decides, above the site
    assert w.update(1.0, _truth([L.COAST, L.COAST], agl=[299.0, 301.0]), s).tolist() == [False, True]
    s[:, 2] = 100.0 + np.array([305.0, 400.0])
    assert w.update(4.9, _truth([L.COAST, L.COAST], agl=[305.0, 400.0]), s).tolist() == [True, True]
    assert not w.update(5.0, _truth([L.COAST, L.COAST], agl=[305.0, 400.0]), s).any()


@pytest.mark.parametrize("event", ["landing", {"time": -1.0}, {"speed": 3}, {"time": float("nan")}, 3,
                                   {"time": 1, "altitude": 2}])
def test_bad_window_events_are_refused(event):
    with pytest.raises(ValueError, match="must be one of"):
        ActivationWindow(enable=event)


def _run(block, states, phases, t0=0.0):
    """Step a controller through estimates; returns the commands."""
    block.reset(states[0].shape[0])
    out = []
    for k, (s, ph) in enumerate(zip(states, phases)):
        t = t0 + k * block.dt
        out.append(block.step(t, {"estimate": NavEstimate(t, s), "truth": _truth(ph)})["command"].values)
    return np.array(out)


def test_pid_p_i_d_terms_and_zero_outside_the_window():
    pid = PIDController("c", 100.0, loops=[{"axis": "roll", "signal": "roll_rate", "kp": 2.0, "ki": 5.0,
                                            "kd": 0.0}])
    states = [_state(p=0.1)] * 5
    phases = [[L.RAIL] * 3, [L.POWERED] * 3, [L.POWERED] * 3, [L.POWERED] * 3, [L.DESCENT] * 3]
    u = _run(pid, states, phases)[:, 0, :]
    e = -0.1
    np.testing.assert_allclose(u[:, 0], [0.0, 2 * e + 5 * e * 0.01, 2 * e + 5 * e * 0.02, 2 * e + 5 * e * 0.03, 0.0],
                               rtol=1e-12)
    assert np.all(u[:, 1:] == 0.0)


def test_pid_derivative_filter_is_backward_euler_of_s_over_1_plus_tf_s():
    tf, dt, slope = 0.05, 0.01, 2.0
    pid = PIDController("c", 1 / dt, loops=[{"axis": "roll", "signal": "roll_rate", "kd": 1.0,
                                             "derivative_filter": tf}], enable={"time": 0.0})
    states = [_state(p=slope * k * dt) for k in range(200)]
    u = _run(pid, states, [[L.COAST] * 3] * 200)[:, 0, 0]
    y = 0.0
    want = []
    for k in range(200):
        y = (tf * y + (slope * dt if k else 0.0)) / (tf + dt)
        want.append(-y)
    np.testing.assert_allclose(u, want, rtol=1e-12, atol=1e-15)
    assert u[-1] == pytest.approx(-slope, rel=1e-6)


def test_pid_angle_loop_uses_the_estimated_rate_as_the_derivative():
    pid = PIDController("c", 50.0, loops=[{"axis": "pitch", "signal": "pitch_angle", "kp": 3.0, "kd": 0.5}],
                        enable={"time": 0.0})
    q = _qmul(VERTICAL, _quat_axis(1, 0.02))
    ref = _state(quat=VERTICAL)
    u = _run(pid, [ref, _state(q=0.4, quat=q)], [[L.COAST] * 3] * 2)[1, 0]
    assert u[1] == pytest.approx(-3.0 * 0.02 - 0.5 * 0.4, rel=1e-12) and u[0] == 0.0 and u[2] == 0.0


def test_pid_output_limit_holds_and_anti_windup_stops_the_integrator():
    pid = PIDController("c", 100.0, loops=[{"axis": "yaw", "signal": "yaw_rate", "kp": 1.0, "ki": 10.0,
                                            "output_limit": 0.05}], enable={"time": 0.0})
    n = 300
    states = [_state(r=0.2)] * 100 + [_state(r=-0.01)] * (n - 100)
    u = _run(pid, states, [[L.COAST] * 3] * n)[:, 0, 2]
    assert np.all(np.abs(u) <= 0.05) and u[50] == -0.05
    # without anti-windup the integral would be ~ -0.2 s, and the output would stay saturated for 2 s
    # after the error changes sign; with clamping it leaves the limit within a few samples
    recovered = np.flatnonzero(u[100:] > -0.05)[0]
    assert recovered < 10


@pytest.mark.parametrize("loops,match", [
    ([{"axis": "spin", "signal": "roll_rate"}], "axis"),
    ([{"axis": "roll", "signal": "heading"}], "unknown signal"),
    ([{"axis": "roll", "signal": "roll_rate", "output_limit": -1.0}], "output_limit"),
    ([{"axis": "roll", "signal": "roll_rate", "derivative_filter": -0.1}], "derivative_filter"),
    ([{"axis": "roll", "signal": "roll_rate", "kp": float("nan")}], "kp"),
    ([{"axis": "roll", "signal": "roll_rate"}, {"axis": "roll", "signal": "roll_angle"}], "same axis"),
    ([], "at least one"),
])
def test_bad_pid_loops_are_refused(loops, match):
    with pytest.raises(ValueError, match=match):
        PIDController("c", 100.0, loops=loops)


ROLL_MODEL = dict(states=["roll_angle", "roll_rate"], axes=["roll"], A=[[0, 1], [0, -0.5]], B=[[0], [40.0]],
                  Q=[[10, 0], [0, 1]], R=[[0.1]])


def test_lqr_gain_solves_the_riccati_equation_and_feeds_back_the_error():
    c = LQRController("c", 100.0, reference=[0.3, 0.0], **ROLL_MODEL, enable={"time": 0.0})
    a, b, q, r = (np.array(ROLL_MODEL[k], dtype=float) for k in "ABQR")
    p = scipy.linalg.solve_continuous_are(a, b, q, r)
    np.testing.assert_allclose(c.K, np.linalg.solve(r, b.T @ p), rtol=1e-9)
    assert np.all(np.linalg.eigvals(a - b @ c.K).real < 0)
    quat = _qmul(VERTICAL, _quat_axis(0, 0.1))
    u = _run(c, [_state(quat=VERTICAL), _state(p=0.2, quat=quat)], [[L.COAST] * 3] * 2)[1, 0]
    assert u[0] == pytest.approx(-(c.K[0, 0] * (0.1 - 0.3) + c.K[0, 1] * 0.2), rel=1e-12)


@pytest.mark.parametrize("key,value,match", [
    ("A", [[0, 1]], "A must be 2x2"), ("B", [[0, 1], [1, 0]], "B must be 2x1"), ("Q", [[1]], "Q must be 2x2"),
    ("R", [[1, 0], [0, 1]], "R must be 1x1"), ("R", [[0.0]], "positive definite"),
    ("Q", [[-1, 0], [0, 1]], "semi-definite"), ("B", [[0], [0]], "no stabilising gain"),
])
def test_bad_lqr_matrices_are_refused(key, value, match):
    with pytest.raises(ValueError, match=match):
        LQRController("c", 100.0, **{**ROLL_MODEL, key: value})


def test_lti_pi_transfer_function_discretised_by_zoh_is_the_exact_integrator():
    kp, ki, dt = 0.5, 4.0, 0.01
    c = LTIController("c", 1 / dt, inputs_from=["roll_rate"], axes=["roll"], num=[kp, ki], den=[1, 0],
                      enable={"time": 0.0})
    rates = np.sin(np.arange(50) * 0.3)
    u = _run(c, [_state(p=p) for p in rates], [[L.COAST] * 3] * 50)[:, 0, 0]
    e = -rates
    integ = np.concatenate([[0.0], np.cumsum(e)[:-1]]) * dt
    np.testing.assert_allclose(u, kp * e + ki * integ, rtol=1e-9, atol=1e-12)


def test_lti_state_space_equals_the_zoh_discretisation_of_a_lag():
    a, tau, dt = 2.0, 0.1, 0.02       # u = a/(tau s + 1) e
    c = LTIController("c", 1 / dt, inputs_from=["yaw_rate"], axes=["yaw"], A=[[-1 / tau]], B=[[1.0]],
                      C=[[a / tau]], D=[[0.0]], enable={"time": 0.0})
    u = _run(c, [_state(r=-1.0)] * 40, [[L.COAST] * 3] * 40)[:, 0, 2]
    k = np.arange(40)
    np.testing.assert_allclose(u, a * (1 - np.exp(-k * dt / tau)), rtol=1e-9, atol=1e-14)


def test_a_discrete_controller_runs_as_given():
    c = LTIController("c", 50.0, inputs_from=["roll_rate"], axes=["roll"], A=[[0.5]], B=[[1.0]], C=[[1.0]],
                      D=[[0.0]], dt=0.02, enable={"time": 0.0})
    np.testing.assert_allclose(c.Phi, [[0.5]])


@pytest.mark.parametrize("kwargs,match", [
    (dict(num=[1.0], den=[1.0, 1000.0], method="euler"), "unstable"),
    (dict(num=[1.0, 2.0, 3.0], den=[1.0, 1.0]), "proper"),
    (dict(num=[1.0], den=[0.0, 1.0]), "den"),
    (dict(A=[[1.0]], B=[[1.0]], C=[[1.0]]), "all of A, B, C and D"),
    (dict(A=[[1.0]], B=[[1.0], [2.0]], C=[[1.0]], D=[[0.0]]), "B must be 1x1"),
    (dict(A=[[-1.0]], B=[[1.0]], C=[[1.0, 1.0]], D=[[0.0]]), "C must be 1x1"),
    (dict(num=[1.0], den=[1.0, 1.0], A=[[1.0]]), "either"),
    (dict(num=[1.0], den=[1.0, 1.0], dt=0.5), "dt of a discrete controller"),
    (dict(num=[1.0], den=[1.0, 1.0], method="magic"), "method"),
])
def test_bad_lti_controllers_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LTIController("c", 100.0, inputs_from=["roll_rate"], axes=["roll"], **kwargs)


@pytest.mark.parametrize("cls", ["RollDamper", "BatchRollDamper"])
def test_user_flight_code_scalar_or_vectorised_gives_the_same_commands(cls):
    c = UserController("c", 100.0, python=f"tests.gnc.controllers.flight_code:{cls}", params={"gain": 0.3},
                       enable={"time": 0.0})
    states = [_state(p=np.array([0.1, -0.2, 0.3]))] * 3
    u = _run(c, states, [[L.COAST] * 3] * 3)
    np.testing.assert_allclose(u[:, :, 0], np.tile([-0.03, 0.06, -0.09], (3, 1)), rtol=1e-12)
    if cls == "RollDamper":
        assert [inst.calls for inst in c.instances] == [3, 3, 3]


@pytest.mark.parametrize("cls,match", [("WrongShape", "WrongShape.command returned shape \\(2,\\)"),
                                       ("NotNumbers", "NotNumbers.command returned str"),
                                       ("NonFinite", "NonFinite.command returned a non-finite"),
                                       ("BatchWrongShape", r"BatchWrongShape.command returned shape \(3,\); .* \(3, 3\)"),
                                       ("Raises", "Raises.command raised KeyError at t = ")])
def test_user_code_that_returns_the_wrong_shape_is_named(cls, match):
    c = UserController("c", 100.0, python=f"tests.gnc.controllers.flight_code:{cls}", enable={"time": 0.0})
    with pytest.raises(RuntimeError, match=match):
        _run(c, [_state()], [[L.COAST] * 3])


@pytest.mark.parametrize("path,exc,match", [
    ("tests.gnc.controllers.no_such_module:X", RegistryError, "cannot import"),
    ("tests.gnc.controllers.flight_code:Missing", RegistryError, "has no"),
    ("tests.gnc.controllers.flight_code:NoCommand", RegistryError, "command"),
    ("tests.gnc.controllers.flight_code:RollDamper", ValueError, "params: .*RollDamper refused them"),
])
def test_user_code_that_cannot_be_used_is_refused_when_built(path, exc, match):
    params = {"wrong": 1} if path.endswith("RollDamper") else None
    with pytest.raises(exc, match=match):
        UserController("c", 100.0, python=path, params=params)
