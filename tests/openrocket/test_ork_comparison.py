"""The comparison with OpenRocket's stored simulation takes each side's numbers from the right place."""

from __future__ import annotations

import numpy as np
import pytest

from gncsim.build import build_plant, load_model
from gncsim.flight.simulation import simulate
from gncsim.openrocket.comparison import compare_with_openrocket, comparison_table, plot_openrocket_comparison
from gncsim.openrocket.mapping import import_design

from openrocket_helpers import ELLIPTICAL


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cmp")
    res = import_design(ELLIPTICAL, motor_out_name="t.csv")
    res.write(folder / "r.yaml")
    result = simulate(build_plant(load_model(folder / "r.yaml")))
    return res.simulation, result, compare_with_openrocket(result, res.simulation, title="t"), folder


def test_openrocket_side_is_the_stored_simulation(compared):
    sim, _, cmp, _ = compared
    c = sim.columns
    assert cmp.quantity("apogee").openrocket == sim.optimum_altitude == 662.045183205973
    assert cmp.quantity("apogee time").openrocket == sim.time_to_optimum
    assert cmp.quantity("max velocity").openrocket == np.nanmax(c["Total velocity"])
    tb = sim.event_time("burnout")
    assert tb == 2.129
    assert cmp.quantity("CG at burnout").openrocket == pytest.approx(np.interp(tb, c["Time"], c["CG location"]))
    assert cmp.quantity("stability margin at burnout").openrocket == pytest.approx(
        np.interp(tb, c["Time"], c["Stability margin calibers"]))


def test_gncsim_side_is_the_flight(compared):
    _, result, cmp, _ = compared
    assert cmp.quantity("apogee").gncsim == result.event("apogee_altitude")
    assert cmp.quantity("max velocity").gncsim == result.event("max_speed")
    rocket = result.plant.model.rocket
    q = cmp.quantity("stability margin at burnout")
    cp, cg = cmp.quantity("CP at burnout").gncsim, cmp.quantity("CG at burnout").gncsim
    assert q.gncsim == pytest.approx((cp - cg) / rocket.geometry.diameter, rel=1e-6)
    assert cmp.quantity("Cd at Mach 0.3 (coast)").gncsim == rocket.aero.ca(0.3, 0.0, False)


def test_table_and_plot(compared):
    _, _, cmp, folder = compared
    text = comparison_table(cmp)
    assert text.splitlines()[0] == "t" and "OpenRocket" in text and len(text.splitlines()) == len(cmp.quantities) + 3
    png = plot_openrocket_comparison(cmp, folder / "c.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
