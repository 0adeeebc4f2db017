"""Rotor design: the ideal chord and twist of a blade (docs/theory.md section 5).

Three methods, each per station at the local speed ratio lambda_r = lambda r / R:

* ``betz`` -- no wake rotation (Manwell, McGowan & Rogers 2009, sec. 3.7.1): a = 1/3,
  a' = 0, tan phi = 2 / (3 lambda_r), c = 8 pi r sin phi / (3 B C_L lambda_r), from
  a/(1 - a) = sigma' C_L cos phi / (4 sin^2 phi) at a = 1/3.
* ``schmitz`` -- Glauert's optimum with wake rotation, the course texts' "Schmitz"
  formulas (Manwell eqs 3.105-3.106; Burton et al. 2011 sec. 3.7): phi = (2/3) atan(1 /
  lambda_r), c = 8 pi r (1 - cos phi) / (B C_L); a = 1 / (1 + 4 sin^2 phi / (sigma' C_L
  cos phi)) and a' = (1 - 3a) / (4a - 1) (Manwell eqs 3.107-3.108).
* ``glauert-tiploss-drag`` -- Glauert's optimum a from 16a^3 - 24a^2 + a(9 - 3x^2) - 1 + x^2
  = 0 (x = lambda_r; Hansen 2008 eq. 6.33), a' = (1 - 3a)/(4a - 1), phi = atan((1 - a) /
  ((1 + a') x)); the chord from the element/momentum balance with Prandtl's tip loss F and
  the drag in C_N: sigma' = 4 F sin^2 phi a / ((1 - a) C_N), C_N = C_L cos phi + C_D sin phi
  (Hansen's design procedure, ch. 6).

Design C_L and alpha: given, or at the airfoil's maximum C_L / C_D. Twist = phi -
alpha_design - pitch (deg). An optional maximum chord clips the stations (marked).
:func:`ideal_cp` is Glauert's ideal power coefficient with wake rotation, from its integral.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.integrate import quad

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.airfoil import NOMINAL_NAME, NominalAirfoil, Polar
from ..model.case import DESIGN_METHODS, Blade, Case, DesignSpec, Model, Operating, Rotor
from .design_equations import (
    betz_ideal_chord,
    betz_inflow_angle,
    glauert_ideal_chord,
    glauert_optimum_a,
    optimum_inflow_angle,
    optimum_tangential_induction,
    schmitz_ideal_chord,
)
from .element import (
    inflow_angle,
    local_solidity,
    normal_force_coefficient,
    swift_induction,
    tip_loss,
)

METHODS = DESIGN_METHODS
#: Wind speed (m/s) of the case a design hands to the solver (Cp does not depend on it).
DESIGN_WIND_SPEED_M_S = 10.0


@dataclass(frozen=True, eq=False)
class RotorDesign:
    """A designed blade: ``table`` (columns r_m, r_over_R, local_tsr, phi_deg, chord_m,
    twist_deg, cl, alpha_deg, a, a_prime, clipped) and ``case``, a Case the solver runs
    directly (a station blade at the design tip speed ratio). Its repr is a summary (method,
    blades, tip radius, design TSR, design C_L and alpha, stations, Glauert's ideal CP at the
    design TSR); in a notebook a small table (``_repr_html_``)."""

    table: pd.DataFrame
    case: Case
    method: str
    design_tsr: float
    cl_design: float
    alpha_design_deg: float
    airfoil: str

    def summary(self) -> dict[str, Any]:
        """Method, airfoil, blades, tip radius (m), design TSR (-), design C_L (-) and alpha
        (deg), stations, stations clipped to the largest chord, and Glauert's ideal CP with
        wake rotation at the design TSR (:func:`ideal_cp`; the bound the design aims at, not
        the designed blade's solved CP)."""
        return {"method": self.method, "airfoil": self.airfoil,
                "blades": self.case.rotor.blades, "tip_radius_m": self.case.rotor.tip_radius_m,
                "design_tsr": self.design_tsr, "cl_design": self.cl_design,
                "alpha_design_deg": self.alpha_design_deg, "stations": len(self.table),
                "clipped": int(self.table["clipped"].sum()),
                "ideal_cp": float(ideal_cp(self.design_tsr)[0])}

    def __repr__(self) -> str:
        s = self.summary()
        return (f"RotorDesign({s['method']!r}: {s['blades']} blades, tip radius "
                f"{s['tip_radius_m']:.6g} m, design TSR {s['design_tsr']:.6g}, C_L "
                f"{s['cl_design']:.4g} at {s['alpha_design_deg']:.4g} deg, {s['stations']} "
                f"stations ({s['clipped']} clipped), ideal CP {s['ideal_cp']:.4f}, airfoil "
                f"{s['airfoil']!r})")

    def _repr_html_(self) -> str:
        s = self.summary()
        rows = [("method", s["method"]), ("airfoil", s["airfoil"]),
                ("blades", str(s["blades"])), ("tip radius", f"{s['tip_radius_m']:.6g} m"),
                ("design TSR", f"{s['design_tsr']:.6g}"),
                ("design C_L", f"{s['cl_design']:.4g} at {s['alpha_design_deg']:.4g} deg"),
                ("stations", f"{s['stations']} ({s['clipped']} clipped)"),
                ("ideal CP (Glauert)", f"{s['ideal_cp']:.4f}")]
        body = "".join(f"<tr><th>{k}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
        return f"<table><caption>RotorDesign</caption>{body}</table>"


@renamed_keywords(alpha_range="alpha_range_deg")
def best_lift_to_drag(airfoil: Any, alpha_range_deg: tuple[float, float] = (0.0, 20.0),
                      step_deg: float = 0.01) -> tuple[float, float]:
    """(alpha_deg, C_L) at the airfoil's maximum C_L / C_D over ``alpha_range_deg`` (deg): a
    grid of ``step_deg`` on the airfoil's own interpolation; the nominal airfoil in closed
    form, alpha = sqrt(CD0 / CD2)."""
    if isinstance(airfoil, NominalAirfoil):
        from ..model.airfoil import NOMINAL_CD0, NOMINAL_CD2, NOMINAL_LIFT_SLOPE_PER_RAD

        a = math.sqrt(NOMINAL_CD0 / NOMINAL_CD2)
        return math.degrees(a), NOMINAL_LIFT_SLOPE_PER_RAD * a
    alpha = np.arange(alpha_range_deg[0], alpha_range_deg[1] + step_deg / 2, step_deg)
    cl, cd = airfoil.coefficients(alpha)
    ratio = np.where(cd > 0, cl / np.where(cd > 0, cd, 1.0), -np.inf)
    i = int(np.argmax(ratio))
    if not (ratio[i] > 0 and math.isfinite(ratio[i])):
        lo, hi = alpha_range_deg
        raise InputError(f"the airfoil has no angle in [{lo:g}, {hi:g}] "
                         "deg with C_L > 0 and C_D > 0 (a positive, finite lift-to-drag "
                         "ratio), so no blade can be designed for it; give --cl and --alpha, "
                         "or another airfoil", source=getattr(airfoil, "source", None) or None,
                         key="--airfoil", show_value=False)
    return float(alpha[i]), float(cl[i])


def ideal_cp(tsr: float | np.ndarray) -> np.ndarray:
    """Glauert's ideal power coefficient with wake rotation (docs/theory.md section 5).

    Cp_max = (8 / lambda^2) integral_0^lambda a' (1 - a) lambda_r^3 d lambda_r (Manwell
    eq. 3.91), with a(lambda_r) from :func:`glauert_optimum_a` (Hansen eq. 6.33) and
    a' = (1 - 3a)/(4a - 1) (Manwell eq. 3.108).

    Parameters
    ----------
    tsr : float or array_like of float
        Tip speed ratio lambda = omega R / V (-, eq. 2.7).

    Returns
    -------
    numpy.ndarray
        Cp_max (-) at each tip speed ratio, shaped as ``tsr`` (at least 1-D): by quadrature,
        0.41550, 0.54540, 0.57948, 0.58523 at lambda = 1, 3, 7, 10; it tends to the Betz
        limit 16/27 (eq. 3.8) as lambda grows.

    References
    ----------
    .. [1] J. F. Manwell, J. G. McGowan and A. L. Rogers, "Wind Energy Explained", 2nd ed.,
       Wiley (2009), sec. 3.7.
    .. [2] M. O. L. Hansen, "Aerodynamics of Wind Turbines", 2nd ed., Earthscan (2008),
       ch. 6.
    """
    lam = np.atleast_1d(np.asarray(tsr, dtype=float))
    out = np.empty(lam.shape)
    for i, L in enumerate(lam.ravel()):
        def integrand(x: float) -> float:
            if x == 0.0:
                return 0.0
            a = float(glauert_optimum_a(x))
            ap = optimum_tangential_induction(a)
            return ap * (1 - a) * x**3

        val, _ = quad(integrand, 0.0, L, epsabs=1e-13, epsrel=1e-12, limit=200)
        out.flat[i] = 8.0 / L**2 * val
    return out


def design_rotor(*, blades: int, tip_radius_m: float, design_tsr: float,
                 airfoil: Polar | NominalAirfoil, airfoil_name: str = NOMINAL_NAME,
                 sections: int = 20, hub_radius_m: float = 0.0, method: str = "schmitz",
                 cl_design: float | None = None, alpha_design_deg: float | None = None,
                 max_chord_m: float | None = None, pitch_deg: float = 0.0) -> RotorDesign:
    """Design the ideal blade (chord, twist) by ``method`` (docs/theory.md section 5; the
    module docstring gives each method's equations).

    Parameters
    ----------
    blades : int
        The number of blades B.
    tip_radius_m, hub_radius_m : float
        The tip and hub radii (m).
    design_tsr : float
        The design tip speed ratio lambda (-).
    airfoil : Polar or NominalAirfoil
        The airfoil of every station; ``airfoil_name`` its name as the case names it.
    sections : int
        The stations: the centres of ``sections`` equal elements from the hub to the tip
        (Swift eq. 5.2).
    method : str
        ``betz``, ``schmitz`` or ``glauert-tiploss-drag``.
    cl_design, alpha_design_deg : float, optional
        The design lift coefficient and angle of attack (deg), together, or neither (then:
        the airfoil's maximum C_L/C_D, :func:`best_lift_to_drag`).
    max_chord_m : float, optional
        The largest chord (m): the stations above it are clipped (marked).
    pitch_deg : float
        The blade pitch (deg): twist = phi - alpha_design - pitch.

    Returns
    -------
    RotorDesign
        The station table and a case the solver runs.

    Notes
    -----
    The inputs are not checked here: :func:`bem_sheet.api.design_rotor` (which also takes
    an airfoil's name or file) checks them first, and the designed rotor after.

    References
    ----------
    .. [1] J. F. Manwell, J. G. McGowan and A. L. Rogers, "Wind Energy Explained", 2nd ed.,
       Wiley (2009), secs. 3.7-3.8.
    .. [2] M. O. L. Hansen, "Aerodynamics of Wind Turbines", 2nd ed., Earthscan (2008),
       ch. 6.
    """
    af = airfoil
    if cl_design is None:
        alpha_design_deg, cl_design = best_lift_to_drag(af)
    cd_design = float(af.coefficients(np.array([alpha_design_deg]))[1][0])
    if not (math.isfinite(cd_design) and cd_design >= 0):
        raise InputError(f"C_D at the design angle {alpha_design_deg:g} deg is {cd_design:g}; "
                         "allowed: >= 0", key="--airfoil", value=airfoil_name)
    B, R, lam = int(blades), float(tip_radius_m), float(design_tsr)
    i = np.arange(1, sections + 1)
    r = hub_radius_m + (i - 0.5) * (R - hub_radius_m) / sections
    x = lam * r / R
    cl = float(cl_design)
    if method == "betz":
        phi = betz_inflow_angle(x)
        chord = betz_ideal_chord(r, B, cl, x, np.sin(phi))
        a = np.full(r.size, 1.0 / 3.0)
        ap = np.zeros(r.size)
    elif method == "schmitz":
        phi = optimum_inflow_angle(x)
        chord = schmitz_ideal_chord(r, B, cl, np.cos(phi))
        sin_phi, cos_phi = np.sin(phi), np.cos(phi)
        # Swift's a (eq. 5.8) with the design's C_N = C_L cos phi (Schmitz's design has no drag)
        cn = normal_force_coefficient(cl, 0.0, sin_phi, cos_phi)
        a = swift_induction(local_solidity(B, chord, r), cn, sin_phi)
        ap = optimum_tangential_induction(a)
    else:  # glauert-tiploss-drag
        a = glauert_optimum_a(x)
        ap = optimum_tangential_induction(a)
        # Glauert's optimum angle (optimum_inflow_angle) as the flow of this a and a' makes it
        phi = inflow_angle(1.0, x, a, ap)
        F = tip_loss(B, r, R, phi)
        sin_phi = np.sin(phi)
        cn = normal_force_coefficient(cl, cd_design, sin_phi, np.cos(phi))
        chord = glauert_ideal_chord(r, B, F, sin_phi, a, cn)
    if not np.all(np.isfinite(chord) & (chord > 0)):
        raise InputError(f"gives chords that are not finite and positive at design C_L "
                         f"{cl:g}, C_D {cd_design:g} (method {method}); allowed: an airfoil "
                         "and design point with C_L > 0", key="--airfoil", value=airfoil_name)
    clipped = np.zeros(r.size, dtype=bool)
    if max_chord_m is not None:
        clipped = chord > max_chord_m
        chord = np.minimum(chord, max_chord_m)
    phi_deg = np.degrees(phi)
    twist = phi_deg - alpha_design_deg - pitch_deg
    table = pd.DataFrame({"r_m": r, "r_over_R": r / R, "local_tsr": x, "phi_deg": phi_deg,
                          "chord_m": chord, "twist_deg": twist, "cl": cl,
                          "alpha_deg": float(alpha_design_deg), "a": a, "a_prime": ap,
                          "clipped": clipped})
    spec = DesignSpec(method, lam, cl, float(alpha_design_deg), cd_design, float(pitch_deg),
                      max_chord_m)
    case = _design_case(table, B, R, hub_radius_m, lam, pitch_deg, af, airfoil_name, method,
                        spec)
    return RotorDesign(table, case, method, lam, cl, float(alpha_design_deg), airfoil_name)


def _design_case(table: pd.DataFrame, B: int, R: float, hub: float, lam: float, pitch: float,
                 af: Any, airfoil: str, method: str, spec: DesignSpec) -> Case:
    n = len(table)
    blade = Blade(table.r_m.to_numpy(), table.chord_m.to_numpy(), table.twist_deg.to_numpy(),
                  tuple([airfoil] * n), (af,), np.zeros(n, dtype=np.intp), "stations", None)
    V = DESIGN_WIND_SPEED_M_S
    op = Operating(V, lam * V / R, pitch, 1.225)
    model = Model(tangential_induction=method != "betz",
                  tip_loss=method == "glauert-tiploss-drag",
                  high_induction="buhl" if method == "glauert-tiploss-drag" else "none")
    title = f"{method} design: B = {B}, R = {R:g} m, design TSR {lam:g}"
    return Case(title, Rotor(B, R, hub), blade, op, model, design=spec)
