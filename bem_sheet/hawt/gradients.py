"""Exact gradients of a solve: implicit differentiation of Ning's residual (docs/theory.md
section 10).

At a converged element the inflow angle phi is a root of Ning's residual R(phi, x) = 0
(kernel.residual), x the element's inputs. The implicit function theorem gives

    d phi / d x = -(dR/dx) / (dR/dphi)                                          (10.1)

per element; the loads per span L(phi, x) then change by dL/dx + dL/dphi d phi/dx (10.3),
and the rotor totals by the integration weights' own derivatives (10.4-10.5). The partials
come from forward-mode dual numbers (:mod:`bem_sheet.hawt.dual`) run through the same
equations the kernel evaluates at the root, with one seed per element input (the inflow
angle, theta = twist + pitch, the local speed ratio V_y / V_x (eq. 10.11), and sigma' and the
loss factor F (eq. 10.13), or r, chord, tip and hub radius where the skew or stall-delay
models read them, and the skew inputs where a case uses them); the geometry (eqs G1-G10) is
differentiated on the stations, with
three seeds for the radii (a station's radius moves its own and its two neighbours' cone
angles and weights, so stations three apart never share an element: eq. 10.6), and chained
to the elements by hand. No finite differences: the result is the derivative of the
converged solution, whatever the root finder's path.

Where r and c enter only through sigma' and F and the case has no skew, stall-delay or
Viterna aspect-ratio seed (:func:`.fastchain.qualifies`), the partials along those five
seeds are written out by hand in plain arrays (:mod:`bem_sheet.hawt.fastchain`, used by
``do_block`` while :data:`USE_FAST_CHAIN`); the dual evaluation (:func:`_chain`) serves
every other case, and is the reference the closed form is tested against
(tests/test_gradient_speed_paths.py).

Kinks (the notes): the polar is linear between table nodes; at a node the slope of the
segment above it is used (the right-hand derivative, as the lookup's row choice); outside
a clamped table the slope is 0; at a high-induction branch point momentum theory's side
is used (the branch is taken for k above it).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.airfoil import (
    NOMINAL_CD0,
    NOMINAL_CD2,
    NOMINAL_LIFT_SLOPE_PER_RAD,
    REFLECTED_LIFT_SCALE,
    AirfoilSet,
    NominalAirfoil,
    Polar,
    wrap_deg,
)
from ..model.case import Case
from . import fastchain as _fastchain
from . import stall_delay as _stall_delay
from .corrections import (
    HIGH_INDUCTION,
    buhl_induction,
    glauert_induction,
    momentum_induction,
    prandtl_factor,
    spera_induction,
)
from .dual import Dual, concatenate, cumsum, where
from .geometry import sector_azimuths
from .jet import Jet
from .kernel import ElementProblem, force_coefficients, local_solidity
from .problem import (
    CHUNK_ELEMENTS,
    build_problem,
    element_loads_per_span,
    integration_weights,
    rotor_totals,
)
from .skew import PITT_PETERS_FACTOR, WAKE_SKEW_SLOPE, correct_solution, inflow_skew

OUTPUTS = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq")
SPAN_OUTPUTS = ("thrust_per_span_N_m", "torque_per_span_N")  # per element, wrt its own station's variables
STATION_VARIABLES = ("chord_m", "twist_deg", "r_m")
SCALAR_VARIABLES = ("pitch_deg", "rotor_speed_rpm", "wind_speed_m_s", "precone_deg", "tilt_deg",
                    "yaw_deg", "tip_radius_m", "hub_radius_m", "shear_exponent")

_RPM = math.pi / 30.0  # d omega / d rpm
#: An angle of attack this close to a polar table node (deg) is reported (the notes): there
#: the derivative from the other side of the node differs.
NODE_TOL_DEG = 1e-9
#: The station geometry's duals per case (a case is frozen; power curves and optimisers
#: differentiate the same case many times).
_GEOMETRY: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: Most derivative values one point_gradients call returns (160 MB of float64).
MAX_GRADIENT_VALUES = 20_000_000
#: Elements per block of the derivative evaluation (point_gradients; smaller blocks were
#: slower: 1024 elements 1.8x, 4096 1.15x the time of 20,000 on the 1000-point sweep).
BLOCK_ELEMENTS = 20_000
_DEG = math.pi / 180.0
#: Where a case qualifies (fastchain.qualifies), the element chain's partials in closed form
#: (:mod:`.fastchain`) in place of the dual evaluation (_chain), which they equal to 1e-12.
USE_FAST_CHAIN = True


@dataclass(frozen=True, eq=False)
class PointGradients:
    """Values and exact derivatives at n operating points (docs/theory.md section 10).

    ``values[output]``: (n,) for :data:`OUTPUTS` (the numbers point_loads and rotor_totals
    give), (n, stations) for :data:`SPAN_OUTPUTS` (loads per unit span, N/m and N m/m,
    averaged over the azimuth sectors). ``gradients[output][variable]``: (n,) for a
    scalar variable, (n, stations) for a station variable, per unit of the variable's name;
    for the span outputs d(load at station j)/d(variable at station j) (station variables
    only). ``converged``: (n,) every element of the point converged. ``notes``: the
    one-sided derivatives given at kinks, and anything not differentiated.
    """

    values: dict[str, np.ndarray]
    gradients: dict[str, dict[str, np.ndarray]]
    converged: np.ndarray
    notes: list[str] = field(default_factory=list)
    unconverged_elements: np.ndarray | None = None
    """(n,) how many elements of each point did not converge (as point_loads counts)."""
    chain_mismatch: float = 0.0
    """The largest relative difference between the loads per span the dual evaluation
    gives at the roots and the solver's (a check: rounding only, below 1e-12)."""


# --------------------------------------------------------------------------- geometry


def _local_cone(x: Dual, z: Dual) -> Dual:
    """Eq. G4 on duals (geometry.local_cone)."""
    n = x.size
    if n == 1:
        return Dual.const(np.zeros(1), x.seeds)
    seg = np.arctan2(-(x[1:] - x[:-1]), z[1:] - z[:-1])
    return concatenate([seg[:1], 0.5 * (seg[:-1] + seg[1:]), seg[-1:]])


def _weigh(kind: str, x: Dual, hub: Any, tip: Any) -> Dual:
    """case.element_widths / case.trapezoid_weights on duals."""
    k = x.seeds
    hub = hub if isinstance(hub, Dual) else Dual.const(np.atleast_1d(hub), k)
    tip = tip if isinstance(tip, Dual) else Dual.const(np.atleast_1d(tip), k)
    hub, tip = hub.reshape(1), tip.reshape(1)
    if kind == "trapezoid":
        xx = concatenate([hub, x, tip])
        return 0.5 * (xx[2:] - xx[:-2])
    edges = concatenate([hub, 0.5 * (x[1:] + x[:-1]), tip])
    return edges[1:] - edges[:-1]


