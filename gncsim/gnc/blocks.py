"""Flight-software blocks: discrete-time components with declared ports and a rate.

A block (sensor, navigation filter, controller or actuator) declares what it
reads (``inputs``: port name → message type), what it writes (``outputs``)
and its sample rate. The flight loop calls :meth:`Block.step` at the block's
sample instants (paper section VI.A: each component has its own output rate,
period, last and next output time, independent of the plant's time step),
with the latest message on every input port, vectorised over the batch.

The blocks here are the simple ones every loop can use: navigation that
returns the true state, a controller that holds fixed fin deflections, and
fins that take the commanded deflection at once within a limit. Sensors,
filters and controllers of their own live in their own modules and register
in :mod:`gncsim.gnc.registry`.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ..flight.truth import PlantTruth
from .messages import ControlCommand, FinDeflections, Message, NavEstimate

__all__ = ["Block", "Schedule", "TruthNavigation", "FixedDeflection", "IdealFinActuator"]


class Schedule:
    """When a block runs: its period and its last and next output times (paper section VI.A).

    Sample ``k`` is at ``k / rate_hz``, computed from the count rather than by
    adding periods, so the instants do not drift.

    Parameters
    ----------
    rate_hz : float
        Output rate, Hz (finite and positive).

    Examples
    --------
    >>> s = Schedule(50.0)
    >>> s.next_time, s.is_due(0.0)
    (0.0, True)
    >>> s.advance(0.0); s.next_time
    0.02
    """

    def __init__(self, rate_hz: float):
        rate_hz = float(rate_hz)
        if not (math.isfinite(rate_hz) and rate_hz > 0.0):
            raise ValueError(f"a sample rate must be finite and positive, got {rate_hz!r} Hz")
        self.rate_hz = rate_hz
        self.period = 1.0 / rate_hz
        self.count = 0
        self.stride = 1
        self.last_time = -math.inf
        #: Time of the next output, s (sample ``count`` of the grid ``k / rate_hz``; inf once stopped).
        self.next_time = 0.0

    def is_due(self, t: float, tol: float = 1e-9) -> bool:
        """Whether the block must run at time ``t``."""
        return self.next_time <= t + tol

    def advance(self, t: float) -> None:
        """Record an output at ``t`` and move to the next sample."""
        self.last_time = t
        self.count += self.stride
        if self.next_time != math.inf:
            self.next_time = self.count * self.period

    def thin(self, rate_hz: float | None) -> None:
        """Run at about ``rate_hz`` from now on, on the same grid: every m-th sample, m = round(rate / rate_hz).

        ``None`` keeps the rate; 0 stops the block (its next output is never due). The instants stay
        multiples of the original period, so a thinned block still runs together with the others.
        """
        if rate_hz is None:
            return
        if rate_hz <= 0.0:
            self.next_time = math.inf
            return
        self.stride = max(1, round(self.rate_hz / float(rate_hz)))
        self.count = -(-self.count // self.stride) * self.stride
        self.next_time = self.count * self.period


class Block:
    """Base class of a flight-software block.

    Subclasses set the class attributes ``kind`` (``'sensor'``, ``'navigation'``,
    ``'controller'`` or ``'actuator'``), ``inputs`` and ``outputs`` (port name →
    message type), and implement :meth:`step`. The plant's truth is the
    :class:`~gncsim.flight.truth.PlantTruth` message type; plant inputs are
    :class:`~gncsim.gnc.messages.FinDeflections` and
    :class:`~gncsim.gnc.messages.BodyForceMoment`.

    Parameters
    ----------
    name : str
        The block's name (unique in a loop; used in the wiring, records and logs).
    rate_hz : float
        Sample rate, Hz.
    sources : dict, optional
        Input port → producing block's name, where more than one block produces the port's message type.
    """

    kind: ClassVar[str] = "block"
    inputs: ClassVar[dict[str, type]] = {}
    outputs: ClassVar[dict[str, type]] = {}
    #: Rate under the parachute, Hz, once every flight of the batch is in the 3-DOF descent (eq. (16)): 0 stops
    #: the block, ``math.inf`` keeps :attr:`rate_hz`; None: 10 Hz for sensors and navigation, 0 for
    #: controllers and actuators (:func:`gncsim.gnc.software.descent_rate`). The loop thins the block's own
    #: sample grid (:meth:`Schedule.thin`).
    descent_rate_hz: ClassVar[float | None] = None

    def __init__(self, name: str, rate_hz: float, sources: dict[str, str] | None = None):
        if not isinstance(name, str) or not name:
            raise ValueError(f"a block name must be a non-empty string, got {name!r}")
        self.name = str(name)
        self.rate_hz = float(rate_hz)
        Schedule(self.rate_hz)  # validates the rate
        self.sources = dict(sources or {})

    def reset(self, n: int) -> None:
        """Prepare for a batch of ``n`` flights (called once before the first step). Default: nothing."""

    def step(self, t: float, inputs: dict[str, Message]) -> dict[str, Message]:
        """Run one sample.

        Parameters
        ----------
        t : float
            Sample time, s.
        inputs : dict
            Input port → the latest message on it.

        Returns
        -------
        dict
            Output port → message (every declared output).
        """
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r} @ {self.rate_hz:g} Hz)"


class TruthNavigation(Block):
    """Navigation that returns the true state (``navigation: {type: truth}``).

    Parameters
    ----------
    name : str
        Block name (default ``'navigation'``).
    rate_hz : float
        Sample rate, Hz.
    """

    kind = "navigation"
    inputs = {"truth": PlantTruth}
    outputs = {"estimate": NavEstimate}
    descent_rate_hz = 0.0  # the truth is in the log; under the parachute nothing reads an estimate

    def __init__(self, name: str = "navigation", rate_hz: float = 100.0, *, sources=None):
        super().__init__(name, rate_hz, sources)

    def step(self, t, inputs):
        """The truth state as the estimate."""
        return {"estimate": NavEstimate(t, inputs["truth"].state.copy())}


class FixedDeflection(Block):
    """A controller that always commands the same deflections (for tests and trim studies).

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Sample rate, Hz.
    deflections : array_like (n_fins,)
        δ of each fin panel, rad.
    """

    kind = "controller"
    inputs: ClassVar[dict[str, type]] = {}
    outputs = {"command": ControlCommand}

    def __init__(self, name: str = "controller", rate_hz: float = 50.0, *, deflections, sources=None):
        super().__init__(name, rate_hz, sources)
        self.values = np.asarray(deflections, dtype=float)
        self._n = 1

    def reset(self, n):
        """Remember the batch size."""
        self._n = int(n)

    def step(self, t, inputs):
        """The fixed deflections for every flight."""
        return {"command": ControlCommand(t, np.tile(self.values, (self._n, 1)))}


class IdealFinActuator(Block):
    """Fins that take the commanded deflection at once, limited to ±``max_deflection``.

    Parameters
    ----------
    name : str
        Block name.
    rate_hz : float
        Sample rate of the servo loop, Hz.
    n_fins : int
        Number of fin panels (the command must have one value per panel).
    max_deflection : float
        Limit, rad (default 10°).
    """

    kind = "actuator"
    inputs = {"command": ControlCommand}
    outputs = {"deflections": FinDeflections}

    def __init__(self, name: str = "actuator", rate_hz: float = 100.0, *, n_fins: int,
                 max_deflection: float = math.radians(10.0), sources=None):
        super().__init__(name, rate_hz, sources)
        self.n_fins = int(n_fins)
        self.max_deflection = float(max_deflection)

    def step(self, t, inputs):
        """Clip the commanded deflections."""
        cmd = np.asarray(inputs["command"].values, dtype=float)
        if cmd.shape[-1] != self.n_fins:
            raise ValueError(f"actuator {self.name!r} expects {self.n_fins} fin commands, got {cmd.shape[-1]}")
        return {"deflections": FinDeflections(t, np.clip(cmd, -self.max_deflection, self.max_deflection))}
