"""A package face whose public names are loaded on first use.

Importing a package then costs only its ``__init__``: the heavy modules
behind it (cvxpy, the mesh kernel, VTK) load when one of their names is
first asked for.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from geomtools.signals import import_held

__all__ = ["lazy_public"]


def lazy_public(package: str, public: Mapping[str, str]) -> tuple[list[str], Callable[[str], object]]:
    """``(__all__, __getattr__)`` for ``package`` whose names live in submodules.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    public : mapping of str to str
        Public name -> the submodule (relative to ``package``) defining it.

    Examples
    --------
    In ``gears/__init__.py``: ``__all__, __getattr__ = lazy_public(__name__, _PUBLIC)``.
    """
    names = dict(public)

    def __getattr__(name: str):
        if name in names:
            return getattr(import_held(f"{package}.{names[name]}"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return sorted(names), __getattr__
