"""The fin-tab rocket's design model, open-loop flight and solved collocations, shared by the design tests."""

from __future__ import annotations

import pytest

from tests.conftest import ROCKETS

FIN_TABS = ROCKETS / "fin_tabs_114in.yaml"


@pytest.fixture(scope="session")
def fin_tabs():
    """(loaded file, built model, design plant, planar model, open-loop flight) of the fin-tab example."""
    from gncsim.build import build_flight_software, build_model
    from gncsim.config.loader import load_rocket_file
    from gncsim.design.model import PlanarModel
    from gncsim.design.pipeline import _fin_servos
    from gncsim.design.reference import design_plant, open_loop

    loaded = load_rocket_file(FIN_TABS)
    model = build_model(loaded)
    plant = design_plant(model)
    pm = PlanarModel.from_plant(plant, _fin_servos(build_flight_software(loaded, model)))
    return loaded, model, plant, pm, open_loop(plant, pm.heading)


@pytest.fixture(scope="session")
def solved(fin_tabs):
    """The example's problem solved on 40 and on 80 segments: {N: (problem, collocation)}."""
    from gncsim.design.collocation import solve
    from gncsim.design.pipeline import _problem

    loaded, _, _, pm, ol = fin_tabs
    out = {}
    for n in (40, 80):
        cfg = loaded.config.design.model_copy(update={"segments": n})
        problem = _problem(cfg, pm, ol)
        out[n] = (problem, solve(problem))
    return out
