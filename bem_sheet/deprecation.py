"""Public import paths that moved, kept working for one minor version.

A package whose names moved to another layer (for example ``bem_sheet.vawt.load_vawt_case``,
now :func:`bem_sheet.inputs.vawt_case.load_vawt_case`) sets its module ``__getattr__`` to
:func:`moved_names`: the old path still resolves, with a ``DeprecationWarning`` naming the
new one. The target module is imported only when the old name is asked for, so the layer
that keeps the old path does not depend on the layer the name moved to (docs/architecture.md).
"""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any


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
