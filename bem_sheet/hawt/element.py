"""The blade-element equations, each written once (docs/theory.md sections 1, 3 and 10.1).

Every equation of one blade element that the solver (:mod:`.kernel`), the derivative passes
(:mod:`.gradients`, :mod:`.hessian`, :mod:`.fastchain`) and the workbook sheets (BEM.Basic,
BEM.Refined, Design, Jacobian) evaluate stands here once: the Prandtl tip and hub loss, the
force coefficients, the load parameters k and k', the axial induction a(k) of momentum theory
and of each high-induction model with its slope da/dk, Ning's residual and the loads per span.

Each equation is a function written with numpy's ufuncs and Python's operators only, so that
it runs unchanged on numpy arrays, on floats and on the forward-mode numbers of the
derivative passes (:class:`bem_sheet.numerics.dual.Dual` and
:class:`bem_sheet.numerics.jet.Jet`, whose ufuncs apply the chain rule). Where the solver's
inner loop needs it, a function takes ``out`` (and ``work``) arrays and then writes into them
(the solver reuses its work arrays, :mod:`.workspace`); without them it allocates, which is
what the forward-mode numbers need. The operations are the same either way, in the same
order, so that the results are the same to the last bit.

Each function carries its spreadsheet formula as its attribute ``formula``: a function of the
cells' references (Excel text) returning the cell's formula, so that the workbook writes the
same equation as the engine computes (the pattern :data:`HIGH_INDUCTION` set first: each
high-induction model's function, its formula, its branch point and its slope in one entry).
``equation`` names the equation in docs/theory.md. :data:`EQUATIONS` lists them all by name.

The module is longer than the project's 700 lines on purpose: it is the one home of every
element equation (issue 31), and its parts (Prandtl, forces, load parameters, induction and
the high-induction corrections, Ning's residual, loads) are read together. Each part also
holds, beside its equation, the partials the Jacobian sheet writes of it
(:data:`JACOBIAN_EQUATIONS`: dF/dphi beside Prandtl's factor, dk/dx beside k, dR/dx beside
Ning's residual, dQ'/dx beside the loads), so that a change to an equation meets its
partials on the same page; tests/test_jacobian_partials.py holds them to the forward-mode
pass.

Symbols: s = sin phi, c = cos phi, B blades, r the element's radius (m), R the tip radius (m),
R_hub the hub radius (m), sigma' = B c / (2 pi r) the local solidity, F the Prandtl factor.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..equations import equation_registry
from ..numerics.dual import Dual, where
from ..numerics.implicit import implicit_solution

#: Every element equation by name (each a function with ``formula`` and ``equation``).
EQUATIONS: dict[str, Callable[..., Any]] = {}

#: Largest Prandtl exponent evaluated: there exp(-f) < 2e-22 and F = 1.0 to the last bit.
PRANDTL_EXPONENT_CAP = 50.0


_equation = equation_registry(EQUATIONS)

#: The entries only the Jacobian sheet writes (docs/theory.md section 10.1), each a numeric
#: function with ``formula`` and ``equation`` as :data:`EQUATIONS`' are: the element
#: partials along phi, theta = twist + pitch, the chord and the Viterna aspect ratio (eqs
#: 10.14-10.22; tests/test_jacobian_partials.py holds each to the engine's forward-mode pass,
#: hawt.element_chain.element_partials, and its formula to its function), the local speed
#: ratio lambda_r and the torque per span Q' = q' C_in-plane of eq. 10.20.
JACOBIAN_EQUATIONS: dict[str, Callable[..., Any]] = {}
_jacobian_equation = equation_registry(JACOBIAN_EQUATIONS)


def value(x: Any) -> Any:
    """The value of a forward-mode number (Dual, Jet), or ``x`` itself."""
    return getattr(x, "v", x)


# --------------------------------------------------------------------------- geometry


@_equation(lambda blades, chord, r: f"{blades}*{chord}/(2*PI()*{r})", "section 1")
def local_solidity(blades: Any, chord: Any, r: Any) -> Any:
    """Local solidity sigma' = B c / (2 pi r) (-), docs/theory.md section 1.

    Parameters
    ----------
    blades : int
        Number of blades B.
    chord, r : array_like
        Chord c and radius r of the element (m).
    """
    return blades * chord / (2.0 * np.pi * r)


# --------------------------------------------------------------------------- Prandtl


@_equation(lambda blades, r, tip_radius, sin_phi:
           f"{blades}/2*({tip_radius}-{r})/({r}*ABS({sin_phi}))", "eq. 7.2")
def tip_loss_exponent(blades: Any, r: Any, tip_radius: Any, sin_phi: Any = 1.0) -> Any:
    """Prandtl's tip-loss exponent f = (B/2)(R - r)/(r |sin phi|) (-), eq. 7.2.

    Parameters
    ----------
    blades : int
        Number of blades B.
    r, tip_radius : array_like
        Element radius r and tip radius R (m).
    sin_phi : array_like, optional
        sin phi of the inflow angle. The exponent is (B/2)(R - r)/r divided by |sin phi|:
        the solver evaluates it once at the default 1.0 and divides by |sin phi| at each
        phi (the same operations, so the same numbers).

    Notes
    -----
    Where sin phi = 0 the exponent is inf (the caller holds ``np.errstate``);
    :func:`prandtl_factor` caps it.
    """
    return 0.5 * blades * (tip_radius - r) / r / np.abs(sin_phi)


@_equation(lambda blades, r, hub_radius, sin_phi:
           f"{blades}/2*({r}-{hub_radius})/({hub_radius}*ABS({sin_phi}))", "eq. 7.2")
def hub_loss_exponent(blades: Any, r: Any, hub_radius: Any, sin_phi: Any = 1.0) -> Any:
    """Prandtl's hub-loss exponent f = (B/2)(r - R_hub)/(R_hub |sin phi|) (-), eq. 7.2
    (the AeroDyn/CCBlade form; some texts divide by r).

    Parameters are as :func:`tip_loss_exponent`'s, with ``hub_radius`` R_hub (m).
    """
    return 0.5 * blades * (r - hub_radius) / hub_radius / np.abs(sin_phi)


@_equation(lambda f: f"2/PI()*ACOS(EXP(-{f}))", "eq. 7.2")
def prandtl_factor(f: Any, out: np.ndarray | None = None) -> Any:
    """Prandtl's loss factor F = (2/pi) arccos(exp(-f)) (-) for the exponent f >= 0, eq. 7.2.

    f is capped at :data:`PRANDTL_EXPONENT_CAP` (also where it is inf or nan from a
    division by sin phi = 0): there exp(-f) < 2e-22 and F is 1.0 to the last bit, and the
    cap keeps exp clear of slow subnormal results. Every element is evaluated: no masks.

    Parameters
    ----------
    f : array_like
        The exponent (:func:`tip_loss_exponent`, :func:`hub_loss_exponent`).
    out : numpy.ndarray, optional
        An array of f's shape (possibly f itself) that receives F.
    """
    if not isinstance(f, np.ndarray) or f.ndim == 0:  # a scalar or a forward-mode number
        return (2.0 / np.pi) * np.arccos(np.exp(-np.fmin(f, PRANDTL_EXPONENT_CAP)))
    return _factor_of_exp(_capped_exp(f, out), out=None)


def _capped_exp(f: np.ndarray, out: np.ndarray | None) -> np.ndarray:
    """exp(-min(f, cap)) into ``out`` (fmin: nan -> cap, and no warning)."""
    e = np.fmin(f, PRANDTL_EXPONENT_CAP, out=out)
    np.negative(e, out=e)
    np.exp(e, out=e)
    return e


def _factor_of_exp(e: np.ndarray, out: np.ndarray | None) -> np.ndarray:
    """F = (2/pi) arccos(e) into ``out`` (e itself where None)."""
    F = np.arccos(e, out=e if out is None else out)
    F *= 2.0 / np.pi
    return F


def _slope_of_exp(e: np.ndarray, f: np.ndarray, work: np.ndarray | None) -> np.ndarray:
    """dF/df = (2/pi) e / sqrt(1 - e^2) into e itself (0 where f is capped)."""
    root = np.multiply(e, e, out=work)
    np.subtract(1.0, root, out=root)
    np.sqrt(root, out=root)
    e *= 2.0 / np.pi
    with np.errstate(divide="ignore", invalid="ignore"):
        e /= root
    np.copyto(e, 0.0, where=~(f < PRANDTL_EXPONENT_CAP))
    return e


def _prandtl_slope_formula(f: str, times: str = "") -> str:
    return f"IF({f}>=50,0,2/PI()*EXP(-{f})/SQRT(1-EXP(-2*{f})){times})"


@_equation(_prandtl_slope_formula, "eq. 10.15")
def prandtl_slope(f: Any, out: np.ndarray | None = None, work: np.ndarray | None = None) -> Any:
    """dF/df = (2/pi) e^-f / sqrt(1 - e^-2f) of :func:`prandtl_factor` (-), eq. 10.15;
    0 where f is capped (f >= 50: F is 1 to the last bit there).

    ``out`` (an array of f's shape, not f itself) receives dF/df and ``work`` the
    temporary, where given (the same operations either way).
    ``prandtl_slope.formula(f, times)`` puts the factor ``times`` (Excel text starting with
    ``*``) inside the IF: the Jacobian sheet's dF/dphi = dF/df (-f cos phi / sin phi).
    """
    if not isinstance(f, np.ndarray) or f.ndim == 0:  # a scalar
        e = np.exp(-np.fmin(f, PRANDTL_EXPONENT_CAP))
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(f < PRANDTL_EXPONENT_CAP, (2.0 / np.pi) * e / np.sqrt(1.0 - e * e),
                            0.0)
    return _slope_of_exp(_capped_exp(f, out), f, work)


def prandtl_factor_and_slope(f: np.ndarray, out: np.ndarray, out_slope: np.ndarray,
                             work: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`prandtl_factor`, :func:`prandtl_slope`) of the exponents ``f`` (an array)
    from one exponential, into ``out`` and ``out_slope`` (neither f itself): the same
    numbers as the two functions give."""
    e = _capped_exp(f, out_slope)
    return _factor_of_exp(e, out=out), _slope_of_exp(e, f, work)


def _switched(text: str, switch: str | None) -> str:
    """``text`` where the condition cell text ``switch`` holds, else 0 (no switch: ``text``)."""
    return text if switch is None else f"IF({switch},{text},0)"


def _loss_factor_phi_slope_formula(tip_exponent: str, hub_exponent: str, F_tip: str,
                                   F_hub: str, sin_phi: str, cos_phi: str,
                                   tip: str | None = None, hub: str | None = None) -> str:
    def part(f: str, other: str, switch: str | None) -> str:
        return _switched(_prandtl_slope_formula(f, f"*(-{f})*{cos_phi}/{sin_phi}") + f"*{other}",
                         switch)

    return f"{part(tip_exponent, F_hub, tip)}+{part(hub_exponent, F_tip, hub)}"


@_jacobian_equation(_loss_factor_phi_slope_formula, "eq. 10.15")
def loss_factor_phi_slope(tip_exponent: Any, hub_exponent: Any, F_tip: Any, F_hub: Any,
                          sin_phi: Any, cos_phi: Any, tip: Any = True, hub: Any = True) -> Any:
    """dF/dphi (per rad) of F = F_tip F_hub (eq. 7.2) at fixed r, R, R_hub: eq. 10.15,
    dF/dphi = dF_tip/df_tip df_tip/dphi F_hub + dF_hub/df_hub df_hub/dphi F_tip with
    df/dphi = -f cos phi / sin phi for either exponent f (the factor's slope
    :func:`prandtl_slope`, 0 where f is capped).

    Parameters
    ----------
    tip_exponent, hub_exponent : array_like
        The exponents f_tip, f_hub (:func:`tip_loss_exponent`, :func:`hub_loss_exponent`).
    F_tip, F_hub : array_like
        The two factors (-): 1 where that loss is off.
    sin_phi, cos_phi : array_like
        sin phi and cos phi of the inflow angle.
    tip, hub : bool, optional
        The tip- and hub-loss switches (``Model.tip_loss``, ``Model.hub_loss``): a loss
        that is off adds nothing.

    Returns
    -------
    array_like
        dF/dphi (1/rad). ``formula(f_tip, f_hub, F_tip, F_hub, s, c, tip, hub)`` is the
        sheet's text, ``tip`` and ``hub`` the condition texts of the switch cells.
    """
    out = 0.0 * sin_phi
    for on, f, other in ((tip, tip_exponent, F_hub), (hub, hub_exponent, F_tip)):
        if on:
            with np.errstate(divide="ignore", invalid="ignore"):
                d = prandtl_slope(f) * (-f * cos_phi / sin_phi) * other
            out = out + where(f < PRANDTL_EXPONENT_CAP, d, 0.0 * out)  # capped: F = 1
    return out


def tip_loss(blades: int, r: np.ndarray, tip_radius: float, phi: np.ndarray,
             sin_phi: np.ndarray | None = None) -> np.ndarray:
    """Prandtl's tip loss F_tip (-) at the inflow angle ``phi`` (rad), eq. 7.2:
    :func:`prandtl_factor` of :func:`tip_loss_exponent`."""
    s = np.sin(phi) if sin_phi is None else sin_phi
    with np.errstate(divide="ignore"):
        return prandtl_factor(tip_loss_exponent(blades, r, tip_radius, s))


def hub_loss(blades: int, r: np.ndarray, hub_radius: float, phi: np.ndarray,
             sin_phi: np.ndarray | None = None) -> np.ndarray:
    """Prandtl's hub loss F_hub (-) at the inflow angle ``phi`` (rad), eq. 7.2:
    :func:`prandtl_factor` of :func:`hub_loss_exponent`."""
    s = np.sin(phi) if sin_phi is None else sin_phi
    with np.errstate(divide="ignore"):
        return prandtl_factor(hub_loss_exponent(blades, r, hub_radius, s))


# --------------------------------------------------------------------------- angles


@_jacobian_equation(lambda vy, vx: f"{vy}/{vx}", "eq. 2.7, section 3")
def local_speed_ratio(vy: Any, vx: Any) -> Any:
    """The local speed ratio lambda_r = V_y / V_x (-), eq. 2.7 and section 3: Omega r / U on
    a flat rotor (the solver's ``ElementProblem.local_tsr``). ``formula(vy, vx)`` of the
    cells' texts (the Jacobian sheet's ``Omega*r`` and ``U_inf``)."""
    return vy / vx



@_equation(lambda vx, vy, a, a_prime: f"DEGREES(ATAN2({vy}*(1+{a_prime}),{vx}*(1-{a})))",
           "eqs 5.3, 7.1.a")
def inflow_angle(vx: Any, vy: Any, a: Any, a_prime: Any) -> Any:
    """Inflow angle phi = atan2(V_x (1 - a), V_y (1 + a')) (rad), eqs 5.3 and 7.1.a.

    V_x and V_y (m/s) are the wind's axial and in-plane speeds at the element (V and
    omega r on a flat rotor, section 7 otherwise); the formula returns degrees.
    """
    return np.arctan2(vx * (1.0 - a), vy * (1.0 + a_prime))


@_equation(lambda wind, a, omega, r: f"DEGREES(ATAN({wind}*(1-{a})/({omega}*{r})))", "eq. 5.3")
def basic_inflow_angle(wind: Any, a: Any, omega: Any, r: Any) -> Any:
    """Swift's basic inflow angle phi = atan(V (1 - a) / (omega r)) (rad), eq. 5.3
    (BEM.Basic; the formula returns degrees)."""
    return np.arctan(wind * (1.0 - a) / (omega * r))


@_equation(lambda phi_deg, pitch_deg, twist_deg: f"{phi_deg}-({pitch_deg}+{twist_deg})",
           "eq. 5.5")
def angle_of_attack(phi_deg: Any, pitch_deg: Any, twist_deg: Any) -> Any:
    """Angle of attack alpha = phi - (pitch + twist) (deg), eq. 5.5."""
    return phi_deg - (pitch_deg + twist_deg)


# --------------------------------------------------------------------------- forces


@_equation(lambda cl, cd, sin_phi, cos_phi: f"{cl}*{cos_phi}+{cd}*{sin_phi}", "eq. 5.6")
def normal_force_coefficient(cl: Any, cd: Any, sin_phi: Any, cos_phi: Any,
                             out: np.ndarray | None = None,
                             work: np.ndarray | None = None) -> Any:
    """Normal (thrust-wise) force coefficient C_N = C_L cos phi + C_D sin phi (-), eq. 5.6.

    ``out`` receives C_N, ``work`` the temporary, where given. The formula applied to the
    slopes dC_L/dalpha, dC_D/dalpha gives dC_N/dalpha (eq. 10.14).
    """
    cn = np.multiply(cl, cos_phi, out=out)
    cn += np.multiply(cd, sin_phi, out=work)
    return cn


@_equation(lambda cl, cd, sin_phi, cos_phi: f"{cl}*{sin_phi}-{cd}*{cos_phi}", "eq. 5.7")
def inplane_force_coefficient(cl: Any, cd: Any, sin_phi: Any, cos_phi: Any,
                              out: np.ndarray | None = None,
                              work: np.ndarray | None = None) -> Any:
    """In-plane (torque-wise) force coefficient C_in-plane = C_L sin phi - C_D cos phi (-),
    eq. 5.7. ``out`` and ``work`` as :func:`normal_force_coefficient`'s."""
    ct = np.multiply(cl, sin_phi, out=out)
    ct -= np.multiply(cd, cos_phi, out=work)
    return ct


def force_coefficients(cl: Any, cd: Any, phi: Any, sin_phi: Any = None,
                       cos_phi: Any = None) -> tuple[Any, Any]:
    """(C_N, C_in-plane) at the inflow angle ``phi`` (rad): eqs 5.6 and 5.7."""
    s = np.sin(phi) if sin_phi is None else sin_phi
    c = np.cos(phi) if cos_phi is None else cos_phi
    return normal_force_coefficient(cl, cd, s, c), inplane_force_coefficient(cl, cd, s, c)


# --------------------------------------------------------------------------- load parameters


def _load_parameter_formula(sigma: str, cn: str, F: str | None, sin_phi: str) -> str:
    if F is None:  # BEM.Basic: no loss factor
        return f"{sigma}*{cn}/(4*{sin_phi}^2)"
    return f"{sigma}*{cn}/(4*{F}*{sin_phi}^2)"


@_equation(_load_parameter_formula, "section 3")
def load_parameter(sigma: Any, cn: Any, F: Any, sin_phi: Any,
                   out: np.ndarray | None = None, work: np.ndarray | None = None) -> Any:
    """The element's axial load parameter k = sigma' C_N / (4 F sin^2 phi) (-), section 3:
    momentum theory gives a = k / (1 + k) (Swift's eq. 5.8 with F).

    ``out`` receives k, ``work`` the temporary 4 F sin^2 phi, where given. The formula with
    ``F=None`` is BEM.Basic's (no loss factor).
    """
    k = np.multiply(sigma, cn, out=out)
    den = np.multiply(F, sin_phi, out=work)
    den *= 4.0
    den *= sin_phi
    k /= den
    return k


@_equation(lambda sigma, c_inplane, F, sin_phi, cos_phi:
           f"{sigma}*{c_inplane}/(4*{F}*{sin_phi}*{cos_phi})", "section 3, eq. 7.1")
@renamed_keywords(ct="c_inplane")
def inplane_load_parameter(sigma: Any, c_inplane: Any, F: Any, sin_phi: Any, cos_phi: Any,
                           out: np.ndarray | None = None,
                           work: np.ndarray | None = None) -> Any:
    """The element's tangential load parameter k' = sigma' C_in-plane / (4 F sin phi cos phi)
    (-), section 3: eq. 7.1 reads a' = k' / (1 - k'). ``out``, ``work`` as
    :func:`load_parameter`'s. (``c_inplane`` was ``ct``; the old keyword still works, with
    a DeprecationWarning, for one minor version.)"""
    kp = np.multiply(sigma, c_inplane, out=out)
    den = np.multiply(F, sin_phi, out=work)
    den *= 4.0
    den *= cos_phi
    kp /= den
    return kp


def load_parameter_phi_slope_formula(sigma: str, cn_phi: str, F: str, sin_phi: str,
                                     cos_phi: str, k: str, F_phi: str) -> str:
    """dk/dphi = sigma' / (4 F s^2) dC_N/dphi - k (F_phi / F + 2 c / s), eq. 10.16
    (``cn_phi`` the text of dC_N/dphi, eq. 10.14)."""
    return (f"{sigma}/(4*{F}*{sin_phi}^2)*({cn_phi})-{k}*({F_phi}/{F}+2*{cos_phi}/{sin_phi})")


def inplane_load_parameter_phi_slope_formula(sigma: str, c_inplane_phi: str, F: str,
                                             sin_phi: str, cos_phi: str, kp: str,
                                             F_phi: str) -> str:
    """dk'/dphi = sigma' / (4 F s c) dC_in-plane/dphi - k' (F_phi / F + c / s - s / c),
    eq. 10.16."""
    return (f"{sigma}/(4*{F}*{sin_phi}*{cos_phi})*({c_inplane_phi})"
            f"-{kp}*({F_phi}/{F}+{cos_phi}/{sin_phi}-{sin_phi}/{cos_phi})")


#: A polar's slope per deg to per rad (eq. 10.14), as spreadsheet text.
_PER_RAD = "180/PI()"


def _cn_phi_formula(cn_alpha: str, c_inplane: str) -> str:
    return f"{cn_alpha}*{_PER_RAD}-{c_inplane}"


def _c_inplane_phi_formula(c_inplane_alpha: str, cn: str) -> str:
    return f"{c_inplane_alpha}*{_PER_RAD}+{cn}"


def _load_parameter_phi_slope_entry_formula(sigma: str, cn_alpha: str, c_inplane: str, F: str,
                                            sin_phi: str, cos_phi: str, k: str,
                                            F_phi: str) -> str:
    return load_parameter_phi_slope_formula(sigma, _cn_phi_formula(cn_alpha, c_inplane), F,
                                            sin_phi, cos_phi, k, F_phi)


@_jacobian_equation(_load_parameter_phi_slope_entry_formula, "eqs 10.14, 10.16")
def load_parameter_phi_slope(sigma: Any, cn_alpha: Any, c_inplane: Any, F: Any, sin_phi: Any,
                             cos_phi: Any, k: Any, F_phi: Any) -> Any:
    """dk/dphi (per rad) of :func:`load_parameter` at fixed theta, c, r (eq. 10.16):
    sigma' / (4 F s^2) dC_N/dphi - k (F_phi / F + 2 c / s), with dC_N/dphi = dC_N/dalpha -
    C_in-plane (eq. 10.14; alpha = phi - theta).

    Parameters
    ----------
    sigma, k : array_like
        Local solidity sigma' and the load parameter k (-).
    cn_alpha, c_inplane : array_like
        dC_N/dalpha (per deg, :func:`normal_force_coefficient` of the polar's slopes) and
        C_in-plane (-).
    F, F_phi : array_like
        The Prandtl factor (-) and dF/dphi (per rad, :func:`loss_factor_phi_slope`).
    sin_phi, cos_phi : array_like
        sin phi and cos phi.

    Returns
    -------
    array_like
        dk/dphi (1/rad); ``formula`` takes the cells' texts in the same order.
    """
    cn_phi = cn_alpha * (180.0 / np.pi) - c_inplane
    return sigma / (4.0 * F * sin_phi ** 2) * cn_phi - k * (F_phi / F + 2.0 * cos_phi / sin_phi)


def _inplane_load_parameter_phi_slope_entry_formula(
        sigma: str, c_inplane_alpha: str, cn: str, F: str, sin_phi: str, cos_phi: str,
        kp: str, F_phi: str, tangential: str | None = None) -> str:
    return _switched(inplane_load_parameter_phi_slope_formula(
        sigma, _c_inplane_phi_formula(c_inplane_alpha, cn), F, sin_phi, cos_phi, kp, F_phi),
        tangential)


@_jacobian_equation(_inplane_load_parameter_phi_slope_entry_formula, "eqs 10.14, 10.16")
def inplane_load_parameter_phi_slope(sigma: Any, c_inplane_alpha: Any, cn: Any, F: Any,
                                     sin_phi: Any, cos_phi: Any, kp: Any, F_phi: Any,
                                     tangential: Any = True) -> Any:
    """dk'/dphi (per rad) of :func:`inplane_load_parameter` at fixed theta, c, r (eq.
    10.16): sigma' / (4 F s c) dC_in-plane/dphi - k' (F_phi / F + c / s - s / c), with
    dC_in-plane/dphi = dC_in-plane/dalpha + C_N (eq. 10.14); 0 without the tangential
    induction (k' = 0).

    Parameters are as :func:`load_parameter_phi_slope`'s, with ``c_inplane_alpha``
    (dC_in-plane/dalpha per deg), ``cn`` (C_N), ``kp`` (k') and ``tangential`` the switch
    (``Model.tangential_induction``; in ``formula`` the condition text of its cell).
    """
    ct_phi = c_inplane_alpha * (180.0 / np.pi) + cn
    d = (sigma / (4.0 * F * sin_phi * cos_phi) * ct_phi
         - kp * (F_phi / F + cos_phi / sin_phi - sin_phi / cos_phi))
    return d if tangential else 0.0 * d


@_jacobian_equation(lambda sigma, cn_alpha, F, sin_phi:
           f"-{_load_parameter_formula(sigma, cn_alpha, F, sin_phi)}", "eq. 10.16")
def load_parameter_theta_slope(sigma: Any, cn_alpha: Any, F: Any, sin_phi: Any) -> Any:
    """dk/dtheta (per deg) at fixed phi, theta = twist + pitch: -sigma' dC_N/dalpha /
    (4 F sin^2 phi) (eq. 10.16; alpha = phi - theta, and k is linear in C_N:
    :func:`load_parameter` of -dC_N/dalpha). ``cn_alpha`` dC_N/dalpha (per deg)."""
    return -load_parameter(sigma, cn_alpha, F, sin_phi)


@_jacobian_equation(lambda sigma, c_inplane_alpha, F, sin_phi, cos_phi, tangential=None: _switched(
    "-" + inplane_load_parameter.formula(sigma, c_inplane_alpha, F, sin_phi, cos_phi),
    tangential), "eq. 10.16")
def inplane_load_parameter_theta_slope(sigma: Any, c_inplane_alpha: Any, F: Any, sin_phi: Any,
                                       cos_phi: Any, tangential: Any = True) -> Any:
    """dk'/dtheta (per deg) at fixed phi: -sigma' dC_in-plane/dalpha / (4 F s c) (eq.
    10.16), 0 without the tangential induction; ``tangential`` as
    :func:`inplane_load_parameter_phi_slope`'s."""
    d = -inplane_load_parameter(sigma, c_inplane_alpha, F, sin_phi, cos_phi)
    return d if tangential else 0.0 * d


@_jacobian_equation(lambda sigma, cl_ar, cd_ar, F, sin_phi, cos_phi: _load_parameter_formula(
    sigma, f"({normal_force_coefficient.formula(cl_ar, cd_ar, sin_phi, cos_phi)})", F,
    sin_phi), "eq. 10.22")
def load_parameter_aspect_ratio_slope(sigma: Any, cl_ar: Any, cd_ar: Any, F: Any,
                                      sin_phi: Any, cos_phi: Any) -> Any:
    """dk/dAR (-) at fixed phi of the Viterna extension's aspect ratio AR (eq. 10.22): C_N
    moves through C_L and C_D alone, dC_N/dAR = :func:`normal_force_coefficient` of
    (dC_L/dAR, dC_D/dAR) = (``cl_ar``, ``cd_ar``), and k is linear in C_N."""
    return load_parameter(sigma, normal_force_coefficient(cl_ar, cd_ar, sin_phi, cos_phi), F,
                          sin_phi)


@_jacobian_equation(lambda sigma, cl_ar, cd_ar, F, sin_phi, cos_phi, tangential=None: _switched(
    inplane_load_parameter.formula(
        sigma, f"({inplane_force_coefficient.formula(cl_ar, cd_ar, sin_phi, cos_phi)})", F,
        sin_phi, cos_phi), tangential), "eq. 10.22")
def inplane_load_parameter_aspect_ratio_slope(sigma: Any, cl_ar: Any, cd_ar: Any, F: Any,
                                              sin_phi: Any, cos_phi: Any,
                                              tangential: Any = True) -> Any:
    """dk'/dAR (-) at fixed phi (eq. 10.22): :func:`inplane_load_parameter` of
    dC_in-plane/dAR; 0 without the tangential induction."""
    d = inplane_load_parameter(sigma, inplane_force_coefficient(cl_ar, cd_ar, sin_phi, cos_phi),
                               F, sin_phi, cos_phi)
    return d if tangential else 0.0 * d


# --------------------------------------------------------------------------- induction


@_equation(lambda k: f"{k}/(1+{k})", "eq. 5.8, section 3")
def momentum_induction(k: Any, out: np.ndarray | None = None) -> Any:
    """Axial induction of momentum theory a = k / (1 + k) (-): Swift's eq. 5.8 with F
    (into ``out`` where given)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.divide(k, 1.0 + k, out=out)


@_equation(lambda k: f"1/(1+{k})^2", "eq. 10.17")
def momentum_induction_slope(k: Any, out: np.ndarray | None = None,
                             work: np.ndarray | None = None) -> Any:
    """da/dk = 1 / (1 + k)^2 of :func:`momentum_induction` (-), eq. 10.17 (into ``out``,
    the temporary into ``work``, where given)."""
    d = np.add(1.0, k, out=work)
    d *= d
    with np.errstate(divide="ignore"):
        return np.divide(1.0, d, out=out)


@_equation(lambda sigma, cn, sin_phi: f"1/(1+4*{sin_phi}^2/({sigma}*{cn}))", "eq. 5.8")
def swift_induction(sigma: Any, cn: Any, sin_phi: Any) -> Any:
    """Swift's basic a = 1 / (1 + 4 sin^2 phi / (sigma' C_N)) (-), eq. 5.8 (BEM.Basic:
    :func:`momentum_induction` with F = 1, written as Swift writes it)."""
    return 1.0 / (1.0 + 4.0 * sin_phi * sin_phi / (sigma * cn))


@_equation(lambda k: f"IF({k}>1,{k}/({k}-1),0)", "section 3 (Ning 2014)")
def brake_induction(k: Any) -> Any:
    """Axial induction in the propeller-brake state (phi < 0; Ning 2014): a = k / (k - 1)
    for k > 1, else 0 (no physical solution; the residual still brackets) (-)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(k > 1.0, k / (k - 1.0), 0.0 * k)


