"""Provenance of an output folder: what was run, on what, with which versions.

Every command that writes an output folder (``fly``, ``montecarlo``,
``sweep``, ``compare``) also writes ``provenance-<command>.json`` with
:func:`write_provenance` (one file per command, since ``fly`` and ``compare`` share
``flights/<rocket>`` by default), so that ``gncsim report`` can say how to reproduce
the result: the command line, the seed, the date, the machine, the gncsim and
dependency versions, and the input files with their SHA-256 and (for the
rocket and Monte Carlo files) their full text as it was when the command ran.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
import platform
import shlex
import socket
import sys
from pathlib import Path

__all__ = ["provenance_path", "PROVENANCE_FORMAT", "DEPENDENCIES", "collect_provenance", "write_provenance",
           "file_record", "sha256_text"]

PROVENANCE_FORMAT = "gncsim-provenance-1"
#: Distributions whose versions are recorded.
DEPENDENCIES = ("numpy", "scipy", "numba", "pydantic", "pyyaml", "pyarrow", "matplotlib", "jinja2", "typer",
                "xarray", "dask", "simplekml", "pymap3d")


def sha256_text(data: bytes | str) -> str:
    """SHA-256 hex digest of bytes, or of text encoded as UTF-8."""
    return hashlib.sha256(data.encode() if isinstance(data, str) else data).hexdigest()


def file_record(role: str, path: str | Path, *, keep_text: bool) -> dict:
    """One input file: its role, absolute path, SHA-256 and, if ``keep_text``, its text."""
    path = Path(path).resolve()
    data = path.read_bytes()
    rec = {"role": role, "path": str(path), "sha256": sha256_text(data), "bytes": len(data)}
    if keep_text:
        rec["text"] = data.decode("utf-8", errors="replace")
    return rec


def provenance_path(out_dir: str | Path, command: str) -> Path:
    """``out_dir/provenance-<command>.json``."""
    return Path(out_dir) / f"provenance-{command}.json"


def _versions() -> dict:
    from importlib import metadata

    out = {}
    for name in DEPENDENCIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return out


def collect_provenance(command: str, files: list[dict], *, seed=None, extra: dict | None = None) -> dict:
    """The provenance record of one command run.

    Parameters
    ----------
    command : str
        The subcommand (``fly``, ``montecarlo``, ...).
    files : list of dict
        Input files, from :func:`file_record`.
    seed : int, optional
        The seed that reproduces the result (Monte Carlo seed, or the turbulence seed of one flight).
    extra : dict, optional
        More keys for the record.
    """
    from . import __version__

    argv = sys.argv[1:] if sys.argv and sys.argv[0] else []
    return {
        "format": PROVENANCE_FORMAT,
        "command": command,
        "command_line": "gncsim " + shlex.join(argv) if argv else f"gncsim {command}",
        "working_directory": os.getcwd(),
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "machine": {"hostname": socket.gethostname(), "platform": platform.platform(),
                    "processor": platform.machine(), "cpus": os.cpu_count()},
        "gncsim_version": __version__,
        "python": platform.python_version(),
        "dependencies": _versions(),
        "seed": seed,
        "files": files,
        **(extra or {}),
    }


def write_provenance(out_dir: str | Path, command: str, files: list[dict], *, seed=None,
                     extra: dict | None = None) -> Path:
    """Write ``provenance-<command>.json`` into ``out_dir`` (atomically) and return its path."""
    path = provenance_path(out_dir, command)
    record = collect_provenance(command, files, seed=seed, extra=extra)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(record, indent=2, default=str) + "\n")
    os.replace(tmp, path)
    return path
