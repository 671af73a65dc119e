"""The truth the flight software sees: the plant's state and what sensors need, for the whole batch.

(Interim per-flight implementation; replaced by the compiled one.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics import kernel as K
from ..dynamics import layout as L

__all__ = ["PlantTruth", "truth_sample"]


@dataclass(frozen=True)
class PlantTruth:
    """The plant's output at a sample instant, arrays over the batch (leading axis N)."""

    t: float
    state: np.ndarray
    phase: np.ndarray
    accel_inertial: np.ndarray


def truth_sample(plant, t, states, phases, aux, deltas, actuator_fm=None) -> PlantTruth:
    """The truth at ``t`` for every flight."""
    n = states.shape[0]
    acc = np.zeros((n, 3))
    dx = np.empty(L.N_STATE)
    diag = np.empty(K.N_DIAG)
    turb_grid, turb = plant.turb
    for i in range(n):
        K.derivatives(t, states[i], int(phases[i]), aux[i, K.A_CDA], plant.params[i], plant.aero, plant.fins,
                      plant.motor, plant.env, turb_grid, turb[i], deltas[i], dx, diag)
        acc[i] = diag[K.D_AX], diag[K.D_AY], diag[K.D_AZ]
    return PlantTruth(t, states.copy(), phases.copy(), acc)
