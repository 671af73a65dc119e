"""The plant's entry point compiled ahead of time, so that a flight without flight software imports no numba.

numba's start-up (its import, and the registries it fills before it loads a cached function) costs
a passive ``gncsim fly`` most of its run time. :func:`advance_function` returns, for the arguments
of one :func:`gncsim.dynamics.kernel.advance` call, the same function compiled by ``numba.pycc``
into an extension module, which imports in a millisecond and needs only NumPy. The module is the
same code as the JIT-compiled one (generic x86-64 or whatever CPU family Python runs on, no fast-math),
and gives bit-identical flights (``tests/dynamics/test_aot.py``).

Key. A module is named ``advance_<sources>_<rest>``: ``<sources>`` is the start of
:func:`gncsim.dynamics.cache.sources_digest`, the digest numba's own cache is stamped with (every
source of the compiled plant), so an edited dynamics module never runs stale code; ``<rest>``
digests the argument types (:func:`argument_spec`), the numba, llvmlite and NumPy versions and the
Python extension suffix. A module of another ``<sources>`` in the same folder is removed once the new
one is built.

Build. On the first flight with a new key the module is built, once, by a subprocess
(``python -m gncsim.dynamics.aot_build``) into a temporary folder and renamed into place, under a
lock file, so that two processes never build it twice nor load half a file. The folder is numba's
cache folder of this package (``__pycache__`` beside the sources, or under ``NUMBA_CACHE_DIR``, or
the user's cache, as numba chooses), or ``GNCSIM_AOT_DIR``. Flights then load it.

Fallback. When the module cannot be had (no C compiler, no setuptools, a failed build, arguments of
another layout), :func:`advance_function` returns the JIT-compiled :func:`~gncsim.dynamics.kernel.advance`
(the same results, numba's start-up paid). A failed build (or a module that does not load) is said once on
stderr and recorded beside the module (``<name>.failed``), so later runs go straight to the JIT
without trying again until the key changes or the record is deleted. ``GNCSIM_AOT=0`` always takes the JIT.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import json
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

from .cache import sources_digest

__all__ = ["ENV_SWITCH", "ENV_DIR", "AotUnavailable", "argument_spec", "module_name", "cache_dir",
           "disabled", "advance_function", "ar1_filter_function", "build_module"]

#: Environment variable: ``0``, ``off``, ``no`` or ``false`` takes numba's JIT always.
ENV_SWITCH = "GNCSIM_AOT"
#: Environment variable: the folder of the compiled modules (default: beside numba's cache).
ENV_DIR = "GNCSIM_AOT_DIR"
#: Longest wait for another process's build, and longest build, s.
BUILD_TIMEOUT_S = 900.0

_PACKAGE = Path(__file__).resolve().parent
_SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]
_loaded: dict[str, Callable] = {}
_modules: dict[str, object] = {}
_filters: dict[str, Callable] = {}


class AotUnavailable(RuntimeError):
    """The compiled module cannot be built or loaded; the message says why."""


def argument_spec(args) -> list | None:
    """A JSON-able description of the numba types of ``args``, or None when the module cannot take them.

    Floats and ints are ``"f8"`` and ``"i8"``; an array is ``["array", dtype, ndim, writeable]`` and
    must be C-contiguous and aligned (what the module is compiled for); a named tuple is
    ``["tuple", "module:qualname", [fields]]``. Anything else gives None (the JIT then takes the call).
    """
    spec = []
    for a in args:
        s = _spec_of(a)
        if s is None:
            return None
        spec.append(s)
    return spec


def _spec_of(a):
    if isinstance(a, bool):
        return None
    if isinstance(a, (float, np.float64)):
        return "f8"
    if isinstance(a, (int, np.int64)):
        return "i8"
    if isinstance(a, np.ndarray):
        if a.dtype not in (np.float64, np.int64) or not a.flags.c_contiguous or not a.flags.aligned:
            return None
        return ["array", a.dtype.str, a.ndim, bool(a.flags.writeable)]
    if isinstance(a, tuple) and hasattr(type(a), "_fields"):
        fields = [_spec_of(x) for x in a]
        if any(f is None for f in fields):
            return None
        return ["tuple", f"{type(a).__module__}:{type(a).__qualname__}", fields]
    return None


def _package_version_bytes(name: str) -> bytes:
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.origin:
        return b"absent"
    try:
        return (Path(spec.origin).parent / "_version.py").read_bytes()
    except OSError:
        return spec.origin.encode()


def module_name(spec: list) -> str:
    """The module's name for argument types ``spec``: the sources digest, then the rest of the key."""
    h = hashlib.sha256()
    for part in (json.dumps(spec), _package_version_bytes("numba"), _package_version_bytes("llvmlite"),
                 np.__version__, _SUFFIX, platform.machine(), sys.version):
        h.update(part if isinstance(part, bytes) else part.encode())
        h.update(b"\0")
    return f"advance_{sources_digest()[:16]}_{h.hexdigest()[:16]}"


