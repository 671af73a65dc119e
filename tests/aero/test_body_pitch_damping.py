"""The body's pitch-damping derivative: slender-body crossflow theory against closed forms, and in the flight tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.aero.estimator import (apparent_mass_factor, body_normal_force_slope, body_pitch_damping,
                                   effective_body_areas, estimate_tables, potential_flow_end)
from gncsim.vehicle.geometry import Nose, RocketGeometry, Transition

R = 0.05
D = 2 * R
S = math.pi * R**2


def _cone_cylinder(cone: float, tube: float, tail: Transition | None = None) -> RocketGeometry:
    return RocketGeometry(Nose("conical", cone, R), tube, (tail,) if tail else ())


def _closed_form(parts, base_area, length, xm):
    """−(4/(S d²)) [A_b (l − x_m)² − Σ V_i (x_i − x_m)] for volumes V_i with centroids x_i."""
    return -4.0 / (S * D * D) * (base_area * (length - xm) ** 2 - sum(v * (x - xm) for v, x in parts))


@pytest.mark.parametrize("xm", [0.2, 0.6, 0.95])
def test_cone_cylinder_matches_the_closed_form(xm):
    cone, tube = 0.3, 0.7
    parts = [(S * cone / 3.0, 0.75 * cone), (S * tube, cone + 0.5 * tube)]  # a cone's volume centroid: 3/4 of its length
    expected = _closed_form(parts, S, cone + tube, xm)
    assert body_pitch_damping(_cone_cylinder(cone, tube), xm, "barrowman") == pytest.approx(expected, rel=1e-5)
    k = apparent_mass_factor((cone + tube) / D)
    assert body_pitch_damping(_cone_cylinder(cone, tube), xm, "datcom") == pytest.approx(k * expected, rel=1e-5)


def test_a_cone_cylinder_with_a_conical_boat_tail_matches_the_closed_form():
    cone, tube, tail_len, r_aft = 0.3, 0.9, 0.2, 0.03
    tail = Transition(cone + tube, tail_len, R, r_aft)
    g = _cone_cylinder(cone, tube, tail)
    # frustum volume and centroid (from its fore end): h (R² + 2Rr + 3r²)/(4 (R² + Rr + r²))
    v_tail = math.pi * tail_len * (R**2 + R * r_aft + r_aft**2) / 3.0
    x_tail = cone + tube + tail_len * (R**2 + 2 * R * r_aft + 3 * r_aft**2) / (4 * (R**2 + R * r_aft + r_aft**2))
    parts = [(S * cone / 3.0, 0.75 * cone), (S * tube, cone + 0.5 * tube), (v_tail, x_tail)]
    xm = 0.7
    expected = _closed_form(parts, math.pi * r_aft**2, cone + tube + tail_len, xm)
    assert body_pitch_damping(g, xm, "barrowman") == pytest.approx(expected, rel=1e-5)


def test_a_body_closed_to_a_point_has_only_the_volume_term():
    cone, tube, tail_len = 0.3, 0.6, 0.4
    g = _cone_cylinder(cone, tube, Transition(cone + tube, tail_len, R, 0.0))
    x = np.linspace(0.0, g.length, 20001)
    a = math.pi * np.asarray(g.radii_at(x)) ** 2
    centroid = float(np.sum(a * x) / np.sum(a))
    volume = float(np.sum(0.5 * (a[1:] + a[:-1]) * np.diff(x)))
    assert body_pitch_damping(g, centroid, "barrowman") == pytest.approx(0.0, abs=2e-3)
    for xm in (0.3, 0.9):  # no base: only the volume term, +4 V (x_V − x_m)/(S d²), of either sign
        assert body_pitch_damping(g, xm, "barrowman") == pytest.approx(4 * volume * (centroid - xm) / (S * D * D),
                                                                        rel=1e-4)


def test_the_datcom_body_drops_the_boat_tail_aft_of_the_end_of_potential_flow():
    """The lifting profile gives exactly the static slope of body_components; aft of x₀ no contraction is left."""
    tail = Transition(0.8, 0.5, R, 0.025)
    g = _cone_cylinder(0.3, 0.5, tail)
    x0 = potential_flow_end(g)
    assert 0.8 < x0 < 1.0
    a = effective_body_areas(g, np.array([x0, 1.1, g.length]), "datcom")
    assert a[1] == pytest.approx(a[0]) and a[2] == pytest.approx(a[0])
    k = apparent_mass_factor(g.length / D)
    assert k * 2.0 * a[2] / S == pytest.approx(body_normal_force_slope(g, "datcom")[0], rel=1e-9)
    assert 2.0 * effective_body_areas(g, [g.length], "barrowman")[0] / S == pytest.approx(
        body_normal_force_slope(g, "barrowman")[0], rel=1e-9)
    # the boat tail behind the CG no longer lifts the wrong way: more damping than Barrowman's body
    assert body_pitch_damping(g, 0.8, "datcom") < body_pitch_damping(g, 0.8, "barrowman") < 0


def test_flight_tables_carry_the_body_damping_about_the_centroid_of_volume(calisto_model):
    r = calisto_model.rocket
    g = r.geometry
    x = np.linspace(0.0, g.length, 20001)
    a = effective_body_areas(g, x, "datcom")
    centroid = float(np.sum(a * x) / np.sum(a))
    expected = body_pitch_damping(g, centroid, "datcom")
    np.testing.assert_allclose(r.aero.body_cmq, expected, rtol=1e-6)
    assert -400 < expected < -200  # Calisto; its fins damp with −1069 (−2 CNα,fins (ξ_f/d)², docs/aero.md)
    for cg in (r.mass.dry_cg, r.mass.wet_cg):  # the axis hardly matters near the centroid
        assert body_pitch_damping(g, cg, "datcom") == pytest.approx(expected, rel=0.03)
    barrowman = estimate_tables(g, mach=np.array([0.3, 0.5]), fin_body_interference="barrowman")
    np.testing.assert_allclose(barrowman.body_cmq, body_pitch_damping(g, None, "barrowman"), rtol=1e-12)


def test_the_body_damping_makes_the_pitch_oscillation_decay_faster(calisto_model):
    """Calisto leaving the rail in a cross wind oscillates in pitch; the body term shortens the decay."""
    import dataclasses

    from gncsim.build import build_plant
    from gncsim.flight.simulation import simulate

    def rate_after(model):
        flog = simulate(build_plant(model), t_end=6.0).flight_log()
        t, q, r = flog["time_s"], flog["q_radps"], flog["r_radps"]
        late = (t > 2.0) & (t < 6.0)
        return float(np.sqrt(np.mean(q[late] ** 2 + r[late] ** 2)))

    aero = calisto_model.rocket.aero
    undamped = dataclasses.replace(calisto_model, rocket=dataclasses.replace(
        calisto_model.rocket, aero=dataclasses.replace(aero, body_cmq=np.zeros_like(aero.body_cmq))))
    assert rate_after(calisto_model) < rate_after(undamped)
