"""Struts and blade-strut junctions of an H-rotor (docs/theory.md section 8.3).

A strut is a horizontal arm from the shaft (``inner_radius_m``) to the blade (the mount
circle, radius R), at height ``z_over_half_height`` h. It is cut into elements at the
nodes of a Gauss-Legendre rule along its length (each element's length is its weight), so
that the drag of a strut turning in still fluid with a constant C_d, whose torque density
is a cubic in r, is integrated exactly.

Each element, at radius r and azimuth theta, sees the relative velocity of the local flow
V (the free stream with the streamtube's induction at that azimuth: the blade disc's
(1 - a) V_in) and of its own rotation, as CACTUS's ``UpdateStrutLoads`` computes it
(Murray & Barone 2011), in the element's frame:

    W_t = omega r - V sin theta  (chordwise),  W_s = V cos theta  (along the strut)   (ST1)
    W = sqrt(W_t^2 + W_s^2)                                                          (ST2)

A foil strut's drag acts along the relative velocity, D = 1/2 rho C_d c W^2 dr (ST3). Its
C_d is CACTUS's Hoerner-based estimate (Hoerner 1965, ch. 6; CACTUS ``StrutElemCoeffs``),
with the flow path p/c = 1/|cos beta| of the sideslip beta = asin(W_s / W) (at most the
strut's length over its chord): Re_p = (W c / nu) p/c, t_p = (t/c) / (p/c),

    laminar:    C_f = 2.66 / sqrt(Re_p),     C_d,lam = 2 C_f (1 + t_p) + t_p^2       (ST4)
    turbulent:  C_f = 0.044 / Re_p^(1/6),    C_d,turb = 2 C_f (1 + 2 t_p + 60 t_p^4)  (ST5)
    F = 1/2 (1 + tanh((log10 Re_p - log10 Re_crit) / 0.2)),
    C_d = (1 - F) C_d,lam + F C_d,turb,  Re_crit = 3e5 (CACTUS's value; settable)    (ST6)

A cylinder strut (diameter d) follows the cross-flow principle: only the velocity normal
to its axis, W_t, loads it, D = 1/2 rho C_d d |W_t| W_t dr along the chordwise direction,
with White's curve fit to the measured drag of a smooth circular cylinder, C_d = 1 +
10 Re^(-2/3) for 1 < Re < 2e5 (F. M. White, *Viscous Fluid Flow*, ch. 3, the cylinder's
drag; Re = |W_t| d / nu), held at its 2e5 value past 2e5 (ST7), and past that the drag
crisis: Sharpe's fit of the smooth cylinder's measured C_d over 1e-1 < Re < 1e7 (the data
of Panton, *Incompressible Flow*, 4th ed., Wiley 2013), x = log10 Re,

    s(x) = 1 / (1 + exp(-h_s (x - x_s))),
    log10 C_d = (1 - s) log10(10^(a0 x + a1) + a2 + a3 x)
                + s (b0 + (b1 / h) ln(1 + exp(h (x_c - x))))                         (ST7b)

(P. D. Sharpe, github.com/peterdsharpe/CylinderDragFits, README @ 1119e3ff; the constants
are :data:`SHARPE_CYLINDER`): the subcritical C_d near 1.15, the crisis centred at
Re = 3.8e5, the minimum 0.28 at 5.3e5, rising through the supercritical range to 0.63 at
3.5e6 (Roshko 1961 measured 0.7 there) and 0.82 at 1e7. White's held value and the crisis
curve are joined where the crisis curve falls through it, Re_j = 3.009e5
(:data:`CYLINDER_RE_JOIN`, the root of the two): C_d is continuous, White's fit below the
join unchanged.

The junction of a foil strut with the blade adds Hoerner's interference drag on the area
c_s^2 (c_s the strut's chord), with t the mean of the strut's and the blade's thickness
ratios (CACTUS, after Hoerner 1965 ch. 8):

    C_dj = t^2 (17 t^2 - 0.05),   D_j = 1/2 rho C_dj c_s^2 W(R)^2                   (ST8)

acting along the relative velocity at the blade end. The torque of an element is r times
its tangential force, Q = -r D W_t / W (ST9), its streamwise force F_x = D (V - omega r
sin theta) / W (ST10); the rotor's strut torque and thrust are the azimuthal means over
the revolution times the number of struts (blades x per_blade).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from ..equations import equation_registry
from ..model.reynolds_polars import reynolds_number
from .disc import disc_velocity, normal_velocity, relative_speed, tangential_velocity

#: Every strut equation by name (each a function with ``formula``, the VAWT DMST struts
#: sheet's text, and ``equation``, its place in docs/theory.md).
STRUT_EQUATIONS: dict[str, Callable[..., Any]] = {}

_equation = equation_registry(STRUT_EQUATIONS)

#: CACTUS's critical Reynolds number of the strut drag blend (src/mod/strut: ReCrit = 3e5).
RE_CRIT = 3.0e5
#: Width of the laminar-turbulent blend in decades of Re (ST6).
BLEND_DECADES = 0.2
#: Upper end of White's cylinder fit (ST7).
CYLINDER_RE_MAX = 2.0e5
#: Sharpe's fit of the smooth cylinder's C_d(Re) through the drag crisis (ST7b; README of
#: github.com/peterdsharpe/CylinderDragFits @ 1119e3fff1f62ea6391e4d7c7778d3a1013d10c2,
#: fitted to the data of Panton, Incompressible Flow, 4th ed.): the sigmoid's centre x_s and
#: steepness h_s, the subcritical a0-a3, the supercritical b0, x_c, h, b1.
SHARPE_CYLINDER = {"xs": 5.5766722118597247, "hs": 23.7460859935990563,
                   "a0": -0.6989492360435040, "a1": 1.0465189382830078,
                   "a2": 0.7044228755898569, "a3": 0.0846501115443938,
                   "b0": -0.0823564417206403, "xc": 6.8020230357616764,
                   "h": 9.9999999999999787, "b1": -0.4570690347113859}
STRUT_SECTIONS = ("foil", "cylinder")
#: Gauss-Legendre nodes along each strut.
DEFAULT_STRUT_ELEMENTS = 8


@dataclass(frozen=True)
class Strut:
    """One strut per blade (``per_blade`` of them at the same height), in m.

    ``section``: ``foil`` (``chord_m``, ``thickness_ratio``) or ``cylinder``
    (``diameter_m``). ``drag_coefficient``: a fixed C_d in place of ST4-ST7 (a measured
    value). ``junction_drag``: Hoerner's blade-strut interference drag (ST8; foil struts).
    """

    z_over_half_height: float = 0.0
    inner_radius_m: float = 0.0
    section: str = "foil"
    chord_m: float | None = None
    thickness_ratio: float | None = None
    diameter_m: float | None = None
    per_blade: int = 1
    re_crit: float = RE_CRIT
    junction_drag: bool = True
    drag_coefficient: float | None = None

    @property
    def width_m(self) -> float:
        """The chord of a foil strut or the diameter of a cylinder (m)."""
        w = self.chord_m if self.section == "foil" else self.diameter_m
        return float(w) if w is not None else float("nan")


#: Hoerner's skin-friction constants: laminar C_f = 2.66 / sqrt(Re) (ST4), turbulent
#: C_f = 0.044 / Re^(1/6) (ST5).
HOERNER_LAMINAR_CF = 2.66
HOERNER_TURBULENT_CF = 0.044


def _num(x: float) -> str:
    """A constant as formula text (repr: the same double), in parentheses if negative."""
    return f"({x!r})" if x < 0 else repr(x)


@_equation(lambda re, path: f"{re}*{path}", "section 8.3, ST4-ST6")
def path_reynolds_number(re: Any, path: Any) -> Any:
    """A foil strut's Reynolds number on its flow path Re_p = Re p/c (-), of its chord's
    Re = W c / nu and the flow path p/c (:func:`flow_path_ratio`), ST4-ST6."""
    return re * path


@_equation(lambda thickness_ratio, path: f"{thickness_ratio}/{path}", "section 8.3, ST4-ST6")
def path_thickness_ratio(thickness_ratio: Any, path: Any) -> Any:
    """A foil strut's thickness ratio on its flow path t_p = (t/c) / (p/c) (-), ST4-ST6."""
    return thickness_ratio / path


