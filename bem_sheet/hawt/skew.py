"""Skewed inflow: the Pitt-Peters / Glauert azimuthal redistribution of the axial induction
(AeroDyn v15 ``SkewMod = 2``, Pitt/Peters; docs/theory.md section 9.6).

In yaw or tilt the wake leaves the rotor at the skew angle chi, and the induced velocity is
larger on the side of the disc under the skewed wake (the downwind side) than on the other.
The uniform-induction BEM of each element (solved as in sections 1-7) is corrected after
the solve, as AeroDyn does::

    cos chi_0 = cos(gamma) cos(Theta)                      (9.9)  inflow skew: yaw gamma, tilt Theta
    chi = (0.6 a + 1) chi_0                                (9.10) wake skew (Burton et al.)
    a_skew = a [1 + (15 pi / 32) (r / R) tan(chi / 2) cos(psi_d)]   (9.11)

psi_d is the blade's azimuth from the most downwind position, the azimuth at which the
blade points along the in-plane component of the wind: with the wind's radial component
at azimuth psi, V_r(psi) = V (cos gamma sin Theta cos psi + sin gamma sin psi) (eq. G7's
factor of sin cone), cos psi_d = V_r(psi) / (V sin chi_0)  (9.12). The element's inflow
angle and loads then follow from (a_skew, a') through Swift's chain (kernel.element_state),
so they no longer satisfy that element's momentum balance exactly, as in AeroDyn.
With no yaw and no tilt chi_0 = 0 and nothing is changed.

As in :mod:`bem_sheet.hawt.element`, eqs 9.10-9.12 are each one function carrying its
spreadsheet formula as ``formula`` (the cells' references, Excel text, -> the cell's formula)
and its place in docs/theory.md as ``equation``; :data:`PITT_PETERS_EQUATIONS` lists them.
The solver (:func:`correct_solution`) calls the functions, the BEM sheets write the formulas.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..equations import equation_registry
from ..numerics.dual import sin_cos
from .element import value
from .geometry import radial_wind_factor

#: The Pitt-Peters factor of eq. 9.11 (AeroDyn's 15 pi / 32).
PITT_PETERS_FACTOR = 15.0 * math.pi / 32.0
#: Burton et al.'s wake-skew growth with induction, chi = (1 + 0.6 a) chi_0 (eq. 9.10).
WAKE_SKEW_SLOPE = 0.6

#: Every Pitt-Peters equation by name (each a function with ``formula`` and ``equation``).
PITT_PETERS_EQUATIONS: dict[str, Callable[..., Any]] = {}
_equation = equation_registry(PITT_PETERS_EQUATIONS)


@_equation(lambda yaw_deg, tilt_deg: f"COS(RADIANS({yaw_deg}))*COS(RADIANS({tilt_deg}))",
           "eq. 9.9")
def inflow_skew_cosine(yaw_rad: Any, tilt_rad: Any) -> Any:
    """cos chi_0 = cos gamma cos Theta (-), eq. 9.9: the cosine of the angle between the wind
    and the shaft, of the yaw gamma and tilt Theta (rad; floats, arrays or forward-mode
    numbers: the gradients differentiate this same function). ``formula(yaw_deg, tilt_deg)``
    takes the cells in degrees."""
    _, cos_yaw = sin_cos(yaw_rad)
    _, cos_tilt = sin_cos(tilt_rad)
    return cos_yaw * cos_tilt


def _inflow_skew_formula(yaw_deg: str, tilt_deg: str) -> str:
    return f"DEGREES(ACOS({inflow_skew_cosine.formula(yaw_deg, tilt_deg)}))"


@_equation(_inflow_skew_formula, "eq. 9.9")
def inflow_skew(yaw_deg: float, tilt_deg: float) -> float:
    """chi_0 (rad), the angle between the wind and the shaft (eq. 9.9):
    acos(:func:`inflow_skew_cosine`). ``formula(yaw_deg, tilt_deg)`` gives it in degrees."""
    c = inflow_skew_cosine(math.radians(yaw_deg), math.radians(tilt_deg))
    return math.acos(min(1.0, max(-1.0, c)))


def _cos_downwind_azimuth_formula(azimuth_deg: str, yaw_deg: str, tilt_deg: str,
                                  chi0_deg: str) -> str:
    g, t, az = (f"RADIANS({x})" for x in (yaw_deg, tilt_deg, azimuth_deg))
    return (f"IF({chi0_deg}=0,0,(COS({g})*SIN({t})*COS({az})+SIN({g})*SIN({az}))"
            f"/SIN(RADIANS({chi0_deg})))")


@_equation(_cos_downwind_azimuth_formula, "eq. 9.12")
def cos_downwind_azimuth(azimuth: np.ndarray, yaw_deg: float, tilt_deg: float) -> np.ndarray:
    """cos psi_d of eq. 9.12 (-) at blade azimuth ``azimuth`` (rad, 0 = blade up) in the yaw
    and tilt (deg); zeros without skew. ``formula(azimuth_deg, yaw_deg, tilt_deg,
    chi0_deg)`` takes the cells in degrees, chi_0 (eq. 9.9) among them."""
    s = math.sin(inflow_skew(yaw_deg, tilt_deg))
    if s == 0.0:
        return np.zeros_like(np.asarray(azimuth, float))
    return radial_wind_factor(azimuth, math.radians(tilt_deg), math.radians(yaw_deg)) / s


@_equation(lambda a, chi0: f"({WAKE_SKEW_SLOPE!r}*{a}+1)*{chi0}", "eq. 9.10")
def wake_skew_angle(a: Any, chi0: Any) -> Any:
    """The wake skew angle chi = (1 + 0.6 a) chi_0 (rad, as ``chi0``; docs/theory.md
    eq. 9.10), on numpy arrays and forward-mode numbers."""
    return (WAKE_SKEW_SLOPE * a + 1.0) * chi0


def _pitt_peters_induction_formula(a: str, r_over_R: str, cos_psi_d: str, chi0: str,
                                   chi: str | None = None) -> str:
    chi = chi if chi is not None else wake_skew_angle.formula(a, chi0)
    return f"{a}*(1+{PITT_PETERS_FACTOR!r}*{r_over_R}*TAN(({chi})/2)*{cos_psi_d})"


@_equation(_pitt_peters_induction_formula, "eqs 9.10-9.11")
def pitt_peters_induction(a: Any, r_over_R: Any, cos_psi_d: Any, chi0: Any,
                          radial_wind: Any = None) -> Any:
    """a_skew = a [1 + (15 pi / 32) (r / R) tan(chi / 2) cos psi_d] (-), eq. 9.11 with the
    wake skew chi = (0.6 a + 1) chi_0 of eq. 9.10 (:func:`wake_skew_angle`).
    ``formula(a, r_over_R, cos_psi_d, chi0, chi=None)`` (chi_0 and chi in rad) writes the
    cos psi_d form; ``chi``, the wake skew's cell, replaces its formula inline.

    Parameters
    ----------
    a : array_like or Dual or Jet
        The axial induction of the uniform-induction solution (-).
    r_over_R : array_like or Dual or Jet
        The element's radius over the tip radius (-).
    cos_psi_d : array_like or None
        cos psi_d of eq. 9.12 (-); unused when ``radial_wind`` is given.
    chi0 : float or Dual or Jet
        The inflow skew chi_0 (rad), eq. 9.9.
    radial_wind : array_like or Dual or Jet, optional
        sin chi_0 cos psi_d = V_r(psi) / V (-) instead of cos psi_d: the form the
        derivative passes use, which stays differentiable at chi_0 = 0, where
        tan(chi / 2) / sin chi_0 -> (0.6 a + 1) / 2.

    Returns
    -------
    array_like or Dual or Jet
        a_skew (-), on numpy arrays or forward-mode numbers alike.
    """
    wake = WAKE_SKEW_SLOPE * a + 1.0
    if radial_wind is None:
        skew = PITT_PETERS_FACTOR * r_over_R * np.tan(0.5 * wake_skew_angle(a, chi0)) * cos_psi_d
    elif np.all(value(chi0) == 0.0):
        skew = PITT_PETERS_FACTOR * r_over_R * (radial_wind * (0.5 * wake))
    else:
        skew = PITT_PETERS_FACTOR * r_over_R * (np.tan(0.5 * wake * chi0) * radial_wind
                                                / np.sin(chi0))
    return a * (1.0 + skew)


def correct_solution(sol: Any, problem: Any, sectors: int, sections: int, yaw_deg: float,
                     tilt_deg: float) -> Any:
    """The solved elements (a solvers.ElementSolution of ``problem``, laid out point, sector,
    element as problem.build_problem does) with a replaced by eq. 9.11 and the state
    recomputed from (a_skew, a') (kernel.element_state). Unchanged without skew
    (chi_0 = 0). yaw and tilt in deg."""
    from dataclasses import replace

    from .geometry import sector_azimuths
    from .kernel import element_state

    chi0 = inflow_skew(yaw_deg, tilt_deg)
    if chi0 == 0.0:
        return sol
    sector = (np.arange(problem.size) // sections) % sectors
    cos_psi = cos_downwind_azimuth(sector_azimuths(sectors)[sector], yaw_deg, tilt_deg)
    a = pitt_peters_induction(sol.state.a, problem.r / problem.tip_radius, cos_psi, chi0)
    state = element_state(a, sol.state.a_prime, problem)
    finite = np.all([np.isfinite(v) for v in state.arrays().values()], axis=0)
    return replace(sol, state=state, converged=sol.converged & finite)
