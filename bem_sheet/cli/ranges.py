"""START:STOP:STEP ranges and the caps that bound the work of a command before it starts."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..errors import InputError

#: Most points one START:STOP:STEP range may give (--tsr, --wind-speed, --pitch, --wind, --x).
MAX_RANGE_POINTS = 10_000
#: Most operating points of one sweep or Cp surface (TSRs or wind speeds x pitch angles).
MAX_GRID_POINTS = 200_000
#: Most rows (curve points, operating points, streamtube discs) of one JSON or table output:
#: at about 30 bytes a value and at most 16 columns, under 25 MB of text and 0.5 GB of memory
#: while it is formatted (CSV is bounded by the caps on points and discs alone).
MAX_OUTPUT_ROWS = 50_000
#: Sweeps and power curves of at least this many element solves show a progress bar.
PROGRESS_MIN_POINTS = 2000



def _bounds_text(low: float | None, high: float | None, low_open: bool) -> str:
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low:g}, {high:g}]"
    if low is not None:
        return f"{'>' if low_open else '>='} {low:g}"
    return f"<= {high:g}"


def parse_range(text: str, name: str, *, low: float | None = None, high: float | None = None,
                low_open: bool = False, what: str = "values", unit: str = "") -> np.ndarray:
    """The values of a START:STOP:STEP range (STOP included when on the grid), or of a single
    number, as a flag gives them.

    Parameters
    ----------
    text
        ``"START:STOP:STEP"`` or ``"NUMBER"``, in the flag's unit.
    name
        The flag (``"--tsr"``), named in every error.
    low, high
        Bounds of every value, in the flag's unit (``low_open``: ``low`` itself excluded).
    what, unit
        How an error names the values (``"wind speeds"``, ``"m/s"``).

    Returns
    -------
    numpy.ndarray
        The grid as written (:func:`grid_as_written`), or the one number.

    Raises
    ------
    InputError
        Not numbers, STEP <= 0 or STOP < START, a value out of bounds, or more than
        :data:`MAX_RANGE_POINTS` points (refused before any work, naming the flag, the count
        and the cap).
    """
    parts = text.split(":")
    try:
        nums = [float(p) for p in parts]
    except ValueError:
        raise InputError("expected START:STOP:STEP or a number", key=name, value=text) from None
    if len(nums) not in (1, 3):
        raise InputError("expected START:STOP:STEP", key=name, value=text)
    if len(nums) == 3 and (not all(math.isfinite(v) for v in nums) or nums[2] <= 0
                           or nums[1] < nums[0]):
        raise InputError("need finite numbers, STEP > 0 and STOP >= START", key=name, value=text)
    if not all(math.isfinite(v) for v in nums):
        raise InputError("need a finite number", key=name, value=text)
    span = 0.0
    if len(nums) == 3:  # the count first: a huge range is refused as such
        start, stop, step = nums
        with np.errstate(over="ignore", invalid="ignore"):
            span = (stop - start) / step  # may overflow to inf for a huge range or a tiny step
        if not np.isfinite(span) or span + 1 > MAX_RANGE_POINTS:
            count = f"{math.floor(span + 1e-9) + 1:,}" if np.isfinite(span) else "more than 1e308"
            raise InputError(f"too many points: the range gives {count}; at most "
                             f"{MAX_RANGE_POINTS:,} per range", key=name, value=text)
    for v in (nums if len(nums) == 1 else nums[:2]):
        below = low is not None and (v < low or (low_open and v == low))
        if below or (high is not None and v > high):
            u = f" {unit}" if unit else ""
            raise InputError(f"{what} must be {_bounds_text(low, high, low_open)}{u} "
                             f"({v:g} is not)", key=name, value=text)
    if len(nums) == 1:
        return np.array(nums)
    count = int(np.floor(span + 1e-9)) + 1
    # the grid as the user wrote it: START + i STEP rounded to the digits of the inputs, so
    # 4:8:2 gives 4.0, 6.0, 8.0 (not 7.999999999999998)
    return grid_as_written(start, step, count)


def check_grid(points: int, flags: str) -> None:
    """Refuse a sweep or surface of more than :data:`MAX_GRID_POINTS` operating points."""
    if points > MAX_GRID_POINTS:
        raise InputError(f"too many operating points: {points:,}; at most {MAX_GRID_POINTS:,}",
                         key=flags, show_value=False)


def check_rows(args: argparse.Namespace, rows: int, what: str) -> None:
    """Refuse, before the work, a JSON or table output of more than :data:`MAX_OUTPUT_ROWS`
    rows."""
    fmt = getattr(args, "format", None) or "table"
    if fmt in ("json", "table") and rows > MAX_OUTPUT_ROWS:
        raise InputError(f"{'JSON' if fmt == 'json' else 'a table'} of {rows:,} rows ({what}); "
                         f"at most {MAX_OUTPUT_ROWS:,} rows: use fewer points or --format csv",
                         key=f"--format {fmt}", show_value=False)


def grid_as_written(start: float, step: float, count: int) -> np.ndarray:
    """START + i STEP, i = 0..count-1, each rounded to 12 significant digits of the grid's
    scale, so that decimal inputs give the decimal values the user typed."""
    x = start + step * np.arange(count)
    scale = max(abs(start), abs(start + step * (count - 1)), abs(step))
    if scale == 0:
        return x
    digits = 12 - int(np.floor(np.log10(scale)))
    return np.round(x, digits) if 0 <= digits <= 300 else x


