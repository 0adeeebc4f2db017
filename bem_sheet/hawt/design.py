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

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.integrate import quad

from ..errors import InputError
from ..inputs.fileio import atomic_write_text, case_file_paths, write_csv
from ..inputs.polars import load_airfoil
from ..inputs.validate import Origin, validate_rotor
from ..model.airfoil import NOMINAL_NAME, NominalAirfoil, Polar
from ..model.case import (
    DESIGN_METHODS,
    MAX_TIP_RADIUS_M,
    MAX_TIP_SPEED_RATIO,
    Blade,
    Case,
    DesignSpec,
    Model,
    Operating,
    Rotor,
)
from .corrections import tip_loss

METHODS = DESIGN_METHODS
#: Wind speed (m/s) of the case a design hands to the solver (Cp does not depend on it).
DESIGN_WIND_SPEED_M_S = 10.0


@dataclass(frozen=True, eq=False)
class RotorDesign:
    """A designed blade: ``table`` (columns r_m, r_over_R, local_tsr, phi_deg, chord_m,
    twist_deg, cl, alpha_deg, a, a_prime, clipped) and ``case``, a Case the solver runs
    directly (a station blade at the design tip speed ratio)."""

    table: pd.DataFrame
    case: Case
    method: str
    design_tsr: float
    cl_design: float
    alpha_design_deg: float
    airfoil: str


def best_lift_to_drag(airfoil: Any, alpha_range: tuple[float, float] = (0.0, 20.0),
                      step_deg: float = 0.01) -> tuple[float, float]:
    """(alpha_deg, C_L) at the airfoil's maximum C_L / C_D over ``alpha_range`` (a fine grid
    on the airfoil's own interpolation; the nominal airfoil in closed form: alpha =
    sqrt(CD0 / CD2))."""
    if isinstance(airfoil, NominalAirfoil):
        from ..model.airfoil import NOMINAL_CD0, NOMINAL_CD2, NOMINAL_LIFT_SLOPE_PER_RAD

        a = math.sqrt(NOMINAL_CD0 / NOMINAL_CD2)
        return math.degrees(a), NOMINAL_LIFT_SLOPE_PER_RAD * a
    alpha = np.arange(alpha_range[0], alpha_range[1] + step_deg / 2, step_deg)
    cl, cd = airfoil.coefficients(alpha)
    ratio = np.where(cd > 0, cl / np.where(cd > 0, cd, 1.0), -np.inf)
    i = int(np.argmax(ratio))
    if not (ratio[i] > 0 and math.isfinite(ratio[i])):
        raise InputError(f"the airfoil has no angle in [{alpha_range[0]:g}, {alpha_range[1]:g}] "
                         "deg with C_L > 0 and C_D > 0 (a positive, finite lift-to-drag "
                         "ratio), so no blade can be designed for it; give --cl and --alpha, "
                         "or another airfoil", source=getattr(airfoil, "source", None) or None,
                         key="--airfoil", show_value=False)
    return float(alpha[i]), float(cl[i])


def glauert_optimum_a(x: np.ndarray) -> np.ndarray:
    """a of Glauert's optimum rotor at local speed ratio x, the root in [1/4, 1/3) of
    16a^3 - 24a^2 + a(9 - 3x^2) - 1 + x^2 = 0 (Hansen 2008 eq. 6.33; x^2 = (1-a)(4a-1)^2 /
    (1-3a)), in closed form: with the optimum's inflow angle phi = (2/3) atan(1/x) and
    a' = (1-3a)/(4a-1), tan phi = (1-a)/((1+a') x) becomes 4a^2 + (y - 5)a + 1 = 0,
    y = x tan phi, so a = ((5 - y) - sqrt((5 - y)^2 - 16)) / 8. No cancellation: y < 2/3
    keeps the square root above 1.6. (The workbook's Design sheet uses the same formula.)"""
    x = np.asarray(x, dtype=float)
    with np.errstate(divide="ignore"):
        phi = (2.0 / 3.0) * np.arctan(1.0 / x)
    y = x * np.tan(phi)
    return ((5.0 - y) - np.sqrt((5.0 - y) ** 2 - 16.0)) / 8.0


