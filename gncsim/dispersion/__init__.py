"""Monte Carlo dispersion analysis and parameter sweeps (paper section VII).

The pipeline, one module each:

* :mod:`.parameters` — names in a dispersion file resolved against a rocket
  (short names of :mod:`gncsim.flight.parameters`, or rocket-file paths);
* :mod:`.distributions` — uniform and gaussian (3σ), with their checks;
* :mod:`.study` — a rocket with its resolved uncertainty (:func:`load_study`);
* :mod:`.sampling` — Latin Hypercube or random designs and per-sample seeds;
* :mod:`.batch` — one batch of samples through the batch-first core;
* :mod:`.runner` — local processes or Dask, streaming into :mod:`.store`;
* :mod:`.requirements` — ``--require`` expressions;
* :mod:`.sweep` — one- and two-parameter grids;
* :mod:`.commands` — the ``montecarlo`` and ``sweep`` commands.

The uncertainty section and the Monte Carlo file are part of the rocket-file
schema (:mod:`gncsim.config.dispersions`); the packed parameter row, its
couplings (section VII inter-dependencies) and its checks belong to the
parameter table (:mod:`gncsim.flight.parameters`).
"""

from __future__ import annotations

from ..flight.parameters import PARAMETERS
from .batch import evaluate_batch
from .commands import montecarlo_command, sweep_command
from .requirements import check_requirements, parse_requirement
from .runner import MonteCarloRun, run_montecarlo
from .study import Study, load_study, make_study
from .sweep import SweepAxis, parse_sweep_param, run_sweep

__all__ = ["PARAMETERS", "load_study", "make_study", "Study", "run_montecarlo", "MonteCarloRun", "run_sweep",
           "SweepAxis", "parse_sweep_param", "parse_requirement", "check_requirements", "evaluate_batch",
           "montecarlo_command", "sweep_command"]
