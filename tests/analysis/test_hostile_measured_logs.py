"""Hostile measured flight logs and column mappings, by class, through ``gncsim compare``."""

from __future__ import annotations

import pytest

from hostile_cases import CALISTO, FILE_KINDS, SECRET, assert_refused, bad_file, invoke, snapshot


def _compare(tmp_path, log, *options):
    work = tmp_path / "work"
    work.mkdir(exist_ok=True)
    before = snapshot(work)
    out = invoke(["compare", CALISTO, "--log", log, *options, "--out", work / "out"], cwd=work)
    return out, before, work


@pytest.mark.parametrize("kind", FILE_KINDS)
def test_log_path_that_is_not_a_log(tmp_path, kind):
    bad = bad_file(kind, tmp_path, ".csv")
    out, before, work = _compare(tmp_path, bad, "--columns", "time=t,altitude=h")
    assert_refused(out, bad, before=before, folder=work)


GOOD = ["0,0", "0.1,1", "0.2,3", "0.3,6"]
# name: (rows after the header "t,h", row of the error (1 = first row), word of the message)
LOGS = {
    "nan altitude": (["0,0", "0.1,nan", "0.2,3"], 2, "finite"),
    "inf time": (["0,0", "inf,1", "0.2,3"], 2, "finite"),
    "time backwards": (["0,0", "0.2,1", "0.1,3", "0.3,6"], 3, "does not increase"),
    "time repeated": (["0,0", "0.1,1", "0.1,3", "0.3,6"], 3, "does not increase"),
    "text in a row": (["0,0", f"0.1,{SECRET}", "0.2,3"], 2, "not a number"),
    "empty cell": (["0,0", "0.1,", "0.2,3"], 2, "empty"),
    "one row": (["0,0"], None, "fewer than two"),
    "no rows": ([], None, "no data rows"),
}


@pytest.mark.parametrize("name", list(LOGS))
def test_bad_log_content(tmp_path, name):
    rows, row, word = LOGS[name]
    log = tmp_path / "log.csv"
    log.write_text("t,h\n" + "".join(r + "\n" for r in rows))
    out, before, work = _compare(tmp_path, log, "--columns", "time=t,altitude=h,vertical_speed=derive")
    msg = assert_refused(out, log, 1 + row if row else None, before=before, folder=work)
    assert word in msg, msg


@pytest.mark.parametrize("kind", ["empty", "binary", "not utf-8", "another file", "huge"])
@pytest.mark.parametrize("suffix", [".yaml", ".txt"])
def test_column_mapping_file_that_is_not_a_mapping(tmp_path, kind, suffix):
    log = tmp_path / "log.csv"
    log.write_text("t,h\n" + "".join(r + "\n" for r in GOOD))
    mapping = bad_file(kind, tmp_path, suffix, 1 << 20)
    out, before, work = _compare(tmp_path, log, "--columns", mapping)
    assert_refused(out, mapping, before=before, folder=work)


def test_yaml_mapping_bomb_is_refused(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("t,h\n" + "".join(r + "\n" for r in GOOD))
    mapping = tmp_path / "map.yaml"
    mapping.write_text("".join(f"l{k}: &l{k} [" + ", ".join([f"*l{k - 1}" if k else "x"] * 10) + "]\n"
                               for k in range(10)) + "time: t\n")
    out, before, work = _compare(tmp_path, log, "--columns", mapping)
    assert "limit" in assert_refused(out, mapping, before=before, folder=work)
