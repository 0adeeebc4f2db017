"""Old keyword names of renamed arguments, kept working for one minor version.

:func:`renamed_keywords` wraps a function so that a call with an argument's old keyword
name still works and warns (``DeprecationWarning``) with the new name.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])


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
