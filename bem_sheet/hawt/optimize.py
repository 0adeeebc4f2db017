"""Blade optimisation with exact gradients (docs/theory.md section 11): the driver.

:func:`optimize_blade` shapes a blade's chord and twist (and, optionally, the controller's
optimal tip speed ratio) for the annual energy (``objective="aep"``: the power curve under
the case's ``[control]``, :func:`~bem_sheet.hawt.control.power_curve`, and the IEC bin
formula, :func:`~bem_sheet.hawt.energy.aep`) or for the power coefficient at the case's
operating point (``objective="cp"``), by scipy's SLSQP fed the exact gradients of
:mod:`bem_sheet.hawt.gradients` (implicit differentiation of the BEM residual) and of the
power curve's ``derivatives=True``. No finite differences.

The design variables (eq. 11.1) are in :mod:`bem_sheet.hawt.parametrisation`, the problem
(objective, constraints of eq. 11.3) in :mod:`bem_sheet.hawt.optimize_problem`;
:func:`bem_sheet.inputs.case_writer.write_case` writes the optimised case as TOML and CSV
that every command reads.

References
----------
.. [1] D. Kraft, "A software package for sequential quadratic programming", DFVLR-FB 88-28
   (1988) (SLSQP).
.. [2] S. A. Ning, "A simple solution method for the blade element momentum equations with
   guaranteed convergence", Wind Energy 17 (2014) 1327-1345.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from ..deprecation import moved_names
from ..errors import InputError
from ..model.case import Case
from .optimize_problem import (
    BladeProblem,
    Evaluation,
    WorkCapReached,
    build_blade_problem,
    is_finite_number,
    objective_column,
)

#: Default number of control points of chord and twist each.
DEFAULT_CONTROL_POINTS = 6
#: Box on the chord control values, as fractions of the smallest and largest chord allowed.
CONTROL_BOX_LOW, CONTROL_BOX_HIGH = 0.5, 1.5
#: Box on the twist control values (deg): a safeguard for the line search only.
TWIST_BOUNDS_DEG = (-30.0, 90.0)
#: SLSQP's stopping tolerance on the scaled objective (AEP / AEP_start), and its iterations
#: per run.
DEFAULT_FTOL = 1e-10
DEFAULT_MAX_ITERATIONS = 100
#: SLSQP runs from its own result again while a run gains more than this (relative to
#: the start's objective), at most DEFAULT_RESTARTS times. A run that gains little is no
#: sign the next will not (the objective's polar kinks slow SLSQP in a valley).
DEFAULT_RESTARTS = 3
RESTART_RTOL = 1e-6
#: A restart moves chord controls at the smallest chord this fraction inside it: SLSQP
#: restarted exactly on that bound (where a station limit and the monotone chord meet) stops
#: again at once; a hair inside it, it goes on.
RESTART_NUDGE = 1e-4
#: Scaled constraint values above -FEASIBILITY_TOL count as met (SLSQP's own accuracy).
FEASIBILITY_TOL = 1e-6
#: SLSQP's exit modes that end a run with a point to keep: 0 converged, 9 the iteration
#: limit. Every other mode (4 incompatible constraints, 8 a positive directional derivative
#: in the line search, ...) is a failure whose point is never written as an optimum.
SLSQP_ENDS = {0: "converged", 9: "iteration limit"}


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
    control points of the optimum. Its repr is a summary (the objective at the baseline and
    the optimum, the gain, iterations, evaluations, success); in a notebook a small table
    (``_repr_html_``).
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
        return objective_column(self.objective)

    def summary(self) -> dict[str, Any]:
        """The objective (aep or cp), its unit (MWh or -), its value at the baseline and at
        the optimum, the gain, SLSQP's iterations and evaluations, success and its message."""
        f = self.figures.set_index("rotor")[self.objective_column]
        return {"objective": self.objective,
                "unit": "MWh" if self.objective_column == "aep_MWh" else "",
                "baseline": float(f["baseline"]), "optimum": float(f["optimum"]),
                "gain": self.gain, "iterations": self.iterations,
                "evaluations": self.evaluations, "success": self.success,
                "message": self.message}

    def __repr__(self) -> str:
        s = self.summary()
        unit = f" {s['unit']}" if s["unit"] else ""
        return (f"OptimizationResult({s['objective']}: {s['baseline']:.6g}{unit} -> "
                f"{s['optimum']:.6g}{unit} ({s['gain']:+.3%}), {s['iterations']} iterations, "
                f"{s['evaluations']} evaluations, success {s['success']})")

    def _repr_html_(self) -> str:
        s = self.summary()
        unit = f" {s['unit']}" if s["unit"] else ""
        rows = [("objective", s["objective"]), ("baseline", f"{s['baseline']:.6g}{unit}"),
                ("optimum", f"{s['optimum']:.6g}{unit}"), ("gain", f"{s['gain']:+.3%}"),
                ("iterations", str(s["iterations"])), ("evaluations", str(s["evaluations"])),
                ("success", str(s["success"])), ("message", s["message"])]
        body = "".join(f"<tr><th>{k}</th><td>{html.escape(v)}</td></tr>" for k, v in rows)
        return f"<table><caption>OptimizationResult</caption>{body}</table>"