def cache_dir() -> Path:
    """The folder of the compiled modules: ``GNCSIM_AOT_DIR``, else numba's cache folder of this package."""
    override = os.environ.get(ENV_DIR)
    if override:
        return Path(override)
    relative = Path(os.path.splitdrive(str(_PACKAGE))[1].lstrip(os.sep))
    numba_dir = os.environ.get("NUMBA_CACHE_DIR")
    if numba_dir:
        return Path(numba_dir) / relative
    in_tree = _PACKAGE / "__pycache__"
    if _writable(in_tree):
        return in_tree
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "numba" / relative


def _writable(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK)


def disabled() -> bool:
    """Whether ``GNCSIM_AOT`` switches the plant compiled ahead of time off (numba's JIT always)."""
    return os.environ.get(ENV_SWITCH, "").strip().lower() in ("0", "off", "no", "false")


def advance_function(args, directory: Path | None = None, build: bool = True) -> Callable:
    """The compiled ``advance`` for the arguments ``args`` of one call: ahead of time if it can be, else JIT.

    Parameters
    ----------
    args : tuple
        The arguments of :func:`gncsim.dynamics.kernel.advance`, in its order.
    directory : Path, optional
        Folder of the compiled modules (default :func:`cache_dir`).
    build : bool
        Build the module when it is not there yet (False: take the JIT then, without a word; what a
        Monte Carlo worker does, so that no worker waits for a build).

    Returns
    -------
    callable
        A function of the same arguments and results as :func:`gncsim.dynamics.kernel.advance`.
    """
    spec = None if disabled() else argument_spec(args)
    if spec is not None:
        name = module_name(spec)
        folder = Path(directory) if directory is not None else cache_dir()
        key = str(folder / name)
        if key in _loaded:
            return _loaded[key]
        try:
            fn = _load_or_build(spec, name, folder) if build or (folder / (name + _SUFFIX)).exists() else None
        except AotUnavailable as exc:
            failed = folder / (name + ".failed")
            try:  # said once: later flights go straight to the JIT
                failed.write_text(str(exc) + "\n")
                again = f"delete {failed} to try again"
            except OSError:
                again = f"{ENV_SWITCH}=0 skips the attempt"
            sys.stderr.write(f"gncsim: the plant could not be compiled ahead of time ({exc}); flying with "
                             f"numba's JIT instead (same results, slower start-up); {again}.\n")
            fn = None
        if fn is not None:
            _loaded[key] = fn
            return fn
    from .kernel import advance

    return advance


def ar1_filter_function(directory: Path | None = None) -> Callable:
    """The AR(1) filter of the turbulence draw (:func:`gncsim.dynamics.environment.ar1_filter`, eq. (11)), compiled.

    Taken from a module already built for the current sources, whatever argument types of ``advance`` it
    was built for (the filter's own types are fixed); else numba's JIT-compiled one. It never builds:
    the turbulence is drawn before the plant's first call, whose arguments name the module.

    Parameters
    ----------
    directory : Path, optional
        Folder of the compiled modules (default :func:`cache_dir`).

    Returns
    -------
    callable
        ``ar1_filter(drive, rho)``, the same results either way.
    """
    if not disabled():
        key = str(directory)  # (the default folder is found once: a batch draws a flight at a time)
        if key not in _filters:
            folder = Path(directory) if directory is not None else cache_dir()
            for path in sorted(folder.glob(f"advance_{sources_digest()[:16]}_*{_SUFFIX}")):
                try:
                    _filters[key] = _module(path.name[:-len(_SUFFIX)], path).ar1_filter
                    break
                except (AotUnavailable, AttributeError):
                    continue
        if key in _filters:
            return _filters[key]
    from .environment import ar1_filter

    return ar1_filter