@_equation(lambda k: f"IF({k}>1,-1/({k}-1)^2,0)", "eq. 10.17")
def brake_induction_slope(k: Any) -> Any:
    """da/dk of :func:`brake_induction`: -1 / (k - 1)^2 for k > 1, else 0 (-)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(k > 1.0, -1.0 / ((k - 1.0) * (k - 1.0)), 0.0 * k)


@_equation(lambda kp: f"{kp}/(1-{kp})", "eq. 7.1")
def tangential_induction(kp: Any) -> Any:
    """Tangential induction a' = k' / (1 - k') (-), Swift's eq. 7.1."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return kp / (1.0 - kp)


# ----------------------------------------------------- high induction: Buhl


def buhl_terms(k: Any, F: Any) -> tuple[Any, Any, Any, Any]:
    """Buhl's terms (section 3): u = 2Fk, g1 = u - (10/9 - F), g2 = max(u - F(4/3 - F), 0),
    g3 = u - (25/9 - 2F) (-)."""
    fk2 = 2.0 * F * k
    return (fk2, fk2 - (10.0 / 9.0 - F), np.maximum(fk2 - F * (4.0 / 3.0 - F), 0.0),
            fk2 - (25.0 / 9.0 - 2.0 * F))


def _buhl_terms_formula(k: str, F: str) -> tuple[str, str, str]:
    return (f"(2*{F}*{k}-(10/9-{F}))", f"MAX(2*{F}*{k}-{F}*(4/3-{F}),0)",
            f"(2*{F}*{k}-(25/9-2*{F}))")


#: |g3| below which Buhl's quadratic is solved as the linear equation it degenerates to.
BUHL_LINEAR_G3 = 1e-6


def buhl_induction(k: Any, F: Any) -> Any:
    """Axial induction on Buhl's empirical branch (-) (NREL/TP-500-36834; section 3).

    Solves 4 F k (1-a)^2 = 8/9 + (4F - 40/9) a + (50/9 - 4F) a^2 for the root below 1:
    a = (g1 - sqrt(g2)) / g3 with g1 = 2Fk - (10/9 - F), g2 = 2Fk - F(4/3 - F),
    g3 = 2Fk - (25/9 - 2F); as g3 -> 0 the quadratic degenerates to a linear equation.

    On forward-mode numbers g1 - sqrt(g2) cancels as g3 -> 0, and the derivative loses its
    digits twice over (a_F in the 4th digit at g3 = 7e-5): the derivatives then come from
    the equal form a = (2Fk - 4/9) / (g1 + sqrt(g2)) (g1^2 - g2 = g3 (2Fk - 4/9)) wherever
    g1 > 0 (its denominator then at least g1), the value from the form above.
    """
    fk2, g1, g2, g3 = buhl_terms(k, F)
    small = np.abs(g3) < BUHL_LINEAR_G3
    with np.errstate(divide="ignore", invalid="ignore"):
        if not np.any(small) and isinstance(fk2, np.ndarray | float):
            return (g1 - np.sqrt(g2)) / g3  # the solver's inner loop, nearly always
        quad = (g1 - np.sqrt(g2)) / np.where(small, 1.0, g3)
        lin = (fk2 - 4.0 / 9.0) / (2.0 * np.where(small, g1, 1.0))
        a = np.where(small, lin, quad)
        if isinstance(fk2, np.ndarray | float):
            return a
        pos = g1 > 0
        stable = (fk2 - 4.0 / 9.0) / (np.where(pos, g1, 1.0) + np.sqrt(g2))
        chosen = np.where(pos, stable, a)
    return chosen + (value(a) - value(chosen))


def _buhl_formula(k: str, F: str, cells: dict[str, str]) -> dict[str, str]:
    g1, g2, g3 = _buhl_terms_formula(k, F)
    return {"a": f"IF(ABS({g3})<1E-6,(2*{F}*{k}-4/9)/(2*{g1}),({g1}-SQRT({g2}))/{g3})"}


def buhl_slope(k: Any, F: Any, a: Any) -> tuple[Any, Any]:
    """(da/dk, da/dF) on Buhl's branch at (k, F), ``a`` its a (eq. 10.17).

    Where g1 > 0 from the cancellation-free form a_s = (2Fk - 4/9)/D, D = g1 + sqrt(g2),
    h = 1/(2 sqrt(g2)): da/dk = 2F (1 - a_s (1 + h)) / D, da/dF = (2k - a_s ((2k + 1) +
    h (2k - 4/3 + 2F))) / D; otherwise from the quadratic's form, and at |g3| < 1e-6 from
    the linear limit.
    """
    fk2, g1, g2, g3 = buhl_terms(k, F)
    with np.errstate(divide="ignore", invalid="ignore"):
        sq = np.sqrt(g2)
        D = g1 + sq
        half = 0.5 / sq
        a_s = (fk2 - 4.0 / 9.0) / D
        g2_F = 2.0 * k - 4.0 / 3.0 + 2.0 * F
        stable_k = 2.0 * F * (1.0 - a_s * (1.0 + half)) / D
        stable_F = (2.0 * k - a_s * ((2.0 * k + 1.0) + half * g2_F)) / D
    pos = g1 > 0
    if np.all(pos):  # nearly always on the branch
        return stable_k, stable_F
    with np.errstate(divide="ignore", invalid="ignore"):
        lin_k = F * (1.0 - 2.0 * a) / g1
        lin_F = (k - a * (2.0 * k + 1.0)) / g1
        quad_k = 2.0 * F * (1.0 - 1.0 / (2.0 * sq) - a) / g3
        quad_F = ((2.0 * k + 1.0) - g2_F / (2.0 * sq) - a * (2.0 * k + 2.0)) / g3
    small = np.abs(g3) < BUHL_LINEAR_G3
    return (np.where(pos, stable_k, np.where(small, lin_k, quad_k)),
            np.where(pos, stable_F, np.where(small, lin_F, quad_F)))


def _buhl_slope_formula(k: str, F: str, a: str) -> tuple[str, str]:
    g1, g2, g3 = _buhl_terms_formula(k, F)
    D = f"({g1}+SQRT({g2}))"
    h = f"(1/(2*SQRT({g2})))"
    a_s = f"((2*{F}*{k}-4/9)/{D})"
    a_k = (f"IF({g1}>0,2*{F}*(1-{a_s}*(1+{h}))/{D},"
           f"IF(ABS({g3})<1E-6,{F}*(1-2*{a})/{g1},"
           f"2*{F}*(1-1/(2*SQRT({g2}))-{a})/{g3}))")
    a_F = (f"IF({g1}>0,(2*{k}-{a_s}*((2*{k}+1)+{h}*(2*{k}-4/3+2*{F})))/{D},"
           f"IF(ABS({g3})<1E-6,({k}-{a}*(2*{k}+1))/{g1},"
           f"((2*{k}+1)-(2*{k}-4/3+2*{F})/(2*SQRT({g2}))-{a}*(2*{k}+2))/{g3}))")
    return a_k, a_F


@_equation(lambda a, F: f"8/9+(4*{F}-40/9)*{a}+(50/9-4*{F})*{a}^2", "section 3 (Buhl 2005)")
def buhl_thrust(a: Any, F: Any = 1.0) -> Any:
    """Buhl's empirical thrust coefficient C_T = 8/9 + (4F - 40/9) a + (50/9 - 4F) a^2 (-)
    (NREL/TP-500-36834; section 3), tangent to momentum theory's at a = 0.4."""
    return 8.0 / 9.0 + (4.0 * F - 40.0 / 9.0) * a + (50.0 / 9.0 - 4.0 * F) * a * a


@_equation(lambda a, F: f"4*{a}*{F}*(1-{a})", "eq. 3.9, section 3")
def momentum_thrust(a: Any, F: Any = 1.0) -> Any:
    """Momentum theory's thrust coefficient C_T = 4 a F (1 - a) (-), eq. 3.9 with F."""
    return 4.0 * F * a * (1.0 - a)


# ----------------------------------------------------- high induction: Spera

#: Spera's critical induction factor a_c (Spera 1994; Hansen, Aerodynamics of WT).
SPERA_AC = 0.2


def spera_induction(k: Any, F: Any = None) -> Any:
    """Axial induction on Spera's branch, CT = 4F[a_c^2 + (1 - 2a_c) a] for a > a_c = 0.2 (-).

    With the element CT = 4 F k (1-a)^2: k a^2 - (2k + 1 - 2a_c) a + (k - a_c^2) = 0.
    """
    b = 2.0 * k + 1.0 - 2.0 * SPERA_AC
    disc = 4.0 * k * (1.0 - SPERA_AC) ** 2 + (1.0 - 2.0 * SPERA_AC) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return (b - np.sqrt(disc)) / (2.0 * k)


def _spera_formula(k: str, F: str, cells: dict[str, str]) -> dict[str, str]:
    ac = SPERA_AC
    return {"a": f"((2*{k}+1-2*{ac!r})-SQRT(4*{k}*(1-{ac!r})^2+(1-2*{ac!r})^2))/(2*{k})"}


def spera_slope(k: Any, F: Any, a: Any) -> tuple[Any, None]:
    """(da/dk, None) on Spera's branch (eq. 10.17):
    da/dk = (1 - (1 - a_c)^2 / sqrt(4k (1 - a_c)^2 + (1 - 2a_c)^2) - a) / k."""
    ac = SPERA_AC
    disc = 4.0 * k * (1.0 - ac) ** 2 + (1.0 - 2.0 * ac) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return (1.0 - (1.0 - ac) ** 2 / np.sqrt(disc) - a) / k, None


def _spera_slope_formula(k: str, F: str, a: str) -> tuple[str, str]:
    ac = repr(SPERA_AC)
    return f"(1-(1-{ac})^2/SQRT(4*{k}*(1-{ac})^2+(1-2*{ac})^2)-{a})/{k}", "0"


# ----------------------------------------------------- high induction: Glauert

#: Newton steps of the Glauert cubic (from the start below, 4 steps give 3.4e-15 relative
#: in b = 1 - a over k in (1/2, 1e6], checked against brentq in the tests).
GLAUERT_NEWTON_STEPS = 4


def glauert_start(k: np.ndarray) -> np.ndarray:
    """The start of Newton's method for b = 1 - a on Glauert's branch: the root of the
    cubic's quadratic part, 4/(3 + sqrt(32k - 23)), at most 2/3 (its value at k = 1/2).
    The cubic is positive there (it equals 3 b^3), so Newton's steps approach the root
    from above and, the cubic being convex there, never overshoot."""
    return np.minimum(2.0 / 3.0, 4.0 / (3.0 + np.sqrt(np.maximum(32.0 * k - 23.0, 0.0))))


def glauert_cubic(b: Any, k: Any) -> tuple[Any, Any]:
    """Glauert's cubic in b = 1 - a, g(b) = 3b^3 + 4(k-1)b^2 + 3b - 2, and dg/db (-): the one
    definition that Newton's steps (:func:`glauert_newton`), the derivatives of a
    (:func:`glauert_induction` on forward-mode numbers) and its slope (:func:`glauert_slope`)
    use (eq. 10.8). On arrays and on forward-mode numbers."""
    g = ((3.0 * b + 4.0 * (k - 1.0)) * b + 3.0) * b - 2.0
    dg = (9.0 * b + 8.0 * (k - 1.0)) * b + 3.0
    return g, dg


def glauert_newton(b: np.ndarray, k: np.ndarray) -> np.ndarray:
    """One Newton step on g(b) = 3b^3 + 4(k-1)b^2 + 3b - 2 (Glauert's cubic in b = 1 - a)."""
    g, dg = glauert_cubic(b, k)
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
    """Axial induction on Glauert's empirical branch, CT = 4aF[1 - a(5 - 3a)/4], a > 1/3 (-).

    With the element CT = 4 F k (1-a)^2 this is the cubic
    (3/4) a^3 - (5/4 + k) a^2 + (1 + 2k) a - k = 0; in b = 1 - a it reads
    g(b) = 3b^3 + 4(k-1)b^2 + 3b - 2 = 0, whose one root in (0, 2/3) for k > 1/2 keeps
    every digit as k grows (b ~ 1/sqrt(2k); Cardano's form in a loses them all by
    k ~ 1e6). Solved by :data:`GLAUERT_NEWTON_STEPS` Newton steps from
    :func:`glauert_start`, exactly as the workbook's helper cells do. k below 1/2 is
    taken as 1/2 (a = 1/3, where the branch meets momentum theory).

    On forward-mode numbers (Dual, Jet) the value is the arrays' and the derivatives are
    those of the converged cubic (eq. 10.8, numerics.implicit.implicit_solution on
    :func:`glauert_cubic`), not those of the Newton steps.
    """
    if isinstance(k, Dual):
        return 1.0 - implicit_solution(_glauert_root, _glauert_residual, k)
    return 1.0 - glauert_iterates(k)[-1]


def _glauert_root(k: np.ndarray) -> np.ndarray:
    return glauert_iterates(k)[-1]


def _glauert_residual(b: Any, k: Any) -> tuple[Any, Any]:
    """Glauert's cubic at k taken as max(k, 1/2), as the Newton steps take it (below 1/2 the
    branch is a = 1/3 and its slope 0)."""
    return glauert_cubic(b, np.maximum(0.5, k))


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


def glauert_slope(k: Any, F: Any, a: Any) -> tuple[Any, None]:
    """(da/dk, None) on Glauert's branch through its converged cubic g(b, k) = 0, b = 1 - a
    (eq. 10.8): the implicit-function step da/dk = -db/dk = g_k / g_b of
    :func:`glauert_cubic` (g_k by a forward-mode number seeded in k), which is
    4 b^2 / (9 b^2 + 8 (k - 1) b + 3) for k > 1/2, else 0 (the formula the sheets write).
    On arrays (the forward-mode passes differentiate :func:`glauert_induction` itself)."""
    k = np.asarray(k, dtype=float)
    g, g_b = _glauert_residual(1.0 - np.asarray(a, dtype=float), Dual.seed(k, 0, 1))
    return np.broadcast_to(g.d[0], k.shape) / g_b.v, None


def _glauert_slope_formula(k: str, F: str, a: str) -> tuple[str, str]:
    return f"4*(1-{a})^2/((9*(1-{a})+8*({k}-1))*(1-{a})+3)", "0"


# ----------------------------------------------------- the table of the corrections


def _momentum_slope(k: Any, F: Any, a: Any) -> tuple[Any, None]:
    return momentum_induction_slope(k), None


@dataclass(frozen=True)
class HighInduction:
    """One high-induction (turbulent-wake) correction, everything about it in one place.

    ``branch_k``: the load parameter k = sigma' C_N / (4 F sin^2 phi) past which the
    empirical branch replaces momentum theory (a = k/(1+k) below it). ``induction(k, F)``:
    a on the branch (vectorized). ``sheet(k, F, cells)``: the spreadsheet formulas, given
    the cell references of k, F and of the helper cells named in ``helpers``; returns the
    helper cells' formulas and ``"a"``. ``slope(k, F, a)``: (da/dk, da/dF or None) on the
    branch (eq. 10.17), ``slope_formula(k, F, a)`` their formulas.
    """

    name: str
    branch_k: float
    source: str
    induction: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None
    sheet: Callable[[str, str, dict[str, str]], dict[str, str]] | None = None
    helpers: tuple[tuple[str, str], ...] = ()  # (key, column header)
    branch_formula: str = ""  # the branch point as the sheet writes it
    helper_values: Callable[[np.ndarray, np.ndarray], dict[str, np.ndarray]] | None = None
    slope: Callable[[Any, Any, Any], tuple[Any, Any]] = _momentum_slope
    slope_formula: Callable[[str, str, str], tuple[str, str]] | None = None


#: The high-induction corrections by name (the case key ``model.high_induction``, the
#: workbook's drop-down list and the solver all read this one table).
HIGH_INDUCTION: dict[str, HighInduction] = {m.name: m for m in (
    HighInduction("none", math.inf, "momentum theory only (Swift eq. 5.8)"),
    HighInduction("glauert", 0.5, "Glauert's empirical CT = 4aF[1 - a(5-3a)/4] for a > 1/3 "
                  "(Hansen 2008 eq. 6.38), Newton on the cubic in 1 - a",
                  glauert_induction, _glauert_formula,
                  tuple((f"glauert_b{n}", f"Glauert: 1 - a, Newton step {n}")
                        for n in range(1, GLAUERT_NEWTON_STEPS + 1)), "0.5",
                  lambda k, F: {f"glauert_b{n + 1}": b for n, b in enumerate(glauert_iterates(k))},
                  glauert_slope, _glauert_slope_formula),
    HighInduction("buhl", 2.0 / 3.0, "Buhl (2005), NREL/TP-500-36834: CT = 8/9 + (4F - 40/9)a "
                  "+ (50/9 - 4F)a^2 for a > 0.4", buhl_induction, _buhl_formula, (), "2/3",
                  None, buhl_slope, _buhl_slope_formula),
    HighInduction("spera", SPERA_AC / (1.0 - SPERA_AC), "Spera (1994): CT = 4F[a_c^2 + "
                  f"(1 - 2a_c)a] for a > a_c = {SPERA_AC:g}", spera_induction, _spera_formula, (),
                  f"{SPERA_AC!r}/(1-{SPERA_AC!r})", None, spera_slope, _spera_slope_formula),
)}


def empirical_induction(k: Any, F: Any, high_induction: str) -> Any:
    """a on the high-induction branch named, for k past its branch point (-)."""
    model = HIGH_INDUCTION[high_induction]
    if model.induction is None:
        return momentum_induction(k)
    return model.induction(k, F)


def axial_induction(k: np.ndarray, F: np.ndarray, phi: np.ndarray,
                    high_induction: str = "none") -> np.ndarray:
    """Axial induction factor a (-) from k = sigma' C_N / (4 F sin^2 phi), section 3.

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
        a[brake] = brake_induction(k[brake])
    return a


def axial_induction_formula(phi_deg: str, k: str, F: str, high_induction: str,
                            helper_cells: dict[str, str]) -> dict[str, str]:
    """BEM.Refined's a_new (eq. 5.8 with section 3): momentum theory, or past its branch
    point the correction named in the switch cell ``high_induction``, or the brake's branch
    where phi < 0. Returns the helper cells' formulas (Glauert's Newton steps, by key) and
    ``"a_new"``; ``helper_cells`` maps the helpers' keys to their cells."""
    out: dict[str, str] = {}
    a_new = momentum_induction.formula(k)
    for model in reversed(HIGH_INDUCTION.values()):
        if model.sheet is None:
            continue
        forms = model.sheet(k, F, {key: helper_cells.get(key, "") for key, _ in model.helpers})
        for key, _ in model.helpers:
            out[key] = forms[key]
        a_new = (f'IF(AND({high_induction}="{model.name}",{k}>{model.branch_formula}),'
                 f'{forms["a"]},{a_new})')
    out["a_new"] = f'IF({phi_deg}<0,{brake_induction.formula(k)},{a_new})'
    return out


