"""The blade-element momentum solver core (equations.md sections 1 and 3).

Everything here works on flat numpy arrays: one entry per (operating point, blade
element) pair, so a whole Cp-TSR sweep is one call with no Python loop per element.

Two solvers share the same element equations:

* :func:`solve_bracket` -- Ning's one-equation residual in the inflow angle phi
  (Ning 2014; equations.md section 3), solved with a bracketing root finder
  (Chandrupatla's method, vectorized: :func:`chandrupatla`). It covers the
  windmill region phi in (0, pi/2], the propeller-brake region phi in [-pi/4, 0)
  and phi in (pi/2, pi).
* :func:`solve_fixed_point` -- Swift's spreadsheet iteration: start from a = 0.333,
  compute a_new (eq. 5.8, with the refinements of section 7), relax, repeat.

Both end in :func:`element_state`, which evaluates Swift's Table 2 columns from the
induction factors (a, a') exactly as the workbook formulas do, so the engine and the
spreadsheet compute the same numbers in the same order.

With every switch off the equations are Swift's basic spreadsheet:
tan phi = V(1-a)/(omega r) (5.3), alpha = phi - theta (5.5), C_N (5.6),
C_in-plane (5.7), a_new = 1/(1 + 4 sin^2 phi/(sigma' C_N)) (5.8).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polar import AirfoilSet

#: Small angle that keeps the bracket ends off sin(phi) = 0 and cos(phi) = 0 (rad).
PHI_EPS = 1e-6
#: Spera's critical induction factor a_c (Spera 1994; Hansen, Aerodynamics of WT).
SPERA_AC = 0.2


@dataclass(frozen=True)
class Switches:
    """Named model corrections (CCBlade-style switches)."""

    tangential_induction: bool = False
    tip_loss: bool = False
    hub_loss: bool = False
    high_induction: str = "none"  # none | glauert | buhl | spera


@dataclass(frozen=True, eq=False)
class ElementProblem:
    """Blade elements at operating points, flattened to 1-D arrays of equal length.

    Units: r, chord, tip_radius, hub_radius in m; twist and pitch in deg; wind speed V
    in m/s; omega in rad/s.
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

    def __post_init__(self) -> None:
        # per-element constants of the residual, computed once (take() slices them)
        if "_const" not in self.__dict__:
            const = {
                "solidity": local_solidity(self.blades, self.chord, self.r),
                "local_tsr": self.omega * self.r / self.wind_speed,
                "theta_deg": self.twist_deg + self.pitch_deg,
                "tip_factor": 0.5 * self.blades * (self.tip_radius - self.r) / self.r,
            }
            if self.hub_radius > 0:
                const["hub_factor"] = 0.5 * self.blades * (self.r - self.hub_radius) / self.hub_radius
            object.__setattr__(self, "_const", const)

    @property
    def size(self) -> int:
        return int(self.r.size)

    @property
    def solidity(self) -> np.ndarray:
        """Local solidity sigma' = B c / (2 pi r)."""
        return self._const["solidity"]

    @property
    def local_tsr(self) -> np.ndarray:
        """Local speed ratio lambda_r = omega r / V (eq. 2.7 at radius r)."""
        return self._const["local_tsr"]

    def take(self, mask: np.ndarray, *, residual_only: bool = False) -> ElementProblem:
        """The sub-problem of the elements selected by ``mask`` (boolean or indices).

        ``residual_only`` slices just what :func:`residual` reads (the root finder's
        inner loop); the other per-element arrays are then left out.
        """
        sub = object.__new__(ElementProblem)
        for name in ("r", "chord", "twist_deg", "airfoil_index", "pitch_deg", "wind_speed",
                     "omega"):
            if residual_only and name != "airfoil_index":
                object.__setattr__(sub, name, None)
                continue
            object.__setattr__(sub, name, getattr(self, name)[mask])
        for name in ("blades", "tip_radius", "hub_radius", "airfoils", "switches"):
            object.__setattr__(sub, name, getattr(self, name))
        object.__setattr__(sub, "_const", {k: v[mask] for k, v in self._const.items()})
        return sub


