"""Build the ahead-of-time compiled plant module (run by :func:`gncsim.dynamics.aot.build_module`).

``python -m gncsim.dynamics.aot_build NAME FOLDER`` reads the argument types of
:func:`gncsim.dynamics.kernel.advance` (:func:`gncsim.dynamics.aot.argument_spec`) as JSON on stdin
and compiles that function, with the AR(1) filter of the turbulence draw
(:func:`gncsim.dynamics.environment.ar1_filter`), with ``numba.pycc`` into ``FOLDER/NAME<extension
suffix>``: the same Python functions numba's JIT compiles, for the CPU family generally (no host-specific instructions)
and without fast-math, so its flights are bit-identical to the JIT's. It prints nothing on success;
on failure the last line of stderr says why.
"""

from __future__ import annotations

import importlib
import json
import sys
import warnings

import numpy as np

__all__ = ["example_arguments", "build"]


def _example(spec):
    if spec == "f8":
        return 0.0
    if spec == "i8":
        return 0
    kind = spec[0]
    if kind == "array":
        _, dtype, ndim, writeable = spec
        a = np.empty((0,) * int(ndim), dtype=np.dtype(dtype))
        a.setflags(write=bool(writeable))
        return a
    if kind == "tuple":
        module, _, qualname = spec[1].partition(":")
        cls = importlib.import_module(module)
        for part in qualname.split("."):
            cls = getattr(cls, part)
        return cls(*[_example(f) for f in spec[2]])
    raise ValueError(f"unknown argument spec {spec!r}")


def example_arguments(spec: list) -> list:
    """Empty arguments of the types ``spec`` describes, for ``numba.typeof``."""
    return [_example(s) for s in spec]


def build(spec: list, name: str, folder: str) -> None:
    """Compile :func:`gncsim.dynamics.kernel.advance` for ``spec``, and the AR(1) filter, into the extension module
    ``name`` in ``folder``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numba.pycc's pending deprecation
        from numba import typeof, types
        from numba.pycc import CC

        from . import environment, kernel

        signature = types.int64(*[typeof(a) for a in example_arguments(spec)])
        cc = CC(name, source_module=kernel)
        cc.output_dir = folder
        cc.target_cpu = ""  # the CPU family, not this machine's model: the module may be read on another
        cc.verbose = False
        cc.export("advance", signature)(kernel.advance.py_func)
        # the turbulence draw's filter, so that a flight or a Monte Carlo worker needs no numba to draw it
        cc.export("ar1_filter", "f8[:,:](f8[:,:], f8)")(environment.ar1_filter.py_func)
        cc.compile()


def main(argv: list[str]) -> int:
    """Entry point: ``NAME FOLDER``, the spec on stdin."""
    name, folder = argv
    build(json.loads(sys.stdin.read()), name, folder)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
