"""The element chain on forward-mode numbers: Ning's residual and the loads per span at the
roots, and their partials along the element inputs (docs/theory.md section 10, eqs 10.1-10.2,
10.8-10.13).

:func:`element_chain` evaluates the equations of :mod:`.element` (the ones the solver's
kernel evaluates) on :class:`~bem_sheet.numerics.dual.Dual` numbers (first order) or
:class:`~bem_sheet.numerics.jet.Jet` numbers (second order) seeded in the element inputs
(:class:`ElementSeeds`); Glauert's cubic and the yawed momentum balance, solved by
iterations, are differentiated at convergence by the one implicit-function step
(numerics.implicit, eqs 10.8-10.9) inside their own functions (element.glauert_induction,
corrections.effective_k). :func:`fast_partials` gives the
same partials from the closed form of :mod:`.fastchain` where a case qualifies.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.case import Case
from ..numerics.dual import Dual, where
from . import fastchain, stall_delay
from .corrections import effective_k
from .element import (
    HIGH_INDUCTION,
    brake_induction,
    dynamic_load,
    force_coefficients,
    hub_loss_exponent,
    inflow_angle,
    inplane_load_parameter,
    load_parameter,
    local_solidity,
    momentum_induction,
    ning_residual,
    prandtl_factor,
    relative_velocity,
    residual_inverse,
    tangential_induction,
    tip_loss_exponent,
)
from .gradient_polar import NODE_TOL_DEG, aspect_ratio_terms, polar_duals
from .kernel import ElementProblem
from .skew import correct_solution, inflow_skew, pitt_peters_induction


@dataclass(frozen=True, eq=False)
class ElementSeeds:
    """The element inputs seeded (eq. 10.2), in seed order (``names``; seed 0 is phi).

    V_x and V_y enter the residual only through lambda_r = V_y / V_x and the loads as V_x^2
    times a function of lambda_r (eq. 10.11). ``compact``: r and c enter the residual only
    through sigma' and F, and the loads also as the factor c (no Pitt-Peters r/R, no
    stall-delay c/r): seeds phi, sigma', theta, lambda_r, F (eq. 10.13); otherwise phi, r,
    c, theta, lambda_r, R, R_hub. Then the skew inputs and aspect ratio where a case has them.
    """

    names: tuple[str, ...]
    compact: bool
    use_t2: bool
    pitt: dict[str, float] | None
    stall_delay: str
    ar_terms: dict[str, Any] | None
    npsi_layout: np.ndarray | None
    """The radial wind's azimuth factor (eq. 9.12) per (sector, station) element, or None."""

    @property
    def index(self) -> dict[str, int]:
        return {nm: i for i, nm in enumerate(self.names)}


def element_seeds(case: Case, npsi_layout: np.ndarray | None = None) -> ElementSeeds:
    """The seeds of :class:`ElementSeeds` for ``case`` (``npsi_layout`` the azimuth factor
    per (sector, station) element, needed with the Pitt-Peters correction)."""
    m = case.model
    pitt = None
    if m.skew_correction == "pitt-peters":
        pitt = {"chi0": inflow_skew(case.operating.yaw_deg, case.rotor.tilt_deg)}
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
    ar_terms = aspect_ratio_terms(case)
    if ar_terms is not None:
        prims.append("AR")
    if pitt is not None:
        prims += ["chi0", "npsi"] if pitt["chi0"] > 0 else ["npsi"]
    return ElementSeeds(tuple(prims), compact, use_t2, pitt, m.stall_delay, ar_terms,
                        npsi_layout if pitt is not None else None)