@_equation(lambda re, t: f"2*{HOERNER_LAMINAR_CF!r}/SQRT({re})*(1+{t})+{t}^2", "section 8.3, ST4")
def hoerner_laminar_cd(re: Any, t: Any) -> Any:
    """Hoerner's laminar profile drag C_d = 2 C_f (1 + t) + t^2, C_f = 2.66 / sqrt(Re) (-),
    ST4, at the Reynolds number ``re`` and thickness ratio ``t`` (the flow path's Re_p, t_p)."""
    return 2.0 * (HOERNER_LAMINAR_CF / np.sqrt(re)) * (1.0 + t) + t * t


@_equation(lambda re, t: (f"2*{HOERNER_TURBULENT_CF!r}/{re}^(1/6)*(1+2*{t}+60*{t}^4)"),
           "section 8.3, ST5")
def hoerner_turbulent_cd(re: Any, t: Any) -> Any:
    """Hoerner's turbulent profile drag C_d = 2 C_f (1 + 2t + 60 t^4), C_f = 0.044 / Re^(1/6)
    (-), ST5; arguments as :func:`hoerner_laminar_cd`'s."""
    return 2.0 * (HOERNER_TURBULENT_CF / re ** (1.0 / 6.0)) * (1.0 + 2.0 * t + 60.0 * t ** 4)


