"""The commented YAML writer: every number reads back bit for bit, comments never change the data."""

from __future__ import annotations

import math
import random

import pytest
import yaml

from gncsim.openrocket.yaml_writer import Commented, dump_yaml, format_scalar


@pytest.mark.parametrize("seed", range(5))
def test_floats_read_back_exactly(seed):
    rng = random.Random(seed)
    values = [rng.uniform(-1, 1) * 10 ** rng.randint(-12, 12) for _ in range(200)] + [1e-5, 1e20, 0.1, 3.0, -0.0]
    for v in values:
        back = yaml.safe_load(format_scalar(v))
        assert isinstance(back, float) and back == v


@pytest.mark.parametrize("text", ["plain", "with: colon", "quote \" and # hash", "ünïcode ° ²", "yes", "1.5", ""])
def test_strings_stay_strings(text):
    assert yaml.safe_load(format_scalar(text)) == text


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
def test_non_finite_numbers_are_refused(bad):
    with pytest.raises(ValueError):
        format_scalar(bad)


def test_comments_do_not_change_the_data():
    data = {"a": Commented(1.5, "note # with hash"), "b": Commented({"c": [1.0, 2.0], "d": "x"}, "block\ncomment"),
            "e": [Commented({"f": 1, "g": {"h": 2.5}}, "item"), {"f": 2}], "i": [], "j": True}
    text = dump_yaml(data, ["header", ""])
    assert yaml.safe_load(text) == {"a": 1.5, "b": {"c": [1.0, 2.0], "d": "x"}, "e": [{"f": 1, "g": {"h": 2.5}}, {"f": 2}],
                                    "i": [], "j": True}
    assert text.startswith("# header\n#\n")
