"""What every sensor block shares: the EKF's error-state layout, per-flight noise, the frame rotation.

Error state of the navigation filter (15 elements, the layout every sensor's
observation matrix H is written in): position error δp (ENU, m), velocity
error δv (ENU, m/s), attitude error δθ (small rotation of the body frame,
rad), gyro bias error δb_g (rad/s) and accelerometer bias error δb_a (m/s²).

Noise is reproducible per flight: flight ``i`` of a batch draws from its own
generator, seeded by ``numpy.random.SeedSequence(flight_seed, spawn_key=(key,))``
where ``key`` is fixed by the sensor's name. A flight therefore gets the
same numbers in a batch of one or of a thousand, whatever its position in
the batch.
"""

from __future__ import annotations

import zlib
from typing import ClassVar

import numpy as np

from ..blocks import Block

__all__ = ["ERROR_STATE", "N_ERROR_STATE", "FlightNoise", "NormalStream", "SensorBlock", "dcm_bi_batch", "skew",
           "cross", "quantise", "per_flight", "PerFlight"]

#: Slices of the filter's error state.
ERROR_STATE = {"position": slice(0, 3), "velocity": slice(3, 6), "attitude": slice(6, 9),
               "gyro_bias": slice(9, 12), "accel_bias": slice(12, 15)}
#: Size of the error state.
N_ERROR_STATE = 15


