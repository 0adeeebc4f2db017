"""The airfoil polars on forward-mode numbers, for the gradients (docs/theory.md eqs 10.7,
10.12 and 10.24).

C_L and C_D as the solver looks them up (AirfoilSet.coefficients), with the slope of the
linear segment as their derivative in alpha (at a table node the segment above it, the
right-hand derivative, as the lookup's row choice; 0 outside a clamped table), the nominal
airfoil's own derivative, and, where the Viterna extension's aspect ratio is the blade's own,
their derivative in it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model.airfoil import (
    VITERNA_AR_CAP,
    VITERNA_CD_MAX_CAP,
    VITERNA_CD_MAX_SLOPE,
    AirfoilSet,
    NominalAirfoil,
    Polar,
    viterna_cd_max,
)
from ..model.case import Case, default_aspect_ratio
from ..model.lookup import wrap_deg
from ..numerics.dual import Dual
from ..numerics.jet import Jet

#: An angle of attack this close to a polar table node (deg) is reported (the notes): there
#: the derivative from the other side of the node differs.
NODE_TOL_DEG = 1e-9


def nominal_duals(af: NominalAirfoil, alpha: Dual) -> tuple[Dual, Dual]:
    """(C_L, C_D) of the nominal airfoil on forward-mode numbers: its one definition,
    NominalAirfoil.coefficients (Swift section 6; Viterna past stall, section 2)."""
    return af.coefficients(alpha)


def nominal_slopes(af: NominalAirfoil, alpha_deg: np.ndarray, aspect_ratio: bool = False
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(dC_L/dalpha, dC_D/dalpha per deg, dC_L/dAR, dC_D/dAR) of the nominal airfoil at
    ``alpha_deg`` (deg; eqs 10.7, 10.12, 10.22): NominalAirfoil.coefficients on forward-mode
    numbers seeded in alpha and, with ``aspect_ratio`` and the Viterna extension, in its
    aspect ratio (else those two are 0). Its spreadsheet formulas: ``nominal_slopes.formula``
    (the alpha slopes) and ``nominal_slopes.aspect_formula`` (the aspect-ratio slopes), the
    closed forms of the same definition; the Jacobian sheet writes them and caches these
    values (LibreOffice, Gnumeric and ``formulas`` recompute one to the other in the tests)."""
    a = np.asarray(alpha_deg, dtype=float)
    alpha = Dual.seed(a, 0, 2)
    ar = (Dual.seed(np.asarray(af.aspect_ratio, float), 1, 2)
          if aspect_ratio and af.post_stall else None)
    cl, cd = af.coefficients(alpha, aspect_ratio=ar)
    dcl, dcd = np.broadcast_to(cl.d, (2,) + a.shape), np.broadcast_to(cd.d, (2,) + a.shape)
    return dcl[0].copy(), dcd[0].copy(), dcl[1].copy(), dcd[1].copy()


def _first_quadrant_angle(x: str) -> tuple[str, str, str]:
    """The wrapped angle w, |w| and the first-quadrant angle b (deg) of the cell ``x``,
    as NominalAirfoil.coefficients folds alpha."""
    w = f"({wrap_deg.formula(x)})"
    m = f"ABS({w})"
    return w, m, f"IF({m}>90,180-{m},{m})"


def _nominal_slopes_formula(x: str, post_stall: str) -> tuple[str, str]:
    """dC_L/dalpha and dC_D/dalpha (per deg) of the nominal airfoil at the cell ``x``
    (deg), the Airfoil sheet's named constants read (eq. 10.7); ``post_stall`` the switch
    cell of the post-stall model."""
    ps = f'{post_stall}="viterna"'
    lin_cl = "Lift_slope*PI()/180"
    lin_cd = f"2*CD2_nominal*RADIANS({x})*PI()/180"
    w, m, b = _first_quadrant_angle(x)
    rb = f"RADIANS({b})"
    cl_b = (f"IF({b}>Stall_deg,CD_max*COS(2*{rb})-K_L*COS({rb})*(1+SIN({rb})^2)"
            f"/SIN({rb})^2,Lift_slope)")
    cd_b = f"IF({b}>Stall_deg,2*CD_max*SIN({rb})*COS({rb})-K_D*SIN({rb}),2*CD2_nominal*{rb})"
    v_cl = f"IF({m}>90,Reflected_lift,1)*{cl_b}*PI()/180"
    v_cd = f"IF({w}<0,-1,1)*IF({m}>90,-1,1)*{cd_b}*PI()/180"
    return f"IF({ps},{v_cl},{lin_cl})", f"IF({ps},{v_cd},{lin_cd})"