def ideal_cp(tsr: float | np.ndarray) -> np.ndarray:
    """Glauert's ideal power coefficient with wake rotation (Manwell eq. 3.91):
    Cp = (8 / lambda^2) integral_0^lambda a' (1 - a) lambda_r^3 d lambda_r, with a(lambda_r)
    from :func:`glauert_optimum_a` and a' = (1 - 3a)/(4a - 1). Evaluated by quadrature;
    tends to the Betz limit 16/27 as lambda grows."""
    lam = np.atleast_1d(np.asarray(tsr, dtype=float))
    out = np.empty(lam.shape)
    for i, L in enumerate(lam.ravel()):
        def integrand(x: float) -> float:
            if x == 0.0:
                return 0.0
            a = float(glauert_optimum_a(x))
            ap = (1 - 3 * a) / (4 * a - 1)
            return ap * (1 - a) * x**3

        val, _ = quad(integrand, 0.0, L, epsabs=1e-13, epsrel=1e-12, limit=200)
        out.flat[i] = 8.0 / L**2 * val
    return out


def design_rotor(*, blades: int, tip_radius_m: float, design_tsr: float,
                 airfoil: str = NOMINAL_NAME, sections: int = 20, hub_radius_m: float = 0.0,
                 method: str = "schmitz", cl_design: float | None = None,
                 alpha_design_deg: float | None = None, max_chord_m: float | None = None,
                 pitch_deg: float = 0.0, base_dir: Path | None = None) -> RotorDesign:
    """Design the ideal blade (chord, twist) by ``method`` (see the module docstring).

    Stations are the centres of ``sections`` equal elements from the hub to the tip (Swift
    eq. 5.2). ``cl_design`` and ``alpha_design_deg`` together, or neither (then: the
    airfoil's maximum C_L/C_D). Units: m, deg.
    """
    _check(blades, tip_radius_m, design_tsr, sections, hub_radius_m, method, cl_design,
           alpha_design_deg, max_chord_m, pitch_deg)
    af = load_airfoil(airfoil, base_dir=base_dir if base_dir is not None else Path.cwd())
    if cl_design is None:
        alpha_design_deg, cl_design = best_lift_to_drag(af)
    cd_design = float(af.coefficients(np.array([alpha_design_deg]))[1][0])
    if not (math.isfinite(cd_design) and cd_design >= 0):
        raise InputError(f"C_D at the design angle {alpha_design_deg:g} deg is {cd_design:g}; "
                         "allowed: >= 0", key="--airfoil", value=airfoil)
    B, R, lam = int(blades), float(tip_radius_m), float(design_tsr)
    i = np.arange(1, sections + 1)
    r = hub_radius_m + (i - 0.5) * (R - hub_radius_m) / sections
    x = lam * r / R
    cl = float(cl_design)
    if method == "betz":
        phi = np.arctan2(2.0, 3.0 * x)
        chord = 8 * np.pi * r * np.sin(phi) / (3 * B * cl * x)
        a = np.full(r.size, 1.0 / 3.0)
        ap = np.zeros(r.size)
    elif method == "schmitz":
        phi = (2.0 / 3.0) * np.arctan(1.0 / x)
        chord = 8 * np.pi * r * (1 - np.cos(phi)) / (B * cl)
        sigma = B * chord / (2 * np.pi * r)
        a = 1.0 / (1.0 + 4 * np.sin(phi) ** 2 / (sigma * cl * np.cos(phi)))
        ap = (1 - 3 * a) / (4 * a - 1)
    else:  # glauert-tiploss-drag
        a = glauert_optimum_a(x)
        ap = (1 - 3 * a) / (4 * a - 1)
        phi = np.arctan2(1 - a, (1 + ap) * x)
        F = tip_loss(B, r, R, phi)
        cn = cl * np.cos(phi) + cd_design * np.sin(phi)
        sigma = 4 * F * np.sin(phi) ** 2 * a / ((1 - a) * cn)
        chord = 2 * np.pi * r * sigma / B
    if not np.all(np.isfinite(chord) & (chord > 0)):
        raise InputError(f"gives chords that are not finite and positive at design C_L "
                         f"{cl:g}, C_D {cd_design:g} (method {method}); allowed: an airfoil "
                         "and design point with C_L > 0", key="--airfoil", value=airfoil)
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
    case = _design_case(table, B, R, hub_radius_m, lam, pitch_deg, af, airfoil, method, spec)
    return RotorDesign(table, case, method, lam, cl, float(alpha_design_deg), airfoil)


