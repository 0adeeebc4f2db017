"""An airfoil's polars at several Reynolds numbers (the VAWT streamtube model's tables):
one lookup in the angle of attack and ln Re together (docs/theory.md sections 2 and 8, D3).

The lookup's steps are each written once, as a function on numpy arrays with its spreadsheet
formula beside it (the attribute ``formula``: the cells' references, Excel text, -> the cell's
formula; ``equation``: its place in docs/theory.md), as :mod:`bem_sheet.hawt.element`'s
equations are; :data:`LOOKUP_EQUATIONS` lists them by name:

- :func:`reynolds_number`, Re = W c / nu at least 1 (D3; a strut's, ST4-ST7, ST12);
- :func:`lookup_angle`, the angle wrapped to [-180, 180) on a full-circle table, else
  clamped to the table's angles (:func:`~bem_sheet.model.lookup.clamp_to_table`, which also
  clamps ln Re to the blocks);
- :func:`bilinear_interpolation`, linear in alpha within two blocks, then in ln Re between
  them;

with the steps every table's lookup shares (:mod:`bem_sheet.model.lookup`: the wrap, the
clamp, the bracket index :func:`~bem_sheet.model.lookup.bracket_index`, the sheet's
MIN(MATCH(...)), and the interpolation weight
:func:`~bem_sheet.model.lookup.interpolation_weight`).

:meth:`ReynoldsPolars.lookup_weights` and :meth:`ReynoldsPolars.coefficients` compose them,
the streamtube model (:mod:`bem_sheet.vawt.dmst`, :mod:`bem_sheet.vawt.struts`) takes its
Reynolds numbers from :func:`reynolds_number`, and the VAWT DMST sheets write their
formulas.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ..equations import equation_registry
from .lookup import bracket_index, clamp_to_table, interpolation_weight, is_full_circle, wrap_deg

#: The lookup's equations by name (each a function with ``formula`` and ``equation``, as
#: :data:`bem_sheet.hawt.element.EQUATIONS`).
LOOKUP_EQUATIONS: dict[str, Callable[..., Any]] = {}

#: The least Reynolds number (-) the streamtube model looks a table up at (D3): a blade or
#: strut element at rest in the flow (W = 0) has Re 1, whose logarithm is finite.
MIN_REYNOLDS = 1.0

#: Where docs/theory.md describes the lookup the functions below compose.
_LOOKUP = "section 8, the polar lookup (section 2)"
_equation = equation_registry(LOOKUP_EQUATIONS)


@_equation(lambda speed, length, viscosity:
           f"MAX({speed}*{length}/{viscosity},{MIN_REYNOLDS:g})",
           "section 8, D3; section 8.3, ST4-ST7, ST12")
def reynolds_number(speed: Any, length: Any, viscosity: Any) -> Any:
    """The Reynolds number Re = W c / nu (-), at least :data:`MIN_REYNOLDS` (D3).

    Parameters
    ----------
    speed : array_like
        The relative speed W (m/s): a blade's (D2), a foil strut's (ST2), |W_t| across a
        cylindrical strut (ST7) or the wake V_e at the shaft (ST12).
    length : array_like
        The chord c, a strut's chord or diameter c_s, or the shaft's diameter (m).
    viscosity : float
        The kinematic viscosity nu (m^2/s).

    Returns
    -------
    ndarray
        max(W c / nu, 1) (-); ``formula(speed, length, viscosity)`` is
        ``MAX(speed*length/viscosity,1)``.
    """
    return np.maximum(speed * length / viscosity, MIN_REYNOLDS)


def _lookup_angle_formula(alpha: str, first: str, last: str, full_circle: bool) -> str:
    return (wrap_deg.formula(alpha) if full_circle
            else clamp_to_table.formula(alpha, first, last))


@_equation(_lookup_angle_formula, _LOOKUP)
def lookup_angle(alpha_deg: Any, first_deg: float, last_deg: float, full_circle: bool) -> Any:
    """The angle of attack (deg) a table is looked up at: wrapped to [-180, 180) on a
    full-circle table (:func:`bem_sheet.model.lookup.wrap_deg`, the sheet's
    MOD(alpha + 180, 360) - 180), else clamped to the table's angles
    (:func:`~bem_sheet.model.lookup.clamp_to_table`).

    Parameters
    ----------
    alpha_deg : array_like
        The angle of attack (deg).
    first_deg, last_deg : float
        The table's first and last angles (deg).
    full_circle : bool
        Whether the table spans [-180, 180] deg.

    Returns
    -------
    ndarray
        The lookup angle (deg); ``formula(alpha, first, last, full_circle)`` is its text.
    """
    a = np.asarray(alpha_deg, dtype=float)
    return wrap_deg(a) if full_circle else clamp_to_table(a, first_deg, last_deg)


def _bilinear_formula(f00: str, f01: str, f10: str, f11: str, u: str, t: str) -> str:
    lo = f"({f00}+{u}*({f01}-{f00}))"
    hi = f"({f10}+{u}*({f11}-{f10}))"
    return f"{lo}+{t}*({hi}-{lo})"


@_equation(_bilinear_formula, _LOOKUP)
def bilinear_interpolation(f00: Any, f01: Any, f10: Any, f11: Any, u: Any, t: Any) -> Any:
    """A coefficient linear in alpha within each of two Reynolds blocks, then linear in
    ln Re between them (-).

    Parameters
    ----------
    f00, f01 : array_like
        The lower block's coefficients at the angle rows j and j + 1.
    f10, f11 : array_like
        The upper block's, at the same rows.
    u, t : array_like
        The weights (:func:`~bem_sheet.model.lookup.interpolation_weight`) in alpha and in ln Re.

    Returns
    -------
    ndarray
        lo + t (hi - lo), lo = f00 + u (f01 - f00), hi = f10 + u (f11 - f10);
        ``formula(f00, f01, f10, f11, u, t)`` is its text (each corner a cell or an
        INDEX of the table).
    """
    lo = f00 + u * (f01 - f00)
    hi = f10 + u * (f11 - f10)
    return lo + t * (hi - lo)


class PolarWeights(NamedTuple):
    """Where :meth:`ReynoldsPolars.coefficients` looks (alpha, Re) up
    (:meth:`ReynoldsPolars.lookup_weights`): the looked-up angle (deg) and ln Re, the block
    i and its weight t in ln Re, the angle row j and its weight u in alpha (0-based), and
    whether Re falls outside the blocks."""

    alpha_deg: np.ndarray
    log_reynolds: np.ndarray
    i: np.ndarray
    t: np.ndarray
    j: np.ndarray
    u: np.ndarray
    outside: np.ndarray


@dataclass(frozen=True, eq=False)
class ReynoldsPolars:
    """Every Reynolds-number block of one airfoil, for lookups in alpha and Re together.

    ``cl`` and ``cd`` are (blocks, angles) on the union of the blocks' angle grids (each
    block interpolated linearly onto it); ``stall_deg`` the static stall angle of each
    block, the angle of the first maximum of C_L in (0, 40] deg (CACTUS files also carry a "BV ... Stall
    AOA" per block: the end of the linear range its own Boeing-Vertol model uses, a few
    degrees lower, not read here); ``thickness`` the thickness-to-chord ratio (the file's
    ``Thickness to Chord Ratio``), or None.
    """

    name: str
    reynolds: np.ndarray
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    stall_deg: np.ndarray
    thickness: float | None
    source: str

    @property
    def full_circle(self) -> bool:
        return is_full_circle(self.alpha_deg)

    def lookup_weights(self, alpha_deg: np.ndarray, reynolds: np.ndarray) -> PolarWeights:
        """Where :meth:`coefficients` looks each (alpha, Re) up: the angle wrapped to
        [-180, 180) (a full circle; else clipped to the table), ln Re clamped to the
        blocks, the 0-based angle row j and block i (the lower neighbours), and the
        interpolation weights u (in alpha) and t (in ln Re), by :func:`lookup_angle`,
        :mod:`.lookup`'s clamp_to_table, bracket_index and interpolation_weight. The
        VAWT DMST sheet's lookup helpers (its MOD, MATCH and weight columns) take their
        cached values from these and their formulas from the same functions."""
        grid = self.alpha_deg
        a = lookup_angle(alpha_deg, grid[0], grid[-1], self.full_circle)
        j = bracket_index(a, grid)
        u = interpolation_weight(a, grid[j], grid[j + 1])
        lr = np.log(np.asarray(reynolds, dtype=float))
        logs = np.log(self.reynolds)
        outside = (lr < logs[0] - 1e-12) | (lr > logs[-1] + 1e-12)
        lr_c = clamp_to_table(lr, logs[0], logs[-1])
        if self.reynolds.size == 1:
            i = np.zeros(lr.shape, dtype=np.intp)
            t = np.zeros(lr.shape)
        else:
            i = bracket_index(lr_c, logs)
            t = interpolation_weight(lr_c, logs[i], logs[i + 1])
        return PolarWeights(a, lr_c, i, t, j, u, outside)

    def coefficients(self, alpha_deg: np.ndarray, reynolds: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(C_L, C_D, outside): linear in alpha and in log Re between the two blocks around
        Re (:func:`bilinear_interpolation` at :meth:`lookup_weights`); outside the blocks'
        Reynolds range the nearest block (``outside`` True)."""
        _, _, i, t, j, u, outside = self.lookup_weights(alpha_deg, reynolds)
        i1 = np.minimum(i + 1, self.reynolds.size - 1)

        def look(tab: np.ndarray) -> np.ndarray:
            return bilinear_interpolation(tab[i, j], tab[i, j + 1], tab[i1, j], tab[i1, j + 1],
                                          u, t)

        return look(self.cl), look(self.cd), outside

    def stall_angle(self, reynolds: np.ndarray) -> np.ndarray:
        """The positive static stall angle (deg) at Re, linear in log Re between blocks."""
        lr = np.log(np.asarray(reynolds, dtype=float))
        return np.interp(lr, np.log(self.reynolds), self.stall_deg)


# --------------------------------------------------------------------------- many airfoils


__all__ = ["LOOKUP_EQUATIONS", "MIN_REYNOLDS", "PolarWeights", "ReynoldsPolars",
           "bilinear_interpolation", "lookup_angle", "reynolds_number"]
