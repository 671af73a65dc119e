"""Frames and quaternions, equations of motion, RK4 and the compiled batch kernels.

Importing the package imports no numba: the compiled modules take ``njit`` from
:mod:`gncsim.dynamics.jit`, which first keys their caches on all the package's sources
(:mod:`gncsim.dynamics.cache`).
"""