def dual_partials(seeds: ElementSeeds, problem: ElementProblem, phi_root: np.ndarray,
                  npts: int, rho: float, flags: dict[str, bool]) -> tuple:
    """The element chain's values and partials on duals (:func:`element_chain`) at the
    roots ``phi_root`` (rad) of ``npts`` operating points: (R_d, T_n, T_d, Q_n, Q_d, F's
    partials in r, R, R_hub where compact, else None)."""
    pix, P = seeds.index, len(seeds.names)
    N = problem.size
    x: dict[str, Any] = {
        "theta": Dual.seed(problem.twist_deg + problem.pitch_deg, pix["theta"], P),
        "lam": Dual.seed(problem.local_tsr, pix["lam"], P), "vx": problem.vx}
    for nm, val in (("r", problem.r), ("chord", problem.chord),
                    ("tip", np.full(N, problem.tip_radius)),
                    ("hub", np.full(N, problem.hub_radius))):
        x[nm] = Dual.seed(val, pix[nm], P) if nm in pix else val
    if seeds.compact:
        x["sigma"] = Dual.seed(problem.solidity, pix["sigma"], P)
        x["compact"] = pix
    if seeds.use_t2:
        x["t2"] = Dual.seed(problem.constants["skew_tan2"], pix["t2"], P)
    pitt = seeds.pitt
    if pitt is not None:
        x["npsi"] = Dual.seed(np.tile(seeds.npsi_layout, npts), pix["npsi"], P)
        if pitt["chi0"] > 0:
            x["chi0"] = Dual.seed(np.full(N, pitt["chi0"]), pix["chi0"], P)
    if seeds.stall_delay != "none":  # eqs 9.1-9.8 through stall_delay's own functions
        for nm, val in (("omega", problem.omega), ("wind", problem.wind_speed)):
            x[nm] = Dual.seed(val, pix[nm], P) if nm in pix else val
        x["sd"] = stall_delay_inputs(seeds.stall_delay, problem, x)
    if seeds.ar_terms is not None:
        x["ar"] = (seeds.ar_terms, pix["AR"])
    phi = Dual.seed(phi_root, 0, P)
    R, Tn, Qn = element_chain(phi, x, problem, rho, pitt, flags)
    return R.d, Tn.v, Tn.d, Qn.v, Qn.d, x.get("dF")


def _quantities(phi: Dual, x: dict[str, Any], p: ElementProblem, flags: dict[str, bool],
                need_k: bool = True) -> dict[str, Any]:
    """kernel.element_quantities on forward-mode numbers: F, C_N, C_in-plane, k, k' at phi
    (the equations of :mod:`.element`, eqs 5.5-5.7, 7.2, section 3)."""
    sw = p.switches
    B = p.blades
    s, c = np.sin(phi), np.cos(phi)
    r, chord = x["r"], x["chord"]
    F = None
    if need_k and "compact" in x:  # F and sigma' their own seeds (eq. 10.13)
        F_v, dF = _loss_factor(phi.v, r, p)
        F = Dual(F_v, np.stack([dF[0], np.ones_like(F_v)]), (0, x["compact"]["F"]), phi.seeds)
        x["dF"] = dF[1:]  # dF/dr, dF/dR, dF/dR_hub
    elif need_k:
        F = _prandtl(s, r, x["tip"], x["hub"], p)
    alpha = np.degrees(phi) - x["theta"]
    cl, cd = polar_duals(p.airfoils, alpha, p.airfoil_index, flags, x.get("ar"))
    if "sd" in x:  # rotational augmentation (theory.md eqs 9.1-9.4), stall_delay.apply
        cl, cd = stall_delay.apply(cl, cd, alpha, x["sd"])
    cn, c_inplane = force_coefficients(cl, cd, phi, s, c)
    out = {"s": s, "c": c, "F": F, "cn": cn, "c_inplane": c_inplane}
    if need_k:
        sigma = x["sigma"] if "sigma" in x else local_solidity(B, chord, r)
        k = load_parameter(sigma, cn, F, s)
        if "t2" in x:
            k = effective_k(k, x["t2"])  # eqs 9.13-9.14 on duals or jets
        out["k"] = k
        out["kp"] = (inplane_load_parameter(sigma, c_inplane, F, s, c) if sw.tangential_induction
                     else 0.0 * phi)
    return out


def _prandtl(s: Any, r: Any, tip: Any, hub: Any, p: ElementProblem) -> Any:
    """F = F_tip F_hub (eq. 7.2) at sin phi = ``s`` as the switches of ``p`` ask, on
    forward-mode numbers or arrays (element.prandtl_factor of the element's exponents)."""
    sw, B = p.switches, p.blades
    F = None
    if sw.tip_loss:
        F = prandtl_factor(tip_loss_exponent(B, r, tip, s))
    if sw.hub_loss and p.hub_radius > 0:
        F_hub = prandtl_factor(hub_loss_exponent(B, r, hub, s))
        F = F_hub if F is None else F * F_hub
    return 1.0 + 0.0 * s if F is None else F


def stall_delay_inputs(model: str, problem: ElementProblem, x: dict[str, Any]) -> dict[str, Any]:
    """The constants of stall_delay.apply for the elements, with f_L and g_D (eqs 9.5-9.8)
    evaluated on the element inputs ``x`` (duals or jets where seeded: chord, r, tip radius,
    omega, wind speed, theta)."""
    const = stall_delay.element_constants(
        model, problem.airfoils, problem.airfoil_index, problem.chord, problem.r,
        problem.tip_radius, problem.wind_speed, problem.omega, x["theta"].v)
    const["sd_fl"], const["sd_gd"] = stall_delay.factors(
        model, x["chord"] / x["r"], x["r"] / x["tip"],
        stall_delay.du_selig_speed_ratio(x["omega"], x["tip"], x["wind"]), x["theta"])
    return const


