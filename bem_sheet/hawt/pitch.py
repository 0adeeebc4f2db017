"""The pitch the controller sets (docs/theory.md section 6): region 3 held at rated power
(:func:`rated_roots`, with the rated wind speed in the same root find), the minimum-pitch
schedule of regions 1.5 and 2.5 (:func:`max_power_pitch`, the pitch of most power from
fine pitch up, as WISDEM's rotor_power and ROSCO's Cp-maximising pitch saturation), and
peak shaving (:func:`peak_shave`, ROSCO's PS_Percent). Every root find is vectorized
over the wind speeds: one BEM solve per step for all of them.

References
----------
.. [1] T. R. Chandrupatla, "A new hybrid quadratic/bisection algorithm for finding the zero
   of a nonlinear function without using derivatives", Adv. Eng. Softw. 28 (1997) 145-149.
.. [2] NREL ROSCO, ``rosco/toolbox/controller.py`` (minimum pitch, peak shaving).
.. [3] NREL WISDEM, ``wisdem/rotorse/rotor_power.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..model.case import Case, Control
from ..model.constants import RPM_TO_RAD_S
from ..numerics.roots import chandrupatla
from .operating_points import (
    TOTAL_KEYS,
    RootHistory,
    point_totals,
    speed_schedule_rpm,
)
from .rotor import build_problem, residual_and_torque

#: Relative tolerance on the electrical power held in region 3.
RATED_RTOL = 1e-9
#: Pitch steps above fine pitch (deg) tried at once to bracket each region-3 pitch: the
#: first step at which the power falls below rated closes the bracket; 90 deg is tried only
#: where none of them does.
PITCH_BRACKET_STEPS_DEG = (2.0, 6.0, 12.0, 20.0, 35.0)


def rated_roots(case: Case, ctrl: Control, optimal_tsr: float, wind_speed_m_s: np.ndarray,
                omega_rad_s: np.ndarray, f_fine: np.ndarray, phi_fine: np.ndarray,
                steps_deg: np.ndarray, grid: dict[str, np.ndarray],
                bracket: list[tuple[float, float, np.ndarray]] | None) -> dict[str, Any]:
    """Region 3 and the rated wind speed in one vectorized root find (``optimal_tsr`` the
    region-2 tip speed ratio; wind speeds m/s, rotor speeds rad/s, pitch steps deg; element
    roots phi rad).

    Pitch problems (one per wind speed in ``V``, ``f_fine`` > 0: the relative excess
    (eff P - rated)/rated at fine pitch): the smallest pitch in [fine pitch, 90] deg at
    which eff x P_aero = rated. The pitch steps of :data:`PITCH_BRACKET_STEPS_DEG`
    (``grid``: rotor totals and element roots ``phi``, per problem and step, solved by the
    caller with fine pitch, ``phi_fine``) give the bracket: the first sign change (90 deg
    only where none of them changes sign; ``held`` is False where the power stays above
    rated even there); the first point is the root of the cubic through the four steps
    around it (:func:`cubic_first_point`). The rated-wind-speed problem (when ``bracket``
    gives its two ends from the fine-pitch solve, and the next wind speed above it if
    there is one: wind speed, relative excess and element roots at each): the wind speed
    at which the fine-pitch power on the speed schedule reaches rated. From those first
    points (linear interpolation in the bracket where there is none), a few steps of
    Newton's method on each problem and its elements' inflow angles together
    (:func:`_joint_newton`, element evaluations only, no BEM solve) give a better one,
    and the roots there. Then all are driven to zero together by the vectorized
    Chandrupatla (one BEM solve per step for all of them); each solve starts its
    elements from brackets built from their roots at the nearest values already solved
    (:class:`~bem_sheet.hawt.operating_points.RootHistory`, numerics.roots.warm_brackets), the
    first also from brackets about the Newton roots. Each problem returns the evaluated
    point of least |excess|, with its rotor totals (no solve is repeated).
    """
    lam_opt, V, omega, steps = optimal_tsr, wind_speed_m_s, omega_rad_s, steps_deg
    eff, rated, fine = ctrl.drivetrain_efficiency, ctrl.rated_power_W, ctrl.fine_pitch_deg
    R = case.rotor.tip_radius_m
    n_pitch = V.size
    n = n_pitch + (bracket is not None)
    is_wind = np.zeros(n, dtype=bool)
    is_wind[n_pitch:] = True
    Vp = np.concatenate([V, [0.0] * (n - n_pitch)])
    wp = np.concatenate([omega, [0.0] * (n - n_pitch)])

    def operating_point(x: np.ndarray, sel: np.ndarray) -> tuple[np.ndarray, ...]:
        w = is_wind[sel]
        scheduled = speed_schedule_rpm(ctrl, lam_opt, R, x)[1] * RPM_TO_RAD_S
        return np.where(w, x, Vp[sel]), np.where(w, scheduled, wp[sel]), np.where(w, fine, x)

    keys = TOTAL_KEYS
    best_x = np.full(n, np.nan)
    best_f = np.full(n, np.inf)
    best = {k: np.zeros(n, dtype=bool if k == "converged" else float) for k in keys}

    def keep_best(x: np.ndarray, sel: np.ndarray, f: np.ndarray,
                  tot: dict[str, np.ndarray]) -> None:
        # each problem at most once in sel (the pitch steps are kept column by column)
        better = np.abs(f) < best_f[sel]
        idx = sel[better]
        best_x[idx], best_f[idx] = x[better], np.abs(f[better])
        for k in keys:
            best[k][idx] = tot[k][better]

    n_el = phi_fine.shape[1]  # 0: no warm starts (see power_curve)
    history = RootHistory(n, n_el)

    newton: dict[str, np.ndarray] = {}

    def solve_at(x: np.ndarray, sel: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        phi = np.empty(sel.size * n_el)
        tiers = history.brackets(sel, x)
        if newton and tiers is not None:  # the joint Newton iteration's roots, where at x
            at = newton["ok"][sel] & (np.abs(x - newton["x"][sel])
                                      <= 1e-9 * np.maximum(np.abs(x), 1.0))
            if at.any():
                half = np.where(at[:, None], newton["half"][sel], np.nan)
                centre = newton["phi"][sel]
                tiers = [((centre - half).ravel(), (centre + half).ravel()), *tiers]
        tot = point_totals(case, *operating_point(x, sel), phi_brackets=tiers,
                           phi_out=phi if n_el else None)
        history.add(sel, x, phi.reshape(sel.size, n_el))
        return (eff * tot["power_W"] - rated) / rated, tot

    def evaluate(x: np.ndarray, sel: np.ndarray) -> np.ndarray:
        f, tot = solve_at(x, sel)
        keep_best(x, sel, f, tot)
        return f

    lo, hi, f_lo, f_hi, x3, f3, first = (np.full(n, np.nan) for _ in range(7))
    held = np.zeros(n_pitch, dtype=bool)
    feathered = {k: np.zeros(n_pitch, dtype=v.dtype) for k, v in best.items()}
    if n_pitch:
        rows = slice(0, n_pitch)
        held, feathered, lo[rows], hi[rows], f_lo[rows], f_hi[rows], x3[rows], f3[rows], \
            first[rows] = _bracket_pitch_steps(ctrl, f_fine, phi_fine, steps, grid, feathered,
                                               history, keep_best, solve_at)
    if bracket is not None:
        (lo[-1], f_lo[-1], _), (hi[-1], f_hi[-1], _) = bracket[:2]
        if len(bracket) > 2:
            x3[-1], f3[-1], _ = bracket[2]
        for v_end, _f, phi in bracket:  # the ends, already solved at fine pitch
            history.add(np.array([n - 1]), np.array([v_end]), phi[None, :])
        for v_end, f, _ in bracket[:2]:
            if abs(f) < best_f[-1]:
                best_x[-1], best_f[-1] = v_end, abs(f)
    solve = np.flatnonzero(np.concatenate([held, [bracket is not None] * (n - n_pitch)]))
    solved = np.zeros(n, dtype=bool)
    if solve.size and n_el:
        newton.update(_newton_start(case, ctrl, operating_point, history, solve, n,
                                    lo, hi, f_lo, f_hi, first))
    if solve.size:
        # converged: |excess| <= RATED_RTOL, or the pitch located to 1e-10 deg where the
        # power's rounding (a small rated power out of large element loads) allows no more
        _, ok, _, _ = chandrupatla(lambda x, sel: evaluate(x, solve[sel]), lo[solve], hi[solve],
                                   f_lo[solve], f_hi[solve], xatol=1e-10, fatol=RATED_RTOL,
                                   x3=x3[solve], f3=f3[solve], x_first=first[solve])
        solved[solve] = ok
    pitch = np.where(held, best_x[:n_pitch], 90.0)
    # where rated cannot be held: the rotor fully feathered, as flagged
    totals = {k: np.where(held, v[:n_pitch], feathered[k]) for k, v in best.items()}
    return {"pitch": pitch, "held": held, "solved": solved[:n_pitch], "totals": totals,
            "rated_wind_speed": float(best_x[-1]) if bracket is not None else None}


def _bracket_pitch_steps(ctrl: Control, f_fine: np.ndarray, phi_fine: np.ndarray,
                         steps: np.ndarray, grid: dict[str, np.ndarray],
                         feathered: dict[str, np.ndarray], history: RootHistory,
                         keep_best: Callable[..., None],
                         solve_at: Callable[..., tuple[np.ndarray, dict[str, np.ndarray]]]
                         ) -> tuple[Any, ...]:
    """The brackets of :func:`rated_roots`' pitch problems from the pitch steps (``grid``,
    solved with fine pitch by the caller: (problem, step)), 90 deg solved here where no
    step falls to rated. Records each step in ``history`` and ``keep_best``; fills
    ``feathered`` (the totals at 90 deg). Returns (held, feathered, lo, hi, f_lo, f_hi, x3,
    f3, first): per problem whether rated is held, the bracket, its third point and the
    cubic's first point (:func:`cubic_first_point`)."""
    eff, rated, fine = ctrl.drivetrain_efficiency, ctrl.rated_power_W, ctrl.fine_pitch_deg
    keys = TOTAL_KEYS
    n_pitch = f_fine.size
    # the pitch steps, solved with fine pitch by the caller (grid: (problem, step))
    rows = np.arange(n_pitch)
    history.add(rows, np.full(n_pitch, fine), phi_fine)
    f_grid = (eff * grid["power_W"] - rated) / rated
    for col in range(steps.size):
        keep_best(np.full(n_pitch, steps[col]), rows, f_grid[:, col],
                  {k: grid[k][:, col] for k in keys})
        history.add(rows, np.full(n_pitch, steps[col]), grid["phi"][:, col])
    if steps[-1] == 90.0:
        for k in keys:
            feathered[k] = grid[k][:, -1]
    ends = np.column_stack([np.full(n_pitch, fine), np.broadcast_to(steps, f_grid.shape)])
    f_ends = np.column_stack([f_fine, f_grid])
    falls = f_grid <= 0
    none = ~falls.any(axis=1)
    if none.any() and steps[-1] < 90.0:  # last resort: fully feathered
        idx = np.flatnonzero(none)
        f90, tot90 = solve_at(np.full(idx.size, 90.0), idx)
        keep_best(np.full(idx.size, 90.0), idx, f90, tot90)
        for k in keys:
            feathered[k][idx] = tot90[k]
        ends = np.column_stack([ends, np.full(n_pitch, 90.0)])
        f_ends = np.column_stack([f_ends, np.full(n_pitch, np.inf)])
        f_ends[idx, -1] = f90
        falls = f_ends[:, 1:] <= 0
    held = falls.any(axis=1)
    j = np.argmax(falls, axis=1)  # the first step at or below rated
    lo, hi = ends[rows, j], ends[rows, j + 1]
    f_lo, f_hi = f_ends[rows, j], f_ends[rows, j + 1]
    nxt = np.minimum(j + 2, ends.shape[1] - 1)  # the step beyond: a third point
    has = (j + 2 < ends.shape[1]) & np.isfinite(f_ends[rows, nxt])
    x3 = np.where(has, ends[rows, nxt], np.nan)
    f3 = np.where(has, f_ends[rows, nxt], np.nan)
    return (held, feathered, lo, hi, f_lo, f_hi, x3, f3,
            cubic_first_point(ends, f_ends, j))


