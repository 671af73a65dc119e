"""The controller fragments of docs/control.md, merged over Calisto, hold the roll rate they claim to."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from gncsim.build import build_flight_software, build_model, build_plant
from gncsim.config.loader import load_rocket_file
from gncsim.dynamics import layout as L
from gncsim.flight.simulation import simulate
from tests.test_docs_examples import rockets_copy, yaml_blocks  # noqa: F401 (the fixture)

ROOT = Path(__file__).resolve().parents[2]
BLOCKS = [(line, text) for line, text in yaml_blocks(ROOT / "docs" / "control.md") if "controller:" in text]
P = L.LOG_COLUMNS.index("p_radps")


def test_the_document_has_controller_fragments():
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("line,text", BLOCKS, ids=[f"docs/control.md:{line}" for line, _ in BLOCKS])
def test_a_controller_fragment_holds_the_roll_rate_over_calisto(rockets_copy, line, text):
    base = yaml.safe_load((ROOT / "rockets" / "calisto.yaml").read_text())
    path = rockets_copy / f"control_doc_{line}.yaml"        # data/... resolves as in rockets/
    path.write_text(yaml.safe_dump({**base, **yaml.safe_load(text)}, sort_keys=False))
    loaded = load_rocket_file(path)
    model = build_model(loaded)
    software = build_flight_software(loaded, model)
    passive = simulate(build_plant(model), None, log=False).summary()
    apogee = passive["apogee_time_s"]
    result = simulate(build_plant(model), software, t_end=apogee)
    log = result.log[0, :result.log_rows[0]]
    t, p = log[:, 0], np.degrees(np.abs(log[:, P]))
    controller = next(b for b in software.blocks if b.kind == "controller")
    # both windows open at rail exit; the controller's active time says when its window closed
    closes = result.summary()["rail_exit_time_s"] + controller.metrics(0)["active_time_s"]
    held = (t > 2.0) & (t < min(closes, apogee - 3.0))
    assert held.sum() > 100
    assert p[held].max() < 5.0
    unheld = simulate(build_plant(model), None, t_end=apogee)
    log0 = unheld.log[0, :unheld.log_rows[0]]
    assert np.degrees(np.abs(log0[(log0[:, 0] > 2.0), P])).max() > 1000.0