def _geometry(case: Case) -> tuple[dict[str, Dual], list[str], list[str]]:
    """Station and sector quantities as duals over the geometry seeds (eqs G1-G10):
    r colours r0, r1, r2 (station j seeds colour j mod 3), precone, tilt, yaw, shear, tip and
    hub radius (all per deg / per m / per unit). Returns (quantities, seed names, notes)."""
    b, rot, op = case.blade, case.rotor, case.operating
    n = b.sections
    nc = min(3, n)
    names = [f"r{m}" for m in range(nc)] + ["precone_deg", "tilt_deg", "yaw_deg",
                                             "shear_exponent", "tip_radius_m", "hub_radius_m"]
    K = len(names)
    ix = {nm: i for i, nm in enumerate(names)}
    dr = np.zeros((K, n))
    dr[np.arange(n) % 3, np.arange(n)] = 1.0
    r = Dual(b.r_m, dr)
    beta = Dual.seed(math.radians(rot.precone_deg), ix["precone_deg"], K, _DEG)
    tilt = Dual.seed(math.radians(rot.tilt_deg), ix["tilt_deg"], K, _DEG)
    yaw = Dual.seed(math.radians(op.yaw_deg), ix["yaw_deg"], K, _DEG)
    shear = Dual.seed(op.shear_exponent, ix["shear_exponent"], K)
    tip = Dual.seed(rot.tip_radius_m, ix["tip_radius_m"], K)
    hub = Dual.seed(rot.hub_radius_m, ix["hub_radius_m"], K)
    zeros = np.zeros(n)
    pb = zeros if b.prebend_m is None else np.asarray(b.prebend_m, float)
    ps = zeros if b.presweep_m is None else np.asarray(b.presweep_m, float)
    sb, cb = np.sin(beta), np.cos(beta)
    x = -r * sb + pb * cb  # G1
    z = r * cb + pb * sb  # G2
    y = Dual.const(ps, K)  # G3
    cone = _local_cone(x, z)  # G4
    hub1, tip1 = hub.reshape(1), tip.reshape(1)
    xf = concatenate([-hub1 * sb, x, -tip1 * sb + rot.prebend_tip_m * cb])
    zf = concatenate([hub1 * cb, z, tip1 * cb + rot.prebend_tip_m * sb])
    thrust_cone = _local_cone(xf, zf)[1:-1]
    kind = case.model.integration
    if b.prebend_m is None and b.presweep_m is None:
        w = _weigh(kind, r, hub, tip)
    else:  # along the arc length (G9)
        rr = concatenate([hub1, r, tip1])
        pp = np.concatenate([[0.0], pb, [rot.prebend_tip_m]])
        qq = np.concatenate([[0.0], ps, [rot.presweep_tip_m]])
        step = np.sqrt(np.diff(pp) ** 2 + np.diff(qq) ** 2 + (rr[1:] - rr[:-1]) ** 2)
        s = concatenate([Dual.const(np.zeros(1), K), cumsum(step)])
        w = _weigh(kind, s[1:-1], 0.0, s[-1:])
    sec = case.sectors
    if sec > 1:
        w = w / sec
    # an axisymmetric rotor is solved with one sector; its derivatives in tilt, yaw and shear
    # are those of the sector average it becomes when they leave zero (4 sectors, eq. 10.10)
    sec_geo = 4 if sec == 1 and case.model.sectors is None else sec
    az = sector_azimuths(sec_geo)[:, None]
    sa, ca = np.sin(az), np.cos(az)
    st, ct = np.sin(tilt), np.cos(tilt)
    sy, cy = np.sin(yaw), np.cos(yaw)
    sc, cc = np.sin(cone), np.cos(cone)
    notes = []
    if rot.hub_height_m is not None:
        h = (y * sa + z * ca) * ct - x * st  # G5
        S = (1.0 + h / rot.hub_height_m) ** shear  # G6 (as a factor of V_hub)
    else:
        S = Dual.const(np.ones((sec, n)), K)
        notes.append("shear_exponent: no rotor.hub_height_m, so no shear profile; its "
                     "derivative is given as 0")
    npsi = cy * st * ca + sy * sa  # (sec, 1): the radial wind's azimuth factor (9.12)
    A = S * (npsi * sc + cy * ct * cc)  # G7: V_x = V A - omega B
    Bq = y * sc
    C = S * (cy * st * sa - sy * ca)  # G8: V_y = V C + omega z
    out = {"A": A, "B": Bq + 0.0 * A, "C": C + 0.0 * A, "Z": z + 0.0 * A, "npsi": npsi + 0.0 * A}
    if sec_geo != sec:
        out = {k: (v.sum(axis=0) / sec_geo).reshape(1, n) for k, v in out.items()}
    out.update({"z": z, "cos_tc": np.cos(thrust_cone), "w": w, "cchi": cy * ct})
    return out, names, notes


# --------------------------------------------------------------------------- airfoils


def _nominal(af: NominalAirfoil, alpha: Dual) -> tuple[Dual, Dual]:
    """NominalAirfoil.coefficients on duals (Swift section 6; Viterna past stall, section 2)."""
    if not af.post_stall:
        a = np.radians(alpha)
        return NOMINAL_LIFT_SLOPE_PER_RAD * a, NOMINAL_CD0 + NOMINAL_CD2 * a * a
    wrapped = alpha - 360.0 * np.floor((alpha + 180.0) / 360.0)
    mag = np.abs(wrapped)
    sign = np.where(wrapped.v < 0, -1.0, 1.0)
    reflected = mag.v > 90.0
    base = where(reflected, 180.0 - mag, mag)
    a = np.radians(base)
    cd_max, k_l, k_d = af.viterna()
    stalled = a.v > af.stall_rad
    av = where(stalled, a, 1.0 + 0.0 * a)
    s, c = np.sin(av), np.cos(av)
    cl_v = 0.5 * cd_max * np.sin(2.0 * av) + k_l * c * c / s
    cd_v = cd_max * s * s + k_d * c
    cl_b = where(stalled, cl_v, NOMINAL_LIFT_SLOPE_PER_RAD * a)
    cd_b = where(stalled, cd_v, NOMINAL_CD0 + NOMINAL_CD2 * a * a)
    return sign * where(reflected, -REFLECTED_LIFT_SCALE * cl_b, cl_b), cd_b


def _polar(airfoils: AirfoilSet, alpha: Dual, index: np.ndarray,
           flags: dict[str, bool], ar: tuple[dict, int] | None = None) -> tuple[Dual, Dual]:
    """(C_L, C_D) as the solver looks them up (AirfoilSet.coefficients), with the slope of
    the linear segment (per deg) as their derivative in alpha (eq. 10.7), and with ``ar``
    (:func:`_aspect_ratio_terms`, seed number) their derivative in the Viterna aspect ratio
    (eq. 10.12)."""
    if isinstance(alpha, Jet):
        return _polar_jet(airfoils, alpha, index, flags, ar)
    a = alpha.v
    index = np.asarray(index)
    cl_v, cd_v = airfoils.coefficients(a, index)
    s_cl, s_cd = _segment_slopes(airfoils, a, index, flags)
    dd = alpha._full_dd()
    cl = Dual(cl_v, s_cl * dd, alpha.idx, alpha.seeds)
    cd = Dual(cd_v, s_cd * dd, alpha.idx, alpha.seeds)
    for k, af in airfoils._nominal:
        m = index == k
        if m.any():
            ncl, ncd = _nominal(af, alpha[m])
            cl[m], cd[m] = ncl, ncd
    if ar is not None:
        terms, seed = ar
        dcl, dcd = np.zeros(a.shape), np.zeros(a.shape)
        for k, (lo, hi, dA) in terms["pairs"].items():
            mk = index == k
            if mk.any():
                cl_hi, cd_hi = hi.coefficients(a[mk])
                cl_lo, cd_lo = lo.coefficients(a[mk])
                dcl[mk], dcd[mk] = (cl_hi - cl_lo) / dA, (cd_hi - cd_lo) / dA
        cl = cl + Dual.seed(np.zeros(a.shape), seed, alpha.seeds, dcl)
        cd = cd + Dual.seed(np.zeros(a.shape), seed, alpha.seeds, dcd)
    return cl, cd


