"""Hostile drag curves (power on and off), by class, through ``gncsim validate``."""

from __future__ import annotations

import pytest

from hostile_cases import FILE_KINDS, SECRET, bad_file, calisto_data, refuse_validate


@pytest.mark.parametrize("key", ["power_off", "power_on"])
@pytest.mark.parametrize("kind", FILE_KINDS)
def test_drag_path_that_is_not_a_drag_curve(tmp_path, kind, key):
    bad = bad_file(kind, tmp_path, ".csv")
    data = calisto_data()
    data["aero"]["drag_curve"][key] = str(bad)
    refuse_validate(tmp_path, data, kind, bad, ("aero", "drag_curve", key))


# name: (rows after the header line "mach,cd", row of the error (1 = first row), word of the message)
CONTENT = {
    "nan mach": (["0.1,0.5", "nan,0.5", "0.5,0.5"], 2, "finite"),
    "nan cd": (["0.1,0.5", "0.3,nan"], 2, "finite"),
    "inf cd": (["0.1,0.5", "0.3,inf"], 2, "finite"),
    "negative cd": (["0.1,0.5", "0.3,-0.1"], 2, "Cd must be within"),
    "absurd cd": (["0.1,0.5", "0.3,1e308"], 2, "Cd must be within"),
    "negative mach": (["-0.1,0.5", "0.3,0.5"], 1, "Mach must be within"),
    "absurd mach": (["0.1,0.5", "1e308,0.5"], 2, "Mach must be within"),
    "mach backwards": (["0.1,0.5", "0.3,0.5", "0.2,0.5"], 3, "Mach must increase"),
    "mach repeated": (["0.1,0.5", "0.3,0.5", "0.3,0.6"], 3, "Mach must increase"),
    "text in a row": (["0.1,0.5", f"0.3,{SECRET}"], 2, "not a number"),
    "one column": (["0.1,0.5", "0.3"], 2, "columns"),
    "no rows": ([], None, "no rows"),
}


@pytest.mark.parametrize("name", list(CONTENT))
def test_bad_drag_curve_content(tmp_path, name):
    rows, row, word = CONTENT[name]
    path = tmp_path / "cd.csv"
    path.write_text("mach,cd\n" + "".join(r + "\n" for r in rows))
    data = calisto_data()
    data["aero"]["drag_curve"]["power_off"] = str(path)
    msg = refuse_validate(tmp_path, data, None, path, ("aero", "drag_curve", "power_off"), 1 + row if row else None)
    assert word in msg, msg


def test_a_password_file_named_as_drag_curve_is_not_quoted(tmp_path):
    data = calisto_data()
    data["aero"]["drag_curve"]["power_off"] = "/etc/passwd"
    out = refuse_validate(tmp_path, data, None, __import__("pathlib").Path("/etc/passwd"),
                          ("aero", "drag_curve", "power_off"))
    assert "root" not in out and "/bin/" not in out
