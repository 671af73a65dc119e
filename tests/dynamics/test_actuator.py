"""The actuator force and moment of eqs. (14)–(15) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.dynamics import kernel as K
from gncsim.dynamics import layout as L
from gncsim.flight.truth import truth_sample


def _space_plant(model, inertia=(0.5, 8.0, 8.0)):
    """Vacuum, no gravity, no parachutes, diagonal inertia: only the actuator acts after burnout."""
    plant = build_plant(model)
    tab = plant.env.values.copy()
    tab[:, 2] = 0.0
    plant.env = plant.env._replace(values=tab)
    p = plant.params[0]
    p[L.param_index("gravity")] = 0.0
    p[L.param_index("n_chutes")] = 0
    for tag in ("wet", "dry"):
        p[L.param_index(f"Ixx_{tag}")], p[L.param_index(f"Iyy_{tag}")], p[L.param_index(f"Izz_{tag}")] = inertia
        for off in ("Ixy", "Ixz", "Iyz"):
            p[L.param_index(f"{off}_{tag}")] = 0.0
    return plant


def _coasting(plant, phase=L.COAST, t0=100.0, q=(1.0, 0.0, 0.0, 0.0)):
    states, phases, aux, events = plant.initial_state()
    states[0, 3:6] = 0.0
    states[0, 6:10] = q
    states[0, 10:13] = 0.0
    states[0, 13] = plant.params[0, L.param_index("m_dry")]
    states[0, 2] += 1000.0
    phases[:] = phase
    aux[:, K.A_T] = t0
    aux[:, K.A_APOGEE] = 1.0
    return states, phases, aux, events


def _fly(plant, fm, t1, phase=L.COAST, q=(1.0, 0.0, 0.0, 0.0), cda=0.0):
    states, phases, aux, events = _coasting(plant, phase, q=q)
    aux[:, K.A_CDA] = cda
    deltas = np.zeros((1, plant.n_fins))
    K.advance(t1, states, phases, aux, events, plant.params, plant.tables, deltas, np.asarray(fm, float)[None, :],
              np.zeros((1, 0, L.N_LOG)), np.zeros(1, dtype=np.int64), 0.0)
    return states[0], phases[0], aux[0], events[0]


@pytest.mark.parametrize("force", [5.0, -3.0, 40.0])
def test_constant_body_x_force_gives_the_closed_form_velocity_change(calisto_model, force):
    plant = _space_plant(calisto_model)
    m = plant.params[0, L.param_index("m_dry")]
    q = np.array([np.cos(0.3), 0.0, np.sin(0.3), 0.0])  # pitched: body x is not an ENU axis
    x, _, _, _ = _fly(plant, [force, 0, 0, 0, 0, 0], 102.0, q=q)
    assert x[3] == pytest.approx(force / m * 2.0, rel=1e-12)
    assert abs(x[4]) < 1e-12 and abs(x[5]) < 1e-12
    # and the CG moved by a t^2 / 2 along body x, seen in ENU
    c = np.empty((3, 3))
    K.dcm_bi(x[6:10], c)
    moved = x[0:3] - np.array([0.0, 0.0, plant.params[0, L.param_index("z_ground")] + 1000.0])
    np.testing.assert_allclose(moved, c.T @ np.array([0.5 * force / m * 4.0, 0, 0]), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("moment", [0.2, -1.5])
def test_constant_roll_moment_gives_omega_dot_m_over_ixx_torque_free(calisto_model, moment):
    ixx = 0.5
    plant = _space_plant(calisto_model, (ixx, 8.0, 8.0))
    fm = [0, 0, 0, moment, 0, 0]
    x, _, aux, _ = _fly(plant, fm, 103.0)
    assert x[10] == pytest.approx(moment / ixx * 3.0, rel=1e-12)
    assert abs(x[11]) < 1e-12 and abs(x[12]) < 1e-12
    # the truth reports the same angular acceleration
    states = x[None, :].copy()
    tr = truth_sample(plant, 103.0, states, np.array([L.COAST]), aux[None, :].copy(), np.zeros((1, plant.n_fins)),
                      np.asarray(fm, float)[None, :])
    np.testing.assert_allclose(tr.omega_dot_body[0], [moment / ixx, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("fm", [[10, 0, 0, 0, 0, 0], [0, -7, 3, 0, 0, 0], [0, 0, 0, 1, 2, 3]])
def test_no_actuator_force_or_moment_under_the_parachute(calisto_model, fm):
    plant = build_plant(calisto_model)
    cda = plant.params[0, L.param_index("chute1_cda")]
    ref, _, _, _ = _fly(plant, [0.0] * 6, 110.0, phase=L.DESCENT, cda=cda)
    got, phase, _, _ = _fly(plant, fm, 110.0, phase=L.DESCENT, cda=cda)
    assert phase == L.DESCENT
    np.testing.assert_array_equal(got, ref)


def test_actuator_force_changes_a_powered_flight(calisto_model):
    """A non-zero force really reaches the 6-DOF equations (the zero case is the reference flight)."""
    plant = build_plant(calisto_model)
    out = []
    for fx in (0.0, 50.0):
        states, phases, aux, events = plant.initial_state()
        fm = np.array([[fx, 0, 0, 0, 0, 0]])
        K.advance(3.0, states, phases, aux, events, plant.params, plant.tables, np.zeros((1, plant.n_fins)), fm,
                  np.zeros((1, 0, L.N_LOG)), np.zeros(1, dtype=np.int64), 0.0)
        out.append(states[0].copy())
    assert out[1][3] > out[0][3]
