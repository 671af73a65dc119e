"""Output paths: checked before any work, written under a temporary name, then renamed.

Every command that writes results takes a folder (``--out``) or a file
(``datcom -o``). Before anything is flown:

* :func:`check_output_folder` and :func:`check_output_file` refuse a path
  that cannot be written: a file where a folder is wanted (or the reverse),
  a path under a file or a device (``/etc/passwd/x``, ``/dev/null/x``), a
  device itself (``/dev/null``), a folder of a read-only or virtual file
  system (a read-only mount, ``/proc``). The test is a real one (a temporary
  folder is created and removed), so it holds for root too, for whom
  permission bits do not apply.

Then, so that nothing is left behind when a command fails:

* :class:`StagedFolder` collects a command's files in a hidden temporary
  folder (``.NAME.gncsim-partial-*``, in the target folder or, when that does
  not exist yet, in its nearest existing parent) and moves them into place
  only when the command succeeds. On any error the temporary folder is
  removed, and no folder that did not exist is created.
* :func:`atomic_file` and :func:`write_text_atomic` do the same for one file
  (a temporary file in the same folder, then :func:`os.replace`).

Every refusal is an :class:`OutputPathError`, a
:class:`~gncsim.errors.GncsimInputError`: the CLI prints one line naming
the option and the path and exits with status 2.
"""

from __future__ import annotations

import errno
import os
import shutil
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path

from .errors import GncsimInputError

__all__ = ["OutputPathError", "check_output_folder", "check_output_file", "StagedFolder", "atomic_file",
           "write_text_atomic"]

_PARTIAL = ".gncsim-partial-"


class OutputPathError(GncsimInputError):
    """An output path that cannot be written (exit status 2)."""


def _fail(option: str | None, message: str) -> OutputPathError:
    return OutputPathError(message, field=option)


