"""Glauert's momentum balance of a yawed rotor (docs/theory.md eqs 9.13-9.14), as the load
parameter the axial equations then use.

The element equations this module used to hold (the Prandtl tip and hub loss, a(k) for
momentum theory and the high-induction corrections, a' from k') stand once in
:mod:`bem_sheet.hawt.element`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..equations import equation_registry
from ..numerics.dual import Dual, value, where
from ..numerics.implicit import implicit_solution

#: Newton steps of :func:`effective_k` (from the axial solution; 6 reach rounding for
#: |tan chi_0| <= 2, the rest are margin).
SKEW_MOMENTUM_STEPS = 12

#: The yawed-momentum equations by name (each a function with ``formula`` and
#: ``equation``, as :data:`bem_sheet.hawt.element.EQUATIONS`): the Newton start and step
#: that :func:`effective_k`, the workbook's cached values and its formulas all take.
SKEW_EQUATIONS: dict[str, Any] = {}
_skew_equation = equation_registry(SKEW_EQUATIONS)


def _skew_momentum_balance_formula(b: str, k: str, tan2_chi0: str) -> tuple[str, str]:
    sq = f"SQRT({b}^2+{tan2_chi0})"
    return f"(1-{b})*{sq}-{k}*{b}^2", f"-{sq}+(1-{b})*{b}/{sq}-2*{k}*{b}"


def skew_momentum_balance(b: Any, k: Any, tan2_chi0: Any) -> tuple[Any, Any]:
    """Glauert's yawed momentum balance f(b) = (1 - b) sqrt(b^2 + tan^2 chi_0) - k b^2 (-),
    b = 1 - a, and its slope df/db (eq. 9.13 times (1 - a)^2, less k (1 - a)^2): the one
    definition :func:`effective_k`'s Newton steps and its derivatives both use. On numpy
    arrays and on forward-mode numbers. ``formula(b, k, tan2_chi0)`` is (f, df/db) as
    text."""
    s = np.sqrt(b * b + tan2_chi0)
    f = (1.0 - b) * s - k * b * b
    df = -s + (1.0 - b) * b / s - 2.0 * k * b
    return f, df


skew_momentum_balance.formula = _skew_momentum_balance_formula  # type: ignore[attr-defined]


def _newton_starts(k: np.ndarray) -> np.ndarray:
    """Where :func:`effective_k` iterates: k finite and above -1/2."""
    return np.isfinite(k) & (k > -0.5)


@_skew_equation(lambda k: f"IF({k}>-0.5,1/(1+{k}),1)", "eq. 9.14")
def skew_momentum_start(k: Any) -> Any:
    """Newton's start of :func:`effective_k`, the axial b = 1 - a = 1/(1 + k) (-), 1 where
    k <= -1/2 or k is not finite (there k is returned unchanged). On numpy arrays."""
    k = np.asarray(k, float)
    ok = _newton_starts(k)
    return np.where(ok, 1.0 / (1.0 + np.where(ok, k, 0.0)), 1.0)


def _skew_momentum_step_formula(b: str, k: str, tan2_chi0: str) -> str:
    f, df = _skew_momentum_balance_formula(b, k, tan2_chi0)
    return f"{b}-({f})/({df})"


@_skew_equation(_skew_momentum_step_formula, "eq. 9.13")
def skew_momentum_step(b: Any, k: Any, tan2_chi0: Any) -> Any:
    """One Newton step of :func:`effective_k` on :func:`skew_momentum_balance`,
    b - f(b)/f'(b) (-), b = 1 - a. On numpy arrays (the caller holds ``np.errstate`` for
    the steps that leave the domain)."""
    f, df = skew_momentum_balance(b, k, tan2_chi0)
    return b - f / df


def effective_k(k: Any, tan2_chi0: Any) -> Any:
    """Glauert's momentum balance of a yawed rotor (AeroDyn's SkewMomCorr; docs/theory.md
    eqs 9.13-9.14), as the load parameter the axial equations then use.

    With the induction a relative to the normal velocity V_x (as every element here), the
    thrust 2 rho dA a V_x U' with U' = V_x sqrt((1 - a)^2 + tan^2 chi_0) (the velocity
    through the disc, its in-plane part unchanged), set equal to the blade element's,
    gives for k = sigma' C_N / (4 F sin^2 phi)::

        k = a sqrt((1 - a)^2 + tan^2 chi_0) / (1 - a)^2                     (9.13)

    (k = a / (1 - a) at chi_0 = 0). It is solved for b = 1 - a by Newton's method from the
    axial b = 1/(1 + k) (:func:`skew_momentum_start`, :func:`skew_momentum_step` on
    :func:`skew_momentum_balance`), and returned as
    k_eff = a / (1 - a) = 1/b - 1  (9.14), so that the momentum branch
    a = k_eff / (1 + k_eff), Ning's residual and the high-induction branch (at a = 0.4,
    continuous) read it unchanged. Where k <= -1/2, or the iteration leaves (0, 10], k is
    returned as it is.

    Parameters
    ----------
    k : array_like or Dual or Jet
        The axial load parameter k (-), eq. 7.1.
    tan2_chi0 : array_like or Dual or Jet
        tan^2 chi_0 (-) of the inflow skew chi_0 (eq. 9.9).

    Returns
    -------
    ndarray or Dual or Jet
        k_eff (-). On forward-mode numbers (:mod:`bem_sheet.numerics`) the value is the
        arrays' and the derivatives are those of the converged balance (eq. 10.9, the
        implicit-function step d b = -df / f_b of :func:`skew_momentum_balance`, on the inner
        duals for a jet's outer part, eq. 10.24), not those of the Newton steps.
    """
    if isinstance(k, Dual) or isinstance(tan2_chi0, Dual):
        return _effective_k_implicit(k, tan2_chi0)
    k = np.asarray(k, float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ok = _newton_starts(k)
        b = skew_momentum_start(k)
        for _ in range(SKEW_MOMENTUM_STEPS):
            b = skew_momentum_step(b, k, tan2_chi0)
        ok &= np.isfinite(b) & (b > 0.0) & (b <= 10.0)
        return np.where(ok, 1.0 / b - 1.0, k)


def _effective_k_implicit(k: Any, tan2_chi0: Any) -> Any:
    """:func:`effective_k` on forward-mode numbers: the implicit-function step
    (numerics.implicit) on the balance written in k_eff, f(b(k_eff), k, tan^2 chi_0) with
    b = 1/(1 + k_eff), d f/d k_eff = -f_b b^2; k and its derivatives kept where the
    iteration returned k unchanged."""
    return implicit_solution(_plain_effective_k, _balance_in_k_eff, k, tan2_chi0,
                             keep=_keep_unchanged)


def _plain_effective_k(k: Any, tan2_chi0: Any) -> Any:
    return effective_k(k, tan2_chi0)


def _balance_in_k_eff(ke: Any, k: Any, tan2_chi0: Any) -> tuple[Any, Any]:
    b = 1.0 / (1.0 + ke)
    f, f_b = skew_momentum_balance(b, k, tan2_chi0)
    return f, -f_b * b * b


def _keep_unchanged(ke: Any, k: Any, tan2_chi0: Any) -> Any:
    return where(value(ke) != value(k), ke, k)
