"""The parameter table: one owner per packed column, packing, section VII couplings and row checks."""

import math
import re
from dataclasses import replace

import numpy as np
import pytest

from gncsim.build import build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.config.paths import field_type, set_value_at, value_at
from gncsim.dynamics import layout as L
from gncsim.flight.model import rail_direction
from gncsim.flight.parameters import (
    PARAMETERS, MotorMass, apply_values, by_path, check_row, dispersible, pack_params, row_mass_model, row_only_paths,
    row_rail,
)
from gncsim.flight.plant import Plant
from gncsim.flight.simulation import simulate

IX = L.param_index


@pytest.fixture(scope="module")
def calisto(calisto_path):
    loaded = load_rocket_file(calisto_path)
    return loaded, build_model(loaded)


def test_every_column_has_exactly_one_owner():
    owners = {}
    for p in PARAMETERS.values():
        for c in p.columns:
            assert c not in owners, f"{c} is packed by {owners[c]} and {p.name}"
            owners[c] = p.name
    assert set(owners) == set(L.PARAM_NAMES)


def test_short_names_and_paths_are_unique():
    paths = [p.path for p in dispersible() if p.path is not None]
    assert len(paths) == len(set(paths))
    for p in dispersible():
        if p.path is not None:
            assert by_path(p.path) is p
            assert field_type(p.path) is not None, f"{p.name}: {p.path} is not a rocket-file field"


def test_packed_row_is_the_model(calisto):
    _, model = calisto
    row = pack_params(model)
    mm, rail = model.rocket.mass, model.environment.rail
    back = row_mass_model(row)
    assert (back.wet_mass, back.dry_mass, back.wet_cg, back.dry_cg) == (mm.wet_mass, mm.dry_mass, mm.wet_cg, mm.dry_cg)
    assert np.array_equal(back.wet_inertia, mm.wet_inertia) and np.array_equal(back.dry_inertia, mm.dry_inertia)
    # the rail: travel (shorter than the 5.2 m rail: the upper button is forward of the nozzle), unit direction
    assert row[L.P_RAIL_LENGTH] == rail.travel == pytest.approx(5.2 - abs(2.533 - 1.1962))
    assert np.array_equal(row[L.P_RAIL_EX:L.P_RAIL_EZ + 1], rail_direction(math.radians(85.0), 0.0))
    r = row_rail(row)
    assert (r.elevation, r.azimuth) == pytest.approx((math.radians(85.0), 0.0), abs=1e-15)
    assert row[L.P_WIND_THETA0] == model.environment.wind.direction
    assert row[L.P_N_CHUTES] == 2 and row[L.P_CHUTE0_CDA] == model.rocket.parachutes[0].cd_area
    assert row[L.P_CHUTE0 + 2 * L.CHUTE_STRIDE] == 0.0          # no third parachute
    assert (row[L.P_THRUST_SCALE], row[L.P_TIME_SCALE], row[L.P_K_CA]) == (1.0, 1.0, 1.0)


def test_nominal_values_are_the_rocket_files(calisto):
    loaded, model = calisto
    checked = 0
    for p in dispersible():
        if p.path is None:
            continue
        try:
            value = value_at(loaded.config, p.path)
        except KeyError:
            continue
        if value is None:
            continue
        assert p.read(model) == pytest.approx(float(value), rel=1e-15, abs=1e-15), p.name
        checked += 1
    assert checked >= 15


def _tables(plant):
    return [plant.aero, plant.fins, plant.motor, plant.env, plant.turb]


