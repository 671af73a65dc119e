"""Runner and cache, exercised with a fake DATCOM executable (and the real one when installed)."""

import pathlib
import stat
import sys
import textwrap

import pytest
from datcom_helpers import DATA

from gncsim.aero.datcom.cache import cached_tables, load_tables, tables_to_dict
from gncsim.aero.datcom.deck import DatcomGrid, write_deck
from gncsim.aero.datcom.parser import parse_output
from gncsim.aero.datcom.runner import ENV_VAR, find_executable, run_datcom
from gncsim.errors import GncsimInputError

GRID = DatcomGrid(mach=(0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.5, 2.0), altitude=(0.0, 1000.0),
                  alpha_deg=(0.0, 2.0, 4.0, 6.0, 8.0, 10.0), xcg=0.9, stmach=0.6, tsmach=1.4)


def fake_datcom(tmp_path, mode: str, result: str = "rocket/rocket_4fin.out"):
    """A stand-in program: reads the deck name from stdin (pdas), argv (arktools) or
    uses for005.dat (plus), checks the deck, writes a real output under that build's name."""
    script = tmp_path / f"fake_{mode}"
    calls = tmp_path / "calls.txt"
    script.write_text(textwrap.dedent(f"""\
        #!{sys.executable}
        import os, shutil, sys
        mode = {mode!r}
        if mode == "pdas":
            name, out = sys.stdin.readline().strip(), "datcom.out"
        elif mode == "arktools":
            name, out = sys.argv[1], "output.dat"
        elif mode == "plus":
            name, out = "for005.dat", "for006.dat"
        else:
            sys.exit(2)
        deck = open(name).read()
        assert "NEXT CASE" in deck and "$FLTCON" in deck
        with open({str(calls)!r}, "a") as fh:
            fh.write(mode + "\\n")
        shutil.copy({str(DATA / result)!r}, out)
        """))
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    return script, calls


@pytest.mark.parametrize("mode", ["pdas", "arktools", "plus"])
def test_run_handles_every_build_variant(tmp_path, rocket, mode):
    exe, calls = fake_datcom(tmp_path, mode)
    text = run_datcom(write_deck(rocket, [0.3], [0.0], [0.0, 2.0], 0.9), exe, timeout=30)
    assert parse_output(text).cases[0].caseid.startswith("ROCKET 4 FINS")
    assert calls.read_text() == mode + "\n"
    assert not list(tmp_path.glob("for00*.dat"))  # ran in a temporary directory


def test_executable_search_order(tmp_path, monkeypatch):
    exe, _ = fake_datcom(tmp_path, "pdas")
    monkeypatch.setenv(ENV_VAR, str(exe))
    assert find_executable() == exe.resolve()
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "nothing"))
    with pytest.raises(GncsimInputError, match="does not exist"):
        find_executable()
    monkeypatch.delenv(ENV_VAR)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(GncsimInputError, match="estimator") as err:
        find_executable()
    assert "gfortran" in err.value.message and ENV_VAR in err.value.message


def test_no_output_file_is_an_error(tmp_path):
    exe, _ = fake_datcom(tmp_path, "broken")
    with pytest.raises(GncsimInputError, match="wrote none of"):
        run_datcom("DIM M\nNEXT CASE\n", exe)


def test_cache_hit_and_invalidation(tmp_path, rocket):
    exe, calls = fake_datcom(tmp_path, "pdas")
    first = cached_tables(rocket, GRID, exe, tmp_path / "rocket")
    assert first.notes["datcom"]["cache"]["hit"] is False
    again = cached_tables(rocket, GRID, exe, tmp_path / "rocket")
    assert again.notes["datcom"]["cache"]["hit"] is True
    assert again.cn_alpha(0.3) == pytest.approx(first.cn_alpha(0.3)) == pytest.approx(13.47, abs=0.02)
    assert calls.read_text() == "pdas\n"
    import dataclasses
    longer = dataclasses.replace(rocket, body_length=1.25)
    cached_tables(longer, GRID, exe, tmp_path / "rocket")
    cached_tables(rocket, dataclasses.replace(GRID, xcg=0.8), exe, tmp_path / "rocket")
    assert calls.read_text() == "pdas\npdas\npdas\n"
    assert len(list((tmp_path / "rocket").glob(".gncsim-datcom-*.json"))) == 3
    path = first.notes["datcom"]["cache"]["file"]
    assert load_tables(path, rocket).cp(0.3) == pytest.approx(first.cp(0.3))
    assert tables_to_dict(load_tables(DATA / "rocket" / "rocket_4fin.out", rocket))["source"] == "datcom"


def test_failed_run_is_reported(tmp_path, rocket):
    exe, _ = fake_datcom(tmp_path, "pdas", "errors/err6_no_section.out")
    with pytest.raises(GncsimInputError, match="SECTION CHARACTERISTICS ABSENT"):
        cached_tables(rocket, GRID, exe, tmp_path)
    assert not list(tmp_path.glob(".gncsim-datcom-*.json"))


def _real_datcom():
    try:
        return find_executable()
    except GncsimInputError:
        return None