def basic_axial_induction_formula(phi_deg: str, sigma: str, cn: str, sin_phi: str) -> str:
    """BEM.Basic's a_new: Swift's eq. 5.8, or for phi < 0 (propeller brake) Ning's branch."""
    k = load_parameter.formula(sigma, cn, None, sin_phi)
    return f"IF({phi_deg}<0,{brake_induction.formula(k)},{swift_induction.formula(sigma, cn, sin_phi)})"


#: The branches whose slopes the Jacobian sheet's da/dk formula names, in its order.
SLOPE_FORMULA_ORDER = ("buhl", "glauert", "spera")


def propeller_brake(phi: Any) -> Any:
    """The elements on the propeller brake's branch of Ning's residual, phi <= 0 (eq. 10.17;
    ``phi`` in rad or deg, only its sign counts): the rule :func:`residual_inverse` and
    :func:`residual_branch` share, and :func:`branch_formula` writes."""
    return phi <= 0


def residual_branch(phi: Any, on_branch: np.ndarray | None, high_induction: str) -> np.ndarray:
    """The branch of a(k) each element is on, by the name :func:`branch_formula` writes
    (eq. 10.17): "brake" where :func:`propeller_brake`, else ``high_induction`` where
    ``on_branch`` (:func:`residual_inverse`'s mask of the high-induction branch, None
    without a model), else "momentum"."""
    out = np.full(np.shape(value(phi)), "momentum", dtype=object)
    if on_branch is not None:
        out[on_branch] = high_induction
    out[propeller_brake(value(phi))] = "brake"
    return out


