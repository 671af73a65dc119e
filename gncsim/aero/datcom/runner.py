"""Running a Digital DATCOM executable on a deck.

gncsim never ships DATCOM; it runs one the user has. The executable is the
one the caller names (``gncsim datcom --exe PATH``), else the environment
variable ``GNCSIM_DATCOM``, else the first of :data:`EXECUTABLE_NAMES` on
``PATH``. A rocket file never chooses the program: rocket files are data that
teams share, and running a program one names would let a shared file run
anything.

The build that is known to work is in :data:`BUILD_RECIPE`.

Builds differ in how they are invoked (``tests/data/datcom/FORMAT.md`` §0):
the PDAS build reads the input *file name* from stdin and writes
``datcom.out``; the arktools build takes the path as ``argv[1]`` and writes
``output.dat``; DATCOM+ style builds read ``for005.dat`` and write
``for006.dat``. :func:`run_datcom` covers all three at once: it runs in a
fresh temporary directory, writes the deck as ``for005.dat``, passes that
name both on stdin and as the first argument, and then reads the first of
:data:`OUTPUT_NAMES` that exists. The exit status is not trusted (DATCOM exits
0 after rejecting a case, and 2 after a crash): success is decided by
:func:`gncsim.aero.datcom.parser.parse_output` from the text.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from gncsim.errors import GncsimInputError

__all__ = ["ENV_VAR", "EXECUTABLE_NAMES", "OUTPUT_NAMES", "INPUT_NAME", "BUILD_RECIPE", "find_executable",
           "run_datcom"]

#: Environment variable naming the DATCOM executable.
ENV_VAR = "GNCSIM_DATCOM"
#: Names looked up on PATH, in order.
EXECUTABLE_NAMES = ("datcom", "digdat", "datcom.exe", "digdat.exe")
#: Output file names of the known builds, in the order they are looked for.
OUTPUT_NAMES = ("datcom.out", "output.dat", "for006.dat")
#: Name the deck is written under in the run directory.
INPUT_NAME = "for005.dat"

#: The command that compiles the public-domain PDAS ``datcom.f`` (GNU Fortran 12) into a program that
#: reproduces the sample problems. ``-std=legacy`` alone prints false ``** ERROR ** 1*F`` markers in the
#: card echo, and ``-std=legacy -O2`` gives a program that crashes (segmentation fault).
BUILD_RECIPE = "gfortran -std=legacy -fno-automatic datcom.f -o datcom"

_HOW_TO_GET = (
    "Digital DATCOM is not installed with gncsim. Build the public-domain PDAS Digital DATCOM (the single "
    f"Fortran file datcom.f) with '{BUILD_RECIPE}' (not -O2: that build crashes; without -fno-automatic it "
    f"prints false error markers), then set {ENV_VAR}=/path/to/datcom, put it on PATH as 'datcom', or pass "
    "--exe PATH (a rocket file cannot name the program). Or use the built-in estimator: aero: {source: estimator}"
)


def find_executable(executable: str | Path | None = None) -> Path:
    """Locate the DATCOM executable.

    Parameters
    ----------
    executable : str or Path, optional
        Explicit path or command name (``--exe``); takes precedence over the
        environment. Never taken from a rocket file.

    Returns
    -------
    Path
        An existing, executable file.

    Raises
    ------
    GncsimInputError
        Nothing found, or the named file is missing or not executable. The
        message says how to get DATCOM, or to use the built-in estimator.
    """
    if executable is not None and str(executable).strip():
        return _check(str(executable), "the DATCOM executable given with --exe")
    env = os.environ.get(ENV_VAR, "").strip()
    if env:
        return _check(env, f"{ENV_VAR}")
    for name in EXECUTABLE_NAMES:
        found = shutil.which(name)
        if found:
            return Path(found)
    raise GncsimInputError(f"no DATCOM executable found ({ENV_VAR} is not set and none of "
                           f"{', '.join(EXECUTABLE_NAMES)} is on PATH). " + _HOW_TO_GET)


def _check(name: str, what: str) -> Path:
    path = Path(name).expanduser()
    if not path.exists() and os.sep not in name:
        found = shutil.which(name)
        if found:
            return Path(found)
    if not path.is_file():
        raise GncsimInputError(f"{what} '{name}' does not exist. " + _HOW_TO_GET)
    if not os.access(path, os.X_OK):
        raise GncsimInputError(f"{what} '{name}' is not executable (chmod +x it)")
    return path.resolve()


def run_datcom(deck: str, executable: str | Path | None = None, *, timeout: float = 300.0) -> str:
    """Run DATCOM on a deck and return its printed output.

    Parameters
    ----------
    deck : str
        The for005 deck (e.g. from :func:`gncsim.aero.datcom.deck.write_deck`).
    executable : str or Path, optional
        The program; see :func:`find_executable` for the search order.
    timeout : float
        Seconds before the run is stopped.

    Returns
    -------
    str
        The text of ``datcom.out``, ``output.dat`` or ``for006.dat``, whichever the build wrote.

    Raises
    ------
    GncsimInputError
        No executable, a timeout, or no output file (with the console text).
    """
    exe = find_executable(executable)
    text = deck.replace("\r\n", "\n")
    if not text.endswith("\n"):
        text += "\n"
    with tempfile.TemporaryDirectory(prefix="gncsim-datcom-") as tmp:
        run_dir = Path(tmp)
        (run_dir / INPUT_NAME).write_text(text, encoding="ascii", newline="\n")
        try:
            proc = subprocess.run(
                [str(exe), INPUT_NAME], input=INPUT_NAME + "\n", cwd=run_dir, capture_output=True, text=True,
                timeout=timeout, check=False,
            )
        except subprocess.TimeoutExpired:
            raise GncsimInputError(f"DATCOM ({exe}) did not finish within {timeout:g} s") from None
        except OSError as exc:
            raise GncsimInputError(f"cannot run DATCOM ({exe}): {exc.strerror}") from None
        for name in OUTPUT_NAMES:
            out = run_dir / name
            if out.is_file() and out.stat().st_size > 0:
                return out.read_text(encoding="ascii", errors="replace")
        console = (proc.stdout + proc.stderr).strip().splitlines()[-8:]
        raise GncsimInputError(
            f"DATCOM ({exe}) wrote none of {', '.join(OUTPUT_NAMES)} (exit status {proc.returncode}); "
            "console: " + " | ".join(console)
        )