def _loss_factor(phi: np.ndarray, r: np.ndarray, p: ElementProblem
                 ) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """F = F_tip F_hub (eq. 7.2; element.prandtl_factor of the element's exponents) and its
    partials in phi, r, R and R_hub, by forward-mode numbers through the same definitions
    (zero where an exponent is capped at 50, F = 1 to the last bit there)."""
    n = phi.size
    seeds = [Dual.seed(v, i, 4) for i, v in enumerate(
        (phi, r, np.full(n, p.tip_radius), np.full(n, p.hub_radius)))]
    F = _prandtl(np.sin(seeds[0]), *seeds[1:], p)
    d = F.d
    return F.v, (d[0], d[1], d[2], d[3])


def _inverse_and_induction(k: Dual, F: Dual, phi: Dual, hi: str, flags: dict[str, bool]
                           ) -> tuple[Dual, Dual]:
    """(I, a) on forward-mode numbers: a(k) on the branch each element is on (section 3:
    momentum theory, the high-induction branch ``hi`` past its branch point, the brake's
    for phi < 0) and I of Ning's residual (1 + k, 1/(1 - a) on a branch, 1 - k for
    phi <= 0; eq. 10.18)."""
    inv, on_branch, a_branch = residual_inverse(k, F, phi, hi)
    a = momentum_induction(k)
    if hi != "none":
        flags["branch"] |= bool(np.any(k.v == HIGH_INDUCTION[hi].branch_k))
        if a_branch is not None:
            a[on_branch] = a_branch
    if np.any(phi.v <= 0):  # the brake's branch (its I is residual_inverse's)
        a = where(phi.v < 0, brake_induction(k), a)
    return inv, a


def element_chain(phi: Dual, x: dict[str, Any], p: ElementProblem, rho: float, pitt: dict | None,
           flags: dict[str, bool]) -> tuple[Dual, Dual, Dual]:
    """Ning's residual and the loads per span before projection, q C_N and q C_in-plane
    (q = B rho V_rel^2 c / 2), at phi (eqs 5.6-5.11, 7.1, Ning 2014), on forward-mode
    numbers through the equations of :mod:`.element`."""
    sw = p.switches
    q = _quantities(phi, x, p, flags)
    k, kp, s, c = q["k"], q["kp"], q["s"], q["c"]
    inv, a = _inverse_and_induction(k, q["F"], phi, sw.high_induction, flags)
    lam = x["lam"]
    R = ning_residual(s, c, inv, kp, lam)
    ap = tangential_induction(kp) if sw.tangential_induction else 0.0 * phi
    cn, c_inplane = q["cn"], q["c_inplane"]
    if pitt is not None:  # eqs 9.9-9.11, then Swift's chain from (a_skew, a')
        chi0 = 0.0 if pitt["chi0"] == 0.0 else x["chi0"]
        a = pitt_peters_induction(a, x["r"] / x["tip"], None, chi0, radial_wind=x["npsi"])
        q2 = _quantities(inflow_angle(1.0, lam, a, ap), x, p, flags, need_k=False)
        cn, c_inplane = q2["cn"], q2["c_inplane"]
    v_rel = x["vx"] * relative_velocity(1.0, lam, a, ap)  # V_x held: eq. 10.11
    qd = dynamic_load(v_rel, x["chord"], p.blades, rho)
    return R, qd * cn, qd * c_inplane




