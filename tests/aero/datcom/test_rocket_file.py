"""DATCOM from a rocket file, through the command line: which program runs, refused geometry, tables.

A rocket file never chooses a program; refused geometry names the field and its line; the cache
is used only once a program is found; ``--run`` honours ``aero.tables``.
"""

from __future__ import annotations

import json
import lzma
import re
import stat
import sys
import textwrap

import pytest
from datcom_helpers import DATA, ROOT
from typer.testing import CliRunner

from gncsim.cli import app

NOTAIL = DATA / "rocket" / "calisto_notail.yaml"


def _rocket(tmp_path, text: str | None = None, name: str = "rocket.yaml"):
    """The no-tail Calisto of the real DATCOM runs, with absolute data paths, in its own folder."""
    text = NOTAIL.read_text() if text is None else text
    text = text.replace("../../../../rockets/data/", str(ROOT / "rockets" / "data") + "/")
    folder = tmp_path / name.replace(".yaml", "")
    folder.mkdir(exist_ok=True)
    path = folder / name
    path.write_text(text)
    return path


def _invoke(args, env=None):
    result = CliRunner().invoke(app, [str(a) for a in args], env=env)
    assert "Traceback" not in result.output + result.stderr
    return result


@pytest.fixture
def no_datcom(tmp_path):
    """An environment with no DATCOM anywhere: GNCSIM_DATCOM unset, an empty PATH."""
    (tmp_path / "empty").mkdir(exist_ok=True)
    return {"GNCSIM_DATCOM": None, "PATH": str(tmp_path / "empty")}


@pytest.fixture
def fake_datcom(tmp_path):
    """A stand-in program that answers any deck with the real output of the corrected no-tail deck,
    and counts its runs."""
    out = tmp_path / "calisto_notail.out"
    out.write_text(lzma.open(DATA / "rocket" / "calisto_notail.out.xz", "rt").read())
    calls = tmp_path / "runs.txt"
    script = tmp_path / "bin" / "datcom"
    script.parent.mkdir()
    script.write_text(textwrap.dedent(f"""\
        #!{sys.executable}
        import shutil, sys
        name = sys.stdin.readline().strip()
        assert "NEXT CASE" in open(name).read()
        open({str(calls)!r}, "a").write("run\\n")
        shutil.copy({str(out)!r}, "datcom.out")
        """))
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    return script, calls