def optimize_blade(case: Case, objective: str = "aep", *,
                   mean_wind_m_s: float | None = None, weibull_k: float | None = None,
                   max_chord_m: float | None = None, min_chord_m: float | None = None,
                   max_thrust_N: float | None = None, thrust_ratio: float | None = None,
                   max_tip_speed_m_s: float | None = None,
                   control_points: int = DEFAULT_CONTROL_POINTS, optimize_tsr: bool = False,
                   max_chord_radius_m: float | None = None,
                   wind_speed_m_s: np.ndarray | None = None,
                   start: Case | None = None, max_iterations: int = DEFAULT_MAX_ITERATIONS,
                   ftol: float = DEFAULT_FTOL, restarts: int = DEFAULT_RESTARTS,
                   restart_rtol: float = RESTART_RTOL,
                   max_total_iterations: int | None = None) -> OptimizationResult:
    """Optimise the chord and twist of ``case``'s blade (docs/theory.md section 11, eqs.
    11.1-11.3; the problem in :mod:`bem_sheet.hawt.optimize_problem`).

    Parameters
    ----------
    case : Case
        The baseline (:func:`bem_sheet.api.optimize_blade` also takes a case file or a
        bundled name): a station blade, solved by the bracket solver. Its thrust is the
        reference of ``thrust_ratio``.
    objective : {"aep", "cp"}
        The annual energy under the case's ``[control]`` (needs the table and a mean wind,
        ``mean_wind_m_s`` or the case's ``[site]``; eq. O5), or the power coefficient at
        the case's operating point (eq. 3.8).
    mean_wind_m_s : float, optional
        The site's annual mean wind speed (m/s).
    weibull_k : float, optional
        The Weibull shape (-); default the case's ``[site]``, or 2.
    max_chord_m, min_chord_m : float, optional
        Bounds on every station's chord (m); defaults the starting blade's largest chord,
        and :data:`~bem_sheet.hawt.optimize_problem.MIN_CHORD_FRACTION` x the tip radius.
    max_thrust_N : float, optional
        The thrust limit (N).
    thrust_ratio : float, optional
        Or the limit as that fraction of the baseline's thrust (objective aep: its largest
        on the power curve, at rated). Default: ratio 1.
    max_tip_speed_m_s : float, optional
        The tip speed limit (m/s).
    control_points : int
        N control points of chord and of twist, 2 <= N <= stations (eq. 11.1).
    optimize_tsr : bool
        The optimal TSR of the controller (aep) or the operating TSR (cp) too.
    max_chord_radius_m : float, optional
        Where the chord peaks (m); default the starting blade's largest chord.
    wind_speed_m_s : array_like, optional
        The power curve's wind speeds (m/s); default cut-in to cut-out by 0.5 m/s.
    start : Case, optional
        A case whose blade (chord, twist at the same stations) starts, not ``case``'s.
    max_iterations : int
        SLSQP's iterations per run.
    max_total_iterations : int, optional
        SLSQP's iterations of all runs together (default ``max_iterations`` x (``restarts``
        + 1); the command line's --max-iterations); their work is capped before any work
        (:func:`~bem_sheet.hawt.optimize_problem.check_work`).
    ftol : float
        SLSQP's stopping tolerance on the scaled objective.
    restarts : int
        At most this many SLSQP restarts from its own result (a fresh quasi-Newton Hessian)
        while a run gains more than ``restart_rtol`` of the starting objective.
    restart_rtol : float
        That relative gain, in (0, 1).

    Returns
    -------
    OptimizationResult
        The optimised case, the start, the history, the figures before and after, each
        constraint's margin. ``success`` is False where SLSQP did not report success or the
        end point does not meet the constraints (``settings["feasible"]``); where it does
        not meet them the command line writes nothing and exits 2.

    References
    ----------
    .. [1] S. A. Ning, "A simple solution method for the blade element momentum equations
       with guaranteed convergence", Wind Energy 17 (2014) 1327-1345 (its residual's
       derivatives, docs/theory.md section 10).
    .. [2] IEC 61400-12-1:2017, sec. 9.3 (the annual energy, docs/theory.md eq. O5).
    """
    total = _total_iterations(restarts, restart_rtol, max_iterations, max_total_iterations)
    prob, base_point = build_blade_problem(
        case, objective, mean_wind_m_s, weibull_k, max_chord_m, min_chord_m, max_thrust_N,
        thrust_ratio, max_tip_speed_m_s, control_points, optimize_tsr, max_chord_radius_m,
        wind_speed_m_s, start, max_iterations, ftol, total)
    x0, bounds = _starting_point(prob, prob.base if start is None else start, optimize_tsr)
    start_point = prob.point(x0)
    prob.reference = start_point.value if start_point.value > 0 else 1.0
    A, b = prob.linear_rows(), prob.linear_offset()
    x, rows, nit, messages, outcome = _slsqp_runs(prob, x0, bounds, A, b, objective,
                                                  max_iterations, ftol, restarts, restart_rtol,
                                                  total)
    for i, row in enumerate(rows):
        row["iteration"] = i
    end = prob.point(x)
    optimum = prob.case_at(x)
    start_case = prob.case_at(x0)
    cc, tc, tsr = prob.split(x)
    viol = prob.violations(x)
    feasible = _meets(prob, A, b, x)
    col = objective_column(objective)
    figures = pd.DataFrame([
        {"rotor": "baseline", col: base_point.value, **_figs(base_point, case)},
        {"rotor": "start", col: start_point.value, **_figs(start_point, start_case)},
        {"rotor": "optimum", col: end.value, **_figs(end, optimum)}])
    cons = _constraint_table(prob, x, end, optimum, max_tip_speed_m_s)
    stations = _stations_table(prob, case, start_case, optimum)
    controls = pd.DataFrame({"r_m": prob.r_ctrl, "chord_m": cc, "twist_deg": tc})
    history = pd.DataFrame(rows)
    title = f"{case.title or 'rotor'}, blade optimised for {objective.upper()}"
    optimum = replace(optimum, title=title)
    settings = {"objective": objective, "mean_wind_m_s": prob.mean_wind,
                "weibull_k": prob.weibull_k, "max_chord_m": prob.max_chord,
                "min_chord_m": prob.min_chord, "thrust_limit_N": prob.thrust_limit,
                "max_tip_speed_m_s": max_tip_speed_m_s, "control_points": prob.n,
                "optimize_tsr": optimize_tsr, "max_chord_radius_m": float(prob.r[prob.peak_index]),
                "tsr": tsr, "feasible": feasible, "outcome": outcome,
                "max_iterations": max_iterations, "max_total_iterations": total,
                "restarts": restarts, **viol}
    return OptimizationResult(optimum, start_case, objective, history, figures, cons, stations,
                              controls, prob.M, outcome == "converged" and feasible,
                              "; restarted: ".join(messages), nit, prob.evaluations, settings)




