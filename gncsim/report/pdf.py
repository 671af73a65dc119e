"""Print a report to PDF with headless Chromium, when one is installed.

:func:`find_chromium` looks for ``$GNCSIM_CHROMIUM``, then ``chromium``,
``chromium-browser``, ``google-chrome`` and ``google-chrome-stable`` on the PATH.
:func:`print_pdf` runs it with a fresh, empty profile and no network services and
writes the PDF through a temporary file, so no partial PDF is left behind.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..errors import GncsimInputError

__all__ = ["CHROMIUM_NAMES", "HEADLESS_FLAGS", "find_chromium", "require_chromium", "print_pdf", "headless_command"]

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: Flags for a quiet, offline, throw-away headless browser.
HEADLESS_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-extensions", "--disable-dev-shm-usage", "--mute-audio", "--hide-scrollbars")


def find_chromium() -> str | None:
    """Path of a Chromium or Chrome executable, or None."""
    env = os.environ.get("GNCSIM_CHROMIUM")
    if env:
        return env if shutil.which(env) else None
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def require_chromium() -> str:
    """Like :func:`find_chromium`, but raise a clear :class:`GncsimInputError` when there is none."""
    exe = find_chromium()
    if exe is None:
        raise GncsimInputError("--pdf needs headless Chromium and none was found (install the 'chromium' package, or "
                               "set GNCSIM_CHROMIUM to a Chromium or Chrome executable); run without --pdf for the "
                               "HTML report alone")
    return exe


def headless_command(exe: str, profile: str | Path, *args: str) -> list[str]:
    """The command line of one headless Chromium run with a fresh profile."""
    return [exe, *HEADLESS_FLAGS, f"--user-data-dir={profile}", *args]


def print_pdf(html_path: str | Path, pdf_path: str | Path, *, exe: str | None = None, timeout: float = 180.0) -> Path:
    """Print ``html_path`` to ``pdf_path`` (A4, the report's print layout).

    Raises
    ------
    GncsimInputError
        If no Chromium is installed, or it fails to print.
    """
    exe = exe or require_chromium()
    html_path, pdf_path = Path(html_path).resolve(), Path(pdf_path)
    tmp = pdf_path.with_name(f".{pdf_path.name}.{os.getpid()}.tmp")
    try:
        with tempfile.TemporaryDirectory(prefix="gncsim-chromium-") as profile:
            cmd = headless_command(exe, profile, "--no-pdf-header-footer", f"--print-to-pdf={tmp.resolve()}",
                                   html_path.as_uri())
            try:
                proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
            except subprocess.TimeoutExpired:
                raise GncsimInputError(f"Chromium did not finish printing within {timeout:.0f} s", file=pdf_path) from None
        if not tmp.is_file() or not tmp.read_bytes()[:5] == b"%PDF-":
            last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            raise GncsimInputError(f"Chromium did not write a PDF (exit {proc.returncode}: {last[:160]})", file=pdf_path)
        os.replace(tmp, pdf_path)
    finally:
        tmp.unlink(missing_ok=True)
    return pdf_path
