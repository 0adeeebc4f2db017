"""Rotational augmentation (stall delay) of the 2-D polars: docs/theory.md section 9.

On a rotating blade the inboard sections keep lift past the 2-D stall angle (the
boundary layer is pumped outward and thinned by the Coriolis and centrifugal forces).
The three models here correct the 2-D lift and drag of each element as a function of its
chord ratio c/r (and, where the model says so, of the rotor's speed ratio or the section's
angle to the rotor plane), all in the one form

    C_L,3D = C_L,2D + f_L w(alpha) (C_L,lin - C_L,2D)                       (9.1)
    C_D,3D = C_D,2D + g_D w(alpha) (C_D,2D - C_D,0)                          (9.2)

with C_L,lin = m (alpha - alpha_0) the 2-D polar's linear lift (9.3), C_D,0 its drag at
alpha_0, and w(alpha) the angle-of-attack window (9.4):

* ``snel`` -- Snel, Houwink & Bosschers (1994), ECN-C--93-052: f_L = 3 (c/r)^2 (9.5);
  lift only (g_D = 0).
* ``du-selig`` -- Du & Selig (1998), AIAA-98-0021: f_L (9.6) and f_D (9.7) with
  Lambda = Omega R / sqrt(V^2 + (Omega R)^2) and a = b = d = 1, C_L,lin their potential
  lift 2 pi (alpha - alpha_0) (with the polar's alpha_0); drag reduced,
  g_D = -f_D; f_L, f_D held at zero where the formula turns negative (small c/r,
  outboard), as the welib / openfast_toolbox ``Polar.correction3D`` does.
* ``chaviaropoulos-hansen`` -- Chaviaropoulos & Hansen (2000), J. Fluids Eng. 122,
  330-336: f_L = g_D = a (c/r)^h cos^n(theta), a = 2.2, h = 1.3, n = 4 (9.8), theta the
  section's angle to the rotor plane (twist + pitch).

Every factor is zero at c/r = 0; each model fades towards the tip through its c/r
dependence (and Du-Selig through its exponent R/(Lambda r)), none with an explicit cut.
Everything is an array operation on the elements (no Python loop per element).

As in :mod:`bem_sheet.hawt.element`, each equation is one function carrying its spreadsheet
formula as its attribute ``formula`` (the cells' references, Excel text, -> the cell's
formula) and its place in docs/theory.md as ``equation``; :data:`STALL_DELAY_EQUATIONS`
lists them by name. The solver (:func:`element_constants`, :func:`apply`) calls the
functions, the BEM sheets write their formulas (:mod:`bem_sheet.sheets.bem_formulas`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..equations import equation_registry
from ..model.case import STALL_DELAY
from ..model.lookup import wrap_deg
from ..numerics.dual import Dual

#: The switch values of ``[model] stall_delay`` (defined with the case's other model names).
MODELS = STALL_DELAY

#: Snel et al. (1994): f_L = SNEL_A (c/r)^2 (eq. 9.5).
SNEL_A = 3.0
#: Du & Selig (1998): the constants a, b, d of eqs 9.6-9.7 (their recommended values, 1).
DU_SELIG_A = 1.0
DU_SELIG_B = 1.0
DU_SELIG_D = 1.0
#: Du & Selig's 1.6 / 0.1267 and their 1/(2 pi) (eqs 9.6-9.7).
DU_SELIG_K = 1.6 / 0.1267
#: Du & Selig's reference lift is the potential-flow C_L,p = 2 pi (alpha - alpha_0) (per rad),
#: the slope their 1/(2 pi) in eqs 9.6-9.7 normalises by (eq. 9.3 with m = 2 pi).
DU_SELIG_SLOPE = 2.0 * math.pi
#: Chaviaropoulos & Hansen (2000): a (c/r)^h cos^n(theta) (eq. 9.8), a = 2.2, h = 1.3, n = 4, the
#: paper's constants as quoted with its citation in kegiljarhus/pyBEMT pull request #3 (the
#: paper itself not read here: docs/theory.md section 9.4).
CH_A = 2.2
CH_H = 1.3
CH_N = 4.0
#: The 2-D linear lift is fitted by least squares over this range of alpha (deg), as
#: WISDEM's correction3D (alpha_linear_min, alpha_linear_max) does (eq. 9.3).
LINEAR_RANGE_DEG = (-5.0, 5.0)
#: The angle of maximum 2-D lift, up to which the correction is applied in full (AirfoilPrep's
#: alpha_max_corr, as welib's / openfast_toolbox's correction3D takes it when not given), is looked for in
#: this range of alpha (deg); the fade ((90 - alpha)/(90 - alpha_max))^2 follows (eq. 9.4).
ALPHA_MAX_RANGE_DEG = (0.0, 30.0)

#: Every stall-delay equation by name (each a function with ``formula`` and ``equation``).
STALL_DELAY_EQUATIONS: dict[str, Callable[..., Any]] = {}
_equation = equation_registry(STALL_DELAY_EQUATIONS)


def linear_lift(airfoil) -> tuple[float, float, float, float]:
    """(m per rad, alpha_0 in deg, C_D at alpha_0, alpha_max in deg) of a 2-D polar (eq. 9.3):
    the least-squares line through C_L at the table's angles in :data:`LINEAR_RANGE_DEG` (for
    an analytic airfoil, 11 even angles there), and the angle of maximum C_L in
    :data:`ALPHA_MAX_RANGE_DEG` (eq. 9.4). A polar without lift (the root cylinder) gives
    m = 0, alpha_0 = 0: its correction is zero."""
    a_lo, a_hi = ALPHA_MAX_RANGE_DEG
    alpha = getattr(airfoil, "alpha_deg", None)
    grid = alpha[(alpha >= a_lo) & (alpha <= a_hi)] if alpha is not None else np.zeros(0)
    grid = np.union1d(grid, np.linspace(a_lo, a_hi, 301))
    alpha_max = float(grid[np.argmax(airfoil.coefficients(grid)[0])])
    lo, hi = LINEAR_RANGE_DEG
    alpha = getattr(airfoil, "alpha_deg", None)
    pts = alpha[(alpha >= lo) & (alpha <= hi)] if alpha is not None else np.zeros(0)
    if pts.size < 2:
        pts = np.linspace(lo, hi, 11)
    cl, _ = airfoil.coefficients(pts)
    slope_deg, intercept = np.polyfit(pts, cl, 1)
    if abs(slope_deg) < 1e-9:
        return 0.0, 0.0, float(airfoil.coefficients(np.array([0.0]))[1][0]), alpha_max
    alpha0 = -intercept / slope_deg
    cd0 = float(airfoil.coefficients(np.array([alpha0]))[1][0])
    return float(np.degrees(slope_deg)), float(alpha0), cd0, alpha_max


def _floats(x):
    """x as a float array; a dual number (numerics.dual, which carries derivatives through
    numpy's ufuncs: docs/theory.md section 10) is kept as it is."""
    return x if isinstance(x, Dual) else np.asarray(x, float)


# --------------------------------------------------------------------------- f_L and g_D


@_equation(lambda omega, tip_radius, wind_speed:
           f"{omega}*{tip_radius}/SQRT({wind_speed}^2+({omega}*{tip_radius})^2)",
           "eqs 9.6-9.7")
def du_selig_speed_ratio(omega_rad_s: Any, tip_radius_m: Any, wind_speed_m_s: Any) -> Any:
    """Du & Selig's speed ratio Lambda = Omega R / sqrt(V^2 + (Omega R)^2) (-), eqs 9.6-9.7.

    Parameters
    ----------
    omega_rad_s : array_like or Dual or Jet
        The rotor speed Omega (rad/s).
    tip_radius_m : float or Dual or Jet
        The tip radius R (m).
    wind_speed_m_s : array_like or Dual or Jet
        The wind speed V (m/s).

    Returns
    -------
    array_like or Dual or Jet
        Lambda (-), on numpy arrays and forward-mode numbers alike.
    """
    omega_r = omega_rad_s * tip_radius_m
    return omega_r / np.hypot(wind_speed_m_s, omega_r)


@_equation(lambda speed_ratio, r_over_R: f"{DU_SELIG_D!r}/(({speed_ratio})*({r_over_R}))",
           "eqs 9.6-9.7")
def du_selig_exponent(speed_ratio: Any, r_over_R: Any) -> Any:
    """Du & Selig's exponent d R / (Lambda r) (-) of f_L (eq. 9.6; half of it in f_D, eq.
    9.7), of the speed ratio Lambda (:func:`du_selig_speed_ratio`) and r / R (-)."""
    return DU_SELIG_D / (speed_ratio * r_over_R)


def _du_selig_factor_formula(c_over_r: str, exponent: str) -> str:
    p = f"{c_over_r}^({exponent})"
    return (f"MAX(({DU_SELIG_K!r}*{c_over_r}*({DU_SELIG_A!r}-{p})/({DU_SELIG_B!r}+{p})-1)"
            f"/(2*PI()),0)")


@_equation(_du_selig_factor_formula, "eqs 9.6-9.7")
def du_selig_factor(c_over_r: Any, exponent: Any) -> Any:
    """Du & Selig's factor max((1/(2 pi)) [(1.6/0.1267) (c/r) (a - (c/r)^e) / (b + (c/r)^e)
    - 1], 0) (-): f_L with the exponent e = d R / (Lambda r) (eq. 9.6), f_D with e / 2
    (eq. 9.7; g_D = -f_D), held at zero where it turns negative."""
    p = c_over_r ** exponent
    return np.maximum((DU_SELIG_K * c_over_r * (DU_SELIG_A - p) / (DU_SELIG_B + p) - 1.0)
                      / (2.0 * math.pi), 0.0)


@_equation(lambda c_over_r: f"{SNEL_A!r}*{c_over_r}^2", "eq. 9.5")
def snel_lift_factor(c_over_r: Any) -> Any:
    """Snel et al.'s f_L = 3 (c/r)^2 (-), eq. 9.5, of the chord ratio c/r (-)."""
    return SNEL_A * c_over_r ** 2


@_equation(lambda c_over_r, theta_deg:
           f"{CH_A!r}*{c_over_r}^{CH_H!r}*COS(RADIANS({theta_deg}))^{CH_N!r}", "eq. 9.8")
def chaviaropoulos_hansen_factor(c_over_r: Any, theta_deg: Any) -> Any:
    """Chaviaropoulos & Hansen's f_L = g_D = a (c/r)^h cos^n(theta) (-), eq. 9.8, of the
    chord ratio c/r (-) and the section's angle theta (deg) to the rotor plane."""
    return CH_A * c_over_r ** CH_H * np.cos(np.radians(theta_deg)) ** CH_N


def _switch(model: str, branches: dict[str, str]) -> str:
    """IF(model="name", text, ...) over ``branches``, 0 for every other model."""
    text = "0"
    for name, branch in reversed(branches.items()):
        text = f'IF({model}="{name}",{branch},{text})'
    return text


def _factors_formula(model: str, c_over_r: str, r_over_R: str, speed_ratio: str,
                     theta_deg: str, f_l: str | None = None) -> tuple[str, str]:
    expo = du_selig_exponent.formula(speed_ratio, r_over_R)
    ch = chaviaropoulos_hansen_factor.formula(c_over_r, theta_deg)
    lift = {"snel": snel_lift_factor.formula(c_over_r),
            "du-selig": du_selig_factor.formula(c_over_r, expo), "chaviaropoulos-hansen": ch}
    drag = {"du-selig": "-" + du_selig_factor.formula(c_over_r, f"0.5*{expo}"),
            "chaviaropoulos-hansen": f_l if f_l is not None else ch}
    return _switch(model, lift), _switch(model, drag)


@_equation(_factors_formula, "eqs 9.5-9.8")
def factors(model: str, c_over_r: np.ndarray, r_over_R: np.ndarray, speed_ratio: np.ndarray,
            theta_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(f_L, g_D) of eqs 9.1-9.2 for each element (-), as the model ``model`` gives them
    (eqs 9.5-9.8; zeros for "none").

    ``c_over_r`` chord / radius, ``r_over_R`` radius / tip radius, ``speed_ratio`` Du &
    Selig's Lambda = Omega R / sqrt(V^2 + (Omega R)^2) (:func:`du_selig_speed_ratio`),
    ``theta_deg`` the section's angle to the rotor plane (twist + pitch, deg).
    ``formula(model, c_over_r, r_over_R, speed_ratio, theta_deg, f_l=None)`` is (f_L, g_D)
    as text switched on the model's cell ``model``; ``f_l``, the f_L cell, is Chaviaropoulos
    & Hansen's g_D (their formula inline without it).
    """
    c_over_r = _floats(c_over_r)
    zero = np.zeros(np.shape(c_over_r))
    if model == "none":
        return zero, zero
    if model == "snel":  # eq. 9.5
        return snel_lift_factor(c_over_r), zero
    if model == "du-selig":  # eqs 9.6 and 9.7
        expo = du_selig_exponent(_floats(speed_ratio), _floats(r_over_R))
        return du_selig_factor(c_over_r, expo), -du_selig_factor(c_over_r, 0.5 * expo)
    if model == "chaviaropoulos-hansen":  # eq. 9.8
        f = chaviaropoulos_hansen_factor(c_over_r, _floats(theta_deg))
        return f, f
    raise ValueError(f"unknown stall-delay model {model!r}; allowed: {', '.join(MODELS)}")


# --------------------------------------------------------------------------- eqs 9.1-9.4


#: alpha wrapped to [-180, 180) deg, as the polar lookup (model.airfoil.wrap_deg, whose
#: ``formula`` is the sheets' MOD(alpha + 180, 360) - 180).
wrap = wrap_deg


def _window_formula(alpha_deg: str, alpha0_deg: str, alpha_max_deg: str) -> str:
    x = f"({wrap_deg.formula(alpha_deg)})"
    return (f"IF(AND({x}>={alpha0_deg},{x}<=90),IF({x}<={alpha_max_deg},1,"
            f"((90-{x})/(90-{alpha_max_deg}))^2),0)")


@_equation(_window_formula, "eq. 9.4")
def window(alpha_deg: np.ndarray, alpha0_deg: np.ndarray, alpha_max_deg: np.ndarray
           ) -> np.ndarray:
    """w(alpha) of eq. 9.4 (AirfoilPrep's): 1 for alpha_0 <= alpha <= alpha_max,
    ((90 - alpha)/(90 - alpha_max))^2 from alpha_max to 90 deg, 0 below alpha_0 and past
    90 deg (alpha wrapped to [-180, 180)). Angles in deg."""
    a = wrap(alpha_deg)
    fade = ((90.0 - a) / (90.0 - alpha_max_deg)) ** 2
    w = np.where(a <= alpha_max_deg, 1.0, fade)
    return np.where((a >= alpha0_deg) & (a <= 90.0), w, 0.0)


@_equation(lambda model, slope: f'IF({model}="du-selig",IF({slope}<>0,2*PI(),0),{slope})',
           "eqs 9.3, 9.6")
def reference_slope(model: str, slope_per_rad: Any) -> Any:
    """The slope m (per rad) of the linear lift C_L,lin (eq. 9.3) the model corrects
    towards: the 2-D polar's fitted slope (:func:`linear_lift`), or Du & Selig's potential
    lift 2 pi (:data:`DU_SELIG_SLOPE`; 0 where the polar has no lift). ``formula(model,
    slope)`` switches on the model's cell ``model``."""
    if model == "du-selig":  # Du & Selig's C_L,p = 2 pi (alpha - alpha_0), the 2 pi of eq. 9.6
        return np.where(slope_per_rad != 0.0, DU_SELIG_SLOPE, 0.0)
    return slope_per_rad


@_equation(lambda slope, alpha_deg, alpha0_deg: f"{slope}*RADIANS({alpha_deg}-{alpha0_deg})",
           "eq. 9.3")
def linear_lift_coefficient(slope_per_rad: Any, alpha_deg: Any, alpha0_deg: Any) -> Any:
    """C_L,lin = m (alpha - alpha_0) (-), eq. 9.3: the slope m (per rad,
    :func:`reference_slope`), alpha and alpha_0 in deg (alpha as wrapped by :func:`wrap`)."""
    return slope_per_rad * np.radians(alpha_deg - alpha0_deg)


@_equation(lambda f_l, w, cl_lin, cl: f"{f_l}*{w}*({cl_lin}-{cl})", "eq. 9.1")
def lift_increment(f_l: Any, w: Any, cl_lin: Any, cl_2d: Any) -> Any:
    """Delta C_L = f_L w (C_L,lin - C_L,2D) (-), eq. 9.1."""
    return f_l * w * (cl_lin - cl_2d)


@_equation(lambda g_d, w, cd, cd0: f"{g_d}*{w}*({cd}-{cd0})", "eq. 9.2")
def drag_increment(g_d: Any, w: Any, cd_2d: Any, cd0: Any) -> Any:
    """Delta C_D = g_D w (C_D,2D - C_D,0) (-), eq. 9.2."""
    return g_d * w * (cd_2d - cd0)


@renamed_keywords(chord="chord_m", r="r_m", tip_radius="tip_radius_m",
                  wind_speed="wind_speed_m_s", omega="omega_rad_s")
def element_constants(model: str, airfoils, airfoil_index: np.ndarray, chord_m: np.ndarray,
                      r_m: np.ndarray, tip_radius_m: float, wind_speed_m_s: np.ndarray,
                      omega_rad_s: np.ndarray, theta_deg: np.ndarray) -> dict[str, np.ndarray]:
    """The per-element constants :func:`apply` needs (``sd_`` arrays of the elements'
    length), for kernel.ElementProblem: f_L, g_D, m, alpha_0, C_D,0 and alpha_max of each
    element, from its chord (m), radius (m), the tip radius (m), its point's wind speed
    (m/s) and rotor speed (rad/s), and its twist plus pitch (deg)."""
    chord, r, tip_radius = chord_m, r_m, tip_radius_m
    lin = np.array([linear_lift(af) for af in airfoils.airfoils]).reshape(-1, 4)
    idx = np.asarray(airfoil_index, dtype=np.intp)
    speed_ratio = du_selig_speed_ratio(np.asarray(omega_rad_s, float), tip_radius,
                                       np.asarray(wind_speed_m_s, float))
    f_l, g_d = factors(model, chord / r, r / tip_radius, speed_ratio, theta_deg)
    return {"sd_fl": f_l, "sd_gd": g_d, "sd_slope": reference_slope(model, lin[idx, 0]),
            "sd_alpha0": lin[idx, 1], "sd_cd0": lin[idx, 2], "sd_alpha_max": lin[idx, 3]}


def apply(cl: np.ndarray, cd: np.ndarray, alpha_deg: np.ndarray,
          const: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """C_L,3D and C_D,3D of eqs 9.1-9.2 from the 2-D values (in place: ``cl`` and ``cd`` are
    overwritten and returned). ``const`` holds :func:`element_constants`' arrays."""
    a = wrap(alpha_deg)
    w = window(a, const["sd_alpha0"], const["sd_alpha_max"])
    cl_lin = linear_lift_coefficient(const["sd_slope"], a, const["sd_alpha0"])
    d_cl = lift_increment(const["sd_fl"], w, cl_lin, cl)
    d_cd = drag_increment(const["sd_gd"], w, cd, const["sd_cd0"])
    cl += d_cl
    cd += d_cd
    return cl, cd