def _total_iterations(restarts: Any, restart_rtol: Any, max_iterations: Any,
                      max_total_iterations: Any) -> Any:
    """The restarts' settings checked; the runs' iterations together (default
    max_iterations x (restarts + 1); checked with the other settings)."""
    if isinstance(restarts, bool) or not isinstance(restarts, int) or not 0 <= restarts <= 20:
        raise InputError("must be a whole number in [0, 20]", key="restarts", value=restarts)
    if not (is_finite_number(restart_rtol) and 0 < restart_rtol < 1):
        raise InputError("must be a number in (0, 1)", key="restart_rtol", value=restart_rtol)
    if max_total_iterations is None and isinstance(max_iterations, int):
        return max_iterations * (restarts + 1)
    return max_total_iterations


def _stations_table(prob: BladeProblem, baseline: Case, start_case: Case, optimum: Case
                    ) -> pd.DataFrame:
    """r_m with chord and twist of the baseline, the start and the optimum."""
    return pd.DataFrame({"r_m": prob.r, "chord_baseline_m": baseline.blade.chord_m,
                         "twist_baseline_deg": baseline.blade.twist_deg,
                         "chord_start_m": start_case.blade.chord_m,
                         "twist_start_deg": start_case.blade.twist_deg,
                         "chord_m": optimum.blade.chord_m, "twist_deg": optimum.blade.twist_deg})


