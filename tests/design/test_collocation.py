"""Hermite–Simpson collocation of the fin-tab ascent: convergence, defects, mesh refinement, forward integration."""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.design.collocation import (STATE_SCALE, corner_mesh, hermite_simpson_defect, hermite_simpson_midpoint,
                                       hermite_simpson_objective)
from gncsim.design.reference import control_at, forward_integrate


def test_the_formulas_are_exact_for_a_cubic():
    # x(t) = t³ on [0, h]: f = 3t²; Simpson integrates cubics exactly, eq. (21) is the cubic's midpoint
    h = 0.7
    x = lambda t: t ** 3  # noqa: E731
    f = lambda t: 3 * t ** 2  # noqa: E731
    assert abs(hermite_simpson_defect(h, x(0), x(h), f(0), f(h / 2), f(h))) < 1e-15
    assert abs(hermite_simpson_midpoint(h, x(0), x(h / 2), x(h), f(0), f(h))) < 1e-15
    assert abs(hermite_simpson_objective(h, x(0), x(h / 2), x(h)) - h ** 4 / 4) < 1e-15


def test_ipopt_converges_with_defects_below_1e_6(solved):
    for n, (_, c) in solved.items():
        assert c.success, (n, c.status)
        assert c.max_defect < 1e-6, (n, c.max_defect)
        assert c.t_mid.size == n


def test_the_design_reduces_the_drift_and_keeps_the_apogee(solved, fin_tabs):
    _, _, _, _, ol = fin_tabs
    _, c = solved[40]
    assert c.x_nodes[-1, 0] < 0.3 * ol.planar[-1, 0]              # 248 m open loop, 43 m designed
    assert abs(c.x_nodes[-1, 1] - ol.apogee_height) < 0.01 * (ol.apogee_height - ol.states[0, 2])
    vz = c.x_nodes[-1, 2] * np.cos(c.x_nodes[-1, 4]) - c.x_nodes[-1, 3] * np.sin(c.x_nodes[-1, 4])
    assert abs(vz) < 1e-6


def test_doubling_the_mesh_changes_the_objective_by_less_than_1_percent(solved):
    j1, j2 = solved[40][1].objective, solved[80][1].objective
    assert abs(j2 - j1) < 0.01 * abs(j2)


@pytest.mark.parametrize("n", [2, 3, 5, 8, 20, 41])
def test_the_corner_mesh_puts_the_sharpest_corners_on_nodes_and_shortens_the_longest_segment(n):
    corners = np.array([0.5, 1.0, 1.5, 2.0, 2.5, 2.9, 3.0, 3.3, 3.4])
    kinks = np.array([332, 236, 132, 80, 130, 350, 3233, 1933, 1100.0])
    nodes = corner_mesh(0.4, 3.9, n, corners, kinks)
    assert nodes.size == n + 1 and nodes[0] == 0.4 and nodes[-1] == 3.9 and np.all(np.diff(nodes) > 0)
    k = min(n // 2, corners.size)                                  # at most one corner per two segments
    sharpest = corners[np.argsort(-kinks)[:k]]
    assert np.all(np.min(np.abs(nodes[:, None] - sharpest[None, :]), axis=0) < 1e-12)
    # no other mesh on these edges has a shorter longest segment: each sub-interval's share is the minimax one
    edges = np.sort(np.concatenate([[0.4, 3.9], sharpest]))
    counts = np.array([np.sum((nodes > a + 1e-12) & (nodes < b + 1e-12)) for a, b in zip(edges[:-1], edges[1:])])
    longest = np.max(np.diff(edges) / counts)
    assert np.max(np.diff(nodes)) == pytest.approx(longest)
    for i in range(counts.size):                                   # moving a segment anywhere makes it worse
        for j in range(counts.size):
            if i != j and counts[i] > 1:
                moved = counts.copy()
                moved[i] -= 1
                moved[j] += 1
                assert np.max(np.diff(edges) / moved) >= longest - 1e-12


def test_a_corner_next_to_a_node_is_left_where_it_is():
    nodes = corner_mesh(0.0, 1.0, 10, [1e-6, 0.5, 0.5 + 1e-6], [3.0, 2.0, 1.0])
    assert nodes.size == 11 and np.diff(nodes).min() > 0.01
    assert 0.5 in nodes


def test_the_thrust_curves_corners_are_nodes_of_the_burn(fin_tabs, solved):
    _, _, _, pm, ol = fin_tabs
    corners, _ = pm.thrust_corners(ol.rail_exit_time, pm.burnout)
    for n, (problem, c) in solved.items():
        burn = c.t_nodes[: int(c.powered.sum()) + 1]
        assert burn[-1] == pm.burnout and int(c.powered.sum()) == n // 2           # half the segments in the burn
        assert np.all(np.min(np.abs(burn[:, None] - corners[None, :]), axis=0) < 1e-12), n


def test_the_control_between_nodes_is_the_quadratic_of_the_transcription(solved):
    _, c = solved[40]
    np.testing.assert_allclose(control_at(c, c.t_nodes), c.u_nodes, rtol=0, atol=1e-15)
    np.testing.assert_allclose(control_at(c, c.t_mid), c.u_mid, rtol=0, atol=1e-15)
    k = 7                                                                          # a segment's own quadratic
    np.testing.assert_allclose(control_at(c, c.t_nodes[k + 1], segment=k), c.u_nodes[k + 1], rtol=0, atol=1e-15)


def test_the_optimal_control_flown_forward_reproduces_the_collocated_states(fin_tabs, solved):
    _, _, _, pm, _ = fin_tabs
    errors = {}
    for n, (_, c) in solved.items():
        xf = forward_integrate(pm, c)
        errors[n] = np.abs((xf - c.x_nodes) / STATE_SCALE).max(axis=0)
    # in state scales (1 km, 1 km, 100 m/s, 10 m/s, 0.1 rad, 0.1 rad/s, 10 kg). The mass, which the thrust alone
    # drives, is exact to the integrator's tolerance because the thrust curve's corners are nodes (1e-7; 1e-4
    # with them inside segments). The whole state meets the mesh check's 1 % from 80 segments (measured 0.0062);
    # on 40 segments the body rate misses it (0.051: the rail-exit weathercock oscillation, 21 rad/s at burnout,
    # is not resolved by segments of 0.17 s).
    for n in errors:
        assert errors[n][6] < 1e-6, (n, errors[n])
    assert errors[80].max() < 0.01, errors
    assert errors[40].max() < 0.08, errors
    assert errors[80][:4].max() < 0.001, errors                   # position and velocity to 0.1 % of their scales