# --------------------------------------------------------------------------- equations


def local_solidity(blades: int, chord: np.ndarray, r: np.ndarray) -> np.ndarray:
    """sigma' = B c / (2 pi r) (equations.md section 1)."""
    return blades * chord / (2.0 * np.pi * r)


def prandtl_factor(f: np.ndarray) -> np.ndarray:
    """F = (2/pi) arccos(exp(-f)), the Prandtl loss for the exponent f >= 0.

    Where f >= 50, exp(-f) < 2e-22 and F is 1.0 to the last bit; only the elements with
    f < 50 are evaluated (this also avoids slow floating-point underflow).
    """
    out = np.ones(np.shape(f))
    m = f < 50.0
    if m.any():
        out[m] = 2.0 / np.pi * np.arccos(np.exp(-f[m]))
    return out


def tip_loss(blades: int, r: np.ndarray, tip_radius: float, phi: np.ndarray,
             sin_phi: np.ndarray | None = None) -> np.ndarray:
    """Prandtl tip loss F_tip = (2/pi) arccos(exp(-(B/2)(R - r)/(r |sin phi|))) (section 3)."""
    s = np.sin(phi) if sin_phi is None else sin_phi
    with np.errstate(divide="ignore"):
        f = 0.5 * blades * (tip_radius - r) / (r * np.abs(s))
    return prandtl_factor(f)


def hub_loss(blades: int, r: np.ndarray, hub_radius: float, phi: np.ndarray,
             sin_phi: np.ndarray | None = None) -> np.ndarray:
    """Prandtl hub loss F_hub = (2/pi) arccos(exp(-(B/2)(r - R_hub)/(R_hub |sin phi|))).

    The AeroDyn/CCBlade form (equations.md section 3).
    """
    s = np.sin(phi) if sin_phi is None else sin_phi
    with np.errstate(divide="ignore"):
        f = 0.5 * blades * (r - hub_radius) / (hub_radius * np.abs(s))
    return prandtl_factor(f)