def branch_formula(phi_deg: str, k: str, high_induction: str) -> str:
    """The branch of a(k) an element is on (eq. 10.17), as text: "brake" where phi <= 0,
    else the correction named in the switch cell where k is past its branch point, else
    "momentum"."""
    br = '"momentum"'
    for model in reversed(HIGH_INDUCTION.values()):
        if model.sheet is None:
            continue
        br = (f'IF(AND({high_induction}="{model.name}",{k}>{model.branch_formula}),'
              f'"{model.name}",{br})')
    return f'IF({phi_deg}<=0,"brake",{br})'


def induction_slope_formulas(branch: str, k: str, F: str, a: str) -> tuple[str, str]:
    """(da/dk, da/dF) as formulas of the branch cell ``branch`` (:func:`branch_formula`'s
    text), k, F and a (eq. 10.17): each correction's ``slope_formula``, the brake's and
    momentum theory's."""
    a_k = (f"IF({branch}=\"brake\",{brake_induction_slope.formula(k)},"
           f"{momentum_induction_slope.formula(k)})")
    a_F = "0"
    for name in reversed(SLOPE_FORMULA_ORDER):
        s_k, s_F = HIGH_INDUCTION[name].slope_formula(k, F, a)
        a_k = f'IF({branch}="{name}",{s_k},{a_k})'
        if s_F != "0":
            a_F = f'IF({branch}="{name}",{s_F},{a_F})'
    return a_k, a_F


