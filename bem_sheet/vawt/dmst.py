"""Double-multiple streamtube (DMST) model of a Darrieus or H-rotor (docs/theory.md section 8).

Paraschivoiu (1981; *Wind Turbine Design*, 2002, ch. 4), after Strickland (1975,
SAND75-0431). Restated here in this module's own notation; equation labels D1-D12.

Geometry. The rotor of equatorial radius R turns at omega about the vertical axis; the
wind V_inf blows along +x. It is cut into ``slices`` of height dz; a slice at height z has
local radius r(z) and local blade slope delta(z) (the angle of the blade from the
vertical; 0 at the equator of a Darrieus blade and everywhere on a straight blade). Each
slice is cut into ``streamtubes`` streamtubes of angular width dtheta = pi/N. The blade
at azimuth theta sits at (-r cos theta, r sin theta): theta = 0 is the upwind-most point,
the upwind half is -pi/2 < theta < pi/2 and the downwind half pi/2 < theta < 3 pi/2; the
tube at theta upwind is the tube at pi - theta downwind (the same y). A tube's frontal
area is dA = r dtheta |cos theta| dz.

Upwind disc (D1-D6), with the induced velocity V_u = (1 - a) V_inf:

    W_t = omega r - V_u sin theta,   W_n = V_u cos theta cos delta            (D1)
    W = sqrt(W_t^2 + W_n^2),   alpha = atan2(W_n, W_t)                          (D2)
    Re = W c / nu                                                               (D3)
    C_n = C_L cos alpha + C_D sin alpha,  C_t = C_L sin alpha - C_D cos alpha   (D4)
    C_T,blade = B c / (2 pi r) (W/V_inf)^2 (C_n cos theta + C_t sin theta / cos delta) / |cos theta|   (D5)
    C_T,blade(a) = C_T,momentum(a)                                              (D6)

D5 is the streamwise force of the B blades, each in the tube a fraction dtheta/(2 pi) of a
revolution, over (1/2) rho V_inf^2 dA; D6 the momentum balance of the actuator disc,
C_T = 4 a (1 - a), or past a = 0.4 an empirical high-thrust relation (``high_induction``):
Glauert's, C_T = 0.889 - (0.0203 - (a - 0.143)^2)/0.6427 (D7a), or Buhl's with F = 1,
C_T = 8/9 - (4/9) a + (14/9) a^2 (D7b; Buhl 2005).

Downwind disc (D8-D9): the tube enters it at the equilibrium velocity of the upwind wake,
V_e = (1 - 2 a_up) V_inf (D8), and V_d = (1 - a') V_e; D1-D6 hold with V_e in place of
V_inf (D9).

Loads (D10-D12): per revolution the torque is the sum over both halves of every tube,
Q = B sum (dtheta/2 pi) (1/2) rho W^2 c (dz / cos delta) C_t r (D10); P = omega Q;
Cp = P / ((1/2) rho V_inf^3 A) with A the swept area (D11; Beans' eq. 6 for a Darrieus,
2R x height for an H-rotor); Ct = sum of the tubes' streamwise forces / ((1/2) rho V_inf^2 A)
(D12).

Each disc's a is a root of D6 found by a bracketing root finder: the residual is scanned
on a grid of a in [-0.5, 0.99] and the sign change nearest a = 0 is refined by
Chandrupatla's method, all tubes and tip speed ratios at once. A disc with no sign change
is scanned once more, in steps of 0.005 up to a = 1, the end of the momentum relations
(D6b: roots in 0.99 < a < 1, and pairs of roots closer than the coarse grid's step). A disc
with no sign change on either scan has no momentum solution: its blade-element thrust
exceeds the momentum thrust at every a in [-0.5, 1] (C_T,momentum is at most 2, at a = 1,
with either high-thrust relation). It is flagged not converged, counted in
``unconverged_tubes``, and keeps the a of least |residual| on the fine scan (the induction
that minimises the imbalance, as QBlade's DMS keeps its clipped a = 0.99); the tubes table
gives its ``residual`` (C_T,blade - C_T,momentum). On the UNH-RVAT past x = 2.5 these are
downwind discs near theta = 180 deg, in the slow wake V_e = (1 - 2 a_up) V_inf of the upwind
half: the blade there moves at omega r ~ x V_inf >> V_e, so its thrust referred to V_e^2 is
several times 2 at every a.

Airfoil: C_L and C_D linear in alpha and in log Re between the file's Reynolds blocks;
outside the blocks' range the nearest block is used and the tube is flagged
``reynolds_clamped`` (or, with ``reynolds_clamp = false``, it is an error).

Dynamic stall ``gormont-berg``: Gormont's model as used for Darrieus rotors by Strickland
et al. and Paraschivoiu, with Berg's (1983) blending. With the rate alpha_dot = omega
d(alpha)/d(theta) (periodic central differences around the slice's loop of tubes) and
the thickness ratio t/c:

    gamma_L = 1.4 - 6 (0.06 - t/c),  gamma_D = 1 - 2.5 (0.06 - t/c)            (S1)
    d_alpha = gamma sqrt(|c alpha_dot / (2 W)|), at most 0.9 alpha_ss           (S2)
    alpha_ref = alpha - K d_alpha sign(alpha_dot),  K = 1 where |alpha| grows,
                0.5 where it falls                                              (S3)
    C_L,dyn = C_L(alpha_ref,L) alpha / alpha_ref,L,  C_D,dyn = C_D(alpha_ref,D)  (S4)
    C = C_static + w (C_dyn - C_static),
    w = clip((A_M alpha_ss - |alpha|)/((A_M - 1) alpha_ss), 0, 1),  A_M = 6     (S5)

(alpha_ss the static stall angle at the tube's Re: the first C_L maximum of the table).
The rates, and with them the shifts of S3, are those of the static solution: the model is
solved static, then once more with the shifts held fixed (so each disc's residual stays a
continuous function of a). Iterating rates and angles on to a joint fixed point does not
settle where stall makes D6 bistable: for the Sandia 5-m at x = 5 the upwind tubes near
theta = 20-30 deg alternate between a = 0.01 and a = 0.13 from pass to pass.

H-rotors as built (docs/theory.md sections 8.2-8.5; every key at its default leaves the
model as above, bit for bit): a tapered chord per slice; the mount point x_p c behind the
leading edge, the flow taken at the quarter chord d = (x_p - 1/4) c ahead of it,
W_n = V_u cos theta cos delta - omega d (D1', CACTUS's virtual pitch) and the disc torque
(C_t r + C_n d); the preset pitch p (positive nose-out) and the flow curvature's shift
(:mod:`.curvature`, C4) added to the lookup angle, alpha = phi - p (+ c/2R), the forces
resolved along the flow angle phi; a fixed wind speed (omega = x V / R per tip speed
ratio); the struts' torque and thrust (:mod:`.struts`, ST1-ST11) added to the rotor's;
``blades_removed`` (the struts alone, a = 0); and the result also stated at a tank's
blockage (:mod:`.blockage`, B1-B3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from ..deprecation import moved_names
from ..errors import InputError
from ..hawt.element import inplane_force_coefficient, normal_force_coefficient
from ..model.case import MAX_WIND_SPEED_M_S
from ..model.constants import RPM_TO_RAD_S
from ..model.reynolds_polars import ReynoldsPolars, reynolds_number
from ..numerics.roots import chandrupatla
from .beans import gamma_from_height
from .blockage import blockage_correction
from .checks import (
    DMST_HIGH_INDUCTION,
    DYNAMIC_STALL,
    MAX_DENSITY,
    MAX_DMST_TSR,
    MAX_VISCOSITY,
    check_rotor,
    check_strut,
)
from .curvature import lookup_shift
from .disc import (
    area_power_coefficient,
    area_thrust_coefficient,
    area_torque_coefficient,
    blade_thrust_coefficient,
    disc_torque,
    disc_velocity,
    flow_angle,
    normal_velocity,
    relative_speed,
    rotor_torque,
    tangential_velocity,
    tube_thrust,
    wake_velocity,
)
from .momentum import streamtube_thrust
from .struts import DEFAULT_STRUT_ELEMENTS, Strut, shaft_thrust, strut_totals
from .summary import DmstSummary
from .tubes import TANGENTIAL_COLUMN, TubesFrame

SHAPES = ("darrieus", "straight")
#: Berg's blending constant A_M (S5).
BERG_AM = 6.0
#: Most discs (tip speed ratios x slices x streamtubes) one call solves (memory: the root
#: scan holds 39 residuals per disc).
MAX_DISCS = 500_000
DEFAULT_SLICES = 10
DEFAULT_STREAMTUBES = 36
DEFAULT_KINEMATIC_VISCOSITY = 1.46e-5  # m^2/s, air at 15 deg C and sea level
_SCAN = np.concatenate([np.linspace(-0.5, 0.0, 6)[:-1], np.linspace(0.0, 0.99, 34)])
#: The second, finer scan of the discs with no sign change on :data:`_SCAN` (D6b): steps of
#: 0.005 up to the end of the momentum relations, a = 1.
_FINE_SCAN = np.linspace(-2.0, 1.0, 601)


@dataclass(frozen=True, eq=False)
class DmstRotor:
    """A vertical-axis rotor for the streamtube model, in real dimensions.

    Lengths in m, speeds in rpm, density in kg/m^3 (``air_density_kg_m3``: any fluid, also
    read as :attr:`density_kg_m3`), viscosity in m^2/s. ``shape``: ``darrieus`` (Beans'
    straight-circular-straight blade: ``phi_m_deg`` with ``height_ratio`` h/r, h the
    semi-height) or ``straight`` (an H-rotor of half-height ``height_ratio`` R).

    H-rotors as built (docs/theory.md section 8.2): ``chords_m`` at
    ``chord_z_over_half_height`` (a tapered blade, chord linear between; ``chord_m`` is
    then the mean chord), ``mount_fraction`` (the blade's mounting point behind the leading
    edge over the chord; 0.25 puts the quarter chord on the circle), ``preset_pitch_deg``
    (positive nose-out: the leading edge turned away from the axis), ``struts``
    (:class:`~bem_sheet.vawt.struts.Strut`), ``blades_removed`` (the struts alone),
    ``flow_curvature`` (``none`` or ``migliore``), ``blockage_ratio`` (the result also
    stated at a tank's blockage). ``wind_speed_m_s``: a fixed free stream (then
    ``rotor_speed_rpm`` is None and each tip speed ratio sets the rotor speed).
    """

    blades: int
    radius_m: float
    chord_m: float
    height_ratio: float
    rotor_speed_rpm: float | None
    polars: ReynoldsPolars
    shape: str = "darrieus"
    phi_m_deg: float = 90.0
    gamma: float = 1.0
    air_density_kg_m3: float = 1.225
    kinematic_viscosity_m2_s: float = DEFAULT_KINEMATIC_VISCOSITY
    slices: int = DEFAULT_SLICES
    streamtubes: int = DEFAULT_STREAMTUBES
    dynamic_stall: str = "none"
    high_induction: str = "glauert"
    reynolds_clamp: bool = True
    thickness_ratio: float | None = None
    title: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)
    chords_m: tuple[float, ...] = ()
    chord_z_over_half_height: tuple[float, ...] = ()
    mount_fraction: float = 0.25
    preset_pitch_deg: float = 0.0
    wind_speed_m_s: float | None = None
    struts: tuple[Strut, ...] = ()
    strut_elements: int = DEFAULT_STRUT_ELEMENTS
    blades_removed: bool = False
    flow_curvature: str = "none"
    blockage_ratio: float = 0.0
    shaft_diameter_m: float = 0.0
    shaft_drag_coefficient: float | None = None

    # ------------------------------------------------------------------ geometry
    @property
    def omega_rad_s(self) -> float:
        """The rotor speed (rad/s); with ``wind_speed_m_s`` the speed is each tip speed
        ratio's (:meth:`omega_at`)."""
        if self.rotor_speed_rpm is None:
            raise ValueError("this rotor runs at a fixed wind_speed_m_s: its speed is each "
                             "tip speed ratio's, omega_at(x)")
        return self.rotor_speed_rpm * RPM_TO_RAD_S

    def omega_at(self, tsr: Any) -> np.ndarray:
        """The rotor speed (rad/s) at the tip speed ratios ``tsr``."""
        x = np.asarray(tsr, dtype=float)
        if self.wind_speed_m_s is None:
            return np.full(x.shape, self.omega_rad_s)
        return x * self.wind_speed_m_s / self.radius_m

    @property
    def density_kg_m3(self) -> float:
        """The fluid's density (kg/m^3; the field ``air_density_kg_m3``)."""
        return self.air_density_kg_m3

    @property
    def height_m(self) -> float:
        """The blade's height (m): 2 h."""
        return 2.0 * self.semi_height_m

    @property
    def tapered(self) -> bool:
        return len(self.chords_m) > 0

    def chord_at(self, z_over_half_height: Any) -> np.ndarray:
        """The chord (m) at heights z/h: linear between the given chords (constant past the
        ends), or ``chord_m`` everywhere."""
        z = np.asarray(z_over_half_height, dtype=float)
        if not self.tapered:
            return np.full(z.shape, self.chord_m)
        return np.interp(z, self.chord_z_over_half_height, self.chords_m)

    @property
    def semi_height_m(self) -> float:
        return self.height_ratio * self.radius_m

    @property
    def swept_area_m2(self) -> float:
        """A: Beans' eq. (6) times R^2 for a Darrieus; 2R x 2h for an H-rotor."""
        R = self.radius_m
        if self.shape == "straight":
            return 2.0 * R * 2.0 * self.semi_height_m
        g, pm = self.gamma, math.radians(self.phi_m_deg)
        rm = 1.0 - g * (1.0 - math.cos(pm))
        return R * R * 2.0 * (g * g * pm + g * (1.0 - g) * math.sin(pm) + self.height_ratio * rm)

    def slice_geometry(self, slices: int | None = None) -> dict[str, np.ndarray]:
        """z (m, slice centres over [-h, h]), dz (m), r (m) and delta (rad) of each slice."""
        n = self.slices if slices is None else slices
        h = self.semi_height_m
        dz = 2.0 * h / n
        z = -h + (np.arange(n) + 0.5) * dz
        R = self.radius_m
        if self.shape == "straight":
            return {"z": z, "dz": np.full(n, dz), "r": np.full(n, R), "delta": np.zeros(n),
                    "c": self.chord_at(z / h)}
        g, pm = self.gamma, math.radians(self.phi_m_deg)
        rc = g * R
        zm = rc * math.sin(pm)
        rm = R * (1.0 - g * (1.0 - math.cos(pm)))
        az = np.abs(z)
        on_arc = az <= zm
        with np.errstate(invalid="ignore"):
            r_arc = R - rc + np.sqrt(np.maximum(rc * rc - az * az, 0.0))
            d_arc = np.arcsin(np.clip(az / rc, -1.0, 1.0)) if rc > 0 else np.zeros(n)
        r_str = rm - (az - zm) * math.tan(pm)
        r = np.where(on_arc, r_arc, r_str)
        delta = np.where(on_arc, d_arc, pm)
        return {"z": z, "dz": np.full(n, dz), "r": np.maximum(r, 1e-9), "delta": delta,
                "c": np.full(n, self.chord_m)}

    def with_values(self, **kw: Any) -> DmstRotor:
        """A copy with fields changed (``chord_m``, ``slices``, ``dynamic_stall``, ...)."""
        out = replace(self, **kw)
        check_rotor(out)
        return out

    # ------------------------------------------------------------------ model
    def curve(self, tsr: Any) -> pd.DataFrame:
        """Cp, Ct and Cq against the equatorial tip speed ratio x = omega R / V_inf (the
        columns of Beans' curve, ``x`` and ``cp``, plus ``ct``, ``cq``, ``converged``,
        ``unconverged_tubes``, ``reynolds_clamped``)."""
        return dmst(self, tsr).curve

    def solve(self, tsr: Any) -> DmstResult:
        return dmst(self, tsr)


