"""Strict JSON from results: every non-finite value at any depth becomes null."""

from __future__ import annotations

import doctest
import json
import math
from pathlib import Path

import numpy as np
import pytest

import gncsim.jsonsafe
from gncsim.jsonsafe import dumps, json_safe

NON_FINITE = [math.nan, math.inf, -math.inf, np.float64("nan"), np.float32("inf"), np.float16("-inf"),
              np.longdouble("nan")]
FINITE_NUMPY = [(np.float64(1.5), 1.5), (np.float32(0.25), 0.25), (np.int8(-3), -3), (np.int64(2**40), 2**40),
                (np.uint16(7), 7), (np.bool_(True), True), (np.bool_(False), False)]


def _wrap(value, depth: int):
    """``value`` nested ``depth`` times in alternating dicts, lists and tuples."""
    for d in range(depth):
        value = ({"k": value}, [0, value], (value, "s"))[d % 3]
    return value


def _strict(obj) -> str:
    return json.dumps(obj, allow_nan=False)


@pytest.mark.parametrize("depth", [0, 1, 2, 3, 5, 8])
@pytest.mark.parametrize("value", NON_FINITE, ids=repr)
def test_non_finite_becomes_null_at_any_depth(value, depth):
    cleaned = json_safe(_wrap(value, depth))
    assert cleaned == json.loads(_strict(cleaned))  # strict JSON holds it unchanged
    assert json.loads(dumps(_wrap(value, depth))) == json.loads(_strict(json_safe(_wrap(None, depth))))


@pytest.mark.parametrize("depth", [0, 1, 4])
@pytest.mark.parametrize("value, expected", FINITE_NUMPY, ids=repr)
def test_numpy_scalars_become_python_with_the_same_value(value, expected, depth):
    cleaned = json_safe(_wrap(value, depth))
    assert cleaned == json_safe(_wrap(expected, depth))
    leaf = cleaned
    for d in range(depth):
        leaf = (lambda x: x["k"], lambda x: x[1], lambda x: x[0])[(depth - 1 - d) % 3](leaf)
    assert type(leaf) is type(expected)


@pytest.mark.parametrize("array, expected", [
    (np.array([1.0, np.nan, np.inf, -2.5]), [1.0, None, None, -2.5]),
    (np.array([[1, 2], [3, 4]], dtype=np.int32), [[1, 2], [3, 4]]),
    (np.array([[np.nan, 1.0], [2.0, -np.inf]], dtype=np.float32), [[None, 1.0], [2.0, None]]),
    (np.array(np.nan), None),
    (np.array(3.0), 3.0),
    (np.array([True, False]), [True, False]),
    (np.zeros((0, 3)), []),
])
def test_arrays_become_nested_lists(array, expected):
    assert json_safe(array) == expected
    assert json.loads(dumps({"a": [array]})) == {"a": [expected]}


def test_a_summary_like_structure_is_strict_json():
    summary = {
        "apogee_m": np.float64(3303.4), "n": np.int64(10), "status": "ok", "ok": np.bool_(True),
        "parachutes": [{"name": "drogue", "open_time_s": math.nan}, {"name": "main", "open_time_s": 159.6}],
        "landing_ellipses": ({"probability": 0.5, "semi_major": np.float32(np.inf)},),
        "grid": np.array([[1.0, np.nan]]), "directory": Path("mc/run"), np.int64(3): "numpy key",
    }
    out = json.loads(dumps(summary))
    assert out["parachutes"][0]["open_time_s"] is None and out["parachutes"][1]["open_time_s"] == 159.6
    assert out["landing_ellipses"] == [{"probability": 0.5, "semi_major": None}]
    assert out["grid"] == [[1.0, None]] and out["directory"] == "mc/run" and out["3"] == "numpy key"
    assert out["apogee_m"] == 3303.4 and out["n"] == 10 and out["ok"] is True


def test_input_is_not_modified():
    data = {"a": [math.nan, {"b": math.inf}]}
    json_safe(data)
    assert math.isnan(data["a"][0]) and data["a"][1]["b"] == math.inf


def test_unknown_objects_are_refused_not_stringified():
    with pytest.raises(TypeError):
        dumps({"x": object()})


def test_examples_in_docstrings():
    assert doctest.testmod(gncsim.jsonsafe).failed == 0


def test_flight_summary_is_clean_at_every_depth(calisto_model):
    """A flight cut before its parachutes open: their NaN times are null in the summary, not NaN."""
    from gncsim.build import build_plant
    from gncsim.flight.simulation import simulate

    summary = simulate(build_plant(calisto_model), log=False, t_end=5.0).summary()
    assert summary["parachutes"] and all(c["open_time_s"] is None and c["trigger_time_s"] is None
                                         for c in summary["parachutes"])
    assert summary["apogee_m"] is None
    _strict(summary)