def force_coefficients(cl: np.ndarray, cd: np.ndarray, phi: np.ndarray,
                       sin_phi: np.ndarray | None = None,
                       cos_phi: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """C_N = CL cos phi + CD sin phi (5.6); C_in-plane = CL sin phi - CD cos phi (5.7)."""
    s = np.sin(phi) if sin_phi is None else sin_phi
    c = np.cos(phi) if cos_phi is None else cos_phi
    return cl * c + cd * s, cl * s - cd * c


def momentum_induction(k: np.ndarray) -> np.ndarray:
    """a = k / (1 + k), k = sigma' C_N / (4 F sin^2 phi): Swift's eq. 5.8 with F."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return k / (1.0 + k)


def buhl_induction(k: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Axial induction on Buhl's empirical branch (NREL/TP-500-36834; section 3).

    Solves 4 F k (1-a)^2 = 8/9 + (4F - 40/9) a + (50/9 - 4F) a^2 for the root below 1:
    a = (g1 - sqrt(g2)) / g3 with g1 = 2Fk - (10/9 - F), g2 = 2Fk - F(4/3 - F),
    g3 = 2Fk - (25/9 - 2F); as g3 -> 0 the quadratic degenerates to a linear equation.
    """
    g1 = 2.0 * F * k - (10.0 / 9.0 - F)
    g2 = np.maximum(2.0 * F * k - F * (4.0 / 3.0 - F), 0.0)
    g3 = 2.0 * F * k - (25.0 / 9.0 - 2.0 * F)
    small = np.abs(g3) < 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        quad = (g1 - np.sqrt(g2)) / np.where(small, 1.0, g3)
        lin = (2.0 * F * k - 4.0 / 9.0) / (2.0 * np.where(small, g1, 1.0))
    return np.where(small, lin, quad)


def spera_induction(k: np.ndarray) -> np.ndarray:
    """Axial induction on Spera's branch, CT = 4F[a_c^2 + (1 - 2a_c) a] for a > a_c = 0.2.

    With the element CT = 4 F k (1-a)^2: k a^2 - (2k + 1 - 2a_c) a + (k - a_c^2) = 0.
    """
    b = 2.0 * k + 1.0 - 2.0 * SPERA_AC
    disc = 4.0 * k * (1.0 - SPERA_AC) ** 2 + (1.0 - 2.0 * SPERA_AC) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return (b - np.sqrt(disc)) / (2.0 * k)


def glauert_induction(k: np.ndarray) -> np.ndarray:
    """Axial induction on Glauert's empirical branch, CT = 4aF[1 - a(5 - 3a)/4], a > 1/3.

    With the element CT = 4 F k (1-a)^2 this is the cubic
    (3/4) a^3 - (5/4 + k) a^2 + (1 + 2k) a - k = 0, which for k > 1/2 has exactly one
    root in (1/3, 1) (its derivative is positive there); found by bisection.
    """
    lo = np.full(np.shape(k), 1.0 / 3.0)
    hi = np.ones(np.shape(k))

    def f(a: np.ndarray) -> np.ndarray:
        return ((0.75 * a - (1.25 + k)) * a + (1.0 + 2.0 * k)) * a - k

    for _ in range(55):
        mid = 0.5 * (lo + hi)
        neg = f(mid) < 0.0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    return 0.5 * (lo + hi)


#: Where each high-induction branch takes over from momentum theory (value of k).
_BRANCH_K = {"glauert": 0.5, "buhl": 2.0 / 3.0, "spera": SPERA_AC / (1.0 - SPERA_AC)}


def empirical_induction(k: np.ndarray, F: np.ndarray, high_induction: str) -> np.ndarray:
    """a on the high-induction branch named (buhl, spera or glauert), for k past its branch
    point ``_BRANCH_K[high_induction]``."""
    if high_induction == "buhl":
        return buhl_induction(k, F)
    if high_induction == "spera":
        return spera_induction(k)
    return glauert_induction(k)


def section_loads_per_span(v_rel: np.ndarray, cn: np.ndarray, ct: np.ndarray, chord: np.ndarray,
                           r: np.ndarray, blades: int,
                           rho: float) -> tuple[np.ndarray, np.ndarray]:
    """Thrust and torque per unit span (N/m, N m/m): B (1/2) rho V_rel^2 c C_N and
    B (1/2) rho V_rel^2 c C_in-plane r (Swift eqs 5.10 and 5.11 without dr)."""
    q = 0.5 * rho * v_rel ** 2 * chord * blades
    return q * cn, q * ct * r


def axial_induction(k: np.ndarray, F: np.ndarray, phi: np.ndarray,
                    high_induction: str = "none") -> np.ndarray:
    """Axial induction factor a from k = sigma' C_N / (4 F sin^2 phi).

    phi > 0 (windmill): momentum a = k/(1+k), or past the branch point the chosen
    high-induction correction. phi < 0 (propeller brake, Ning 2014): a = k/(k-1) for
    k > 1, else 0 (no physical solution; the residual still brackets).
    """
    k = np.asarray(k, dtype=float)
    a = momentum_induction(k)
    if high_induction != "none":
        m = k > _BRANCH_K[high_induction]
        if np.any(m):
            a[m] = empirical_induction(k[m], np.broadcast_to(F, k.shape)[m], high_induction)
    brake = phi < 0
    if brake.any():
        kb = k[brake]
        with np.errstate(divide="ignore", invalid="ignore"):
            a[brake] = np.where(kb > 1.0, kb / (kb - 1.0), 0.0)
    return a


def tangential_induction(kp: np.ndarray) -> np.ndarray:
    """a' = kp / (1 - kp), kp = sigma' C_in-plane / (4 F sin phi cos phi) (Swift eq. 7.1)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return kp / (1.0 - kp)


# --------------------------------------------------------------------------- kernels


def _aero(phi: np.ndarray, p: ElementProblem) -> dict[str, np.ndarray]:
    """Everything that follows from phi: alpha, CL, CD, C_N, C_in-plane, F, k, kp."""
    sw = p.switches
    s, c = np.sin(phi), np.cos(phi)
    const = p._const
    abs_s = np.abs(s)
    with np.errstate(divide="ignore"):
        # Prandtl (section 3), as tip_loss() and hub_loss(), with the constants precomputed
        F_tip = prandtl_factor(const["tip_factor"] / abs_s) if sw.tip_loss else None
        F_hub = prandtl_factor(const["hub_factor"] / abs_s) if sw.hub_loss else None
    if F_tip is None and F_hub is None:
        F_tip = F_hub = F = np.ones_like(phi)
    elif F_hub is None:
        F_hub, F = np.ones_like(phi), F_tip
    elif F_tip is None:
        F_tip, F = np.ones_like(phi), F_hub
    else:
        F = F_tip * F_hub
    alpha_deg = np.degrees(phi) - const["theta_deg"]  # eq. 5.5
    cl, cd = p.airfoils.coefficients(alpha_deg, p.airfoil_index)
    cn, ct = force_coefficients(cl, cd, phi, s, c)
    sigma = const["solidity"]
    with np.errstate(divide="ignore", invalid="ignore"):
        four_f_s = 4.0 * F * s
        k = sigma * cn / (four_f_s * s)
        kp = sigma * ct / (four_f_s * c) if sw.tangential_induction else np.zeros_like(phi)
    return dict(F=F, F_tip=F_tip, F_hub=F_hub, alpha_deg=alpha_deg, cl=cl, cd=cd, cn=cn,
                ct=ct, k=k, kp=kp, sin=s, cos=c)


def residual(phi: np.ndarray, p: ElementProblem) -> np.ndarray:
    """Ning's residual R(phi) = sin phi/(1-a) - cos phi (1 - kp)/lambda_r (phi > 0),
    sin phi (1 - k) - cos phi (1 - kp)/lambda_r (phi < 0, propeller brake).

    A root makes tan phi = V(1-a)/(omega r (1+a')) (eq. 7.1.a) with a, a' from the
    element's own loads.
    """
    q = _aero(phi, p)
    k, kp = q["k"], q["kp"]
    s, c = q["sin"], q["cos"]
    lam = p.local_tsr
    hi = p.switches.high_induction
    inv = 1.0 + k  # 1/(1-a) on the momentum branch, a = k/(1+k), without the pole at k = -1
    if hi != "none":
        m = k > _BRANCH_K[hi]  # the empirical branch: the same a as axial_induction()
        if m.any():
            a = empirical_induction(k[m], q["F"][m], hi)
            with np.errstate(divide="ignore", invalid="ignore"):
                inv[m] = 1.0 / (1.0 - a)
    swirl = c * (1.0 - kp) / lam
    out = s * inv - swirl
    brake = phi <= 0
    if brake.any():
        out = np.where(brake, s * (1.0 - k) - swirl, out)
    return out


def element_state(a: np.ndarray, a_prime: np.ndarray, p: ElementProblem) -> dict[str, np.ndarray]:
    """Swift's Table 2 columns from the induction factors, as the workbook computes them.

    phi = atan2(V(1-a), omega r (1+a')) (5.3, 7.1.a); F from phi; alpha = phi - theta
    (5.5); CL, CD; C_N, C_in-plane (5.6, 5.7); V_rel = V(1-a)/sin phi (5.4, evaluated as
    the hypotenuse so that it stays finite at a = 1); a_new (5.8 with section 7);
    error = a - a_new (5.9); thrust and torque per unit span,
    B (1/2) rho V_rel^2 c C_N and B (1/2) rho V_rel^2 c C_in-plane r (5.10, 5.11)
    without rho and dr (the caller applies them).
    """
    V, w, r = p.wind_speed, p.omega, p.r
    ax = V * (1.0 - a)
    tg = w * r * (1.0 + a_prime)
    phi = np.arctan2(ax, tg)
    q = _aero(phi, p)
    del q["sin"], q["cos"]
    a_new = axial_induction(q["k"], q["F"], phi, p.switches.high_induction)
    ap_new = tangential_induction(q["kp"]) if p.switches.tangential_induction else np.zeros_like(a)
    v_rel = np.hypot(ax, tg)
    return dict(a=a, a_prime=a_prime, a_new=a_new, a_prime_new=ap_new, error=a - a_new,
                error_prime=a_prime - ap_new, phi=phi, v_rel=v_rel, **q)


# --------------------------------------------------------------------------- solvers


@dataclass(frozen=True, eq=False)
class ElementSolution:
    """Per-element solution: Table 2 state, convergence flag, iterations, residual."""

    state: dict[str, np.ndarray]
    converged: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray
    method: str
    history: np.ndarray | None = None  # fixed point: (steps + 1, 2, N) of (a, a')


def solve_bracket(p: ElementProblem, maxiter: int = 200, xatol: float = 1e-13, *,
                  full_state: bool = True) -> ElementSolution:
    """Solve every element with Ning's residual and a bracketing root finder.

    Brackets are tried in Ning's order: (0, pi/2] (and, where its ends have the same
    sign, the largest-phi sign change found by a scan inside it), then the
    propeller-brake region [-pi/4, 0), then (pi/2, pi). Elements with no sign change in any of them are not
    converged: they get the phi of least |residual| on a scan and are flagged.
    """
    n = p.size
    lo = np.full(n, np.nan)
    hi = np.full(n, np.nan)
    r_lo = np.full(n, np.nan)
    r_hi = np.full(n, np.nan)
    found = np.zeros(n, dtype=bool)

    def try_bracket(b_lo: float, b_hi: float) -> None:
        todo = ~found
        if not todo.any():
            return
        sub = p.take(todo)
        f_lo = residual(np.full(sub.size, b_lo), sub)
        f_hi = residual(np.full(sub.size, b_hi), sub)
        ok = np.isfinite(f_lo) & np.isfinite(f_hi) & (np.sign(f_lo) * np.sign(f_hi) <= 0)
        idx = np.flatnonzero(todo)[ok]
        lo[idx], hi[idx] = b_lo, b_hi
        r_lo[idx], r_hi[idx] = f_lo[ok], f_hi[ok]
        found[idx] = True

    try_bracket(PHI_EPS, np.pi / 2)
    _narrow_windmill(p, found, lo, hi, r_lo, r_hi)
    _scan_windmill(p, found, lo, hi, r_lo, r_hi)
    try_bracket(-np.pi / 4, -PHI_EPS)
    try_bracket(np.pi / 2, np.pi - PHI_EPS)

    phi = np.zeros(n)
    res = np.full(n, np.inf)
    converged = np.zeros(n, dtype=bool)
    iterations = np.zeros(n, dtype=int)
    if found.any():
        idx = np.flatnonzero(found)
        def f(x: np.ndarray, sel: np.ndarray) -> np.ndarray:
            return residual(x, p.take(idx[sel], residual_only=True))

        x, ok, nit, fx = chandrupatla(f, lo[idx], hi[idx], r_lo[idx], r_hi[idx], xatol=xatol,
                                      maxiter=maxiter)
        phi[idx] = x
        res[idx] = fx
        converged[idx] = ok
        iterations[idx] = nit
    missing = ~found | ~converged
    if missing.any():
        sub = p.take(missing)
        grid = np.linspace(-np.pi / 4, np.pi - PHI_EPS, 721)
        grid = grid[np.abs(grid) > PHI_EPS]
        best = np.full(sub.size, np.pi / 4)
        best_val = np.full(sub.size, np.inf)
        for g in grid:  # a loop over scan angles, vectorized across elements
            val = np.abs(residual(np.full(sub.size, g), sub))
            better = np.isfinite(val) & (val < best_val)
            best[better], best_val[better] = g, val[better]
        phi[missing] = best
        res[missing] = best_val
    q = _aero(phi, p)
    a = axial_induction(q["k"], q["F"], phi, p.switches.high_induction)
    ap = tangential_induction(q["kp"]) if p.switches.tangential_induction else np.zeros(n)
    if full_state:
        state = element_state(a, ap, p)
    else:  # loads at the root itself (sweeps): skips re-evaluating Swift's chain from (a, a')
        v_rel = np.hypot(p.wind_speed * (1.0 - a), p.omega * p.r * (1.0 + ap))
        state = dict(a=a, a_prime=ap, phi=phi, v_rel=v_rel, cn=q["cn"], ct=q["ct"])
    finite = np.all([np.isfinite(v) for v in state.values()], axis=0)
    return ElementSolution(state, converged & finite, iterations, res, "bracket")


def chandrupatla(f, lo: np.ndarray, hi: np.ndarray, f_lo: np.ndarray | None = None,
                 f_hi: np.ndarray | None = None, *, xatol: float = 1e-13, fatol: float = 1e-14,
                 maxiter: int = 200) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Vectorized bracketing root finder (Chandrupatla 1997, Adv. Eng. Softw. 28, 145).

    ``f(x, sel)`` evaluates the function at ``x`` for the elements ``sel`` (indices into
    ``lo``); ``f(lo)`` and ``f(hi)`` (given, or computed here) must differ in sign.
    A first step by linear interpolation, then inverse quadratic interpolation where it
    is safe, bisection otherwise. Converged elements leave the active set, so each
    iteration evaluates only the elements still open. Returns (root, converged,
    iterations, f(root)); the root is the bracket end of least |f| once the bracket is
    narrower than 2 tol or |f| <= ``fatol``.
    """
    n = lo.size
    all_idx = np.arange(n)
    f_lo = f(lo, all_idx) if f_lo is None else f_lo
    f_hi = f(hi, all_idx) if f_hi is None else f_hi
    root = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    f_root = np.where(np.abs(f_lo) <= np.abs(f_hi), f_lo, f_hi)
    done = np.zeros(n, dtype=bool)
    nit = np.zeros(n, dtype=int)
    exact = (f_lo == 0) | (f_hi == 0)
    done |= exact
    act = np.flatnonzero(~done)
    x1, f1 = hi[act], f_hi[act]
    x2, f2 = lo[act], f_lo[act]
    x3, f3 = x2.copy(), f2.copy()
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(f1 / (f1 - f2), 0.05, 0.95)  # first step: linear interpolation
    t = np.where(np.isfinite(t), t, 0.5)
    # termination width: xatol plus the rounding of phi itself (|phi| <= pi)
    tol = xatol + 4.0 * np.finfo(float).eps * np.pi
    for it in range(1, maxiter + 1):
        if act.size == 0:
            break
        xt = x1 + t * (x2 - x1)
        ft = f(xt, act)
        same = (ft > 0) == (f1 > 0)
        x3 = np.where(same, x1, x2)
        f3 = np.where(same, f1, f2)
        x2 = np.where(same, x2, x1)
        f2 = np.where(same, f2, f1)
        x1, f1 = xt, ft
        a1, a2 = np.abs(f1), np.abs(f2)
        best1 = a1 < a2
        am = np.where(best1, a1, a2)
        with np.errstate(divide="ignore", invalid="ignore"):
            tl = tol / np.abs(x2 - x1)
            stop = (tl > 0.5) | (am <= fatol) | ~np.isfinite(am)
            xi = (x1 - x2) / (x3 - x2)
            ph = (f1 - f2) / (f3 - f2)
            iqi = (ph * ph < xi) & ((1.0 - ph) ** 2 < 1.0 - xi)
            d21, d31, d23 = f2 - f1, f3 - f1, f2 - f3
            t_iqi = f1 * (f3 / (d21 * d23) - (x3 - x1) / (x2 - x1) * f2 / (d31 * d23))
        t = np.clip(np.where(iqi, t_iqi, 0.5), tl, 1.0 - tl)
        if stop.any():
            finished = act[stop]
            st1 = best1[stop]
            root[finished] = np.where(st1, x1[stop], x2[stop])
            f_root[finished] = np.where(st1, f1[stop], f2[stop])
            done[finished] = np.isfinite(am[stop])
            nit[finished] = it
            keep = ~stop
            act = act[keep]
            x1, f1, x2, f2, x3, f3, t = (v[keep] for v in (x1, f1, x2, f2, x3, f3, t))
    nit[act] = maxiter
    return root, done, nit, f_root


def _narrow_windmill(p: ElementProblem, found: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                     r_lo: np.ndarray, r_hi: np.ndarray) -> None:
    """Halve the windmill brackets at phi0 = atan((1 - 1/3)/lambda_r), near most roots.

    One residual evaluation that saves several root-finder iterations; the bracket
    stays a bracket (the half with the sign change is kept).
    """
    idx = np.flatnonzero(found)
    if idx.size == 0:
        return
    sub = p.take(idx)
    phi0 = np.clip(np.arctan2(2.0 / 3.0, sub.local_tsr), lo[idx] + 1e-9, hi[idx] - 1e-9)
    r0 = residual(phi0, sub)
    ok = np.isfinite(r0)
    left = ok & (np.sign(r0) != np.sign(r_lo[idx]))  # root in [lo, phi0]
    right = ok & ~left
    hi[idx[left]], r_hi[idx[left]] = phi0[left], r0[left]
    lo[idx[right]], r_lo[idx[right]] = phi0[right], r0[right]


def _scan_windmill(p: ElementProblem, found: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                   r_lo: np.ndarray, r_hi: np.ndarray, points: int = 48) -> None:
    """Where the ends of (0, pi/2] have the same sign, look inside for a pair of roots.

    Both ends positive happens on lightly twisted, cambered sections without a
    high-induction correction: the residual dips below zero between two roots. The
    root at the larger phi (smaller a, the branch Swift's iteration converges to) is
    bracketed. Updates ``found``, ``lo``, ``hi`` and the residuals there in place.
    """
    todo = ~found
    if not todo.any():
        return
    sub = p.take(todo)
    grid = np.linspace(PHI_EPS, np.pi / 2, points)
    vals = np.array([residual(np.full(sub.size, g), sub) for g in grid])  # (points, m)
    change = (np.sign(vals[:-1]) * np.sign(vals[1:]) <= 0) & np.isfinite(vals[:-1]) & \
        np.isfinite(vals[1:])
    has = change.any(axis=0)
    if not has.any():
        return
    last = points - 2 - np.argmax(change[::-1], axis=0)  # the largest-phi sign change
    idx = np.flatnonzero(todo)[has]
    cols = np.flatnonzero(has)
    lo[idx] = grid[last[has]]
    hi[idx] = grid[last[has] + 1]
    r_lo[idx] = vals[last[has], cols]
    r_hi[idx] = vals[last[has] + 1, cols]
    found[idx] = True


def solve_fixed_point(p: ElementProblem, initial_a: float = 0.333, relaxation: float = 1.0,
                      max_iterations: int = 500, tolerance: float = 1e-10,
                      freeze: bool = True, keep_history: bool = False) -> ElementSolution:
    """Swift's iteration: a <- a + w (a_new(a) - a), likewise a', from a = ``initial_a``.

    An element has converged when |a - a_new| and |a' - a'_new| are below
    ``tolerance``; with ``freeze`` it then stops changing. ``keep_history`` records
    (a, a') before every step, as the workbook's unrolled iteration lays it out
    (use ``freeze=False`` for that: every element takes every step).
    """
    n = p.size
    a = np.full(n, float(initial_a))
    ap = np.zeros(n)
    active = np.ones(n, dtype=bool)
    iterations = np.zeros(n, dtype=int)
    history = [np.stack([a, ap])] if keep_history else None
    for _ in range(max_iterations):
        s = element_state(a, ap, p)
        err = np.maximum(np.abs(s["error"]), np.abs(s["error_prime"]))
        done = err < tolerance
        if freeze:
            active &= ~done
            if not active.any():
                break
        step = active if freeze else np.ones(n, dtype=bool)
        a = np.where(step, a + relaxation * (s["a_new"] - a), a)
        ap = np.where(step, ap + relaxation * (s["a_prime_new"] - ap), ap)
        iterations += step
        if keep_history:
            history.append(np.stack([a, ap]))
    state = element_state(a, ap, p)
    err = np.maximum(np.abs(state["error"]), np.abs(state["error_prime"]))
    converged = np.isfinite(err) & (err < tolerance)
    resid = residual(state["phi"], p)
    return ElementSolution(state, converged, iterations, resid, "fixed-point",
                           np.stack(history) if keep_history else None)
