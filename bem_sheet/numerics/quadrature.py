"""Quadrature weights over the blade span: the midpoint rule's element widths and the
trapezoid rule's weights at a set of stations between two end points (docs/theory.md
section 5: the rotor totals integrate the loads per unit span with one of these)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def _one(x: Any) -> Any:
    """An end point as a one-element array: a forward-mode number (or numpy scalar) by its
    own ``reshape``, a Python float as ``[x]``."""
    return x.reshape(1) if hasattr(x, "reshape") else np.array([x], dtype=float)


def element_widths(r: Any, hub: Any, tip: Any) -> Any:
    """Widths dr (m) of the elements around stations ``r`` (m): boundaries halfway between
    stations, the first at ``hub`` and the last at ``tip`` (m). Uniform sections (Swift eq.
    5.2): (R - R_hub)/n each. These are the midpoint rule's weights.

    Parameters
    ----------
    r : array_like or forward-mode number
        Station radii (m), increasing; a :class:`~bem_sheet.numerics.dual.Dual` where the
        widths' derivatives in the stations are wanted.
    hub, tip : float or forward-mode number
        Hub and tip radius (m), the first and last edge.

    Returns
    -------
    array_like or forward-mode number
        The width of each station's element (m): the same numbers on arrays and on
        forward-mode numbers. ``element_widths.formula(r, i, hub, tip)`` is station ``i``'s
        width as spreadsheet text, of the station cells ``r`` (a sequence of references)
        and the cells ``hub`` and ``tip``.
    """
    edges = np.concatenate([_one(hub), 0.5 * (r[1:] + r[:-1]), _one(tip)])
    return edges[1:] - edges[:-1]


def _element_width_formula(r: Sequence[str], i: int, hub: str, tip: str) -> str:
    """Station ``i``'s element width as spreadsheet text: edges halfway between the station
    cells ``r``, the first at ``hub`` and the last at ``tip`` (:func:`element_widths`)."""
    left = hub if i == 0 else f"({r[i - 1]}+{r[i]})/2"
    right = tip if i == len(r) - 1 else f"({r[i]}+{r[i + 1]})/2"
    return f"{right}-{left}"


element_widths.formula = _element_width_formula  # type: ignore[attr-defined]


def trapezoid_weights(r: np.ndarray, hub: float, tip: float) -> np.ndarray:
    """Trapezoid-rule weights (m) for loads per unit span at stations ``r`` (m), the loads
    taken as zero at ``hub`` and ``tip`` (m)."""
    x = np.concatenate([[hub], r, [tip]])
    return 0.5 * (x[2:] - x[:-2])


__all__ = ["element_widths", "trapezoid_weights"]