def _nominal_aspect_slopes_formula(x: str, post_stall: str) -> tuple[str, str]:
    """dC_L/dAR and dC_D/dAR of the nominal airfoil's Viterna extension at the cell ``x``
    (deg; eq. 10.22): CD_max's slope through K_L and K_D (E&S 2.106-2.108)."""
    w, m, b = _first_quadrant_angle(x)
    rb = f"RADIANS({b})"
    s2c = "SIN(RADIANS(Stall_deg))^2/COS(RADIANS(Stall_deg))"
    on = f'AND({post_stall}="viterna",{b}>Stall_deg,Aspect_ratio<={VITERNA_AR_CAP:g})'
    slope = repr(VITERNA_CD_MAX_SLOPE)
    cl = (f"IF({on},IF({w}<0,-1,1)*IF({m}>90,-Reflected_lift,1)*{slope}*"
          f"(SIN(2*{rb})/2-{s2c}*COS({rb})^2/SIN({rb})),0)")
    cd = f"IF({on},{slope}*(SIN({rb})^2-{s2c}*COS({rb})),0)"
    return cl, cd


nominal_slopes.formula = _nominal_slopes_formula  # type: ignore[attr-defined]
nominal_slopes.aspect_formula = _nominal_aspect_slopes_formula  # type: ignore[attr-defined]
nominal_slopes.equation = "eqs 10.7, 10.22"  # type: ignore[attr-defined]


def polar_duals(airfoils: AirfoilSet, alpha: Dual, index: np.ndarray,
           flags: dict[str, bool], ar: tuple[dict, int] | None = None) -> tuple[Dual, Dual]:
    """(C_L, C_D) as the solver looks them up (AirfoilSet.coefficients), with the slope of
    the linear segment (per deg) as their derivative in alpha (eq. 10.7), and with ``ar``
    (:func:`aspect_ratio_terms`, seed number) their derivative in the Viterna aspect ratio
    (eq. 10.12)."""
    if isinstance(alpha, Jet):
        return _polar_jet(airfoils, alpha, index, flags, ar)
    a = alpha.v
    index = np.asarray(index)
    cl_v, cd_v = airfoils.coefficients(a, index)
    s_cl, s_cd = segment_slopes(airfoils, a, index, flags)
    dd = alpha.dense_derivatives()
    cl = Dual(cl_v, s_cl * dd, alpha.idx, alpha.seeds)
    cd = Dual(cd_v, s_cd * dd, alpha.idx, alpha.seeds)
    for k, af in airfoils.nominal_airfoils:
        m = index == k
        if m.any():  # the definition itself, on alpha's duals and the aspect ratio's seed
            cl[m], cd[m] = af.coefficients(alpha[m], _aspect_seed(af, k, ar, alpha))
    if ar is not None:
        terms, seed = ar
        dcl, dcd = np.zeros(a.shape), np.zeros(a.shape)
        for k, (lo, hi, dA) in terms["pairs"].items():
            mk = index == k
            if mk.any() and not isinstance(hi, NominalAirfoil):
                cl_hi, cd_hi = hi.coefficients(a[mk])
                cl_lo, cd_lo = lo.coefficients(a[mk])
                dcl[mk], dcd[mk] = (cl_hi - cl_lo) / dA, (cd_hi - cd_lo) / dA
        cl = cl + Dual.seed(np.zeros(a.shape), seed, alpha.seeds, dcl)
        cd = cd + Dual.seed(np.zeros(a.shape), seed, alpha.seeds, dcd)
    return cl, cd