def _newton_start(case: Case, ctrl: Control,
                  operating_point: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, ...]],
                  history: RootHistory, solve: np.ndarray, n: int, lo: np.ndarray,
                  hi: np.ndarray, f_lo: np.ndarray, f_hi: np.ndarray, first: np.ndarray
                  ) -> dict[str, np.ndarray]:
    """The first points of :func:`rated_roots`' problems ``solve`` (of ``n``) from
    :func:`_joint_newton`: ``first`` updated in place where it succeeds; returns its roots
    for the first solve's brackets (x, phi, half: the half-width about phi, ok)."""
    n_el = history.phi.shape[2]
    newton: dict[str, np.ndarray] = {}
    # the first point of each problem from a few steps of Newton's method on the
    # element residuals and the power together (_joint_newton), from the first point
    # as it stands (linear interpolation in the bracket where there is none) and the
    # roots the history predicts there
    with np.errstate(divide="ignore", invalid="ignore"):
        linear = lo - f_lo * (hi - lo) / (f_hi - f_lo)
    x0 = np.where(np.isfinite(first), first, linear)[solve]
    tiers = history.brackets(solve, x0)
    phi0 = np.full((solve.size, n_el), np.nan)
    for t_lo, t_hi in reversed(tiers or []):  # the tightest tier where it has one
        mid = (0.5 * (t_lo + t_hi)).reshape(solve.size, n_el)
        phi0 = np.where(np.isfinite(mid), mid, phi0)
    xn, phin, step, ok_n = _joint_newton(case, ctrl, operating_point, solve, x0, phi0,
                                         lo[solve], hi[solve])
    newton.update(x=np.full(n, np.nan), phi=np.full((n, n_el), np.nan),
                  half=np.full((n, n_el), np.nan), ok=np.zeros(n, dtype=bool))
    newton["x"][solve], newton["phi"][solve], newton["ok"][solve] = xn, phin, ok_n
    newton["half"][solve] = NEWTON_BRACKET_FACTOR * step + NEWTON_BRACKET_MARGIN
    first[solve[ok_n]] = xn[ok_n]
    return newton


