"""The roll model at the breakpoints: automatic differentiation against the compiled plant, closed forms, the LQR gain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.design.roll import RollLinear, RollModel, plant_roll_derivative, plant_roll_jacobians, roll_gain


@pytest.fixture(scope="module")
def references(fin_tabs, solved):
    """Ten points along the 40-segment reference up to t = 8.6 s (the last breakpoint): (x, u_yaw, t, powered)."""
    _, _, _, pm, _ = fin_tabs
    c = solved[40][1]
    idx = np.linspace(0, np.searchsorted(c.t_nodes, 8.6), 10).astype(int)
    return [(c.x_nodes[k], c.u_nodes[k], c.t_nodes[k] + 1e-3, c.t_nodes[k] + 1e-3 < pm.burnout) for k in idx]


def test_the_roll_model_s_derivatives_are_the_compiled_plant_s(fin_tabs, references):
    _, _, plant, pm, _ = fin_tabs
    roll = RollModel(pm)
    for x, u, t, powered in references:
        for phi, p, d in ((0.0, 0.0, 0.0), (0.3, 2.0, 0.05), (-1.0, -5.0, -0.1)):
            want = plant_roll_derivative(plant, pm, x, phi, p, d, u, t, powered)
            assert roll.pdot(x, phi, p, d, u) == pytest.approx(want, rel=1e-9, abs=1e-9), (t, phi, p, d)


def test_automatic_differentiation_matches_finite_differences_of_the_compiled_plant(fin_tabs, references):
    _, _, plant, pm, _ = fin_tabs
    roll = RollModel(pm)
    for x, u, t, powered in references:
        lin = roll(x, u)
        A, B, c = plant_roll_jacobians(plant, pm, x, u, t, powered)
        np.testing.assert_array_equal(lin.A[0], [0.0, 1.0])
        assert lin.A[1, 1] == pytest.approx(A[1, 1], rel=1e-4), t             # roll damping
        assert lin.B[1, 0] == pytest.approx(B[1, 0], rel=1e-4), t             # roll authority
        assert abs(lin.A[1, 0] - A[1, 0]) < 1e-4 * abs(A[1, 1]), t             # roll stiffness (induced roll, small)
        assert lin.disturbance == pytest.approx(c, rel=1e-6), t                # the canted fins' roll
        assert lin.B[1, 0] * lin.trim + lin.disturbance == pytest.approx(0.0, abs=1e-9)


def test_authority_and_damping_are_the_thin_panel_closed_forms_at_zero_incidence(fin_tabs):
    # at α = 0 and p = 0 each panel's moment is r_i · q S C_Nα,i (α_i) with α_i = −δ_i − cant_i + p r_i / V:
    # ∂M/∂δ = Σ r_i q S C_Nα,i (roll column 1), ∂M/∂p = −Σ r_i² q S C_Nα,i / V
    from gncsim.dynamics import layout as L

    _, _, plant, pm, _ = fin_tabs
    roll = RollModel(pm)
    x = np.array([0.0, 2000.0, 150.0, 0.0, 0.0, 0.0, 21.0])
    lin = roll(x, 0.0)
    tab = plant.flight_tables(0).aero
    rho, a = (float(v) for v in pm.tables["air"](2000.0))
    mach = 150.0 / a
    qs = 0.5 * rho * 150.0 ** 2 * pm.prm[L.P_REF_AREA] * pm.prm[L.P_K_CN] * pm.prm[L.P_K_CM]
    m_ref, a_ref = np.asarray(tab.mach, float), np.asarray(tab.alpha, float)
    fins = plant.flight_tables(0).fins
    sets = np.asarray(fins.fin_set)
    rcp = np.asarray(tab.fin_rcp, float)[sets]

    def cn(s, alpha):                       # the table at this Mach number, linear in α (odd)
        row = [np.interp(mach, m_ref, np.asarray(tab.fin_cn)[s][:, k]) for k in range(a_ref.size)]
        return math.copysign(np.interp(abs(alpha), a_ref, row), alpha)

    eps = 1e-7                              # the slope at each panel's α_i = −cant_i (inside a table interval)
    cn_a = np.array([(cn(s, -c + eps) - cn(s, -c - eps)) / (2 * eps) for s, c in zip(sets, np.asarray(fins.cant))])
    authority = float(np.sum(pm.mixer_roll * rcp * qs * cn_a)) / lin.ixx
    damping = -float(np.sum(rcp ** 2 * qs * cn_a)) / 150.0 / lin.ixx
    assert lin.B[1, 0] == pytest.approx(authority, rel=1e-3)
    assert lin.A[1, 1] == pytest.approx(damping, rel=1e-3)
    assert lin.cl_delta > 0.0 and lin.cl_p < 0.0


def _linear(a, b):
    return RollLinear(np.array([[0.0, 1.0], [0.0, a]]), np.array([[0.0], [b]]), 0.0, 0.0, 1.0, 1.0, -1.0, 1.0, 0.1)


@pytest.mark.parametrize("a, b", [(-2.3, 95.0), (-17.8, 5500.0)])
def test_the_roll_lqr_gain_is_the_closed_form_and_stable(a, b):
    # for A = [[0, 1], [0, a]], B = [0, b], Q = diag(q1, q2), R = r: k_φ = √(q1/r) and, from the Riccati
    # equation, b² k_p² − 2 a b k_p ... : k_p = (a + √(a² + b² q2 / r + 2 b k_φ)) / b
    q1, q2, r = 1.0, 0.01, 4.0
    g = roll_gain(_linear(a, b), np.diag([q1, q2]), [[r]])
    kphi = math.sqrt(q1 / r)
    kp = (a + math.sqrt(a * a + b * b * q2 / r + 2 * b * kphi)) / b
    np.testing.assert_allclose(g.K.ravel(), [kphi, kp], rtol=1e-8)
    assert g.stable and g.phase_margin_deg > 60.0


def test_no_roll_authority_is_refused():
    with pytest.raises(ValueError, match="no roll authority"):
        roll_gain(_linear(-2.0, 0.0), np.eye(2), [[1.0]])
