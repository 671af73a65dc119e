"""Writing a commented rocket file.

The writer emits block-style YAML with a comment beside any value that
carries one (:class:`Commented`), so that an imported rocket file says
where each number came from. Floats are written with the shortest repr
that reads back to the same binary value, always with a decimal point so
that every YAML reader takes them as floats.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

__all__ = ["Commented", "format_scalar", "dump_yaml"]


@dataclass(frozen=True)
class Commented:
    """A value with a comment written after it (or above it, for a mapping or list)."""

    value: object
    comment: str


def format_scalar(v) -> str:
    """One YAML scalar: floats round-trip exactly, strings are double-quoted (JSON escapes)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write a non-finite number {v!r} to a rocket file")
        r = repr(float(v))
        if "e" in r and "." not in r.split("e")[0]:
            a, b = r.split("e")
            r = f"{a}.0e{b}"
        return r
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if hasattr(v, "item"):  # numpy scalar
        return format_scalar(v.item())
    raise TypeError(f"cannot write {type(v).__name__} to a rocket file")


def _is_scalar(v) -> bool:
    return not isinstance(v, (dict, list, tuple, Commented))


def _unwrap(v):
    return (v.value, v.comment) if isinstance(v, Commented) else (v, "")


def _emit(obj, indent: int, out: list[str]) -> None:
    pad = " " * indent
    if isinstance(obj, dict):
        for key, raw in obj.items():
            value, comment = _unwrap(raw)
            if _is_scalar(value) or (isinstance(value, (list, tuple)) and all(_is_scalar(x) for x in value)):
                text = format_scalar(value) if _is_scalar(value) else "[" + ", ".join(format_scalar(x) for x in value) + "]"
                line = f"{pad}{key}: {text}"
                out.append(line + (f"  # {comment}" if comment else ""))
            else:
                if comment:
                    for c in comment.splitlines():
                        out.append(f"{pad}# {c}")
                out.append(f"{pad}{key}:")
                _emit(value, indent + 2, out)
    elif isinstance(obj, (list, tuple)):
        for raw in obj:
            item, comment = _unwrap(raw)
            if comment:
                for c in comment.splitlines():
                    out.append(f"{pad}# {c}")
            if isinstance(item, dict):
                sub: list[str] = []
                _emit(item, indent + 2, sub)
                first = sub[0][indent + 2:]
                out.append(f"{pad}- {first}")
                out.extend(sub[1:])
            else:
                out.append(f"{pad}- {format_scalar(item)}")
    else:
        raise TypeError(type(obj))


def dump_yaml(data: dict, header: list[str] | tuple[str, ...] = ()) -> str:
    """The rocket file text: ``header`` as comment lines, then ``data``."""
    out = [f"# {h}" if h else "#" for h in header]
    _emit(data, 0, out)
    return "\n".join(out) + "\n"
