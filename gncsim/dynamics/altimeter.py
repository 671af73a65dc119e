"""The recovery altimeter: the altitude the apogee and altitude parachute triggers fire on.

Without an altimeter (``altimeter_rate`` 0) the triggers use the true state. With one, every
1/``rate`` s the altimeter reads the static pressure of the flight's own atmosphere at the CG plus
white noise of standard deviation σ_p, passes it through a first-order lag of time constant τ
(p_f ← p_f + (1 − e^(−Δt/τ))(p − p_f); no lag: p_f = p) and converts it the way flight computers do:
h = h_p(p_f) − h_p(p_pad), the standard pressure altitude :func:`standard_pressure_altitude`
referenced to the pressure at the pad (the site elevation). After lift-off it declares apogee at the
first sample after rail exit whose altitude is ``altimeter_margin`` metres below the running maximum of its
altitudes; an altitude trigger fires at the first sample after that at or below its height.

The noise is a counter-based stream: sample k of a flight is the Box–Muller normal of the
splitmix64 outputs k₁ = 2k + 1 and k₂ = 2k + 2 of the flight's seed (:func:`normal_sample`), so a
flight's noise depends only on its seed and the sample's time, not on the batch it flies in.
"""

from __future__ import annotations

import math

import numpy as np
from .jit import njit

from ..environment.atmosphere import G0, R_AIR
from . import layout as L
from .bookkeeping import (A_ALT_APOGEE, A_ALT_H, A_ALT_HMAX, A_ALT_LAST_T, A_ALT_NEXT_T, A_ALT_PF, A_ALT_PREF,
                          A_APOGEE)
from .environment import atmosphere_at

__all__ = ["ISA_T0", "ISA_LAPSE", "ISA_P0", "ISA_EXPONENT", "standard_pressure_altitude", "splitmix64",
           "normal_sample", "altimeter_sample", "altimeter_apogee", "altimeter_height"]

#: Sea-level temperature (K), lapse rate (K/m) and pressure (Pa) of the ISA troposphere.
ISA_T0, ISA_LAPSE, ISA_P0 = 288.15, 0.0065, 101_325.0
#: R L / g₀ of the troposphere's pressure law.
ISA_EXPONENT = R_AIR * ISA_LAPSE / G0

_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TWO_53 = 1.0 / 9007199254740992.0


def standard_pressure_altitude(p):
    """Standard pressure altitude of the pressure ``p``, Pa → m: h_p = (T₀/L)(1 − (p/p₀)^(R L/g₀)).

    The ISA troposphere formula flight computers use (T₀ = 288.15 K, L = 0.0065 K/m, p₀ = 101 325 Pa).
    Works on a float (compiled) and on an ndarray (NumPy).
    """
    return (ISA_T0 / ISA_LAPSE) * (1.0 - (p / ISA_P0) ** ISA_EXPONENT)


_pressure_altitude = njit(cache=True, inline="always")(standard_pressure_altitude)


@njit(cache=True, inline="always")
def splitmix64(z):
    """The splitmix64 finaliser of the uint64 ``z`` (Steele, Lea and Flood 2014): a well-mixed uint64."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True, inline="always")
def normal_sample(seed, k):
    """Standard normal number ``k`` (k ≥ 0) of the stream of ``seed``: Box–Muller of two splitmix64 uniforms."""
    s = np.uint64(seed)
    kk = np.uint64(2 * k + 1)
    a = splitmix64(s + kk * _GAMMA)
    b = splitmix64(s + (kk + np.uint64(1)) * _GAMMA)
    u1 = (float(a >> _S11) + 1.0) * _TWO_53  # (0, 1]
    u2 = float(b >> _S11) * _TWO_53  # [0, 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(cache=True, inline="always")
def altimeter_apogee(prm, aux):
    """Whether apogee has been reached for the parachute triggers: by the altimeter, or by the truth without one."""
    if prm[L.P_ALTIMETER_RATE] > 0.0:
        return aux[A_ALT_APOGEE] > 0.0
    return aux[A_APOGEE] > 0.0


@njit(cache=True, inline="always")
def altimeter_height(x, prm, aux):
    """Height above the ground the altitude triggers compare: the altimeter's, or the truth without one, m."""
    if prm[L.P_ALTIMETER_RATE] > 0.0:
        return aux[A_ALT_H]
    return x[2] - prm[L.P_Z_GROUND]


@njit(cache=True, inline="always")
def altimeter_sample(t, x, prm, aux, ev, atm):
    """Take the altimeter's sample due at ``t``, if one is; True when apogee was detected at this sample.

    Sample k is taken at k/rate (the step ends there, :func:`~gncsim.dynamics.phases.step_end`). The pad
    pressure is the atmosphere's at the site elevation (a noise-free zero, as from many pad samples) and the
    filter starts from it; the running maximum starts at rail exit.
    """
    rate = prm[L.P_ALTIMETER_RATE]
    if rate <= 0.0 or t < aux[A_ALT_NEXT_T] - 1e-9:
        return False
    k = int(math.floor(t * rate + 0.5))
    p = atmosphere_at(atm, x[2])[0] + prm[L.P_ALTIMETER_NOISE] * normal_sample(prm[L.P_ALTIMETER_SEED], k)
    tau = prm[L.P_ALTIMETER_LAG]
    if aux[A_ALT_PREF] <= 0.0:  # the first sample: the filter starts from the pad pressure
        aux[A_ALT_PREF] = atmosphere_at(atm, prm[L.P_Z_GROUND])[0]
        aux[A_ALT_PF] = aux[A_ALT_PREF]
        aux[A_ALT_HMAX] = -1.0e300
        aux[A_ALT_LAST_T] = t - 1.0 / rate
    gain = 1.0 if tau <= 0.0 else 1.0 - math.exp(-(t - aux[A_ALT_LAST_T]) / tau)
    aux[A_ALT_PF] += gain * (p - aux[A_ALT_PF])
    aux[A_ALT_LAST_T] = t
    aux[A_ALT_NEXT_T] = (k + 1) / rate
    h = _pressure_altitude(aux[A_ALT_PF]) - _pressure_altitude(aux[A_ALT_PREF])
    aux[A_ALT_H] = h
    if ev[L.E_RAIL_EXIT_TIME] != ev[L.E_RAIL_EXIT_TIME]:
        return False  # on the rail: no maximum yet
    if h > aux[A_ALT_HMAX]:
        aux[A_ALT_HMAX] = h
    if aux[A_ALT_APOGEE] == 0.0 and h < aux[A_ALT_HMAX] - prm[L.P_ALTIMETER_MARGIN]:
        aux[A_ALT_APOGEE] = 1.0
        return True
    return False
