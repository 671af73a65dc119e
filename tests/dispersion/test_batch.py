"""Samples → parameter rows → one batch; a new table entry is dispersed by adding it and nothing else."""

import numpy as np
import pyarrow.parquet as pq
import pytest

from gncsim.config.paths import set_value_at
from gncsim.dispersion.batch import evaluate_batch, fly_logged
from gncsim.dispersion.runner import run_montecarlo
from gncsim.dispersion.study import make_study
from gncsim.dynamics import layout as L
from gncsim.flight.parameters import PARAMETERS, Parameter, pack_params
from gncsim.interval import NONNEGATIVE


def test_impossible_sample_is_recorded_not_raised(calisto_study):
    study = make_study(calisto_study.loaded, {"rail_length": {"uniform": [1.0, 6.0]}}, model=calisto_study.model)
    cols = evaluate_batch(study, [0, 1], np.array([[1.0], [6.0]]), [1, 2])
    assert list(cols["status"]) == ["failed", "ok"]
    assert "rail travel" in cols["reason"][0]
    assert np.isnan(cols["apogee_m"][0]) and cols["apogee_m"][1] > 3000


def test_sampled_motor_reaches_the_flight(calisto_study):
    model = calisto_study.model
    study = make_study(calisto_study.loaded, {"total_impulse": {"uniform": [5000.0, 7000.0]},
                                              "burn_time": {"uniform": [3.0, 5.0]},
                                              "wet_mass": {"uniform": [18.0, 20.0]}}, model=model)
    row0 = pack_params(model)
    i0, tb0 = row0[L.P_IMPULSE], row0[L.P_BURN_TIME]
    cols = evaluate_batch(study, [0], np.array([[1.1 * i0, 0.8 * tb0, 19.5]]), [1])
    assert cols["status"][0] == "ok"
    assert cols["burnout_time_s"][0] == pytest.approx(0.8 * tb0, abs=0.011)


def _edited(cfg, path, value):
    data = cfg.model_dump()
    set_value_at(data, path, value)
    return type(cfg).model_validate(data)


@pytest.mark.parametrize("path, value", [
    (("mass", "wet", "mass"), 19.0), (("environment", "rail", "elevation_deg"), 80.0),
    (("parachutes", 1, "delay"), 2.0), (("simulation", "dt"), 0.005), (("environment", "wind", "speed"), 3.0),
    (("motor", "nozzle_station"), 2.5),
])
def test_row_only_fields_reach_only_the_row(calisto_study, path, value):
    """A field the table marks row-only changes neither the tables nor what a plant shares: the row carries it."""
    from gncsim.build import build_model
    from gncsim.config.loader import LoadedRocket
    from gncsim.flight.parameters import row_only_paths
    from gncsim.flight.plant import Plant

    assert any(path[:len(q)] == q for q in row_only_paths())
    base = calisto_study.model
    loaded = calisto_study.loaded
    model = build_model(LoadedRocket(_edited(loaded.config, path, value), loaded.path, loaded.lines))
    assert Plant.batch_key(model) == Plant.batch_key(base)
    for name in ("body_cn", "body_xcp", "fin_cn", "fin_xcp", "ca_power_off", "ca_power_on"):
        np.testing.assert_array_equal(getattr(model.rocket.aero, name), getattr(base.rocket.aero, name))
    assert not np.array_equal(pack_params(model), pack_params(base))


@pytest.mark.parametrize("path, value, same_plant", [
    (("fins", 0, "span"), 0.12, True), (("body", "diameter"), 0.13, True), (("fins", 0, "cant_deg"), 1.0, True),
    (("motor", "clip_time"), 3.0, False), (("fins", 0, "count"), 3, False),
])
def test_geometry_shares_a_plant_and_the_motor_does_not(calisto_study, path, value, same_plant):
    from gncsim.build import build_model
    from gncsim.config.loader import LoadedRocket
    from gncsim.flight.parameters import row_only_paths
    from gncsim.flight.plant import Plant

    assert not any(path[:len(q)] == q for q in row_only_paths())
    loaded = calisto_study.loaded
    model = build_model(LoadedRocket(_edited(loaded.config, path, value), loaded.path, loaded.lines))
    assert (Plant.batch_key(model) == Plant.batch_key(calisto_study.model)) is same_plant