def segment_slopes(airfoils: AirfoilSet, a: np.ndarray, index: np.ndarray,
                    flags: dict[str, bool]) -> tuple[np.ndarray, np.ndarray]:
    """d C_L / d alpha and d C_D / d alpha (per deg) of the tables' linear segments at alpha
    (eq. 10.7; 0 outside a clamped table and on analytic airfoils' rows), the segment chosen
    as the lookup chooses it (at a node the one above)."""
    slopes = airfoils.segment_slopes(a, index, NODE_TOL_DEG)
    flags["node"] |= slopes.near_node
    flags["clamped"] |= slopes.clamped
    return slopes.cl_per_deg, slopes.cd_per_deg


def _segment_slopes_formula(table: str, row: str, x: str, lookup: str | None = None
                            ) -> tuple[str, str]:
    """dC_L/dalpha and dC_D/dalpha (per deg) of the workbook's table ``table`` (its named
    columns ``table``_alpha, _cl, _cd) on the segment from row ``row`` (the MATCH of the
    lookup: at a node the segment above it), at the angle cell ``x``; with ``lookup`` (the
    clamped angle's cell) 0 where the table is clamped (eq. 10.7)."""
    out = []
    for q in ("cl", "cd"):
        tab, al = f"{table}_{q}", f"{table}_alpha"
        slope = (f"(INDEX({tab},{row}+1)-INDEX({tab},{row}))"
                 f"/(INDEX({al},{row}+1)-INDEX({al},{row}))")
        out.append(slope if lookup is None else f"IF({lookup}<>{x},0,{slope})")
    return out[0], out[1]


segment_slopes.formula = _segment_slopes_formula  # type: ignore[attr-defined]


