"""A table's lookup, the steps the airfoil tables (:mod:`.airfoil`: a polar in alpha) and the
VAWT's Reynolds-number tables (:mod:`.reynolds_polars`: alpha and ln Re) share, each written
once as a function on numpy arrays with its spreadsheet formula beside it (``formula``: the
cells' references, Excel text, -> the cell's formula; ``equation``: docs/theory.md section 2),
as :mod:`bem_sheet.hawt.element`'s equations are; :data:`TABLE_LOOKUP_EQUATIONS` lists them:

- :func:`wrap_deg`, an angle wrapped to [-180, 180) (a full-circle table);
- :func:`clamp_to_table`, a value held to a table's first and last entries;
- :func:`bracket_index`, the lower neighbour in an ascending grid (the sheet's MIN(MATCH(...)));
- :func:`interpolation_weight`, the fraction between the two neighbours.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..equations import equation_registry

#: The table lookup's equations by name (each a function with ``formula`` and ``equation``).
TABLE_LOOKUP_EQUATIONS: dict[str, Callable[..., Any]] = {}
_equation = equation_registry(TABLE_LOOKUP_EQUATIONS)

#: Where docs/theory.md describes the lookup (the polar's, section 2; the VAWT's, section 8).
_SECTION = "section 2, the table lookup (section 8's too)"


@_equation(lambda x: f"MOD({x}+180,360)-180", _SECTION)
def wrap_deg(alpha_deg: np.ndarray) -> np.ndarray:
    """Wrap angles to [-180, 180) deg, as the workbook's MOD(alpha + 180, 360) - 180."""
    return alpha_deg - 360.0 * np.floor((alpha_deg + 180.0) / 360.0)


@_equation(lambda x, lo, hi: f"MAX({lo},MIN({hi},{x}))", _SECTION)
def clamp_to_table(x: Any, lo: Any, hi: Any) -> Any:
    """``x`` clamped to a table's range [lo, hi], in the table's units: an angle (deg) to a
    table that is not a full circle, ln Re (-) to the Reynolds blocks (outside them the
    nearest block, flagged ``outside``).

    Parameters
    ----------
    x : array_like
        The value looked up.
    lo, hi : float
        The table's first and last entries.

    Returns
    -------
    ndarray
        min(max(x, lo), hi); ``formula(x, lo, hi)`` is ``MAX(lo,MIN(hi,x))``.
    """
    return np.clip(x, lo, hi)


def _bracket_index_formula(x: str, grid: str, size: int) -> str:
    return f"MIN(MATCH({x},{grid},1),{size - 1})"


@_equation(_bracket_index_formula, _SECTION)
def bracket_index(x: Any, grid: np.ndarray) -> np.ndarray:
    """The lower neighbour of ``x`` in the ascending ``grid`` of two or more entries, the
    interval [grid[j], grid[j + 1]] linear interpolation takes: the last interval at the
    grid's last entry, the first below its first (``x`` is clamped to the grid first).

    Parameters
    ----------
    x : array_like
        The values looked up, in the grid's units (deg, or ln Re).
    grid : ndarray
        The table's ascending entries.

    Returns
    -------
    ndarray of int
        The 0-based index j, 0 <= j <= size - 2. ``formula(x, grid, size)`` is the
        spreadsheet's 1-based j + 1, ``MIN(MATCH(x,grid,1),size-1)`` (``grid`` a range,
        ``size`` its entries).
    """
    return np.clip(np.searchsorted(grid, x, side="right") - 1, 0, grid.size - 2)


@_equation(lambda x, lo, hi: f"({x}-{lo})/({hi}-{lo})", _SECTION)
def interpolation_weight(x: Any, lo: Any, hi: Any) -> Any:
    """The weight u = (x - lo) / (hi - lo) (-) of the upper neighbour ``hi`` when ``x`` is
    interpolated linearly between ``lo`` and ``hi`` (angles in deg, or ln Re).

    Returns
    -------
    ndarray
        u (-), 0 at ``lo`` and 1 at ``hi``; ``formula(x, lo, hi)`` is
        ``(x-lo)/(hi-lo)``.
    """
    return (x - lo) / (hi - lo)


def is_full_circle(table_alpha_deg: np.ndarray) -> bool:
    """True when a table's angles (deg, increasing) span -180..180 deg."""
    return bool(table_alpha_deg[0] <= -180.0 + 1e-9 and table_alpha_deg[-1] >= 180.0 - 1e-9)


__all__ = ["TABLE_LOOKUP_EQUATIONS", "bracket_index", "clamp_to_table", "interpolation_weight",
           "is_full_circle", "wrap_deg"]
