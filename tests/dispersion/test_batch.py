"""Samples → parameter rows → one batch; a new table entry is dispersed by adding it and nothing else."""

import numpy as np
import pyarrow.parquet as pq
import pytest

from gncsim.config.paths import set_value_at
from gncsim.dispersion.batch import evaluate_batch, fly_logged, table_key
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


@pytest.mark.parametrize("path, value, shared", [
    (("mass", "wet", "mass"), 19.0, True), (("environment", "rail", "elevation_deg"), 80.0, True),
    (("parachutes", 1, "delay"), 2.0, True), (("simulation", "dt"), 0.005, True),
    (("environment", "wind", "speed"), 3.0, True), (("motor", "nozzle_station"), 2.5, True),
    (("fins", 0, "span"), 0.12, False), (("body", "diameter"), 0.13, False),
    (("environment", "wind", "reference_height"), 5.0, False), (("motor", "clip_time"), 3.0, False),
    (("environment", "site", "latitude"), 40.0, False),
])
def test_table_key_ignores_exactly_the_row_only_fields(calisto_study, path, value, shared):
    cfg = calisto_study.loaded.config
    data = cfg.model_dump()
    set_value_at(data, path, value)
    edited = type(cfg).model_validate(data)
    assert (table_key(edited) == table_key(cfg)) is shared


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
