"""Rocket-file paths: ``fins[0].span`` ↔ ``('fins', 0, 'span')``, and what the schema says of a path.

A path names one field of a rocket file: keys separated by dots, list
indices in brackets. :func:`parse_path` reads one (its inverse is
:func:`gncsim.config.loader.format_path`); :func:`field_type` looks the
path up in the schema (:class:`~gncsim.config.schema.RocketFile`) and gives
the field's type and the interval its constraints allow; :func:`value_at`,
:func:`set_value_at` read and write fields
of a validated file or of its ``model_dump()``.
"""

from __future__ import annotations

import math
import re
import types
import typing
from typing import Any

import annotated_types
from pydantic import BaseModel

from ..interval import Interval
from .loader import format_path
from .schema import RocketFile

__all__ = ["parse_path", "format_path", "field_type", "value_at", "set_value_at"]

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


def parse_path(text: str) -> tuple | None:
    """Read a rocket-file path.

    Parameters
    ----------
    text : str
        E.g. ``'fins[0].span'``.

    Returns
    -------
    tuple or None
        ``('fins', 0, 'span')``; None if ``text`` is not a path.

    Examples
    --------
    >>> parse_path("mass.wet.inertia[1]")
    ('mass', 'wet', 'inertia', 1)
    """
    parts: list[Any] = []
    for seg in text.split("."):
        if not seg:
            return None
        k = 0
        for m in _TOKEN.finditer(seg):
            if m.start() != k:
                return None
            parts.append(m.group(1) if m.group(1) else int(m.group(2)))
            k = m.end()
        if k != len(seg):
            return None
    return tuple(parts) if parts else None


def _unwrap(annotation):
    """Strip Optional/Union/Annotated around a type; return (type, metadata list)."""
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        args = typing.get_args(annotation)
        t, meta = _unwrap(args[0])
        for a in args[1:]:
            meta = meta + list(getattr(a, "metadata", None) or [a])
        return t, meta
    if origin in (typing.Union, types.UnionType):
        cands = [_unwrap(a) for a in typing.get_args(annotation) if a is not type(None)]
        for t, meta in cands:
            if isinstance(t, type) and issubclass(t, BaseModel):
                return t, meta
        return cands[0]
    return annotation, []


def _interval_from(meta) -> Interval:
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    for m in meta:
        if isinstance(m, annotated_types.Gt):
            lo, lo_open = float(m.gt), True
        elif isinstance(m, annotated_types.Ge):
            lo, lo_open = float(m.ge), False
        elif isinstance(m, annotated_types.Lt):
            hi, hi_open = float(m.lt), True
        elif isinstance(m, annotated_types.Le):
            hi, hi_open = float(m.le), False
    return Interval(lo, hi, lo_open, hi_open)


def field_type(path: tuple, root: type[BaseModel] = RocketFile) -> tuple[Any, Interval] | None:
    """The leaf type of a path and the interval its schema constraints allow.

    Parameters
    ----------
    path : tuple
        A parsed path (:func:`parse_path`).
    root : pydantic model class
        The schema the path starts from.

    Returns
    -------
    tuple or None
        ``(type, Interval)``; None if the schema has no such field. An index into a list field gives the
        list's item type (``mass.wet.inertia[1]`` is a float).
    """
    model: Any = root
    meta: list = []
    leaf: Any = None
    k = 0
    while k < len(path):
        key = path[k]
        if not (isinstance(model, type) and issubclass(model, BaseModel)) or not isinstance(key, str):
            return None
        info = model.model_fields.get(key)
        if info is None:
            return None
        leaf, meta = _unwrap(info.annotation)
        meta = list(info.metadata) + meta
        k += 1
        # list indices
        while k < len(path) and isinstance(path[k], int):
            if typing.get_origin(leaf) is not list:
                return None
            leaf, meta = _unwrap(typing.get_args(leaf)[0])
            k += 1
        if typing.get_origin(leaf) is list and k == len(path):
            return None
        model = leaf
    # `inertia: list[float] | list[list[float]]`: an index into it is a float
    return leaf, _interval_from(meta)


def value_at(data: Any, path: tuple) -> Any:
    """The value at ``path`` of a validated file or of a plain dict/list tree.

    Raises
    ------
    KeyError
        If the path does not exist in ``data``.
    """
    for key in path:
        if isinstance(key, int):
            if not isinstance(data, (list, tuple)) or key >= len(data):
                raise KeyError(key)
            data = data[key]
        else:
            if isinstance(data, BaseModel):
                data = getattr(data, key)
            elif isinstance(data, dict):
                data = data[key]
            else:
                raise KeyError(key)
    return data


def set_value_at(data: dict, path: tuple, value: Any) -> None:
    """Set the field at ``path`` of a dict/list tree (a ``model_dump()``) in place."""
    for key in path[:-1]:
        data = data[key]
    data[path[-1]] = value