def dcm_bi_batch(q: np.ndarray) -> np.ndarray:
    """C_BI(q_IB) of eq. (6) for every quaternion of ``q`` (N, 4), scalar first: inertial → body, (N, 3, 3)."""
    q0, q1, q2, q3 = (q[:, k] for k in range(4))
    c = np.empty((q.shape[0], 3, 3))
    c[:, 0, 0] = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    c[:, 0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    c[:, 0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    c[:, 1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    c[:, 1, 1] = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
    c[:, 1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    c[:, 2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    c[:, 2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    c[:, 2, 2] = 1.0 - 2.0 * (q1 * q1 + q2 * q2)
    return c


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of every row (…, 3) (``numpy.cross`` without its overhead on small batches)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v×] of every row of ``v`` (N, 3): (N, 3, 3)."""
    s = np.zeros(v.shape[:-1] + (3, 3))
    s[..., 0, 1], s[..., 0, 2] = -v[..., 2], v[..., 1]
    s[..., 1, 0], s[..., 1, 2] = v[..., 2], -v[..., 0]
    s[..., 2, 0], s[..., 2, 1] = -v[..., 1], v[..., 0]
    return s


class FlightNoise:
    """One random generator per flight, each seeded from its flight's seed and the sensor's name.

    Parameters
    ----------
    seeds : sequence of int
        The seed of every flight of the batch.
    name : str
        The sensor's name (makes the streams of two sensors of one flight independent).

    Examples
    --------
    >>> a = FlightNoise([7, 8], "imu").normal(3)
    >>> b = FlightNoise([8], "imu").normal(3)
    >>> bool(np.all(a[1] == b[0]))
    True
    """

    def __init__(self, seeds, name: str):
        key = zlib.crc32(name.encode("utf-8"))
        self.generators = [np.random.default_rng(np.random.SeedSequence(int(s), spawn_key=(key,))) for s in seeds]

    @property
    def n(self) -> int:
        """Number of flights."""
        return len(self.generators)

    def normal(self, k: int) -> np.ndarray:
        """Standard normal draws, ``k`` per flight: (N, k)."""
        if self.n == 1:
            return self.generators[0].standard_normal((1, k))
        out = np.empty((self.n, k))
        for g, row in zip(self.generators, out):  # (each row filled as standard_normal(k) would draw it)
            g.standard_normal(out=row)
        return out

    def uniform(self) -> np.ndarray:
        """One uniform draw in [0, 1) per flight: (N,)."""
        return np.array([g.random() for g in self.generators])

    def stream(self, k: int, chunk: int = 256) -> "NormalStream":
        """Standard normal draws, ``k`` per flight and sample, drawn ``chunk`` samples at a time."""
        return NormalStream(self, k, chunk)


class NormalStream:
    """A sensor's standard normal draws, ``k`` per flight and sample, drawn ahead in chunks.

    Each flight's generator fills ``chunk × k`` numbers at once; they are the numbers ``chunk``
    successive calls of ``normal(k)`` would give (numpy draws a block element by element, in
    order), so a sensor that takes all its per-sample normals from the stream reads the same noise
    as one that draws them sample by sample. Nothing else may draw from the generators meanwhile.

    Parameters
    ----------
    noise : FlightNoise
        The flights' generators.
    k : int
        Draws per flight and sample.
    chunk : int
        Samples drawn at a time.
    """

    def __init__(self, noise: FlightNoise, k: int, chunk: int = 256):
        self.noise, self.k, self.chunk = noise, int(k), int(chunk)
        self._buffer = np.empty((noise.n, self.chunk, self.k))
        self._next = self.chunk

    def next(self) -> np.ndarray:
        """The next sample's draws, (N, k) (a view: valid until the next call)."""
        if self._next == self.chunk:
            for g, row in zip(self.noise.generators, self._buffer):
                g.standard_normal(out=row)
            self._next = 0
        j = self._next
        self._next = j + 1
        return self._buffer[:, j, :]


class SensorBlock(Block):
    """Base of the sensor blocks: the per-flight seeds, the noise streams and the EKF interface.

    Subclasses implement :meth:`step` and set :attr:`measurement_size`; they
    expose :meth:`measurement_covariance` (R) and :meth:`observation_matrix`
    (H, rows of the measurement, columns of :data:`ERROR_STATE`).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Sample rate, Hz.
    seed : int or sequence of int
        The flights' seeds: one for every flight, or one shared by the batch.
    """

    kind = "sensor"
    measurement_size: ClassVar[int] = 0

    def __init__(self, name: str, rate_hz: float, *, seed=0, sources=None):
        super().__init__(name, rate_hz, sources)
        self.seeds = np.atleast_1d(np.asarray(seed, dtype=np.int64))
        if np.any(self.seeds < 0):
            raise ValueError(f"sensor {name!r}: seeds must not be negative")
        self.noise: FlightNoise | None = None
        self.n = 0

    @property
    def period(self) -> float:
        """Output period Δt, s."""
        return 1.0 / self.rate_hz

    def reset(self, n: int) -> None:
        """Make the noise streams of ``n`` flights (their seeds, or the one seed repeated)."""
        if self.seeds.size not in (1, n):
            raise ValueError(f"sensor {self.name!r} has {self.seeds.size} flight seeds for a batch of {n}")
        seeds = np.broadcast_to(self.seeds, (n,)) if self.seeds.size == 1 else self.seeds
        self.noise = FlightNoise(seeds.tolist(), self.name)
        self.n = int(n)
        self._reset_state(n)

    def _reset_state(self, n: int) -> None:
        """Reset the sensor's own state (lags, Gauss-Markov biases) for ``n`` flights."""

    def measurement_covariance(self, *args) -> np.ndarray:
        """Measurement noise covariance R, in the measurement's units squared."""
        raise NotImplementedError

    def observation_matrix(self, *args) -> np.ndarray:
        """Observation matrix H of the measurement against :data:`ERROR_STATE`."""
        raise NotImplementedError


class PerFlight(np.ndarray):
    """An array whose leading axis is the flights of the batch (a parameter dispersed per flight, contract C3).

    It behaves as the ndarray it is; the mark only removes the ambiguity of a per-flight scalar
    in a batch of three against a per-axis triple. Make one with ``PerFlight.of(values)``.
    """

    @classmethod
    def of(cls, values) -> "PerFlight":
        """``values`` (N, ...) marked as one value per flight."""
        return np.ascontiguousarray(values, dtype=float).view(cls)


def per_flight(value, shape: tuple, n: int, what: str) -> np.ndarray:
    """A parameter as one value per flight: ``value`` of shape ``shape`` (or a scalar) for all, or (N,) + shape.

    Parameters
    ----------
    value : float or array_like
        The parameter: a scalar, an array of ``shape``, a per-flight array of shape (n,) + ``shape``, or a
        :class:`PerFlight` array of shape (n,) (one value per flight, the same on every axis of ``shape``).
    shape : tuple
        Shape of one flight's value (``()`` for a scalar, ``(3,)`` for a triad).
    n : int
        Number of flights.
    what : str
        The parameter's name, for the error.

    Returns
    -------
    ndarray (n,) + shape
        A new contiguous float array.

    Raises
    ------
    ValueError
        For any other shape.
    """
    shape = tuple(shape)
    a = np.asarray(value, dtype=float)
    if isinstance(value, PerFlight) and a.shape == (n,) and shape:
        a = a.reshape((n,) + (1,) * len(shape))
        return np.ascontiguousarray(np.broadcast_to(a, (n,) + shape)).view(np.ndarray).copy()
    if not isinstance(value, PerFlight) and (a.ndim == 0 or a.shape == shape):
        return np.ascontiguousarray(np.broadcast_to(a, (n,) + shape)).view(np.ndarray).copy()
    if a.shape == (n,) + shape:
        return np.array(a, dtype=float).view(np.ndarray)
    raise ValueError(f"{what} has shape {a.shape}: give one value, {shape or 'a number'}, or one per flight "
                     f"({(n,) + shape}) for a batch of {n}")


def quantise(x: np.ndarray, resolution: float) -> np.ndarray:
    """``x`` rounded to the nearest multiple of ``resolution`` (unchanged where it is 0; per flight if (N,))."""
    r = np.asarray(resolution, dtype=float)
    if r.ndim == 0:
        if r <= 0.0:
            return x
        return np.round(x / r) * r
    r = r.reshape(r.shape + (1,) * (np.ndim(x) - r.ndim))
    return np.where(r > 0.0, np.round(x / np.where(r > 0.0, r, 1.0)) * r, x)
