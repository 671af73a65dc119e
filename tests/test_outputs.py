"""Output-path checks and atomic writes (gncsim/outputs.py)."""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import pytest
from bad_output_paths import FILE_KINDS, FOLDER_KINDS, bad_path, read_only_mount, snapshot, unmount

from gncsim.errors import GncsimInputError
from gncsim.outputs import OutputPathError, StagedFolder, atomic_file, check_output_file, check_output_folder, \
    write_text_atomic


@pytest.fixture(scope="module")
def ro_mount(tmp_path_factory):
    path = read_only_mount(tmp_path_factory.mktemp("mount"))
    yield path
    unmount(path)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@pytest.mark.parametrize("kind", FOLDER_KINDS)
@pytest.mark.parametrize("check", [check_output_folder, StagedFolder], ids=["check", "staged"])
def test_unwritable_folders_are_refused_without_a_trace(kind, check, tmp_path, ro_mount):
    path = bad_path(kind, tmp_path, ro_mount)
    if path is None:
        pytest.skip(f"a path of kind {kind} cannot be made here")
    before = snapshot(tmp_path)
    with pytest.raises(OutputPathError) as info:
        check(path, "--out")
    assert isinstance(info.value, GncsimInputError)
    message = info.value.format()
    assert "\n" not in message and message.startswith("--out: ") and str(path)[:60] in message
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("kind", FILE_KINDS)
def test_unwritable_files_are_refused_without_a_trace(kind, tmp_path, ro_mount):
    path = bad_path(kind, tmp_path, ro_mount)
    if path is None:
        pytest.skip(f"a path of kind {kind} cannot be made here")
    before = snapshot(tmp_path)
    with pytest.raises(OutputPathError) as info:
        check_output_file(path, "-o")
    assert "\n" not in info.value.format() and info.value.format().startswith("-o: ")
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("path", ["new", "new/deeper/still", "."])
def test_writable_paths_pass_and_leave_nothing(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "existing.txt").write_text("x")
    before = snapshot(tmp_path)
    assert check_output_folder(path) == Path(path)
    assert check_output_file(Path(path) / "deck.dat") == Path(path) / "deck.dat"
    assert check_output_file("existing.txt") == Path("existing.txt")
    assert snapshot(tmp_path) == before


def test_staged_folder_appears_whole_with_the_usual_permissions(tmp_path):
    target = tmp_path / "a" / "b" / "run"
    folder = StagedFolder(target)
    with folder as stage:
        (stage / "log.csv").write_text("t\n0\n")
        (stage / "plots").mkdir()
        (stage / "plots" / "p.png").write_bytes(b"png")
        assert not target.exists()  # nothing is visible before the command succeeds
    assert (target / "log.csv").read_text() == "t\n0\n" and (target / "plots" / "p.png").read_bytes() == b"png"
    assert folder.final(stage / "log.csv") == target / "log.csv"
    assert stat.S_IMODE(target.stat().st_mode) == 0o777 & ~_umask()
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["a", "b", "log.csv", "p.png", "plots", "run"]


def test_staged_folder_merges_into_an_existing_folder(tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    (target / "keep.txt").write_text("kept")
    (target / "log.csv").write_text("old")
    with StagedFolder(target) as stage:
        (stage / "log.csv").write_text("new")
    assert (target / "keep.txt").read_text() == "kept" and (target / "log.csv").read_text() == "new"
    assert sorted(p.name for p in target.iterdir()) == ["keep.txt", "log.csv"]


@pytest.mark.parametrize("error", [RuntimeError("plot failed"), KeyboardInterrupt(), OSError(errno.ENOSPC, "full")],
                         ids=["exception", "ctrl-c", "disk-full"])
@pytest.mark.parametrize("exists", [False, True], ids=["new", "existing"])
def test_a_failure_while_writing_leaves_nothing_behind(error, exists, tmp_path):
    target = tmp_path / "parent" / "out"
    if exists:
        target.mkdir(parents=True)
        (target / "log.csv").write_text("old")
    before = snapshot(tmp_path)
    expected = OutputPathError if isinstance(error, OSError) else type(error)
    with pytest.raises(expected) as info:
        with StagedFolder(target) as stage:
            (stage / "log.csv").write_text("half")
            raise error
    if expected is OutputPathError:
        assert "no space left" in info.value.format()
    assert snapshot(tmp_path) == before


def test_atomic_file_replaces_whole_or_not_at_all(tmp_path):
    path = tmp_path / "sub" / "deck.dat"
    write_text_atomic(path, "first\n")
    assert path.read_text() == "first\n" and stat.S_IMODE(path.stat().st_mode) == 0o666 & ~_umask()
    with pytest.raises(RuntimeError):
        with atomic_file(path) as tmp:
            assert tmp.suffix == ".dat" and tmp.parent == path.parent
            tmp.write_text("half")
            raise RuntimeError
    assert path.read_text() == "first\n"
    assert [p.name for p in path.parent.iterdir()] == ["deck.dat"]