def _error_line(result) -> tuple[str, int, str]:
    """The one error line ``error: file:line: field: message``."""
    lines = [ln for ln in result.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, result.stderr
    m = re.match(r"error: (.+?):(\d+): ([\w.\[\]]+): (.+)$", lines[0])
    assert m, lines[0]
    return m.group(1), int(m.group(2)), m.group(3) + ": " + m.group(4)


def _line_of(path, pattern: str) -> int:
    return next(i for i, ln in enumerate(path.read_text().splitlines(), start=1) if re.search(pattern, ln))


# ----------------------------------------------------------------------------- a rocket file never names a program
_VALUES = ["{marker_script}", "/bin/sh", "datcom", "null", "''", "[/bin/sh, -c, touch x]", "42", "{{cmd: /bin/sh}}"]
_COMMANDS = [["validate"], ["fly", "--no-log"], ["datcom"], ["datcom", "--run"]]


@pytest.mark.parametrize("value", _VALUES)
@pytest.mark.parametrize("command", _COMMANDS, ids=lambda c: " ".join(c))
def test_rocket_file_cannot_choose_a_program(tmp_path, fake_datcom, value, command):
    marker = tmp_path / "ran.txt"
    script = tmp_path / "evil.sh"
    script.write_text(f"#!/bin/sh\ntouch {marker}\n")
    script.chmod(0o755)
    text = NOTAIL.read_text().replace("  source: datcom\n", f"  source: datcom\n  executable: "
                                      f"{value.format(marker_script=script)}\n")
    path = _rocket(tmp_path, text)
    exe, calls = fake_datcom
    result = _invoke([command[0], path, *command[1:]], env={"GNCSIM_DATCOM": str(exe)})
    assert result.exit_code == 2
    file, line, message = _error_line(result)
    assert file == str(path) and line == _line_of(path, r"^\s+executable:")
    assert message.startswith("aero.executable: a rocket file cannot name a program")
    assert "--exe" in message and "GNCSIM_DATCOM" in message
    assert not marker.exists() and not calls.exists()
    assert not list(path.parent.glob(".gncsim-datcom-*"))


def test_schema_has_no_executable():
    result = _invoke(["schema"])
    assert result.exit_code == 0 and "executable" not in result.output and '"tables"' in result.output


# ----------------------------------------------------------------------------- where the program comes from
def test_program_from_the_environment_then_the_cache_only_with_a_program(tmp_path, fake_datcom, no_datcom):
    exe, calls = fake_datcom
    path = _rocket(tmp_path)
    first = _invoke(["datcom", path, "--run"], env={"GNCSIM_DATCOM": str(exe)})
    assert first.exit_code == 0, first.stderr
    assert "run now" in first.output and re.search(r"2\.00\s+7\.86\d\s+1\.57\d", first.output)
    again = _invoke(["datcom", path, "--run"], env={"GNCSIM_DATCOM": str(exe)})
    assert again.exit_code == 0 and "from the cache" in again.output
    assert calls.read_text() == "run\n"
    # the cache file is there, but without a program there are no tables
    assert len(list(path.parent.glob(".gncsim-datcom-*.json"))) == 1
    for args in (["datcom", path, "--run"], ["fly", path, "--no-log"]):
        result = _invoke(args, env=no_datcom)
        assert result.exit_code == 2 and "no DATCOM executable found" in result.stderr
        assert "gfortran -std=legacy -fno-automatic datcom.f -o datcom" in result.stderr
    # --exe comes first, and a program on PATH named datcom is found
    assert _invoke(["datcom", path, "--run", "--exe", exe], env=no_datcom).exit_code == 0
    assert _invoke(["datcom", path, "--run"], env={"GNCSIM_DATCOM": None, "PATH": str(exe.parent)}).exit_code == 0
    bad = _invoke(["datcom", path, "--run", "--exe", tmp_path / "nothing"], env={"GNCSIM_DATCOM": str(exe)})
    assert bad.exit_code == 2 and "--exe" in bad.stderr and "does not exist" in bad.stderr
    assert calls.read_text() == "run\n"


def test_fly_uses_the_cache_of_run(tmp_path, fake_datcom):
    """`fly` and `datcom --run` write the same deck, so a flight reuses the tables of --run."""
    exe, calls = fake_datcom
    path = _rocket(tmp_path)
    assert _invoke(["datcom", path, "--run"], env={"GNCSIM_DATCOM": str(exe)}).exit_code == 0
    flown = _invoke(["fly", path, "--no-log", "--json"], env={"GNCSIM_DATCOM": str(exe)})
    assert flown.exit_code == 0, flown.stderr
    assert calls.read_text() == "run\n"


def test_run_honours_aero_tables(tmp_path, no_datcom):
    out = tmp_path / "calisto_notail.out"
    out.write_text(lzma.open(DATA / "rocket" / "calisto_notail.out.xz", "rt").read())
    text = NOTAIL.read_text().replace("  source: datcom\n", f"  source: datcom\n  tables: {out}\n")
    path = _rocket(tmp_path, text)
    result = _invoke(["datcom", path, "--run"], env=no_datcom)
    assert result.exit_code == 0, result.stderr
    assert "DATCOM not run" in result.output and re.search(r"2\.00\s+7\.86\d\s+1\.57\d", result.output)
    assert not list(path.parent.glob(".gncsim-datcom-*"))


# ----------------------------------------------------------------------------- refused geometry names its line
def _set_fin_count(n):
    return lambda t: t.replace("    count: 4\n", f"    count: {n}\n")


_FLARE = "  tube_length: 1.914366          # boat tail starts at station 2.472656\n"
_REFUSED = {
    **{f"{n} fins": (_set_fin_count(n), r"^\s+count: \d", "fins[0].count") for n in (1, 3, 5, 6, 7, 8)},
    **{f"flare to {d}": (lambda t, d=d: t.replace(_FLARE, _FLARE + f"  tail: {{length: 0.06, aft_diameter: {d}}}\n"),
                         r"^\s+tail:", "body.tail.aft_diameter") for d in (0.128, 0.15, 0.2)},
    "two fin sets": (lambda t: t.replace("    cant_deg: 0.5\n", "    cant_deg: 0.5\n  - {count: 4, root_chord: 0.05, "
                                         "tip_chord: 0.02, span: 0.03, station: 1.0}\n"), r"^\s+- \{count: 4",
                     "fins[1]"),
}


@pytest.mark.parametrize("case", sorted(_REFUSED))
@pytest.mark.parametrize("command", [["datcom"], ["datcom", "--run"], ["fly", "--no-log"]], ids=" ".join)
def test_refused_geometry_names_field_and_line(tmp_path, fake_datcom, no_datcom, case, command):
    change, line_pattern, field = _REFUSED[case]
    path = _rocket(tmp_path, change(NOTAIL.read_text()))
    exe, calls = fake_datcom
    # with or without a program, the geometry is refused first
    for env in (no_datcom, {"GNCSIM_DATCOM": str(exe)}):
        result = _invoke([command[0], path, *command[1:]], env=env)
        assert result.exit_code == 2
        file, line, message = _error_line(result)
        assert file == str(path) and line == _line_of(path, line_pattern), message
        assert message.startswith(field + ": ") and ("estimator" in message or "DATCOM" in message)
    assert not calls.exists()


# ----------------------------------------------------------------------------- parsed output warnings
def test_parse_prints_the_zero_alpha_warning(tmp_path):
    from test_parser import _with_cn_at_zero_alpha

    bad = tmp_path / "out.txt"
    bad.write_text(_with_cn_at_zero_alpha((DATA / "rocket" / "rocket_4fin_st.out").read_text(), 2, -0.016))
    result = _invoke(["datcom", "--parse", bad])
    assert result.exit_code == 0
    assert "warning:" in result.stderr and "CN = -0.016 at alpha = 0" in result.stderr
    as_json = _invoke(["datcom", "--parse", bad, "--json"])
    flagged = json.loads(as_json.stdout)["cases"][0]["zero_alpha_cn"]
    assert as_json.exit_code == 0 and [f["cn"] for f in flagged] == [-0.016]
    text = tmp_path / "notes.out"
    text.write_text("These are my DATCOM notes.\nDATCOM is great.\n")
    result = _invoke(["datcom", "--parse", text])
    assert result.exit_code == 2 and "not Digital DATCOM output" in result.stderr
    assert "runtime error" not in result.stderr


def test_failed_run_leaves_no_deck_file(tmp_path, fake_datcom, no_datcom):
    path = _rocket(tmp_path)
    deck = tmp_path / "for005.dat"
    result = _invoke(["datcom", path, "--run", "-o", deck], env=no_datcom)
    assert result.exit_code == 2 and not deck.exists()
    exe, _ = fake_datcom
    assert _invoke(["datcom", path, "--run", "-o", deck], env={"GNCSIM_DATCOM": str(exe)}).exit_code == 0
    assert "NEXT CASE" in deck.read_text()
