"""Pack a :class:`~gncsim.flight.model.FlightModel` into the arrays of the compiled plant.

A :class:`Plant` is a batch of flights that share the thrust curve and the
atmosphere and differ in a row of ``params`` each, their own turbulence draw,
their fin cant and their aerodynamic table set (one of a stack of sets on
common Mach and α grids, chosen by ``aero_index``). The row is packed by
:func:`~gncsim.flight.parameters.pack_params` from the parameter table. A single flight is a batch
of one; a Monte Carlo run edits rows of the same arrays, and flights of
different geometries fly in one batch through :meth:`Plant.from_models`.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..dynamics import bookkeeping as B
from ..dynamics import layout as L
from ..dynamics import tables as T
from ..dynamics.quaternion import quat_from_dcm_bi
from ..environment.wind import turbulence_samples
from ..aero.tables import AeroTables
from .model import FlightModel, rail_attitude
from .parameters import pack_params, row_rail

__all__ = ["Plant", "pack_params", "flight_altimeter_seed"]

#: Height above ground covered by the atmosphere and turbulence tables, m.
TABLE_TOP = 40_000.0
#: Altitude step of the atmosphere table, m.
ATMOSPHERE_STEP = 10.0


def flight_altimeter_seed(file_seed: int, flight_seed: int) -> float:
    """The altimeter-noise seed of a flight with its own seed: 53 bits of SeedSequence([file, flight]), as a float."""
    state = np.random.SeedSequence([int(file_seed), int(flight_seed) & (2**64 - 1)]).generate_state(1, np.uint64)
    return float(int(state[0]) >> 11)


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def _aero_stack(tables: list[AeroTables]) -> T.AeroStack:
    """Stack table sets that share their Mach and α grids and their number of fin sets (leading axis G)."""
    a0 = tables[0]
    for k, a in enumerate(tables):
        if not (np.array_equal(a.mach, a0.mach) and np.array_equal(a.alpha, a0.alpha)):
            raise ValueError(f"aerodynamic table set {k} has other Mach or alpha grids than set 0; "
                             "flights in one batch need common grids")
        if np.shape(a.fin_cn)[0] != np.shape(a0.fin_cn)[0]:
            raise ValueError(f"aerodynamic table set {k} has {np.shape(a.fin_cn)[0]} fin sets, set 0 has "
                             f"{np.shape(a0.fin_cn)[0]}")

    def cmq(a):
        return a.body_cmq if a.body_cmq is not None else np.zeros(len(a.mach))

    def stack(get):
        return _f64(np.stack([np.asarray(get(a), dtype=float) for a in tables]))

    return T.AeroStack(
        _f64(a0.mach), _f64(a0.alpha), stack(lambda a: a.body_cn), stack(lambda a: a.body_xcp),
        stack(lambda a: a.fin_cn), stack(lambda a: a.fin_xcp), stack(lambda a: a.fin_rcp),
        stack(lambda a: a.ca_power_off), stack(lambda a: a.ca_power_on), stack(cmq),
    )


def _fin_layout(model: FlightModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fin set index, roll position and cant of every panel of ``model``."""
    fin_set, theta, cant = [], [], []
    for k, fs in enumerate(model.rocket.geometry.fin_sets):
        for ang in fs.angles:
            fin_set.append(k)
            theta.append(ang)
            cant.append(fs.cant)
    return np.array(fin_set, dtype=np.int64), np.array(theta, dtype=float), np.array(cant, dtype=float)


def _atmosphere(model: FlightModel) -> T.AtmosphereTable:
    e = model.environment
    grid = e.atmosphere.resample(e.site.elevation - 200.0, e.site.elevation + TABLE_TOP, ATMOSPHERE_STEP)
    return T.AtmosphereTable(np.array([grid.z0, grid.dz]), _f64(grid.values))


def _per_flight(values: np.ndarray, n: int, what: str) -> np.ndarray:
    """``values`` with leading axis ``n``: a single row (or rows that are all equal) is repeated."""
    if values.shape[0] == n:
        return values
    if values.shape[0] >= 1 and all(np.array_equal(values[0], v) for v in values[1:]):
        return np.ascontiguousarray(np.repeat(values[:1], n, axis=0))
    raise ValueError(f"{what} has {values.shape[0]} rows for {n} flights; use Plant.select() to take flights "
                     "out of a batch")