def _check(blades, R, lam, sections, hub, method, cl, alpha, max_chord, pitch) -> None:
    def num(v: Any) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)

    if isinstance(blades, bool) or not isinstance(blades, int) or not 1 <= blades <= 20:
        raise InputError("must be a whole number in [1, 20]", key="--blades", value=blades)
    if not (num(R) and 0 < R <= MAX_TIP_RADIUS_M):
        raise InputError(f"must be a number in (0, {MAX_TIP_RADIUS_M:g}] (m)", key="--radius",
                         value=R)
    if not (num(lam) and 0 < lam <= MAX_TIP_SPEED_RATIO):
        raise InputError(f"must be a number in (0, {MAX_TIP_SPEED_RATIO:g}]", key="--tsr",
                         value=lam)
    if isinstance(sections, bool) or not isinstance(sections, int) or not 1 <= sections <= 1000:
        raise InputError("must be a whole number in [1, 1000]", key="--sections", value=sections)
    if not (num(hub) and 0 <= hub < R):
        raise InputError(f"must be a number in [0, {R:g}) m (below the tip radius)",
                         key="--hub-radius", value=hub)
    if method not in METHODS:
        raise InputError(f"must be one of: {', '.join(METHODS)}", key="--method", value=method)
    if (cl is None) != (alpha is None):
        raise InputError("give both --cl and --alpha, or neither (then the airfoil's maximum "
                         "CL/CD is used)", key="--cl", show_value=False)
    if cl is not None and not (num(cl) and 0 < cl <= 3):
        raise InputError("must be a number in (0, 3]", key="--cl", value=cl)
    if alpha is not None and not (num(alpha) and -30 <= alpha <= 30):
        raise InputError("must be a number in [-30, 30] deg", key="--alpha", value=alpha)
    if max_chord is not None and not (num(max_chord) and max_chord > 0):
        raise InputError("must be a number > 0 (m)", key="--max-chord", value=max_chord)
    if not (num(pitch) and -90 <= pitch <= 90):
        raise InputError("must be a number in [-90, 90] deg", key="--pitch", value=pitch)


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
    keys = {"r_m": "--sections", "chord_m": "chord (from --cl, --airfoil, --tsr)",
            "twist_deg": "twist (from --alpha, --pitch, --tsr)", "prebend_m": "",
            "presweep_m": ""}
    validate_rotor(B, R, hub, blade.r_m, blade.chord_m, blade.twist_deg, None, None,
                   Origin({"blades": ("design", "--blades"), "tip_radius_m": ("design", "--radius"),
                           "hub_radius_m": ("design", "--hub-radius")},
                          lambda f, i: ("design", f"station {i + 1}: {keys[f]}"),
                          ("design", "--sections")))
    return Case(title, Rotor(B, R, hub), blade, op, model, design=spec)


def write_design_case(design: RotorDesign, path: str | Path, *, force: bool = False) -> Path:
    """Write the design as a case file (TOML) and its station table (``<stem>_blade.csv``)
    beside it; ``bem-sheet solve`` and ``bem-sheet workbook`` then read it. Never clobbers
    without ``force``; both files are written atomically."""
    path, csv_path = case_file_paths(path, force=force)
    af_spec = design.airfoil
    if isinstance(design.case.blade.airfoils[0], Polar) and Path(af_spec).is_file():
        af_spec = str(Path(af_spec).resolve())
    c = design.case
    stations = design.table[["r_m", "chord_m", "twist_deg"]].assign(airfoil=af_spec)
    m = c.model

    def q(s: str) -> str:
        return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'

    toml = "\n".join([
        f"# Designed by bem_sheet ({design.method}); stations in {csv_path.name}",
        f"# design C_L {design.cl_design:.6g} at alpha {design.alpha_design_deg:.6g} deg",
        f"title = {q(c.title)}", "", "[rotor]", f"blades = {c.rotor.blades}",
        f"tip_radius_m = {c.rotor.tip_radius_m!r}", f"hub_radius_m = {c.rotor.hub_radius_m!r}",
        "", "[blade]", f"stations = {q(csv_path.name)}", "", "[operating]",
        f"wind_speed_m_s = {c.operating.wind_speed_m_s!r}",
        f"omega_rad_s = {c.operating.omega_rad_s!r}",
        f"pitch_deg = {c.operating.pitch_deg!r}",
        f"air_density_kg_m3 = {c.operating.air_density_kg_m3!r}", "", "[model]",
        f"tangential_induction = {str(m.tangential_induction).lower()}",
        f"tip_loss = {str(m.tip_loss).lower()}", f"high_induction = {q(m.high_induction)}", "",
        "[design]", f"method = {q(design.method)}", f"design_tsr = {design.design_tsr!r}",
        f"cl_design = {design.cl_design!r}", f"alpha_design_deg = {design.alpha_design_deg!r}",
        f"cd_design = {c.design.cd_design!r}", f"pitch_deg = {c.design.pitch_deg!r}",
        *([f"max_chord_m = {c.design.max_chord_m!r}"] if c.design.max_chord_m else []), ""])
    write_csv(stations, csv_path, force=force, float_format="%.12g")
    atomic_write_text(path, toml, force=force)
    return path
