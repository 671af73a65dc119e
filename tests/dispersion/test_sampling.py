"""Latin Hypercube and random designs, and reproducibility."""

import numpy as np
import pytest

from gncsim.dispersion.sampling import sample_values, turbulence_seeds, unit_design
from gncsim.dispersion.distributions import Uniform


def test_latin_hypercube_fills_every_stratum_once():
    u = unit_design(50, 4, seed=7)
    assert u.shape == (50, 4)
    for j in range(4):
        assert np.array_equal(np.sort(np.floor(u[:, j] * 50)), np.arange(50))


def test_random_design_is_not_stratified_and_both_repeat():
    r = unit_design(50, 4, seed=7, method="random")
    assert any(len(np.unique(np.floor(r[:, j] * 50))) < 50 for j in range(4))
    assert np.array_equal(unit_design(50, 4, 7), unit_design(50, 4, 7))
    assert not np.array_equal(unit_design(50, 4, 7), unit_design(50, 4, 8))


def test_values_and_seeds_depend_on_seed_and_index_only():
    v = sample_values([Uniform(1.0, 3.0)], unit_design(10, 1, 3))
    assert v.min() >= 1.0 and v.max() <= 3.0
    s_all = turbulence_seeds(3, np.arange(10))
    assert np.array_equal(turbulence_seeds(3, [7, 2]), s_all[[7, 2]])
    assert len(np.unique(s_all)) == 10 and (s_all >= 0).all()


def test_samplers_are_a_registry_and_a_new_one_is_one_registration():
    from gncsim.dispersion.sampling import SAMPLERS

    assert SAMPLERS.names()[:2] == ("lhs", "random")
    SAMPLERS.register("midpoints", lambda n, d, rng: (np.arange(n)[:, None] + 0.5) / n * np.ones((1, d)),
                      replace=True)
    try:
        u = unit_design(4, 2, seed=1, method="midpoints")
        np.testing.assert_allclose(u[:, 0], [0.125, 0.375, 0.625, 0.875])
        SAMPLERS.register("broken", lambda n, d, rng: np.ones((n, d)), replace=True)
        with pytest.raises(ValueError, match=r"must return an \(4, 2\) array in \[0, 1\)"):
            unit_design(4, 2, seed=1, method="broken")
    finally:
        SAMPLERS.unregister("midpoints")
        SAMPLERS.unregister("broken")
