"""numba's ``njit`` for the compiled modules of this package, with their caches keyed on all its sources.

Every module of :mod:`gncsim.dynamics` that defines compiled functions takes ``njit`` from here, so the
cache locator of :mod:`gncsim.dynamics.cache` is in place before the first of them is defined, while
the package's plain-Python modules (the parameter layout, the table bundles, the loader of the
ahead-of-time compiled plant, :mod:`gncsim.dynamics.aot`) import without numba.
"""

from __future__ import annotations

from numba import njit

from .cache import install

__all__ = ["njit"]

# before any compiled function of the package is defined: their caches are keyed on all its sources
install()
