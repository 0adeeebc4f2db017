"""Public import paths and keyword arguments that moved or were renamed, kept working for
one minor version.

A package whose names moved to another layer (for example ``bem_sheet.vawt.load_vawt_case``,
now :func:`bem_sheet.inputs.vawt_case.load_vawt_case`) sets its module ``__getattr__`` to
:func:`moved_names`: the old path still resolves, with a ``DeprecationWarning`` naming the
new one. The target module is imported only when the old name is asked for, so the layer
that keeps the old path does not depend on the layer the name moved to (docs/architecture.md).

:func:`renamed_keywords` wraps a function so that a call with an argument's old keyword
name still works and warns (``DeprecationWarning``) with the new name. It lives in the base
layer (it was ``bem_sheet.hawt.renamed``) so that every layer may use it: the physics, the
input layer's checks (``inputs.design_args``) and the facade.
"""

from __future__ import annotations

import functools
import importlib
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])


def moved_names(module: str, moves: dict[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` for names that moved.

    Parameters
    ----------
    module : str
        The module keeping the old path (its ``__name__``).
    moves : dict of str to str
        Old name -> ``"new.module:name"``.

    Returns
    -------
    callable
        ``__getattr__(name)``: the moved object, after a ``DeprecationWarning``; an
        ``AttributeError`` for any other name.
    """

    def getattr_(name: str) -> Any:
        if name not in moves:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        target, _, new_name = moves[name].partition(":")
        warnings.warn(f"{module}.{name} moved to {target}.{new_name}; the old path goes in "
                      f"the next minor version", DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(target), new_name)

    return getattr_


def renamed_keywords(**old_to_new: str) -> Callable[[F], F]:
    """A decorator: each keyword ``old`` of ``old_to_new`` is passed on as ``new``, with a
    ``DeprecationWarning``; giving both is a ``TypeError``.

    Parameters
    ----------
    **old_to_new : str
        The old keyword name mapped to the new one, e.g. ``optimal="optimal_tsr"``.
    """

    def decorate(func: F) -> F:
        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for old, new in old_to_new.items():
                if old in kwargs:
                    if new in kwargs:
                        raise TypeError(f"{func.__name__}() got both {old!r} (the old name) "
                                        f"and {new!r}")
                    warnings.warn(f"{func.__name__}(): the argument {old!r} is now {new!r}; "
                                  f"the old name goes in the next minor version",
                                  DeprecationWarning, stacklevel=2)
                    kwargs[new] = kwargs.pop(old)
            return func(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate
