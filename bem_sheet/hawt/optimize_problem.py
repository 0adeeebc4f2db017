"""The blade-optimisation problem (docs/theory.md section 11, eqs. 11.1-11.3): its inputs
checked, the objective (AEP or Cp) and the thrust constraints evaluated with their exact
gradients, and the linear chord constraints, in the scaled variables SLSQP works on.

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
chord, a dependence the gradients leave out).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import InputError, InternalError
from ..model.case import MAX_TIP_SPEED_RATIO, Case
from ..model.constants import RAD_S_TO_RPM, RPM_TO_RAD_S
from .control import optimal_tsr, power_curve
from .energy import aep
from .gradients import point_gradients
from .parametrisation import blade_case, control_radii, interpolation_matrix

OBJECTIVES = ("aep", "cp")
#: Default smallest chord, as a fraction of the tip radius.
MIN_CHORD_FRACTION = 0.01
#: Trial blades of the line search hold a station's chord at least this fraction of the
#: smallest chord allowed (see BladeProblem.stations_at).
CHORD_FLOOR = 0.1
#: Box on the optimal TSR when it is a design variable.
TSR_BOUNDS = (2.0, 20.0)
#: The most work one optimisation may ask for, in units of one element solve of one
#: operating point with its gradients: about a minute of work, checked before any work
#: (:func:`check_work`; the measured cost of a unit is in benchmarks/README.md).
MAX_OPTIMIZE_WORK = 2_200_000
#: SLSQP's subproblem of an iteration costs about (m + n) n^2 operations (n variables, m
#: constraints, its dense least-squares); this many of them cost as much as one unit
#: (measured as benchmarks/README.md says).
SUBPROBLEM_OPERATIONS_PER_UNIT = 7_500


def objective_column(objective: str) -> str:
    """The objective's column in the result's tables: aep_MWh or cp."""
    return "aep_MWh" if objective == "aep" else "cp"


@dataclass(frozen=True)
class Evaluation:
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



def aep_evaluation(case: Case, mean_wind_m_s: float, weibull_k: float,
                   wind_speed_m_s: np.ndarray | None, refuse: bool = False) -> Evaluation:
    """AEP (MWh) and the thrust at each running wind speed, with their exact gradients
    (:func:`~bem_sheet.hawt.control.power_curve` with ``derivatives=True`` and
    :func:`~bem_sheet.hawt.energy.aep`'s gradients, eq. O16); ``mean_wind_m_s`` m/s, wind
    speeds m/s. A trial blade of the line search that never delivers power, or whose AEP
    is negative, is an answer (a value SLSQP steps back from); ``refuse``: refused as the
    power curve and the AEP refuse it (the baseline: the case as given)."""
    curve = power_curve(case, wind_speed_m_s, derivatives=True, refuse_no_power=refuse)
    res = aep(curve, mean_wind_m_s=mean_wind_m_s, weibull_k=weibull_k,
              allow_negative=not refuse)
    if res.gradients is None or "gradients" not in curve.attrs:
        raise InternalError("the power curve carries no gradients")
    g = res.gradients["aep_MWh"]
    run = ~curve["parked"].to_numpy(dtype=bool)
    tg = curve.attrs["gradients"]["thrust_N"]
    n = case.blade.sections
    thrust = curve["thrust_N"].to_numpy(dtype=float)[run]
    omega_tip = curve["rotor_speed_rpm"].to_numpy(dtype=float).max() * RPM_TO_RAD_S
    return Evaluation(
        float(res.aep_MWh), np.asarray(g["chord_m"], dtype=float).reshape(n),
        np.asarray(g["twist_deg"], dtype=float).reshape(n), float(g.get("optimal_tsr", 0.0)),
        thrust, np.asarray(tg["chord_m"], dtype=float)[run],
        np.asarray(tg["twist_deg"], dtype=float)[run],
        np.asarray(tg.get("optimal_tsr", np.zeros(curve.shape[0])), dtype=float)[run],
        {"aep_MWh": float(res.aep_MWh), "capacity_factor": float(res.capacity_factor),
         "max_thrust_N": float(thrust.max()) if thrust.size else 0.0,
         "rated_wind_speed_m_s": float(curve.attrs.get("rated_wind_speed_m_s") or np.nan),
         "tip_speed_m_s": omega_tip * case.rotor.tip_radius_m})


def cp_evaluation(case: Case) -> Evaluation:
    """Cp and thrust at the case's operating point with their exact gradients (grad's
    point_gradients); the TSR derivative through the rotor speed, omega = lambda V / R."""
    op = case.operating
    pg = point_gradients(case, np.array([op.wind_speed_m_s]), np.array([op.omega_rad_s]),
                         np.array([op.pitch_deg]))
    # d/d lambda = d/d rpm x d rpm / d lambda, rpm = lambda V / R x 30 / pi
    rpm_per_tsr = op.wind_speed_m_s / case.rotor.tip_radius_m * RAD_S_TO_RPM
    gc, gt = pg.gradients["cp"], pg.gradients["thrust_N"]
    thrust = np.asarray(pg.values["thrust_N"], dtype=float).reshape(1)
    return Evaluation(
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


def is_finite_number(v: Any) -> bool:
    """Whether ``v`` is a finite real number (not a bool)."""
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) \
        and math.isfinite(float(v))


def positive_or_none(name: str, v: Any, unit: str) -> float | None:
    """``v`` as a float > 0, or None; an InputError (key ``name``, in ``unit``) otherwise."""
    if v is None:
        return None
    if not (is_finite_number(v) and float(v) > 0):
        raise InputError(f"must be a number > 0 ({unit})", key=name, value=v)
    return float(v)


@dataclass
class BladeProblem:
    """The optimisation problem of :func:`~bem_sheet.hawt.optimize.optimize_blade` in
    scaled variables x = [chord controls / chord_scale, twist controls / twist_scale,
    (tsr / tsr0)]: the objective, its gradient (eq. 11.2) and the constraints (eq. 11.3,
    g(x) >= 0), each evaluation cached."""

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
    cache: dict[bytes, Evaluation] = field(default_factory=dict)
    evaluations: int = 0
    #: the thrust constraint's scale (N): the larger of the limit and the baseline's thrust,
    #: so that a limit far below the baseline's (1e-9 N) gives g of order one, not -1e15
    thrust_scale: float | None = None
    #: the most evaluations the work cap allows (check_work), None: no cap
    max_evaluations: int | None = None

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

    def point(self, x: np.ndarray) -> Evaluation:
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self.cache:
            if self.max_evaluations is not None and self.evaluations >= self.max_evaluations:
                raise WorkCapReached(self.evaluations)
            case = self.case_at(x)
            self.evaluations += 1
            self.cache[key] = (aep_evaluation(case, self.mean_wind, self.weibull_k,
                                              self.wind_speeds)
                               if self.objective == "aep" else cp_evaluation(case))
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
        """The linear constraints' matrix A (g = A x + b >= 0), with b from linear_offset.

        Each row is scaled to order one where it can be active: the max-chord rows as
        1 - chord / max_chord, the min-chord and monotone rows in units of chord_scale (the
        starting blade's largest chord, or max_chord when that is smaller). A max_chord far
        above the blade (1e6 m) then gives rows of about 1 that never bind, instead of
        every chord row shrunk by chord / max_chord (SLSQP stopped at the start)."""
        n, M = self.n, self.M
        rows = [-M * (self.chord_scale / self.max_chord), M]  # max chord, min chord
        D = M[1:] - M[:-1]  # chord(r_j+1) - chord(r_j)
        sign = np.where(np.arange(D.shape[0]) < self.peak_index, 1.0, -1.0)
        rows.append(D * sign[:, None])
        A = np.vstack(rows)
        A = np.hstack([A, np.zeros((A.shape[0], n))])
        if self.optimize_tsr:
            A = np.hstack([A, np.zeros((A.shape[0], 1))])
        return A

    def linear_offset(self) -> np.ndarray:
        m = self.r.size
        return np.concatenate([np.full(m, 1.0), np.full(m, -self.min_chord / self.chord_scale),
                               np.zeros(m - 1)])

    @property
    def thrust_reference(self) -> float:
        return self.thrust_scale or self.thrust_limit

    def thrust_fun(self, x: np.ndarray) -> np.ndarray:
        return (self.thrust_limit - self.point(x).thrust) / self.thrust_reference

    def thrust_jac(self, x: np.ndarray) -> np.ndarray:
        p = self.point(x)
        _, _, c_ok, t_ok = self.stations_at(x)
        parts = [((p.thrust_d_chord * c_ok) @ self.M) * self.chord_scale,
                 ((p.thrust_d_twist * t_ok) @ self.M) * self.twist_scale]
        if self.optimize_tsr:
            parts.append(p.thrust_d_tsr[:, None] * self.tsr0)
        return -np.hstack(parts) / self.thrust_reference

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



def iteration_work(case: Case, objective: str, control_points: int, optimize_tsr: bool,
                   wind_points: int) -> tuple[float, str]:
    """The work of one SLSQP iteration (units of :data:`MAX_OPTIMIZE_WORK`) and how it is
    made up: the evaluation, stations x sectors x operating points (``wind_points`` of the
    power curve for objective aep, 1 for cp), and SLSQP's subproblem, (m + n) n^2 /
    SUBPROBLEM_OPERATIONS_PER_UNIT with n = 2 control points (+ the TSR) and m = 3
    stations + the thrust constraints."""
    S, k = case.blade.sections, case.sectors
    P = wind_points if objective == "aep" else 1
    n = 2 * int(control_points) + (1 if optimize_tsr else 0)
    m = 3 * S + P
    per = S * k * P + (m + n) * n ** 2 / SUBPROBLEM_OPERATIONS_PER_UNIT
    return per, (f"{S} stations x {k} sectors x {P} operating points, and SLSQP's "
                 f"subproblem of {n} variables and {m} constraints")


class WorkCapReached(Exception):
    """Raised by :meth:`BladeProblem.point` past its ``max_evaluations``: the optimiser
    stops where it is (its last iterate), as at its iteration limit."""


def check_work(case: Case, objective: str, control_points: int, optimize_tsr: bool,
               wind_speed_m_s: Any, iterations: int, key: str = "max_total_iterations"
               ) -> tuple[int, int]:
    """Refuse, before any work, an optimisation of more than :data:`MAX_OPTIMIZE_WORK`:
    ``iterations`` SLSQP iterations (its runs together) x :func:`iteration_work` (``key``
    names the iterations in the message). Returns (the most iterations that fit, the most
    evaluations the rest of the cap allows after the iterations' subproblems: at least
    ``iterations``, and held to by :meth:`BladeProblem.point`, since a line search may
    evaluate more than once an iteration)."""
    from .control import curve_wind_speeds

    P = curve_wind_speeds(case, wind_speed_m_s).size if objective == "aep" else 1
    per, parts = iteration_work(case, objective, control_points, optimize_tsr, P)
    evaluation = case.blade.sections * case.sectors * P
    fit = int(MAX_OPTIMIZE_WORK // per)
    if fit < 1:
        raise InputError(f"one SLSQP iteration is {per:,.0f} units of work ({parts}); at "
                         f"most {MAX_OPTIMIZE_WORK:,} for the whole optimisation, checked "
                         "before it starts; allowed: fewer control points or stations",
                         key="control_points", value=control_points)
    if iterations > fit:
        raise InputError(f"{iterations:,} SLSQP iterations of {per:,.0f} units of work each "
                         f"({parts}) are {iterations * per:,.0f}; at most "
                         f"{MAX_OPTIMIZE_WORK:,}, checked before the work starts; allowed: at "
                         f"most {fit:,} iterations here", key=key, value=iterations)
    return fit, int((MAX_OPTIMIZE_WORK - iterations * (per - evaluation)) // evaluation)


def build_blade_problem(case: Case, objective: str, mean_wind_m_s: Any, weibull_k: Any,
                        max_chord_m: Any, min_chord_m: Any, max_thrust_N: Any,
                        thrust_ratio: Any, max_tip_speed_m_s: Any, control_points: Any,
                        optimize_tsr: bool, max_chord_radius_m: Any, wind_speed_m_s: Any,
                        start: Case | None, max_iterations: Any, ftol: Any,
                        total_iterations: Any = None) -> tuple[BladeProblem, Evaluation]:
    """Check every input (one InputError each) and set the problem up: the problem and the
    baseline's own evaluation (the case as given, with the problem's controller). The
    arguments are :func:`~bem_sheet.hawt.optimize.optimize_blade`'s; ``total_iterations``
    (its runs' iterations together), when given, is held to :func:`check_work` before any
    evaluation."""
    mean_wind, max_chord, min_chord = mean_wind_m_s, max_chord_m, min_chord_m
    max_thrust, max_tip, peak_radius = max_thrust_N, max_tip_speed_m_s, max_chord_radius_m
    wind_speeds = wind_speed_m_s
    src = str(case.path or case.title or "case")
    max_thrust, thrust_ratio, max_tip = _check_settings(
        case, src, objective, control_points, max_iterations, ftol, max_thrust, thrust_ratio,
        max_tip)
    budget = None
    if total_iterations is not None:
        if isinstance(total_iterations, bool) or not isinstance(total_iterations, int) \
                or total_iterations < 1:
            raise InputError("must be a whole number >= 1", key="max_total_iterations",
                             value=total_iterations)
        if objective == "cp" or case.control is not None:  # (aep without it: refused below)
            budget = check_work(case, objective, int(control_points), optimize_tsr,
                                wind_speeds, total_iterations)[1]
    b = case.blade
    first = case if start is None else start
    if start is not None and (start.blade.sections != b.sections
                              or not np.allclose(start.blade.r_m, b.r_m, rtol=0, atol=1e-9)):
        raise InputError("the starting blade must have the case's stations", key="start",
                         show_value=False)
    max_chord, min_chord, peak_index = _chord_limits(case, first, max_chord, min_chord,
                                                     peak_radius)
    # Viterna's aspect ratio held at the baseline's (see the module docstring)
    base = replace(case, model=replace(case.model, aspect_ratio=case.aspect_ratio))
    if start is not None:
        start = replace(start, model=base.model)
    if objective == "aep":
        base, start, tsr0, W, tsr_bounds, mean_wind, weibull_k = _aep_setup(
            case, src, base, start, first, mean_wind, weibull_k, max_tip, wind_speeds)
    else:
        W = None
        base, tsr0, tsr_bounds = _cp_setup(case, base, max_tip, optimize_tsr)
    # the baseline's own figures (the case as given, with the problem's controller)
    base_point = (aep_evaluation(base, float(mean_wind), float(weibull_k), W, refuse=True)
                  if objective == "aep"
                  else cp_evaluation(base))
    limit = max_thrust if max_thrust is not None else \
        (1.0 if thrust_ratio is None else thrust_ratio) * base_point.extra["max_thrust_N"]
    r_ctrl = control_radii(b.r_m, int(control_points))
    prob = BladeProblem(base if start is None else replace(base, blade=start.blade), objective,
                        b.r_m.copy(), r_ctrl, interpolation_matrix(r_ctrl, b.r_m), optimize_tsr,
                        tsr0, None if mean_wind is None else float(mean_wind),
                        2.0 if weibull_k is None else float(weibull_k), W, float(min_chord),
                        float(max_chord), peak_index, float(limit), tsr_bounds,
                        chord_scale=min(float(max_chord), float(first.blade.chord_m.max())),
                        thrust_scale=max(float(limit), base_point.extra["max_thrust_N"]),
                        max_evaluations=budget)
    return prob, base_point


def _check_settings(case: Case, src: str, objective: str, control_points: Any,
                    max_iterations: Any, ftol: Any, max_thrust: Any, thrust_ratio: Any,
                    max_tip: Any) -> tuple[float | None, float | None, float | None]:
    """The settings' checks; returns (max_thrust, thrust_ratio, max_tip) as floats or None."""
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
    if not (is_finite_number(ftol) and 0 < ftol < 1):
        raise InputError("must be a number in (0, 1)", key="ftol", value=ftol)
    max_thrust = positive_or_none("max_thrust_N", max_thrust, "N")
    thrust_ratio = positive_or_none("thrust_ratio", thrust_ratio, "a fraction of the baseline's thrust")
    if max_thrust is not None and thrust_ratio is not None:
        raise InputError("give max_thrust_N or thrust_ratio, not both", key="max_thrust_N",
                         value=max_thrust)
    max_tip = positive_or_none("max_tip_speed_m_s", max_tip, "m/s")
    return max_thrust, thrust_ratio, max_tip


def _chord_limits(case: Case, first: Case, max_chord: Any, min_chord: Any, peak_radius: Any
                  ) -> tuple[float, float, int]:
    """The chord limits (m) and the station index where the chord peaks."""
    b = case.blade
    R = case.rotor.tip_radius_m
    max_chord = positive_or_none("max_chord_m", max_chord, "m")
    min_chord = min_chord_given = positive_or_none("min_chord_m", min_chord, "m")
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
        if not (is_finite_number(peak_radius) and b.r_m[0] <= peak_radius <= b.r_m[-1]):
            raise InputError(f"must be a radius within the stations, [{b.r_m[0]:g}, "
                             f"{b.r_m[-1]:g}] m", key="max_chord_radius_m", value=peak_radius)
        peak_index = int(np.argmin(np.abs(b.r_m - float(peak_radius))))
    return max_chord, min_chord, peak_index


def _aep_setup(case: Case, src: str, base: Case, start: Case | None, first: Case,
               mean_wind: Any, weibull_k: Any, max_tip: float | None, wind_speeds: Any
               ) -> tuple[Case, Case | None, float, np.ndarray | None, tuple[float, float],
                          Any, Any]:
    """Objective aep: the site, the controller (its rotor speed capped by the tip speed
    limit, its optimal TSR found where not given). Returns (base, start, tsr0, wind speeds,
    TSR bounds, mean wind, Weibull k)."""
    W = None
    R = case.rotor.tip_radius_m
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
    if not (is_finite_number(mean_wind) and 0 < mean_wind <= 100):
        raise InputError("must be a number in (0, 100] m/s", key="mean_wind_m_s",
                         value=mean_wind)
    if weibull_k is None:
        weibull_k = site.weibull_k if site is not None else 2.0
    if not (is_finite_number(weibull_k) and 0.5 <= weibull_k <= 10):
        raise InputError("must be a number in [0.5, 10]", key="weibull_k", value=weibull_k)
    ctrl = case.control
    if max_tip is not None:
        cap = max_tip / R * RAD_S_TO_RPM
        if cap < ctrl.min_rotor_speed_rpm:
            raise InputError(f"the constraints cannot be met: the tip speed limit gives at "
                             f"most {cap:.4g} rpm, below the controller's "
                             f"min_rotor_speed_rpm {ctrl.min_rotor_speed_rpm:g}",
                             key="max_tip_speed_m_s", value=max_tip)
        ctrl = replace(ctrl, max_rotor_speed_rpm=min(ctrl.max_rotor_speed_rpm, cap))
    if ctrl.optimal_tsr is None:
        ctrl = replace(ctrl, optimal_tsr=optimal_tsr(first if start is None else
                                                     replace(start, control=ctrl))[0])
    base = replace(base, control=ctrl)
    if start is not None:
        start = replace(start, control=ctrl)
    tsr0 = float(ctrl.optimal_tsr)
    if wind_speeds is not None:
        W = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    tsr_bounds = TSR_BOUNDS
    return base, start, tsr0, W, tsr_bounds, mean_wind, weibull_k


def _cp_setup(case: Case, base: Case, max_tip: float | None, optimize_tsr: bool
              ) -> tuple[Case, float, tuple[float, float]]:
    """Objective cp: the TSR and its bounds (the tip speed limit's). Returns (base, tsr0,
    TSR bounds)."""
    R = case.rotor.tip_radius_m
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
    return base, tsr0, tsr_bounds
