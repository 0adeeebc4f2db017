"""Exact second derivatives of the rotor power in pitch (docs/theory.md section 10.2).

At a maximum of power over pitch (regions 1.5 and 2.5 of a power curve, eq. O12) the pitch
moves with the blade as d theta_p / dx = -P_{theta x} / P_{theta theta}. These second
derivatives are exact here: at each converged element the tangent of its solution
t_theta = (d phi / d theta, 1) (eq. 10.1) comes from the one implicit-function step
(:func:`bem_sheet.numerics.implicit.implicit_solution`); along it a jet
(:mod:`bem_sheet.numerics.jet`) carries the element's residual R and torque load Q through
the kernel's own equations, giving the mixed second partials D^2 f [t_theta, e_k] for every
inner input k (phi, theta, chord, and the blade's Viterna aspect ratio where the polars
depend on it). The second-order implicit function theorem
(:func:`bem_sheet.numerics.implicit.second_order_step`, one jet evaluation where
implicit_solution on jets takes three) then gives, with lambda = -Q_phi / R_phi and
L = Q + lambda R,

    d^2 Q / d theta dx_k = D^2 L [t_theta, t_k],   t_k = e_k + (d phi / dx_k) e_phi     (10.25)

(x_k = theta itself for d^2 Q / d theta^2), and the rotor power sums them with the
integration weights, P = Omega sum_e w_e z_e Q_e (eqs 10.4-10.5): a station's twist moves
its elements' theta like the pitch, its chord its elements' chord (and the aspect ratio).
No finite differences: the result is the derivative of the converged solution.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..model.case import Case
from ..numerics.dual import Dual
from ..numerics.implicit import implicit_solution, second_order_step
from ..numerics.jet import Jet
from ..numerics.jet import seed as jet_seed
from . import element_chain
from .gradient_geometry import cached_geometry
from .gradient_polar import aspect_ratio_terms
from .gradients import BLOCK_ELEMENTS, kink_notes, operating_arrays
from .problem import build_problem
from .skew import inflow_skew


@dataclass(frozen=True, eq=False)
class PitchSecondDerivatives:
    """At n operating points (wind speed, omega, pitch), per unit of each name:

    ``power_pitch`` dP/dpitch (W/deg), ``power_pitch_pitch`` d2P/dpitch2 (W/deg^2),
    ``power_pitch_chord`` d2P/dpitch d chord_j (W/(deg m), (n, stations)),
    ``power_pitch_twist`` d2P/dpitch d twist_j (W/deg^2, (n, stations)); ``converged`` (n,)
    every element of the point converged (elements that did not are left out), ``notes``
    as :class:`bem_sheet.hawt.gradients.PointGradients` gives them."""

    power_pitch: np.ndarray
    power_pitch_pitch: np.ndarray
    power_pitch_chord: np.ndarray
    power_pitch_twist: np.ndarray
    converged: np.ndarray
    notes: list[str] = field(default_factory=list)


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s")
def pitch_second_derivatives(case: Case, wind_speed_m_s: np.ndarray, omega_rad_s: np.ndarray,
                             pitch_deg: np.ndarray) -> PitchSecondDerivatives:
    """d P/d pitch, d2P/d pitch2 and d2P/d pitch d(chord_j, twist_j) at n operating points
    (wind speed m/s, omega rad/s, pitch deg: equal-length 1-D arrays), eq. 10.25, with the
    rotor speed and wind speed held; the elements solved as
    :func:`bem_sheet.hawt.gradients.point_gradients` solves them."""
    wind_speed, omega, pitch_deg = operating_arrays(wind_speed_m_s, omega_rad_s, pitch_deg,
                                                    "pitch_second_derivatives")
    m = case.model
    n_op, n_st, n_sec = wind_speed.size, case.blade.sections, case.sectors
    n_el = n_st * n_sec
    cached = cached_geometry(case)
    geo, notes = cached[0], list(cached[2])
    wq = np.broadcast_to((geo["w"] * geo["z"]).v, (n_sec, n_st)).reshape(-1)  # (E,)
    rho = case.operating.air_density_kg_m3
    pitt = None
    if m.skew_correction == "pitt-peters":
        pitt = {"chi0": inflow_skew(case.operating.yaw_deg, case.rotor.tilt_deg)}
    use_t2 = m.skew_momentum and inflow_skew(case.operating.yaw_deg, case.rotor.tilt_deg) > 0
    ar_terms = aspect_ratio_terms(case)
    K = 4 if ar_terms is not None else 3  # inner seeds: phi, theta, chord (, AR)
    flags = {"node": False, "clamped": False, "branch": False, "unconverged": False}

    P_t = np.zeros(n_op)
    P_tt = np.zeros(n_op)
    P_tc = np.zeros((n_op, n_st))
    P_tw = np.zeros((n_op, n_st))
    conv = np.ones(n_op, dtype=bool)
    per = max(1, BLOCK_ELEMENTS // n_el)

    def inputs(problem: Any, theta: Any, chord: Any, npts: int) -> dict[str, Any]:
        N = problem.size
        seeded = isinstance(theta, Dual)  # the K seeds (else the plain arrays)
        x: dict[str, Any] = {"theta": theta, "lam": problem.local_tsr, "vx": problem.vx,
                             "r": problem.r, "chord": chord,
                             "tip": np.full(N, problem.tip_radius),
                             "hub": np.full(N, problem.hub_radius)}
        if use_t2:
            t2 = problem.constants["skew_tan2"]
            x["t2"] = Dual.const(t2, K) if seeded else t2
        if pitt is not None:
            x["npsi"] = np.tile(np.broadcast_to(geo["npsi"].v, (n_sec, n_st)).ravel(), npts)
            if pitt["chi0"] > 0:
                x["chi0"] = np.full(N, pitt["chi0"])
        if m.stall_delay != "none":  # as point_gradients: eqs 9.1-9.8
            x["omega"], x["wind"] = problem.omega, problem.wind_speed
            th = theta if seeded else Dual.const(theta, 1)  # (it reads theta's value)
            x["sd"] = element_chain.stall_delay_inputs(m.stall_delay, problem, {**x, "theta": th})
        if ar_terms is not None and seeded:
            x["ar"] = (ar_terms, 3)
        return x

    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for b0 in range(0, n_op, per):
            sl = slice(b0, min(b0 + per, n_op))
            npts = sl.stop - sl.start
            problem = build_problem(case, wind_speed[sl], omega[sl], pitch_deg[sl])
            sol, phi_root = element_chain.solve_roots(case, problem, n_el)

            def residual(phi: np.ndarray, theta: Any, chord: Any, problem: Any = problem,
                         npts: int = npts) -> tuple[Any, Any]:
                # Ning's residual at the root: on the inputs' duals (R_x dx), or on the
                # arrays with phi's own seed (R, R_phi), as numerics.implicit asks
                x = inputs(problem, theta, chord, npts)
                if isinstance(theta, Dual):
                    return element_chain.element_chain(Dual.const(phi, K), x, problem, rho,
                                                       pitt, flags)[0], None
                R = element_chain.element_chain(Dual.seed(phi, 0, 1), x, problem, rho, pitt,
                                                flags)[0]
                return R.v, R.d[0]

            theta0 = problem.twist_deg + problem.pitch_deg
            # first order: the tangent d phi / d theta of each element's root (eq. 10.1)
            phi1 = implicit_solution(lambda *_, r=phi_root: r, residual, Dual.seed(theta0, 1, K),
                                     problem.chord)
            phi_t = phi1.d[1]
            # second order along t_theta (eqs 10.24-10.25), the step of numerics.implicit
            phi = jet_seed(phi_root, 0, K, outer=np.where(np.isfinite(phi_t), phi_t, 0.0))
            theta = jet_seed(theta0, 1, K, outer=1.0)
            x2 = inputs(problem, theta, Dual.seed(problem.chord, 2, K), npts)
            R, _, Q = element_chain.element_chain(phi, x2, problem, rho, pitt, flags)
            if not isinstance(Q, Jet) or not isinstance(R, Jet):
                raise TypeError("the element chain lost its jet")  # an internal error
            dq, H = second_order_step(R, Q)  # dQ/d theta, d^2 Q / d theta d(inner seed k)
            H_tt, H_tc = H[1], H[2]
            ok = sol.converged & np.isfinite(H_tt) & np.isfinite(H_tc) & np.isfinite(dq)
            parts = [H_tt, H_tc, dq]
            if ar_terms is not None:
                H_ta = H[3]
                ok &= np.isfinite(H_ta)
                parts.append(H_ta)
            if not ok.all():
                flags["unconverged"] = True
            sh = (npts, n_sec, n_st)
            Om = omega[sl][:, None]
            w3 = wq.reshape(1, n_sec, n_st)
            per_station = [np.where(ok, p, 0.0).reshape(sh) * w3 for p in parts]
            tt, tc, t1 = (p.sum(axis=1) * Om for p in per_station[:3])  # (npts, n_st)
            P_t[sl] = t1.sum(axis=1)
            P_tt[sl] = tt.sum(axis=1)
            P_tw[sl] = tt
            P_tc[sl] = tc
            if ar_terms is not None:
                ta = per_station[3].sum(axis=(1, 2)) * omega[sl]
                P_tc[sl] += ta[:, None] * ar_terms["dc"][None, :]
            conv[sl] = sol.converged.reshape(npts, n_el).all(axis=1)
    notes += kink_notes(flags)  # (along a polar segment the second derivative in alpha is 0)
    return PitchSecondDerivatives(P_t, P_tt, P_tc, P_tw, conv, notes)