def induction_slope(k: np.ndarray, F: np.ndarray, a: np.ndarray, phi: np.ndarray,
                    high_induction: str) -> tuple[np.ndarray, np.ndarray]:
    """(da/dk, da/dF) (-) of :func:`axial_induction` at (k, F), ``a`` its value (eq. 10.17):
    momentum theory's, the branch's past its branch point, the brake's where phi < 0."""
    k = np.asarray(k, dtype=float)
    a_k = momentum_induction_slope(k)
    a_F = np.zeros_like(k)
    model = HIGH_INDUCTION[high_induction]
    if model.induction is not None:
        m = k > model.branch_k
        if np.any(m):
            s_k, s_F = model.slope(k[m], np.broadcast_to(F, k.shape)[m], np.asarray(a)[m])
            a_k[m] = s_k
            if s_F is not None:
                a_F[m] = s_F
    brake = np.asarray(phi) < 0
    if brake.any():
        a_k[brake] = brake_induction_slope(k[brake])
        a_F[brake] = 0.0
    return a_k, a_F


# --------------------------------------------------------------------------- Ning's residual


@_equation(lambda sin_phi, inv: f"{sin_phi}*{inv}", "section 3, eq. 10.18")
def residual_axial_part(sin_phi: Any, inv: Any, out: np.ndarray | None = None) -> Any:
    """G = sin phi I of Ning's residual R = G - H / lambda_r (-), I = 1/(1 - a) (phi > 0;
    1 + k on momentum theory's branch) or 1 - k (phi <= 0, the propeller brake)."""
    return np.multiply(sin_phi, inv, out=out)


