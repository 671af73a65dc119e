"""Hermite–Simpson collocation of the fin-tab ascent: convergence, defects, mesh refinement, forward integration."""

from __future__ import annotations

import numpy as np

from gncsim.design.collocation import (STATE_SCALE, hermite_simpson_defect, hermite_simpson_midpoint,
                                       hermite_simpson_objective)
from gncsim.design.reference import forward_integrate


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


def test_the_optimal_control_flown_forward_reproduces_the_collocated_states(fin_tabs, solved):
    _, _, _, pm, _ = fin_tabs
    errors = {}
    for n, (_, c) in solved.items():
        xf = forward_integrate(pm, c)
        errors[n] = np.abs((xf - c.x_nodes) / STATE_SCALE).max()
    # in state scales (1 km, 100 m/s, 0.1 rad, ...): 0.04 on 40 segments, and the collocation converges
    # at second order (measured 0.045 and 0.011: the thrust curve's corners fall inside segments)
    assert errors[40] < 0.06, errors
    assert errors[80] < errors[40] / 3, errors
