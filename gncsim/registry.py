"""Registries: interchangeable components chosen by name.

Every kind of interchangeable component (aerodynamic source, atmosphere
model, sampler, sensor, navigation filter, controller, actuator) has one
:class:`Registry`: a map from a name to a constructor with one signature,
documented on the registry. Adding a type is one new module plus one
registration::

    from gncsim.gnc.registry import SENSORS

    @SENSORS.register("sun_sensor")
    class SunSensor(Block):
        ...

A user's own component is reached by its Python path, ``"package.module:Name"``:
the module is imported from ``sys.path`` (an installed package or the working
directory), never from a file path, and the object is checked against the
registry's interface before it is used.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable, Iterator
from typing import Any

__all__ = ["Registry", "RegistryError", "is_python_path"]

_PYTHON_PATH = re.compile(r"^[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*(\.[A-Za-z_]\w*)*$")


class RegistryError(LookupError):
    """A name that is not registered, a Python path that cannot be imported, or an object without the interface."""


def is_python_path(name: str) -> bool:
    """Whether ``name`` has the form ``package.module:Name`` (a user component).

    Examples
    --------
    >>> is_python_path("myteam.flight:RollController")
    True
    >>> is_python_path("estimator")
    False
    """
    return bool(_PYTHON_PATH.match(name))


class Registry:
    """Name → constructor map for one kind of component.

    Parameters
    ----------
    kind : str
        What the entries are, in words (``"aerodynamic source"``), for messages.
    signature : str
        The one call signature every constructor has, for documentation.
    required : tuple of str
        Attributes an entry must have (checked on registration and on a
        Python path), e.g. ``("step", "rate_hz")``. Empty: any callable.

    Examples
    --------
    >>> SOURCES = Registry("greeting", "(name: str) -> str")
    >>> @SOURCES.register("hello")
    ... def hello(name):
    ...     return "hello " + name
    >>> SOURCES.create("hello", "rocket")
    'hello rocket'
    >>> SOURCES.names()
    ('hello',)
    """

    def __init__(self, kind: str, signature: str, required: tuple[str, ...] = ()):
        self.kind = kind
        self.signature = signature
        self.required = tuple(required)
        self._entries: dict[str, Callable[..., Any]] = {}

    def register(self, name: str, constructor: Callable[..., Any] | None = None, *, replace: bool = False):
        """Register ``constructor`` under ``name`` (usable as a decorator).

        Parameters
        ----------
        name : str
            The name users write (letters, digits and underscores).
        constructor : callable, optional
            The constructor; omitted when used as ``@registry.register(name)``.
        replace : bool
            Allow replacing an existing entry (default: refuse).

        Returns
        -------
        callable
            ``constructor`` (or the decorator).
        """
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            raise ValueError(f"{self.kind} name {name!r} must be letters, digits and underscores")

        def add(obj):
            if name in self._entries and not replace and self._entries[name] is not obj:
                raise ValueError(f"{self.kind} {name!r} is already registered")
            self._check(obj, name)
            self._entries[name] = obj
            return obj

        return add if constructor is None else add(constructor)

    def _check(self, obj, label: str) -> None:
        if not callable(obj):
            raise RegistryError(f"{self.kind} {label!r} is not callable")
        missing = [a for a in self.required if not hasattr(obj, a)]
        if missing:
            raise RegistryError(f"{self.kind} {label!r} lacks {', '.join(missing)} (the interface is "
                                f"{', '.join(self.required)}; see the {self.kind} documentation)")

    def unregister(self, name: str) -> None:
        """Remove ``name`` (no error if it is not registered)."""
        self._entries.pop(name, None)

    def names(self) -> tuple[str, ...]:
        """Registered names, in registration order."""
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def get(self, name: str) -> Callable[..., Any]:
        """The constructor for ``name``: a registered name or a Python path ``package.module:Name``.

        Raises
        ------
        RegistryError
            If the name is not registered, the path cannot be imported, or the
            object lacks the interface.
        """
        if name in self._entries:
            return self._entries[name]
        if is_python_path(name):
            return self._import(name)
        known = ", ".join(self._entries) or "none"
        raise RegistryError(f"unknown {self.kind} {name!r}: choose one of {known}, "
                            f"or give a Python path such as 'package.module:Name'")

    def create(self, name: str, *args, **kwargs):
        """Call the constructor of ``name`` with ``args`` and ``kwargs`` (the registry's signature)."""
        return self.get(name)(*args, **kwargs)

    def _import(self, path: str):
        module_name, attr = path.split(":", 1)
        try:
            module = importlib.import_module(module_name)
        except ImportError as exc:
            raise RegistryError(f"{self.kind} {path!r}: cannot import module {module_name!r} ({exc})") from None
        except Exception as exc:  # the user's module raised while importing
            raise RegistryError(f"{self.kind} {path!r}: importing {module_name!r} failed: "
                                f"{type(exc).__name__}: {exc}") from None
        obj: Any = module
        for part in attr.split("."):
            if not hasattr(obj, part):
                raise RegistryError(f"{self.kind} {path!r}: module {module_name!r} has no {attr!r}")
            obj = getattr(obj, part)
        self._check(obj, path)
        return obj
