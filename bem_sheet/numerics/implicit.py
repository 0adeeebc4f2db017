"""The implicit-function step on forward-mode numbers (docs/theory.md eqs 10.1, 10.8, 10.9,
10.24), written once.

Where a quantity y is defined by an equation r(y, x) = 0 that an iteration solves (Newton's
steps on Glauert's cubic, on the yawed momentum balance), its derivatives are those of the
converged equation, not of the steps: dy = -r_x dx / r_y. :func:`implicit_solution` takes the
plain solver and the residual r (with its slope r_y) and returns y on whatever the inputs
are: on numpy arrays the solver's result; on :class:`~bem_sheet.numerics.dual.Dual` numbers
y one order down (the arrays') moved by the step; on :class:`~bem_sheet.numerics.jet.Jet`
numbers the same step taken on the inner duals, whose own derivatives (y's first
derivatives carried by the inner solution) make the outer part's the second derivatives
(eq. 10.24). One function for every order: the residual is evaluated once at the inputs and
once one order down, the difference being r_x dx exactly (both are the same operations on
the same values). :func:`second_order_step` is the same theorem at second order in the
Lagrangian form, for a quantity q of the solution along one direction (hawt.hessian: the
power's second derivatives in pitch) from one jet evaluation; tests hold the two together.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .dual import Dual
from .jet import Jet


def order(x: Any) -> int:
    """The derivative order ``x`` carries: 2 for a jet, 1 for a dual, 0 otherwise."""
    if isinstance(x, Jet):
        return 2
    return 1 if isinstance(x, Dual) else 0


def lower(x: Any, top: int) -> Any:
    """``x`` one order below ``top``: a jet's inner dual (``top`` 2), a dual's value (``top``
    1); anything of a lower order as it is."""
    if top == 2:
        return x.a if isinstance(x, Jet) else x
    if top == 1:
        return x.v if isinstance(x, Dual) else x
    return x


def implicit_slope(r_x: Any, r_y: Any) -> Any:
    """dy/dx = -r_x / r_y (eq. 10.1): the slope of the y that r(y, x) = 0 defines, from the
    residual's partials r_x = dr/dx and r_y = dr/dy (arrays or forward-mode numbers). The
    step :func:`implicit_solution` takes; ``implicit_slope.formula(r_x, r_y)`` is its
    spreadsheet text (the Jacobian sheet's dphi/dc, dphi/dtheta cells)."""
    return -r_x / r_y


implicit_slope.formula = lambda r_x, r_y: f"-{r_x}/{r_y}"  # type: ignore[attr-defined]


def total_slope(q_x: Any, q_y: Any, y_x: Any) -> Any:
    """dq/dx = q_x + q_y dy/dx (eq. 10.3): the total derivative of q(y, x) along the solution
    y(x), from q's partials and :func:`implicit_slope`'s dy/dx. ``total_slope.formula(q_x,
    q_y, y_x)`` is its spreadsheet text (the Jacobian sheet's dQ'/dc, dQ'/dtheta cells)."""
    return q_x + q_y * y_x


total_slope.formula = lambda q_x, q_y, y_x: f"{q_x}+{q_y}*{y_x}"  # type: ignore[attr-defined]


def implicit_solution(solve: Callable[..., Any], residual: Callable[..., tuple[Any, Any]],
                      *args: Any, keep: Callable[..., Any] | None = None) -> Any:
    """y with r(y, *args) = 0, on arrays or forward-mode numbers of any order.

    Parameters
    ----------
    solve : callable
        ``solve(*args)`` on numpy arrays: the iteration's y.
    residual : callable
        ``residual(y, *args) -> (r, dr/dy)``, written with numpy's ufuncs so that it runs on
        arrays and on forward-mode numbers.
    *args
        The inputs x (arrays, duals or jets).
    keep : callable, optional
        ``keep(y, *args)`` applied at every order (e.g. where the solver returned an input
        unchanged, to keep that input's derivatives).

    Returns
    -------
    y (an array, a dual or a jet, as the highest order of ``args``): its value the solver's
    to the last bit, its derivatives those of r(y, x) = 0, dy = -r_x dx / r_y (eq. 10.1).
    """
    top = max((order(a) for a in args), default=0)
    if top == 0:
        y = solve(*args)
    else:
        low = [lower(a, top) for a in args]
        y_low = implicit_solution(solve, residual, *low, keep=keep)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = residual(y_low, *args)[0]
            r_low, r_y = residual(y_low, *low)
            y = y_low + implicit_slope(r - r_low, r_y)  # dy = -r_x dx / r_y
    return y if keep is None else keep(y, *args)


def second_order_step(r: Jet, q: Jet) -> tuple[Any, Any]:
    """The outer derivative of q along the solution of r(y, x) = 0 and its derivatives
    along the inputs, from r and q evaluated once on jets (eqs 10.24-10.25).

    The jets' inner seed 0 is y, the others the inputs x_k; their outer direction is the
    solution's tangent t_o = (dy/dx_o, e_o) (dy/dx_o from :func:`implicit_solution` on
    duals). With lambda = -q_y / r_y and L = q + lambda r, the second-order implicit
    function theorem gives d^2 q / dx_o dx_k = D^2 L [t_o, t_k], t_k = e_k + (dy/dx_k) e_y:
    one jet evaluation where :func:`implicit_solution` on jets takes three (the residual
    at the inputs, its slope in y, then q).

    Returns
    -------
    (dq/dx_o, H): dq/dx_o along the solution (q's outer value) and H (seeds, ...) with
    H[k] = d^2 q / dx_o dx_k for k >= 1 (H[0] is 0).
    """
    r1, q1 = r.a.d, q.a.d  # first partials along the inner seeds
    r2, q2 = r.outer.d, q.outer.d  # D^2 f [t_o, e_k]
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = -q1[0] / r1[0]
        M = q2 + lam * r2  # D^2 L [t_o, e_k]
        dy = -r1 / r1[0]  # dy/dx_k
        return q.outer.v, M + dy * M[0]
