"""Checks of single values of a case: a number in a range, a whole number, a flag, one of
a list of switch values, a text. Each returns the value as the model stores it, or raises
:class:`~bem_sheet.errors.InputError` naming the source, the key, the value and what is
allowed. Every reader of the input layer and :meth:`bem_sheet.model.case.Case.with_overrides`
use them (one message for one mistake, whatever it came from).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import InputError, format_range


def number(v: Any, src: Any, key: str, *, low: float | None = None, high: float | None = None,
            low_open: bool = False, high_open: bool = False) -> float:
    """``v`` as a float when it is a finite number within [low, high] (either end open
    with ``low_open``/``high_open``; None: no bound); ``src`` and ``key`` name it."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise InputError(f"must be {format_range(low, high, low_open=low_open, high_open=high_open)}",
                         source=src, key=key, value=v)
    x = float(v)
    ok = math.isfinite(x)
    if ok and low is not None:
        ok = x > low if low_open else x >= low
    if ok and high is not None:
        ok = x < high if high_open else x <= high
    if not ok:
        raise InputError(f"must be {format_range(low, high, low_open=low_open, high_open=high_open)}",
                         source=src, key=key, value=v)
    return x


def integer(v: Any, src: Any, key: str, *, low: int, high: int) -> int:
    """``v`` as an int when it is a whole number (not a bool) in [low, high]."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not (low <= v <= high):
        raise InputError(f"must be a whole number in [{low}, {high}]", source=src, key=key, value=v)
    return int(v)


def boolean(v: Any, src: str, key: str) -> bool:
    """``v`` when it is true or false."""
    if not isinstance(v, (bool, np.bool_)):
        raise InputError("must be true or false", source=src, key=key, value=v)
    return bool(v)


def choice(v: Any, src: str, key: str, allowed: tuple[str, ...]) -> str:
    """``v`` when it is one of ``allowed`` (a model's switch values)."""
    if v not in allowed:
        raise InputError(f"must be one of: {', '.join(allowed)}", source=src, key=key, value=v)
    return str(v)


def text(v: Any, src: str, key: str) -> str:
    """A text string (e.g. a title)."""
    if not isinstance(v, str):
        raise InputError("must be a text string", source=src, key=key, value=v)
    return v


__all__ = ["boolean", "choice", "integer", "number", "text"]