@_equation(lambda cos_phi, kp: f"{cos_phi}*(1-{kp})", "section 3, eq. 10.18")
def residual_tangential_part(cos_phi: Any, kp: Any, out: np.ndarray | None = None) -> Any:
    """H = cos phi (1 - k') of Ning's residual R = G - H / lambda_r (-)."""
    h = np.subtract(1.0, kp, out=out)
    h *= cos_phi
    return h


@_equation(lambda sin_phi, cos_phi, inv, kp, lam: f"{sin_phi}*{inv}-{cos_phi}*(1-{kp})/{lam}",
           "section 3, eq. 10.18")
def ning_residual(sin_phi: Any, cos_phi: Any, inv: Any, kp: Any, lam: Any) -> Any:
    """Ning's residual R(phi) = sin phi I - cos phi (1 - k') / lambda_r (-) (Ning 2014;
    section 3, eq. 10.18): zero where eqs 5.3-5.8, 7.1 and 7.1.a all hold. I as
    :func:`residual_axial_part`'s, lambda_r = V_y / V_x the local speed ratio."""
    return residual_axial_part(sin_phi, inv) - residual_tangential_part(cos_phi, kp) / lam


def residual_inverse_formula(branch: str, k: str, a: str) -> str:
    """I of Ning's residual on the branch the cell ``branch`` names (eq. 10.18); the
    ``formula`` of :func:`residual_inverse`."""
    return f'IF({branch}="brake",1-{k},IF({branch}="momentum",1+{k},1/(1-{a})))'


@_equation(residual_inverse_formula, "section 3, eqs 10.17-10.18")
def residual_inverse(k: Any, F: Any, phi: Any, high_induction: str,
                     out: np.ndarray | None = None,
                     empirical: Callable[[Any, Any, str], Any] = empirical_induction
                     ) -> tuple[Any, np.ndarray | None, Any]:
    """I of Ning's residual (-) on the branch of a(k) each element is on (Ning 2014;
    section 3, eqs 10.17-10.18).

    The branch (as :func:`branch_formula` writes it and :func:`residual_branch` names it):
    the propeller brake where phi <= 0 (:func:`propeller_brake`), else the high-induction
    model ``high_induction`` where k is past its branch point, else momentum theory. I is
    1 - k on the brake, 1/(1 - a) on a high-induction branch and 1 + k on momentum
    theory's (= 1/(1 - a) with a = k/(1 + k), without the pole at k = -1).

    Parameters
    ----------
    k, F, phi : array_like or forward-mode numbers
        Load parameter k (eq. 7.1), Prandtl factor F (eq. 7.2) and inflow angle (rad) of
        each element; numpy arrays or :class:`~bem_sheet.numerics.dual.Dual` /
        :class:`~bem_sheet.numerics.jet.Jet` numbers.
    high_induction : str
        The high-induction model's name (a key of :data:`HIGH_INDUCTION`).
    out : ndarray, optional
        Where to write I (numpy arrays only; the solver's work array).
    empirical : callable, optional
        ``empirical(k, F, high_induction)``, a on the high-induction branch (by default
        :func:`empirical_induction`, which runs on forward-mode numbers too: Glauert's
        through its converged cubic).

    Returns
    -------
    inv : array_like or forward-mode number
        I of each element.
    on_branch : ndarray of bool or None
        The elements on the high-induction branch (None without a model).
    a_branch : array_like or forward-mode number or None
        a on that branch, at ``k[on_branch]`` (None where no element is on it).
    """
    inv = k + 1.0 if out is None else np.add(k, 1.0, out=out)
    on_branch, a_branch = None, None
    if high_induction != "none":
        on_branch = k > HIGH_INDUCTION[high_induction].branch_k
        if on_branch.any():
            a_branch = empirical(k[on_branch], F[on_branch], high_induction)
            with np.errstate(divide="ignore", invalid="ignore"):
                inv[on_branch] = 1.0 / (1.0 - a_branch)
    brake = propeller_brake(phi)
    if brake.any():
        if isinstance(inv, np.ndarray):
            np.copyto(inv, 1.0 - k, where=brake)
        else:
            inv = where(brake, 1.0 - k, inv)
    return inv, on_branch, a_branch


residual_inverse.branch_formula = branch_formula  # type: ignore[attr-defined]


def _residual_inverse_k_slope_formula(branch: str, a_k: str, a: str) -> str:
    return f'IF({branch}="brake",-1,IF({branch}="momentum",1,{a_k}/(1-{a})^2))'


