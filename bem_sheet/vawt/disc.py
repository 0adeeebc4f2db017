"""The blade side of a DMST streamtube's disc (docs/theory.md section 8, D1-D2, D5, D8, D10-D12).

The velocities at the disc (D1, D8), the relative velocity and its angle (D2), the blade's
streamwise thrust coefficient (D5), the disc's torque (D10) and the power and thrust
coefficients on an area (:func:`area_power_coefficient`, :func:`area_thrust_coefficient`:
D11-D12, the struts' ST11; formerly ``power_coefficient`` and ``thrust_coefficient``, the
names of the swept-disc coefficients of :mod:`bem_sheet.hawt.rotor_coefficients`). The
struts' elements see the same kinematics (ST1-ST2, :mod:`.struts`):
:func:`tangential_velocity`, :func:`normal_velocity` (W_s, along the strut) and
:func:`relative_speed`.

As in :mod:`bem_sheet.hawt.element`, each function carries its spreadsheet formula as its
attribute ``formula`` (the cells' references, Excel text, -> the cell's formula; an argument
given as None leaves its term out, as the function's default leaves its value unchanged) and
its place in docs/theory.md as ``equation``; :data:`DISC_EQUATIONS` lists them by name. The
solver (:mod:`.dmst`) calls the functions, the VAWT DMST sheets write the formulas and take
their cached values from the functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..deprecation import moved_names, renamed_keywords
from ..equations import equation_registry

#: Every DMST disc equation by name (each a function with ``formula`` and ``equation``).
DISC_EQUATIONS: dict[str, Callable[..., Any]] = {}

_equation = equation_registry(DISC_EQUATIONS)

#: The least V_e / V_inf of an upwind wake (D8): a disc past a_up = 1/2 leaves a trickle.
MIN_WAKE_FRACTION = 1e-6


@_equation(lambda a, v_in: f"(1-{a})*{v_in}", "section 8, D1, D9")
def disc_velocity(a: Any, v_in: Any) -> Any:
    """The velocity at the disc V = (1 - a) V_in (m/s) of the velocity ``v_in`` entering it
    (V_inf upwind, V_e downwind) and its induction ``a`` (D1, D9)."""
    return (1.0 - a) * v_in


@_equation(lambda a, v_inf: f"MAX(1-2*{a},{MIN_WAKE_FRACTION:.6f})*{v_inf}", "section 8, D8")
def wake_velocity(a: Any, v_inf: Any) -> Any:
    """The upwind wake's equilibrium velocity V_e = (1 - 2 a_up) V_inf (m/s), at least
    :data:`MIN_WAKE_FRACTION` V_inf (D8), the velocity entering the downwind disc."""
    return np.maximum(1.0 - 2.0 * a, MIN_WAKE_FRACTION) * v_inf


@_equation(lambda omega, r, v, sin_theta: f"{omega}*{r}-{v}*{sin_theta}",
           "section 8, D1; section 8.3, ST1")
def tangential_velocity(omega: Any, r: Any, v: Any, sin_theta: Any) -> Any:
    """W_t = omega r - V sin theta (m/s), the relative velocity along the blade's path (D1)
    or a strut's chord (ST1), at radius ``r`` (m) of the rotor turning at ``omega`` (rad/s)
    in the flow ``v`` (m/s) at the azimuth of sine ``sin_theta``."""
    return omega * r - v * sin_theta


def _normal_velocity_formula(v: str, cos_theta: str, cos_delta: str | None = None,
                             omega: str | None = None, offset: str | None = None) -> str:
    text = f"{v}*{cos_theta}" + (f"*{cos_delta}" if cos_delta is not None else "")
    return text + (f"-{omega}*{offset}" if offset is not None else "")


@_equation(_normal_velocity_formula, "section 8, D1, D1'; section 8.3, ST1")
def normal_velocity(v: Any, cos_theta: Any, cos_delta: Any = 1.0, omega: Any = None,
                    offset: Any = None) -> Any:
    """W_n = V cos theta cos delta - omega d (m/s), the relative velocity normal to the blade
    (D1; with the quarter chord ``offset`` d (m) ahead of the mount, D1'), or W_s = V cos
    theta along a strut (ST1: ``cos_delta`` 1, no offset)."""
    wn = v * cos_theta * cos_delta
    return wn if offset is None else wn - omega * offset


@_equation(lambda wt, wn: f"SQRT({wt}^2+{wn}^2)", "section 8, D2; section 8.3, ST2")
def relative_speed(wt: Any, wn: Any) -> Any:
    """W = sqrt(W_t^2 + W_n^2) (m/s), D2 (a strut's, ST2, of W_t and W_s)."""
    return np.hypot(wt, wn)


@_equation(lambda wt, wn: f"ATAN2({wt},{wn})", "section 8, D2")
def flow_angle(wt: Any, wn: Any) -> Any:
    """The flow angle alpha = atan2(W_n, W_t) (rad) at the blade, D2 (Excel's ATAN2 takes
    x, y)."""
    return np.arctan2(wn, wt)


def _blade_thrust_formula(blades: str, chord: str, r: str, w: str, v_in: str, cn: str, ct: str,
                          sin_theta: str, cos_theta: str, cos_delta: str | None = None) -> str:
    tilt = f"/{cos_delta}" if cos_delta is not None else ""
    return (f"{blades}*{chord}/(2*PI()*{r})*({w}/{v_in})^2*({cn}*{cos_theta}+{ct}*{sin_theta}"
            f"{tilt})/ABS({cos_theta})")


@_equation(_blade_thrust_formula, "section 8, D5")
def blade_thrust_coefficient(blades: Any, chord: Any, r: Any, w: Any, v_in: Any, cn: Any,
                             ct: Any, sin_theta: Any, cos_theta: Any, cos_delta: Any = 1.0
                             ) -> Any:
    """C_T,blade = B c / (2 pi r) (W / V_in)^2 (C_n cos theta + C_t sin theta / cos delta)
    / |cos theta| (-), D5: the streamwise force of the B blades in the tube over
    (1/2) rho V_in^2 dA (``v_in`` the velocity entering the disc; D9)."""
    return (blades * chord / (2.0 * math.pi * r) * (w / v_in) ** 2
            * (cn * cos_theta + ct * sin_theta / cos_delta) / np.abs(cos_theta))


def _disc_torque_formula(blades: str, dtheta: str, density: str, w: str, chord: str, span: str,
                         ct: str, r: str, cn: str | None = None, offset: str | None = None
                         ) -> str:
    head = f"{blades}*{dtheta}/(2*PI())*0.5*{density}*{w}^2*{chord}*{span}*"
    return head + (f"{ct}*{r}" if offset is None else f"({ct}*{r}+{cn}*{offset})")


@_equation(_disc_torque_formula, "section 8, D10")
def disc_torque(blades: Any, dtheta: Any, density: Any, w: Any, chord: Any, span: Any, ct: Any,
                r: Any, cn: Any = None, offset: Any = None) -> Any:
    """The disc's torque B (dtheta / 2 pi) (1/2) rho W^2 c span C_t r (N m), D10 (``span``
    dz / cos delta, m); with the quarter chord ``offset`` d ahead of the mount (D1') the arm
    is C_t r + C_n d."""
    head = blades * dtheta / (2 * math.pi) * 0.5 * density * w ** 2 * chord * span
    if offset is None:
        return head * ct * r
    return head * (ct * r + cn * offset)


def rotor_torque(torque_up: np.ndarray, torque_dn: np.ndarray) -> np.ndarray:
    """The blades' torque Q (N m) per tip speed ratio, the sum over both halves of every
    tube (D10) of the discs' torques (arrays tip speed ratio x slice x tube); the sheet's
    SUM of its discs' torques takes this as its cached value."""
    return torque_up.sum(axis=(1, 2)) + torque_dn.sum(axis=(1, 2))


@_equation(lambda power_W, density_kg_m3, wind_speed_m_s, area_m2:
           f"{power_W}/(0.5*{density_kg_m3}*{wind_speed_m_s}^2*{area_m2}*{wind_speed_m_s})",
           "section 8, D11; section 8.3, ST11")
@renamed_keywords(power="power_W", density="density_kg_m3", v="wind_speed_m_s", area="area_m2")
def area_power_coefficient(power_W: Any, density_kg_m3: Any, wind_speed_m_s: Any,
                           area_m2: Any) -> Any:
    """The power coefficient on an area, Cp = P / ((1/2) rho V_inf^3 A) (-): D11 (the
    blades', on the rotor's frontal area or a slice's), ST11 (the struts').

    Unlike :func:`bem_sheet.hawt.rotor_coefficients.power_coefficient` (the swept disc pi R^2
    of a radius) it takes the area itself. Formerly ``disc.power_coefficient``, whose name
    and keywords (``power``, ``density``, ``v``, ``area``) still work for one minor version,
    with a DeprecationWarning.

    Parameters
    ----------
    power_W : array_like
        The power P = omega Q (W).
    density_kg_m3 : array_like
        The fluid's density rho (kg/m^3; water in a tank).
    wind_speed_m_s : array_like
        The free stream V_inf (m/s).
    area_m2 : array_like
        The area A (m^2).
    """
    return power_W / (0.5 * density_kg_m3 * wind_speed_m_s ** 2 * area_m2 * wind_speed_m_s)


@_equation(lambda thrust_N, density_kg_m3, wind_speed_m_s, area_m2:
           f"{thrust_N}/(0.5*{density_kg_m3}*{wind_speed_m_s}^2*{area_m2})",
           "section 8, D12; section 8.3, ST11")
@renamed_keywords(thrust="thrust_N", density="density_kg_m3", v="wind_speed_m_s",
                  area="area_m2")
def area_thrust_coefficient(thrust_N: Any, density_kg_m3: Any, wind_speed_m_s: Any,
                            area_m2: Any) -> Any:
    """The thrust coefficient on an area, Ct = T / ((1/2) rho V_inf^2 A) (-) of the
    streamwise force T: D12, ST11 (the struts').

    Unlike :func:`bem_sheet.hawt.rotor_coefficients.thrust_coefficient` (the swept disc
    pi R^2 of a radius) it takes the area itself. Formerly ``disc.thrust_coefficient``, whose
    name and keywords (``thrust``, ``density``, ``v``, ``area``) still work for one minor
    version, with a DeprecationWarning.

    Parameters
    ----------
    thrust_N : array_like
        The streamwise force T (N).
    density_kg_m3, wind_speed_m_s, area_m2 : array_like
        As :func:`area_power_coefficient`'s (kg/m^3, m/s, m^2).
    """
    return thrust_N / (0.5 * density_kg_m3 * wind_speed_m_s ** 2 * area_m2)


@_equation(lambda torque_Nm, density_kg_m3, wind_speed_m_s, area_m2, radius_m:
           f"{torque_Nm}/(0.5*{density_kg_m3}*{wind_speed_m_s}^2*{area_m2}*{radius_m})",
           "section 8, D11")
def area_torque_coefficient(torque_Nm: Any, density_kg_m3: Any, wind_speed_m_s: Any,
                            area_m2: Any, radius_m: Any) -> Any:
    """The torque coefficient on an area, Cq = Q / ((1/2) rho V_inf^2 A R) (-), with the
    rotor's equatorial radius R: Cp / x (D11).

    Parameters
    ----------
    torque_Nm : array_like
        The rotor's torque Q (N m).
    density_kg_m3, wind_speed_m_s, area_m2 : array_like
        As :func:`area_power_coefficient`'s (kg/m^3, m/s, m^2).
    radius_m : array_like
        The equatorial radius R (m).
    """
    return torque_Nm / (0.5 * density_kg_m3 * wind_speed_m_s ** 2 * area_m2 * radius_m)


@_equation(lambda density_kg_m3, area_m2, v_inf, ct_up, v_e, ct_down:
           f"0.5*{density_kg_m3}*{area_m2}*({v_inf}^2*{ct_up}+{v_e}^2*{ct_down})",
           "section 8, D12")
def tube_thrust(density_kg_m3: Any, area_m2: Any, v_inf: Any, ct_up: Any, v_e: Any,
                ct_down: Any) -> Any:
    """A streamtube's streamwise force (N), its two discs' together (D12's sum):
    (1/2) rho A (V_inf^2 C_T,up + V_e^2 C_T,down), of the tube's frontal area A (m^2), the
    free stream V_inf and the wake V_e (m/s, D8) and the blades' thrust coefficients on the
    upwind and downwind discs (D5, -)."""
    return 0.5 * density_kg_m3 * area_m2 * (v_inf ** 2 * ct_up + v_e ** 2 * ct_down)


#: Functions renamed here (old name -> new), the old names kept for one minor version.
RENAMED = {"power_coefficient": "area_power_coefficient",
           "thrust_coefficient": "area_thrust_coefficient"}
__getattr__ = moved_names(__name__, {old: f"{__name__}:{new}" for old, new in RENAMED.items()})

__all__ = ["DISC_EQUATIONS", "MIN_WAKE_FRACTION", "RENAMED", "area_power_coefficient",
           "area_thrust_coefficient", "area_torque_coefficient", "blade_thrust_coefficient",
           "disc_torque", "disc_velocity", "flow_angle", "normal_velocity", "relative_speed",
           "rotor_torque", "tangential_velocity", "tube_thrust", "wake_velocity"]
