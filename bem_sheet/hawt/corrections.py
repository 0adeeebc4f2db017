"""Corrections of the blade-element momentum equations (docs/theory.md section 3).

Prandtl tip and hub loss, and the axial induction factor from the element's load
parameter k = sigma' C_N / (4 F sin^2 phi): momentum theory, a = k/(1+k) (Swift eq. 5.8
with F), or past a branch point one of the high-induction (turbulent-wake) corrections
of Glauert, Buhl (NREL/TP-500-36834) and Spera; a' from k' (Swift eq. 7.1).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Spera's critical induction factor a_c (Spera 1994; Hansen, Aerodynamics of WT).
SPERA_AC = 0.2


def prandtl_factor(f: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """F = (2/pi) arccos(exp(-f)), the Prandtl loss for the exponent f >= 0.

    f is capped at 50 (also where it is inf or nan from a division by sin phi = 0): there
    exp(-f) < 2e-22 and F is 1.0 to the last bit, and the cap keeps exp clear of slow
    subnormal results. Every element is evaluated: no masks, gathers or scatters.
    ``out`` (an array of f's shape, possibly f itself) receives F.
    """
    if not isinstance(f, np.ndarray) or f.ndim == 0:  # a scalar
        return (2.0 / np.pi) * np.arccos(np.exp(-np.fmin(f, 50.0)))
    capped = np.fmin(f, 50.0, out=out)  # fmin: nan -> 50, like inf (and no warning)
    np.negative(capped, out=capped)
    np.exp(capped, out=capped)
    np.arccos(capped, out=capped)
    capped *= 2.0 / np.pi
    return capped


def tip_loss(blades: int, r: np.ndarray, tip_radius: float, phi: np.ndarray,
             sin_phi: np.ndarray | None = None) -> np.ndarray:
    """Prandtl tip loss F_tip = (2/pi) arccos(exp(-(B/2)(R - r)/(r |sin phi|))) (section 3)."""
    s = np.sin(phi) if sin_phi is None else sin_phi
    with np.errstate(divide="ignore"):
        f = 0.5 * blades * (tip_radius - r) / (r * np.abs(s))
    return prandtl_factor(f)


def hub_loss(blades: int, r: np.ndarray, hub_radius: float, phi: np.ndarray,
             sin_phi: np.ndarray | None = None) -> np.ndarray:
    """Prandtl hub loss F_hub = (2/pi) arccos(exp(-(B/2)(r - R_hub)/(R_hub |sin phi|))).

    The AeroDyn/CCBlade form (docs/theory.md section 3).
    """
    s = np.sin(phi) if sin_phi is None else sin_phi
    with np.errstate(divide="ignore"):
        f = 0.5 * blades * (r - hub_radius) / (hub_radius * np.abs(s))
    return prandtl_factor(f)


def momentum_induction(k: np.ndarray) -> np.ndarray:
    """a = k / (1 + k), k = sigma' C_N / (4 F sin^2 phi): Swift's eq. 5.8 with F."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return k / (1.0 + k)


def buhl_induction(k: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Axial induction on Buhl's empirical branch (NREL/TP-500-36834; section 3).

    Solves 4 F k (1-a)^2 = 8/9 + (4F - 40/9) a + (50/9 - 4F) a^2 for the root below 1:
    a = (g1 - sqrt(g2)) / g3 with g1 = 2Fk - (10/9 - F), g2 = 2Fk - F(4/3 - F),
    g3 = 2Fk - (25/9 - 2F); as g3 -> 0 the quadratic degenerates to a linear equation.
    """
    fk2 = 2.0 * F * k
    g1 = fk2 - (10.0 / 9.0 - F)
    g2 = np.maximum(fk2 - F * (4.0 / 3.0 - F), 0.0)
    g3 = fk2 - (25.0 / 9.0 - 2.0 * F)
    small = np.abs(g3) < 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        if not np.any(small) and isinstance(fk2, np.ndarray | float):
            return (g1 - np.sqrt(g2)) / g3  # the solver's inner loop, nearly always
        quad = (g1 - np.sqrt(g2)) / np.where(small, 1.0, g3)
        lin = (fk2 - 4.0 / 9.0) / (2.0 * np.where(small, g1, 1.0))
        a = np.where(small, lin, quad)
        if isinstance(fk2, np.ndarray | float):
            return a
        # dual numbers (docs/theory.md section 10): g1 - sqrt(g2) cancels as g3 -> 0, and the
        # derivative loses its digits twice over (a_F in the 4th digit at g3 = 7e-5). The
        # derivatives come from the equal form a = (2Fk - 4/9) / (g1 + sqrt(g2))
        # (g1^2 - g2 = g3 (2Fk - 4/9)) wherever g1 > 0 (its denominator then at least g1),
        # the value from the solver's form above.
        pos = g1 > 0
        stable = (fk2 - 4.0 / 9.0) / (np.where(pos, g1, 1.0) + np.sqrt(g2))
        chosen = np.where(pos, stable, a)
    return chosen + (_value(a) - _value(chosen))


def _value(x):
    """The value of a dual number (hawt.dual, hawt.jet), or x itself."""
    return getattr(x, "v", x)


def _buhl_formula(k: str, F: str, cells: dict[str, str]) -> dict[str, str]:
    g1 = f"(2*{F}*{k}-(10/9-{F}))"
    g2 = f"MAX(2*{F}*{k}-{F}*(4/3-{F}),0)"
    g3 = f"(2*{F}*{k}-(25/9-2*{F}))"
    return {"a": f"IF(ABS({g3})<1E-6,(2*{F}*{k}-4/9)/(2*{g1}),({g1}-SQRT({g2}))/{g3})"}


def spera_induction(k: np.ndarray, F: np.ndarray | None = None) -> np.ndarray:
    """Axial induction on Spera's branch, CT = 4F[a_c^2 + (1 - 2a_c) a] for a > a_c = 0.2.

    With the element CT = 4 F k (1-a)^2: k a^2 - (2k + 1 - 2a_c) a + (k - a_c^2) = 0.
    """
    b = 2.0 * k + 1.0 - 2.0 * SPERA_AC
    disc = 4.0 * k * (1.0 - SPERA_AC) ** 2 + (1.0 - 2.0 * SPERA_AC) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return (b - np.sqrt(disc)) / (2.0 * k)


def _spera_formula(k: str, F: str, cells: dict[str, str]) -> dict[str, str]:
    ac = SPERA_AC
    return {"a": f"((2*{k}+1-2*{ac!r})-SQRT(4*{k}*(1-{ac!r})^2+(1-2*{ac!r})^2))/(2*{k})"}


#: Newton steps of the Glauert cubic (from the start below, 4 steps give 3.4e-15 relative
#: in b = 1 - a over k in (1/2, 1e6], checked against brentq in the tests).
GLAUERT_NEWTON_STEPS = 4


def glauert_start(k: np.ndarray) -> np.ndarray:
    """The start of Newton's method for b = 1 - a on Glauert's branch: the root of the
    cubic's quadratic part, 4/(3 + sqrt(32k - 23)), at most 2/3 (its value at k = 1/2).
    The cubic is positive there (it equals 3 b^3), so Newton's steps approach the root
    from above and, the cubic being convex there, never overshoot."""
    return np.minimum(2.0 / 3.0, 4.0 / (3.0 + np.sqrt(np.maximum(32.0 * k - 23.0, 0.0))))


def glauert_newton(b: np.ndarray, k: np.ndarray) -> np.ndarray:
    """One Newton step on g(b) = 3b^3 + 4(k-1)b^2 + 3b - 2 (Glauert's cubic in b = 1 - a)."""
    g = ((3.0 * b + 4.0 * (k - 1.0)) * b + 3.0) * b - 2.0
    dg = (9.0 * b + 8.0 * (k - 1.0)) * b + 3.0
    return b - g / dg


def glauert_iterates(k: np.ndarray) -> list[np.ndarray]:
    """b = 1 - a after each Newton step on Glauert's cubic (the workbook's helper cells),
    for k taken as max(k, 1/2)."""
    kk = np.maximum(np.asarray(k, dtype=float), 0.5)
    b = glauert_start(kk)
    out = []
    for _ in range(GLAUERT_NEWTON_STEPS):
        b = glauert_newton(b, kk)
        out.append(b)
    return out


def glauert_induction(k: np.ndarray, F: np.ndarray | None = None) -> np.ndarray:
    """Axial induction on Glauert's empirical branch, CT = 4aF[1 - a(5 - 3a)/4], a > 1/3.

    With the element CT = 4 F k (1-a)^2 this is the cubic
    (3/4) a^3 - (5/4 + k) a^2 + (1 + 2k) a - k = 0; in b = 1 - a it reads
    g(b) = 3b^3 + 4(k-1)b^2 + 3b - 2 = 0, whose one root in (0, 2/3) for k > 1/2 keeps
    every digit as k grows (b ~ 1/sqrt(2k); Cardano's form in a loses them all by
    k ~ 1e6). Solved by :data:`GLAUERT_NEWTON_STEPS` Newton steps from
    :func:`glauert_start`, exactly as the workbook's helper cells do. k below 1/2 is
    taken as 1/2 (a = 1/3, where the branch meets momentum theory).
    """
    return 1.0 - glauert_iterates(k)[-1]


def _glauert_formula(k: str, F: str, cells: dict[str, str]) -> dict[str, str]:
    kk = f"MAX({k},0.5)"
    start = f"MIN(2/3,4/(3+SQRT(MAX(32*{kk}-23,0))))"

    def newton(b: str) -> str:
        return (f"{b}-(((3*{b}+4*({kk}-1))*{b}+3)*{b}-2)/((9*{b}+8*({kk}-1))*{b}+3)")

    out = {}
    prev = start
    for n in range(1, GLAUERT_NEWTON_STEPS + 1):
        out[f"glauert_b{n}"] = newton(prev if n == 1 else cells[f"glauert_b{n - 1}"])
        prev = cells[f"glauert_b{n}"]
    out["a"] = f"1-{cells[f'glauert_b{GLAUERT_NEWTON_STEPS}']}"
    return out


@dataclass(frozen=True)
class HighInduction:
    """One high-induction (turbulent-wake) correction, everything about it in one place.

    ``branch_k``: the load parameter k = sigma' C_N / (4 F sin^2 phi) past which the
    empirical branch replaces momentum theory (a = k/(1+k) below it). ``induction(k, F)``:
    a on the branch (vectorized). ``sheet(k, F, cells)``: the spreadsheet formulas, given
    the cell references of k, F and of the helper cells named in ``helpers``; returns the
    helper cells' formulas and ``"a"``.
    """

    name: str
    branch_k: float
    source: str
    induction: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None
    sheet: Callable[[str, str, dict[str, str]], dict[str, str]] | None = None
    helpers: tuple[tuple[str, str], ...] = ()  # (key, column header)
    branch_formula: str = ""  # the branch point as the sheet writes it
    helper_values: Callable[[np.ndarray, np.ndarray], dict[str, np.ndarray]] | None = None


#: The high-induction corrections by name (the case key ``model.high_induction``, the
#: workbook's drop-down list and the solver all read this one table).
HIGH_INDUCTION: dict[str, HighInduction] = {m.name: m for m in (
    HighInduction("none", math.inf, "momentum theory only (Swift eq. 5.8)"),
    HighInduction("glauert", 0.5, "Glauert's empirical CT = 4aF[1 - a(5-3a)/4] for a > 1/3 "
                  "(Hansen 2008 eq. 6.38), Newton on the cubic in 1 - a",
                  glauert_induction, _glauert_formula,
                  tuple((f"glauert_b{n}", f"Glauert: 1 - a, Newton step {n}")
                        for n in range(1, GLAUERT_NEWTON_STEPS + 1)), "0.5",
                  lambda k, F: {f"glauert_b{n + 1}": b for n, b in enumerate(glauert_iterates(k))}),
    HighInduction("buhl", 2.0 / 3.0, "Buhl (2005), NREL/TP-500-36834: CT = 8/9 + (4F - 40/9)a "
                  "+ (50/9 - 4F)a^2 for a > 0.4", buhl_induction, _buhl_formula, (), "2/3"),
    HighInduction("spera", SPERA_AC / (1.0 - SPERA_AC), "Spera (1994): CT = 4F[a_c^2 + "
                  f"(1 - 2a_c)a] for a > a_c = {SPERA_AC:g}", spera_induction, _spera_formula, (),
                  f"{SPERA_AC!r}/(1-{SPERA_AC!r})"),
)}


def empirical_induction(k: np.ndarray, F: np.ndarray, high_induction: str) -> np.ndarray:
    """a on the high-induction branch named, for k past its branch point."""
    model = HIGH_INDUCTION[high_induction]
    if model.induction is None:
        return momentum_induction(k)
    return model.induction(k, F)


def axial_induction(k: np.ndarray, F: np.ndarray, phi: np.ndarray,
                    high_induction: str = "none") -> np.ndarray:
    """Axial induction factor a from k = sigma' C_N / (4 F sin^2 phi).

    phi > 0 (windmill): momentum a = k/(1+k), or past the branch point the chosen
    high-induction correction. phi < 0 (propeller brake, Ning 2014): a = k/(k-1) for
    k > 1, else 0 (no physical solution; the residual still brackets).
    """
    k = np.asarray(k, dtype=float)
    a = momentum_induction(k)
    if high_induction != "none":
        m = k > HIGH_INDUCTION[high_induction].branch_k
        if np.any(m):
            a[m] = empirical_induction(k[m], np.broadcast_to(F, k.shape)[m], high_induction)
    brake = phi < 0
    if brake.any():
        kb = k[brake]
        with np.errstate(divide="ignore", invalid="ignore"):
            a[brake] = np.where(kb > 1.0, kb / (kb - 1.0), 0.0)
    return a


def tangential_induction(kp: np.ndarray) -> np.ndarray:
    """a' = kp / (1 - kp), kp = sigma' C_in-plane / (4 F sin phi cos phi) (Swift eq. 7.1)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return kp / (1.0 - kp)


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