@dataclass(frozen=True, eq=False, repr=False)
class DmstResult(DmstSummary):
    """``curve`` (one row per tip speed ratio), ``tubes`` (one row per disc) and
    ``strut_elements`` (one row per strut element and junction at each azimuth). Its repr is
    a summary (:class:`.summary.DmstSummary`); in a notebook a small table."""

    rotor: DmstRotor
    curve: pd.DataFrame
    tubes: pd.DataFrame
    passes: int
    strut_elements: pd.DataFrame = field(default_factory=pd.DataFrame)


# --------------------------------------------------------------------------- physics


def _ds_shifts(polars: ReynoldsPolars, alpha: np.ndarray, re: np.ndarray, W: np.ndarray,
               rate: np.ndarray, chord: float, thickness: float) -> tuple[np.ndarray, ...]:
    """Gormont's reference-angle shifts K d_alpha sign(alpha_dot) for lift and drag
    (S1-S3), from one pass's angles, speeds and rates (rad)."""
    diff = 0.06 - thickness
    ass = np.radians(polars.stall_angle(re))
    root = np.sqrt(np.abs(chord * rate / (2.0 * W)))
    K = np.where(alpha * rate >= 0, 1.0, 0.5)
    sgn = np.sign(rate)
    shift_l = K * np.minimum((1.4 - 6.0 * diff) * root, 0.9 * ass) * sgn
    shift_d = K * np.minimum((1.0 - 2.5 * diff) * root, 0.9 * ass) * sgn
    return shift_l, shift_d