def _segment_slopes(airfoils: AirfoilSet, a: np.ndarray, index: np.ndarray,
                    flags: dict[str, bool]) -> tuple[np.ndarray, np.ndarray]:
    """d C_L / d alpha and d C_D / d alpha (per deg) of the tables' linear segments at alpha
    (eq. 10.7; 0 outside a clamped table and on analytic airfoils' rows), the segment chosen
    as the lookup chooses it (at a node the one above)."""
    s_cl = np.zeros(a.shape)
    s_cd = np.zeros(a.shape)
    tab = airfoils._tab[index]
    if tab.any():
        aa, idx = a[tab], index[tab]
        full = airfoils._full[idx]
        lo, hi = airfoils._lo[idx], airfoils._hi[idx]
        look = np.where(full, wrap_deg(aa), np.clip(aa, lo, hi))
        key = look + idx * AirfoilSet._OFFSET
        keys = airfoils._keys
        i = np.clip(np.searchsorted(keys, key, side="right") - 1, 0, keys.size - 2)
        dk = keys[i + 1] - keys[i]
        out = ~full & ((aa < lo) | (aa > hi))
        s_cl[tab] = np.where(out, 0.0, (airfoils._cl[i + 1] - airfoils._cl[i]) / dk)
        s_cd[tab] = np.where(out, 0.0, (airfoils._cd[i + 1] - airfoils._cd[i]) / dk)
        near = (np.abs(key - keys[i]) <= NODE_TOL_DEG) | (np.abs(keys[i + 1] - key) <= NODE_TOL_DEG)
        flags["node"] |= bool(np.any(near & ~out))
        flags["clamped"] |= bool(np.any(out))
    return s_cl, s_cd