@_equation(lambda re, re_crit: f"0.5*(1+TANH((LOG10({re})-LOG10({re_crit}))/{BLEND_DECADES!r}))",
           "section 8.3, ST6")
def hoerner_blend_weight(re: Any, re_crit: float = RE_CRIT) -> Any:
    """The turbulent weight F = 1/2 (1 + tanh((log10 Re - log10 Re_crit) / 0.2)) (-) of the
    laminar-turbulent blend, ST6 (``re_crit`` a float; the width :data:`BLEND_DECADES`)."""
    return 0.5 * (1.0 + np.tanh((np.log10(re) - math.log10(re_crit)) / BLEND_DECADES))


@_equation(lambda cd_lam, cd_turb, weight: f"(1-{weight})*{cd_lam}+{weight}*{cd_turb}",
           "section 8.3, ST6")
def hoerner_blended_cd(cd_lam: Any, cd_turb: Any, weight: Any) -> Any:
    """The blended C_d = (1 - F) C_d,lam + F C_d,turb (-), ST6, of the weight F
    (:func:`hoerner_blend_weight`)."""
    return (1.0 - weight) * cd_lam + weight * cd_turb


def _hoerner_foil_cd_formula(re: str, t: str, re_crit: str) -> str:
    return hoerner_blended_cd.formula(f"({hoerner_laminar_cd.formula(re, t)})",
                                      f"({hoerner_turbulent_cd.formula(re, t)})",
                                      f"({hoerner_blend_weight.formula(re, re_crit)})")


@_equation(_hoerner_foil_cd_formula, "section 8.3, ST4-ST6")
def hoerner_foil_cd(re: np.ndarray, thickness_ratio: np.ndarray,
                    re_crit: float = RE_CRIT) -> np.ndarray:
    """A foil's profile drag at zero lift (ST4-ST6): Hoerner's laminar and turbulent
    estimates (:func:`hoerner_laminar_cd`, :func:`hoerner_turbulent_cd`) blended by tanh in
    log10 Re about ``re_crit`` (:func:`hoerner_blend_weight`, :func:`hoerner_blended_cd`).
    The sheet writes the three in cells of their own."""
    re = np.asarray(re, dtype=float)
    t = np.asarray(thickness_ratio, dtype=float)
    return hoerner_blended_cd(hoerner_laminar_cd(re, t), hoerner_turbulent_cd(re, t),
                              hoerner_blend_weight(re, re_crit))


def _sharpe_formula(re: str) -> str:
    k = {key: _num(v) for key, v in SHARPE_CYLINDER.items()}
    x = f"LOG10({re})"
    s = f"1/(1+EXP(-{k['hs']}*({x}-{k['xs']})))"
    sub = f"LOG10(10^({k['a0']}*{x}+{k['a1']})+{k['a2']}+{k['a3']}*{x})"
    sup = f"({k['b0']}+{k['b1']}/{k['h']}*LN(1+EXP({k['h']}*({k['xc']}-{x}))))"
    return f"10^((1-{s})*{sub}+{s}*{sup})"


