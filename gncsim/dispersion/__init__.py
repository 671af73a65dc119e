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

The names below are imported from their modules on first use, so that a Monte Carlo worker, which
needs only :mod:`.batch`, does not load the commands and the statistics (scipy.stats) with them.
"""

from ..lazy_exports import lazy_exports

#: Public name → the module that defines it.
_EXPORTS = {
    "PARAMETERS": "parameters",  # (the table of gncsim.flight.parameters)
    "evaluate_batch": "batch",
    "montecarlo_command": "commands", "sweep_command": "commands",
    "check_requirements": "requirements", "parse_requirement": "requirements",
    "MonteCarloRun": "runner", "run_montecarlo": "runner",
    "Study": "study", "load_study": "study", "make_study": "study",
    "SweepAxis": "sweep", "parse_sweep_param": "sweep", "run_sweep": "sweep",
}

__all__ = ["PARAMETERS", "load_study", "make_study", "Study", "run_montecarlo", "MonteCarloRun", "run_sweep",
           "SweepAxis", "parse_sweep_param", "parse_requirement", "check_requirements", "evaluate_batch",
           "montecarlo_command", "sweep_command"]

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