def _starting_point(prob: BladeProblem, first: Case, optimize_tsr: bool
                    ) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """The start x0 (the controls fitted to ``first``'s stations by least squares) and the
    box on the scaled variables."""
    cc0, *_ = np.linalg.lstsq(prob.M, first.blade.chord_m, rcond=None)
    tc0, *_ = np.linalg.lstsq(prob.M, first.blade.twist_deg, rcond=None)
    # a box on the controls wider than the stations' chord limits: the first and last
    # control radii are stations, and a bound that repeats a constraint there makes SLSQP's
    # subproblem degenerate (on the NREL 5-MW it stalled with the root chord at its minimum)
    # (and no wider than CONTROL_BOX_HIGH x the tip radius: a max_chord of 1e308 m is no box)
    lo_c = CONTROL_BOX_LOW * prob.min_chord / prob.chord_scale
    top = min(prob.max_chord, prob.base.rotor.tip_radius_m)
    hi_c = CONTROL_BOX_HIGH * top / prob.chord_scale
    cc0 = np.clip(cc0, prob.min_chord, top * CONTROL_BOX_HIGH)
    x0 = prob.join(cc0, np.clip(tc0, *TWIST_BOUNDS_DEG), prob.tsr0)
    bounds = [(lo_c, hi_c)] * prob.n + [(TWIST_BOUNDS_DEG[0] / prob.twist_scale,
                                         TWIST_BOUNDS_DEG[1] / prob.twist_scale)] * prob.n
    if optimize_tsr:
        bounds.append((prob.tsr_bounds[0] / prob.tsr0, prob.tsr_bounds[1] / prob.tsr0))
    return x0, bounds


