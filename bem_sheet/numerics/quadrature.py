"""Quadrature weights over the blade span: the midpoint rule's element widths and the
trapezoid rule's weights at a set of stations between two end points (docs/theory.md
section 5: the rotor totals integrate the loads per unit span with one of these)."""

from __future__ import annotations

import numpy as np


def element_widths(r: np.ndarray, hub: float, tip: float) -> np.ndarray:
    """Widths dr (m) of the elements around stations ``r`` (m): boundaries halfway between
    stations, the first at ``hub`` and the last at ``tip`` (m). Uniform sections (Swift eq.
    5.2): (R - R_hub)/n each. These are the midpoint rule's weights."""
    edges = np.concatenate([[hub], 0.5 * (r[1:] + r[:-1]), [tip]])
    return np.diff(edges)


def trapezoid_weights(r: np.ndarray, hub: float, tip: float) -> np.ndarray:
    """Trapezoid-rule weights (m) for loads per unit span at stations ``r`` (m), the loads
    taken as zero at ``hub`` and ``tip`` (m)."""
    x = np.concatenate([[hub], r, [tip]])
    return 0.5 * (x[2:] - x[:-2])


__all__ = ["element_widths", "trapezoid_weights"]
