"""Output paths that cannot be written, by kind, and a snapshot of what is on disk.

A plain module (conftest names collide). The test process may run as root, for whom permission
bits do not stop a write; the kinds therefore include a path under a regular file or a device,
a virtual file system (``/proc``), and a read-only bind mount when the process may mount one.
The permission-bit kind is used only when not root.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

#: Kinds of path that no command may write to, for folder options (``--out``).
FOLDER_KINDS = ("regular_file", "under_regular_file", "deep_under_regular_file", "under_etc_passwd", "dev_null",
                "under_dev_null", "under_proc", "read_only_mount", "under_read_only_mount", "name_too_long",
                "no_permission")
#: Kinds for file options (``datcom -o``): an existing folder replaces the regular file.
FILE_KINDS = tuple("existing_folder" if k == "regular_file" else k for k in FOLDER_KINDS)


def read_only_mount(base: Path) -> Path | None:
    """A read-only bind mount of an empty folder under ``base``, or None if this process cannot mount."""
    src, ro = base / "ro_src", base / "ro"
    src.mkdir(parents=True, exist_ok=True)
    ro.mkdir(exist_ok=True)
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return None
    ok = subprocess.run(["mount", "--bind", str(src), str(ro)], capture_output=True).returncode == 0
    if ok and subprocess.run(["mount", "-o", "remount,ro,bind", str(ro)], capture_output=True).returncode == 0:
        return ro
    if ok:
        subprocess.run(["umount", str(ro)], capture_output=True)
    return None


def unmount(path: Path | None) -> None:
    """Undo :func:`read_only_mount`."""
    if path is not None:
        subprocess.run(["umount", str(path)], capture_output=True)


def bad_path(kind: str, base: Path, ro: Path | None) -> Path | None:
    """A path of ``kind`` under the scratch folder ``base`` (None: the kind cannot be made here)."""
    afile = base / "a_file.txt"
    if not afile.exists():
        afile.write_text("not a folder\n")
    if kind == "regular_file":
        return afile
    if kind == "existing_folder":
        (base / "a_folder").mkdir(exist_ok=True)
        return base / "a_folder"
    if kind == "under_regular_file":
        return afile / "out"
    if kind == "deep_under_regular_file":
        return afile / "a" / "b" / "out"
    if kind == "under_etc_passwd":
        return Path("/etc/passwd/out")
    if kind == "dev_null":
        return Path("/dev/null")
    if kind == "under_dev_null":
        return Path("/dev/null/out")
    if kind == "under_proc":
        return Path("/proc/gncsim-out")
    if kind == "read_only_mount":
        return None if ro is None else ro / "out"
    if kind == "under_read_only_mount":
        return None if ro is None else ro / "a" / "b" / "out"
    if kind == "name_too_long":
        return base / ("x" * 300)
    if kind == "no_permission":
        if os.geteuid() == 0:
            return None  # root writes whatever the permission bits say
        locked = base / "locked"
        locked.mkdir(exist_ok=True)
        locked.chmod(0o500)
        return locked / "out"
    raise ValueError(kind)


def snapshot(*folders: Path) -> dict:
    """Every path under ``folders``: a file with its size and modification time, a folder as such.

    Two snapshots are equal when nothing was created, removed or written (a folder's own time
    changes when a temporary entry was made and removed in it, which leaves nothing behind).
    """
    out = {}
    for folder in folders:
        for root, dirs, files in os.walk(folder):
            for name in dirs:
                out[str(Path(root) / name)] = "folder"
            for name in files:
                st = (Path(root) / name).lstat()
                out[str(Path(root) / name)] = (st.st_size, st.st_mtime_ns)
    return out
