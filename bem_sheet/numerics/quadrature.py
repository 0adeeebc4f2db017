"""Quadrature weights over the blade span: the midpoint rule's element widths and the
trapezoid rule's weights at a set of stations between two end points (docs/theory.md
section 5: the rotor totals integrate the loads per unit span with one of these).

Each is written once, for numpy arrays and for the forward-mode numbers of
:mod:`.dual` alike (the stations, the hub and the tip may each be either): the gradients
differentiate these same functions.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .dual import concatenate, differences


def element_widths(r: Any, hub: Any, tip: Any) -> Any:
    """Widths dr (m) of the elements around stations ``r`` (m): boundaries halfway between
    stations, the first at ``hub`` and the last at ``tip`` (m). Uniform sections (Swift eq.
    5.2): (R - R_hub)/n each. These are the midpoint rule's weights.

    Parameters
    ----------
    r : array_like or Dual
        The stations (m), 1-D.
    hub, tip : float or Dual
        The end points (m).

    Returns
    -------
    ndarray or Dual
        One width per station (m). ``element_widths.formula(r, i, hub, tip)`` is station
        ``i``'s width as spreadsheet text, of the station cells ``r`` (a sequence of
        references) and the cells ``hub`` and ``tip``.
    """
    edges = concatenate([hub, 0.5 * (r[1:] + r[:-1]), tip])
    return differences(edges)


def _element_width_formula(r: Sequence[str], i: int, hub: str, tip: str) -> str:
    """Station ``i``'s element width as spreadsheet text: edges halfway between the station
    cells ``r``, the first at ``hub`` and the last at ``tip`` (:func:`element_widths`)."""
    left = hub if i == 0 else f"({r[i - 1]}+{r[i]})/2"
    right = tip if i == len(r) - 1 else f"({r[i]}+{r[i + 1]})/2"
    return f"{right}-{left}"


element_widths.formula = _element_width_formula  # type: ignore[attr-defined]


def trapezoid_weights(r: Any, hub: Any, tip: Any) -> Any:
    """Trapezoid-rule weights (m) for loads per unit span at stations ``r`` (m), the loads
    taken as zero at ``hub`` and ``tip`` (m): 0.5 (r_(i+1) - r_(i-1)) with r_0 = hub and
    r_(n+1) = tip. Arrays or forward-mode numbers, as :func:`element_widths`."""
    x = concatenate([hub, r, tip])
    return 0.5 * (x[2:] - x[:-2])


__all__ = ["element_widths", "trapezoid_weights"]
