"""Glauert's momentum balance of a yawed rotor (docs/theory.md eqs 9.13-9.14), as the load
parameter the axial equations then use.

The element equations this module held (the Prandtl tip and hub loss, a(k) for momentum
theory and the high-induction corrections, a' from k') now stand once in
:mod:`bem_sheet.hawt.element`; they are imported here only for the modules outside
``hawt`` that still import them from this one (sheets, inputs; the lead rewrites those
imports at merge).
"""

from __future__ import annotations

import numpy as np

from .element import (  # noqa: F401 (kept for importers outside hawt)
    GLAUERT_NEWTON_STEPS,
    HIGH_INDUCTION,
    SPERA_AC,
    HighInduction,
    axial_induction,
    buhl_induction,
    empirical_induction,
    glauert_induction,
    glauert_iterates,
    glauert_newton,
    glauert_start,
    hub_loss,
    momentum_induction,
    prandtl_factor,
    spera_induction,
    tangential_induction,
    tip_loss,
)

#: Newton steps of :func:`effective_k` (from the axial solution; 6 reach rounding for
#: |tan chi_0| <= 2, the rest are margin).
SKEW_MOMENTUM_STEPS = 12


def effective_k(k: np.ndarray, tan2_chi0: np.ndarray) -> np.ndarray:
    """Glauert's momentum balance of a yawed rotor (AeroDyn's SkewMomCorr; docs/theory.md
    eqs 9.13-9.14), as the load parameter the axial equations then use.

    With the induction a relative to the normal velocity V_x (as every element here), the
    thrust 2 rho dA a V_x U' with U' = V_x sqrt((1 - a)^2 + tan^2 chi_0) (the velocity
    through the disc, its in-plane part unchanged), set equal to the blade element's,
    gives for k = sigma' C_N / (4 F sin^2 phi)::

        k = a sqrt((1 - a)^2 + tan^2 chi_0) / (1 - a)^2                     (9.13)

    (k = a / (1 - a) at chi_0 = 0). It is solved for b = 1 - a by Newton's method from the
    axial b = 1/(1 + k), and returned as k_eff = a / (1 - a) = 1/b - 1  (9.14), so that the
    momentum branch a = k_eff / (1 + k_eff), Ning's residual and the high-induction branch
    (at a = 0.4, continuous) read it unchanged. Where k <= -1/2, or the iteration leaves
    (0, 10], k is returned as it is.
    """
    k = np.asarray(k, float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ok = np.isfinite(k) & (k > -0.5)
        b = np.where(ok, 1.0 / (1.0 + np.where(ok, k, 0.0)), 1.0)
        for _ in range(SKEW_MOMENTUM_STEPS):
            s = np.sqrt(b * b + tan2_chi0)
            f = (1.0 - b) * s - k * b * b
            df = -s + (1.0 - b) * b / s - 2.0 * k * b
            b = b - f / df
        ok &= np.isfinite(b) & (b > 0.0) & (b <= 10.0)
        return np.where(ok, 1.0 / b - 1.0, k)