def test_cache_is_read_only_once_the_program_is_found(tmp_path, rocket, monkeypatch):
    """A cache file never stands in for a missing DATCOM: no program, no tables, even with a cache hit ready."""
    exe, calls = fake_datcom(tmp_path, "pdas")
    cached_tables(rocket, GRID, exe, tmp_path / "rocket")
    assert len(list((tmp_path / "rocket").glob(".gncsim-datcom-*.json"))) == 1
    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(GncsimInputError, match="no DATCOM executable found"):
        cached_tables(rocket, GRID, None, tmp_path / "rocket")
    with pytest.raises(GncsimInputError, match="does not exist"):
        cached_tables(rocket, GRID, tmp_path / "gone", tmp_path / "rocket")
    # the same program hits the cache; a rebuilt program (other bytes) runs again
    assert cached_tables(rocket, GRID, exe, tmp_path / "rocket").notes["datcom"]["cache"]["hit"] is True
    exe.write_text(exe.read_text() + "# rebuilt\n")
    assert cached_tables(rocket, GRID, exe, tmp_path / "rocket").notes["datcom"]["cache"]["hit"] is False
    assert calls.read_text() == "pdas\npdas\n"


def test_geometry_is_refused_before_the_program_is_looked_up(tmp_path, rocket, monkeypatch):
    import dataclasses

    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    three = dataclasses.replace(rocket, fin_sets=(dataclasses.replace(rocket.fin_sets[0], count=3),))
    with pytest.raises(GncsimInputError, match="not 3") as err:
        cached_tables(three, GRID, None, tmp_path)
    assert err.value.field == "fins[0].count"


def test_cache_file_names_are_ignored_by_git(tmp_path, rocket):
    import fnmatch

    from datcom_helpers import ROOT

    exe, _ = fake_datcom(tmp_path, "pdas")
    name = pathlib.Path(cached_tables(rocket, GRID, exe, tmp_path).notes["datcom"]["cache"]["file"]).name
    patterns = [ln.strip() for ln in (ROOT / ".gitignore").read_text().splitlines() if ln.strip()[:1] not in ("", "#")]
    assert any(fnmatch.fnmatch(name, p) for p in patterns), name
    assert any(fnmatch.fnmatch(name.replace(".json", ".tmp"), p) for p in patterns)


def test_no_executable_message_gives_the_build_recipe(tmp_path, monkeypatch):
    from gncsim.aero.datcom.runner import BUILD_RECIPE

    monkeypatch.delenv(ENV_VAR, raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(GncsimInputError) as err:
        find_executable()
    text = err.value.message
    assert BUILD_RECIPE == "gfortran -std=legacy -fno-automatic datcom.f -o datcom" and BUILD_RECIPE in text
    assert "-O2" in text and "rocket file cannot" in text and "--exe" in text and err.value.field is None


@pytest.mark.skipif(_real_datcom() is None, reason="no DATCOM executable installed (set GNCSIM_DATCOM)")
def test_real_datcom_run(tmp_path, rocket):
    """The real program on the test rocket, with a three-angle schedule that gncsim completes to four:
    DATCOM's α = 0 slope and the printed CP of rocket_4fin_st.out (six angles)."""
    from datcom_helpers import DATA

    grid = DatcomGrid(mach=(0.3, 2.0), altitude=(0.0,), alpha_deg=(0.0, 2.0, 4.0), xcg=0.9)
    t = cached_tables(rocket, grid, None, tmp_path, timeout=120)
    assert not t.notes["datcom"]["cache"]["hit"]
    assert t.cn_alpha(0.3) == pytest.approx(13.47, rel=0.01)
    assert t.cn_alpha(2.0) == pytest.approx(10.23, rel=0.01)
    ref = parse_output(DATA / "rocket" / "rocket_4fin_st.out")
    from gncsim.aero.datcom.convert import printed_cp

    for t_ref in ref.static_tables():
        if t_ref.condition.altitude == 0.0 and t_ref.condition.mach in (0.3, 2.0):
            assert t.cp(t_ref.condition.mach) == pytest.approx(printed_cp(t_ref), abs=0.005)


@pytest.mark.skipif(_real_datcom() is None, reason="no DATCOM executable installed (set GNCSIM_DATCOM)")
@pytest.mark.parametrize("stem", ["calisto_notail", "calisto_long_boattail"])
def test_real_datcom_on_the_rocket_files_gives_the_recorded_outputs(tmp_path, stem):
    """The decks gncsim writes for these rocket files give what the corrected decks gave (SOURCES.md)."""
    from datcom_helpers import CALISTO_RUNS, real_output_text

    from gncsim.build import build_geometry, build_mass, datcom_grid
    from gncsim.aero.datcom.convert import to_aero_tables
    from gncsim.config.loader import load_rocket_file

    loaded = load_rocket_file(CALISTO_RUNS[stem])
    geometry = build_geometry(loaded.config)
    t = cached_tables(geometry, datcom_grid(loaded, build_mass(loaded).dry_cg), None, tmp_path, timeout=300)
    ref = to_aero_tables(parse_output(real_output_text(stem)), geometry)
    for m in (0.3, 0.9, 1.5, 2.0):
        assert t.cn_alpha(m) == pytest.approx(ref.cn_alpha(m), rel=2e-3)
        assert t.cp(m) == pytest.approx(ref.cp(m), abs=2e-3)