@_equation(_sharpe_formula, "section 8.3, ST7b")
def sharpe_cylinder_cd(re: np.ndarray) -> np.ndarray:
    """Sharpe's fit of a smooth circular cylinder's C_d over 1e-1 < Re < 1e7, through the
    drag crisis (ST7b)."""
    k = SHARPE_CYLINDER
    x = np.log10(np.asarray(re, dtype=float))
    s = 1.0 / (1.0 + np.exp(-k["hs"] * (x - k["xs"])))
    sub = np.log10(10.0 ** (k["a0"] * x + k["a1"]) + k["a2"] + k["a3"] * x)
    sup = k["b0"] + k["b1"] / k["h"] * np.log1p(np.exp(k["h"] * (k["xc"] - x)))
    return 10.0 ** ((1.0 - s) * sub + s * sup)


@_equation(lambda re: f"1+10*MIN({re},{CYLINDER_RE_MAX:g})^(-2/3)", "section 8.3, ST7")
def white_cylinder_cd(re: np.ndarray) -> np.ndarray:
    """White's fit of a smooth cylinder's C_d = 1 + 10 Re^(-2/3) (-), held at its
    :data:`CYLINDER_RE_MAX` value above it (ST7)."""
    return 1.0 + 10.0 * np.minimum(re, CYLINDER_RE_MAX) ** (-2.0 / 3.0)


def _join() -> float:
    """The Reynolds number in the drag crisis (between 2e5 and Sharpe's minimum) where
    Sharpe's fit falls through White's held value (bisection)."""
    lo, hi, held = CYLINDER_RE_MAX, 5.0e5, float(white_cylinder_cd(np.array(CYLINDER_RE_MAX)))
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if float(sharpe_cylinder_cd(mid)) > held else (lo, mid)
    return hi


#: Where White's held value hands over to the drag crisis (ST7b): C_d continuous there.
CYLINDER_RE_JOIN = _join()


@_equation(lambda re: (f"IF({re}<={CYLINDER_RE_JOIN!r},{white_cylinder_cd.formula(re)},"
                       f"{sharpe_cylinder_cd.formula(re)})"), "section 8.3, ST7, ST7b")
def cylinder_cd(re: np.ndarray) -> np.ndarray:
    """A smooth circular cylinder's C_d in cross flow: White's fit C_d = 1 + 10 Re^(-2/3)
    (ST7, :func:`white_cylinder_cd`), held at its Re = 2e5 value above it up to
    :data:`CYLINDER_RE_JOIN`, and past that Sharpe's fit through the drag crisis (ST7b,
    :func:`sharpe_cylinder_cd`)."""
    re = np.asarray(re, dtype=float)
    white = white_cylinder_cd(re)
    crisis = re > CYLINDER_RE_JOIN
    if not np.any(crisis):
        return white
    return np.where(crisis, sharpe_cylinder_cd(np.maximum(re, CYLINDER_RE_JOIN)), white)


def _junction_formula(strut_thickness: str, blade_thickness: str) -> str:
    t = f"(({strut_thickness}+{blade_thickness})/2)"
    return f"{t}^2*(17*{t}^2-0.05)"


@_equation(_junction_formula, "section 8.3, ST8")
def junction_cd(strut_thickness: Any, blade_thickness: Any) -> Any:
    """Hoerner's blade-strut junction drag on the area c_s^2 (ST8): t^2 (17 t^2 - 0.05),
    t the mean of the two thickness ratios."""
    t = 0.5 * (strut_thickness + blade_thickness)
    return t * t * (17.0 * t * t - 0.05)


@_equation(lambda w, wt, max_ratio: (f"IF({w}>0,MIN({w}/MAX(ABS({wt}),1E-300),{max_ratio}),1)"),
           "section 8.3, ST3")
def flow_path_ratio(w: Any, wt: Any, max_ratio: Any) -> Any:
    """A foil strut's flow path over its chord p/c = W / |W_t| = 1/|cos beta| (-) of the
    sideslip beta (W_t chordwise, W the relative speed), at most ``max_ratio`` (the strut's
    length over its chord); 1 where W = 0 (ST3)."""
    path = np.minimum(w / np.maximum(np.abs(wt), 1e-300), max_ratio)
    return np.where(w > 0, path, 1.0)