@_equation(_residual_inverse_k_slope_formula, "section 10, eq. 10.18")
def residual_inverse_k_slope(a_k: Any, a: Any, brake: Any, momentum: Any) -> Any:
    """dI/dk (-) of :func:`residual_inverse`'s I on each element's branch (eq. 10.18).

    -1 on the propeller brake (I = 1 - k), 1 on momentum theory's branch (I = 1 + k) and
    da/dk / (1 - a)^2 on a high-induction branch (I = 1/(1 - a)).

    Parameters
    ----------
    a_k, a : array_like or forward-mode numbers
        da/dk (:func:`induction_slope`) and a of each element (-).
    brake, momentum : array_like of bool
        The elements on the propeller brake's branch and on momentum theory's
        (:func:`branch_formula`'s "brake" and "momentum").

    Returns
    -------
    array_like or forward-mode number
        dI/dk of each element. ``formula(branch, a_k, a)`` is the sheet's text of the branch
        cell ``branch`` and the cells of da/dk and a.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        on_branch = a_k / (1 - a) ** 2
    return where(brake, -1.0, where(momentum, 1.0, on_branch))


def _residual_inverse_F_slope_formula(branch: str, a_F: str, a: str) -> str:
    return f'IF(OR({branch}="brake",{branch}="momentum"),0,{a_F}/(1-{a})^2)'


@_equation(_residual_inverse_F_slope_formula, "section 10, eq. 10.18")
def residual_inverse_F_slope(a_F: Any, a: Any, brake: Any, momentum: Any) -> Any:
    """dI/dF (-) of :func:`residual_inverse`'s I on each element's branch (eq. 10.18).

    0 on the propeller brake and on momentum theory's branch (I there does not depend on F),
    da/dF / (1 - a)^2 on a high-induction branch (I = 1/(1 - a)).

    Parameters
    ----------
    a_F, a : array_like or forward-mode numbers
        da/dF (:func:`induction_slope`) and a of each element (-).
    brake, momentum : array_like of bool
        The elements on the propeller brake's branch and on momentum theory's.

    Returns
    -------
    array_like or forward-mode number
        dI/dF of each element. ``formula(branch, a_F, a)`` is the sheet's text.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        on_branch = a_F / (1 - a) ** 2
    return where(np.logical_or(brake, momentum), 0.0, on_branch)


def _residual_phi_slope_formula(sin_phi: str, cos_phi: str, inv: str, inv_k: str, k_phi: str,
                                inv_F: str, F_phi: str, kp: str, kp_phi: str, lam: str) -> str:
    return (f"{cos_phi}*{inv}+{sin_phi}*({inv_k}*{k_phi}+{inv_F}*{F_phi})"
            f"+({sin_phi}*(1-{kp})+{cos_phi}*{kp_phi})/{lam}")


@_jacobian_equation(_residual_phi_slope_formula, "eq. 10.19")
def residual_phi_slope(sin_phi: Any, cos_phi: Any, inv: Any, inv_k: Any, k_phi: Any,
                       inv_F: Any, F_phi: Any, kp: Any, kp_phi: Any, lam: Any) -> Any:
    """dR/dphi (per rad) of :func:`ning_residual` along phi (eq. 10.19): c I + s (I_k
    dk/dphi + I_F dF/dphi) + (s (1 - k') + c dk'/dphi) / lambda_r.

    Parameters
    ----------
    sin_phi, cos_phi : array_like
        sin phi and cos phi.
    inv, inv_k, inv_F : array_like
        I of Ning's residual (:func:`residual_inverse`) and its slopes dI/dk, dI/dF
        (:func:`residual_inverse_k_slope`, :func:`residual_inverse_F_slope`).
    k_phi, F_phi, kp_phi : array_like
        dk/dphi, dF/dphi and dk'/dphi (per rad; :func:`load_parameter_phi_slope`,
        :func:`loss_factor_phi_slope`, :func:`inplane_load_parameter_phi_slope`).
    kp, lam : array_like
        k' and the local speed ratio lambda_r (:func:`local_speed_ratio`).

    Returns
    -------
    array_like
        dR/dphi (1/rad); ``formula`` takes the cells' texts in the same order.
    """
    return (cos_phi * inv + sin_phi * (inv_k * k_phi + inv_F * F_phi)
            + (sin_phi * (1.0 - kp) + cos_phi * kp_phi) / lam)


def _residual_load_slope_formula(sin_phi: str, cos_phi: str, inv_k: str, k_x: str, kp_x: str,
                                 lam: str) -> str:
    return f"{sin_phi}*{inv_k}*{k_x}+{cos_phi}*{kp_x}/{lam}"


def _residual_load_slope(sin_phi: Any, cos_phi: Any, inv_k: Any, k_x: Any, kp_x: Any,
                         lam: Any) -> Any:
    """dR/dx at fixed phi of an input x that moves k and k' alone (by dk/dx, dk'/dx):
    s I_k dk/dx + c dk'/dx / lambda_r (eqs 10.19, 10.22)."""
    return sin_phi * inv_k * k_x + cos_phi * kp_x / lam


@_jacobian_equation(_residual_load_slope_formula, "eq. 10.19")
def residual_theta_slope(sin_phi: Any, cos_phi: Any, inv_k: Any, k_theta: Any, kp_theta: Any,
                         lam: Any) -> Any:
    """dR/dtheta (per deg) of :func:`ning_residual` at fixed phi (eq. 10.19): s dI/dk dk/dtheta
    + c dk'/dtheta / lambda_r (theta moves k and k' alone, through C_N and C_in-plane;
    ``k_theta``, ``kp_theta`` per deg from :func:`load_parameter_theta_slope` and
    :func:`inplane_load_parameter_theta_slope`; the others as :func:`residual_phi_slope`'s).
    ``formula`` takes the cells' texts in the same order."""
    return _residual_load_slope(sin_phi, cos_phi, inv_k, k_theta, kp_theta, lam)


@_jacobian_equation(lambda sin_phi, cos_phi, inv_k, k, kp, chord, lam: _residual_load_slope_formula(
    sin_phi, cos_phi, inv_k, f"{k}/{chord}", f"({kp}/{chord})", lam), "eq. 10.19")
def residual_chord_slope(sin_phi: Any, cos_phi: Any, inv_k: Any, k: Any, kp: Any, chord: Any,
                         lam: Any) -> Any:
    """dR/dc (per m) of :func:`ning_residual` at fixed phi (eq. 10.19): the chord moves k and
    k' alone, through sigma' = B c / (2 pi r), so dk/dc = k / c and dk'/dc = k' / c:
    s dI/dk k / c + c_phi (k' / c) / lambda_r. ``chord`` c (m); the others as
    :func:`residual_phi_slope`'s."""
    return _residual_load_slope(sin_phi, cos_phi, inv_k, k / chord, kp / chord, lam)


@_jacobian_equation(_residual_load_slope_formula, "eq. 10.22")
def residual_aspect_ratio_slope(sin_phi: Any, cos_phi: Any, inv_k: Any, k_ar: Any, kp_ar: Any,
                                lam: Any) -> Any:
    """dR/dAR (-) of :func:`ning_residual` at fixed phi along the Viterna extension's aspect
    ratio (eq. 10.22): as :func:`residual_theta_slope`, of dk/dAR and dk'/dAR
    (:func:`load_parameter_aspect_ratio_slope`,
    :func:`inplane_load_parameter_aspect_ratio_slope`)."""
    return _residual_load_slope(sin_phi, cos_phi, inv_k, k_ar, kp_ar, lam)


# --------------------------------------------------------------------------- loads


