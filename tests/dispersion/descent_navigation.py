"""A team's navigation class that runs under the parachute (a test fixture reached by its Python path)."""

from __future__ import annotations

from gncsim.flight.truth import PlantTruth
from gncsim.gnc.blocks import Block
from gncsim.gnc.messages import NavEstimate


class DescentNavigation(Block):
    """The true state as the estimate, at 5 Hz under the parachute."""

    kind = "navigation"
    inputs = {"truth": PlantTruth}
    outputs = {"estimate": NavEstimate}
    descent_rate_hz = 5.0

    def __init__(self, name="navigation", rate_hz=100.0, *, sources=None):
        super().__init__(name, rate_hz, sources)

    def step(self, t, inputs):
        """The truth."""
        return {"estimate": NavEstimate(t, inputs["truth"].state.copy())}
