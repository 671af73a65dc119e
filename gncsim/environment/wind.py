"""Wind: power law with logarithmic veer and AR(1) turbulence, eqs. (8)–(13).

The mean wind is evaluated inside the compiled plant
(:func:`gncsim.dynamics.kernel.wind_at`) from the parameters of
:class:`WindModel`. The turbulence of eqs. (11)–(12) is drawn here, once per
flight, on a uniform grid of height above ground, and the plant interpolates
it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["WindModel", "mean_wind", "turbulence_samples"]


@dataclass(frozen=True)
class WindModel:
    """Parameters of eqs. (8)–(13).

    Parameters
    ----------
    speed : float
        Reference speed U0 at ``reference_height``, m/s.
    reference_height : float
        z_ref, m above ground.
    shear_exponent : float
        α of eq. (8).
    direction : float
        θ0 of eq. (10), rad: the direction the wind blows toward, counter-clockwise from East.
    veer : float
        k of eq. (9), rad.
    veer_limit : float
        Limit on |k ln(z/z_ref + 1)|, rad (45° in the paper).
    turbulence_intensity : float
        I0 of eq. (12); 0 disables turbulence.
    correlation : float
        ρ of eq. (11) between samples ``turbulence_step`` apart.
    vertical_scale : float
        k_w of eq. (13).
    turbulence_step : float
        Altitude step of the AR(1) samples, m.
    seed : int
        Seed of the turbulence draw.
    """

    speed: float = 0.0
    reference_height: float = 10.0
    shear_exponent: float = 0.14
    direction: float = 0.0
    veer: float = 0.0
    veer_limit: float = math.radians(45.0)
    turbulence_intensity: float = 0.0
    correlation: float = 0.9
    vertical_scale: float = 0.5
    turbulence_step: float = 10.0
    seed: int = 0


def mean_wind(model: WindModel, height):
    """Mean wind vector (east, north, up) at height above ground, eqs. (8)–(10)."""
    z = np.maximum(np.asarray(height, dtype=float), 0.0)
    u = model.speed * (z / model.reference_height) ** model.shear_exponent  # eq. (8)
    veer = np.clip(model.veer * np.log(z / model.reference_height + 1.0), -model.veer_limit, model.veer_limit)
    theta = model.direction + veer  # eq. (9)
    return np.stack([u * np.cos(theta), u * np.sin(theta), np.zeros_like(u)], axis=-1)  # eq. (10)


def turbulence_samples(model: WindModel, top: float, rng: np.random.Generator | None = None) -> np.ndarray:
    """AR(1) turbulence (n_x, n_y, n_z) on the grid 0, step, 2·step, … ≥ ``top``, eqs. (11)–(12).

    The vertical attenuation k_w of eq. (13) is applied by the plant.
    Returns an array of shape (n, 3); zeros when the intensity is 0.
    """
    n = int(math.ceil(max(top, model.turbulence_step) / model.turbulence_step)) + 2
    z = np.arange(n) * model.turbulence_step
    out = np.zeros((n, 3))
    if model.turbulence_intensity <= 0.0 or model.speed <= 0.0:
        return out
    rng = rng if rng is not None else np.random.default_rng(model.seed)
    sigma = model.turbulence_intensity * model.speed * (np.maximum(z, 1e-9) / model.reference_height) ** model.shear_exponent  # eq. (12)
    rho = model.correlation
    xi = rng.standard_normal((n, 3))
    drive = math.sqrt(1.0 - rho * rho) * sigma[:, None] * xi
    drive[0] = sigma[0] * xi[0]
    # eq. (11): n_i = ρ n_{i-1} + sqrt(1 - ρ²) σ(z_i) ξ_i, compiled: ahead of time when the plant's module is
    # built, so that drawing it needs no numba (:mod:`gncsim.dynamics.aot`)
    from ..dynamics.aot import ar1_filter_function

    out[:] = ar1_filter_function()(drive, rho)
    return out