def _load_or_build(spec: list, name: str, folder: Path) -> Callable | None:
    """The module's ``advance``; None when an earlier attempt failed; AotUnavailable when this one fails."""
    target = folder / (name + _SUFFIX)
    failed = folder / (name + ".failed")
    if failed.exists():
        return None
    if target.exists():
        return _load(name, target)
    if not _writable(folder):
        raise AotUnavailable(f"its folder {folder} is not writable")
    with _BuildLock(folder / (name + ".lock")):
        if target.exists():  # another process built it while this one waited
            return _load(name, target)
        if failed.exists():
            return None
        build_module(spec, name, folder)
    _remove_stale(folder, name)
    return _load(name, target)


def _load(name: str, path: Path) -> Callable:
    return _module(name, path).advance


def _module(name: str, path: Path):
    """The extension module at ``path``, loaded once per process."""
    key = str(path)
    if key not in _modules:
        try:
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            module.advance  # noqa: B018 - a module without it is not one of these
        except Exception as exc:  # a module that does not load is a module that is not there
            raise AotUnavailable(f"{path} does not load: {exc}") from exc
        _modules[key] = module
    return _modules[key]


def _c_compiler() -> str | None:
    cc = os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc"
    first = cc.split()[0] if cc.split() else "cc"
    return shutil.which(first)


def build_module(spec: list, name: str, folder: Path) -> Path:
    """Compile ``advance`` for argument types ``spec`` into ``folder/<name><suffix>`` (atomically).

    Raises
    ------
    AotUnavailable
        No C compiler, no setuptools, or the build failed (the reason is the message).
    """
    if _c_compiler() is None:
        cc = os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc"
        raise AotUnavailable(f"no C compiler: {cc.split()[0] if cc.split() else cc!r} not found")
    if importlib.util.find_spec("setuptools") is None:
        raise AotUnavailable("setuptools, which numba.pycc builds with, is not installed")
    folder.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{name}-", dir=folder))
    try:
        env = dict(os.environ, TMPDIR=str(work))  # the compiler's scratch goes too, whatever happens
        env["PYTHONPATH"] = os.pathsep.join([str(_PACKAGE.parents[1])] + [p for p in [env.get("PYTHONPATH")] if p])
        try:
            done = subprocess.run([sys.executable, "-m", "gncsim.dynamics.aot_build", name, str(work)],
                                  input=json.dumps(spec), capture_output=True, text=True, env=env,
                                  timeout=BUILD_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise AotUnavailable(f"the build took more than {BUILD_TIMEOUT_S:.0f} s") from None
        built = work / (name + _SUFFIX)
        if done.returncode != 0 or not built.exists():
            lines = [ln.strip() for ln in (done.stderr or "").splitlines() if ln.strip()]
            raise AotUnavailable("the build failed: " + (lines[-1] if lines else f"exit status {done.returncode}"))
        target = folder / (name + _SUFFIX)
        os.replace(built, target)
        return target
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _remove_stale(folder: Path, name: str) -> None:
    """Remove the modules (and failure notes) of other sources digests from ``folder``."""
    current = name.split("_")[1]
    for p in folder.glob("advance_*"):
        parts = p.name.split("_")
        if len(parts) >= 3 and parts[1] != current and (p.name.endswith(_SUFFIX) or p.suffix in (".failed", ".lock")):
            try:
                p.unlink()
            except OSError:
                pass


class _BuildLock:
    """An exclusive lock file (``fcntl.flock``; no lock where there is none), waited for at most the build timeout."""

    def __init__(self, path: Path):
        self.path = path
        self._fd = None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: the atomic rename alone keeps loads whole
            return self
        self._fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        deadline = time.monotonic() + BUILD_TIMEOUT_S
        while True:
            try:
                fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return self
            except OSError:
                if time.monotonic() > deadline:
                    os.close(self._fd)
                    self._fd = None
                    raise AotUnavailable("another process held the build lock too long") from None
                time.sleep(0.1)

    def __exit__(self, *exc):
        if self._fd is not None:
            import fcntl

            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None
        return False
