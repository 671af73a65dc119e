"""Sample designs: Latin Hypercube (default) or plain random, and per-sample seeds.

The whole design is drawn up front from the run's seed, so sample ``i`` has
the same inputs whatever the number of workers, the batch size, or whether
the run was resumed. Each sample's turbulence seed is derived from the run
seed and the sample index alone (``numpy.random.SeedSequence``).
"""

from __future__ import annotations

import numpy as np

from ..registry import Registry

__all__ = ["SAMPLERS", "unit_design", "sample_values", "turbulence_seeds", "random_seed"]

#: Samplers by name (``dispersions.sampling``): each maps ``(n, d, rng)`` to an ``(n, d)`` design on [0, 1)^d.
SAMPLERS = Registry("sampler", "(n: int, d: int, rng: numpy.random.Generator) -> ndarray (n, d) in [0, 1)")


@SAMPLERS.register("lhs")
def latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """Scrambled Latin Hypercube (``scipy.stats.qmc.LatinHypercube``): each of the ``n`` equal-probability
    strata of every parameter holds exactly one sample."""
    from scipy.stats import qmc  # here, not at import: a Monte Carlo worker samples nothing

    return qmc.LatinHypercube(d, rng=rng).random(n)


@SAMPLERS.register("random")
def independent_uniform(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """Independent uniform draws."""
    return rng.random((n, d))


def _rng(seed: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(stream,)))


def unit_design(n: int, d: int, seed: int, method: str = "lhs") -> np.ndarray:
    """An ``(n, d)`` design on the unit hypercube [0, 1)^d.

    Parameters
    ----------
    n : int
        Number of samples.
    d : int
        Number of uncertain parameters.
    seed : int
        Run seed.
    method : str
        A name of :data:`SAMPLERS` (``lhs``, the default, or ``random``) or a Python path
        ``package.module:function`` with the same signature.

    Returns
    -------
    ndarray (n, d)
        The design, reproducible from ``seed``.
    """
    sampler = SAMPLERS.get(method)
    if d == 0:
        return np.zeros((n, 0))
    design = np.asarray(sampler(n, d, _rng(seed, 0)), dtype=float)
    if design.shape != (n, d) or not np.all((design >= 0.0) & (design < 1.0)):
        raise ValueError(f"sampler {method!r} must return an ({n}, {d}) array in [0, 1)")
    return design


def sample_values(distributions, unit: np.ndarray) -> np.ndarray:
    """Map a unit design through each column's distribution (inverse CDF)."""
    out = np.empty_like(unit, dtype=float)
    for j, dist in enumerate(distributions):
        out[:, j] = dist.ppf(unit[:, j])
    return out


def turbulence_seeds(seed: int, indices) -> np.ndarray:
    """Turbulence seed of every sample index (int64, from the run seed and the index only)."""
    idx = np.asarray(indices, dtype=np.int64)
    out = np.empty(idx.shape, dtype=np.int64)
    for k, i in enumerate(idx.ravel()):
        state = np.random.SeedSequence(int(seed), spawn_key=(1, int(i))).generate_state(1, np.uint64)[0]
        out.ravel()[k] = np.int64(state >> np.uint64(1))
    return out


def random_seed() -> int:
    """A fresh seed from the operating system's entropy (recorded so that a run can be repeated)."""
    return int(np.random.SeedSequence().entropy % (2**63))
