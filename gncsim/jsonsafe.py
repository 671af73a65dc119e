"""Strict JSON from results: NaN and infinities become ``null``, numpy values plain Python.

Summaries hold NaN for what did not happen (no parachute, a flight that stopped
before apogee) and numpy scalars or arrays from the statistics. ``json.dumps``
would write NaN as the bare word ``NaN``, which is not JSON and which many
readers refuse. :func:`json_safe` converts a result, at any depth, into plain
data that strict JSON can hold; :func:`dumps` serialises it and refuses
(``allow_nan=False``) anything that slipped through.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["json_safe", "dumps"]


def json_safe(obj: Any) -> Any:
    """A copy of ``obj`` that strict JSON can hold.

    Parameters
    ----------
    obj : object
        Nested dicts, lists and tuples of numbers, strings, booleans, ``None``,
        numpy scalars and arrays, paths and dates.

    Returns
    -------
    object
        The same structure with: every non-finite float (NaN, +inf, -inf, Python
        or numpy) replaced by ``None``; numpy floats, integers and booleans
        turned into ``float``, ``int`` and ``bool``; numpy arrays and tuples into
        (nested) lists; paths into strings; dates and times into ISO 8601
        strings. Dict keys that are numpy scalars become Python scalars. Any
        other object is returned unchanged (``json.dumps`` decides).

    Examples
    --------
    >>> import numpy as np
    >>> json_safe({"apogee_m": np.float64(3303.4), "chutes": [{"open_time_s": float("nan")}],
    ...            "grid": np.array([1.0, np.inf])})
    {'apogee_m': 3303.4, 'chutes': [{'open_time_s': None}], 'grid': [1.0, None]}
    """
    if isinstance(obj, dict):
        return {_key(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [json_safe(v) for v in obj.tolist()] if obj.ndim else json_safe(obj.item())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, PurePath):
        return str(obj)
    if isinstance(obj, (_dt.datetime, _dt.date, _dt.time)):
        return obj.isoformat()
    return obj


def _key(k: Any) -> Any:
    return k.item() if isinstance(k, np.generic) else k


def dumps(obj: Any, **kwargs: Any) -> str:
    """Serialise ``obj`` as strict JSON after :func:`json_safe`.

    Parameters
    ----------
    obj : object
        See :func:`json_safe`.
    **kwargs
        Passed to :func:`json.dumps` (``indent``, ``sort_keys`` ...).

    Returns
    -------
    str
        The JSON text; it never contains ``NaN`` or ``Infinity``.

    Examples
    --------
    >>> dumps({"landing_time_s": float("inf"), "n": np.int64(3)})
    '{"landing_time_s": null, "n": 3}'
    """
    return json.dumps(json_safe(obj), allow_nan=False, **kwargs)
