"""Hostile thrust curves (.eng and CSV), by class, through ``gncsim validate``."""

from __future__ import annotations

import pytest

from hostile_cases import FILE_KINDS, bad_file, calisto_data, refuse_validate

FIELD = ("motor", "file")


@pytest.mark.parametrize("suffix", [".eng", ".csv"])
@pytest.mark.parametrize("kind", FILE_KINDS)
def test_motor_path_that_is_not_a_thrust_curve(tmp_path, kind, suffix):
    bad = bad_file(kind, tmp_path, suffix)
    data = calisto_data()
    data["motor"]["file"] = str(bad)
    refuse_validate(tmp_path, data, kind, bad, FIELD)


HEADER = "; a hand-made motor\nM1 75 757 0 2.9 5.3 CTI\n"
# name: (rows after the header, line of the error counted from the first row, word of the message)
CONTENT = {
    "nan thrust": (["0 0", "0.5 nan", "1 0"], 2, "finite"),
    "inf thrust": (["0 0", "0.5 inf", "1 0"], 2, "finite"),
    "negative thrust": (["0 0", "0.5 -10", "1 0"], 2, "non-negative"),
    "absurd thrust": (["0 0", "0.5 1e308", "1 0"], 2, "at most"),
    "time backwards": (["0 0", "0.5 100", "0.4 100", "1 0"], 3, "does not increase"),
    "time repeated": (["0 0", "0.5 100", "0.5 90", "1 0"], 3, "does not increase"),
    "nan time": (["0 0", "nan 100", "1 0"], 2, "finite"),
    "negative time": (["-1 0", "0.5 100", "1 0"], 1, "non-negative"),
    "absurd time": (["0 0", "0.5 100", "1e308 0"], 3, "at most"),
    "text in a row": (["0 0", "0.5 100", "1 zero", "2 0"], 3, "number"),
    "one column": (["0 0", "0.5", "1 0"], 2, "numbers|columns"),
    "one point": (["0.5 100"], None, "two points"),
    "no impulse": (["0 0", "1 0"], None, "zero total impulse"),
    "no rows": ([], None, None),
}


def _file(tmp_path, name, suffix):
    rows, _, _ = CONTENT[name]
    path = tmp_path / f"motor{suffix}"
    if suffix == ".eng":
        path.write_text(HEADER + "".join(r + "\n" for r in rows))
        first = 3
    else:
        path.write_text("# time, thrust\ntime,thrust\n" + "".join(r.replace(" ", ",") + "\n" for r in rows))
        first = 3
    return path, first


@pytest.mark.parametrize("suffix", [".eng", ".csv"])
@pytest.mark.parametrize("name", list(CONTENT))
def test_bad_thrust_curve_content(tmp_path, name, suffix):
    path, first = _file(tmp_path, name, suffix)
    _, row, word = CONTENT[name]
    data = calisto_data()
    data["motor"]["file"] = str(path)
    msg = refuse_validate(tmp_path, data, None, path, FIELD, first + row - 1 if row else None)
    if word:
        assert any(w in msg for w in word.split("|")), msg
    assert "zero'" not in msg and "nan'" not in msg  # the file's text is not quoted
