"""Barometer: static pressure from the flight's own atmosphere, with lag, bias, noise and quantisation.

The pressure is the plant's (:attr:`PlantTruth.pressure`: ISA, ERA5 or a sounding, whatever the
rocket file flies). The sensor's response is a first-order lag of time constant τ
(p_f ← p_f + (1 − e^(−Δt/τ))(p − p_f), Δt the interval since the last output), then a constant bias and
white noise are added and the output is rounded to the resolution.

Altitude is computed the way flight computers compute it: the pressure altitude of the
standard atmosphere's troposphere, h_p(p) = (T₀/L)(1 − (p/p₀)^(R L/g₀)) with T₀ = 288.15 K,
L = 0.0065 K/m, p₀ = 101 325 Pa, R = 287.05287 J/(kg·K), g₀ = 9.80665 m/s², taken relative to
the ground reference: the mean pressure of the first ``reference_samples`` samples on the pad
(the "zero at boot" of an altimeter). The reported altitude is h_p(p) − h_p(p_ref), a height
above the pad. It differs from the true height by the non-standard temperature of the day and
by the geopotential-to-geometric difference (z²/R_E: 1.4 m at 3 km).
"""

from __future__ import annotations

import math

import numpy as np

from ...dynamics.altimeter import ISA_EXPONENT, ISA_LAPSE, ISA_P0, ISA_T0, standard_pressure_altitude
from ...flight.truth import TRUTH_COLUMNS, PlantTruth, truth_block
from ..messages import BarometerSample
from . import kernels as K
from .base import ERROR_STATE, N_ERROR_STATE, SensorBlock, per_flight

__all__ = ["Barometer", "pressure_altitude", "pressure_altitude_slope"]

_T0, _LAPSE, _P0, _EXPONENT = ISA_T0, ISA_LAPSE, ISA_P0, ISA_EXPONENT
_PRESSURE = TRUTH_COLUMNS["pressure"]


def _scalar(value):
    """A float, or one value per flight ((N,) array)."""
    a = np.asarray(value, dtype=float)
    return float(a) if a.ndim == 0 else a.reshape(-1).copy()


def pressure_altitude(p) -> np.ndarray:
    """Standard pressure altitude of the pressure ``p``, Pa → m (troposphere formula)."""
    return standard_pressure_altitude(np.asarray(p, dtype=float))


def pressure_altitude_slope(p) -> np.ndarray:
    """dh_p/dp at ``p``, m/Pa (negative)."""
    p = np.asarray(p, dtype=float)
    return -(_T0 / _LAPSE) * _EXPONENT * np.power(p / _P0, _EXPONENT - 1.0) / _P0


class Barometer(SensorBlock):
    """A static-pressure sensor and the altitude a flight computer derives from it.

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Output rate, Hz.
    noise_pa : float
        Standard deviation of the white noise, Pa.
    bias_pa : float
        Constant bias, Pa.
    resolution_pa : float
        Output quantum, Pa (0: none).
    lag_s : float
        Time constant of the first-order lag, s (0: none).
    reference_samples : int
        Number of pad samples averaged for the ground reference pressure.

        The noise, bias, resolution and lag may be given per flight ((N,) arrays).
    seed : int or sequence of int
        The flights' seeds.
    """

    inputs = {"truth": PlantTruth}
    outputs = {"baro": BarometerSample}
    measurement_size = 1

    def __init__(self, name: str = "baro", rate_hz: float = 50.0, *, noise_pa: float = 0.0, bias_pa: float = 0.0,
                 resolution_pa: float = 0.0, lag_s: float = 0.0, reference_samples: int = 10, seed=0,
                 sources=None):
        super().__init__(name, rate_hz, seed=seed, sources=sources)
        self.noise_pa, self.bias_pa = _scalar(noise_pa), _scalar(bias_pa)
        self.resolution_pa, self.lag_s = _scalar(resolution_pa), _scalar(lag_s)
        self.reference_samples = int(reference_samples)
        if (np.any(self.noise_pa < 0) or np.any(self.resolution_pa < 0) or np.any(self.lag_s < 0)
                or self.reference_samples < 1):
            raise ValueError(f"barometer {name!r}: noise, resolution and lag must not be negative, "
                             "and the reference needs at least one sample")

    def _reset_state(self, n):
        self._first = True
        self._filtered = np.zeros(n)
        self._ref_sum = np.zeros(n)
        self._ref_count = 0
        self.reference_pressure = np.full(n, np.nan)
        self._lag = per_flight(self.lag_s, (), n, "lag_s")
        self._gain = self._lag_gain(self.period)
        self._gains = {}  # interval → gain, for the intervals other than the period
        self._arrays = (per_flight(self.bias_pa, (), n, "bias_pa"), per_flight(self.noise_pa, (), n, "noise_pa"),
                        per_flight(self.resolution_pa, (), n, "resolution_pa"))
        self._eta = self.noise.stream(1)
        self._last_t = None

    def _lag_gain(self, dt: float) -> np.ndarray:
        """1 − e^(−Δt/τ) of every flight (1 without lag)."""
        gain = np.ones(self._lag.shape[0])
        has_lag = self._lag > 0.0
        gain[has_lag] = 1.0 - np.exp(-dt / self._lag[has_lag])
        return gain

    def step(self, t, inputs):
        """One pressure sample and its altitude for every flight (:func:`~.kernels.barometer_sample`)."""
        truth = inputs["truth"]
        block = truth_block(truth)
        p = truth.pressure if block is None else block[:, _PRESSURE]
        use = self._ref_count < self.reference_samples
        if use:
            self._ref_count += 1
        measured, altitude = np.empty(self.n), np.empty(self.n)
        bias, noise, resolution = self._arrays
        # the lag over the interval since the last sample: its period, or more when the loop thins the sensor
        dt = self.period if self._last_t is None else t - self._last_t
        self._last_t = t
        if abs(dt - self.period) < 1e-9:
            gain = self._gain
        else:  # (thinned under the parachute: the same few intervals again and again)
            gain = self._gains.get(dt)
            if gain is None:
                if len(self._gains) > 64:
                    self._gains.clear()
                gain = self._gains[dt] = self._lag_gain(dt)
        K.barometer_sample(p, self._filtered, self._first, gain, bias, noise, resolution, self._eta.next(), use,
                           self._ref_sum, float(self._ref_count), self.reference_pressure, _EXPONENT, measured,
                           altitude)
        self._first = False
        return {"baro": BarometerSample(t, measured, altitude)}

    def measurement_covariance(self, pressure) -> np.ndarray:
        """R of the altitude at ``pressure`` (N,): (dh/dp)²(σ_p² + q²/12), (N, 1, 1), m²."""
        s = pressure_altitude_slope(pressure)
        var = s * s * (np.asarray(self.noise_pa) ** 2 + np.asarray(self.resolution_pa) ** 2 / 12.0)
        return np.asarray(var, dtype=float).reshape(-1, 1, 1)

    def observation_matrix(self) -> np.ndarray:
        """H (1, 15): the altitude error is the Up component of the position error."""
        h = np.zeros((1, N_ERROR_STATE))
        h[0, ERROR_STATE["position"].start + 2] = 1.0
        return h
