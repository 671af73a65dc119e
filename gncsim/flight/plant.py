"""Pack a :class:`~gncsim.flight.model.FlightModel` into the arrays of the compiled plant.

A :class:`Plant` is a batch of flights that share their tables (aerodynamics,
thrust curve, atmosphere) and differ in a row of ``params`` each, plus their
own turbulence draw. The row is packed by :func:`~gncsim.flight.parameters.pack_params`
from the parameter table. A single flight is a batch of one; a Monte Carlo run
edits rows of the same arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..dynamics import kernel as K
from ..dynamics import layout as L
from ..environment.wind import turbulence_samples
from .model import FlightModel, rail_attitude
from .parameters import pack_params, row_rail

__all__ = ["Plant", "pack_params"]

#: Height above ground covered by the atmosphere and turbulence tables, m.
TABLE_TOP = 40_000.0
#: Altitude step of the atmosphere table, m.
ATMOSPHERE_STEP = 10.0


@dataclass
class Plant:
    """A batch of flights in the layout of the compiled kernels.

    Attributes
    ----------
    model : FlightModel
        The nominal model the batch was packed from.
    params : ndarray (N, N_PARAMS)
        One parameter row per flight (edit rows to disperse).
    aero, fins, motor, env : tuple of ndarray
        Shared tables (see :mod:`gncsim.dynamics.kernel`).
    turb : tuple
        ``(grid, samples[N, n, 3])``: each flight's turbulence draw.
    """

    model: FlightModel
    params: np.ndarray
    aero: tuple
    fins: tuple
    motor: tuple
    env: tuple
    turb: tuple

    @classmethod
    def from_model(cls, model: FlightModel, n: int = 1, seeds: list[int] | None = None) -> "Plant":
        """Pack ``model`` as a batch of ``n`` identical flights (turbulence seeds may differ)."""
        r, e = model.rocket, model.environment
        a = r.aero
        cmq = a.body_cmq if a.body_cmq is not None else np.zeros(len(a.mach))
        aero = (
            np.ascontiguousarray(a.mach, dtype=float), np.ascontiguousarray(a.alpha, dtype=float),
            np.ascontiguousarray(a.body_cn, dtype=float), np.ascontiguousarray(a.body_xcp, dtype=float),
            np.ascontiguousarray(a.fin_cn, dtype=float), np.ascontiguousarray(a.fin_xcp, dtype=float),
            np.ascontiguousarray(a.fin_rcp, dtype=float), np.ascontiguousarray(a.ca_power_off, dtype=float),
            np.ascontiguousarray(a.ca_power_on, dtype=float), np.ascontiguousarray(cmq, dtype=float),
        )
        fin_set, theta, cant = [], [], []
        for k, fs in enumerate(r.geometry.fin_sets):
            for ang in fs.angles:
                fin_set.append(k)
                theta.append(ang)
                cant.append(fs.cant)
        fins = (np.array(fin_set, dtype=np.int64), np.array(theta, dtype=float), np.array(cant, dtype=float))
        motor = (np.ascontiguousarray(r.motor.time, dtype=float), np.ascontiguousarray(r.motor.thrust, dtype=float))
        z0 = e.site.elevation - 200.0
        grid = e.atmosphere.resample(z0, e.site.elevation + TABLE_TOP, ATMOSPHERE_STEP)
        env = (np.array([grid.z0, grid.dz]), np.ascontiguousarray(grid.values, dtype=float))
        params = np.tile(pack_params(model), (n, 1))
        plant = cls(model, params, aero, fins, motor, env, (np.zeros(2), np.zeros((n, 2, 3))))
        plant.draw_turbulence(seeds)
        return plant

    @property
    def n(self) -> int:
        """Number of flights in the batch."""
        return self.params.shape[0]

    @property
    def n_fins(self) -> int:
        """Number of fin panels (deflection channels)."""
        return self.fins[1].shape[0]

    def draw_turbulence(self, seeds: list[int] | None = None) -> None:
        """Draw each flight's AR(1) turbulence, eqs. (11)–(12), at unit intensity and unit wind speed.

        The plant multiplies the samples by the flight's I0·U0 (eq. 12), so
        dispersing the wind speed or the intensity needs no new draw. The shape
        σ(z) ∝ (z/z_ref)^α uses the nominal z_ref and α.
        """
        from dataclasses import replace

        w = self.model.environment.wind
        step = w.turbulence_step
        n_rows = int(math.ceil(TABLE_TOP / step)) + 2
        samples = np.zeros((self.n, n_rows, 3))
        unit = replace(w, speed=1.0, turbulence_intensity=1.0)
        ix = L.param_index
        for i in range(self.n):
            if self.params[i, ix("turb_intensity")] <= 0 or self.params[i, ix("wind_u0")] <= 0:
                continue
            seed = w.seed if seeds is None else int(seeds[i])
            samples[i] = turbulence_samples(unit, TABLE_TOP, np.random.default_rng(seed))[:n_rows]
        self.turb = (np.array([0.0, step]), samples)

    def initial_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """States, phases, bookkeeping and events at t = 0 for every flight.

        The CG starts at the launch point (x = y = 0, z = site elevation), at
        rest, with body x along the rail.
        """
        ix = L.param_index
        n = self.n
        states = np.zeros((n, L.N_STATE))
        for i in range(n):
            prm = self.params[i]
            c = rail_attitude(row_rail(prm))
            states[i, 0:3] = (0.0, 0.0, prm[ix("z_ground")])
            states[i, 6:10] = K.quat_from_dcm_bi(c)
            states[i, 13] = prm[ix("m_wet")]
        phases = np.full(n, L.PRELAUNCH, dtype=np.int64)
        aux = np.zeros((n, K.N_AUX))
        aux[:, K.A_NEXT_CHUTE] = 0.0
        aux[:, K.A_PEND_IDX] = -1.0
        aux[:, K.A_PEND_T] = np.inf
        aux[:, K.A_AFTER_T] = 1e300
        aux[:, K.A_RX:K.A_RZ + 1] = states[:, 0:3]
        aux[:, K.A_LAST_LOG] = -np.inf
        events = np.full((n, L.N_EVENTS), np.nan)
        events[:, L.E_FAILURE] = 0.0
        return states, phases, aux, events