def induction_factors(k: np.ndarray, kp: np.ndarray, F: np.ndarray, phi: np.ndarray,
                      high_induction: str = "none", tangential: bool = True
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The element's (a, a') from its load parameters (-): :func:`axial_induction` (section 3,
    eq. 5.8) and, where the tangential induction is on, :func:`tangential_induction` (eq.
    7.1), else a' = 0. ``high_induction`` and ``tangential`` are the case's switches
    (``Model.high_induction``, ``Model.tangential_induction``)."""
    a = axial_induction(k, F, phi, high_induction)
    ap = tangential_induction(kp) if tangential else np.zeros_like(a)
    return a, ap


@_equation(lambda v_axial, a, sin_phi: f"{v_axial}*(1-{a})/{sin_phi}", "eqs 5.4, 7.1.a")
def relative_velocity(vx: Any, vy: Any, a: Any, a_prime: Any) -> Any:
    """Relative velocity V_rel = V_x (1 - a) / sin phi (m/s), eq. 5.4, evaluated as the
    hypotenuse of V_x (1 - a) and V_y (1 + a') so that it stays finite at a = 1 (the
    formula, of V_x, a and sin phi, is the sheet's eq. 5.4)."""
    return np.hypot(vx * (1.0 - a), vy * (1.0 + a_prime))


def dynamic_load(v_rel: Any, chord: Any, blades: Any, rho: Any) -> Any:
    """q = B (1/2) rho V_rel^2 c (N/m per unit force coefficient), eqs 5.10-5.11."""
    return 0.5 * rho * (v_rel * v_rel) * chord * blades


@_equation(lambda blades, rho, v_rel, chord, dr, cn:
           f"{blades}*0.5*{rho}*{v_rel}^2*{chord}*{dr}*{cn}", "eq. 5.10")
def thrust_per_span(v_rel: Any, cn: Any, chord: Any, blades: Any, rho: Any,
                    cos_cone: Any = None) -> Any:
    """Thrust per unit span B (1/2) rho V_rel^2 c C_N (N/m), eq. 5.10 without dr; on a
    coned or curved blade projected to the shaft by ``cos_cone`` (section 7). The formula
    (with the cell ``dr``) is the element's thrust dT (N)."""
    q = dynamic_load(v_rel, chord, blades, rho)
    return q * cn if cos_cone is None else q * cn * cos_cone


@_equation(lambda blades, rho, v_rel, chord, dr, c_inplane, arm:
           f"{blades}*0.5*{rho}*{v_rel}^2*{chord}*{dr}*{c_inplane}*{arm}", "eq. 5.11")
@renamed_keywords(ct="c_inplane")
def torque_per_span(v_rel: Any, c_inplane: Any, chord: Any, blades: Any, rho: Any,
                    arm: Any) -> Any:
    """Torque per unit span B (1/2) rho V_rel^2 c C_in-plane r (N m/m), eq. 5.11 without dr;
    ``arm`` the torque arm (m: r, or z_az on a coned or curved blade, section 7). The
    formula (with the cell ``dr``) is the element's torque dQ (N m). (``c_inplane`` was
    ``ct``; the old keyword still works, with a DeprecationWarning, for one minor version.)"""
    return dynamic_load(v_rel, chord, blades, rho) * c_inplane * arm


def _torque_load_factor_formula(blades: str, rho: str, chord: str, r: str, omega: str,
                                cos_phi: str, kp: str) -> str:
    return f"{blades}/2*{rho}*{chord}*{r}*({omega}*{r})^2/({cos_phi}^2*(1-{kp})^2)"


@_equation(_torque_load_factor_formula, "section 10, eq. 10.20")
def torque_load_factor(blades: Any, rho: Any, chord: Any, r: Any, omega: Any, cos_phi: Any,
                       kp: Any) -> Any:
    """q' = (B/2) rho c r (Omega r)^2 / (cos phi (1 - k'))^2 (N), the factor of the torque per
    span Q' = q' C_in-plane (eq. 10.20): eq. 5.11 without dr, with V_rel = Omega r /
    (cos phi (1 - k')), which equals V (1 - a) / sin phi where Ning's residual is zero.

    Parameters
    ----------
    blades : int
        Number of blades B.
    rho : float
        Air density (kg/m^3).
    chord, r : array_like or forward-mode numbers
        Chord c (m) and radius r (m) of each element.
    omega : float
        Rotor speed Omega (rad/s).
    cos_phi, kp : array_like or forward-mode numbers
        cos phi and the in-plane load parameter k' (eq. 7.1.a) of each element.

    Returns
    -------
    array_like or forward-mode number
        q' of each element (N). ``formula`` takes the cells' references in the same order.
    """
    return blades / 2 * rho * chord * r * (omega * r) ** 2 / (cos_phi ** 2 * (1 - kp) ** 2)


@_jacobian_equation(lambda load_factor, c_inplane: f"{load_factor}*{c_inplane}", "eq. 10.20")
def torque_of_load_factor(load_factor: Any, c_inplane: Any) -> Any:
    """The torque per span Q' = q' C_in-plane (N m/m), eq. 10.20: ``load_factor`` q' (N,
    :func:`torque_load_factor`) times C_in-plane (-)."""
    return load_factor * c_inplane


def _torque_load_slope_formula(load_factor: str, c_inplane_x: str, c_inplane: str, kp: str,
                               kp_x: str) -> str:
    return f"{load_factor}*({c_inplane_x}+{c_inplane}*2*{kp_x}/(1-{kp}))"


def _torque_load_slope(load_factor: Any, c_inplane_x: Any, c_inplane: Any, kp: Any,
                       kp_x: Any) -> Any:
    """dQ'/dx at fixed phi of an input x that moves C_in-plane and k' alone: q' (dC_in-plane/dx
    + C_in-plane 2 dk'/dx / (1 - k')), eqs 10.21-10.22 (q' has (1 - k')^2 below)."""
    return load_factor * (c_inplane_x + c_inplane * 2.0 * kp_x / (1.0 - kp))


@_jacobian_equation(lambda load_factor, c_inplane_alpha, cn, c_inplane, sin_phi, cos_phi, kp, kp_phi:
           f"{load_factor}*({c_inplane_alpha}*{_PER_RAD}+{cn}+{c_inplane}*(2*{sin_phi}/{cos_phi}"
           f"+2*{kp_phi}/(1-{kp})))", "eq. 10.21")
def torque_phi_slope(load_factor: Any, c_inplane_alpha: Any, cn: Any, c_inplane: Any,
                     sin_phi: Any, cos_phi: Any, kp: Any, kp_phi: Any) -> Any:
    """dQ'/dphi (N per rad) of Q' = q' C_in-plane (:func:`torque_of_load_factor`, eq. 10.20)
    at fixed c, theta (eq. 10.21): q' (dC_in-plane/dphi + C_in-plane (2 s / c + 2 dk'/dphi /
    (1 - k'))), dC_in-plane/dphi = dC_in-plane/dalpha + C_N (eq. 10.14; q' holds
    1 / (cos phi (1 - k'))^2).

    Parameters
    ----------
    load_factor : array_like
        q' (N, :func:`torque_load_factor`).
    c_inplane_alpha : array_like
        dC_in-plane/dalpha (per deg).
    cn, c_inplane : array_like
        C_N and C_in-plane (-).
    sin_phi, cos_phi, kp, kp_phi : array_like
        sin phi, cos phi, k' and dk'/dphi (per rad).

    Returns
    -------
    array_like
        dQ'/dphi (N/rad); ``formula`` takes the cells' texts in the same order.
    """
    ct_phi = c_inplane_alpha * (180.0 / np.pi) + cn
    return load_factor * (ct_phi + c_inplane * (2.0 * sin_phi / cos_phi + 2.0 * kp_phi / (1.0 - kp)))


@_jacobian_equation(lambda load_factor, c_inplane, chord, kp:
           f"{load_factor}*{c_inplane}*(1/{chord}+2*({kp}/{chord})/(1-{kp}))", "eq. 10.21")
def torque_chord_slope(load_factor: Any, c_inplane: Any, chord: Any, kp: Any) -> Any:
    """dQ'/dc (N per m) of Q' = q' C_in-plane at fixed phi (eq. 10.21): q' C_in-plane (1 / c +
    2 (k' / c) / (1 - k')), q' being proportional to c and dk'/dc = k' / c."""
    return load_factor * c_inplane * (1.0 / chord + 2.0 * (kp / chord) / (1.0 - kp))


@_jacobian_equation(lambda load_factor, c_inplane_alpha, c_inplane, kp, kp_theta:
           _torque_load_slope_formula(load_factor, f"-{c_inplane_alpha}", c_inplane, kp,
                                      kp_theta), "eq. 10.21")
def torque_theta_slope(load_factor: Any, c_inplane_alpha: Any, c_inplane: Any, kp: Any,
                       kp_theta: Any) -> Any:
    """dQ'/dtheta (N per deg) of Q' = q' C_in-plane at fixed phi (eq. 10.21): q'
    (-dC_in-plane/dalpha + C_in-plane 2 dk'/dtheta / (1 - k')); ``c_inplane_alpha`` per deg,
    ``kp_theta`` from :func:`inplane_load_parameter_theta_slope`."""
    return _torque_load_slope(load_factor, -c_inplane_alpha, c_inplane, kp, kp_theta)


@_jacobian_equation(lambda load_factor, cl_ar, cd_ar, sin_phi, cos_phi, c_inplane, kp, kp_ar:
           _torque_load_slope_formula(
               load_factor, f"({inplane_force_coefficient.formula(cl_ar, cd_ar, sin_phi, cos_phi)})",
               c_inplane, kp, kp_ar), "eq. 10.22")
def torque_aspect_ratio_slope(load_factor: Any, cl_ar: Any, cd_ar: Any, sin_phi: Any,
                              cos_phi: Any, c_inplane: Any, kp: Any, kp_ar: Any) -> Any:
    """dQ'/dAR (N) of Q' = q' C_in-plane at fixed phi along the Viterna extension's aspect
    ratio (eq. 10.22): q' (dC_in-plane/dAR + C_in-plane 2 dk'/dAR / (1 - k')),
    dC_in-plane/dAR = :func:`inplane_force_coefficient` of (dC_L/dAR, dC_D/dAR) =
    (``cl_ar``, ``cd_ar``); ``kp_ar`` from :func:`inplane_load_parameter_aspect_ratio_slope`."""
    return _torque_load_slope(load_factor, inplane_force_coefficient(cl_ar, cd_ar, sin_phi, cos_phi),
                              c_inplane, kp, kp_ar)


@_jacobian_equation(lambda span, width, chord_width: f"-(({span})^2*{width}/SUM({chord_width})^2)",
           "eq. 10.22")
def aspect_ratio_chord_slope(span: Any, widths: Any, chord_widths: Any) -> Any:
    """dAR/dc_j (per m) of the default aspect ratio AR = S^2 / sum(c w)
    (model.case.default_aspect_ratio; eq. 10.22): -S^2 w_j / (sum c w)^2.

    Parameters
    ----------
    span : float
        S = R - R_hub (m).
    widths : array_like
        The element widths w_j (m, numerics.quadrature.element_widths).
    chord_widths : array_like
        c_j w_j (m^2) of every station.

    Returns
    -------
    array_like
        dAR/dc_j of each station (1/m). ``formula(span, width, chord_width)`` of the cell
        texts of S and w_j and the range of c w.
    """
    return -(span ** 2 * widths / chord_widths.sum() ** 2)


@renamed_keywords(ct="c_inplane")
def section_loads_per_span(v_rel: np.ndarray, cn: np.ndarray, c_inplane: np.ndarray,
                           chord: np.ndarray, r: np.ndarray, blades: int, rho: float,
                           cos_cone: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(thrust per span N/m, torque per span N m/m): :func:`thrust_per_span` and
    :func:`torque_per_span` with the arm ``r`` (eqs 5.10 and 5.11 without dr).

    On a coned or curved blade (docs/theory.md section 7) ``r`` is the torque arm z_az and
    the thrust is projected to the shaft by ``cos_cone``, per unit arc length.
    (``c_inplane`` was ``ct``; the old keyword still works, with a DeprecationWarning, for
    one minor version.)
    """
    return (thrust_per_span(v_rel, cn, chord, blades, rho, cos_cone),
            torque_per_span(v_rel, c_inplane, chord, blades, rho, r))