@_equation(lambda density, cd, width, w, dr: f"0.5*{density}*{cd}*{width}*{w}*{w}*{dr}",
           "section 8.3, ST3")
def foil_strut_drag(density: Any, cd: Any, width: Any, w: Any, dr: Any) -> Any:
    """A foil strut element's drag D = 1/2 rho C_d c W^2 dr (N), along the relative
    velocity (ST3)."""
    return 0.5 * density * cd * width * w * w * dr


@_equation(lambda density, cd, width, w: f"0.5*{density}*{cd}*{width}*{width}*{w}*{w}",
           "section 8.3, ST8")
def junction_drag_force(density: Any, cd: Any, width: Any, w: Any) -> Any:
    """The blade-strut junction's drag D_j = 1/2 rho C_dj c_s^2 W(R)^2 (N), along the
    relative velocity at the blade end (ST8; C_dj :func:`junction_cd`)."""
    return 0.5 * density * cd * width * width * w * w


@_equation(lambda density, cd, width, wt, dr: f"0.5*{density}*{cd}*{width}*ABS({wt})*{wt}*{dr}",
           "section 8.3, ST7")
def cross_flow_drag(density: Any, cd: Any, width: Any, wt: Any, dr: Any) -> Any:
    """A cylinder strut element's drag by the cross-flow principle D = 1/2 rho C_d d |W_t|
    W_t dr (N), of the velocity W_t normal to its axis, along W_t (ST7)."""
    return 0.5 * density * cd * width * np.abs(wt) * wt * dr


def _safe_speed(w: Any) -> Any:
    return np.where(w > 0, w, 1.0)


@_equation(lambda r, drag, wt, w: f"{r}*(-{drag}*{wt}/IF({w}>0,{w},1))", "section 8.3, ST9")
def strut_torque(r: Any, drag: Any, wt: Any, w: Any) -> Any:
    """The torque -r D W_t / W (N m) of a drag ``drag`` along the relative velocity (a foil
    element, ST3, or the junction, ST8) at radius ``r``; 0 where W = 0 (ST9)."""
    return r * (-drag * wt / _safe_speed(w))


@_equation(lambda drag, v, omega, r, sin_theta, w: (f"{drag}*({v}-{omega}*{r}*{sin_theta})/"
                                                    f"IF({w}>0,{w},1)"), "section 8.3, ST10")
def strut_streamwise_force(drag: Any, v: Any, omega: Any, r: Any, sin_theta: Any,
                           w: Any) -> Any:
    """The streamwise force D (V - omega r sin theta) / W (N) of a drag along the relative
    velocity (ST10)."""
    return drag * (v - omega * r * sin_theta) / _safe_speed(w)


@_equation(lambda r, drag: f"-{r}*{drag}", "section 8.3, ST7, ST9")
def cross_flow_torque(r: Any, drag: Any) -> Any:
    """A cylinder element's torque -r D (N m): its cross-flow drag acts along W_t (ST7,
    ST9)."""
    return r * (-drag)


@_equation(lambda drag, sin_theta: f"-{drag}*{sin_theta}", "section 8.3, ST7, ST10")
def cross_flow_streamwise_force(drag: Any, sin_theta: Any) -> Any:
    """A cylinder element's streamwise force -D sin theta (N) (ST7, ST10)."""
    return -drag * sin_theta


def strut_nodes(strut: Strut, radius_m: float, elements: int = DEFAULT_STRUT_ELEMENTS
                ) -> tuple[np.ndarray, np.ndarray]:
    """The radii (m) of the elements and their lengths (m, the Gauss-Legendre weights)."""
    x, w = np.polynomial.legendre.leggauss(elements)
    half = 0.5 * (radius_m - strut.inner_radius_m)
    return strut.inner_radius_m + half * (x + 1.0), half * w


def strut_azimuth_load(element_loads: np.ndarray, junction_load: np.ndarray | None = None
                       ) -> np.ndarray:
    """One strut's torque or streamwise force at each azimuth: its elements' (the last axis)
    summed, plus its junction's ``junction_load`` if it has one (ST9, ST10)."""
    total = element_loads.sum(axis=-1)
    return total if junction_load is None else total + junction_load