#: Most steps of the joint Newton iteration (:func:`_joint_newton`), and the steps
#: after which a problem is done: |dx| <= NEWTON_X_DONE max(|x|, 1) and every
#: |dphi| <= NEWTON_PHI_DONE rad (quadratic convergence leaves an error of about the
#: square of that step, here about 1e-15 in the derivatives' relative accuracy).
NEWTON_STEPS = 8
NEWTON_X_DONE = 1e-8
NEWTON_PHI_DONE = 1e-8
#: The largest change of an element's phi (rad) in one step; larger steps are damped.
NEWTON_PHI_MOVE = 0.05
#: Its finite-difference steps: in phi (rad), and in the parameter relative to
#: max(|x|, 1) (deg of pitch, m/s of wind speed).
NEWTON_PHI_STEP = 1e-7
NEWTON_X_STEP_REL = 1e-7
#: The first solve's bracket about each Newton root: +- (factor x its last step + margin).
NEWTON_BRACKET_FACTOR = 10.0
NEWTON_BRACKET_MARGIN = 1e-10


def _joint_newton(case: Case, ctrl: Control,
                  operating_point: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, ...]],
                  sel: np.ndarray, x: np.ndarray, phi: np.ndarray, lo: np.ndarray,
                  hi: np.ndarray, steps: int | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Newton's method on the region-3 problems ``sel`` (pitch or rated wind speed, the
    parameter x, with ``operating_point(x, sel)`` -> (V, omega, pitch)) and their
    elements' inflow angles together: unknowns x and phi_e (``phi``, (m, n_el)),
    equations R_e(phi_e; x) = 0 (Ning's residual) and g(phi; x) = (eff P - rated)/rated
    = 0. The Jacobian is an arrow (each R_e depends on phi_e and x only), so the step
    is closed-form: dx = -(g - sum g_e R_e / R'_e) / (g_x - sum g_e R_x,e / R'_e) (the
    denominator is dg/dx with the roots following x: implicit differentiation), and
    dphi_e = -(R_e + R_x,e dx) / R'_e, with the partial derivatives by forward
    differences (:data:`NEWTON_PHI_STEP`, :data:`NEWTON_X_STEP_REL`; they only steer the
    first point, benchmarks/README.md says why they are not forward-mode numbers): one
    evaluation of 3 x m x n_el elements per step (:func:`~bem_sheet.hawt.rotor.residual_and_torque`), where
    each step of the pitch iteration is a whole BEM solve. Near the root it converges
    quadratically.

    Only a first point for the bracketed root find: the caller solves at x with brackets
    about phi (where their residuals' signs hold the root) and goes on from there as
    before. A step that would move some phi by more than :data:`NEWTON_PHI_MOVE` or
    leave (``lo``, ``hi``) is damped to that limit or to halfway to the bracket's end; a
    problem drops out where a step is not finite. Returns (x, phi, |last phi step|, ok),
    ok False where no step was taken (then x and phi are the starting ones). ``steps``:
    :data:`NEWTON_STEPS` unless given."""
    eff, rated = ctrl.drivetrain_efficiency, ctrl.rated_power_W
    m, n_el = phi.shape
    x, phi = x.astype(float), phi.astype(float)
    ok = np.isfinite(x) & np.isfinite(phi).all(axis=1)
    step = np.full((m, n_el), np.inf)
    done = np.zeros(m, dtype=bool)
    for _ in range(NEWTON_STEPS if steps is None else steps):
        k = np.flatnonzero(ok & ~done)
        if k.size == 0:
            break
        xk, pk = x[k], phi[k]
        h = NEWTON_X_STEP_REL * np.maximum(np.abs(xk), 1.0)
        V0, w0, p0 = operating_point(xk, sel[k])
        V1, w1, p1 = operating_point(xk + h, sel[k])
        problem = build_problem(case, np.concatenate([V0, V0, V1]),
                                np.concatenate([w0, w0, w1]), np.concatenate([p0, p0, p1]))
        flat = pk.ravel()
        res, torque = residual_and_torque(
            case, problem, np.concatenate([flat, flat + NEWTON_PHI_STEP, flat]))
        res, torque = res.reshape(3, k.size, n_el), torque.reshape(3, k.size, n_el)
        g = (eff * np.stack([w0, w0, w1]) * torque.sum(axis=2) - rated) / rated
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            r_phi = (res[1] - res[0]) / NEWTON_PHI_STEP
            s = res[0] / r_phi
            t = (res[2] - res[0]) / h[:, None] / r_phi
            g_phi = eff * w0[:, None] * (torque[1] - torque[0]) / (NEWTON_PHI_STEP * rated)
            dx = -(g[0] - (g_phi * s).sum(axis=1)) / ((g[2] - g[0]) / h - (g_phi * t).sum(axis=1))
            dp = -s - t * dx[:, None]
            # damped where the step moves some phi by more than NEWTON_PHI_MOVE or leaves
            # the bracket: to that limit, or halfway to the bracket's end
            room = np.where(dx > 0, hi[k] - xk, xk - lo[k])
            damp = np.minimum(1.0, np.minimum(NEWTON_PHI_MOVE / np.abs(dp).max(axis=1),
                                              0.5 * room / np.abs(dx)))
        good = np.isfinite(dx) & np.isfinite(dp).all(axis=1) & np.isfinite(damp)
        done[k[good & (damp == 1.0) & (np.abs(dx) <= NEWTON_X_DONE * np.maximum(np.abs(xk), 1.0))
               & (np.abs(dp).max(axis=1) <= NEWTON_PHI_DONE)]] = True
        dx, dp = dx * damp, dp * damp[:, None]
        x[k[good]] += dx[good]
        phi[k[good]] += dp[good]
        step[k[good]] = np.abs(dp[good])
        ok[k[~good]] = False
    return x, phi, step, ok & np.isfinite(step).all(axis=1)


#: Samples of the cubic across each bracket in :func:`cubic_first_point`.
CUBIC_SAMPLES = 256


def cubic_first_point(x: np.ndarray, f: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Per row, a first estimate of the root of f(x) in [x_j, x_j+1] (rows of points at
    increasing x, f_j > 0 >= f_j+1): the root of the cubic through the four points around
    that sign change (columns j - 1 to j + 2, shifted to fit), located on
    :data:`CUBIC_SAMPLES` samples of it and interpolated linearly between the two either
    side. nan where there are not four finite points. The pitch iteration's first point
    (the excess power is smooth in pitch)."""
    rows = np.arange(x.shape[0])
    if x.shape[1] < 4 or rows.size == 0:
        return np.full(rows.size, np.nan)
    start = np.clip(j - 1, 0, x.shape[1] - 4)
    cols = start[:, None] + np.arange(4)
    X, F = x[rows[:, None], cols], f[rows[:, None], cols]
    lo, hi = x[rows, j], x[rows, np.minimum(j + 1, x.shape[1] - 1)]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # Newton's divided differences, then the cubic on the samples
        d1 = np.diff(F, axis=1) / np.diff(X, axis=1)
        d2 = np.diff(d1, axis=1) / (X[:, 2:] - X[:, :-2])
        d3 = np.diff(d2, axis=1)[:, 0] / (X[:, 3] - X[:, 0])
        s = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, CUBIC_SAMPLES)
        u = s - X[:, 2:3]
        p = d3[:, None] * u + d2[:, 0:1]
        p = p * (s - X[:, 1:2]) + d1[:, 0:1]
        p = p * (s - X[:, 0:1]) + F[:, 0:1]
        k = np.clip(np.argmax(p <= 0, axis=1), 1, CUBIC_SAMPLES - 1)
        p0, p1 = p[rows, k - 1], p[rows, k]
        out = s[rows, k - 1] + (s[rows, k] - s[rows, k - 1]) * p0 / (p0 - p1)
    ok = np.isfinite(out) & np.isfinite(F).all(axis=1) & (out > lo) & (out < hi)
    return np.where(ok, out, np.nan)



# --------------------------------------------------------------------------- minimum pitch

#: Pitch offsets above fine pitch (deg) solved at once at each speed-limited wind speed
#: (regions 1.5 and 2.5) to bracket the pitch of maximum power: a probe of
#: :data:`MIN_PITCH_PROBE_DEG` (where the power falls from fine pitch to it, the fine pitch
#: is the maximum: the controller's lower limit), then a coarse scan.
MIN_PITCH_SCAN_DEG = (1.5, 3.5, 6.0, 10.0, 16.0)
#: The probe above fine pitch (deg) that tells whether the power rises from fine pitch.
MIN_PITCH_PROBE_DEG = 1e-3
#: The power curve's first solve probes region 2.5 (by the speed schedule) up to this
#: factor times the wind speed where it begins (rated lies there on the bundled rotors;
#: a region-2.5 point beyond is scanned in a solve of its own).
PROBE_SPAN = 1.25
#: The maximum-power pitch is found when Newton's step is at most this (deg).
MIN_PITCH_XTOL_DEG = 1e-4
#: The central differences' step in pitch (deg) of dP/dpitch and d2P/dpitch2.
MIN_PITCH_STEP_DEG = 1e-2
#: Most Newton iterations of the maximisation.
MIN_PITCH_MAXITER = 30

def min_pitch_scan(fine_pitch_deg: float) -> np.ndarray:
    """The probe and scan pitches (deg) of :func:`max_power_pitch` below 90 deg."""
    x = fine_pitch_deg + np.array([MIN_PITCH_PROBE_DEG, *MIN_PITCH_SCAN_DEG])
    return x[x < 90.0]


@renamed_keywords(V="wind_speed_m_s", omega="omega_rad_s")
def max_power_pitch(case: Case, ctrl: Control, wind_speed_m_s: np.ndarray,
                    omega_rad_s: np.ndarray, fine: dict[str, np.ndarray], phi_fine: np.ndarray,
                    scan: dict[str, np.ndarray] | None = None) -> dict[str, Any]:
    """The minimum-pitch schedule where the rotor speed sits at a limit (regions 1.5 and
    2.5): at each wind speed ``V`` (m/s, rotor speed ``omega`` rad/s) the pitch in
    [fine pitch, 90) deg that maximises the aerodynamic power, as WISDEM's rotor_power
    does (a bounded scalar maximisation of P over pitch from fine pitch up; ROSCO's
    minimum-pitch schedule is the same pitch). ``fine``: the rotor totals at fine pitch,
    ``phi_fine`` their element roots (rad; width 0: no warm starts); ``scan``: the rotor
    totals and roots at the :func:`min_pitch_scan` pitches, (wind speed, pitch) arrays,
    when the caller solved them (the power curve, in its first solve), else solved here.

    Vectorized over the wind speeds: one solve at the probe and the scan pitches
    (:data:`MIN_PITCH_PROBE_DEG`, :data:`MIN_PITCH_SCAN_DEG`) brackets each maximum
    (the scan point of most power and its neighbours, up to 90 deg where it is the last;
    the fine pitch itself where the power falls from it to the probe: the lower limit
    holds, as for a controller pitching up from fine pitch). From the vertex of the
    parabola through the three, Newton's method on dP/dpitch = 0 for all of them at
    once: each step one BEM solve at u - h, u, u + h (central differences,
    h = :data:`MIN_PITCH_STEP_DEG` or a quarter of the bracket), warm-started from the
    element roots at the nearest pitches solved
    (:class:`~bem_sheet.hawt.operating_points.RootHistory`); the bracket shrinks to the
    side of more power, and where the power is not concave or the step leaves the
    bracket the step is the bracket's midpoint (so it converges where the power is not
    smooth, as in stall). Done where Newton's step is at most :data:`MIN_PITCH_XTOL_DEG`
    (the linearly interpolated polars leave kinks in P(pitch) of about that scale) or the
    bracket is narrower. Returns pitch
    (deg) and the rotor totals there (the point of most power evaluated: at least the
    scan's), and ``found`` (False where :data:`MIN_PITCH_MAXITER` steps did not do).
    """
    V, omega = wind_speed_m_s, omega_rad_s
    m = V.size
    fine_deg = ctrl.fine_pitch_deg
    n_el = phi_fine.shape[1]
    grid_deg = min_pitch_scan(fine_deg)
    history = RootHistory(m, n_el)
    rows = np.arange(m)
    history.add(rows, np.full(m, fine_deg), phi_fine)
    best = {k: np.asarray(fine[k]).copy() for k in TOTAL_KEYS}
    best_x = np.full(m, fine_deg)
    found = np.ones(m, dtype=bool)
    if m == 0 or grid_deg.size == 0:
        return {"pitch": best_x, "totals": best, "found": found}

    def solve(x: np.ndarray, sel: np.ndarray) -> dict[str, np.ndarray]:
        phi = np.empty(sel.size * n_el)
        tot = point_totals(case, V[sel], omega[sel], x, phi_brackets=history.brackets(sel, x),
                      phi_out=phi if n_el else None)
        history.add(sel, x, phi.reshape(sel.size, n_el))
        return tot

    def keep_best(x: np.ndarray, sel: np.ndarray, tot: dict[str, np.ndarray]) -> None:
        # x, tot: (len(sel), points) at each problem of sel; the point of most power
        i = np.argmax(tot["power_W"], axis=1)
        r = np.arange(sel.size)
        better = tot["power_W"][r, i] > best["power_W"][sel]
        best_x[sel[better]] = x[r, i][better]
        for key in TOTAL_KEYS:
            best[key][sel[better]] = tot[key][r, i][better]

    ng = grid_deg.size
    if scan is None:
        sel = np.repeat(rows, ng)
        phi = np.empty(sel.size * n_el)
        tot = point_totals(case, V[sel], omega[sel], np.tile(grid_deg, m),
                      phi_out=phi if n_el else None)
        scan = {k: v.reshape(m, ng) for k, v in tot.items()}
        scan["phi"] = phi.reshape(m, ng, n_el)
    P = np.column_stack([np.asarray(fine["power_W"], dtype=float), scan["power_W"]])
    if n_el:
        for col in range(ng):
            history.add(rows, np.full(m, grid_deg[col]), scan["phi"][:, col])
    X = np.concatenate([[fine_deg], grid_deg])
    j = np.argmax(np.where(np.isfinite(P), P, -np.inf), axis=1)
    # the power falls from fine pitch to the probe: the lower limit holds (a local
    # maximum there, where pitching from fine pitch up only loses power)
    j[P[:, 1] <= P[:, 0]] = 0
    for key in TOTAL_KEYS:  # the scan's best point
        both = np.column_stack([np.asarray(fine[key]), scan[key]])
        best[key] = both[rows, j]
    best_x = X[j].copy()
    # brackets (a, c) of each maximum about the scan's best point b
    at_fine = j == 0  # the power falls from fine pitch: the lower limit holds
    open_ = np.flatnonzero(~at_fine)
    jo = j[open_]
    last = jo == X.size - 1  # the most power at the scan's last pitch: up to 90 deg
    jc = np.minimum(jo + 1, X.size - 1)
    a, b = X[jo - 1], X[jo]
    c = np.where(last, 90.0, X[jc])
    u = _vertex(a, b, c, P[open_, jo - 1], P[open_, jo], P[open_, jc])
    u = np.where(last | ~np.isfinite(u) | (u <= a) | (u >= c), b, u)
    active = _newton_on_power(solve, keep_best, open_, a, c, u)
    found[open_[active]] = False
    return {"pitch": best_x, "totals": best, "found": found}


def _newton_on_power(solve: Callable[[np.ndarray, np.ndarray], dict[str, np.ndarray]],
                     keep_best: Callable[[np.ndarray, np.ndarray, dict[str, np.ndarray]], None],
                     open_: np.ndarray, a: np.ndarray, c: np.ndarray, u: np.ndarray
                     ) -> np.ndarray:
    """:func:`max_power_pitch`'s Newton iteration on dP/dpitch = 0 for the problems
    ``open_`` from the pitches ``u`` in the brackets (``a``, ``c``), deg, updated in place;
    each step one ``solve`` at u - h, u, u + h, every point offered to ``keep_best``.
    Returns the problems still active after :data:`MIN_PITCH_MAXITER` steps (not found)."""
    active = np.ones(open_.size, dtype=bool)
    for _ in range(MIN_PITCH_MAXITER):
        k = np.flatnonzero(active)
        if k.size == 0:
            break
        uk = u[k]
        # the difference step: h, or a quarter of the bracket when that is narrower
        hk = np.minimum(MIN_PITCH_STEP_DEG, 0.25 * (c[k] - a[k]))
        x3 = uk[:, None] + hk[:, None] * np.array([-1.0, 0.0, 1.0])
        tot = {key: v.reshape(k.size, 3)
               for key, v in solve(x3.ravel(), np.repeat(open_[k], 3)).items()}
        keep_best(x3, open_[k], tot)
        Pm, P0, Pp = tot["power_W"].T
        # the bracket shrinks to the side of more power (to u +- hk where u has most)
        ak = np.where(Pp > P0, uk, np.where(Pm > P0, a[k], np.maximum(a[k], uk - hk)))
        ck = np.where(Pp > P0, c[k], np.where(Pm > P0, uk, np.minimum(c[k], uk + hk)))
        curv = Pp - 2.0 * P0 + Pm
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = uk - hk * (Pp - Pm) / (2.0 * curv)
        # Newton's step on dP/dpitch where the power is concave there and the step stays
        # in the bracket; else the bracket's midpoint
        inside = (curv < 0) & np.isfinite(newton) & (newton > ak) & (newton < ck)
        nxt = np.where(inside, newton, 0.5 * (ak + ck))
        # done: Newton's step, or the bracket, below the tolerance
        done = (inside & (np.abs(nxt - uk) <= MIN_PITCH_XTOL_DEG)) | \
            (ck - ak <= MIN_PITCH_XTOL_DEG)
        a[k], c[k], u[k] = ak, ck, nxt
        active[k[done]] = False
    return active


#: Relative tolerance on the thrust held at the peak-shaving cap.
THRUST_RTOL = 1e-9


def peak_shave(case: Case, ctrl: Control, wind_speed_m_s: np.ndarray, omega_rad_s: np.ndarray,
               running: np.ndarray, pitch_deg: np.ndarray, out: dict[str, np.ndarray],
               converged: np.ndarray, note: np.ndarray, rated_wind_speed_m_s: float | None,
               optimal_tsr: float) -> dict[str, Any] | None:
    """Peak shaving (ROSCO's PS_Mode with PS_Percent = ``ctrl.peak_shaving`` = F): the
    thrust capped at F x the unconstrained peak thrust (the largest thrust of the curve
    as operated, and at the rated wind speed, fine pitch, where it peaks), by pitching
    to feather: where the thrust exceeds the cap, the smallest pitch above the
    scheduled one at which T = cap (the steps of :data:`PITCH_BRACKET_STEPS_DEG` above
    it bracket it, then the vectorized Chandrupatla to :data:`THRUST_RTOL`). Updates
    ``pitch``, ``out``, ``converged`` and ``note`` in place; in region 3 the power then
    falls below rated, as it does under ROSCO's minimum-pitch limit. Returns, where some
    point was pitched to the cap (for :func:`~bem_sheet.hawt.curve_gradients.curve_gradients`),
    {"shaved": their indices, "peak_index": the point of the peak thrust (None: the rated
    wind speed's), "cap": N}, else None."""
    V, omega, pitch = wind_speed_m_s, omega_rad_s, pitch_deg
    rated_V, lam_opt = rated_wind_speed_m_s, optimal_tsr
    idx = np.flatnonzero(running)
    if idx.size == 0:
        return None
    peak_index: int | None = int(idx[np.argmax(out["thrust_N"][idx])])
    peak = float(out["thrust_N"][peak_index])
    if rated_V is not None:
        w = speed_schedule_rpm(ctrl, lam_opt, case.rotor.tip_radius_m,
                               np.array([rated_V]))[1] * RPM_TO_RAD_S
        at = point_totals(case, np.array([rated_V]), w, np.array([ctrl.fine_pitch_deg]))
        if float(at["thrust_N"][0]) > peak:
            peak, peak_index = float(at["thrust_N"][0]), None
    cap = ctrl.peak_shaving * peak
    over = idx[out["thrust_N"][idx] > cap * (1.0 + THRUST_RTOL)]
    if over.size == 0:
        return None
    p0 = pitch[over]
    steps = np.array(PITCH_BRACKET_STEPS_DEG + (90.0,))
    X = np.minimum(p0[:, None] + steps, 90.0)
    sel = np.repeat(over, steps.size)
    tot = point_totals(case, V[sel], omega[sel], X.ravel())
    f = (tot["thrust_N"].reshape(over.size, steps.size) - cap) / cap
    falls = f <= 0
    ok = falls.any(axis=1)
    j = np.argmax(falls, axis=1)
    rows = np.arange(over.size)
    lo = np.where(j == 0, p0, X[rows, np.maximum(j - 1, 0)])
    f_lo = np.where(j == 0, (out["thrust_N"][over] - cap) / cap, f[rows, np.maximum(j - 1, 0)])
    hi, f_hi = X[rows, j], f[rows, j]
    note[over[~ok]] = "peak shaving: the thrust stays above the cap even at 90 deg pitch"
    converged[over[~ok]] = False
    k = np.flatnonzero(ok)
    if k.size == 0:
        return None

    def excess(x: np.ndarray, s: np.ndarray) -> np.ndarray:
        i = over[k[s]]
        return (point_totals(case, V[i], omega[i], x)["thrust_N"] - cap) / cap

    root, solved, _, _ = chandrupatla(excess, lo[k], hi[k], f_lo[k], f_hi[k], xatol=1e-10,
                                      fatol=THRUST_RTOL)
    i = over[k]
    final = point_totals(case, V[i], omega[i], root)
    pitch[i] = root
    for name in out:
        out[name][i] = final[name]
    converged[i] &= final["converged"] & solved
    note[i[~solved]] = "peak shaving: the pitch root find did not reach the thrust cap"
    return {"shaved": i, "peak_index": peak_index, "cap": cap}


def _vertex(a: np.ndarray, b: np.ndarray, c: np.ndarray, Pa: np.ndarray, Pb: np.ndarray,
            Pc: np.ndarray) -> np.ndarray:
    """The abscissa of the vertex of the parabola through (a, Pa), (b, Pb), (c, Pc)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        p = (b - a) ** 2 * (Pb - Pc) - (b - c) ** 2 * (Pb - Pa)
        q = (b - a) * (Pb - Pc) - (b - c) * (Pb - Pa)
        return b - 0.5 * p / q