def _dynamic(polars: ReynoldsPolars, alpha: np.ndarray, re: np.ndarray, cl: np.ndarray,
             cd: np.ndarray, shifts: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Gormont's coefficients at the shifted reference angles (S4), blended with the static
    ones by Berg's weight (S5)."""
    ref_l = alpha - shifts[0]
    ref_d = alpha - shifts[1]
    cl_ref, _, _ = polars.coefficients(np.degrees(ref_l), re)
    _, cd_ref, _ = polars.coefficients(np.degrees(ref_d), re)
    with np.errstate(divide="ignore", invalid="ignore"):
        cl_dyn = np.where(np.abs(ref_l) > 1e-12, cl_ref * alpha / ref_l, cl)
    ass = np.radians(polars.stall_angle(re))
    w = np.clip((BERG_AM * ass - np.abs(alpha)) / ((BERG_AM - 1.0) * ass), 0.0, 1.0)
    return cl + w * (cl_dyn - cl), cd + w * (cd_ref - cd)


@dataclass
class _Discs:
    """The discs of one half, broadcast (tsr, slice, tube)."""

    r: np.ndarray
    delta: np.ndarray
    theta: np.ndarray
    v_in: np.ndarray  # the velocity entering the disc (V_inf upwind, V_e downwind)
    v_inf: np.ndarray
    omega: Any  # rad/s: a float, or an array (a fixed wind speed: omega per tip speed ratio)
    chord: Any = None  # m: a float, or an array (a tapered blade); None: rotor.chord_m
    offset: Any = None  # m: the quarter chord ahead of the mount, (x_p - 1/4) c (D1')
    shift: Any = None  # rad: added to the flow angle for the polar lookup (pitch, C4)

    def fields(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("r", "delta", "theta", "v_in", "v_inf", "omega",
                                              "chord", "offset", "shift")}


def _blade(rotor: DmstRotor, d: _Discs, a: np.ndarray, shifts: tuple[np.ndarray, ...] | None):
    """D1-D5 for induction a: every quantity of the disc (arrays of a's shape); with
    ``shifts``, Gormont-Berg's coefficients (S4-S5). With a mount offset the flow is the
    quarter chord's (D1'); the coefficients are looked up at the flow angle plus
    ``d.shift`` (preset pitch, flow curvature) and resolved along the flow angle."""
    chord = rotor.chord_m if d.chord is None else d.chord
    Vu = disc_velocity(a, d.v_in)
    st, ct = np.sin(d.theta), np.cos(d.theta)
    cos_delta = np.cos(d.delta)
    Wt = tangential_velocity(d.omega, d.r, Vu, st)  # D1, D1'
    Wn = normal_velocity(Vu, ct, cos_delta, d.omega, d.offset)
    W = relative_speed(Wt, Wn)  # D2
    phi = flow_angle(Wt, Wn)
    alpha = phi if d.shift is None else phi + d.shift
    re = reynolds_number(W, chord, rotor.kinematic_viscosity_m2_s)  # D3
    cl, cd, outside = rotor.polars.coefficients(np.degrees(alpha), re)
    if shifts is not None:
        cl, cd = _dynamic(rotor.polars, alpha, re, cl, cd, shifts)
    sa, ca = np.sin(phi), np.cos(phi)
    cn = normal_force_coefficient(cl, cd, sa, ca)  # D4, the element's eqs 5.6-5.7
    ctg = inplane_force_coefficient(cl, cd, sa, ca)
    blade_ct = blade_thrust_coefficient(rotor.blades, chord, d.r, W, d.v_in, cn, ctg, st, ct,
                                        cos_delta)  # D5
    return {"W": W, "alpha": alpha, "Re": re, "cl": cl, "cd": cd, "cn": cn, "c_tangential": ctg,
            "blade_ct": blade_ct, "clamped": outside, "Wt": Wt, "Wn": Wn}


def _solve_half(rotor: DmstRotor, d: _Discs, shifts: tuple[np.ndarray, ...] | None,
                prefer: np.ndarray | None = None):
    """The a of every disc of one half (D6), vectorized; returns (a, converged, residual).

    Of several roots the one nearest a = 0 is taken, or, with ``prefer`` (the previous
    pass's a, dynamic stall), the one nearest it, so that the passes follow one branch."""
    given = d.fields()
    arrays = {k: v for k, v in given.items() if isinstance(v, np.ndarray)}
    shape = np.broadcast_shapes(*(np.shape(v) for v in arrays.values()))
    n = int(np.prod(shape))

    def flat(x: np.ndarray) -> np.ndarray:
        return np.broadcast_to(x, shape).reshape(-1)

    flats = {k: flat(v) for k, v in arrays.items()}
    shifts_f = None if shifts is None else tuple(flat(x) for x in shifts)

    def residual(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
        sub = _Discs(**{k: (flats[k][idx] if k in flats else v) for k, v in given.items()})
        q = _blade(rotor, sub, a, None if shifts_f is None else tuple(x[idx] for x in shifts_f))
        return q["blade_ct"] - streamtube_thrust(a, rotor.high_induction)

    allidx = np.arange(n)
    a = np.empty(n)
    res = np.full(n, np.inf)
    ok = np.zeros(n, dtype=bool)
    target = np.zeros(n) if prefer is None else np.broadcast_to(prefer, shape).reshape(-1)
    miss = _bracket_and_refine(residual, _SCAN, allidx, target, a, ok, res)
    if miss.size:  # D6b: the discs with no sign change on the coarse scan, once more finely
        miss = _bracket_and_refine(residual, _FINE_SCAN, miss, target, a, ok, res)
    return a.reshape(shape), ok.reshape(shape), res.reshape(shape)


def _bracket_and_refine(residual, grid: np.ndarray, idx_in: np.ndarray, target: np.ndarray,
                        a: np.ndarray, ok: np.ndarray, res: np.ndarray) -> np.ndarray:
    """Scan the residual of the discs ``idx_in`` on ``grid``, refine the sign change nearest
    ``target`` by Chandrupatla's method and write a, ok and the residual (blade minus
    momentum thrust) in place; the discs with no sign change take the grid's a of least
    |residual| (not converged). Returns the indices of those."""
    m = idx_in.size
    scan = np.array([residual(np.full(m, g), idx_in) for g in grid])  # (grid, m)
    finite = np.isfinite(scan)
    change = finite[:-1] & finite[1:] & (np.sign(scan[:-1]) * np.sign(scan[1:]) <= 0)
    # the sign change nearest a = 0 (or nearest the preferred a)
    mid = 0.5 * (grid[:-1] + grid[1:])
    local = np.arange(m)
    dist = np.where(change, np.abs(mid[:, None] - target[idx_in][None, :]), np.inf)
    k = np.argmin(dist, axis=0)
    found = np.isfinite(dist[k, local])
    if found.any():
        sel = local[found]
        idx = idx_in[sel]
        lo, hi = grid[k[found]], grid[k[found] + 1]
        f_lo, f_hi = scan[k[found], sel], scan[k[found] + 1, sel]

        def f(x: np.ndarray, s: np.ndarray) -> np.ndarray:
            return residual(x, idx[s])

        root, conv, _, fx = chandrupatla(f, lo.copy(), hi.copy(), f_lo.copy(), f_hi.copy(),
                                         xatol=1e-13, fatol=1e-14, maxiter=200)
        a[idx], ok[idx], res[idx] = root, conv, fx
    miss = ~found
    if miss.any():
        best = np.nanargmin(np.where(finite, np.abs(scan), np.inf)[:, miss], axis=0)
        a[idx_in[miss]] = grid[best]
        res[idx_in[miss]] = scan[best, local[miss]]
    return idx_in[miss]


def azimuths(streamtubes: int) -> tuple[float, np.ndarray, np.ndarray]:
    """dtheta = pi / N (rad) and the azimuths (rad) of the N = ``streamtubes`` // 2 tubes'
    upwind discs, -pi/2 + (j + 1/2) dtheta, and downwind discs, pi - theta_up (the solver's
    and the sheet's)."""
    N = streamtubes // 2  # tubes across the rotor, each an upwind and a downwind disc
    dtheta = math.pi / N
    theta_up = -math.pi / 2 + (np.arange(N) + 0.5) * dtheta
    return dtheta, theta_up, math.pi - theta_up


def _loop_rate(alpha_up: np.ndarray, alpha_dn: np.ndarray, omega: float,
               dtheta: float) -> tuple[np.ndarray, np.ndarray]:
    """alpha_dot = omega d(alpha)/d(theta) around each slice's loop of tubes: upwind
    theta ascending, then downwind (theta = pi - theta_up, ascending as the tube index
    falls); periodic central differences."""
    loop = np.concatenate([alpha_up, alpha_dn[..., ::-1]], axis=-1)
    rate = omega * (np.roll(loop, -1, axis=-1) - np.roll(loop, 1, axis=-1)) / (2.0 * dtheta)
    n = alpha_up.shape[-1]
    return rate[..., :n], rate[..., n:][..., ::-1]


def _speeds(rotor: DmstRotor, x: np.ndarray) -> tuple[Any, np.ndarray]:
    """The rotor speed (rad/s: a float, or one per tip speed ratio with a fixed wind) and
    the wind (m/s, one per tip speed ratio), after the checks of the work and the range."""
    if rotor.wind_speed_m_s is None:
        omega = rotor.omega_rad_s
        wind = omega * rotor.radius_m / x  # V = omega R / x (m/s)
        if np.any(wind > MAX_WIND_SPEED_M_S):
            low = omega * rotor.radius_m / MAX_WIND_SPEED_M_S
            raise InputError(f"tip speed ratio {float(x[wind > MAX_WIND_SPEED_M_S][0]):.6g} "
                             f"implies a wind of {float(wind.max()):.6g} m/s at "
                             f"{rotor.rotor_speed_rpm:g} rpm; allowed: winds in (0, "
                             f"{MAX_WIND_SPEED_M_S:g}] m/s, so x >= {low:.6g}", key="x",
                             show_value=False)
    else:
        wind = np.full(x.shape, float(rotor.wind_speed_m_s))
        omega = (x * rotor.wind_speed_m_s / rotor.radius_m)[:, None, None]
    discs = x.size * rotor.slices * rotor.streamtubes
    strut_work = x.size * rotor.streamtubes * rotor.strut_elements * sum(
        s.per_blade for s in rotor.struts)
    if discs > MAX_DISCS or strut_work > MAX_DISCS:
        raise InputError(f"too many discs: tip speed ratios x slices x streamtubes = "
                         f"{discs:,} (strut elements x azimuths x tip speed ratios "
                         f"{strut_work:,}); at most {MAX_DISCS:,}", key="x", show_value=False)
    return omega, wind


def _blade_frame(rotor: DmstRotor, g: dict[str, np.ndarray]) -> dict[str, Any]:
    """The chord, mount offset and lookup shift of each slice (None where they are the
    plain rotor's: a constant chord, the quarter chord on the circle, no pitch, no
    curvature), broadcast (1, slice, 1)."""
    def per_slice(v: np.ndarray) -> np.ndarray:
        return np.asarray(v, dtype=float)[None, :, None]

    chord = per_slice(g["c"]) if rotor.tapered else None
    c = g["c"]
    offset = per_slice((rotor.mount_fraction - 0.25) * c) if rotor.mount_fraction != 0.25 \
        else None
    shift = None
    if rotor.preset_pitch_deg != 0.0 or rotor.flow_curvature == "migliore":
        sh = np.full(c.shape, -math.radians(rotor.preset_pitch_deg))
        if rotor.flow_curvature == "migliore":
            sh = sh + lookup_shift(c / g["r"], rotor.mount_fraction)
        shift = per_slice(sh)
    return {"chord": chord, "offset": offset, "shift": shift}


def dmst(rotor: DmstRotor, tsr: Any = None) -> DmstResult:
    """Solve the double-multiple streamtube model at the equatorial tip speed ratios ``tsr``
    (default 1 to 10 by 0.25). ``rotor``: a :class:`DmstRotor` (:func:`bem_sheet.dmst` also
    takes a VAWT case file or a bundled case's name).

    Returns the curve (x, cp, ct, cq, power_W, torque_Nm, thrust_N, wind_speed_m_s,
    rotor_speed_rpm, strut_cp, strut_ct, shaft_ct, cp_blocked, ct_blocked, x_blocked,
    wind_speed_blocked_m_s, blockage_in_range, converged, unconverged_tubes,
    reynolds_clamped; ``cp`` and ``ct`` net of the struts), the per-disc table (tsr,
    slice, z_m, theta_deg, side, a, alpha_deg, W_m_s, Re, cl, cd, cn, c_tangential (the
    tangential force coefficient C_t, D4; ``ct`` until 0.2, with a DeprecationWarning),
    torque_Nm, residual, converged, reynolds_clamped) and the strut elements
    (:func:`~bem_sheet.vawt.struts.strut_table`).
    """
    if not isinstance(rotor, DmstRotor):
        raise TypeError(f"dmst takes a DmstRotor, not {type(rotor).__name__}; bem_sheet.dmst "
                        "also takes a case file or a bundled case's name")
    if tsr is None:
        tsr = np.round(np.arange(1.0, 10.001, 0.25), 10)
    x = np.atleast_1d(np.asarray(tsr, dtype=float))
    if x.ndim != 1 or x.size == 0 or np.any(~np.isfinite(x)) or np.any(x <= 0) or \
            np.any(x > MAX_DMST_TSR):
        raise InputError(f"tip speed ratios must be finite numbers in (0, {MAX_DMST_TSR:g}]",
                         key="x", value=x.tolist()[:5])
    omega, wind = _speeds(rotor, x)
    g = rotor.slice_geometry()
    dtheta, theta_up, theta_dn = azimuths(rotor.streamtubes)
    v_inf = (rotor.omega_rad_s * rotor.radius_m / x)[:, None, None] \
        if rotor.wind_speed_m_s is None else wind[:, None, None]
    r = g["r"][None, :, None]
    delta = g["delta"][None, :, None]
    frame = _blade_frame(rotor, g)
    up = _Discs(r, delta, theta_up[None, None, :], v_inf, v_inf, omega, **frame)

    sh_up = sh_dn = None
    passes = 0
    a_up = a_dn = None
    max_passes = 2 if rotor.dynamic_stall == "gormont-berg" else 1
    if rotor.blades_removed:  # the struts alone: no blade forces, no induction
        max_passes = 0
        a_up = np.zeros(np.broadcast_shapes(v_inf.shape, r.shape, up.theta.shape))
        a_dn = a_up.copy()
        ok_up = ok_dn = np.ones(a_up.shape, dtype=bool)
        res_up = res_dn = np.zeros(a_up.shape)
        v_e = v_inf + 0.0 * a_up
        dn = _Discs(r, delta, theta_dn[None, None, :], v_e, v_inf, omega, **frame)
        q_up = _blade(rotor, up, a_up, None)
        q_dn = _blade(rotor, dn, a_dn, None)
    while passes < max_passes:
        passes += 1
        a_up, ok_up, res_up = _solve_half(rotor, up, sh_up, a_up)
        v_e = wake_velocity(a_up, v_inf)  # D8
        dn = _Discs(r, delta, theta_dn[None, None, :], v_e, v_inf, omega, **frame)
        a_dn, ok_dn, res_dn = _solve_half(rotor, dn, sh_dn, a_dn)
        q_up = _blade(rotor, up, a_up, sh_up)
        q_dn = _blade(rotor, dn, a_dn, sh_dn)
        if passes == max_passes:
            break
        rate_up, rate_dn = _loop_rate(q_up["alpha"], q_dn["alpha"], omega, dtheta)
        t_c = rotor.thickness_ratio if rotor.thickness_ratio is not None else 0.15
        chord = rotor.chord_m if frame["chord"] is None else frame["chord"]
        sh_up = _ds_shifts(rotor.polars, q_up["alpha"], q_up["Re"], q_up["W"], rate_up,
                           chord, t_c)
        sh_dn = _ds_shifts(rotor.polars, q_dn["alpha"], q_dn["Re"], q_dn["W"], rate_dn,
                           chord, t_c)
    ok_dn = ok_dn & (1.0 - 2.0 * a_up > 0)  # a downwind disc needs an upwind wake V_e > 0
    if not rotor.reynolds_clamp and not rotor.blades_removed and (
            q_up["clamped"].any() or q_dn["clamped"].any()):
        re_all = np.concatenate([q_up["Re"][q_up["clamped"]], q_dn["Re"][q_dn["clamped"]]])
        raise InputError(
            f"local Reynolds numbers {re_all.min():.3g}..{re_all.max():.3g} fall outside the "
            f"airfoil's blocks ({rotor.polars.reynolds[0]:.3g}..{rotor.polars.reynolds[-1]:.3g})"
            " and reynolds_clamp = false", key="dmst.reynolds_clamp", show_value=False)

    rho, B = rotor.air_density_kg_m3, rotor.blades
    c = rotor.chord_m if frame["chord"] is None else frame["chord"]
    span = (g["dz"] / np.cos(g["delta"]))[None, :, None]

    def torque(q: dict[str, np.ndarray]) -> np.ndarray:  # D10, per disc
        return disc_torque(B, dtheta, rho, q["W"], c, span, q["c_tangential"], r, q["cn"], frame["offset"])

    tq_up, tq_dn = torque(q_up), torque(q_dn)
    area = r * dtheta * np.abs(np.cos(theta_up))[None, None, :] * g["dz"][None, :, None]
    if rotor.blades_removed:
        tq_up, tq_dn = np.zeros_like(tq_up), np.zeros_like(tq_dn)
        q_up = {**q_up, "blade_ct": np.zeros_like(tq_up)}
        q_dn = {**q_dn, "blade_ct": np.zeros_like(tq_dn)}
    Q = rotor_torque(tq_up, tq_dn)
    thrust = tube_thrust(rho, area, v_inf, q_up["blade_ct"], v_e, q_dn["blade_ct"])  # D12
    T = thrust.sum(axis=(1, 2))
    struts = strut_totals(rotor, g, x, omega, theta_up, theta_dn, a_up, a_dn, v_inf, v_e)
    struts["shaft"] = shaft_thrust(rotor, g, theta_up, v_e)
    curve = _curve(rotor, x, omega, v_inf[:, 0, 0], Q, T, struts)
    bad = (~ok_up).reshape(x.size, -1).sum(axis=1) + (~ok_dn).reshape(x.size, -1).sum(axis=1)
    clamp = (q_up["clamped"].reshape(x.size, -1).any(axis=1)
             | q_dn["clamped"].reshape(x.size, -1).any(axis=1))
    if rotor.blades_removed:
        clamp = np.zeros(x.size, dtype=bool)
    curve["converged"] = bad == 0
    curve["unconverged_tubes"] = bad
    curve["reynolds_clamped"] = clamp
    tubes = _tube_table(x, g, theta_up, theta_dn, a_up, a_dn, q_up, q_dn, tq_up, tq_dn, ok_up,
                        ok_dn, res_up, res_dn)
    return DmstResult(rotor, curve, tubes, passes, struts["table"])


def _curve(rotor: DmstRotor, x: np.ndarray, omega: Any, V: np.ndarray, Q: np.ndarray,
           T: np.ndarray, struts: dict[str, Any]) -> pd.DataFrame:
    """D11-D12 with the struts' torque and thrust added, and the blockage correction."""
    rho, A = rotor.air_density_kg_m3, rotor.swept_area_m2
    om = np.broadcast_to(np.asarray(omega, dtype=float).reshape(-1), x.shape) \
        if np.ndim(omega) else omega
    if rotor.struts:
        Q = Q + struts["torque"]
        T = T + struts["thrust"]
    if rotor.shaft_diameter_m > 0:
        T = T + struts["shaft"]
    cp = area_power_coefficient(om * Q, rho, V, A)  # D11
    ct = area_thrust_coefficient(T, rho, V, A)  # D12
    frame = pd.DataFrame({"x": x, "cp": cp, "ct": ct,
                          "cq": area_torque_coefficient(Q, rho, V, A, rotor.radius_m),
                          "power_W": om * Q, "torque_Nm": Q, "thrust_N": T,
                          "wind_speed_m_s": V,
                          "rotor_speed_rpm": np.broadcast_to(om, x.shape) / RPM_TO_RAD_S,
                          "strut_cp": area_power_coefficient(om * struts["torque"], rho, V, A),
                          "strut_ct": area_thrust_coefficient(struts["thrust"], rho, V, A),
                          "shaft_ct": area_thrust_coefficient(struts["shaft"], rho, V, A)})
    blocked = blockage_correction(cp, ct, x, V, rotor.blockage_ratio)
    for key, val in blocked.items():
        frame[key] = val
    return frame


def _tube_table(x, g, theta_up, theta_dn, a_up, a_dn, q_up, q_dn, tq_up, tq_dn, ok_up, ok_dn,
                res_up, res_dn) -> pd.DataFrame:
    frames = []
    n_x, n_s, n_t = a_up.shape
    for side, theta, a, q, tq, ok, res in (
            ("upwind", theta_up, a_up, q_up, tq_up, ok_up, res_up),
            ("downwind", theta_dn, a_dn, q_dn, tq_dn, ok_dn, res_dn)):
        def col(v: np.ndarray, shape: tuple[int, ...] = (n_x, n_s, n_t)) -> np.ndarray:
            return np.broadcast_to(v, shape).reshape(-1)

        frames.append(pd.DataFrame({
            "tsr": col(x[:, None, None]), "slice": col(np.arange(1, n_s + 1)[None, :, None]),
            "z_m": col(g["z"][None, :, None]), "theta_deg": col(np.degrees(theta)[None, None, :]),
            "side": side, "a": col(a), "alpha_deg": col(np.degrees(q["alpha"])),
            "W_m_s": col(q["W"]), "Re": col(q["Re"]), "cl": col(q["cl"]), "cd": col(q["cd"]),
            "cn": col(q["cn"]), TANGENTIAL_COLUMN: col(q["c_tangential"]), "torque_Nm": col(tq),
            "residual": col(res), "converged": col(ok), "reynolds_clamped": col(q["clamped"]),
        }))
    return TubesFrame(pd.concat(frames, ignore_index=True))


__all__ = ["DMST_HIGH_INDUCTION", "DYNAMIC_STALL", "MAX_DENSITY", "MAX_DMST_TSR", "MAX_VISCOSITY",
           "DmstResult", "DmstRotor", "Strut", "check_rotor", "check_strut", "dmst",
           "gamma_from_height", "streamtube_thrust"]

# the DMST's high-thrust relations were named HIGH_INDUCTION here, as the HAWT tables are;
# momentum_thrust(a, high_induction) shared its name with hawt.element.momentum_thrust(a, F)
__getattr__ = moved_names(__name__, {
    "HIGH_INDUCTION": "bem_sheet.vawt.checks:DMST_HIGH_INDUCTION",
    "momentum_thrust": "bem_sheet.vawt.momentum:streamtube_thrust",
    "A_CRIT": "bem_sheet.vawt.momentum:A_CRIT",
})