def test_geometry_dispersed_samples_fly_as_one_batch_equal_to_single_flights(calisto_study):
    """Nose length, diameter, fin span and cant dispersed: one plant for the whole batch, each sample with its
    own aerodynamic table set and cant, and every result equal bit for bit to that sample flown alone."""
    from gncsim.dispersion.batch import _edited_model, _prepare
    from gncsim.flight.plant import Plant
    from gncsim.flight.simulation import simulate

    spec = {"nose_length": {"uniform": [0.5, 0.6]}, "diameter": {"uniform": [0.125, 0.13]},
            "fins[0].span": {"uniform": [0.10, 0.12]}, "fins[0].cant_deg": {"uniform": [0.0, 1.0]},
            "wet_mass": {"gaussian": 0.3}}
    study = make_study(calisto_study.loaded, spec, model=calisto_study.model)
    values = np.array([[0.52, 0.126, 0.105, 0.2, 19.1], [0.58, 0.129, 0.118, 0.9, 19.3],
                       [0.55, 0.127, 0.110, 0.5, 19.2]])
    seeds = np.array([11, 12, 13])
    plants, reasons = _prepare(study, values, seeds)
    assert reasons == ["", "", ""] and len(plants) == 1 and plants[0][1] == [0, 1, 2]
    plant = plants[0][0]
    assert len(set(plant.aero_index.tolist())) == 3
    batch = simulate(plant, log=False)
    for k in range(3):
        edits = {p.parameter.path: values[k, j] for j, p in enumerate(study.parameters) if p.parameter.kind == "file"}
        single = Plant.from_model(_edited_model(study, edits), 1, [int(seeds[k])])
        single = type(single).select(plant, [k])  # the sample's own row, table set, cant and turbulence
        alone = simulate(single, log=False)
        np.testing.assert_array_equal(alone.events[0], batch.events[k])
    cols = evaluate_batch(study, [0, 1, 2], values, seeds)
    assert list(cols["status"]) == ["ok"] * 3
    np.testing.assert_array_equal(cols["apogee_m"], [batch.summary(k)["apogee_m"] for k in range(3)])
    # wider fins and more cant: the geometry reached the flight
    assert len(set(np.round(cols["apogee_m"], 6))) == 3


def _shear_exponent_entry():
    return Parameter(name="wind_shear_exponent", columns=("wind_alpha",),
                     read=lambda m: m.environment.wind.shear_exponent,
                     path=("environment", "wind", "shear_exponent"), sources=(), interval=NONNEGATIVE,
                     description="power-law exponent α of eq. (8)")


def test_one_table_entry_makes_a_parameter_dispersible(calisto_study, tmp_path, monkeypatch):
    """Turning the packed-only shear exponent into a dispersible entry is the whole change: a Monte Carlo run
    samples it, the kernel flies each sample's α (the logged wind is U0·(z/z_ref)^α, eq. 8), and a steeper
    profile drifts the rocket further downwind."""
    loaded = calisto_study.loaded
    data = loaded.config.model_dump()
    data["environment"]["wind"].update(speed=4.0, direction_deg=0.0, veer_deg=0.0, turbulence=None)
    from gncsim.config.loader import LoadedRocket

    windy = LoadedRocket(type(loaded.config).model_validate(data), loaded.path, loaded.lines)
    spec = {"wind_shear_exponent": {"uniform": [0.05, 0.45]}}
    assert PARAMETERS["wind_shear_exponent"].kind == "fixed"
    with pytest.raises(Exception, match="cannot be dispersed"):
        make_study(windy, spec)
    monkeypatch.setitem(PARAMETERS, "wind_shear_exponent", _shear_exponent_entry())

    study = make_study(windy, spec)
    assert study.parameters[0].parameter.kind == "row" and study.parameters[0].parameter.nominal == 0.14
    run = run_montecarlo(study, 8, seed=3, out=tmp_path / "mc", workers=1, progress=False)
    table = pq.read_table(run.directory / "results.parquet").to_pandas().sort_values("wind_shear_exponent")
    assert (table["status"] == "ok").all()
    alpha = table["wind_shear_exponent"].to_numpy()
    assert len(np.unique(alpha)) == 8 and alpha.min() >= 0.05 and alpha.max() <= 0.45
    # the wind blows toward East, stronger aloft for a larger α: the landing point moves East monotonically
    east = table["landing_east_m"].to_numpy()
    assert np.all(np.diff(east) > 0) and east[0] > 0
    # each flight flew its own α
    logs = fly_logged(study, table["sample"].to_numpy()[[0, -1]], alpha[[0, -1]].reshape(2, 1), [0, 0])
    for sample, a in zip(table["sample"].to_numpy()[[0, -1]], alpha[[0, -1]]):
        log = logs[int(sample)]
        z, w = log["altitude_agl_m"], log["wind_east_mps"]
        high = z > 500.0
        assert high.any()
        fitted = np.log(w[high] / 4.0) / np.log(z[high] / 10.0)
        assert fitted == pytest.approx(np.full(high.sum(), a), rel=1e-9)


def test_gravity_is_dispersible_by_short_name_or_path(calisto_study):
    """The new `gravity` entry: the same parameter by either name; a stronger pull gives a lower apogee."""
    loaded, model = calisto_study.loaded, calisto_study.model
    by_name = make_study(loaded, {"gravity": {"uniform": [9.7, 9.9]}}, model=model)
    by_path = make_study(loaded, {"environment.gravity": {"uniform": [9.7, 9.9]}}, model=model)
    assert by_name.names == by_path.names == ["gravity"]
    g0 = loaded.config.environment.gravity
    cols = evaluate_batch(by_name, [0, 1, 2], np.array([[9.7], [g0], [9.9]]), [1, 1, 1])
    apogee = cols["apogee_m"]
    assert np.all(np.diff(apogee) < 0)
    # near-ballistic coast: the apogee scales roughly as 1/g (a few percent for 2 % of g)
    assert apogee[0] / apogee[2] == pytest.approx(9.9 / 9.7, rel=0.01)
    assert cols["apogee_m"][1] == pytest.approx(3305.48, rel=1e-3)      # the nominal flight: RocketPy 1.13 (FLIGHTS.md 1.6)