def _airfoil_slope(af: Any, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d C_L / d alpha, d C_D / d alpha (per deg) of one airfoil (a table's segment, at a
    node the one above; an analytic airfoil's derivative) at alpha (deg)."""
    if isinstance(af, NominalAirfoil):
        cl, cd = _nominal(af, Dual.seed(a, 0, 1))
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
    """:func:`_polar` on a jet (eq. 10.24): the inner duals as _polar gives them; the outer
    part the segment's slope times alpha's outer part (the slope is constant along a linear
    segment, so its own inner derivatives are 0, except in the blade's aspect ratio where the
    Viterna extension depends on it: the slopes' difference quotient between the two
    extensions, exact as C_L and C_D are affine in CD_max); analytic airfoils' rows on the
    jet itself."""
    index = np.asarray(index)
    cl_a, cd_a = _polar(airfoils, alpha.a, index, flags, ar)
    if alpha.b is None:
        return Jet(cl_a), Jet(cd_a)
    a = alpha.v
    s_cl, s_cd = _segment_slopes(airfoils, a, index, flags)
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
    for k, af in airfoils._nominal:
        m = index == k
        if m.any():
            ncl, ncd = _nominal(af, alpha[m])
            if ar is not None and k in ar[0]["pairs"]:  # the aspect ratio's inner derivative
                lo, hi, dA = ar[0]["pairs"][k]
                am = a[m]
                ncl.a = ncl.a + Dual.seed(np.zeros(am.shape), ar[1], alpha.a.seeds,
                                          (hi.coefficients(am)[0] - lo.coefficients(am)[0]) / dA)
                ncd.a = ncd.a + Dual.seed(np.zeros(am.shape), ar[1], alpha.a.seeds,
                                          (hi.coefficients(am)[1] - lo.coefficients(am)[1]) / dA)
                (hcl, hcd), (lcl, lcd) = _airfoil_slope(hi, am), _airfoil_slope(lo, am)
                bm = alpha.b.v[m]
                ncl.b = ncl.outer + Dual.seed(np.zeros(am.shape), ar[1], alpha.a.seeds,
                                              (hcl - lcl) / dA * bm)
                ncd.b = ncd.outer + Dual.seed(np.zeros(am.shape), ar[1], alpha.a.seeds,
                                              (hcd - lcd) / dA * bm)
            cl[m], cd[m] = ncl, ncd
    return cl, cd


def _aspect_ratio_terms(case: Case) -> dict[str, Any] | None:
    """Where the Viterna extension's aspect ratio is the blade's own (no model.aspect_ratio:
    AR = span / mean chord = S^2 / sum(c_j w_j), S = R - R_hub, w the element widths), the
    polars past stall depend on every chord and radius (eq. 10.12). Returns dAR/d(r_j, c_j,
    R, R_hub) and, per airfoil the extension changes, the extension at two aspect ratios
    (C_L and C_D are affine in CD_max = 1.11 + 0.018 AR, so their difference quotient is the
    derivative to rounding); None where nothing depends on it."""
    from ..model.airfoil import viterna_cd_max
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
    w = _weigh("midpoint", r, hub, tip)
    S = tip - hub
    AR = S * S / (c * w).sum()
    d = AR.d
    A = case.aspect_ratio
    out = {"dr": d[:n], "dc": d[n:2 * n], "dtip": float(d[2 * n]), "dhub": float(d[2 * n + 1]),
           "pairs": {}}
    if viterna_cd_max(A) == 2.01:  # AR > 50: CD_max constant, no dependence
        return None
    lo, hi = A * (1.0 - 1e-3), min(A * (1.0 + 1e-3), 50.0)
    for k in deps:
        af = b.airfoils[k]
        ext = ((lambda x: NominalAirfoil(post_stall=True, aspect_ratio=x))
               if isinstance(af, NominalAirfoil) else af.viterna_extended)
        out["pairs"][k] = (ext(lo), ext(hi), hi - lo)
    return out


# --------------------------------------------------------------------------- element chain


def _glauert(k: Dual) -> Dual:
    """Glauert's branch a(k) (corrections.glauert_induction) differentiated through its
    converged cubic g(b, k) = 3b^3 + 4(k-1)b^2 + 3b - 2 = 0, b = 1 - a (eq. 10.8):
    db/dk = -4 b^2 / (9 b^2 + 8 (k-1) b + 3); not through the Newton steps. On a jet
    (eq. 10.24) the same slope evaluated on the inner duals."""
    if isinstance(k, Jet):
        a_in = _glauert(k.a)
        if k.b is None:
            return Jet(a_in)
        b_in = 1.0 - a_in
        kk = np.maximum(k.a, 0.5)
        slope = where(k.v > 0.5, -4.0 * b_in * b_in / ((9.0 * b_in + 8.0 * (kk - 1.0)) * b_in + 3.0),
                      0.0 * k.a)
        return Jet(a_in, -(slope * k.b))
    a = glauert_induction(k.v)
    b = 1.0 - a
    kk = np.maximum(k.v, 0.5)
    db = np.where(k.v > 0.5, -4.0 * b * b / ((9.0 * b + 8.0 * (kk - 1.0)) * b + 3.0), 0.0)
    return Dual(a, -db * k._full_dd(), k.idx, k.seeds)


def _effective_k(k: Dual, t2: Dual) -> Dual:
    """corrections.effective_k differentiated through its converged balance
    f(b) = (1 - b) sqrt(b^2 + t) - k b^2 = 0, k_eff = 1/b - 1 (eqs 9.13-9.14, 10.9). On a
    jet (eq. 10.24) the same implicit slope evaluated on the inner duals."""
    from .corrections import effective_k
    if isinstance(k, Jet):
        t2_in = t2.a if isinstance(t2, Jet) else t2
        ke_in = _effective_k(k.a, t2_in)
        t2_out = t2.b if isinstance(t2, Jet) else None
        if k.b is None and t2_out is None:
            return Jet(ke_in)
        changed = ke_in.v != k.v
        with np.errstate(divide="ignore", invalid="ignore"):
            b = 1.0 / (1.0 + ke_in)
            s = np.sqrt(b * b + t2_in)
            f_b = -s + (1.0 - b) * b / s - 2.0 * k.a * b
            num = -b * b * k.outer
            if t2_out is not None:
                num = num + (1.0 - b) / (2.0 * s) * t2_out
            db = -num / f_b
            out = where(changed, -db / (b * b), k.outer)
        return Jet(ke_in, out)
    ke = effective_k(k.v, t2.v)
    changed = ke != k.v
    with np.errstate(divide="ignore", invalid="ignore"):
        b = 1.0 / (1.0 + ke)
        s = np.sqrt(b * b + t2.v)
        f_b = -s + (1.0 - b) * b / s - 2.0 * k.v * b
        db = -(-b * b * k.d + (1.0 - b) / (2.0 * s) * t2.d) / f_b
        d = np.where(changed, -db / (b * b), k.d)
    return Dual(ke, d)


def _aero(phi: Dual, x: dict[str, Any], p: ElementProblem, flags: dict[str, bool],
          need_k: bool = True) -> dict[str, Any]:
    """kernel._aero on duals: F, alpha, C_L, C_D, C_N, C_in-plane, k, k' at phi."""
    sw = p.switches
    B = p.blades
    s, c = np.sin(phi), np.cos(phi)
    abs_s = np.abs(s)
    r, chord = x["r"], x["chord"]
    F = None
    if need_k and "compact" in x:  # F and sigma' their own seeds (eq. 10.13)
        F_v, dF = _loss_factor(phi.v, r, p)
        F = Dual(F_v, np.stack([dF[0], np.ones_like(F_v)]), (0, x["compact"]["F"]), phi.seeds)
        x["dF"] = dF[1:]  # dF/dr, dF/dR, dF/dR_hub
    elif need_k:
        if sw.tip_loss:
            F = prandtl_factor(0.5 * B * (x["tip"] - r) / r / abs_s)
        if sw.hub_loss and p.hub_radius > 0:
            F_hub = prandtl_factor(0.5 * B * (r - x["hub"]) / x["hub"] / abs_s)
            F = F_hub if F is None else F * F_hub
        if F is None:
            F = 1.0 + 0.0 * phi
    alpha = np.degrees(phi) - x["theta"]
    cl, cd = _polar(p.airfoils, alpha, p.airfoil_index, flags, x.get("ar"))
    if "sd" in x:  # rotational augmentation (theory.md eqs 9.1-9.4), stall_delay.apply
        cl, cd = _stall_delay.apply(cl, cd, alpha, x["sd"])
    cn, ct = force_coefficients(cl, cd, phi, s, c)
    out = {"s": s, "c": c, "F": F, "cn": cn, "ct": ct}
    if need_k:
        sigma = x["sigma"] if "sigma" in x else local_solidity(B, chord, r)
        k = sigma * cn / (4.0 * F * s * s)
        if "t2" in x:
            k = _effective_k(k, x["t2"])
        out["k"] = k
        out["kp"] = sigma * ct / (4.0 * F * s * c) if sw.tangential_induction else 0.0 * phi
    return out


def stall_delay_inputs(model: str, problem: ElementProblem, x: dict[str, Any]) -> dict[str, Any]:
    """The constants of stall_delay.apply for the elements, with f_L and g_D (eqs 9.5-9.8)
    evaluated on the element inputs ``x`` (duals or jets where seeded: chord, r, tip radius,
    omega, wind speed, theta)."""
    const = _stall_delay.element_constants(
        model, problem.airfoils, problem.airfoil_index, problem.chord, problem.r,
        problem.tip_radius, problem.wind_speed, problem.omega, x["theta"].v)
    omega_r = x["omega"] * x["tip"]
    const["sd_fl"], const["sd_gd"] = _stall_delay.factors(
        model, x["chord"] / x["r"], x["r"] / x["tip"], omega_r / np.hypot(x["wind"], omega_r),
        x["theta"])
    return const


def _loss_factor(phi: np.ndarray, r: np.ndarray, p: ElementProblem
                 ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """F = F_tip F_hub as the kernel computes it (section 3; corrections.prandtl_factor) and
    its partials in phi, r, R and R_hub: F_x = (2/pi) (e^-f / sqrt(1 - e^-2f)) f' per factor,
    zero where the exponent f is capped at 50 (F = 1 to the last bit there)."""
    sw, B = p.switches, p.blades
    abs_s = np.abs(np.sin(phi))
    cot = np.cos(phi) / np.sin(phi)  # d|sin phi|/dphi / |sin phi|
    F = np.ones_like(phi)
    parts = []
    if sw.tip_loss:  # f = (B/2)(R - r)/(r |sin phi|)
        f = 0.5 * B * (p.tip_radius - r) / r / abs_s
        parts.append((f, -cot, -0.5 * B * p.tip_radius / (r * r * abs_s),
                      0.5 * B / (r * abs_s), np.zeros_like(phi)))
    if sw.hub_loss and p.hub_radius > 0:  # f = (B/2)(r - R_hub)/(R_hub |sin phi|)
        h = p.hub_radius
        f = 0.5 * B * (r - h) / h / abs_s
        parts.append((f, -cot, 0.5 * B / (h * abs_s), np.zeros_like(phi),
                      -0.5 * B * r / (h * h * abs_s)))
    factors = [prandtl_factor(f) for f, *_ in parts]
    if factors:
        F = factors[0] if len(factors) == 1 else factors[0] * factors[1]  # as the kernel
    d = [np.zeros_like(phi) for _ in range(4)]
    for i, (f, d_phi_rel, d_r, d_tip, d_hub) in enumerate(parts):
        e = np.exp(-np.fmin(f, 50.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            dF_df = np.where(f < 50.0, (2.0 / np.pi) * e / np.sqrt(1.0 - e * e), 0.0)
        g = dF_df * factors[1 - i] if len(factors) == 2 else dF_df  # times the other factor
        for k, df in enumerate((f * d_phi_rel, d_r, d_tip, d_hub)):
            d[k] = d[k] + g * df
    return F, tuple(d)


def _empirical(k: Dual, F: Dual, hi: str) -> Dual:
    if hi == "glauert":
        return _glauert(k)
    if hi == "buhl":
        return buhl_induction(k, F)
    if hi == "spera":
        return spera_induction(k, F)
    return momentum_induction(k)


def _chain(phi: Dual, x: dict[str, Any], p: ElementProblem, rho: float, pitt: dict | None,
           flags: dict[str, bool]) -> tuple[Dual, Dual, Dual]:
    """Ning's residual and the loads per span before projection, q C_N and q C_in-plane
    (q = B rho V_rel^2 c / 2), at phi (eqs 5.6-5.11, 7.1, Ning 2014), on duals."""
    sw = p.switches
    q = _aero(phi, x, p, flags)
    k, kp, s, c = q["k"], q["kp"], q["s"], q["c"]
    hi = sw.high_induction
    inv = 1.0 + k
    a = momentum_induction(k)
    if hi != "none":
        m = k.v > HIGH_INDUCTION[hi].branch_k
        flags["branch"] |= bool(np.any(k.v == HIGH_INDUCTION[hi].branch_k))
        if m.any():
            a_emp = _empirical(k[m], q["F"][m], hi)
            inv[m] = 1.0 / (1.0 - a_emp)
            a[m] = a_emp
    g = s * inv
    brake = phi.v <= 0
    if brake.any():
        g = where(brake, s * (1.0 - k), g)
        a = where(phi.v < 0, where(k.v > 1.0, k / (k - 1.0), 0.0 * k), a)
    h = c * (1.0 - kp)
    lam = x["lam"]
    R = g - h / lam
    ap = kp / (1.0 - kp) if sw.tangential_induction else 0.0 * phi
    cn, ct = q["cn"], q["ct"]
    vx = x["vx"]
    if pitt is not None:  # eqs 9.9-9.11, then Swift's chain from (a_skew, a')
        m_fac = WAKE_SKEW_SLOPE * a + 1.0
        if pitt["chi0"] == 0.0:
            pf = x["npsi"] * (0.5 * m_fac)  # tan(m chi0 / 2) cos psi_d as chi0 -> 0
        else:
            pf = np.tan(0.5 * m_fac * x["chi0"]) * x["npsi"] / np.sin(x["chi0"])
        a = a * (1.0 + PITT_PETERS_FACTOR * (x["r"] / x["tip"]) * pf)
        phi2 = np.arctan2(1.0 - a, lam * (1.0 + ap))
        q2 = _aero(phi2, x, p, flags, need_k=False)
        cn, ct = q2["cn"], q2["ct"]
    v_rel = vx * np.hypot(1.0 - a, lam * (1.0 + ap))  # V_x held: eq. 10.11
    qd = 0.5 * rho * (v_rel * v_rel) * x["chord"] * p.blades  # v ** 2 is numpy's v * v
    return R, qd * cn, qd * ct


# --------------------------------------------------------------------------- solve


def _solve(case: Case, problem: ElementProblem, n_el: int):
    """The solver point_loads runs (api.run_solver), and the root phi before any skew
    correction: (solution as point_loads uses it, phi at the residual's root)."""
    from .solvers import solve_bracket, solve_fixed_point
    m = case.model
    if m.solver == "fixed-point":
        sol = solve_fixed_point(problem, m.initial_a, m.relaxation, m.max_iterations,
                                m.tolerance, freeze=True)
    else:
        sol = solve_bracket(problem, full_state=False, elements_per_point=n_el)
    phi = sol.state.phi
    if m.skew_correction == "pitt-peters":
        sol = correct_solution(sol, problem, case.sectors, case.blade.sections,
                               case.operating.yaw_deg, case.rotor.tilt_deg)
    return sol, phi


def _fast_partials(p: ElementProblem, phi: np.ndarray, rho: float, flags: dict[str, bool]
                   ) -> tuple | None:
    """The compact chain's values and partials in closed form (:mod:`.fastchain`), as
    :func:`_chain` gives them on duals with the seeds phi, sigma', theta, lambda_r, F:
    (R_d, T_n, T_d, Q_n, Q_d, F's partials in r, R, R_hub); None where the dual evaluation
    is needed (an edge of Buhl's branch)."""
    s, c, F, F_phi, dF = _fastchain.loss_factor(phi, p)
    alpha = np.degrees(phi) - (p.twist_deg + p.pitch_deg)
    polar = _fastchain.keyed_polar(p.airfoils, alpha, p, flags, NODE_TOL_DEG)
    if polar is None:  # a nominal airfoil or a clamped table: _polar on one seed, alpha
        cl_d, cd_d = _polar(p.airfoils, Dual.seed(alpha, 0, 1), p.airfoil_index, flags)
        polar = (cl_d.v, cd_d.v, cl_d._full_dd()[0], cd_d._full_dd()[0])
    got = _fastchain.chain(phi, s, c, p.solidity, p.local_tsr, p.vx, p.chord, F, F_phi,
                           *polar, p.blades, rho, p.switches.high_induction,
                           p.switches.tangential_induction, flags)
    return None if got is None else (*got, dF)


def operating_arrays(wind_speed: Any, omega: Any, pitch_deg: Any, key: str
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The operating points as equal-length 1-D float arrays (InputError naming ``key``
    where their lengths differ)."""
    wind_speed = np.atleast_1d(np.asarray(wind_speed, float))
    omega = np.atleast_1d(np.asarray(omega, float))
    pitch_deg = np.atleast_1d(np.asarray(pitch_deg, float))
    if not wind_speed.size == omega.size == pitch_deg.size:
        raise InputError(f"wind_speed, omega and pitch_deg must have one value per point "
                         f"(got {wind_speed.size}, {omega.size}, {pitch_deg.size})",
                         key=key, show_value=False)
    return wind_speed, omega, pitch_deg


def point_gradients(case: Case, wind_speed: np.ndarray, omega: np.ndarray,
                    pitch_deg: np.ndarray) -> PointGradients:
    """Values and exact gradients of the rotor loads at n operating points (wind speed m/s,
    omega rad/s, pitch deg: equal-length 1-D arrays), docs/theory.md section 10.

    The elements are solved as :func:`bem_sheet.hawt.api.point_loads` solves them; then, at
    each root, eq. 10.1 per element and eqs 10.3-10.6 for the totals, vectorized over all
    (point, sector, element) triples.
    """
    wind_speed, omega, pitch_deg = operating_arrays(wind_speed, omega, pitch_deg,
                                                    "point_gradients")
    m = case.model
    per_point = len(OUTPUTS) * (len(SCALAR_VARIABLES) + len(STATION_VARIABLES) * case.blade.sections) \
        + len(SPAN_OUTPUTS) * len(STATION_VARIABLES) * case.blade.sections
    if wind_speed.size * per_point > MAX_GRADIENT_VALUES:
        raise InputError(f"derivatives of {wind_speed.size:,} operating points x {per_point} = "
                         f"{wind_speed.size * per_point:,} values; at most "
                         f"{MAX_GRADIENT_VALUES:,}", key="derivatives", show_value=False)
    cached = _GEOMETRY.get(case)
    if cached is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            cached = _GEOMETRY[case] = _geometry(case)
    geo, gnames, notes = cached[0], cached[1], list(cached[2])
    n_op = wind_speed.size
    n_st = case.blade.sections
    n_sec = case.sectors
    n_el = n_st * n_sec
    weights = np.tile(integration_weights(case), n_sec)
    rho = case.operating.air_density_kg_m3
    pitt = None
    if m.skew_correction == "pitt-peters":
        pitt = {"chi0": inflow_skew(case.operating.yaw_deg, case.rotor.tilt_deg)}
    flags = {"node": False, "clamped": False, "branch": False, "unconverged": False}

    # the element inputs seeded (eq. 10.2): V_x and V_y enter the residual only through
    # lambda_r = V_y / V_x and the loads as V_x^2 times a function of lambda_r (eq. 10.11)
    # compact: r and c enter the residual only through sigma' and F, and the loads also as
    # the factor c (no Pitt-Peters r/R, no stall-delay c/r): seeds phi, sigma', theta,
    # lambda_r, F (eq. 10.13); otherwise phi, r, c, theta, lambda_r, R, R_hub
    compact = pitt is None and m.stall_delay == "none"
    if compact:
        prims = ["phi", "sigma", "theta", "lam", "F"]
    else:
        prims = ["phi", "r", "chord", "theta", "lam"]
        if m.tip_loss or pitt is not None or m.stall_delay != "none":
            prims.append("tip")
        if m.hub_loss and case.rotor.hub_radius_m > 0:
            prims.append("hub")
    use_t2 = m.skew_momentum and inflow_skew(case.operating.yaw_deg, case.rotor.tilt_deg) > 0
    if use_t2:
        prims.append("t2")
    if m.stall_delay == "du-selig":  # Du & Selig's speed ratio Omega R / sqrt(V^2 + (Omega R)^2)
        prims += ["omega", "wind"]
    ar_terms = _aspect_ratio_terms(case)
    if ar_terms is not None:
        prims.append("AR")
    if pitt is not None:
        prims += ["chi0", "npsi"] if pitt["chi0"] > 0 else ["npsi"]
    P = len(prims)
    pix = {nm: i for i, nm in enumerate(prims)}
    fast = USE_FAST_CHAIN and _fastchain.qualifies(case, prims, ar_terms)

    thrust = np.empty(n_op)
    torque = np.empty(n_op)
    bad = np.zeros(n_op, dtype=int)
    span_t = np.empty((n_op, n_st))
    span_q = np.empty((n_op, n_st))
    # d(total)/d(scalar) and d(total)/d(station) for thrust and torque
    gT = {v: np.empty(n_op) for v in SCALAR_VARIABLES}
    gQ = {v: np.empty(n_op) for v in SCALAR_VARIABLES}
    sT = {v: np.empty((n_op, n_st)) for v in STATION_VARIABLES}
    sQ = {v: np.empty((n_op, n_st)) for v in STATION_VARIABLES}
    spT = {v: np.empty((n_op, n_st)) for v in STATION_VARIABLES}
    spQ = {v: np.empty((n_op, n_st)) for v in STATION_VARIABLES}

    pieces = max(1, math.ceil(n_op * n_el / CHUNK_ELEMENTS))
    chunk = max(1, math.ceil(n_op / pieces))
    nc = sum(1 for g in gnames if g.startswith("r") and g[1:].isdigit())
    gi = {nm: i for i, nm in enumerate(gnames)}
    lay = (n_sec, n_st)

    def tile(a: np.ndarray, npts: int) -> np.ndarray:
        return np.tile(np.broadcast_to(a, lay).ravel(), npts)

    cchi = geo["cchi"]
    mism = [0.0]

    def do_chunk(sl: slice) -> None:
        npts = sl.stop - sl.start
        problem = build_problem(case, wind_speed[sl], omega[sl], pitch_deg[sl])
        sol, phi_root = _solve(case, problem, n_el)
        s_ = sol.state
        t_span, q_span = element_loads_per_span(case, s_.v_rel, s_.cn, s_.ct, problem.chord,
                                                problem.r)
        w_el = np.tile(weights, npts)
        shape = (npts, n_el)
        thrust[sl] = (t_span * w_el).reshape(shape).sum(axis=1)
        torque[sl] = (q_span * w_el).reshape(shape).sum(axis=1)
        bad[sl] = (~sol.converged).reshape(shape).sum(axis=1)
        span_t[sl] = t_span.reshape(npts, n_sec, n_st).mean(axis=1)
        span_q[sl] = q_span.reshape(npts, n_sec, n_st).mean(axis=1)
        # the derivatives in blocks of about BLOCK_ELEMENTS elements (the duals' arrays then
        # stay in the processor's cache), of the roots solved above
        per = max(1, BLOCK_ELEMENTS // n_el)
        for b0 in range(0, npts, per):
            b1 = min(b0 + per, npts)
            el = slice(b0 * n_el, b1 * n_el)
            sub = slice(sl.start + b0, sl.start + b1)
            whole = b0 == 0 and b1 == npts
            do_block(sub, problem if whole else build_problem(case, wind_speed[sub], omega[sub],
                                                               pitch_deg[sub]),
                     phi_root[el], sol.converged[el], t_span[el], q_span[el])

    def do_block(sl: slice, problem: ElementProblem, phi_root: np.ndarray, conv_el: np.ndarray,
                 t_span: np.ndarray, q_span: np.ndarray) -> None:
        npts = sl.stop - sl.start
        got = _fast_partials(problem, phi_root, rho, flags) if fast else None
        if got is not None:
            Rd, Tv, Td, Qv, Qd, dF_el = got
        else:
            Rd, Tv, Td, Qv, Qd, dF_el = _dual_partials(problem, phi_root, npts)
        finish_block(sl, problem, conv_el, t_span, q_span, Rd, Tv, Td, Qv, Qd, dF_el)

    def _dual_partials(problem: ElementProblem, phi_root: np.ndarray, npts: int) -> tuple:
        """The element chain's values and partials on duals (_chain)."""
        N = problem.size
        x: dict[str, Any] = {
            "theta": Dual.seed(problem.twist_deg + problem.pitch_deg, pix["theta"], P),
            "lam": Dual.seed(problem.local_tsr, pix["lam"], P), "vx": problem.vx}
        for nm, val in (("r", problem.r), ("chord", problem.chord),
                        ("tip", np.full(N, problem.tip_radius)),
                        ("hub", np.full(N, problem.hub_radius))):
            x[nm] = Dual.seed(val, pix[nm], P) if nm in pix else val
        if compact:
            x["sigma"] = Dual.seed(problem.solidity, pix["sigma"], P)
            x["compact"] = pix
        if use_t2:
            x["t2"] = Dual.seed(problem._const["skew_tan2"], pix["t2"], P)
        if pitt is not None:
            x["npsi"] = Dual.seed(tile(geo["npsi"].v, npts), pix["npsi"], P)
            if pitt["chi0"] > 0:
                x["chi0"] = Dual.seed(np.full(N, pitt["chi0"]), pix["chi0"], P)
        if m.stall_delay != "none":  # eqs 9.1-9.8 through stall_delay's own functions
            for nm, val in (("omega", problem.omega), ("wind", problem.wind_speed)):
                x[nm] = Dual.seed(val, pix[nm], P) if nm in pix else val
            x["sd"] = stall_delay_inputs(m.stall_delay, problem, x)
        if ar_terms is not None:
            x["ar"] = (ar_terms, pix["AR"])
        phi = Dual.seed(phi_root, 0, P)
        R, Tn, Qn = _chain(phi, x, problem, rho, pitt, flags)
        return R.d, Tn.v, Tn.d, Qn.v, Qn.d, x.get("dF")

    def finish_block(sl: slice, problem: ElementProblem, conv_el: np.ndarray,
                     t_span: np.ndarray, q_span: np.ndarray, Rd: np.ndarray, Tv: np.ndarray,
                     Td: np.ndarray, Qv: np.ndarray, Qd: np.ndarray, dF_el: Any) -> None:
        """Eqs 10.1, 10.3-10.6 from the element partials Rd, Td, Qd (P, N) of R, T_n, Q_n
        (values Tv, Qv) along the seeds, dF_el F's partials in r, R, R_hub (compact)."""
        npts = sl.stop - sl.start
        # into work arrays kept per thread (fastchain._work; consumed within this block)
        work, n_rows = _fastchain._work(Rd.shape[1])[0], (Rd.shape[0] - 1, Rd.shape[1])
        with np.errstate(divide="ignore", invalid="ignore"):
            dphi = np.divide(Rd[1:], Rd[0], out=work("g_dphi", n_rows[1], rows=n_rows[0]))
            np.negative(dphi, out=dphi)  # eq. 10.1
            DT = np.multiply(Td[0], dphi, out=work("g_DT", n_rows[1], rows=n_rows[0]))
            DT += Td[1:]  # eq. 10.3
            DQ = np.multiply(Qd[0], dphi, out=work("g_DQ", n_rows[1], rows=n_rows[0]))
            DQ += Qd[1:]
        ok = np.isfinite(DT).all(axis=0) & np.isfinite(DQ).all(axis=0) & conv_el
        if not ok.all():
            flags["unconverged"] = True
            DT[:, ~ok] = 0.0
            DQ[:, ~ok] = 0.0
        # the loads as they enter the derivatives (the explicit c, V_x and weight terms): an
        # element left out has none of them either
        Tl, Ql = (Tv, Qv) if ok.all() else (np.where(ok, Tv, 0.0), np.where(ok, Qv, 0.0))
        scale_t = max(float(np.abs(t_span).max()), 1e-300)
        scale_q = max(float(np.abs(q_span).max()), 1e-300)
        mism[0] = max(mism[0], float(np.max(np.abs(Tv * tile(geo["cos_tc"].v, npts) - t_span)[conv_el],
                                            initial=0.0)) / scale_t,
                      float(np.max(np.abs(Qv * tile(geo["z"].v, npts) - q_span)[conv_el],
                                   initial=0.0)) / scale_q)
        # per (point, element of the point): (npts, E) arrays; station quantities broadcast
        sh = (npts, n_el)
        DTd = {nm: DT[i - 1].reshape(sh) for nm, i in pix.items() if i}
        DQd = {nm: DQ[i - 1].reshape(sh) for nm, i in pix.items() if i}
        if compact:  # sigma' and F back to c, r, R and R_hub (eq. 10.13)
            dFr, dFt, dFh = (d.reshape(sh) for d in dF_el)
            r2, c2 = problem.r.reshape(sh), problem.chord.reshape(sh)
            ds_dc = problem.blades / (2.0 * np.pi * r2)  # sigma' = B c / (2 pi r)
            sig2 = problem.solidity.reshape(sh)
            for D, L in ((DTd, Tl.reshape(sh)), (DQd, Ql.reshape(sh))):
                ds, dF = D.pop("sigma"), D.pop("F")
                D["chord"] = ds * ds_dc + np.divide(L, c2, out=np.zeros(sh), where=c2 != 0)
                D["r"] = -ds * sig2 / r2 + dF * dFr
                D["tip"] = dF * dFt
                D["hub"] = dF * dFh
        tn, qn = Tl.reshape(sh), Ql.reshape(sh)
        # back to V_x and V_y (eq. 10.11): L = V_x^2 G(lambda_r), lambda_r = V_y / V_x
        lam2, vx2 = problem.local_tsr.reshape(sh), problem.vx.reshape(sh)
        for D, L in ((DTd, tn), (DQd, qn)):
            vx_d = np.multiply(lam2, D["lam"])
            np.subtract(2.0 * L, vx_d, out=vx_d)
            vx_d /= vx2
            D["vx"] = vx_d
            D["vy"] = D["lam"] / vx2
        zero = np.zeros(sh)
        Vc, Oc = wind_speed[sl][:, None], omega[sl][:, None]

        def d_prim(name: str) -> tuple[np.ndarray, np.ndarray]:
            return DTd.get(name, zero), DQd.get(name, zero)

        def per_el(a: np.ndarray) -> np.ndarray:  # station or (sector, station) -> (E,)
            return np.broadcast_to(a, lay).reshape(-1)

        WT = geo["w"] * geo["cos_tc"]  # (st,) duals over the geometry seeds
        WQ = geo["w"] * geo["z"]
        wt, wq = per_el(WT.v), per_el(WQ.v)
        WTd, WQd = WT.d, WQ.d
        Ad, Bd, Cd, Zd = (geo[k].d.reshape(len(gnames), -1) for k in ("A", "B", "C", "Z"))
        cosd, zd = geo["cos_tc"].d, geo["z"].d
        tvx, qvx = d_prim("vx")
        tvy, qvy = d_prim("vy")
        vel_cache: dict[int, tuple[Any, Any]] = {}

        def vel(k: int) -> tuple[Any, Any]:
            """d V_x, d V_y per element along geometry seed k (None where zero)."""
            if k not in vel_cache:
                dvx = Vc * Ad[k] - Oc * Bd[k] if Ad[k].any() or Bd[k].any() else None
                dvy = Vc * Cd[k] + Oc * Zd[k] if Cd[k].any() or Zd[k].any() else None
                vel_cache[k] = (dvx, dvy)
            return vel_cache[k]

        def through_v(k: int, ft: np.ndarray, fq: np.ndarray, wt_: Any, wq_: Any
                      ) -> tuple[np.ndarray, np.ndarray]:
            dvx, dvy = vel(k)
            if dvx is not None:
                ft = ft + wt_ * (tvx * dvx)
                fq = fq + wq_ * (qvx * dvx)
            if dvy is not None:
                ft = ft + wt_ * (tvy * dvy)
                fq = fq + wq_ * (qvy * dvy)
            return ft, fq

        def geo_terms(g: str) -> tuple[np.ndarray, np.ndarray]:
            """d(thrust, torque contribution)/d(geometry seed g) per element: through V_x,
            V_y and the weights, projection and arm."""
            k = gi[g]
            return through_v(k, tn * per_el(WTd[k]), qn * per_el(WQd[k]), wt, wq)

        def by_station(c: np.ndarray) -> np.ndarray:
            if n_sec == 1:
                return c.reshape(npts, n_st)
            return c.reshape(npts, n_sec, n_st).sum(axis=1)

        def sums(name: str, wt_: Any, wq_: Any) -> tuple[Any, Any]:
            """sum over each point's elements of w_T dT_n/dx, w_Q dQ_n/dx for the element
            input ``name`` (0 where it is not seeded): (npts,) each."""
            if name not in DTd:
                return 0.0, 0.0
            return DTd[name] @ wt_, DQd[name] @ wq_

        # scalar variables: sums over each point's elements as matrix-vector products
        tth, qth = d_prim("theta")
        gT["pitch_deg"][sl], gQ["pitch_deg"][sl] = sums("theta", wt, wq)
        A_e, B_e, C_e, Z_e = (per_el(geo[k].v) for k in ("A", "B", "C", "Z"))
        ax, ay = sums("vx", wt * A_e, wq * A_e)
        cx, cy_ = sums("vy", wt * C_e, wq * C_e)
        twi, qwi = sums("wind", wt, wq)  # Du & Selig's speed ratio (zero otherwise)
        gT["wind_speed_m_s"][sl] = ax + cx + twi
        gQ["wind_speed_m_s"][sl] = ay + cy_ + qwi
        zx, zy = sums("vy", wt * Z_e, wq * Z_e)
        bx, by = sums("vx", wt * B_e, wq * B_e)
        tom, qom = sums("omega", wt, wq)
        gT["rotor_speed_rpm"][sl] = (zx - bx + tom) * _RPM
        gQ["rotor_speed_rpm"][sl] = (zy - by + qom) * _RPM
        # the geometry seeds: through the weights, projection and arm, and V_x, V_y
        # (vel(): d V_x = V dA - omega dB, d V_y = V dC + omega dZ), every seed at once
        geo_s = ("precone_deg", "tilt_deg", "yaw_deg", "shear_exponent", "tip_radius_m",
                 "hub_radius_m")
        ks = [gi[g] for g in geo_s]
        GT_s = tn @ np.broadcast_to(WTd[ks][:, None, :], (len(ks),) + lay).reshape(len(ks), -1).T
        GQ_s = qn @ np.broadcast_to(WQd[ks][:, None, :], (len(ks),) + lay).reshape(len(ks), -1).T
        for M_t, M_q, dA, speed in ((wt * tvx, wq * qvx, Ad, Vc), (wt * tvx, wq * qvx, -Bd, Oc),
                                    (wt * tvy, wq * qvy, Cd, Vc), (wt * tvy, wq * qvy, Zd, Oc)):
            dk = dA[ks]
            if dk.any():
                GT_s = GT_s + speed * (M_t @ dk.T)
                GQ_s = GQ_s + speed * (M_q @ dk.T)
        for j, g in enumerate(geo_s):
            ct_, cq_ = GT_s[:, j], GQ_s[:, j]
            if g in ("tip_radius_m", "hub_radius_m"):
                tp, qp = sums("tip" if g == "tip_radius_m" else "hub", wt, wq)
                ct_, cq_ = ct_ + tp, cq_ + qp
            if g in ("tilt_deg", "yaw_deg"):
                k = gi[g]
                if use_t2:  # t2 = tan^2 chi0 = 1/cos^2 chi0 - 1 (9.9)
                    dt2 = -2.0 / cchi.v ** 3 * cchi.d[k]
                    tp, qp = sums("t2", wt, wq)
                    ct_, cq_ = ct_ + tp * dt2, cq_ + qp * dt2
                if pitt is not None:
                    dn = per_el(geo["npsi"].d[k])
                    tp, qp = sums("npsi", wt * dn, wq * dn)
                    ct_, cq_ = ct_ + tp, cq_ + qp
                    if pitt["chi0"] > 0:
                        dchi = -cchi.d[k] / math.sqrt(1.0 - float(cchi.v) ** 2)
                        tp, qp = sums("chi0", wt, wq)
                        ct_, cq_ = ct_ + tp * dchi, cq_ + qp * dchi
            gT[g][sl], gQ[g][sl] = ct_, cq_
        # station variables: chord and twist are element-local
        tc, qc = d_prim("chord")
        sT["chord_m"][sl], sQ["chord_m"][sl] = by_station(wt * tc), by_station(wq * qc)
        sT["twist_deg"][sl], sQ["twist_deg"][sl] = by_station(wt * tth), by_station(wq * qth)
        cos_e, z_e = per_el(geo["cos_tc"].v), per_el(geo["z"].v)
        spT["chord_m"][sl] = by_station(cos_e * tc) / n_sec
        spQ["chord_m"][sl] = by_station(z_e * qc) / n_sec
        spT["twist_deg"][sl] = by_station(cos_e * tth) / n_sec
        spQ["twist_deg"][sl] = by_station(z_e * qth) / n_sec
        # r: three colours (eq. 10.6)
        tr, qr = d_prim("r")
        st_idx = np.arange(n_st)
        GT = np.zeros((nc, npts, n_st + 2))
        GQ = np.zeros((nc, npts, n_st + 2))
        ST = np.zeros((nc, npts, n_st))
        SQ = np.zeros((nc, npts, n_st))
        for mcol in range(nc):
            k = gi[f"r{mcol}"]
            mask = per_el((st_idx % 3 == mcol).astype(float))
            ct_, cq_ = geo_terms(f"r{mcol}")
            GT[mcol, :, 1:-1] = by_station(ct_ + wt * tr * mask)
            GQ[mcol, :, 1:-1] = by_station(cq_ + wq * qr * mask)
            # span loads: the own station's derivative (its colour)
            ft, fq = through_v(k, tr * mask * cos_e + tn * per_el(cosd[k]),
                               qr * mask * z_e + qn * per_el(zd[k]), cos_e, z_e)
            ST[mcol] = by_station(ft) / n_sec
            SQ[mcol] = by_station(fq) / n_sec
        cm = st_idx % 3
        sT["r_m"][sl] = (GT[cm, :, st_idx] + GT[cm, :, st_idx + 1] + GT[cm, :, st_idx + 2]).T
        sQ["r_m"][sl] = (GQ[cm, :, st_idx] + GQ[cm, :, st_idx + 1] + GQ[cm, :, st_idx + 2]).T
        spT["r_m"][sl] = ST[cm, :, st_idx].T
        spQ["r_m"][sl] = SQ[cm, :, st_idx].T
        if ar_terms is not None:  # the blade's own aspect ratio (eq. 10.12): every station
            tA, qA = d_prim("AR")
            gA_t, gA_q = (wt * tA).sum(axis=1)[:, None], (wq * qA).sum(axis=1)[:, None]
            sA_t, sA_q = by_station(cos_e * tA) / n_sec, by_station(z_e * qA) / n_sec
            for v, key in (("chord_m", "dc"), ("r_m", "dr")):
                sT[v][sl] += gA_t * ar_terms[key]
                sQ[v][sl] += gA_q * ar_terms[key]
                spT[v][sl] += sA_t * ar_terms[key]
                spQ[v][sl] += sA_q * ar_terms[key]
            for v, key in (("tip_radius_m", "dtip"), ("hub_radius_m", "dhub")):
                gT[v][sl] += gA_t[:, 0] * ar_terms[key]
                gQ[v][sl] += gA_q[:, 0] * ar_terms[key]

    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for start in range(0, n_op, chunk):
            do_chunk(slice(start, min(start + chunk, n_op)))

    conv = bad == 0
    tot = rotor_totals(case, wind_speed, omega, thrust, torque, converged=conv)
    values = {o: np.asarray(tot[o], float) for o in OUTPUTS}
    values["thrust_per_span_N_m"] = span_t
    values["torque_per_span_N"] = span_q
    # normalised outputs (eqs 2.1, 2.2, G10): P = omega Q; CP = P / (q A V), CT = T / (q A),
    # CQ = Q / (q A R_s), q = rho V^2 / 2, A = pi R_s^2, R_s = R cos(precone)  (10.5)
    rot = case.rotor
    beta = math.radians(rot.precone_deg)
    Rs = rot.swept_radius_m
    dRs = {"tip_radius_m": math.cos(beta), "precone_deg": -rot.tip_radius_m * math.sin(beta) * _DEG}
    dyn = 0.5 * rho * math.pi * Rs ** 2 * wind_speed ** 2
    grads: dict[str, dict[str, np.ndarray]] = {o: {} for o in (*OUTPUTS, *SPAN_OUTPUTS)}
    for v in (*SCALAR_VARIABLES, *STATION_VARIABLES):
        station = v in STATION_VARIABLES
        dT = sT[v] if station else gT[v]
        dQ = sQ[v] if station else gQ[v]
        col = (slice(None), None) if station else slice(None)
        dOm = _RPM if v == "rotor_speed_rpm" else 0.0
        dV = 1.0 if v == "wind_speed_m_s" else 0.0
        rs = dRs.get(v, 0.0) / Rs
        Vc = wind_speed[col]
        dP = omega[col] * dQ + torque[col] * dOm
        grads["thrust_N"][v] = dT
        grads["torque_Nm"][v] = dQ
        grads["power_W"][v] = dP
        grads["cp"][v] = dP / (dyn * wind_speed)[col] - values["cp"][col] * (2 * rs + 3 * dV / Vc)
        grads["ct"][v] = dT / dyn[col] - values["ct"][col] * (2 * rs + 2 * dV / Vc)
        grads["cq"][v] = dQ / (dyn * Rs)[col] - values["cq"][col] * (3 * rs + 2 * dV / Vc)
        if station:
            grads["thrust_per_span_N_m"][v] = spT[v]
            grads["torque_per_span_N"][v] = spQ[v]
    notes += kink_notes(flags)
    return PointGradients(values, grads, conv, notes, bad, mism[0])


def kink_notes(flags: dict[str, bool]) -> list[str]:
    """The notes for the kinks an evaluation met (its ``flags``): which one-sided derivative
    is given."""
    notes = []
    if flags["node"]:
        notes.append(f"alpha within {NODE_TOL_DEG:g} deg of a polar table node: the slope of "
                     "the segment it lies in is given (at the node itself the segment above it, "
                     "the right-hand derivative, as the lookup takes it)")
    if flags["clamped"]:
        notes.append("alpha outside a clamped polar table: C_L and C_D are constant there, "
                     "derivative 0")
    if flags["branch"]:
        notes.append("k at the high-induction branch point: momentum theory's side "
                     "(the left-hand derivative in k) is given")
    if flags["unconverged"]:
        notes.append("unconverged elements: their derivatives are left out (0); see converged")
    return notes


