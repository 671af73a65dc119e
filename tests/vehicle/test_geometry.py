"""Outer-mould-line geometry: the vectorised radii equal the scalar formulas, and closed forms hold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gncsim.vehicle.geometry import NOSE_SHAPES, Nose, RocketGeometry, Transition


@pytest.mark.parametrize("shape", NOSE_SHAPES)
@pytest.mark.parametrize("parameter", [0.0, 1.0 / 3.0, 0.75])
def test_vectorised_nose_radii_equal_the_scalar_formula(shape, parameter):
    nose = Nose(shape, 0.55, 0.0635, parameter)
    x = np.linspace(-0.2, 0.8, 2001)
    np.testing.assert_allclose(nose.radii(x), [nose.radius(float(v)) for v in x], rtol=0, atol=1e-15)


def test_vectorised_body_radii_with_a_boat_tail_and_closed_forms():
    g = RocketGeometry(Nose("conical", 0.5, 0.05), 1.5, (Transition(2.0, 0.2, 0.05, 0.03),))
    x = np.linspace(-0.5, 2.7, 6401)
    r = g.radii_at(x)
    np.testing.assert_allclose(r, [g.radius_at(float(v)) for v in x], rtol=0, atol=1e-15)
    # a cone's radius grows linearly, the tube is constant, the boat tail tapers linearly, nothing outside
    np.testing.assert_allclose(g.radii_at([0.25, 1.0, 2.1, 2.2]), [0.025, 0.05, 0.04, 0.03], atol=1e-15)
    assert g.radii_at([-1e-9, 2.2 + 1e-9]).tolist() == [0.0, 0.0]
    # volume of a cone by the midpoint rule converges to π r² L / 3
    assert g.nose.volume(4000) == pytest.approx(math.pi * 0.05**2 * 0.5 / 3.0, rel=1e-6)