def _kind(path: Path) -> str | None:
    """'folder', 'file', another kind ('device', 'pipe', 'socket'), or None if nothing is there."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return None
    except NotADirectoryError:
        return None
    if stat.S_ISDIR(mode):
        return "folder"
    if stat.S_ISREG(mode):
        return "file"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "device"
    if stat.S_ISFIFO(mode):
        return "pipe"
    return "socket"


def _default_mode(mode: int) -> int:
    """``mode`` less the process umask (what a plain ``open``/``mkdir`` would give)."""
    umask = os.umask(0o022)
    os.umask(umask)
    return mode & ~umask


def _reason(exc: OSError) -> str:
    if exc.errno == errno.EROFS:
        return "the file system is read-only"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if exc.errno == errno.ENOENT:
        return "the file system does not accept new files there"
    if exc.errno == errno.ENOSPC:
        return "no space left on the device"
    return exc.strerror or str(exc)


def _nearest_existing(path: Path, option: str | None, what: str) -> tuple[Path, str]:
    """The path itself or its nearest existing parent, and what it is; refuses anything but a folder above."""
    probe = path
    while True:
        kind = _kind(probe)
        if kind is not None:
            break
        if probe.parent == probe:  # pragma: no cover - the root always exists
            raise _fail(option, f"cannot create {what} {path}: no existing parent folder")
        probe = probe.parent
    if probe != path and kind != "folder":
        raise _fail(option, f"cannot create {what} {path}: {probe} is a {kind}, not a folder")
    return probe, kind


def _check_writable(folder: Path, path: Path, option: str | None, what: str) -> None:
    try:
        probe = tempfile.mkdtemp(prefix=_PARTIAL + "probe-", dir=folder)
    except OSError as exc:
        raise _fail(option, f"cannot write {what} {path}: {folder}: {_reason(exc)}") from None
    os.rmdir(probe)


def _as_path(path: str | Path, option: str | None, what: str) -> Path:
    try:
        p = Path(path)
        os.fspath(p).encode()
        if "\x00" in str(p):
            raise ValueError
    except (TypeError, ValueError, UnicodeError):
        raise _fail(option, f"{path!r} is not a valid {what} name") from None
    return p


def check_output_folder(path: str | Path, option: str | None = "--out") -> Path:
    """Refuse a folder that cannot be created or written into (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The folder; it may not exist yet (it and its parents are then created when written).
    option : str, optional
        The option that named it, for the message (``--out``).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputPathError
        If ``path`` or a parent is a file or a device, or the folder that would hold it cannot be written.
    """
    p = _as_path(path, option, "folder")
    try:
        existing, kind = _nearest_existing(p, option, "folder")
        if existing == p and kind != "folder":
            raise _fail(option, f"{p} is a {kind}, not a folder")
        _check_writable(existing, p, option, "into folder" if existing == p else "folder")
    except OSError as exc:  # a name too long, a loop of links, ...
        raise _fail(option, f"cannot use folder {p}: {_reason(exc)}") from None
    return p


def check_output_file(path: str | Path, option: str | None = "-o") -> Path:
    """Refuse a file path that cannot be written (a folder, a device, under a file, a read-only place).

    Only a regular file is ever replaced: writing goes to a temporary file that is then renamed
    over the target, which must therefore not be a device such as ``/dev/null``.

    Parameters
    ----------
    path : str or Path
        The file; it may not exist yet (its parent folders are then created when written).
    option : str, optional
        The option that named it, for the message.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputPathError
    """
    p = _as_path(path, option, "file")
    try:
        existing, kind = _nearest_existing(p, option, "file")
        if existing == p:
            if kind == "folder":
                raise _fail(option, f"{p} is a folder; give a file name")
            if kind != "file":
                raise _fail(option, f"{p} is a {kind}, not a regular file")
            existing = p.parent
        _check_writable(existing, p, option, "file")
    except OSError as exc:
        raise _fail(option, f"cannot use file {p}: {_reason(exc)}") from None
    return p


class StagedFolder:
    """A command's output folder, filled through a temporary folder and moved into place on success.

    Parameters
    ----------
    path : str or Path
        The output folder (checked at once with :func:`check_output_folder`).
    option : str, optional
        The option that named it, for messages.

    Examples
    --------
    >>> folder = StagedFolder("flights/calisto")        # refused here, before any work
    >>> with folder as stage:                           # doctest: +SKIP
    ...     (stage / "summary.json").write_text("{}")
    >>> folder.final(stage / "summary.json")            # doctest: +SKIP
    PosixPath('flights/calisto/summary.json')
    """

    def __init__(self, path: str | Path, option: str | None = "--out"):
        self.path = check_output_folder(path, option)
        self.option = option
        self.stage: Path | None = None

    def final(self, path: str | Path) -> Path:
        """Where a file written under the temporary folder ends up."""
        return self.path / Path(path).relative_to(self.stage)

    def __enter__(self) -> Path:
        existing, _ = _nearest_existing(self.path, self.option, "folder")
        try:
            self.stage = Path(tempfile.mkdtemp(prefix=f".{self.path.name or 'out'}{_PARTIAL}", dir=existing))
            os.chmod(self.stage, _default_mode(0o777))
        except OSError as exc:
            raise _fail(self.option, f"cannot write folder {self.path}: {existing}: {_reason(exc)}") from None
        return self.stage

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is None:
                self._commit()
        finally:
            shutil.rmtree(self.stage, ignore_errors=True)
        if isinstance(exc, OSError):  # a full disk, a quota: one line, like every output error
            raise _fail(self.option, f"cannot write folder {self.path}: {_reason(exc)}") from None
        return False

    def _commit(self) -> None:
        try:
            if _kind(self.path) is None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                try:
                    os.rename(self.stage, self.path)
                    return
                except OSError:
                    if _kind(self.path) != "folder":
                        raise
            _merge(self.stage, self.path)
        except OSError as exc:
            raise _fail(self.option, f"cannot write into folder {self.path}: {_reason(exc)}") from None


def _merge(src: Path, dst: Path) -> None:
    for entry in src.iterdir():
        target = dst / entry.name
        if entry.is_dir() and not entry.is_symlink():
            target.mkdir(exist_ok=True)
            _merge(entry, target)
        else:
            os.replace(entry, target)


@contextmanager
def atomic_file(path: str | Path, option: str | None = None):
    """Yield a temporary path next to ``path`` (same suffix); rename it to ``path`` if the block succeeds.

    The parent folders are created if needed. On an error the temporary file is removed and
    ``path`` is untouched.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}{_PARTIAL}", suffix=path.suffix, dir=path.parent)
        os.close(fd)
        os.chmod(tmp, _default_mode(0o666))
    except OSError as exc:
        raise _fail(option, f"cannot write file {path}: {_reason(exc)}") from None
    tmp = Path(tmp)
    try:
        try:
            yield tmp
            os.replace(tmp, path)
        except OSError as exc:
            raise _fail(option, f"cannot write file {path}: {_reason(exc)}") from None
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(path: str | Path, text: str, option: str | None = None) -> Path:
    """Write ``text`` to ``path`` through a temporary file (see :func:`atomic_file`)."""
    with atomic_file(path, option) as tmp:
        tmp.write_text(text)
    return Path(path)
