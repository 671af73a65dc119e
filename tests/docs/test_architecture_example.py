"""The worked example of docs/architecture.md (a new sensor type) runs as written and flies in the loop."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from gncsim.build import build_plant
from gncsim.flight.simulation import simulate
from gncsim.gnc import SENSORS, FlightSoftware

DOC = Path(__file__).resolve().parents[2] / "docs" / "architecture.md"


@pytest.fixture
def pitot_module():
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    example = next(b for b in blocks if "class Pitot" in b)
    namespace: dict = {}
    exec(compile(example, str(DOC), "exec"), namespace)  # noqa: S102 - the project's own documentation
    yield namespace
    SENSORS.unregister("pitot")


def test_the_new_sensor_type_registers_wires_and_measures_dynamic_pressure(pitot_module, calisto_model):
    sw = FlightSoftware([SENSORS.create("pitot", "pitot", 50.0, bias=20.0)])
    assert "pitot (sensor) @ 50 Hz: truth <- plant.truth; -> q: PitotSample" in sw.wiring()
    result = simulate(build_plant(calisto_model), sw, t_end=3.0)
    times = np.array([t for t, _ in sw.records["pitot"]])
    q = np.array([out["q"].dynamic_pressure[0] for _, out in sw.records["pitot"]])
    np.testing.assert_allclose(np.diff(times), 0.02, atol=1e-12)
    # no noise: the reading is ½ρV² of the plant plus the bias; zero airspeed on the pad gives the bias alone
    log = result.flight_log()
    q_true = np.interp(times, log["time_s"], log["dynamic_pressure_pa"])
    assert q[0] == pytest.approx(20.0)
    np.testing.assert_allclose(q[times > 0.5], q_true[times > 0.5] + 20.0, rtol=2e-2)
