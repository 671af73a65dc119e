"""Frames and quaternions, equations of motion, RK4 and the compiled batch kernels."""

from .cache import install as _install_cache

# before any compiled function of the package is defined: their caches are keyed on all its sources
_install_cache()