def strut_mean_load(count: int, per_azimuth: np.ndarray) -> np.ndarray:
    """The torque or streamwise force of ``count`` alike struts per tip speed ratio: the mean
    over the azimuths (axis 1) of one strut's (:func:`strut_azimuth_load`) times their
    number (ST11's Q_s, T_s)."""
    return count * per_azimuth.mean(axis=1)


def strut_loads(strut: Strut, radius_m: float, omega: np.ndarray, v_local: np.ndarray,
                theta: np.ndarray, density: float, viscosity: float,
                blade_thickness: float | None, elements: int = DEFAULT_STRUT_ELEMENTS
                ) -> dict[str, np.ndarray]:
    """The loads of one strut at each azimuth (ST1-ST10), vectorized.

    ``omega`` (rad/s) and ``v_local`` (m/s, the flow at the strut's azimuth) broadcast
    with ``theta`` (rad); the elements are a last axis. Returns the element arrays (``r``,
    ``dr``, ``Wt``, ``Ws``, ``W``, ``Re``, ``path``, ``cd``, ``torque``, ``fx``) and per
    azimuth ``torque_total`` and ``fx_total`` (N m, N: elements plus the junction) and the
    junction's ``junction_torque``, ``junction_fx``, ``junction_W``, ``junction_cd``.
    """
    r, dr = strut_nodes(strut, radius_m, elements)
    om = np.asarray(omega, dtype=float)[..., None]
    v = np.asarray(v_local, dtype=float)[..., None]
    th = np.asarray(theta, dtype=float)[..., None]
    st, ct = np.sin(th), np.cos(th)
    length = radius_m - strut.inner_radius_m
    width = strut.width_m

    def kinematics(rr: np.ndarray) -> tuple[np.ndarray, ...]:  # ST1-ST2
        wt = tangential_velocity(om, rr, v, st)
        ws = normal_velocity(v, ct)
        return wt, ws, relative_speed(wt, ws)

    Wt, Ws, W = kinematics(r)
    re = reynolds_number(W, width, viscosity)
    if strut.section == "foil":
        path = flow_path_ratio(W, Wt, length / width)
        if strut.drag_coefficient is not None:
            cd = np.full(np.broadcast_shapes(W.shape, r.shape), float(strut.drag_coefficient))
        else:
            cd = hoerner_foil_cd(path_reynolds_number(re, path),
                                 path_thickness_ratio(strut.thickness_ratio, path),
                                 strut.re_crit)
        drag = foil_strut_drag(density, cd, width, W, dr)  # ST3, along the relative velocity
        torque = strut_torque(r, drag, Wt, W)  # ST9
        fx = strut_streamwise_force(drag, v, om, r, st, W)  # ST10
    else:
        path = np.ones_like(W)
        re_n = reynolds_number(np.abs(Wt), width, viscosity)  # across the cylinder (ST7)
        cd = (np.full(np.broadcast_shapes(W.shape, r.shape), float(strut.drag_coefficient))
              if strut.drag_coefficient is not None else cylinder_cd(re_n))
        drag = cross_flow_drag(density, cd, width, Wt, dr)  # ST7, cross-flow
        torque = cross_flow_torque(r, drag)
        fx = cross_flow_streamwise_force(drag, st)
        re = re_n
    out = {"r": np.broadcast_to(r, W.shape), "dr": np.broadcast_to(dr, W.shape), "Wt": Wt,
           "Ws": np.broadcast_to(Ws, W.shape), "W": W, "Re": re, "path": path, "cd": cd,
           "torque": torque, "fx": fx}
    zero = np.zeros(torque.shape[:-1])
    jq, jfx, jw, jcd = zero, zero, zero, 0.0
    junction = strut.section == "foil" and strut.junction_drag and blade_thickness is not None
    if junction:
        rr = np.array([radius_m])
        jwt, _, jW = kinematics(rr)
        jcd = junction_cd(float(strut.thickness_ratio), float(blade_thickness))
        jd = junction_drag_force(density, jcd, width, jW)
        jq = strut_torque(radius_m, jd, jwt, jW)[..., 0]
        jfx = strut_streamwise_force(jd, v, om, radius_m, st, jW)[..., 0]
        jw = jW[..., 0]
    tq = strut_azimuth_load(torque, jq if junction else None)
    fxt = strut_azimuth_load(fx, jfx if junction else None)
    out.update(torque_total=tq, fx_total=fxt, junction_torque=jq, junction_fx=jfx,
               junction_W=jw, junction_cd=jcd)
    return out


