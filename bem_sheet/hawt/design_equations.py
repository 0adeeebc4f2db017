"""The rotor-design equations, each written once (docs/theory.md section 5).

The equations only the design uses (:mod:`.design` computes with them, the workbook's
Design sheet writes their formulas): the design inflow angle (Betz's, and Glauert's optimum
with wake rotation), the ideal chord of each method (Betz, Schmitz, Glauert
with tip loss and drag), Glauert's optimum a (Hansen 2008 eq. 6.33) and the design's a'.
The element equations they build on (solidity, C_N, k, Prandtl) are :mod:`.element`'s.

Each function carries its spreadsheet formula as ``formula`` (a function of the cells'
references, Excel text, returning the cell's formula) and ``equation`` (its place in
docs/theory.md), as :mod:`.element`'s do; :data:`DESIGN_EQUATIONS` lists them by name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..equations import equation_registry
from .element import load_parameter, local_solidity

#: Every design equation by name (each a function with ``formula`` and ``equation``).
DESIGN_EQUATIONS: dict[str, Callable[..., Any]] = {}


#: ``@design_equation(formula, equation)``: register a design equation (element.py's mechanism).
design_equation = equation_registry(DESIGN_EQUATIONS)


@design_equation(lambda x: f"ATAN2(3*{x},2)", "section 5 (Manwell 3.7.1)")
def betz_inflow_angle(local_tsr: Any) -> Any:
    """The Betz design's inflow angle phi = atan(2 / (3 lambda_r)) (rad) at local speed ratio
    lambda_r (``local_tsr``), docs/theory.md section 5: tan phi = (1 - a)/lambda_r at a = 1/3,
    a' = 0 (no wake rotation). The formula returns radians (Excel's ATAN2(x, y) is atan(y/x))."""
    return np.arctan2(2.0, 3.0 * local_tsr)


@design_equation(lambda x: f"2/3*ATAN(1/{x})", "section 5 (Manwell eq. 3.105)")
def optimum_inflow_angle(local_tsr: Any) -> Any:
    """The inflow angle of Glauert's optimum rotor with wake rotation, phi = (2/3) atan(1 /
    lambda_r) (rad) at local speed ratio lambda_r (``local_tsr``), docs/theory.md section 5
    (Manwell eq. 3.105): the Schmitz design's angle and the one :func:`glauert_optimum_a`
    solves at. Where an array's lambda_r is 0 it is pi/3 (1/0 = inf, no warning). The
    formula returns radians."""
    with np.errstate(divide="ignore"):
        return (2.0 / 3.0) * np.arctan(1.0 / local_tsr)


def _glauert_optimum_a_formula(x: str) -> str:
    y = f"{x}*TAN({optimum_inflow_angle.formula(x)})"  # lambda_r tan phi at Glauert's optimum
    return f"((5-{y})-SQRT((5-{y})^2-16))/8"


@design_equation(_glauert_optimum_a_formula, "section 5 (Hansen eq. 6.33)")
@renamed_keywords(x="local_tsr")
def glauert_optimum_a(local_tsr: np.ndarray) -> np.ndarray:
    """a of Glauert's optimum rotor at local speed ratio x (``local_tsr``, lambda_r; docs/theory.md
    section 5).

    The root in [1/4, 1/3) of 16a^3 - 24a^2 + a(9 - 3x^2) - 1 + x^2 = 0 (Hansen 2008
    eq. 6.33; x^2 = (1-a)(4a-1)^2 / (1-3a)), in closed form: with the optimum's inflow angle
    phi = (2/3) atan(1/x) and a' = (1-3a)/(4a-1), tan phi = (1-a)/((1+a') x) becomes
    4a^2 + (y - 5)a + 1 = 0, y = x tan phi, so a = ((5 - y) - sqrt((5 - y)^2 - 16)) / 8.
    No cancellation: y < 2/3 keeps the square root above 1.6. (The workbook's Design sheet
    writes ``glauert_optimum_a.formula``.)
    """
    x = np.asarray(local_tsr, dtype=float)
    y = x * np.tan(optimum_inflow_angle(x))
    return ((5.0 - y) - np.sqrt((5.0 - y) ** 2 - 16.0)) / 8.0


@design_equation(lambda a: f"(1-3*{a})/(4*{a}-1)", "section 5 (Manwell eq. 3.108)")
def optimum_tangential_induction(a: Any) -> Any:
    """a' = (1 - 3a)/(4a - 1) (-) of Glauert's optimum rotor at axial induction a, docs/theory.md
    section 5 (Manwell eq. 3.108)."""
    return (1 - 3 * a) / (4 * a - 1)


@design_equation(lambda r, blades, cl, x, sin_phi:
                 f"8*PI()*{r}*{sin_phi}/(3*{blades}*{cl}*{x})", "section 5 (Manwell 3.7.1)")
def betz_ideal_chord(r: Any, blades: Any, cl: Any, x: Any, sin_phi: Any) -> Any:
    """The Betz design's chord c = 8 pi r sin phi / (3 B C_L lambda_r) (m), docs/theory.md
    section 5 (no wake rotation, a = 1/3).

    Parameters
    ----------
    r : array_like
        Station radius (m).
    blades : int
        Number of blades B.
    cl : float
        Design lift coefficient C_L (-).
    x : array_like
        Local speed ratio lambda_r (-).
    sin_phi : array_like
        sin phi of the inflow angle.
    """
    return 8 * np.pi * r * sin_phi / (3 * blades * cl * x)


@design_equation(lambda r, blades, cl, cos_phi:
                 f"8*PI()*{r}*(1-{cos_phi})/({blades}*{cl})",
                 "section 5 (Manwell eq. 3.106)")
def schmitz_ideal_chord(r: Any, blades: Any, cl: Any, cos_phi: Any) -> Any:
    """The Schmitz (Glauert optimum) design's chord c = 8 pi r (1 - cos phi) / (B C_L) (m),
    docs/theory.md section 5. Parameters as :func:`betz_ideal_chord`'s, ``cos_phi`` cos phi."""
    return 8 * np.pi * r * (1 - cos_phi) / (blades * cl)


@design_equation(lambda r, blades, F, sin_phi, a, cn:
                 f"2*PI()*{r}/{blades}*4*{F}*{sin_phi}^2*{a}/((1-{a})*{cn})",
                 "section 5 (Hansen ch. 6)")
def glauert_ideal_chord(r: Any, blades: Any, F: Any, sin_phi: Any, a: Any, cn: Any) -> Any:
    """The Glauert-with-tip-loss-and-drag design's chord (m), docs/theory.md section 5: the
    solidity sigma' = 4 F sin^2 phi a / ((1 - a) C_N) of the element/momentum balance, times
    2 pi r / B.

    Computed as the solidity whose load parameter k (section 3) gives this a (a = k/(1+k)
    turned around, k = a/(1-a), over k per unit solidity), over the solidity per metre of
    chord.

    Parameters
    ----------
    r : array_like
        Station radius (m).
    blades : int
        Number of blades B.
    F : array_like
        Prandtl's tip-loss factor (-).
    sin_phi : array_like
        sin phi of the inflow angle.
    a : array_like
        Axial induction (-).
    cn : array_like
        Normal force coefficient C_N = C_L cos phi + C_D sin phi (-, eq. 5.6).
    """
    sigma = (a / (1 - a)) / load_parameter(1.0, cn, F, sin_phi)
    return sigma / local_solidity(blades, 1.0, r)
