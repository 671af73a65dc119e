"""Batches of flights with different aerodynamic tables: one batch equals the single flights bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gncsim.build import load_model
from gncsim.dynamics import layout as L
from gncsim.flight.plant import Plant
from gncsim.flight.simulation import simulate


@pytest.fixture(scope="module")
def two_geometries(tmp_path_factory, calisto_path):
    """Calisto and a Calisto with longer, more canted fins and a longer nose (other aero tables)."""
    text = calisto_path.read_text().replace("data/", str(calisto_path.parent / "data") + "/")
    other = (text.replace("span: 0.110", "span: 0.130").replace("cant_deg: 0.5", "cant_deg: 1.2")
             .replace("length: 0.558", "length: 0.60"))
    assert other != text
    d = tmp_path_factory.mktemp("geom")
    (d / "a.yaml").write_text(text)
    (d / "b.yaml").write_text(other)
    return load_model(d / "a.yaml"), load_model(d / "b.yaml")


def _same(res_batch, k, res_single):
    np.testing.assert_array_equal(res_batch.events[k], res_single.events[0])
    np.testing.assert_array_equal(res_batch.states[k], res_single.states[0])
    np.testing.assert_array_equal(res_batch.flight_log(k).data, res_single.flight_log(0).data)


def test_a_batch_of_two_geometries_equals_two_single_flights(two_geometries):
    a, b = two_geometries
    assert not np.array_equal(a.rocket.aero.fin_cn, b.rocket.aero.fin_cn)
    batch = Plant.from_models([a, b, a])
    assert batch.aero.body_cn.shape[0] == 2 and list(batch.aero_index) == [0, 1, 0]
    res = simulate(batch)
    singles = [simulate(Plant.from_model(m)) for m in (a, b)]
    _same(res, 0, singles[0])
    _same(res, 1, singles[1])
    _same(res, 2, singles[0])
    assert res.event("apogee_altitude", 0) != res.event("apogee_altitude", 1)
    assert batch.flight_model(1) is b


def test_with_aero_and_select_keep_every_flight_its_own_tables(two_geometries):
    a, b = two_geometries
    plant = Plant.from_models([a, b])
    swapped = plant.with_aero([b.rocket.aero, a.rocket.aero], [1, 0], fin_cant=plant.fins.cant)
    np.testing.assert_array_equal(simulate(swapped, log=False).events, simulate(plant, log=False).events)
    one = plant.select([1])
    assert one.n == 1 and one.aero_index.tolist() == [1]
    np.testing.assert_array_equal(simulate(one, log=False).events[0], simulate(Plant.from_model(b), log=False).events[0])


def test_replace_params_of_a_one_model_plant_repeats_its_per_flight_arrays(calisto_model):
    plant = Plant.from_model(calisto_model, 1)
    rows = np.tile(plant.params[0], (3, 1))
    wide = replace(plant, params=rows)
    assert wide.fins.cant.shape == (3, plant.n_fins) and wide.aero_index.shape == (3,)


def _bad_grid(model):
    a = model.rocket.aero
    return replace(model, rocket=replace(model.rocket, aero=replace(a, mach=a.mach * 1.01)))


def _bad_motor(model):
    m = model.rocket.motor
    return replace(model, rocket=replace(model.rocket, motor=replace(m, thrust=m.thrust * 1.01)))


def _bad_site(model):
    e = model.environment
    return replace(model, environment=replace(e, site=replace(e.site, elevation=e.site.elevation + 10.0)))


@pytest.mark.parametrize("spoil, message", [
    (_bad_grid, "Mach or alpha grids"), (_bad_motor, "thrust curve"), (_bad_site, "atmosphere or site elevation"),
])
def test_from_models_refuses_models_that_cannot_share_a_batch(calisto_model, spoil, message):
    with pytest.raises(ValueError, match=message):
        Plant.from_models([calisto_model, spoil(calisto_model)])


@pytest.mark.parametrize("index, cant, message", [
    ([0, 2], None, "aero_index must lie"), ([-1, 0], None, "aero_index must lie"),
    ([0, 0, 0], None, "aero_index has 3 rows"), ([0, 0], np.zeros((2, 3)), "fin_cant must have shape"),
    ([0, 0], np.zeros((3, 4)), "fin_cant must have shape"),
])
def test_with_aero_refuses_bad_indices_and_cant(calisto_model, index, cant, message):
    plant = Plant.from_model(calisto_model, 2)
    with pytest.raises(ValueError, match=message):
        plant.with_aero([calisto_model.rocket.aero, calisto_model.rocket.aero], index, fin_cant=cant)


def test_a_plant_refuses_per_flight_rows_that_do_not_match_its_flights(calisto_model):
    plant = Plant.from_models([calisto_model, calisto_model])
    plant = replace(plant, aero_index=np.array([0, 0]))
    with pytest.raises(ValueError, match="fin cant has 2 rows for 3 flights"):
        replace(plant, params=np.tile(plant.params[0], (3, 1)), fins=plant.fins._replace(
            cant=np.array([[0.0] * plant.n_fins, [0.1] * plant.n_fins])))
    assert L.N_PARAMS == plant.params.shape[1]
