"""Every command × every output option × every kind of unwritable path: exit 2 before any work.

The commands run in this process (``gncsim.cli.main``), with the function that would do the
work (fly, load the study, run the sweep, load the rocket for DATCOM) replaced by one that fails
the test: the refusal must come before it. Each case asserts exit status 2, exactly one line on
stderr that names the option and the path, no traceback (an exception would propagate out of
``main``), and nothing written anywhere under the scratch folder or the working directory.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from bad_output_paths import FILE_KINDS, FOLDER_KINDS, bad_path, read_only_mount, snapshot, unmount
from cli_in_process import block_work, one_error_line, run_cli

ROOT = Path(__file__).resolve().parents[1]
ROCKETS = ROOT / "rockets"
CALISTO = ROCKETS / "calisto.yaml"
MC = ROCKETS / "calisto_montecarlo.yaml"
BELLA = ROCKETS / "bella_lui_2020.yaml"
BELLA_LOG = ROCKETS / "data" / "bella_lui_flight_data_filtered.csv"

#: command → (arguments before the output option, output options, the kind of path they take)
COMMANDS = {
    "fly": (["fly", str(CALISTO), "--plots"], ("--out", "-o"), "folder"),
    "compare": (["compare", str(BELLA), "--log", str(BELLA_LOG), "--preset", "bella_lui_2020"], ("--out", "-o"),
                "folder"),
    "montecarlo": (["montecarlo", str(MC), "--n", "2", "--workers", "1"], ("--out", "-o"), "folder"),
    "montecarlo-resume": (["montecarlo", str(MC), "--workers", "1"], ("--resume",), "folder"),
    "sweep": (["sweep", str(CALISTO), "--param", "wind_speed=0:2:2", "--workers", "1"], ("--out", "-o"), "folder"),
    "datcom": (["datcom", str(CALISTO)], ("-o", "--output"), "file"),
    "aero": (["aero", str(CALISTO), "--plots"], ("--out", "-o"), "folder"),
    "design": (["design", str(ROCKETS / "fin_tabs_114in.yaml")], ("--out", "-o"), "folder"),
}
CASES = [(cmd, opt, kind) for cmd, (_, opts, what) in COMMANDS.items() for opt in opts
         for kind in (FOLDER_KINDS if what == "folder" else FILE_KINDS)]


@pytest.fixture(scope="module")
def ro_mount(tmp_path_factory):
    path = read_only_mount(tmp_path_factory.mktemp("mount"))
    yield path
    unmount(path)


@pytest.fixture
def no_work(monkeypatch):
    block_work(monkeypatch)


@pytest.mark.parametrize("command,option,kind", CASES, ids=[f"{c}-{o}-{k}" for c, o, k in CASES])
def test_unwritable_output_is_refused_before_any_work(command, option, kind, tmp_path, monkeypatch, capsys, no_work,
                                                      ro_mount):
    base = tmp_path / "scratch"
    base.mkdir()
    path = bad_path(kind, base, ro_mount)
    if path is None:
        pytest.skip(f"a path of kind {kind} cannot be made here (root, or no mount)")
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    watched = [base, cwd] + ([ro_mount] if ro_mount is not None else [])
    before = snapshot(*watched)
    args, options, _ = COMMANDS[command]
    code, out, err = run_cli([*args, option, path], capsys)
    assert code == 2, err
    line = one_error_line(err)
    assert any(o in line for o in options) and str(path)[:60] in line and out == ""
    assert snapshot(*watched) == before


@pytest.mark.parametrize("command", ["fly", "compare", "montecarlo", "sweep", "aero"])
def test_the_default_output_in_an_unwritable_working_directory_is_refused(command, tmp_path, monkeypatch, capsys,
                                                                          no_work):
    """With no output option, the default folder (flights/..., montecarlo-..., sweep-...) is checked the same."""
    args = COMMANDS[command][0]
    default = {"fly": Path("flights"), "compare": Path("flights"), "montecarlo": Path("montecarlo-calisto_montecarlo"),
               "sweep": Path("sweep-calisto"), "aero": Path("aero-calisto")}[command]
    monkeypatch.chdir(tmp_path)
    default.write_text("a file where the default output folder goes")
    before = snapshot(tmp_path)
    code, _, err = run_cli(args, capsys)
    assert code == 2 and "not a folder" in one_error_line(err)
    assert snapshot(tmp_path) == before