@dataclass
class Plant:
    """A batch of flights in the layout of the compiled kernels.

    Build one with :meth:`from_model` (``n`` flights of one model) or
    :meth:`from_models` (one flight per model, for geometry dispersions), or
    give an existing batch other aerodynamic tables with :meth:`with_aero`.

    Attributes
    ----------
    model : FlightModel
        The nominal model the batch was packed from (the first one for :meth:`from_models`).
    params : ndarray (N, N_PARAMS)
        One parameter row per flight (edit rows to disperse).
    aero : AeroStack
        G aerodynamic table sets on common Mach and α grids (:mod:`gncsim.dynamics.tables`).
    fins : FinLayout
        Fin panels: set and roll position (shared), cant ``(N, nF)`` per flight, rad.
    motor : MotorCurve
        The unscaled thrust curve (shared).
    env : AtmosphereTable
        Atmosphere and profile wind on a uniform altitude grid (shared).
    turb : Turbulence
        ``(grid, samples[N, n, 3])``: each flight's turbulence draw.
    aero_index : ndarray (N,) int64
        Table set of each flight, in ``range(G)``.
    models : tuple of FlightModel, optional
        The model of each flight when they differ (:meth:`from_models`).

    A plant whose per-flight arrays (``aero_index``, fin cant) have one row,
    or rows that are all equal, takes them for every flight of ``params``, so
    ``dataclasses.replace(plant, params=rows)`` keeps working for one model.
    """

    model: FlightModel
    params: np.ndarray
    aero: T.AeroStack
    fins: T.FinLayout
    motor: T.MotorCurve
    env: T.AtmosphereTable
    turb: T.Turbulence
    aero_index: np.ndarray | None = None
    models: tuple | None = field(default=None, repr=False)

    def __post_init__(self):
        n = self.params.shape[0]
        self.aero = T.AeroStack(*self.aero)
        self.motor = T.MotorCurve(*self.motor)
        self.env = T.AtmosphereTable(*self.env)
        self.turb = T.Turbulence(*self.turb)
        fin_set, theta, cant = self.fins
        cant = np.asarray(cant, dtype=float)
        if cant.ndim == 1:
            cant = cant[None, :]
        self.fins = T.FinLayout(fin_set, theta, np.ascontiguousarray(_per_flight(cant, n, "fin cant")))
        index = np.zeros(1, dtype=np.int64) if self.aero_index is None else np.asarray(self.aero_index)
        index = np.ascontiguousarray(_per_flight(index.astype(np.int64), n, "aero_index"))
        g = self.aero.body_cn.shape[0]
        if index.size and (index.min() < 0 or index.max() >= g):
            raise ValueError(f"aero_index must lie in 0..{g - 1} (there are {g} aerodynamic table sets)")
        self.aero_index = index
        if self.models is not None and len(self.models) != n:
            raise ValueError(f"{len(self.models)} models for {n} flights")

    @classmethod
    def from_model(cls, model: FlightModel, n: int = 1, seeds: list[int] | None = None) -> "Plant":
        """Pack ``model`` as a batch of ``n`` identical flights (turbulence seeds may differ).

        Parameters
        ----------
        model : FlightModel
            The flight.
        n : int
            Number of flights.
        seeds : list of int, optional
            Turbulence seed of each flight (default: the model's seed for all).

        Returns
        -------
        Plant
        """
        aero = _aero_stack([model.rocket.aero])
        fin_set, theta, cant = _fin_layout(model)
        motor = T.MotorCurve(_f64(model.rocket.motor.time), _f64(model.rocket.motor.thrust))
        params = np.tile(pack_params(model), (n, 1))
        plant = cls(model, params, aero, T.FinLayout(fin_set, theta, np.tile(cant, (n, 1))), motor,
                    _atmosphere(model), T.Turbulence(np.zeros(2), np.zeros((n, 2, 3))),
                    np.zeros(n, dtype=np.int64))
        plant.draw_turbulence(seeds)
        return plant

    @classmethod
    def from_models(cls, models: list[FlightModel], seeds: list[int] | None = None,
                    params: np.ndarray | None = None) -> "Plant":
        """One flight per model, in one batch: the models may differ in geometry and aerodynamics.

        Each flight gets its model's parameter row, fin cant, turbulence draw
        and aerodynamic tables (models that share one :class:`AeroTables`
        object share one table set). The results equal those of flying each
        model alone with :meth:`from_model`, bit for bit.

        Parameters
        ----------
        models : list of FlightModel
            The flights. They must share the thrust curve, the atmosphere
            table, the Mach and α grids of their aerodynamic tables, the fin
            layout (panels and roll positions) and the turbulence grid step.
        seeds : list of int, optional
            Turbulence seed of each flight (default: each model's own seed).
        params : ndarray (N, N_PARAMS), optional
            The flights' parameter rows (default: packed from each model), e.g. with sampled values applied;
            the turbulence is drawn once, for these rows.

        Returns
        -------
        Plant

        Raises
        ------
        ValueError
            If the models do not share what a batch shares.
        """
        models = list(models)
        if not models:
            raise ValueError("from_models needs at least one model")
        first = models[0]
        fin_set, theta, _ = _fin_layout(first)
        motor0, env0 = first.rocket.motor, _atmosphere(first)
        step0 = first.environment.wind.turbulence_step
        sets: list[AeroTables] = []
        set_of: dict[int, int] = {}
        index = np.zeros(len(models), dtype=np.int64)
        cants = []
        for i, m in enumerate(models):
            fs_i, th_i, cant_i = _fin_layout(m)
            if not (np.array_equal(fs_i, fin_set) and np.array_equal(th_i, theta)):
                raise ValueError(f"model {i} has another fin layout (number of panels or roll positions) than model 0")
            mo = m.rocket.motor
            if not (np.array_equal(mo.time, motor0.time) and np.array_equal(mo.thrust, motor0.thrust)):
                raise ValueError(f"model {i} has another thrust curve than model 0")
            if m is not first:
                env = _atmosphere(m)
                if not (np.array_equal(env.grid, env0.grid) and np.array_equal(env.values, env0.values)):
                    raise ValueError(f"model {i} has another atmosphere or site elevation than model 0")
            if m.environment.wind.turbulence_step != step0:
                raise ValueError(f"model {i} has another turbulence grid step than model 0")
            key = id(m.rocket.aero)
            if key not in set_of:
                set_of[key] = len(sets)
                sets.append(m.rocket.aero)
            index[i] = set_of[key]
            cants.append(cant_i)
        n = len(models)
        if params is None:
            params = np.stack([pack_params(m) for m in models])
        else:
            params = np.ascontiguousarray(params, dtype=float)
            if params.shape != (len(models), L.N_PARAMS):
                raise ValueError(f"params must have shape ({len(models)}, {L.N_PARAMS}), got {params.shape}")
        plant = cls(first, params, _aero_stack(sets), T.FinLayout(fin_set, theta, np.array(cants, dtype=float).reshape(n, len(theta))),
                    T.MotorCurve(_f64(motor0.time), _f64(motor0.thrust)), env0,
                    T.Turbulence(np.zeros(2), np.zeros((n, 2, 3))), index, tuple(models))
        plant.draw_turbulence(seeds)
        return plant

    @staticmethod
    def batch_key(model: FlightModel, memo: dict | None = None) -> tuple:
        """What the flights of one batch share (:meth:`from_models`), as a hashable key.

        Two models with equal keys can fly in one plant whatever their geometry
        and aerodynamic tables: they have the same thrust curve, atmosphere
        table, Mach and α grids, fin layout and turbulence grid step.

        Parameters
        ----------
        model : FlightModel
        memo : dict, optional
            Digests of atmosphere tables already computed, by profile object (pass one dict for many models).

        Returns
        -------
        tuple
        """
        def digest(*arrays) -> str:
            h = hashlib.sha1()
            for a in arrays:
                h.update(np.ascontiguousarray(a).tobytes())
                h.update(b"|")
            return h.hexdigest()

        atm_id = (id(model.environment.atmosphere), model.environment.site.elevation)
        if memo is not None and atm_id in memo:
            atm = memo[atm_id][1]
        else:
            env = _atmosphere(model)
            atm = digest(env.grid, env.values)
            if memo is not None:
                memo[atm_id] = (model.environment.atmosphere, atm)  # keeps the profile alive while its id is a key
        fin_set, theta, _ = _fin_layout(model)
        a, motor = model.rocket.aero, model.rocket.motor
        return (digest(motor.time, motor.thrust), atm, digest(a.mach, a.alpha), digest(fin_set, theta),
                int(np.shape(a.fin_cn)[0]), float(model.environment.wind.turbulence_step))

    def with_aero(self, tables: list[AeroTables], index, fin_cant=None) -> "Plant":
        """This batch with other aerodynamic table sets: flight ``i`` flies ``tables[index[i]]``.

        Parameters
        ----------
        tables : list of AeroTables
            The sets, on common Mach and α grids, with this plant's number of fin sets.
        index : array_like of int (N,)
            Set of each flight.
        fin_cant : array_like (N, nF), optional
            Cant of every fin panel of every flight, rad (default: unchanged).

        Returns
        -------
        Plant
            A new plant; this one is unchanged.
        """
        index = np.asarray(index, dtype=np.int64).reshape(-1)
        if index.shape[0] != self.n:
            raise ValueError(f"aero_index has {index.shape[0]} rows for {self.n} flights")
        stack = _aero_stack(list(tables))
        if stack.fin_cn.shape[1] != self.aero.fin_cn.shape[1]:
            raise ValueError(f"the tables have {stack.fin_cn.shape[1]} fin sets, the plant has "
                             f"{self.aero.fin_cn.shape[1]}")
        fins = self.fins
        if fin_cant is not None:
            cant = np.asarray(fin_cant, dtype=float)
            if cant.shape != (self.n, self.n_fins):
                raise ValueError(f"fin_cant must have shape ({self.n}, {self.n_fins}), got {cant.shape}")
            fins = T.FinLayout(fins.fin_set, fins.theta, cant)
        return replace(self, aero=stack, aero_index=index, fins=fins)

    def select(self, indices) -> "Plant":
        """The flights ``indices`` of this batch, as a new plant (every per-flight array sliced).

        Parameters
        ----------
        indices : array_like of int

        Returns
        -------
        Plant
        """
        k = np.asarray(indices, dtype=np.int64).reshape(-1)
        models = None if self.models is None else tuple(self.models[j] for j in k)
        return replace(self, params=np.ascontiguousarray(self.params[k]),
                       fins=T.FinLayout(self.fins.fin_set, self.fins.theta, np.ascontiguousarray(self.fins.cant[k])),
                       turb=T.Turbulence(self.turb.grid, np.ascontiguousarray(self.turb.samples[k])),
                       aero_index=self.aero_index[k], models=models)

    def flight_model(self, i: int) -> FlightModel:
        """The model flight ``i`` was packed from."""
        return self.model if self.models is None else self.models[i]

    @property
    def tables(self) -> T.PlantTables:
        """The :class:`~gncsim.dynamics.tables.PlantTables` bundle that :func:`~gncsim.dynamics.kernel.advance` reads."""
        return T.PlantTables(self.aero, self.aero_index, self.fins, self.motor, self.env, self.turb)

    def flight_tables(self, i: int) -> T.FlightTables:
        """The tables of flight ``i`` (as :func:`gncsim.dynamics.kernel.derivatives` takes them)."""
        return T.flight_tables(self.tables, i)

    @property
    def n(self) -> int:
        """Number of flights in the batch."""
        return self.params.shape[0]

    @property
    def n_fins(self) -> int:
        """Number of fin panels (deflection channels)."""
        return self.fins.theta.shape[0]

    def draw_turbulence(self, seeds: list[int] | None = None) -> None:
        """Draw each flight's AR(1) turbulence, eq. (11) and eq. (12), at unit intensity and unit wind speed.

        The plant multiplies the samples by the flight's I0·U0 (eq. (12)), so
        dispersing the wind speed or the intensity needs no new draw. The shape
        σ(z) ∝ (z/z_ref)^α uses the z_ref and α of the flight's model (the
        nominal model unless the plant was built by :meth:`from_models`).
        """
        step = self.model.environment.wind.turbulence_step
        n_rows = int(math.ceil(TABLE_TOP / step)) + 2
        samples = np.zeros((self.n, n_rows, 3))
        ix = L.param_index
        for i in range(self.n):
            if self.params[i, ix("turb_intensity")] <= 0 or self.params[i, ix("wind_u0")] <= 0:
                continue
            w = self.flight_model(i).environment.wind
            unit = replace(w, speed=1.0, turbulence_intensity=1.0)
            seed = w.seed if seeds is None else int(seeds[i])
            samples[i] = turbulence_samples(unit, TABLE_TOP, np.random.default_rng(seed))[:n_rows]
        self.turb = T.Turbulence(np.array([0.0, step]), samples)
        if seeds is not None:
            # each flight's altimeter noise follows its seed too (a Monte Carlo sample's own noise)
            for i in range(self.n):
                alt = self.flight_model(i).rocket.altimeter
                if alt is not None:
                    self.params[i, L.P_ALTIMETER_SEED] = flight_altimeter_seed(alt.seed, int(seeds[i]))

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
            states[i, 6:10] = quat_from_dcm_bi(c)
            states[i, 13] = prm[ix("m_wet")]
            # at rest on the rotating Earth: the inertial body rate is the Earth's (zero without earth_rotation)
            states[i, 10:13] = c @ prm[[ix("earth_rate_e"), ix("earth_rate_n"), ix("earth_rate_u")]]
        phases = np.full(n, L.PRELAUNCH, dtype=np.int64)
        aux = np.zeros((n, B.N_AUX))
        aux[:, B.A_NEXT_CHUTE] = 0.0
        aux[:, B.A_PEND_IDX] = -1.0
        aux[:, B.A_PEND_T] = np.inf
        aux[:, B.A_AFTER_T] = 1e300
        aux[:, B.A_RX:B.A_RZ + 1] = states[:, 0:3]
        aux[:, B.A_LAST_LOG] = -np.inf
        aux[:, B.A_LIFTOFF] = np.nan
        aux[:, B.A_OPEN_IDX] = -1.0
        events = np.full((n, L.N_EVENTS), np.nan)
        events[:, L.E_FAILURE] = 0.0
        return states, phases, aux, events
