"""The rotor's coefficients, each written once (docs/theory.md section 1, eqs 2.1, 2.2, 5.15,
5.16).

The power, thrust and torque of the rotor made dimensionless by the wind through its swept
disc: CP = P / ((1/2) rho A V^3), CT = T / ((1/2) rho A V^2) and CQ = Q / ((1/2) rho A V^2 R),
A = pi R^2, and the wind's power (1/2) rho A V^3 itself. R is the swept radius (R cos(precone),
eq. G10, on a coned rotor; the tip radius on a flat one).

The solver's totals (:func:`.problem.rotor_totals`), the derivative passes
(:mod:`.gradients`, whose coefficients' derivatives (eq. 10.5) divide the loads' derivatives
by the same normaliser, and :mod:`.gradient_forward`), the controller's Betz screen
(:mod:`.control`) and the sheets (BEM.Basic, BEM.Refined, Jacobian) all evaluate these
functions. They are written with Python's operators only, so that they run on floats, on numpy
arrays and on the forward-mode numbers (:class:`bem_sheet.numerics.dual.Dual`,
:class:`bem_sheet.numerics.jet.Jet`); each is linear in the load, so the coefficient of a
load's derivative is the derivative of the load's coefficient at fixed R and V.

Each function carries its spreadsheet formula as ``formula`` (its arguments' references, Excel
text, each a cell, a name or a parenthesised expression; a product also serves as the load)
and ``equation`` (its place in docs/theory.md), as :mod:`.element`'s do;
:data:`ROTOR_EQUATIONS` lists them by name.

The arguments carry their units (``power_W``, ``air_density_kg_m3``, ``radius_m``,
``wind_speed_m_s``); the former keywords ``power``, ``thrust``, ``torque``, ``rho``,
``radius`` and ``wind_speed`` still work for one minor version, with a DeprecationWarning
(:func:`.renamed.renamed_keywords`). Every caller passes them by position.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..equations import equation_registry

#: Every rotor-coefficient equation by name (each a function with ``formula`` and ``equation``).
ROTOR_EQUATIONS: dict[str, Callable[..., Any]] = {}

_equation = equation_registry(ROTOR_EQUATIONS)

#: The former keyword names (old -> new) every function here still takes, with a warning.
_OLD_KEYWORDS = {"rho": "air_density_kg_m3", "radius": "radius_m",
                 "wind_speed": "wind_speed_m_s"}


def _disc_force(air_density_kg_m3: Any, radius_m: Any, wind_speed_m_s: Any) -> Any:
    """(1/2) rho V^2 pi R^2 (N): the dynamic pressure of the wind on the swept disc, in the
    order of operations every coefficient shares (so that each gives the same bits)."""
    return 0.5 * air_density_kg_m3 * (np.pi * radius_m**2) * wind_speed_m_s**2


@_equation(lambda air_density_kg_m3, radius_m, wind_speed_m_s:
           f"0.5*{air_density_kg_m3}*PI()*{radius_m}^2*{wind_speed_m_s}^3", "eq. 2.1")
@renamed_keywords(**_OLD_KEYWORDS)
def wind_power(air_density_kg_m3: Any, radius_m: Any, wind_speed_m_s: Any) -> Any:
    """The power of the wind through the swept disc, (1/2) rho pi R^2 V^3 (W), the normaliser
    of CP (eq. 2.1).

    Parameters
    ----------
    air_density_kg_m3 : float
        Air density rho (kg/m^3).
    radius_m : array_like
        Swept radius R (m).
    wind_speed_m_s : array_like
        Wind speed V (m/s).
    """
    return _disc_force(air_density_kg_m3, radius_m, wind_speed_m_s) * wind_speed_m_s


@_equation(lambda power_W, air_density_kg_m3, radius_m, wind_speed_m_s:
           f"{power_W}/(0.5*{air_density_kg_m3}*PI()*{radius_m}^2*{wind_speed_m_s}^3)",
           "eqs 2.1, 5.15")
@renamed_keywords(power="power_W", **_OLD_KEYWORDS)
def power_coefficient(power_W: Any, air_density_kg_m3: Any, radius_m: Any,
                      wind_speed_m_s: Any) -> Any:
    """CP = P / ((1/2) rho pi R^2 V^3) (-), eqs 2.1 and 5.15.

    Parameters
    ----------
    power_W : array_like
        Rotor power P = omega Q (W), or its derivative.
    air_density_kg_m3, radius_m, wind_speed_m_s
        As :func:`wind_power`'s (kg/m^3, m, m/s).
    """
    return power_W / wind_power(air_density_kg_m3, radius_m, wind_speed_m_s)


@_equation(lambda thrust_N, air_density_kg_m3, radius_m, wind_speed_m_s:
           f"{thrust_N}/(0.5*{air_density_kg_m3}*PI()*{radius_m}^2*{wind_speed_m_s}^2)",
           "eqs 2.2, 5.16")
@renamed_keywords(thrust="thrust_N", **_OLD_KEYWORDS)
def thrust_coefficient(thrust_N: Any, air_density_kg_m3: Any, radius_m: Any,
                       wind_speed_m_s: Any) -> Any:
    """CT = T / ((1/2) rho pi R^2 V^2) (-), eqs 2.2 and 5.16.

    Parameters
    ----------
    thrust_N : array_like
        Rotor thrust T (N), or its derivative.
    air_density_kg_m3, radius_m, wind_speed_m_s
        As :func:`wind_power`'s (kg/m^3, m, m/s).
    """
    return thrust_N / _disc_force(air_density_kg_m3, radius_m, wind_speed_m_s)


@_equation(lambda torque_Nm, air_density_kg_m3, radius_m, wind_speed_m_s:
           f"{torque_Nm}/(0.5*{air_density_kg_m3}*PI()*{radius_m}^3*{wind_speed_m_s}^2)",
           "section 1 (CQ = CP/lambda)")
@renamed_keywords(torque="torque_Nm", **_OLD_KEYWORDS)
def torque_coefficient(torque_Nm: Any, air_density_kg_m3: Any, radius_m: Any,
                       wind_speed_m_s: Any) -> Any:
    """CQ = Q / ((1/2) rho pi R^2 V^2 R) = CP / lambda (-), docs/theory.md section 1.

    Parameters
    ----------
    torque_Nm : array_like
        Rotor torque Q (N m), or its derivative.
    air_density_kg_m3, radius_m, wind_speed_m_s
        As :func:`wind_power`'s (kg/m^3, m, m/s).
    """
    return torque_Nm / (_disc_force(air_density_kg_m3, radius_m, wind_speed_m_s) * radius_m)