def _slsqp_runs(prob: BladeProblem, x0: np.ndarray, bounds: list[tuple[float, float]],
                A: np.ndarray, b: np.ndarray, objective: str, max_iterations: int, ftol: float,
                restarts: int, restart_rtol: float, total_iterations: int
                ) -> tuple[np.ndarray, list[dict[str, Any]], int, list[str], str]:
    """SLSQP from ``x0``, restarted from its own result while a run gains more than
    ``restart_rtol`` (at most ``restarts`` times), ``max_iterations`` SLSQP iterations a
    run and ``total_iterations`` in all. Returns (x, the history's rows, the
    iterations, SLSQP's messages, the outcome: "converged", "iteration limit" (the last
    run's end) or "failed" (the first run failed: x is the start))."""
    from scipy.optimize import minimize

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
                     objective_column(objective): p.value, "max_thrust_N": float(p.thrust.max()),
                     "tsr": tsr, "max_chord_m": float((prob.M @ cc).max()),
                     **prob.violations(x)})

    def feasible(x: np.ndarray) -> bool:
        return _meets(prob, A, b, x)

    record(x0)
    x, nit, messages = x0, 0, []
    ended: tuple[np.ndarray, str] | None = None  # the last run that ended: (x, outcome)
    for k in range(restarts + 1):
        if nit >= total_iterations:  # the runs' iterations together
            break
        run[0] = k
        try:
            if k:  # a restart: the chords a hair inside their lower limit (RESTART_NUDGE)
                x = x.copy()
                x[:prob.n] = np.maximum(x[:prob.n], prob.min_chord * (1 + RESTART_NUDGE)
                                        / prob.chord_scale)
                record(x)
            before = prob.fun(x)
            with np.errstate(all="ignore"):
                res = minimize(prob.fun, x, jac=prob.jac, method="SLSQP", bounds=bounds,
                               constraints=constraints, callback=record,
                               options={"maxiter": min(max_iterations, total_iterations - nit),
                                        "ftol": ftol})
            x_new = np.asarray(res.x, dtype=float)
            # the last callback may have seen a trial step SLSQP then left: end at res.x
            if not np.array_equal(seen[-1], x_new):
                if rows[-1]["run"] == k and len(rows) > 1 and not np.array_equal(seen[-1], x):
                    rows.pop()
                    seen.pop()
                record(x_new)
            gained = before - prob.fun(x_new)
        except WorkCapReached:  # the evaluations the work cap allows: end at the last iterate
            prob.max_evaluations = None  # (the bookkeeping after evaluates what it needs)
            nit += sum(1 for r in rows if r["run"] == k) - 1
            messages.append(f"stopped at the work cap ({prob.evaluations} evaluations)")
            if feasible(seen[-1]) or ended is None:
                ended = (seen[-1], "work cap")
            x = ended[0]
            break
        nit += int(res.nit)
        status = int(res.status)
        failed = status not in SLSQP_ENDS
        messages.append(f"{res.message} (SLSQP exit mode {status})" if failed
                        else str(res.message))
        if feasible(x_new) or not feasible(x):
            x = x_new
        if not failed:
            ended = (x, SLSQP_ENDS[status])
        if not (gained > restart_rtol):  # SLSQP from its own result gains no more: done
            break
    # a failed run (a line search that found no descent, incompatible or singular
    # subproblems) ends at no optimum: where it was the last, the last run that ended
    # stands (the failed restarts discarded); where none ended, the outcome is a failure
    if ended is None:
        return x, rows, nit, messages, "failed"
    if ended[0] is not x:
        messages.append("the failed restart discarded: the end of the last run that "
                        "converged or reached its iteration limit kept")
    return ended[0], rows, nit, messages, ended[1]


def _meets(prob: BladeProblem, A: np.ndarray, b: np.ndarray, x: np.ndarray) -> bool:
    """Whether ``x`` meets the constraints: the linear ones to FEASIBILITY_TOL of their
    scaled values, the thrust to FEASIBILITY_TOL of its limit (not of the thrust scale
    SLSQP works with: a limit of 1e-9 N is not met by 4e-6 N)."""
    thrust = prob.point(x).thrust
    return bool((A @ x + b).min() >= -FEASIBILITY_TOL and
                (not thrust.size or thrust.max() <= prob.thrust_limit * (1 + FEASIBILITY_TOL)))


def _figs(p: Evaluation, case: Case) -> dict[str, float]:
    """A rotor's figures: max thrust (N), rated wind speed (m/s), tip speed (m/s), max chord (m)."""
    return {"max_thrust_N": p.extra["max_thrust_N"],
            "rated_wind_speed_m_s": p.extra["rated_wind_speed_m_s"],
            "tip_speed_m_s": p.extra["tip_speed_m_s"],
            "max_chord_m": float(case.blade.chord_m.max())}


def _constraint_table(prob: BladeProblem, x: np.ndarray, p: Evaluation, case: Case,
                      max_tip: float | None) -> pd.DataFrame:
    """Each constraint's limit, its value at the optimum and the margin (positive: met)."""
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


# The case writer moved to the input layer (0.1 -> 0.2): the old paths still resolve.
__getattr__ = moved_names(__name__, {
    "write_case": "bem_sheet.inputs.case_writer:write_case",
    "case_toml": "bem_sheet.inputs.case_writer:case_toml",
})
