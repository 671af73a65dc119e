"""The environment at the flight in compiled form: the atmosphere table and the wind of eq. (8) to eq. (13)."""

from __future__ import annotations

import math

import numpy as np

from .jit import njit

from . import layout as L
from .interpolation import uniform_bracket

__all__ = ["atmosphere_at", "wind_at", "ar1_filter"]


@njit(cache=True, inline="always")
def atmosphere_at(atm, z_asl):
    """Pressure (Pa), temperature (K), density (kg/m³) and speed of sound (m/s) at ``z_asl``.

    Linear interpolation of the flight's :class:`~gncsim.dynamics.tables.AtmosphereTable`.
    """
    grid, tab = atm.grid, atm.values
    i, f = uniform_bracket(grid[0], grid[1], tab.shape[0], z_asl)
    p = tab[i, 0] + f * (tab[i + 1, 0] - tab[i, 0])
    temp = tab[i, 1] + f * (tab[i + 1, 1] - tab[i, 1])
    rho = tab[i, 2] + f * (tab[i + 1, 2] - tab[i, 2])
    a_snd = tab[i, 3] + f * (tab[i + 1, 3] - tab[i, 3])
    return p, temp, rho, a_snd


@njit(cache=True, inline="always")
def wind_at(z_asl, prm, atm, turb_grid, turb_row):
    """Wind vector (east, north, up) in ENU at altitude ``z_asl``: eq. (8) to eq. (13).

    The tabulated profile wind (weather file, zero for ISA) is added to the
    power-law mean wind of eq. (8) with the logarithmic veer of eq. (9) and the
    direction of eq. (10), and the AR(1) turbulence of eq. (11), eq. (12) and eq. (13) sampled
    on the flight's own grid.
    """
    grid, tab = atm.grid, atm.values
    i, f = uniform_bracket(grid[0], grid[1], tab.shape[0], z_asl)
    we = tab[i, 4] + f * (tab[i + 1, 4] - tab[i, 4])
    wn = tab[i, 5] + f * (tab[i + 1, 5] - tab[i, 5])
    wu = 0.0
    h = z_asl - prm[L.P_Z_GROUND]
    u0 = prm[L.P_WIND_U0]
    if u0 != 0.0 and h > 0.0:
        zref = prm[L.P_WIND_ZREF]
        speed = u0 * (h / zref) ** prm[L.P_WIND_ALPHA]  # eq. (8)
        veer = prm[L.P_WIND_VEER] * math.log(h / zref + 1.0)  # eq. (9)
        lim = prm[L.P_WIND_VEER_LIMIT]
        if veer > lim:
            veer = lim
        elif veer < -lim:
            veer = -lim
        theta = prm[L.P_WIND_THETA0] + veer
        we += speed * math.cos(theta)  # eq. (10)
        wn += speed * math.sin(theta)
    ti = prm[L.P_TURB_INTENSITY] * u0
    if ti > 0.0 and h > 0.0:
        # unit-scale AR(1) samples times I0·U0, eq. (11), eq. (12) and eq. (13)
        j, g = uniform_bracket(turb_grid[0], turb_grid[1], turb_row.shape[0], h)
        we += ti * (turb_row[j, 0] + g * (turb_row[j + 1, 0] - turb_row[j, 0]))
        wn += ti * (turb_row[j, 1] + g * (turb_row[j + 1, 1] - turb_row[j, 1]))
        wu += ti * prm[L.P_TURB_KW] * (turb_row[j, 2] + g * (turb_row[j + 1, 2] - turb_row[j, 2]))
    return we, wn, wu


@njit(cache=True)
def ar1_filter(drive, rho):
    """The AR(1) recursion of eq. (11), n_i = ρ n_{i-1} + d_i, down the rows of ``drive`` (n, m).

    ``drive`` holds the innovations d_i = sqrt(1 − ρ²) σ(z_i) ξ_i (the first row σ(z_0) ξ_0); the result
    has the shape of ``drive``. Compiled rather than taken from ``scipy.signal.lfilter``, whose import
    (with ``scipy.stats``) would cost every Monte Carlo worker about 0.6 s; the sums are the same.
    """
    out = np.empty_like(drive)
    n, m = drive.shape
    for j in range(m):
        out[0, j] = drive[0, j]
    for i in range(1, n):
        for j in range(m):
            out[i, j] = drive[i, j] + rho * out[i - 1, j]
    return out
