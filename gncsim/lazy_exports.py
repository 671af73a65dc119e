"""Package names imported from their modules on first use (PEP 562), so that importing one module of a
package does not load the others."""

from __future__ import annotations

from importlib import import_module

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str], namespace: dict):
    """``__getattr__`` and ``__dir__`` for ``package``, whose public name → module map is ``exports``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : dict
        Public name → the submodule (relative name) that defines it.
    namespace : dict
        The package's ``globals()``; a name is cached there once imported.

    Returns
    -------
    tuple
        ``(__getattr__, __dir__)`` to assign in the package.
    """

    def __getattr__(name):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(f"{package}.{module}"), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__
