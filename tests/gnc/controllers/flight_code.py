"""Flight code classes the user-controller tests import by their Python path."""

import numpy as np


class RollDamper:
    """Scalar: one instance per flight; counts its calls."""

    def __init__(self, gain=0.1):
        self.gain = gain
        self.calls = 0

    def command(self, t, estimate, phase):
        self.calls += 1
        return [-self.gain * estimate[10], 0.0, 0.0]


class BatchRollDamper:
    """Vectorised."""

    vectorised = True

    def __init__(self, gain=0.1):
        self.gain = gain

    def command(self, t, estimate, phase):
        out = np.zeros((estimate.shape[0], 3))
        out[:, 0] = -self.gain * estimate[:, 10]
        return out


class WrongShape:
    def command(self, t, estimate, phase):
        return [1.0, 2.0]


class NotNumbers:
    def command(self, t, estimate, phase):
        return "roll left"


class NoCommand:
    def step(self):
        return None


class NonFinite:
    def command(self, t, estimate, phase):
        return [float("nan"), 0.0, 0.0]


class BatchWrongShape:
    """Vectorised, but returns one command for the whole batch."""

    vectorised = True

    def command(self, t, estimate, phase):
        return np.zeros(3)


class Raises:
    """A bug in the team's code: a key it forgot to set."""

    def command(self, t, estimate, phase):
        gains = {}
        return [0.0, 0.0, gains["yaw"]]


class RefusesParams:
    def __init__(self, gain):
        if gain < 0:
            raise ValueError("gain must be positive")

    def command(self, t, estimate, phase):
        return [0.0, 0.0, 0.0]
