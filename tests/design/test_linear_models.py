"""Linear models by automatic differentiation against the compiled plant; reduction; LQR; margins; refusal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.design.linearise import Linearisation, plant_jacobians
from gncsim.design.reduction import reduce_attitude
from gncsim.design.synthesis import design_gain, lqr_gain, placed_gain


@pytest.fixture(scope="module")
def breakpoints(fin_tabs, solved):
    """Ten points along the 40-segment reference up to t = 8.6 s, where the pipeline's last breakpoint
    (95 % of the velocity fraction) is: (x, u, t, powered)."""
    _, _, _, pm, _ = fin_tabs
    c = solved[40][1]
    idx = np.linspace(0, np.searchsorted(c.t_nodes, 8.6), 10).astype(int)
    return [(c.x_nodes[k], c.u_nodes[k], c.t_nodes[k] + 1e-3, c.t_nodes[k] + 1e-3 < pm.burnout) for k in idx]


def test_automatic_differentiation_matches_finite_differences_of_the_compiled_plant(fin_tabs, breakpoints):
    _, _, plant, pm, _ = fin_tabs
    lin = Linearisation(pm)
    for x, u, t, p in breakpoints:
        lm = lin(x, u, t, p)
        A, B = plant_jacobians(plant, pm, x, u, t, p)
        assert np.linalg.norm(lm.A - A) < 1e-4 * np.linalg.norm(A), t
        assert np.linalg.norm(lm.B - B) < 1e-4 * np.linalg.norm(B), t
        np.testing.assert_array_equal(lm.C[:, [4, 5]], np.eye(2))
        assert np.all(lm.D == 0.0)


def test_lqr_gain_of_a_double_integrator_is_the_closed_form():
    q1, q2, r = 4.0, 1.0, 0.25
    K = lqr_gain([[0, 1], [0, 0]], [[0], [1]], np.diag([q1, q2]), [[r]])
    want = [math.sqrt(q1 / r), math.sqrt(q2 / r + 2 * math.sqrt(q1 / r))]
    np.testing.assert_allclose(K.ravel(), want, rtol=1e-9)


def test_reduction_keeps_a_two_state_core_and_drops_a_decoupled_fast_state():
    # (v, θ, r) with v a fast state that θ and r do not see: the reduced model is the (θ, r) block
    A = np.array([[-50.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -4.0, -0.8]])
    B = np.array([[0.0], [0.0], [2.0]])
    C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    red = reduce_attitude(A, B, C, np.zeros((2, 1)))
    np.testing.assert_allclose(red.A, A[1:, 1:], atol=1e-8)
    np.testing.assert_allclose(red.B, B[1:], atol=1e-8)
    assert red.minimal_order == 2 and red.hankel_dropped.size == 0


def test_reduction_reports_hankel_values_kept_and_dropped_at_a_breakpoint(fin_tabs, breakpoints):
    _, _, _, pm, _ = fin_tabs
    lm = Linearisation(pm)(*breakpoints[3])
    red = reduce_attitude(lm.A_att, lm.B_att, lm.C_att, lm.D_att)
    assert red.hankel_kept.size == 2 and red.hankel_dropped.size == 1
    assert red.hankel_kept.min() >= red.hankel_dropped.max()
    # the reduced model keeps the fast pitch oscillation of the full one (within 5 % in frequency)
    full = np.abs(np.linalg.eigvals(lm.A_att)).max()
    reduced = np.abs(np.linalg.eigvals(red.A)).max()
    assert abs(reduced - full) < 0.05 * full


def test_the_lqr_gain_stabilises_the_full_attitude_model_at_every_breakpoint(fin_tabs, breakpoints):
    _, _, _, pm, _ = fin_tabs
    lin = Linearisation(pm)
    for bp in breakpoints:
        lm = lin(*bp)
        red = reduce_attitude(lm.A_att, lm.B_att, lm.C_att, lm.D_att)
        g = design_gain(red, lm, np.diag([1000.0, 1.0]), [[1.0]])
        assert g.stable and np.all(g.poles.real < 0)
        assert g.phase_margin_deg > 10.0            # 12° at the end of the coast, 75–87° under power


def zero_gain(A, B, C, D, breakpoint):
    """A user gain function that gives no feedback."""
    return [[0.0, 0.0]]


def wrong_shape(A, B, C, D, breakpoint):
    """A user gain function that returns three gains."""
    return [1.0, 2.0, 3.0]


def test_a_user_gain_function_is_used_and_its_shape_checked(fin_tabs, breakpoints):
    _, _, _, pm, _ = fin_tabs
    lm = Linearisation(pm)(*breakpoints[0])
    red = reduce_attitude(lm.A_att, lm.B_att, lm.C_att, lm.D_att)
    g = design_gain(red, lm, None, None, python="tests.design.test_linear_models:zero_gain")
    np.testing.assert_allclose(np.sort(g.poles.real), np.sort(np.linalg.eigvals(lm.A_att).real))
    assert not g.stable                                    # the open-loop gravity turn diverges slowly
    with pytest.raises(ValueError, match="1x2"):
        design_gain(red, lm, None, None, python="tests.design.test_linear_models:wrong_shape")


@pytest.mark.parametrize("zeta, wn", [(0.7, 10.0), (1.5, 4.0), (1.0, 6.0)])
def test_pole_placement_puts_the_reduced_model_s_poles_where_asked(zeta, wn):
    A = np.array([[0.0, 1.0], [-9.0, -0.4]])
    B = np.array([[0.0], [3.0]])
    K = placed_gain(A, B, zeta, wn)
    poles = np.linalg.eigvals(A - B @ K)
    # the characteristic polynomial s² + 2ζω s + ω²
    np.testing.assert_allclose(np.real(np.poly(poles)), [1.0, 2 * zeta * wn, wn * wn], rtol=1e-5)


def test_pole_placement_on_the_reduced_model_and_its_check_on_the_full_one(fin_tabs, breakpoints):
    from gncsim.config.design import PolePlacementConfig

    _, _, _, pm, _ = fin_tabs
    lin = Linearisation(pm)
    placement = PolePlacementConfig(damping=0.7, natural_frequency=30.0)
    stable = []
    for bp in breakpoints:
        lm = lin(*bp)
        red = reduce_attitude(lm.A_att, lm.B_att, lm.C_att, lm.D_att)
        stable.append(design_gain(red, lm, None, None, placement=placement).stable)
    # past rail exit, placing the pair beyond the 21 rad/s pitch oscillation stabilises the full model; at
    # rail exit (24 m/s) the reduced model's real modes make the same placement unstable in the full one,
    # which the design refuses (exit 1)
    assert stable[1:] == [True] * (len(breakpoints) - 1)
    assert stable[0] is False


def test_the_sampled_loop_check_is_the_continuous_one_as_the_rate_grows():
    from gncsim.design.linearise import LinearModel
    from gncsim.design.synthesis import sampled_radius

    # θ̈ = u (double integrator in the attitude block), K = [4, 2]: continuous poles −2 (double)
    A = np.zeros((7, 7))
    A[4, 5] = 1.0
    A[3, 3] = -5.0                                   # the side velocity decays on its own
    B = np.zeros((7, 1))
    B[5, 0] = 1.0
    C = np.zeros((2, 7))
    C[0, 4] = C[1, 5] = 1.0
    lm = LinearModel(A, B, C, np.zeros((2, 1)))
    K = [[4.0, 2.0]]
    for rate in (100.0, 1000.0):
        assert sampled_radius(lm, K, 0.0, rate) == pytest.approx(math.exp(-2.0 / rate), rel=2e-2)
    assert sampled_radius(lm, [[4000.0, 2000.0]], 0.0, 100.0) > 1.0        # too much gain for 100 Hz


def test_a_sample_of_measurement_delay_is_the_closed_form_of_the_delayed_integrator():
    from types import SimpleNamespace

    from gncsim.design.synthesis import sampled_radius

    # ẋ = u, u_k = −k x_{k−1}, zero-order hold T: z² − z + kT = 0, |z| = √(kT) for kT > 1/4
    loop = SimpleNamespace(A_att=np.zeros((1, 1)), B_att=np.ones((1, 1)), C_att=np.ones((1, 1)))
    T = 1.0 / 200.0
    for k in (60.0, 150.0, 300.0):
        assert sampled_radius(loop, [[k]], 0.0, 200.0, delay_samples=1) == pytest.approx(math.sqrt(k * T), rel=1e-9)
        assert sampled_radius(loop, [[k]], 0.0, 200.0) == pytest.approx(abs(1.0 - k * T), rel=1e-9)