def _airfoil_slope(af: Any, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d C_L / d alpha, d C_D / d alpha (per deg) of one airfoil (a table's segment, at a
    node the one above; an analytic airfoil's derivative) at alpha (deg)."""
    if isinstance(af, NominalAirfoil):
        cl, cd = nominal_duals(af, Dual.seed(a, 0, 1))
        return cl.d[0], cd.d[0]
    alpha = np.asarray(af.alpha_deg, float)
    look = wrap_deg(a) if af.full_circle else np.clip(a, alpha[0], alpha[-1])
    i = np.clip(np.searchsorted(alpha, look, side="right") - 1, 0, alpha.size - 2)
    da = alpha[i + 1] - alpha[i]
    out = np.zeros(a.shape, bool) if af.full_circle else (a < alpha[0]) | (a > alpha[-1])
    cl, cd = np.asarray(af.cl, float), np.asarray(af.cd, float)
    return (np.where(out, 0.0, (cl[i + 1] - cl[i]) / da),
            np.where(out, 0.0, (cd[i + 1] - cd[i]) / da))


def _polar_jet(airfoils: AirfoilSet, alpha: Jet, index: np.ndarray, flags: dict[str, bool],
               ar: tuple[dict, int] | None) -> tuple[Jet, Jet]:
    """:func:`polar_duals` on a jet (eq. 10.24): the inner duals as polar_duals gives them; the outer
    part the segment's slope times alpha's outer part (the slope is constant along a linear
    segment, so its own inner derivatives are 0, except in the blade's aspect ratio where the
    Viterna extension depends on it: the slopes' difference quotient between the two
    extensions, exact as C_L and C_D are affine in CD_max); analytic airfoils' rows on the
    jet itself."""
    index = np.asarray(index)
    cl_a, cd_a = polar_duals(airfoils, alpha.a, index, flags, ar)
    if alpha.b is None:
        return Jet(cl_a), Jet(cd_a)
    a = alpha.v
    s_cl, s_cd = segment_slopes(airfoils, a, index, flags)
    cl_b, cd_b = alpha.b * s_cl, alpha.b * s_cd
    if ar is not None:
        terms, seed = ar
        for k, (lo, hi, dA) in terms["pairs"].items():
            mk = index == k
            if mk.any() and not isinstance(hi, NominalAirfoil):
                (hcl, hcd), (lcl, lcd) = _airfoil_slope(hi, a[mk]), _airfoil_slope(lo, a[mk])
                dcl, dcd = np.zeros(a.shape), np.zeros(a.shape)
                dcl[mk], dcd[mk] = (hcl - lcl) / dA, (hcd - lcd) / dA
                cl_b = cl_b + Dual.seed(np.zeros(a.shape), seed, alpha.a.seeds, dcl * alpha.b.v)
                cd_b = cd_b + Dual.seed(np.zeros(a.shape), seed, alpha.a.seeds, dcd * alpha.b.v)
    cl, cd = Jet(cl_a, cl_b), Jet(cd_a, cd_b)
    for k, af in airfoils.nominal_airfoils:
        m = index == k
        if m.any():  # the definition on the jet (the aspect ratio an inner seed)
            cl[m], cd[m] = af.coefficients(alpha[m], _aspect_seed(af, k, ar, alpha))
    return cl, cd


def _aspect_seed(af: NominalAirfoil, k: int, ar: tuple[dict, int] | None, alpha: Dual
                 ) -> Dual | None:
    """The nominal airfoil's aspect ratio as the seed ``ar[1]`` of ``alpha``'s kind (a dual,
    or a jet with no outer part) where the extension's aspect ratio is the blade's own
    (``ar``, :func:`aspect_ratio_terms`, lists airfoil ``k``); else None (its own, fixed)."""
    if ar is None or k not in ar[0]["pairs"] or not af.post_stall:
        return None
    A = np.asarray(af.aspect_ratio, dtype=float)
    if isinstance(alpha, Jet):
        return Jet(Dual.seed(A, ar[1], alpha.a.seeds))
    return Dual.seed(A, ar[1], alpha.seeds)


def aspect_ratio_terms(case: Case) -> dict[str, Any] | None:
    """Where the Viterna extension's aspect ratio is the blade's own (no model.aspect_ratio:
    AR = span / mean chord = S^2 / sum(c_j w_j), S = R - R_hub, w the element widths), the
    polars past stall depend on every chord and radius (eq. 10.12). Returns dAR/d(r_j, c_j,
    R, R_hub) and, per airfoil the extension changes, the extension at two aspect ratios
    (for a table's extension: C_L and C_D are affine in CD_max = 1.11 + 0.018 AR, so their
    difference quotient is the derivative to rounding; the nominal airfoil is differentiated
    in its aspect ratio by its own definition on forward-mode numbers, polar_duals); None
    where nothing depends on it."""
    m, b, rot = case.model, case.blade, case.rotor
    if m.post_stall != "viterna" or m.aspect_ratio is not None:
        return None
    deps = [k for k, af in enumerate(b.airfoils) if isinstance(af, NominalAirfoil)
            or (isinstance(af, Polar) and not af.full_circle)]
    if not deps:
        return None
    n = b.sections
    K = 2 * n + 2
    eye = np.eye(K)
    r = Dual(b.r_m, eye[:, :n])
    c = Dual(b.chord_m, eye[:, n:2 * n])
    tip = Dual.seed(rot.tip_radius_m, 2 * n, K)
    hub = Dual.seed(rot.hub_radius_m, 2 * n + 1, K)
    AR = default_aspect_ratio(r_m=r, chord_m=c, hub_radius_m=hub, tip_radius_m=tip)
    d = AR.d
    A = case.aspect_ratio
    out = {"dr": d[:n], "dc": d[n:2 * n], "dtip": float(d[2 * n]), "dhub": float(d[2 * n + 1]),
           "pairs": {}}
    if viterna_cd_max(A) == VITERNA_CD_MAX_CAP:  # AR > 50: CD_max constant, no dependence
        return None
    lo, hi = A * (1.0 - 1e-3), min(A * (1.0 + 1e-3), 50.0)
    for k in deps:
        af = b.airfoils[k]
        ext = ((lambda x: NominalAirfoil(post_stall=True, aspect_ratio=x))
               if isinstance(af, NominalAirfoil) else af.viterna_extended)
        out["pairs"][k] = (ext(lo), ext(hi), hi - lo)
    return out

