"""The blade-element kernel (docs/theory.md sections 1 and 3).

Everything here works on flat numpy arrays: one entry per (operating point, blade
element) pair, so a whole Cp-TSR sweep is one call with no Python loop per element.
:func:`residual` is Ning's one-equation residual in the inflow angle phi (Ning 2014)
that the bracketing solver drives to zero; :func:`element_state` evaluates Swift's
Table 2 columns from the induction factors (a, a') exactly as the workbook formulas
do, so the engine and the spreadsheet compute the same numbers in the same order.

With every switch off the equations are Swift's basic spreadsheet:
tan phi = V(1-a)/(omega r) (5.3), alpha = phi - theta (5.5), C_N (5.6),
C_in-plane (5.7), a_new = 1/(1 + 4 sin^2 phi/(sigma' C_N)) (5.8).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..model.airfoil import AirfoilSet
from . import stall_delay
from .corrections import effective_k
from .element import (
    force_coefficients,
    hub_loss_exponent,
    induction_factors,
    inflow_angle,
    inplane_force_coefficient,
    inplane_load_parameter,
    load_parameter,
    local_solidity,
    local_speed_ratio,
    normal_force_coefficient,
    prandtl_factor,
    relative_velocity,
    residual_axial_part,
    residual_inverse,
    residual_tangential_part,
    section_loads_per_span,
    tip_loss_exponent,
)
from .workspace import Scratch, WorkViews, thread_scratch

__all__ = ["ElementLoads", "ElementProblem", "ElementQuantities", "ElementState", "Switches",
           "element_quantities", "element_state", "force_coefficients", "local_solidity",
           "residual", "residual_from", "residual_parts", "section_loads_per_span", "sin_cos"]


@dataclass(frozen=True)
class Switches:
    """Named model corrections (CCBlade-style switches)."""

    tangential_induction: bool = False
    tip_loss: bool = False
    hub_loss: bool = False
    high_induction: str = "none"  # none | glauert | buhl | spera
    stall_delay: str = "none"  # none | snel | du-selig | chaviaropoulos-hansen (stall_delay.py)
    skew_momentum_chi0: float = 0.0  # rad: Glauert's yawed momentum (skew.py) where > 0
    root_choice: str = "tightest"  # tightest | ning: which root where there are several (solvers)


#: ElementProblem's per-element arrays other than the residual's constants.
_PER_ELEMENT = ("r", "chord", "twist_deg", "airfoil_index", "pitch_deg", "wind_speed",
                "omega", "vx", "vy")


@dataclass(frozen=True, eq=False)
class ElementProblem:
    """Blade elements at operating points, flattened to 1-D arrays of equal length.

    Units: r, chord, tip_radius, hub_radius in m; twist and pitch in deg; wind speed V
    in m/s; omega in rad/s. ``vx`` and ``vy`` (m/s) are the velocities normal and
    tangential to each element before induction (docs/theory.md section 7, eqs G7 and G8);
    on a flat rotor in uniform axial flow they are V and omega r.
    """

    r: np.ndarray
    chord: np.ndarray
    twist_deg: np.ndarray
    airfoil_index: np.ndarray
    pitch_deg: np.ndarray
    wind_speed: np.ndarray
    omega: np.ndarray
    blades: int
    tip_radius: float
    hub_radius: float
    airfoils: AirfoilSet
    switches: Switches
    vx: np.ndarray
    vy: np.ndarray

    def __post_init__(self) -> None:
        # per-element constants of the residual, computed once (take() slices them)
        if "_const" not in self.__dict__:
            const = {
                "solidity": local_solidity(self.blades, self.chord, self.r),
                "local_tsr": local_speed_ratio(self.vy, self.vx),
                "theta_deg": self.twist_deg + self.pitch_deg,
                # the Prandtl exponents at |sin phi| = 1: divided by |sin phi| at each phi
                "tip_factor": tip_loss_exponent(self.blades, self.r, self.tip_radius),
            }
            if self.hub_radius > 0:
                const["hub_factor"] = hub_loss_exponent(self.blades, self.r, self.hub_radius)
            if self.switches.tip_loss and self.switches.hub_loss and self.hub_radius > 0:
                # both Prandtl exponents' numerators stacked: one exp and arccos for both
                const["loss_factors"] = np.stack([const.pop("tip_factor"),
                                                  const.pop("hub_factor")])
            if self.switches.stall_delay != "none":  # docs/theory.md section 9
                const.update(stall_delay.element_constants(
                    self.switches.stall_delay, self.airfoils, self.airfoil_index, self.chord,
                    self.r, self.tip_radius, self.wind_speed, self.omega, const["theta_deg"]))
            if self.switches.skew_momentum_chi0 > 0:  # theory.md eq. 9.13
                const["skew_tan2"] = np.full(self.r.size,
                                             np.tan(self.switches.skew_momentum_chi0) ** 2)
            if self.airfoils.keyed:
                const["key_offset"] = self.airfoils.key_offsets(self.airfoil_index)
                const["bucket_base"] = self.airfoils.bucket_bases(self.airfoil_index)
            object.__setattr__(self, "_const", const)

    @property
    def size(self) -> int:
        return int(self.r.size)

    @property
    def constants(self) -> dict[str, np.ndarray]:
        """The per-element constants of the residual by name, computed once (solidity,
        local_tsr, theta_deg, the Prandtl exponents at |sin phi| = 1 as tip_factor,
        hub_factor or both stacked as loss_factors, and the models' own where switched on:
        skew_tan2, the stall-delay factors, the keyed lookup's offsets)."""
        return self._const

    @property
    def solidity(self) -> np.ndarray:
        """Local solidity sigma' = B c / (2 pi r)."""
        return self._const["solidity"]

    @property
    def local_tsr(self) -> np.ndarray:
        """Local speed ratio lambda_r = V_y / V_x (omega r / V on a flat rotor, eq. 2.7 at
        radius r)."""
        return self._const["local_tsr"]

    def take(self, mask: np.ndarray, *, residual_only: bool = False,
             scratch: Scratch | None = None) -> ElementProblem:
        """The sub-problem of the elements selected by ``mask`` (boolean or indices).

        ``residual_only`` slices just what :func:`residual` reads (the root finder's
        inner loop); the other per-element arrays are then left out. With ``scratch`` the
        constants are gathered into its arrays (valid until its next such take).
        """
        sub = object.__new__(ElementProblem)
        idx = np.asarray(mask)
        if idx.dtype == bool:  # indices gather faster than a mask, once for all arrays
            idx = np.flatnonzero(idx)
        d = sub.__dict__  # frozen: filled directly (one update costs less than setattrs)
        d.update(self.__dict__)
        for name in _PER_ELEMENT:
            d[name] = None if residual_only and name != "airfoil_index" else d[name][idx]
        # np.take along the last axis: the stacked loss factors are (2, n)
        if scratch is None:
            const = {k: v.take(idx, axis=-1) for k, v in self._const.items()}
        else:
            const = {k: v.take(idx, axis=-1, out=scratch(
                "take_" + k, idx.size, v.dtype, v.shape[0] if v.ndim > 1 else 1), mode="wrap")
                for k, v in self._const.items()}
        d["_const"] = const
        return sub


# --------------------------------------------------------------------------- element state


@dataclass(frozen=True, eq=False)
class ElementLoads:
    """What the rotor totals need from each element (arrays, one entry per element)."""

    a: np.ndarray
    """Axial induction factor a (-)."""
    a_prime: np.ndarray
    """Tangential induction factor a' (-)."""
    phi: np.ndarray
    """Inflow angle phi (rad), Swift eq. 5.3 / 7.1.a."""
    v_rel: np.ndarray
    """Relative velocity V_rel (m/s), eq. 5.4."""
    cn: np.ndarray
    """Normal (thrust-wise) force coefficient C_N (-), eq. 5.6."""
    c_inplane: np.ndarray
    """In-plane (torque-wise) force coefficient C_in-plane (-), eq. 5.7 (Table 2's column
    ``c_inplane``; it was ``ct``, the name of the rotor's thrust coefficient, eq. 5.16)."""

    @property
    def ct(self) -> np.ndarray:
        """Deprecated: :attr:`c_inplane` (the in-plane coefficient, eq. 5.7), with a
        DeprecationWarning, for one minor version."""
        warnings.warn("ElementLoads.ct / ElementState.ct (the in-plane coefficient, eq. 5.7) "
                      "is now c_inplane; ct is the rotor's thrust coefficient (eq. 5.16). The "
                      "old name goes in the next minor version", DeprecationWarning, stacklevel=2)
        return self.c_inplane

    def arrays(self) -> dict[str, np.ndarray]:
        """The fields by name (for checks that treat them all alike)."""
        return {f: getattr(self, f) for f in self.__dataclass_fields__}


@dataclass(frozen=True, eq=False)
class ElementState(ElementLoads):
    """Swift's Table 2 for every element: the loads and everything they follow from."""

    a_new: np.ndarray
    """a from the element's loads, eq. 5.8 (with F and the high-induction branch) (-)."""
    a_prime_new: np.ndarray
    """a' from the element's loads, eq. 7.1 (-)."""
    error: np.ndarray
    """a - a_new, eq. 5.9 (-)."""
    error_prime: np.ndarray
    """a' - a'_new (-)."""
    F: np.ndarray
    """Prandtl loss factor F = F_tip F_hub (-)."""
    F_tip: np.ndarray
    """Prandtl tip loss factor (-)."""
    F_hub: np.ndarray
    """Prandtl hub loss factor (-)."""
    alpha_deg: np.ndarray
    """Angle of attack alpha = phi - (twist + pitch) (deg), eq. 5.5."""
    cl: np.ndarray
    """Lift coefficient C_L (-)."""
    cd: np.ndarray
    """Drag coefficient C_D (-)."""
    k: np.ndarray
    """Load parameter k = sigma' C_N / (4 F sin^2 phi) (-)."""
    kp: np.ndarray
    """Load parameter k' = sigma' C_in-plane / (4 F sin phi cos phi) (-)."""


# --------------------------------------------------------------------------- kernels


def sin_cos(phi: np.ndarray, sin_out: np.ndarray | None = None,
            cos_out: np.ndarray | None = None, work: np.ndarray | None = None
            ) -> tuple[np.ndarray, np.ndarray]:
    """(sin phi, cos phi) from t = tan(phi/2): sin = 2t/(1 + t^2), cos = (1 - t^2)/(1 + t^2).

    numpy evaluates float64 sin and cos one element at a time through the C library but
    tan in SIMD, so one tan and eight arithmetic passes give both for less
    (benchmarks/README.md). Against np.sin and np.cos on [-pi, pi]: sin within 3 units in
    the last place, cos within 2.3e-16 absolute (the test allows 4 ulp and 3e-16), which
    near phi = pi/2 is cos's own uncertainty (phi itself is known to 2.2e-16 there).
    ``sin_out``, ``cos_out`` and ``work`` (arrays of phi's shape) receive the results and
    the temporary when given.
    """
    t = np.multiply(phi, 0.5, out=work)
    np.tan(t, out=t)
    c = np.multiply(t, t, out=cos_out)  # t^2
    d = np.add(c, 1.0, out=sin_out)
    np.divide(1.0, d, out=d)  # 1/(1 + t^2)
    np.subtract(1.0, c, out=c)
    c *= d  # (1 - t^2)/(1 + t^2)
    d *= t
    d += d  # 2t/(1 + t^2)
    return d, c


class ElementQuantities(dict):  # type: ignore[type-arg]
    """:func:`element_quantities`' arrays by name (a dict). ``q["ct"]``, the in-plane
    coefficient's old key, still reads ``q["c_inplane"]``, with a DeprecationWarning, for
    one minor version (``"ct" in q`` and ``q.get("ct")`` do not see it)."""

    def __missing__(self, key: str) -> np.ndarray:
        if key != "ct":
            raise KeyError(key)
        warnings.warn('element_quantities(...)["ct"] (the in-plane coefficient, eq. 5.7) is '
                      'now ["c_inplane"]; ct is the rotor\'s thrust coefficient (eq. 5.16). '
                      "The old key goes in the next minor version", DeprecationWarning,
                      stacklevel=2)
        return self["c_inplane"]


def element_quantities(phi: np.ndarray, p: ElementProblem, reuse: bool = False
                       ) -> dict[str, np.ndarray]:
    """Everything that follows from the inflow angle phi (rad) for the elements of ``p``:
    F, F_tip, F_hub (-), alpha_deg (deg), cl, cd, cn, c_inplane (C_N, C_in-plane; the key
    was ``ct``, :class:`ElementQuantities`), k, kp (-), and sin and cos of phi; the
    equations of :mod:`.element` (eqs 5.5-5.7, 7.2, section 3).

    With ``reuse`` the arrays are this thread's :class:`Scratch` (valid until the next
    evaluation with ``reuse``): the root finder's inner loop, whose caller holds
    ``np.errstate(divide="ignore", invalid="ignore")``.
    """
    if not reuse:
        with np.errstate(divide="ignore", invalid="ignore"):
            return _quantities_into(phi, p, WorkViews(None, phi.size))
    return _quantities_into(phi, p, thread_scratch().at(phi.size))



def _loss_factors(s: np.ndarray, p: ElementProblem, w: WorkViews
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(F, F_tip, F_hub) at sin phi = ``s``: element.prandtl_factor of the exponents
    element.tip_loss_exponent and hub_loss_exponent, whose phi-free part (their value at
    |sin phi| = 1, ElementProblem's constants) is divided by |sin phi| here (eq. 7.2)."""
    sw, const = p.switches, p._const
    abs_s = np.abs(s, out=w["abs_sin"])
    if "loss_factors" in const:  # tip and hub in one evaluation
        f = np.divide(const["loss_factors"], abs_s, out=w["loss"])
        F_tip, F_hub = prandtl_factor(f, out=f)
        return np.multiply(F_tip, F_hub, out=w["F"]), F_tip, F_hub
    F_tip = prandtl_factor(const["tip_factor"] / abs_s) if sw.tip_loss else None
    F_hub = prandtl_factor(const["hub_factor"] / abs_s) if sw.hub_loss else None
    if F_tip is None and F_hub is None:
        F_tip = F_hub = F = np.ones_like(s)
    elif F_hub is None:
        F_hub, F = np.ones_like(s), F_tip
    elif F_tip is None:
        F_tip, F = np.ones_like(s), F_hub
    else:
        F = F_tip * F_hub
    return F, F_tip, F_hub


def _quantities_into(phi: np.ndarray, p: ElementProblem, w: WorkViews) -> dict[str, np.ndarray]:
    """:func:`element_quantities` with the work arrays from ``w`` and errstate already set."""
    const = p._const
    s, c = sin_cos(phi, w["sin"], w["cos"], w["tmp"])
    F, F_tip, F_hub = _loss_factors(s, p, w)
    alpha_deg = np.degrees(phi, out=w["alpha"])
    alpha_deg -= const["theta_deg"]  # eq. 5.5
    if "key_offset" in const:
        cl, cd = p.airfoils.keyed_coefficients(alpha_deg, const["key_offset"],
                                               const["bucket_base"], w)
    else:
        cl, cd = p.airfoils.coefficients(alpha_deg, p.airfoil_index)
    if "sd_fl" in const:  # rotational augmentation of the 2-D polar (theory.md eqs 9.1-9.2)
        cl, cd = stall_delay.apply(cl, cd, alpha_deg, const)
    tmp = w["tmp"]
    cn = normal_force_coefficient(cl, cd, s, c, out=w["cn"], work=tmp)  # 5.6
    c_inplane = inplane_force_coefficient(cl, cd, s, c, out=w["c_inplane"], work=tmp)  # 5.7
    sigma = const["solidity"]
    k = load_parameter(sigma, cn, F, s, out=w["k"], work=w["four_f_s"])
    if "skew_tan2" in const:  # Glauert's yawed momentum as k_eff (theory.md eqs 9.13-9.14)
        k[...] = effective_k(k, const["skew_tan2"])
    if p.switches.tangential_induction:
        kp = inplane_load_parameter(sigma, c_inplane, F, s, c, out=w["kp"], work=tmp)
    else:
        kp = np.zeros_like(phi)
    return ElementQuantities(F=F, F_tip=F_tip, F_hub=F_hub, alpha_deg=alpha_deg, cl=cl, cd=cd,
                             cn=cn, c_inplane=c_inplane, k=k, kp=kp, sin=s, cos=c)


def residual(phi: np.ndarray, p: ElementProblem) -> np.ndarray:
    """Ning's residual R(phi) = sin phi/(1-a) - cos phi (1 - kp)/lambda_r (phi > 0),
    sin phi (1 - k) - cos phi (1 - kp)/lambda_r (phi < 0, propeller brake).

    A root makes tan phi = V(1-a)/(omega r (1+a')) (eq. 7.1.a) with a, a' from the
    element's own loads.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return residual_from(element_quantities(phi, p, reuse=True), phi, p)


def residual_from(q: dict[str, np.ndarray], phi: np.ndarray, p: ElementProblem,
                  out: np.ndarray | None = None) -> np.ndarray:
    """:func:`residual` from the element quantities ``q = element_quantities(phi, p)`` already computed
    (into ``out`` when given): G - H / lambda_r with G and H of :func:`residual_parts`
    (element.ning_residual, in place)."""
    g, h = _residual_parts(q, phi, p, out, thread_scratch().at(phi.size)["inv"])
    h /= p.local_tsr
    g -= h
    return g


def residual_parts(q: dict[str, np.ndarray], phi: np.ndarray, p: ElementProblem
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Ning's residual as R = G(phi) - H(phi) / lambda_r: G = sin phi/(1 - a) (phi > 0;
    sin phi (1 - k) for phi <= 0) and H = cos phi (1 - kp), from ``q = element_quantities(phi, p)``.

    Neither part depends on the local speed ratio lambda_r, only on phi and the element,
    so one table of G and H serves an element at every tip speed ratio (the brackets
    :mod:`.solvers` builds from a table of these parts); :func:`residual_from` computes R
    from them.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return _residual_parts(q, phi, p, None, None)


def _residual_parts(q: dict[str, np.ndarray], phi: np.ndarray, p: ElementProblem,
                    g_out: np.ndarray | None, h_out: np.ndarray | None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`residual_parts` into ``g_out`` and ``h_out`` when given."""
    inv = residual_inverse(q["k"], q["F"], phi, p.switches.high_induction, out=h_out)[0]
    g = residual_axial_part(q["sin"], inv, out=g_out)
    h = residual_tangential_part(q["cos"], q["kp"], out=inv)
    return g, h


def element_state(a: np.ndarray, a_prime: np.ndarray, p: ElementProblem) -> ElementState:
    """Swift's Table 2 columns from the induction factors, as the workbook computes them.

    phi = atan2(V_x(1-a), V_y (1+a')) (5.3, 7.1.a; V_x = V and V_y = omega r on a flat
    rotor, section 7 otherwise); F from phi; alpha = phi - theta
    (5.5); CL, CD; C_N, C_in-plane (5.6, 5.7); V_rel = V(1-a)/sin phi (5.4, evaluated as
    the hypotenuse so that it stays finite at a = 1); a_new (5.8 with section 7);
    error = a - a_new (5.9); thrust and torque per unit span,
    B (1/2) rho V_rel^2 c C_N and B (1/2) rho V_rel^2 c C_in-plane r (5.10, 5.11)
    without rho and dr (the caller applies them).
    """
    phi = inflow_angle(p.vx, p.vy, a, a_prime)
    q = element_quantities(phi, p)
    del q["sin"], q["cos"]
    a_new, ap_new = induction_factors(q["k"], q["kp"], q["F"], phi, p.switches.high_induction,
                                      p.switches.tangential_induction)
    v_rel = relative_velocity(p.vx, p.vy, a, a_prime)
    return ElementState(a=a, a_prime=a_prime, a_new=a_new, a_prime_new=ap_new, error=a - a_new,
                        error_prime=a_prime - ap_new, phi=phi, v_rel=v_rel, **q)
