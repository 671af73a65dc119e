"""After the flight: measured logs, summaries, statistics, plots and reports.

* :mod:`gncsim.analysis.measured_log`: reading measured flight logs (altimeter
  CSVs) and the reference values a simulation is compared with.

The names below are imported from their modules on first use, so that
importing one module of the package (``gncsim.analysis.report`` for the
flight table) does not load the others.
"""

from ..lazy_exports import lazy_exports

#: Public name → the module that defines it.
_EXPORTS = {
    "ComparisonResult": "compare",
    "compare_flight": "compare",
    "comparison_table": "compare",
    "plot_comparison": "compare",
    "LOG_PRESETS": "measured_log",
    "MeasuredLog": "measured_log",
    "derived_references": "measured_log",
    "load_measured_log": "measured_log",
    "parse_column_mapping": "measured_log",
}

__all__ = list(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
