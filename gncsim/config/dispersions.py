"""The uncertainty section and the Monte Carlo file: strict pydantic models.

Uncertainty is declared either in the rocket file, under ``dispersions:``,
or in a separate Monte Carlo file that names the rocket file::

    # rockets/calisto_montecarlo.yaml
    rocket: calisto.yaml        # relative to this file
    samples: 1000               # default for --n
    seed: 2026                  # default for --seed
    dispersions:
      sampling: lhs             # lhs (Latin Hypercube, default) or random
      parameters:
        wet_mass: {gaussian: 0.3}            # 3σ = 0.3 kg about the rocket's value
        k_ca: {uniform: [0.9, 1.1]}
        rail_elevation: {gaussian: 1.5, mean: 84}
        fins[0].span: {gaussian: 0.002}      # any numeric field by its path

Parameter names are the short names of the parameter table (:mod:`gncsim.flight.parameters`)
or rocket-file paths. This module only checks the structure; the names and
distributions are checked against the rocket by :mod:`gncsim.dispersion.study`. It lives with the
rocket-file schema because a rocket file may carry a ``dispersions:`` section.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

__all__ = ["DistributionConfig", "DispersionsConfig", "MonteCarloFile"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


class DistributionConfig(_Strict):
    """The distribution of one parameter: ``{uniform: [low, high]}`` or ``{gaussian: 3σ, mean: m}``."""

    uniform: Annotated[list[float], Field(min_length=2, max_length=2)] | None = Field(
        None, description="Lower and upper bound, in the parameter's unit.")
    gaussian: Annotated[float, Field(ge=0)] | None = Field(None, description="3σ deviation of a normal distribution, in the parameter's unit.")
    mean: float | None = Field(None, description="Mean of the gaussian (default: the rocket's value).")

    @model_validator(mode="after")
    def _one_kind(self):
        if (self.uniform is None) == (self.gaussian is None):
            raise ValueError("give exactly one of uniform: [low, high] or gaussian: 3sigma")
        if self.mean is not None and self.gaussian is None:
            raise ValueError("mean goes with gaussian; a uniform distribution is given by its bounds")
        return self


class DispersionsConfig(_Strict):
    """The uncertainty section (``dispersions:`` of a rocket file or of a Monte Carlo file)."""

    sampling: Literal["lhs", "random"] = Field(
        "lhs", description="Latin Hypercube (scipy.stats.qmc, default) or plain random sampling.")
    parameters: dict[str, DistributionConfig] = Field(
        default_factory=dict, description="Short name or rocket-file path → distribution.")


class MonteCarloFile(_Strict):
    """A Monte Carlo file: a rocket file and the uncertainty to run it with."""

    rocket: str = Field(description="The rocket file, relative to this file.")
    description: str = ""
    samples: Annotated[int, Field(ge=1)] | None = Field(None, description="Number of samples (default for --n).")
    seed: Annotated[int, Field(ge=0)] | None = Field(None, description="Random seed (default for --seed).")
    dispersions: DispersionsConfig = DispersionsConfig()