def solve_roots(case: Case, problem: ElementProblem, n_el: int):
    """The solver point_loads runs (rotor.run_solver), and the root phi before any skew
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


def fast_partials(p: ElementProblem, phi: np.ndarray, rho: float, flags: dict[str, bool]
                   ) -> tuple | None:
    """The compact chain's values and partials in closed form (:mod:`.fastchain`), as
    :func:`element_chain` gives them on duals with the seeds phi, sigma', theta, lambda_r, F:
    (R_d, T_n, T_d, Q_n, Q_d, F's partials in r, R, R_hub); None where the dual evaluation
    is needed (an edge of Buhl's branch)."""
    s, c, F, F_phi, dF = fastchain.loss_factor(phi, p)
    alpha = np.degrees(phi) - (p.twist_deg + p.pitch_deg)
    polar = fastchain.keyed_polar(p.airfoils, alpha, p, flags, NODE_TOL_DEG)
    if polar is None:  # a nominal airfoil or a clamped table: polar_duals on one seed, alpha
        cl_d, cd_d = polar_duals(p.airfoils, Dual.seed(alpha, 0, 1), p.airfoil_index, flags)
        polar = (cl_d.v, cd_d.v, cl_d.dense_derivatives()[0], cd_d.dense_derivatives()[0])
    got = fastchain.chain(phi, s, c, p.solidity, p.local_tsr, p.vx, p.chord, F, F_phi,
                           *polar, p.blades, rho, p.switches.high_induction,
                           p.switches.tangential_induction, flags)
    return None if got is None else (*got, dF)



#: The element inputs :func:`element_partials` differentiates along, in seed order.
PARTIAL_SEEDS = ("phi", "theta", "chord")


def element_partials(problem: ElementProblem, phi: np.ndarray, rho: float,
                     ar_terms: dict[str, Any] | None = None
                     ) -> dict[str, dict[str, np.ndarray]]:
    """The element quantities at the inflow angles ``phi`` (rad) and their partials in phi
    (per rad), theta = twist + pitch (per deg) and the chord (per m), by forward-mode
    numbers through the equations of :mod:`.element` (eqs 10.14-10.22: what the Jacobian
    sheet writes out cell by cell, and its cached values).

    Parameters
    ----------
    problem : ElementProblem
        The elements (kernel.ElementProblem, hawt.problem.build_problem).
    phi : ndarray
        Inflow angle of each element (rad).
    rho : float
        Air density (kg/m^3).
    ar_terms : dict, optional
        gradient_polar.aspect_ratio_terms of the case, where the Viterna extension takes the
        blade's own aspect ratio AR: then the partials along AR (per unit AR, at fixed phi,
        theta and chord: eq. 10.22) too, under ``"AR"``.

    Returns
    -------
    dict
        ``{name: {"value": ..., "phi": ..., "theta": ..., "chord": ...[, "AR": ...]}}`` for
        ``F`` (-), ``cn``, ``c_inplane`` (-), ``k``, ``kp`` (-), ``a`` (-), ``inv`` (I of
        Ning's residual, eq. 10.18), ``R`` (Ning's residual, -), ``qf`` (q' of
        element.torque_load_factor, N), ``torque`` (Q' = q' C_in-plane,
        element.torque_of_load_factor, N m/m: eq. 10.20) and ``thrust`` (q' C_N / r, N/m),
        each an array over the elements of ``problem``. The loads take V_rel = V_y /
        (cos phi (1 - k')) (eq. 10.20; V_y = lambda_r V_x), equal to eq. 5.4's V_x (1 - a) /
        sin phi where Ning's residual is zero; their partials are those at fixed V_y.
    """
    from .element import torque_load_factor, torque_of_load_factor

    seeds = PARTIAL_SEEDS + (("AR",) if ar_terms is not None else ())
    K = len(seeds)
    N = problem.size
    flags = {"node": False, "clamped": False, "branch": False, "unconverged": False}
    x: dict[str, Any] = {
        "theta": Dual.seed(problem.twist_deg + problem.pitch_deg, 1, K),
        "chord": Dual.seed(problem.chord, 2, K), "r": problem.r,
        "tip": np.full(N, problem.tip_radius), "hub": np.full(N, problem.hub_radius),
        "lam": problem.local_tsr, "vx": problem.vx}
    if ar_terms is not None:
        x["ar"] = (ar_terms, 3)
    if "skew_tan2" in problem.constants:
        x["t2"] = Dual.const(problem.constants["skew_tan2"], K)
    if problem.switches.stall_delay != "none":
        x["omega"], x["wind"] = problem.omega, problem.wind_speed
        x["sd"] = stall_delay_inputs(problem.switches.stall_delay, problem, x)
    phi_d = Dual.seed(np.asarray(phi, float), 0, K)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        q = _quantities(phi_d, x, problem, flags)
        inv, a = _inverse_and_induction(q["k"], q["F"], phi_d, problem.switches.high_induction, flags)
        R = ning_residual(q["s"], q["c"], inv, q["kp"], x["lam"])
        r = problem.r
        # Omega r of eq. 10.20 is V_y (omega r on a flat rotor)
        qf = torque_load_factor(problem.blades, rho, x["chord"], r, problem.vy / r, q["c"], q["kp"])
        out = {"F": q["F"], "cn": q["cn"], "c_inplane": q["c_inplane"], "k": q["k"], "kp": q["kp"],
               "a": a, "inv": inv, "R": R, "qf": qf, "thrust": qf * q["cn"] / r,
               "torque": torque_of_load_factor(qf, q["c_inplane"])}
    result = {}
    for name, d in out.items():
        d = d if isinstance(d, Dual) else Dual.const(np.broadcast_to(d, (N,)), K)
        dense = d.d
        result[name] = {"value": np.asarray(d.v), **{s: dense[i] for i, s in enumerate(seeds)}}
    return result