def _same(a, b):
    if isinstance(a, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return np.shape(a) == np.shape(b) and np.array_equal(a, b)


def _plant(loaded, data):
    from gncsim.config.loader import LoadedRocket
    from gncsim.config.schema import RocketFile

    return build_plant(build_model(LoadedRocket(RocketFile.model_validate(data), loaded.path, {})))


@pytest.mark.parametrize("kind", ["row_only", "shapes_tables"])
def test_row_only_fields_never_reach_the_shared_tables(calisto, kind):
    """Editing a field the table calls row-only changes the row and no table; the other fields change a table."""
    loaded, _ = calisto
    base = loaded.config.model_dump()
    base["environment"]["wind"].update(speed=5.0, turbulence={"intensity": 0.1})   # turbulence shape in play
    nominal = _plant(loaded, base)
    if kind == "row_only":
        cases = []
        for path in row_only_paths():
            try:
                value = value_at(base, path)
            except KeyError:
                continue
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                cases.append((path, value))
        assert len(cases) >= 15
    else:
        cases = [(("motor", "total_impulse"), 6026.35), (("environment", "wind", "reference_height"), 10.0),
                 (("environment", "wind", "shear_exponent"), 0.14), (("environment", "site", "elevation"), 1400.0),
                 (("body", "diameter"), 0.127), (("fins", 0, "cant_deg"), 0.5)]
    for path, value in cases:
        data = loaded.config.model_dump()
        data["environment"]["wind"].update(speed=5.0, turbulence={"intensity": 0.1})
        set_value_at(data, path, value * 0.99 + 0.013)
        edited = _plant(loaded, data)
        same = all(_same(a, b) for a, b in zip(_tables(nominal), _tables(edited)))
        if kind == "row_only":
            assert same, f"{path} is called row-only but changes a shared table"
            # the propellant station reaches the wet CG only when the file omits it (Calisto gives it)
            if path != ("motor", "propellant_station"):
                assert not np.array_equal(nominal.params, edited.params), f"{path} reaches no column"
        else:
            assert not same, f"{path} shapes a table but is called row-only"
            assert path not in row_only_paths()


def test_motor_mass_numbers():
    mm = MotorMass(impulse0=6000.0, burn_time0=4.0, wet_mass0=20.0, dry_mass0=17.0)
    out = mm.resolve(impulse=6600.0, burn_time=3.6, wet_mass=20.5)
    assert out["thrust_scale"] == pytest.approx(1.1 / 0.9)
    assert out["time_scale"] == pytest.approx(0.9)
    assert out["impulse"] == pytest.approx(6600.0)
    assert out["burn_time"] == pytest.approx(3.6)
    assert out["m_prop"] == pytest.approx(3.3)          # propellant follows the impulse (constant Isp)
    assert out["m_dry"] == pytest.approx(20.5 - 3.3)     # dry = perturbed wet − propellant
    assert mm.resolve(dry_mass=16.0)["m_wet"] == pytest.approx(19.0)
    # Isp = I / (m_prop g0) unchanged
    assert out["impulse"] / out["m_prop"] == pytest.approx(6000.0 / 3.0)


def test_couplings_write_every_column_they_tie(calisto):
    _, model = calisto
    row0 = pack_params(model)
    row = row0.copy()
    values = {"rail_elevation": 80.0, "wet_pitch_inertia": 2.0 * row0[IX("Iyy_wet")], "parachute_cd_scale": 1.5,
              "chute1_cda": 10.0, "rail_length": 6.2, "wind_direction": 90.0, "k_ca": 1.1, "gravity": 9.7}
    assert apply_values(row, values, model) == ""
    # rail: a unit vector at the sampled elevation, the nominal heading kept
    assert np.array_equal(row[L.P_RAIL_EX:L.P_RAIL_EZ + 1], rail_direction(math.radians(80.0), 0.0))
    assert np.linalg.norm(row[L.P_RAIL_EX:L.P_RAIL_EZ + 1]) == pytest.approx(1.0)
    # pitch inertia: Izz scales with Iyy, roll untouched
    assert row[IX("Izz_wet")] == pytest.approx(2.0 * row0[IX("Izz_wet")])
    assert row[IX("Ixx_wet")] == row0[IX("Ixx_wet")]
    # parachutes: the scale multiplies the nominal drogue and the sampled main
    assert row[L.P_CHUTE0_CDA] == pytest.approx(1.5 * row0[L.P_CHUTE0_CDA])
    assert row[L.P_CHUTE1_CDA] == pytest.approx(15.0)
    # the travel grows by as much as the rail
    assert row[L.P_RAIL_LENGTH] == pytest.approx(row0[L.P_RAIL_LENGTH] + 1.0)
    assert row[L.P_WIND_THETA0] == pytest.approx(math.pi / 2)
    assert (row[L.P_K_CA], row[L.P_GRAVITY]) == (1.1, 9.7)
    untouched = [c for c in L.PARAM_NAMES if c not in
                 ("rail_ex", "rail_ey", "rail_ez", "Iyy_wet", "Izz_wet", "chute0_cda", "chute1_cda", "rail_length",
                  "wind_theta0", "k_ca", "gravity")]
    assert all(row[IX(c)] == row0[IX(c)] for c in untouched)


@pytest.mark.parametrize("name", ["nose_length", "dt", "n_chutes", "no_such_name"])
def test_only_row_entries_are_applied_to_a_row(calisto, name):
    _, model = calisto
    with pytest.raises(KeyError):
        apply_values(pack_params(model), {name: 1.0}, model)


@pytest.mark.parametrize("values, message", [
    ({"wet_mass": 2.0}, "dry mass .* is not positive"),
    ({"dry_mass": -1.0}, "is not positive"),
    ({"rail_length": 1.0}, "rail travel .* is not positive"),
    ({"wet_roll_inertia": -0.1}, "wet inertia .* non-positive principal moment"),
    ({"dry_roll_inertia": 100.0}, "dry inertia .* triangle inequality"),
    ({"wet_pitch_inertia": 0.01}, "wet inertia .* triangle inequality"),
])
def test_impossible_rows_say_why(calisto, values, message):
    _, model = calisto
    row = pack_params(model)
    assert check_row(row) == ""
    assert re.search(message, apply_values(row, values, model))


def test_flown_impulse_and_propellant_follow(calisto_model):
    model = calisto_model
    row0 = pack_params(model)
    i0, tb0 = row0[IX("impulse")], row0[IX("burn_time")]
    prop0 = row0[IX("m_wet")] - row0[IX("m_dry")]
    row = row0.copy()
    assert apply_values(row, {"total_impulse": 1.1 * i0, "burn_time": 0.8 * tb0, "wet_mass": 19.5}, model) == ""
    assert row[IX("m_dry")] == pytest.approx(19.5 - 1.1 * prop0)
    plant = replace(Plant.from_model(model, 1), params=row[None, :].copy())
    res = simulate(plant, log=True, log_interval=0.0, t_end=8.0)
    log = res.flight_log(0)
    t, f, m = log["time_s"], log["thrust_n"], log["mass_kg"]
    assert np.trapezoid(f, t) == pytest.approx(1.1 * i0, rel=5e-3)
    burning = t[f > 0]
    assert burning.max() - burning.min() == pytest.approx(0.8 * tb0, abs=0.02)
    assert m[0] == pytest.approx(19.5)
    assert m[-1] == pytest.approx(19.5 - 1.1 * prop0, abs=1e-3)   # every kg of propellant burnt, no more


def test_static_margin_follows_the_rows_own_mass_model(calisto_model):
    """Moving both CG stations aft by δ moves the rail-exit margin by −δ/d (eq. 17 of the row, not the rocket)."""
    model = calisto_model
    row = pack_params(model)
    delta = 0.05
    assert apply_values(row, {"wet_cg": row[L.P_XCG_WET] + delta, "dry_cg": row[L.P_XCG_DRY] + delta}, model) == ""
    plant = replace(Plant.from_model(model, 2), params=np.vstack([pack_params(model), row]))
    res = simulate(plant, log=False, t_end=2.0)
    d = model.rocket.geometry.diameter
    for i, shift in ((0, 0.0), (1, delta)):
        mach, mass = res.event("rail_exit_mach", i), res.event("rail_exit_mass", i)
        expected = (model.rocket.aero.cp(mach) - model.rocket.mass.cg(mass) - shift) / d
        assert res.static_margin_at_rail_exit(i) == pytest.approx(expected, rel=1e-12)
    assert res.static_margin_at_rail_exit(1) < res.static_margin_at_rail_exit(0) - 0.9 * delta / d


def test_the_documented_table_is_the_registry():
    """docs/montecarlo.md prints :func:`parameter_table_markdown`; regenerate it when an entry changes."""
    from pathlib import Path

    from gncsim.flight.parameters import parameter_table_markdown

    doc = (Path(__file__).resolve().parents[2] / "docs" / "montecarlo.md").read_text()
    assert parameter_table_markdown() in doc
