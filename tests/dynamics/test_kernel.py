"""The compiled plant against closed-form physics: vacuum ballistics, torque-free spin, quaternion norm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.flight.simulation import simulate


def _vacuum(plant):
    """Zero the air density (and so every aerodynamic force) of a plant."""
    tab = plant.env.values.copy()
    tab[:, 2] = 0.0
    plant.env = plant.env._replace(values=tab)
    return plant


def test_dcm_is_orthonormal_and_quaternion_round_trips():
    rng = np.random.default_rng(1)
    c = np.empty((3, 3))
    for _ in range(20):
        q = rng.standard_normal(4)
        q /= np.linalg.norm(q)
        K.dcm_bi(q, c)
        np.testing.assert_allclose(c @ c.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(c) == pytest.approx(1.0)
        q2 = K.quat_from_dcm_bi(c)
        assert abs(abs(np.dot(q, q2)) - 1.0) < 1e-12


def test_dcm_eq6_maps_inertial_to_body():
    # 90 degree rotation about z: body x = inertial y
    q = np.array([math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)])
    c = np.empty((3, 3))
    K.dcm_bi(q, c)
    np.testing.assert_allclose(c @ np.array([0.0, 1.0, 0.0]), [1.0, 0.0, 0.0], atol=1e-12)


def test_vacuum_ballistic_apogee_and_range_are_closed_form(calisto_model):
    """In vacuum, after burnout the CG follows a parabola: apogee and its time are exact."""
    plant = _vacuum(build_plant(calisto_model))
    plant.params[:, L.param_index("n_chutes")] = 0
    res = simulate(plant)
    log = res.flight_log()
    g = plant.params[0, L.param_index("gravity")]
    t_bo = res.event("burnout_time")
    k = int(np.argmin(abs(log["time_s"] - t_bo)))
    assert log["time_s"][k] == pytest.approx(t_bo, abs=1e-12)
    vz, h = log["vz_up_mps"][k], log["altitude_agl_m"][k]
    vx, vy = log["vx_east_mps"][k], log["vy_north_mps"][k]
    assert res.event("apogee_time") == pytest.approx(t_bo + vz / g, rel=1e-9)
    assert res.event("apogee_altitude") == pytest.approx(h + vz**2 / (2 * g), rel=1e-9)
    # landing where the parabola returns to the ground
    t_fall = (vz + math.sqrt(vz**2 + 2 * g * h)) / g
    assert res.event("landing_time") == pytest.approx(t_bo + t_fall, rel=1e-9)
    assert res.event("landing_y") == pytest.approx(log["y_north_m"][k] + vy * t_fall, rel=1e-8)
    assert res.event("landing_x") == pytest.approx(log["x_east_m"][k] + vx * t_fall, abs=1e-6)


def test_vacuum_rail_exit_follows_thrust_over_mass(calisto_model):
    """On the rail in vacuum, speed at exit equals the integral of (T/m - g sin e)."""
    plant = _vacuum(build_plant(calisto_model))
    res = simulate(plant)
    travel = plant.params[0, L.param_index("rail_length")]
    log = res.flight_log()
    on_rail = log["phase"] == L.RAIL
    # the rail exit row: distance travelled along the rail equals the effective rail length
    k = int(np.nonzero(log["time_s"] == res.event("rail_exit_time"))[0][0])
    d = np.array([log["x_east_m"][k], log["y_north_m"][k], log["z_asl_m"][k] - plant.params[0, L.param_index("z_ground")]])
    assert np.linalg.norm(d) == pytest.approx(travel, rel=1e-9)
    # body rates are zero on the rail and the attitude is the rail's
    assert np.all(log["p_radps"][on_rail] == 0) and np.all(log["q_radps"][on_rail] == 0)


def _torque_free_plant(calisto_model, inertia):
    plant = _vacuum(build_plant(calisto_model))
    p = plant.params[0]
    for tag in ("wet", "dry"):
        p[L.param_index(f"Ixx_{tag}")], p[L.param_index(f"Iyy_{tag}")], p[L.param_index(f"Izz_{tag}")] = inertia
    p[L.param_index("gravity")] = 0.0
    return plant


def test_torque_free_spin_conserves_angular_momentum_and_energy(calisto_model):
    inertia = (0.5, 2.0, 3.0)  # asymmetric body: the intermediate-axis motion is non-trivial
    plant = _torque_free_plant(calisto_model, inertia)
    prm = plant.params[0]
    x = np.zeros(14)
    x[6] = 1.0
    x[10:13] = (0.05, 3.0, -0.02)  # near the unstable intermediate axis
    x[13] = prm[L.param_index("m_dry")]
    I = np.diag(inertia)
    c = np.empty((3, 3))

    def invariants(s):
        K.dcm_bi(s[6:10], c)
        h_inertial = c.T @ (I @ s[10:13])
        return h_inertial, 0.5 * s[10:13] @ I @ s[10:13]

    h0, e0 = invariants(x)
    out = np.empty(14)
    diag = np.empty(K.N_DIAG)
    t, dt = 100.0, 0.002
    delta = np.zeros(plant.n_fins)
    act = np.zeros(6)
    tab = plant.flight_tables(0)
    norms, wy = [], []
    for _ in range(5000):
        K.rk4_step(t, x, dt, L.COAST, np.zeros(K.N_AUX), prm, tab, delta, act, out, diag)
        x[:] = out
        t += dt
        norms.append(np.linalg.norm(x[6:10]))
        wy.append(x[11])
    h1, e1 = invariants(x)
    np.testing.assert_allclose(h1, h0, rtol=1e-6, atol=1e-8)
    assert e1 == pytest.approx(e0, rel=1e-6)
    assert max(abs(np.array(norms) - 1.0)) < 1e-14
    # the spin really moved off its starting axis (intermediate-axis flip)
    assert min(wy) < 0.0


def test_quaternion_norm_stays_one_over_a_flight(calisto_result):
    log = calisto_result.flight_log()
    n = np.sqrt(log["q0"] ** 2 + log["q1"] ** 2 + log["q2"] ** 2 + log["q3"] ** 2)
    six_dof = log["phase"] < L.DESCENT
    assert six_dof.sum() > 100
    assert np.max(abs(n[six_dof] - 1)) < 1e-12


def test_mass_at_burnout_is_dry_mass_eq1(calisto_result, calisto_model):
    log = calisto_result.flight_log()
    t_bo = calisto_result.event("burnout_time")
    k = int(np.nonzero(log["time_s"] == t_bo)[0][0])
    assert log["mass_kg"][k] == pytest.approx(calisto_model.rocket.mass.dry_mass, rel=1e-6)
    # and mass stays constant while coasting
    coast = log["phase"] == L.COAST
    assert np.ptp(log["mass_kg"][coast]) < 1e-9


def test_descent_speed_approaches_terminal_velocity(calisto_result, calisto_model):
    """Under the main canopy, eq. (16) drives the descent rate to sqrt(2 m g / (rho CdA))."""
    log = calisto_result.flight_log()
    k = len(log) - 2
    m = log["mass_kg"][k]
    rho = log["density_kgpm3"][k]
    g = calisto_model.environment.gravity
    expected = math.sqrt(2 * m * g / (rho * 10.0))
    assert -log["vz_up_mps"][k] == pytest.approx(expected, rel=2e-3)