def has_junction(rotor: Any, strut: Strut) -> bool:
    """Whether ``strut`` of ``rotor`` meets a blade with Hoerner's junction drag (ST8): a foil
    strut with ``junction_drag`` on, the blade's thickness known, and the blades on (with
    ``blades_removed`` there is no junction: the strut's end is bare)."""
    return (strut.section == "foil" and strut.junction_drag
            and rotor.thickness_ratio is not None and not rotor.blades_removed)


def strut_totals(rotor: Any, g: dict[str, np.ndarray], x: np.ndarray, omega: Any,
                  theta_up: np.ndarray, theta_dn: np.ndarray, a_up: np.ndarray,
                  a_dn: np.ndarray, v_inf: np.ndarray, v_e: np.ndarray) -> dict[str, Any]:
    """The struts' torque (N m) and streamwise force (N) of a DmstRotor per tip speed
    ratio, the azimuthal means over both halves times the number of struts; each strut sees the flow of the
    blade's disc at its azimuth in the slice that holds its height (ST1-ST10)."""
    zero = np.zeros(x.size)
    if not rotor.struts:
        return {"torque": zero, "thrust": zero, "table": pd.DataFrame()}
    h = rotor.semi_height_m
    n_s = g["z"].size
    theta = np.concatenate([theta_up, theta_dn])
    om = np.asarray(omega, dtype=float).reshape(-1, 1) if np.ndim(omega) else omega
    torque, thrust, frames = zero.copy(), zero.copy(), []
    for i, strut in enumerate(rotor.struts):
        k = int(np.clip(np.floor((strut.z_over_half_height + 1.0) / 2.0 * n_s), 0, n_s - 1))
        v_loc = np.concatenate([disc_velocity(a_up, v_inf)[:, k, :],
                                disc_velocity(a_dn, v_e)[:, k, :]], axis=1)
        if not has_junction(rotor, strut):
            strut = replace(strut, junction_drag=False)
        out = strut_loads(strut, rotor.radius_m, om, v_loc, theta[None, :],
                          rotor.air_density_kg_m3, rotor.kinematic_viscosity_m2_s,
                          rotor.thickness_ratio, rotor.strut_elements)
        count = rotor.blades * strut.per_blade
        torque = torque + strut_mean_load(count, out["torque_total"])
        thrust = thrust + strut_mean_load(count, out["fx_total"])
        frames.append(strut_table(i + 1, strut, x, theta, v_loc, out, h, rotor.radius_m))
    return {"torque": torque, "thrust": thrust, "table": pd.concat(frames, ignore_index=True)}


