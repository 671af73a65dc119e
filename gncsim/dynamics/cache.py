"""numba's on-disk cache of the compiled plant, keyed on every source the compiled code is made of.

numba keys a cached function on the content of the one file that defines it. The plant's entry
points (:func:`gncsim.dynamics.kernel.advance`, the truth of :mod:`gncsim.flight.truth`) inline
functions from the other modules of this package, so an edit of, say, ``forces.py`` would leave
``kernel.py``'s cache valid and the old forces running. This module registers a cache locator
(numba's ``CacheImpl._locator_classes``, the list its own locators are in) that, for the files of
:data:`COMPILED_SOURCES`, keeps numba's choice of cache directory but stamps every entry with the
digest of all of them (:func:`sources_digest`): any edit of any of them recompiles everything.

It is installed by :mod:`gncsim.dynamics.jit`, which every compiled module of the package takes ``njit``
from, so before any compiled function is defined.
If numba's private cache interface changes, :func:`install` returns False and numba keeps its own
per-file key (the package still works; an edit then needs the cache cleared by hand).
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path

__all__ = ["COMPILED_SOURCES", "sources_digest", "install"]

_PACKAGE = Path(__file__).resolve().parent
#: Every source file of compiled code that inlines this package's functions: the stamp of all their caches
#: (``aot.py``, which only finds and loads the ahead-of-time compiled module, compiles nothing), with the
#: flight loop's compiled runs through the servo-only instants (``flight/servo_stretch.py``), the servo
#: functions they call (``gnc/actuators/servo.py``), and the flight software's compiled passes that share
#: the scalar helpers of ``gnc/scalar_math.py`` (``pid.py`` too).
COMPILED_SOURCES = tuple(sorted(p for p in _PACKAGE.glob("*.py") if p.name != "aot.py")) + (
    _PACKAGE.parent / "flight" / "truth.py", _PACKAGE.parent / "flight" / "servo_stretch.py",
    _PACKAGE.parent / "gnc" / "actuators" / "servo.py", _PACKAGE.parent / "gnc" / "controllers" / "pid.py",
    _PACKAGE.parent / "gnc" / "scalar_math.py")


def _stat_key() -> tuple:
    out = []
    for p in COMPILED_SOURCES:
        try:
            st = p.stat()
            out.append((str(p), st.st_mtime_ns, st.st_size))
        except OSError:
            out.append((str(p), None, None))
    return tuple(out)


@lru_cache(maxsize=4)
def _digest(stat_key: tuple) -> str:
    h = hashlib.sha256()
    for name, _, size in stat_key:
        h.update(Path(name).name.encode())
        if size is not None:
            h.update(Path(name).read_bytes())
    return h.hexdigest()


def sources_digest() -> str:
    """SHA-256 over the names and contents of :data:`COMPILED_SOURCES` (re-read when one changes)."""
    return _digest(_stat_key())


def install() -> bool:
    """Register the locator with numba (once); True when it is in place."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - numba is a dependency
        return False
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    base = getattr(caching, "_CacheLocator", None)
    classes = getattr(impl, "_locator_classes", None)
    if impl is None or base is None or not isinstance(classes, list):
        return False
    if any(getattr(c, "__name__", "") == "SourcesDigestLocator" for c in classes):
        return True
    ours = {str(p) for p in COMPILED_SOURCES}
    others = list(classes)

    class SourcesDigestLocator(base):
        """numba's own locator for the file, with :func:`sources_digest` as the stamp."""

        def __init__(self, inner):
            self._inner = inner
            self._py_file = inner._py_file

        def ensure_cache_path(self):
            return self._inner.ensure_cache_path()

        def get_cache_path(self):
            return self._inner.get_cache_path()

        def get_source_stamp(self):
            return sources_digest()

        def get_disambiguator(self):
            return self._inner.get_disambiguator()

        @classmethod
        def from_function(cls, py_func, py_file):
            if str(Path(py_file).resolve()) not in ours:
                return None
            for other in others:
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner) if hasattr(inner, "_py_file") else inner
            return None

    classes.insert(0, SourcesDigestLocator)
    return True
