"""Blade optimisation with exact gradients (docs/theory.md section 11).

:func:`optimize_blade` shapes a blade's chord and twist (and, optionally, the controller's
optimal tip speed ratio) for the annual energy (``objective="aep"``: the power curve under
the case's ``[control]``, :func:`~bem_sheet.hawt.operation.power_curve`, and the IEC bin
formula, :func:`~bem_sheet.hawt.operation.aep`) or for the power coefficient at the case's
operating point (``objective="cp"``), by scipy's SLSQP fed the exact gradients of
:mod:`bem_sheet.hawt.gradients` (implicit differentiation of the BEM residual) and of the
power curve's ``derivatives=True``. No finite differences.

Design variables (eq. 11.1): chord c_k and twist theta_k at N control radii rho_k spread
evenly from the first to the last station, mapped to the stations by a cubic spline
(scipy's ``CubicSpline``, not-a-knot ends; a line for N = 2, a parabola for N = 3):

    chord(r_j) = sum_k M_jk c_k,   twist(r_j) = sum_k M_jk theta_k,

where M (stations x N) is the spline of the unit vectors, evaluated once: the spline is
linear in its values, so d stations / d controls = M exactly and the chain rule is
dF/dc = (dF/dchord) M (eq. 11.2). With N = stations, M is the identity.

Constraints (eq. 11.3; SLSQP's g(x) >= 0, each scaled to order one):

* min_chord <= chord(r_j) <= max_chord at every station (linear in the controls);
* the chord rises to its maximum at ``max_chord_radius_m`` (default: the radius of the
  starting blade's largest chord) and falls outboard of it: chord(r_j) <= chord(r_j+1)
  inboard, chord(r_j) >= chord(r_j+1) outboard (linear); so the chord is monotone
  non-increasing outboard of its maximum;
* thrust T_i <= T_max at every running wind speed of the power curve (objective aep; the
  largest is the rated thrust) or at the operating point (objective cp), T_max =
  ``max_thrust_N`` or ``thrust_ratio`` x the starting rotor's (the case as given);
* tip speed <= ``max_tip_speed_m_s``: through the controller's rotor-speed limit
  (max_rotor_speed_rpm capped at V_tip / R, objective aep) or a bound on the TSR
  (objective cp with ``optimize_tsr``; without it the operating point must meet it).

The Viterna aspect ratio is held at the starting blade's (it would otherwise follow the mean
chord, a dependence the gradients leave out); the airfoils stay at their stations.
:func:`write_case` writes any station-table case as TOML and CSV that every command reads.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError, InternalError
from ..inputs.case import load_case
from ..inputs.fileio import atomic_write_text, case_file_paths, write_csv
from ..model.case import MAX_TIP_SPEED_RATIO, Case
from ..resources import airfoils_dir

OBJECTIVES = ("aep", "cp")
#: Default number of control points of chord and twist each.
DEFAULT_CONTROL_POINTS = 6
#: Default smallest chord, as a fraction of the tip radius.
MIN_CHORD_FRACTION = 0.01
#: Box on the chord control values, as fractions of the smallest and largest chord allowed.
CONTROL_BOX_LOW, CONTROL_BOX_HIGH = 0.5, 1.5
#: Trial blades of the line search hold a station's chord at least this fraction of the
#: smallest chord allowed (see _Problem.stations_at).
CHORD_FLOOR = 0.1
#: Box on the twist control values (deg): a safeguard for the line search only.
TWIST_BOUNDS_DEG = (-30.0, 90.0)
#: Box on the optimal TSR when it is a design variable.
TSR_BOUNDS = (2.0, 20.0)
#: SLSQP's stopping tolerance on the scaled objective (AEP / AEP_start), and its iterations
#: per run (1e-7 left the NREL 5-MW's two starts 3e-4 apart in AEP; 1e-10 and the restarts
#: bring them within 2e-7).
DEFAULT_FTOL = 1e-10
DEFAULT_MAX_ITERATIONS = 100
#: SLSQP runs from its own result again while a run gains more than this (relative to
#: the start's objective), at most DEFAULT_RESTARTS times.
#: A run that gains little is no sign the next will not: from the report's Betz start one
#: gained 5e-7 and the next 3e-5 (the objective's polar kinks slow SLSQP in a valley), so
#: the rotor-optimisation report, whose two starts must agree, asks for 6 restarts and 1e-8
#: (they then agree to 6e-8); these defaults cost 2.5x less on nrel5mw_flat (8.6 s against
#: 21.5 s) for 1.6e-8 of AEP less.
DEFAULT_RESTARTS = 3
RESTART_RTOL = 1e-6
#: A restart moves chord controls at the smallest chord this fraction inside it: SLSQP
#: restarted exactly on that bound (where a station limit and the monotone chord meet) stops
#: again at once; a hair inside it, it goes on (NREL 5-MW: +0.03 % AEP from the root twist).
RESTART_NUDGE = 1e-4
#: Scaled constraint values above -FEASIBILITY_TOL count as met (SLSQP's own accuracy).
FEASIBILITY_TOL = 1e-6


# --------------------------------------------------------------------------- the interpolant


def control_radii(r_m: np.ndarray, n: int) -> np.ndarray:
    """N control radii (m) spread evenly from the first to the last station; with N equal
    to the station count, the stations themselves."""
    r_m = np.asarray(r_m, dtype=float)
    if n == r_m.size:
        return r_m.copy()
    return np.linspace(r_m[0], r_m[-1], n)


def interpolation_matrix(r_ctrl: np.ndarray, r_m: np.ndarray) -> np.ndarray:
    """M (stations x N): station values = M @ control values, for the not-a-knot cubic
    spline through the control radii (a line for N = 2, a parabola for N = 3), eq. 11.1.
    Built from the spline of each unit vector: exact because the spline is linear in its
    values."""
    from scipy.interpolate import CubicSpline

    r_ctrl = np.asarray(r_ctrl, dtype=float)
    n = r_ctrl.size
    if n == np.size(r_m) and np.array_equal(r_ctrl, r_m):
        return np.eye(n)
    spline = CubicSpline(r_ctrl, np.eye(n), axis=0, bc_type="not-a-knot")
    return np.asarray(spline(np.asarray(r_m, dtype=float)))


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class OptimizationResult:
    """The outcome of :func:`optimize_blade`.

    ``case``: the optimised Case (its blade, and with ``optimize_tsr`` its controller's
    optimal TSR or its rotor speed). ``start_case``: the starting blade as the control
    points represent it (the spline fitted to the case's stations by least squares).
    ``history``: one row per SLSQP iteration (iteration 0: the start) with columns
    iteration, run (0, then each restart), objective (the scaled value SLSQP minimises),
    aep_MWh or cp, max_thrust_N, tsr, max_chord_m, and the worst violation of each
    constraint family (chord_violation_m, monotone_violation_m, thrust_violation_N; 0
    where met). ``matrix``: M of eq. 11.1. ``settings``: the limits as applied (thrust
    limit in N, the chord's peak radius, ...), the final TSR and ``feasible``.
    ``figures``: rows baseline / start / optimum with the objective, max thrust, rated wind
    speed, tip speed and max chord. ``constraints``: each constraint's limit, its value at
    the optimum and the margin (positive: met). ``stations``: r_m with chord and twist of
    the baseline, the start and the optimum. ``controls``: r_m, chord_m, twist_deg at the
    control points of the optimum.
    """

    case: Case
    start_case: Case
    objective: str
    history: pd.DataFrame
    figures: pd.DataFrame
    constraints: pd.DataFrame
    stations: pd.DataFrame
    controls: pd.DataFrame
    matrix: np.ndarray
    success: bool
    message: str
    iterations: int
    evaluations: int
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def gain(self) -> float:
        """Relative gain of the objective over the baseline (the case as given)."""
        f = self.figures.set_index("rotor")[self.objective_column]
        return float(f["optimum"] / f["baseline"] - 1.0)

    @property
    def objective_column(self) -> str:
        """The objective's column in ``figures`` and ``history``: aep_MWh or cp."""
        return _column(self.objective)


@dataclass(frozen=True)
class _Point:
    """One evaluation: the objective (AEP MWh or Cp), its gradient per station (chord,
    twist) and per TSR, the thrusts constrained (N) and their gradients."""

    value: float
    d_chord: np.ndarray
    d_twist: np.ndarray
    d_tsr: float
    thrust: np.ndarray
    thrust_d_chord: np.ndarray
    thrust_d_twist: np.ndarray
    thrust_d_tsr: np.ndarray
    extra: dict[str, float]


# --------------------------------------------------------------------------- evaluations


def _aep_point(case: Case, mean_wind: float, weibull_k: float,
               wind_speeds: np.ndarray | None) -> _Point:
    """AEP (MWh) and the thrust at each running wind speed, with their exact gradients
    (energy's power_curve(derivatives=True) and aep(...).gradients)."""
    from .operation import aep, power_curve

    curve = power_curve(case, wind_speeds, derivatives=True)
    res = aep(curve, mean_wind_m_s=mean_wind, weibull_k=weibull_k)
    if res.gradients is None or "gradients" not in curve.attrs:
        raise InternalError("the power curve carries no gradients")
    g = res.gradients["aep_MWh"]
    run = ~curve["parked"].to_numpy(dtype=bool)
    tg = curve.attrs["gradients"]["thrust_N"]
    n = case.blade.sections
    thrust = curve["thrust_N"].to_numpy(dtype=float)[run]
    omega_tip = curve["rotor_speed_rpm"].to_numpy(dtype=float).max() * math.pi / 30.0
    return _Point(
        float(res.aep_MWh), np.asarray(g["chord_m"], dtype=float).reshape(n),
        np.asarray(g["twist_deg"], dtype=float).reshape(n), float(g.get("optimal_tsr", 0.0)),
        thrust, np.asarray(tg["chord_m"], dtype=float)[run],
        np.asarray(tg["twist_deg"], dtype=float)[run],
        np.asarray(tg.get("optimal_tsr", np.zeros(curve.shape[0])), dtype=float)[run],
        {"aep_MWh": float(res.aep_MWh), "capacity_factor": float(res.capacity_factor),
         "max_thrust_N": float(thrust.max()) if thrust.size else 0.0,
         "rated_wind_speed_m_s": float(curve.attrs.get("rated_wind_speed_m_s") or np.nan),
         "tip_speed_m_s": omega_tip * case.rotor.tip_radius_m})


def _cp_point(case: Case) -> _Point:
    """Cp and thrust at the case's operating point with their exact gradients (grad's
    point_gradients); the TSR derivative through the rotor speed, omega = lambda V / R."""
    from .gradients import point_gradients

    op = case.operating
    pg = point_gradients(case, np.array([op.wind_speed_m_s]), np.array([op.omega_rad_s]),
                         np.array([op.pitch_deg]))
    # d/d lambda = d/d rpm x d rpm / d lambda, rpm = lambda V / R x 30 / pi
    rpm_per_tsr = op.wind_speed_m_s / case.rotor.tip_radius_m * 30.0 / math.pi
    gc, gt = pg.gradients["cp"], pg.gradients["thrust_N"]
    thrust = np.asarray(pg.values["thrust_N"], dtype=float).reshape(1)
    return _Point(
        float(np.asarray(pg.values["cp"]).reshape(-1)[0]),
        np.asarray(gc["chord_m"], dtype=float).reshape(-1),
        np.asarray(gc["twist_deg"], dtype=float).reshape(-1),
        float(np.asarray(gc["rotor_speed_rpm"]).reshape(-1)[0]) * rpm_per_tsr,
        thrust, np.asarray(gt["chord_m"], dtype=float).reshape(1, -1),
        np.asarray(gt["twist_deg"], dtype=float).reshape(1, -1),
        np.asarray(gt["rotor_speed_rpm"], dtype=float).reshape(1) * rpm_per_tsr,
        {"cp": float(np.asarray(pg.values["cp"]).reshape(-1)[0]),
         "power_W": float(np.asarray(pg.values["power_W"]).reshape(-1)[0]),
         "max_thrust_N": float(thrust.max()), "rated_wind_speed_m_s": np.nan,
         "tip_speed_m_s": op.omega_rad_s * case.rotor.tip_radius_m})


# --------------------------------------------------------------------------- the problem


def _num(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) \
        and math.isfinite(float(v))


def _positive(name: str, v: Any, unit: str) -> float | None:
    if v is None:
        return None
    if not (_num(v) and float(v) > 0):
        raise InputError(f"must be a number > 0 ({unit})", key=name, value=v)
    return float(v)


@dataclass
class _Problem:
    base: Case
    objective: str
    r: np.ndarray
    r_ctrl: np.ndarray
    M: np.ndarray
    optimize_tsr: bool
    tsr0: float
    mean_wind: float | None
    weibull_k: float
    wind_speeds: np.ndarray | None
    min_chord: float
    max_chord: float
    peak_index: int
    thrust_limit: float
    tsr_bounds: tuple[float, float]
    chord_scale: float
    twist_scale: float = 10.0
    #: the objective's value at the start (the objective is scaled by it)
    reference: float = 1.0
    cache: dict[bytes, _Point] = field(default_factory=dict)
    evaluations: int = 0

    @property
    def n(self) -> int:
        return self.r_ctrl.size

    # x = [chord controls / chord_scale, twist controls / twist_scale, (tsr / tsr0)]
    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        n = self.n
        tsr = float(x[2 * n]) * self.tsr0 if self.optimize_tsr else self.tsr0
        return x[:n] * self.chord_scale, x[n:2 * n] * self.twist_scale, tsr

    def join(self, chord_ctrl: np.ndarray, twist_ctrl: np.ndarray, tsr: float) -> np.ndarray:
        parts = [chord_ctrl / self.chord_scale, twist_ctrl / self.twist_scale]
        if self.optimize_tsr:
            parts.append(np.array([tsr / self.tsr0]))
        return np.concatenate(parts)

    def stations_at(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                   np.ndarray]:
        """Station chord and twist (eq. 11.1) and where each is inside its floor: SLSQP's
        line search may try a step past the linear constraints, where the spline gives a
        chord below CHORD_FLOOR x the smallest chord (or <= 0) or a twist past +-180 deg;
        such a trial blade is evaluated with those stations held at the floor (their
        derivative 0). A point that meets the constraints is never held."""
        cc, tc, _ = self.split(x)
        chord, twist = self.M @ cc, self.M @ tc
        floor = CHORD_FLOOR * self.min_chord
        c_ok, t_ok = chord >= floor, np.abs(twist) <= 180.0
        return np.where(c_ok, chord, floor), np.clip(twist, -180.0, 180.0), c_ok, t_ok

    def case_at(self, x: np.ndarray) -> Case:
        chord, twist, _, _ = self.stations_at(x)
        tsr = self.split(x)[2]
        return blade_case(self.base, chord, twist, tsr if self.optimize_tsr else None,
                          self.objective)

    def point(self, x: np.ndarray) -> _Point:
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self.cache:
            case = self.case_at(x)
            self.evaluations += 1
            self.cache[key] = (_aep_point(case, self.mean_wind, self.weibull_k,
                                          self.wind_speeds)
                               if self.objective == "aep" else _cp_point(case))
        return self.cache[key]

    # --- scaled objective and its gradient (eq. 11.2)
    def fun(self, x: np.ndarray) -> float:
        return -self.point(x).value / self.reference

    def jac(self, x: np.ndarray) -> np.ndarray:
        p = self.point(x)
        _, _, c_ok, t_ok = self.stations_at(x)
        parts = [((p.d_chord * c_ok) @ self.M) * self.chord_scale,
                 ((p.d_twist * t_ok) @ self.M) * self.twist_scale]
        if self.optimize_tsr:
            parts.append(np.array([p.d_tsr * self.tsr0]))
        return -np.concatenate(parts) / self.reference

    # --- constraints, g(x) >= 0
    def linear_rows(self) -> np.ndarray:
        """The linear constraints' matrix A (g = A x + b >= 0), with b from linear_offset."""
        n, M, s = self.n, self.M, self.chord_scale / self.max_chord
        rows = [-M * s, M * s]  # max chord, min chord
        D = M[1:] - M[:-1]  # chord(r_j+1) - chord(r_j)
        sign = np.where(np.arange(D.shape[0]) < self.peak_index, 1.0, -1.0)
        rows.append(D * sign[:, None] * s)
        A = np.vstack(rows)
        A = np.hstack([A, np.zeros((A.shape[0], n))])
        if self.optimize_tsr:
            A = np.hstack([A, np.zeros((A.shape[0], 1))])
        return A

    def linear_offset(self) -> np.ndarray:
        m = self.r.size
        return np.concatenate([np.full(m, 1.0), np.full(m, -self.min_chord / self.max_chord),
                               np.zeros(m - 1)])

    def thrust_fun(self, x: np.ndarray) -> np.ndarray:
        return 1.0 - self.point(x).thrust / self.thrust_limit

    def thrust_jac(self, x: np.ndarray) -> np.ndarray:
        p = self.point(x)
        _, _, c_ok, t_ok = self.stations_at(x)
        parts = [((p.thrust_d_chord * c_ok) @ self.M) * self.chord_scale,
                 ((p.thrust_d_twist * t_ok) @ self.M) * self.twist_scale]
        if self.optimize_tsr:
            parts.append(p.thrust_d_tsr[:, None] * self.tsr0)
        return -np.hstack(parts) / self.thrust_limit

    def violations(self, x: np.ndarray) -> dict[str, float]:
        """The worst violation of each constraint family, in its own unit (0: met)."""
        cc, _, _ = self.split(x)
        chord = self.M @ cc
        d = np.diff(chord)
        sign = np.where(np.arange(d.size) < self.peak_index, 1.0, -1.0)
        p = self.point(x)
        return {"chord_violation_m": float(max(0.0, (chord - self.max_chord).max(),
                                               (self.min_chord - chord).max())),
                "monotone_violation_m": float(max(0.0, (-(d * sign)).max() if d.size else 0.0)),
                "thrust_violation_N": float(max(0.0, (p.thrust - self.thrust_limit).max()))}


def blade_case(case: Case, chord_m: np.ndarray, twist_deg: np.ndarray, tsr: float | None,
               objective: str) -> Case:
    """``case`` with the blade's chord and twist replaced (m, deg, one per station) and,
    with ``tsr``, the controller's optimal TSR (objective aep) or the rotor speed omega =
    lambda V / R (objective cp)."""
    chord = np.asarray(chord_m, dtype=float)
    twist = np.asarray(twist_deg, dtype=float)
    if not (np.all(np.isfinite(chord)) and np.all(chord > 0) and np.all(np.isfinite(twist))
            and np.all(np.abs(twist) <= 180.0)):
        raise InternalError("the optimiser stepped to a blade outside its bounds "
                            f"(chord {chord.min():.4g}..{chord.max():.4g} m, twist "
                            f"{twist.min():.4g}..{twist.max():.4g} deg)")
    out = replace(case, blade=replace(case.blade, chord_m=chord, twist_deg=twist))
    if "solver_airfoils" in case.__dict__:  # the same polars (aspect ratio held): reuse them
        out.__dict__["solver_airfoils"] = case.__dict__["solver_airfoils"]
    if tsr is not None:
        if objective == "aep":
            out = replace(out, control=replace(out.control, optimal_tsr=float(tsr)))
        else:
            op = out.operating
            out = replace(out, operating=replace(
                op, omega_rad_s=float(tsr) * op.wind_speed_m_s / out.rotor.tip_radius_m))
    return out


# --------------------------------------------------------------------------- the optimiser


def optimize_blade(case: Case | str, objective: str = "aep", *,
                   mean_wind_m_s: float | None = None, weibull_k: float | None = None,
                   max_chord_m: float | None = None, min_chord_m: float | None = None,
                   max_thrust_N: float | None = None, thrust_ratio: float | None = None,
                   max_tip_speed_m_s: float | None = None,
                   control_points: int = DEFAULT_CONTROL_POINTS, optimize_tsr: bool = False,
                   max_chord_radius_m: float | None = None,
                   wind_speed_m_s: np.ndarray | None = None,
                   start: Case | None = None, max_iterations: int = DEFAULT_MAX_ITERATIONS,
                   ftol: float = DEFAULT_FTOL, restarts: int = DEFAULT_RESTARTS,
                   restart_rtol: float = RESTART_RTOL) -> OptimizationResult:
    """Optimise the chord and twist of ``case``'s blade (module docstring, eqs 11.1-11.3).

    Parameters
    ----------
    case: the baseline (a Case, a case file or a bundled name); a station blade, solved by
        the bracket solver. Its thrust is the reference of ``thrust_ratio``.
    objective: ``"aep"`` (annual energy under the case's ``[control]``: needs the table and
        a mean wind, ``mean_wind_m_s`` or the case's ``[site]``) or ``"cp"`` (the power
        coefficient at the case's operating point).
    mean_wind_m_s, weibull_k: the site (m/s; Weibull shape, default the case's [site] or 2).
    max_chord_m, min_chord_m: bounds on every station's chord (m; defaults: the starting
        blade's largest chord, and MIN_CHORD_FRACTION x the tip radius).
    max_thrust_N, thrust_ratio: the thrust limit (N), or that fraction of the baseline's
        (objective aep: its largest thrust on the power curve, at rated). Default: ratio 1.
    max_tip_speed_m_s: the tip speed limit (m/s).
    control_points: N control points of chord and of twist, 2 <= N <= stations.
    optimize_tsr: the optimal TSR of the controller (aep) or the operating TSR (cp) too.
    max_chord_radius_m: where the chord peaks (m; default the starting blade's largest chord).
    wind_speed_m_s: the power curve's wind speeds (default cut-in to cut-out by 0.5 m/s).
    start: a Case whose blade (chord, twist at the same stations) is the starting point,
        instead of ``case``'s own.
    max_iterations, ftol: SLSQP's settings (per run).
    restarts: SLSQP restarted from its own result (a fresh quasi-Newton Hessian) at most
        this many times, while a run gains more than ``restart_rtol`` of the starting
        objective: on the NREL 5-MW the first run stops where the root twist (through the
        spline) still gains 0.03 % of AEP.

    Returns
    -------
    OptimizationResult
        The optimised case, the start, the history, the figures before and after, each
        constraint's margin. ``success`` is False where SLSQP did not report success or the
        end point does not meet the constraints (``settings["feasible"]``); where it does
        not meet them the command line writes nothing and exits 2.
    """
    from scipy.optimize import minimize

    if isinstance(restarts, bool) or not isinstance(restarts, int) or not 0 <= restarts <= 20:
        raise InputError("must be a whole number in [0, 20]", key="restarts", value=restarts)
    if not (_num(restart_rtol) and 0 < restart_rtol < 1):
        raise InputError("must be a number in (0, 1)", key="restart_rtol", value=restart_rtol)
    baseline = case if isinstance(case, Case) else load_case(case)
    prob, base_point = _problem(baseline, objective, mean_wind_m_s, weibull_k, max_chord_m,
                                min_chord_m, max_thrust_N, thrust_ratio, max_tip_speed_m_s,
                                control_points, optimize_tsr, max_chord_radius_m,
                                wind_speed_m_s, start, max_iterations, ftol)
    first = prob.base if start is None else start
    cc0, *_ = np.linalg.lstsq(prob.M, first.blade.chord_m, rcond=None)
    tc0, *_ = np.linalg.lstsq(prob.M, first.blade.twist_deg, rcond=None)
    # a box on the controls wider than the stations' chord limits: the first and last
    # control radii are stations, and a bound that repeats a constraint there makes SLSQP's
    # subproblem degenerate (on the NREL 5-MW it stalled with the root chord at its minimum)
    lo_c = CONTROL_BOX_LOW * prob.min_chord / prob.chord_scale
    hi_c = CONTROL_BOX_HIGH * prob.max_chord / prob.chord_scale
    cc0 = np.clip(cc0, prob.min_chord, prob.max_chord * CONTROL_BOX_HIGH)
    x0 = prob.join(cc0, np.clip(tc0, *TWIST_BOUNDS_DEG), prob.tsr0)
    start_point = prob.point(x0)
    prob.reference = start_point.value if start_point.value > 0 else 1.0
    bounds = [(lo_c, hi_c)] * prob.n + [(TWIST_BOUNDS_DEG[0] / prob.twist_scale,
                                         TWIST_BOUNDS_DEG[1] / prob.twist_scale)] * prob.n
    if optimize_tsr:
        bounds.append((prob.tsr_bounds[0] / prob.tsr0, prob.tsr_bounds[1] / prob.tsr0))
    A, b = prob.linear_rows(), prob.linear_offset()
    constraints = [{"type": "ineq", "fun": lambda x: A @ x + b, "jac": lambda x: A},
                   {"type": "ineq", "fun": prob.thrust_fun, "jac": prob.thrust_jac}]
    rows: list[dict[str, Any]] = []
    seen: list[np.ndarray] = []
    run = [0]

    def record(x: np.ndarray) -> None:
        seen.append(np.array(x, dtype=float))
        p = prob.point(x)
        cc, _, tsr = prob.split(x)
        rows.append({"iteration": len(rows), "run": run[0],
                     "objective": -p.value / prob.reference,
                     _column(objective): p.value, "max_thrust_N": float(p.thrust.max()),
                     "tsr": tsr, "max_chord_m": float((prob.M @ cc).max()),
                     **prob.violations(x)})

    record(x0)
    x, nit, messages, success = x0, 0, [], False
    for k in range(restarts + 1):
        run[0] = k
        if k:  # a restart: the chords a hair inside their lower limit (see RESTART_NUDGE)
            x = x.copy()
            x[:prob.n] = np.maximum(x[:prob.n], prob.min_chord * (1 + RESTART_NUDGE)
                                    / prob.chord_scale)
            record(x)
        before = prob.fun(x)
        with np.errstate(all="ignore"):
            res = minimize(prob.fun, x, jac=prob.jac, method="SLSQP", bounds=bounds,
                           constraints=constraints, callback=record,
                           options={"maxiter": max_iterations, "ftol": ftol})
        x_new = np.asarray(res.x, dtype=float)
        # the last callback may have seen a trial step SLSQP then left: end at res.x
        if not np.array_equal(seen[-1], x_new):
            if rows[-1]["run"] == k and len(rows) > 1 and not np.array_equal(seen[-1], x):
                rows.pop()
                seen.pop()
            record(x_new)
        nit += int(res.nit)
        messages.append(str(res.message))
        success = bool(res.success)
        gained = before - prob.fun(x_new)
        feasible_now = min((A @ x_new + b).min(), prob.thrust_fun(x_new).min()) \
            >= -FEASIBILITY_TOL
        if feasible_now or min((A @ x + b).min(), prob.thrust_fun(x).min()) < -FEASIBILITY_TOL:
            x = x_new
        if not (gained > restart_rtol):  # SLSQP from its own result gains no more: done
            break
    for i, row in enumerate(rows):
        row["iteration"] = i
    end = prob.point(x)
    optimum = prob.case_at(x)
    start_case = prob.case_at(x0)
    cc, tc, tsr = prob.split(x)
    viol = prob.violations(x)
    g_lin = A @ x + b
    g_thr = prob.thrust_fun(x)
    feasible = bool(min(g_lin.min(), g_thr.min()) >= -FEASIBILITY_TOL)
    col = _column(objective)
    figures = pd.DataFrame([
        {"rotor": "baseline", col: base_point.value, **_figs(base_point, baseline)},
        {"rotor": "start", col: start_point.value, **_figs(start_point, start_case)},
        {"rotor": "optimum", col: end.value, **_figs(end, optimum)}])
    cons = _constraint_table(prob, x, end, optimum, max_tip_speed_m_s)
    stations = pd.DataFrame({"r_m": prob.r, "chord_baseline_m": baseline.blade.chord_m,
                             "twist_baseline_deg": baseline.blade.twist_deg,
                             "chord_start_m": start_case.blade.chord_m,
                             "twist_start_deg": start_case.blade.twist_deg,
                             "chord_m": optimum.blade.chord_m,
                             "twist_deg": optimum.blade.twist_deg})
    controls = pd.DataFrame({"r_m": prob.r_ctrl, "chord_m": cc, "twist_deg": tc})
    history = pd.DataFrame(rows)
    title = f"{baseline.title or 'rotor'}, blade optimised for {objective.upper()}"
    optimum = replace(optimum, title=title)
    settings = {"objective": objective, "mean_wind_m_s": prob.mean_wind,
                "weibull_k": prob.weibull_k, "max_chord_m": prob.max_chord,
                "min_chord_m": prob.min_chord, "thrust_limit_N": prob.thrust_limit,
                "max_tip_speed_m_s": max_tip_speed_m_s, "control_points": prob.n,
                "optimize_tsr": optimize_tsr, "max_chord_radius_m": float(prob.r[prob.peak_index]),
                "tsr": tsr, "feasible": feasible, **viol}
    return OptimizationResult(optimum, start_case, objective, history, figures, cons, stations,
                              controls, prob.M, success and feasible,
                              "; restarted: ".join(messages), nit, prob.evaluations, settings)


def _column(objective: str) -> str:
    return "aep_MWh" if objective == "aep" else "cp"


def _figs(p: _Point, case: Case) -> dict[str, float]:
    return {"max_thrust_N": p.extra["max_thrust_N"],
            "rated_wind_speed_m_s": p.extra["rated_wind_speed_m_s"],
            "tip_speed_m_s": p.extra["tip_speed_m_s"],
            "max_chord_m": float(case.blade.chord_m.max())}


def _constraint_table(prob: _Problem, x: np.ndarray, p: _Point, case: Case,
                      max_tip: float | None) -> pd.DataFrame:
    chord = case.blade.chord_m
    d = np.diff(chord)
    k = prob.peak_index
    rows = [
        {"constraint": "max chord (m)", "limit": prob.max_chord, "value": float(chord.max()),
         "margin": prob.max_chord - float(chord.max())},
        {"constraint": "min chord (m)", "limit": prob.min_chord, "value": float(chord.min()),
         "margin": float(chord.min()) - prob.min_chord},
        {"constraint": f"chord rising inboard of r = {prob.r[k]:.4g} m (least step, m)",
         "limit": 0.0, "value": float(d[:k].min()) if k else 0.0,
         "margin": float(d[:k].min()) if k else 0.0},
        {"constraint": f"chord falling outboard of r = {prob.r[k]:.4g} m (least fall, m)",
         "limit": 0.0, "value": float((-d[k:]).min()) if d[k:].size else 0.0,
         "margin": float((-d[k:]).min()) if d[k:].size else 0.0},
        {"constraint": "thrust (N)" + (", largest on the power curve" if prob.objective == "aep"
                                       else ", at the operating point"),
         "limit": prob.thrust_limit, "value": float(p.thrust.max()),
         "margin": prob.thrust_limit - float(p.thrust.max())}]
    if max_tip is not None:
        rows.append({"constraint": "tip speed (m/s)", "limit": max_tip,
                     "value": p.extra["tip_speed_m_s"],
                     "margin": max_tip - p.extra["tip_speed_m_s"]})
    return pd.DataFrame(rows)


def _problem(case: Case, objective: str, mean_wind: Any, weibull_k: Any, max_chord: Any,
             min_chord: Any, max_thrust: Any, thrust_ratio: Any, max_tip: Any,
             control_points: Any, optimize_tsr: bool, peak_radius: Any,
             wind_speeds: Any, start: Case | None, max_iterations: Any,
             ftol: Any) -> tuple[_Problem, _Point]:
    """Check every input (one InputError each) and set the problem up."""
    src = str(case.path or case.title or "case")
    if objective not in OBJECTIVES:
        raise InputError(f"must be one of: {', '.join(OBJECTIVES)}", key="objective",
                         value=objective)
    b = case.blade
    if b.layout != "stations" and b.sections < 2:
        raise InputError("the blade needs at least 2 stations to be optimised", source=src,
                         key="blade", value=b.sections)
    if case.model.solver != "bracket":
        raise InputError("derivatives need the bracket solver (the implicit function theorem "
                         "on Ning's residual); set model.solver = \"bracket\"", source=src,
                         key="model.solver", value=case.model.solver)
    if isinstance(control_points, bool) or not isinstance(control_points, (int, np.integer)) \
            or not 2 <= control_points <= b.sections:
        raise InputError(f"must be a whole number in [2, {b.sections}] (the blade's stations)",
                         key="control_points", value=control_points)
    if not (isinstance(max_iterations, int) and 1 <= max_iterations <= 10_000):
        raise InputError("must be a whole number in [1, 10000]", key="max_iterations",
                         value=max_iterations)
    if not (_num(ftol) and 0 < ftol < 1):
        raise InputError("must be a number in (0, 1)", key="ftol", value=ftol)
    max_thrust = _positive("max_thrust_N", max_thrust, "N")
    thrust_ratio = _positive("thrust_ratio", thrust_ratio, "a fraction of the baseline's thrust")
    if max_thrust is not None and thrust_ratio is not None:
        raise InputError("give max_thrust_N or thrust_ratio, not both", key="max_thrust_N",
                         value=max_thrust)
    max_tip = _positive("max_tip_speed_m_s", max_tip, "m/s")
    first = case if start is None else start
    if start is not None and (start.blade.sections != b.sections
                              or not np.allclose(start.blade.r_m, b.r_m, rtol=0, atol=1e-9)):
        raise InputError("the starting blade must have the case's stations", key="start",
                         show_value=False)
    R = case.rotor.tip_radius_m
    max_chord = _positive("max_chord_m", max_chord, "m")
    min_chord = min_chord_given = _positive("min_chord_m", min_chord, "m")
    if max_chord is None:
        max_chord = float(first.blade.chord_m.max())
    if min_chord is None:
        min_chord = MIN_CHORD_FRACTION * R
    if max_chord <= min_chord:
        raise InputError(f"the constraints cannot be met: the largest chord allowed is at or "
                         f"below the smallest chord allowed ({min_chord:g} m"
                         + (f", {100 * MIN_CHORD_FRACTION:g} % of the tip radius)"
                            if min_chord_given is None else ")"),
                         key="max_chord_m", value=max_chord)
    if peak_radius is None:
        peak_index = int(np.argmax(first.blade.chord_m))
    else:
        if not (_num(peak_radius) and b.r_m[0] <= peak_radius <= b.r_m[-1]):
            raise InputError(f"must be a radius within the stations, [{b.r_m[0]:g}, "
                             f"{b.r_m[-1]:g}] m", key="max_chord_radius_m", value=peak_radius)
        peak_index = int(np.argmin(np.abs(b.r_m - float(peak_radius))))
    # Viterna's aspect ratio held at the baseline's (see the module docstring)
    base = replace(case, model=replace(case.model, aspect_ratio=case.aspect_ratio))
    if start is not None:
        start = replace(start, model=base.model)
    W = None
    if objective == "aep":
        if case.control is None:
            raise InputError("objective aep needs the case's [control] table (rated_power_W, "
                             "cut-in and cut-out wind, rotor speed limits); see "
                             "templates/README.md", source=src, key="control")
        site = case.site
        if mean_wind is None and site is not None:
            mean_wind = site.mean_wind_m_s
        if mean_wind is None:
            raise InputError("objective aep needs the annual mean wind speed (--mean-wind, or "
                             "the case's [site] mean_wind_m_s)", key="mean_wind_m_s")
        if not (_num(mean_wind) and 0 < mean_wind <= 100):
            raise InputError("must be a number in (0, 100] m/s", key="mean_wind_m_s",
                             value=mean_wind)
        if weibull_k is None:
            weibull_k = site.weibull_k if site is not None else 2.0
        if not (_num(weibull_k) and 0.5 <= weibull_k <= 10):
            raise InputError("must be a number in [0.5, 10]", key="weibull_k", value=weibull_k)
        ctrl = case.control
        if max_tip is not None:
            cap = max_tip / R * 30.0 / math.pi
            if cap < ctrl.min_rotor_speed_rpm:
                raise InputError(f"the constraints cannot be met: the tip speed limit gives at "
                                 f"most {cap:.4g} rpm, below the controller's "
                                 f"min_rotor_speed_rpm {ctrl.min_rotor_speed_rpm:g}",
                                 key="max_tip_speed_m_s", value=max_tip)
            ctrl = replace(ctrl, max_rotor_speed_rpm=min(ctrl.max_rotor_speed_rpm, cap))
        if ctrl.optimal_tsr is None:
            from .operation import optimal_tsr

            ctrl = replace(ctrl, optimal_tsr=optimal_tsr(first if start is None else
                                                         replace(start, control=ctrl))[0])
        base = replace(base, control=ctrl)
        if start is not None:
            start = replace(start, control=ctrl)
        tsr0 = float(ctrl.optimal_tsr)
        if wind_speeds is not None:
            W = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
        tsr_bounds = TSR_BOUNDS
    else:
        op = case.operating
        tsr0 = case.tip_speed_ratio
        hi = min(TSR_BOUNDS[1], MAX_TIP_SPEED_RATIO)
        if max_tip is not None:
            hi = min(hi, max_tip / op.wind_speed_m_s)
            tip = op.omega_rad_s * R
            if not optimize_tsr and tip > max_tip:
                raise InputError(f"the constraints cannot be met: the operating point's tip "
                                 f"speed is {tip:.4g} m/s (chord and twist do not change it; "
                                 "optimise the TSR too, or lower the rotor speed)",
                                 key="max_tip_speed_m_s", value=max_tip)
            if hi < TSR_BOUNDS[0]:
                raise InputError(f"the constraints cannot be met: the tip speed limit allows a "
                                 f"TSR of at most {hi:.4g}, below {TSR_BOUNDS[0]:g}",
                                 key="max_tip_speed_m_s", value=max_tip)
            tsr0 = min(tsr0, hi)
        tsr_bounds = (TSR_BOUNDS[0], hi)
        if optimize_tsr:
            base = blade_case(base, base.blade.chord_m, base.blade.twist_deg, tsr0, "cp")
    # the baseline's own figures (the case as given, with the problem's controller)
    base_point = (_aep_point(base, float(mean_wind), float(weibull_k), W) if objective == "aep"
                  else _cp_point(base))
    limit = max_thrust if max_thrust is not None else \
        (1.0 if thrust_ratio is None else thrust_ratio) * base_point.extra["max_thrust_N"]
    r_ctrl = control_radii(b.r_m, int(control_points))
    prob = _Problem(base if start is None else replace(base, blade=start.blade), objective,
                    b.r_m.copy(), r_ctrl, interpolation_matrix(r_ctrl, b.r_m), optimize_tsr,
                    tsr0, None if mean_wind is None else float(mean_wind),
                    2.0 if weibull_k is None else float(weibull_k), W, float(min_chord),
                    float(max_chord), peak_index, float(limit), tsr_bounds,
                    chord_scale=float(max_chord))
    return prob, base_point


# --------------------------------------------------------------------------- the case file


def _airfoil_specs(case: Case) -> list[str]:
    """Each station's airfoil as a case file names it: a bundled name where the file is the
    bundled one, else the file's absolute path; ``nominal`` as it is."""
    from ..inputs.polars import resolve_airfoil_path
    from ..model.airfoil import NominalAirfoil

    b = case.blade
    if b.stations_file is not None and b.layout == "stations":
        base = Path(b.stations_file).parent
    else:
        base = case.path.parent if case.path is not None else Path.cwd()
    bundled = airfoils_dir().resolve()
    specs = []
    for j, name in enumerate(b.airfoil_names):
        af = b.airfoils[b.airfoil_index[j]]
        if isinstance(af, NominalAirfoil):
            specs.append("nominal")
            continue
        path = None
        source = getattr(af, "source", "") or ""
        for spec in (name, source, source.split(", AirfoilInfo table")[0],
                     source.split(" (")[0]):
            if not spec:
                continue
            try:
                path = resolve_airfoil_path(spec, base).resolve()
                break
            except InputError:
                continue
        if path is None:
            raise InputError("cannot write this case's airfoils into a case file (they are not "
                             "files: a windIO file's blended polars); optimise a case with a "
                             "station table or an OpenFAST deck", source=str(case.path or "case"),
                             key=f"station {j + 1}: airfoil", value=name)
        specs.append(path.name if path.parent == bundled else str(path))
    return specs


def _shortest(x: float) -> str:
    """The shortest text that reads back as the same float (Python's repr)."""
    return repr(float(x))


def _q(s: str) -> str:
    """A TOML basic string: JSON's escapes (quotes, backslashes, control characters) are
    TOML's, and DEL, which JSON leaves as it is, as \\u007f."""
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return _q(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    x = float(v)
    if not math.isfinite(x):
        raise InternalError(f"a case value is not finite: {x}")
    return repr(x)


def case_toml(case: Case, stations_name: str, comments: tuple[str, ...] = ()) -> str:
    """The TOML text of ``case`` with its blade in the station table ``stations_name``
    (beside the TOML file): every table the case holds, each value as the case has it."""
    rot, op, m = case.rotor, case.operating, case.model
    lines = [f"# {c}" for c in comments]
    lines += [f"title = {_q(case.title)}", "", "[rotor]", f"blades = {rot.blades}",
              f"tip_radius_m = {_toml_value(rot.tip_radius_m)}",
              f"hub_radius_m = {_toml_value(rot.hub_radius_m)}"]
    for key in ("precone_deg", "tilt_deg", "prebend_tip_m", "presweep_tip_m"):
        if getattr(rot, key) != 0:
            lines.append(f"{key} = {_toml_value(getattr(rot, key))}")
    if rot.hub_height_m is not None:
        lines.append(f"hub_height_m = {_toml_value(rot.hub_height_m)}")
    lines += ["", "[blade]", f"stations = {_q(stations_name)}"]
    if case.blade.reynolds is not None:
        lines.append(f"reynolds = {_toml_value(case.blade.reynolds)}")
    lines += ["", "[operating]", f"wind_speed_m_s = {_toml_value(op.wind_speed_m_s)}",
              f"omega_rad_s = {_toml_value(op.omega_rad_s)}",
              f"pitch_deg = {_toml_value(op.pitch_deg)}",
              f"air_density_kg_m3 = {_toml_value(op.air_density_kg_m3)}"]
    for key in ("yaw_deg", "shear_exponent"):
        if getattr(op, key) != 0:
            lines.append(f"{key} = {_toml_value(getattr(op, key))}")
    lines += ["", "[model]"]
    for key, value in m.__dict__.items():
        if value is not None:
            lines.append(f"{key} = {_toml_value(value)}")
    if case.control is not None:
        lines += ["", "[control]"]
        for key, value in case.control.__dict__.items():
            if value is None or (key == "drivetrain_efficiency"
                                 and case.control.drivetrain_losses is not None):
                continue
            lines.append(f"{key} = {_toml_value(value)}")
    if case.site is not None:
        lines += ["", "[site]"]
        for key, value in case.site.__dict__.items():
            if value is not None:
                lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def write_case(case: Case, path: str | Path, *, force: bool = False,
               comments: tuple[str, ...] = ()) -> Path:
    """Write ``case`` as a case file (TOML) and its station table (``<stem>_blade.csv``)
    beside it, which ``load_case`` and every command read back to the same case. Never
    replaces a file without ``force``; both files are written atomically, the checks
    before either is written."""
    path, csv_path = case_file_paths(path, force=force)
    b = case.blade
    stations = pd.DataFrame({"r_m": b.r_m, "chord_m": b.chord_m, "twist_deg": b.twist_deg,
                             "airfoil": _airfoil_specs(case)})
    if b.prebend_m is not None:
        stations["prebend_m"] = b.prebend_m
    if b.presweep_m is not None:
        stations["presweep_m"] = b.presweep_m
    text = case_toml(case, csv_path.name, comments)
    write_csv(stations, csv_path, force=force, float_format=_shortest)
    atomic_write_text(path, text, force=force)
    return path