def strut_table(index: int, strut: Strut, x: np.ndarray, theta: np.ndarray, v_loc: np.ndarray,
                out: dict[str, np.ndarray], semi_height: float, radius_m: float
                ) -> pd.DataFrame:
    """One row per element of one strut (and one for its junction) at each tip speed ratio
    and azimuth: tsr, strut, element (1.. or "junction"), theta_deg, z_m, r_m, dr_m,
    V_m_s (the local flow), Wt_m_s, Ws_m_s, W_m_s, Re, path_ratio, cd, torque_Nm, fx_N
    (one strut's)."""
    n_x, n_t, n_e = out["W"].shape
    shape = (n_x, n_t, n_e)

    def col(v: Any, sh: tuple[int, ...] = shape) -> np.ndarray:
        return np.broadcast_to(v, sh).reshape(-1)

    el = pd.DataFrame({
        "tsr": col(x[:, None, None]), "strut": index,
        "element": col(np.arange(1, n_e + 1).astype(str)[None, None, :]),
        "theta_deg": col(np.degrees(theta)[None, :, None]),
        "z_m": strut.z_over_half_height * semi_height, "r_m": col(out["r"]),
        "dr_m": col(out["dr"]), "V_m_s": col(v_loc[:, :, None]), "Wt_m_s": col(out["Wt"]),
        "Ws_m_s": col(out["Ws"]), "W_m_s": col(out["W"]), "Re": col(out["Re"]),
        "path_ratio": col(out["path"]), "cd": col(out["cd"]), "torque_Nm": col(out["torque"]),
        "fx_N": col(out["fx"])})
    frames = [el]
    if strut.section == "foil" and strut.junction_drag:
        j2 = (n_x, n_t)
        frames.append(pd.DataFrame({
            "tsr": col(x[:, None], j2), "strut": index, "element": "junction",
            "theta_deg": col(np.degrees(theta)[None, :], j2),
            "z_m": strut.z_over_half_height * semi_height, "r_m": radius_m,
            "dr_m": 0.0, "V_m_s": col(v_loc, j2), "W_m_s": col(out["junction_W"], j2),
            "cd": out["junction_cd"], "torque_Nm": col(out["junction_torque"], j2),
            "fx_N": col(out["junction_fx"], j2)}))
    return pd.concat(frames, ignore_index=True)


def shaft_thrust(rotor: Any, g: dict[str, np.ndarray], theta_up: np.ndarray,
                 v_e: np.ndarray) -> np.ndarray:
    """The streamwise drag (N) of the rotor's shaft over the rotor's height, per tip speed
    ratio (ST12): a cylinder of diameter d at the rotor's centre in the flow between the
    discs of the central streamtubes, the upwind wake V_e (D8) of the two tubes nearest
    theta = 0, D = sum over slices 1/2 rho C_d d dz V_e^2, with ``shaft_drag_coefficient``
    or White's fit (ST7) at Re = V_e d / nu. Zeros without a shaft."""
    n_x = v_e.shape[0]
    d = float(rotor.shaft_diameter_m)
    if d <= 0:
        return np.zeros(n_x)
    central = np.argsort(np.abs(theta_up))[:2]
    vc = np.broadcast_to(v_e, (n_x, g["z"].size, theta_up.size))[:, :, central].mean(axis=2)
    cd = (np.full(vc.shape, float(rotor.shaft_drag_coefficient))
          if rotor.shaft_drag_coefficient is not None
          else cylinder_cd(reynolds_number(vc, d, rotor.kinematic_viscosity_m2_s)))
    return (0.5 * rotor.air_density_kg_m3 * cd * d * g["dz"][None, :] * vc * vc).sum(axis=1)


def still_fluid_torque(strut: Strut, radius_m: float, omega: float, density: float,
                       drag_coefficient: float) -> float:
    """The closed form of a foil strut turning in still fluid with a constant C_d, no
    junction: -integral 1/2 rho C_d c (omega r)^2 r dr = -rho C_d c omega^2 (R^4 - r_i^4)/8."""
    return -(density * drag_coefficient * strut.width_m * omega ** 2
             * (radius_m ** 4 - strut.inner_radius_m ** 4) / 8.0)


__all__ = ["BLEND_DECADES", "CYLINDER_RE_JOIN", "CYLINDER_RE_MAX", "DEFAULT_STRUT_ELEMENTS",
           "HOERNER_LAMINAR_CF", "HOERNER_TURBULENT_CF", "RE_CRIT", "SHARPE_CYLINDER",
           "STRUT_EQUATIONS", "STRUT_SECTIONS", "Strut", "cross_flow_drag",
           "cross_flow_streamwise_force", "cross_flow_torque", "cylinder_cd", "flow_path_ratio",
           "foil_strut_drag", "has_junction", "hoerner_blend_weight", "hoerner_blended_cd",
           "hoerner_foil_cd", "hoerner_laminar_cd", "hoerner_turbulent_cd", "junction_cd",
           "junction_drag_force", "path_reynolds_number", "path_thickness_ratio", "shaft_thrust",
           "sharpe_cylinder_cd", "still_fluid_torque", "strut_azimuth_load", "strut_loads",
           "strut_mean_load", "strut_nodes",
           "strut_streamwise_force", "strut_table", "strut_torque", "strut_totals",
           "white_cylinder_cd"]
