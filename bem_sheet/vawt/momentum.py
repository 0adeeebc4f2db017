"""The momentum side of a DMST streamtube's disc (docs/theory.md section 8, D6-D7).

Each disc's induction a balances the blade element's thrust coefficient against the
actuator disc's, C_T,momentum(a) (D6): momentum theory's 4a(1 - a) (eq. 3.9), or past
a = :data:`A_CRIT` an empirical high-thrust relation, Glauert's (D7a,
:func:`glauert_thrust`) or Buhl's with F = 1 (D7b, :func:`bem_sheet.hawt.element.buhl_thrust`,
the blade element's own). :func:`streamtube_thrust` chooses among them by the case's
``high_induction``.

As in :mod:`bem_sheet.hawt.element`, each function carries its spreadsheet formula as its
attribute ``formula`` (the cells' references, Excel text, -> the cell's formula) and its
place in docs/theory.md as ``equation``; :data:`MOMENTUM_EQUATIONS` lists them by name. The
VAWT DMST sheet writes these formulas; the solver calls the functions.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..equations import equation_registry
from ..hawt.element import buhl_thrust, momentum_thrust

#: Every DMST momentum relation by name (each a function with ``formula`` and ``equation``).
MOMENTUM_EQUATIONS: dict[str, Callable[..., Any]] = {}

_equation = equation_registry(MOMENTUM_EQUATIONS)

#: The induction factor past which the empirical high-thrust relation applies (D7).
A_CRIT = 0.4

#: Glauert's empirical C_T = c0 - (c1 - (a - c2)^2) / c3 (D7a): (c0, c1, c2, c3).
GLAUERT_THRUST = (0.889, 0.0203, 0.143, 0.6427)


def _glauert_thrust_formula(a: str) -> str:
    c0, c1, c2, c3 = GLAUERT_THRUST
    return f"{c0!r}-({c1!r}-({a}-{c2!r})^2)/{c3!r}"


@_equation(_glauert_thrust_formula, "section 8, D7a")
def glauert_thrust(a: Any) -> Any:
    """Glauert's empirical thrust coefficient C_T = 0.889 - (0.0203 - (a - 0.143)^2) / 0.6427
    (-) at the induction factor ``a`` (-), D7a (the constants :data:`GLAUERT_THRUST`)."""
    c0, c1, c2, c3 = GLAUERT_THRUST
    return c0 - (c1 - (a - c2) ** 2) / c3


def _streamtube_thrust_formula(a: str, high_induction: str) -> str:
    """``high_induction``: a cell holding the relation's name (glauert | buhl | none)."""
    return (f'IF(OR({high_induction}="none",{a}<={A_CRIT!r}),{momentum_thrust.formula(a, "1")},'
            f'IF({high_induction}="glauert",{glauert_thrust.formula(a)},'
            f'{buhl_thrust.formula(a, "1")}))')


@_equation(_streamtube_thrust_formula, "section 8, D6-D7")
def streamtube_thrust(a: np.ndarray, high_induction: str) -> np.ndarray:
    """C_T,momentum(a) (-) of a streamtube's disc at the induction factor ``a`` (-), D6-D7:
    momentum theory's 4a(1 - a) (eq. 3.9), or past a = :data:`A_CRIT` Glauert's (D7a,
    :func:`glauert_thrust`) or Buhl's relation with F = 1 (D7b,
    :func:`bem_sheet.hawt.element.buhl_thrust`), by ``high_induction``
    (glauert | buhl | none).

    Formerly ``bem_sheet.vawt.dmst.momentum_thrust`` (the name of the element's
    :func:`bem_sheet.hawt.element.momentum_thrust`, of another signature).
    """
    ct = momentum_thrust(a)
    if high_induction == "none":
        return ct
    hi = a > A_CRIT
    emp = glauert_thrust(a) if high_induction == "glauert" else buhl_thrust(a, 1.0)
    return np.where(hi, emp, ct)


__all__ = ["A_CRIT", "GLAUERT_THRUST", "MOMENTUM_EQUATIONS", "glauert_thrust",
           "streamtube_thrust"]
