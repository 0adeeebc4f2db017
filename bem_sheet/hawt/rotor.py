"""The pandas API of the physics: ``solve`` one operating point of a case, ``sweep`` many.

Both build one :class:`~bem_sheet.hawt.kernel.ElementProblem` over all (operating point,
element) pairs and call the solver core once; this module only arranges its results
as Swift's three tables (Table 1 inputs, Table 2 per section, Table 3 totals). Every
function takes a :class:`~bem_sheet.model.case.Case`; :mod:`bem_sheet.api` wraps them to
take a case file or a bundled case's name too.
"""

from __future__ import annotations

import html
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.case import MAX_WIND_SPEED_M_S, Case, check_tip_speed_ratio
from ..model.constants import BETZ_LIMIT as BETZ_LIMIT  # Swift eq. 3.8: 16/27, one definition
from .element import induction_factors, relative_velocity
from .geometry import sector_azimuths
from .kernel import (
    ElementLoads,
    ElementProblem,
    ElementState,
    element_quantities,
    element_state,
    residual_from,
)
from .problem import CHUNK_ELEMENTS as CHUNK_ELEMENTS
from .problem import build_problem as build_problem
from .problem import element_loads_per_span as element_loads_per_span
from .problem import element_velocities as element_velocities
from .problem import integration_weights as integration_weights
from .problem import rotor_totals as rotor_totals
from .skew import correct_solution
from .solvers import ElementSolution, solve_bracket, solve_fixed_point
from .table2 import DEPRECATED_IN_PLANE_COLUMN as DEPRECATED_IN_PLANE_COLUMN
from .table2 import IN_PLANE_COLUMN, Table2Frame
from .table2 import Table2Row as Table2Row

#: Most operating points one sweep may ask for (tsr or wind speeds x pitch angles).
MAX_SWEEP_POINTS = 1_000_000
#: Most (operating point, element) pairs of one sweep, Cp surface or power curve: the work
#: and the memory grow as their product.
MAX_ELEMENT_POINTS = 4_000_000


def require_case(case: Any, function: str) -> None:
    """A TypeError unless ``case`` is a :class:`~bem_sheet.model.case.Case`: the physics
    reads no files (the functions of :mod:`bem_sheet.api` take a path or a name too)."""
    if not isinstance(case, Case):
        raise TypeError(f"{function} takes a Case, not {type(case).__name__}; load the case "
                        f"first (bem_sheet.load_case) or call bem_sheet.{function}, which also "
                        "takes a case file or a bundled case's name")


def check_element_points(case: Case, points: int, key: str) -> None:
    """Refuse work of more than MAX_ELEMENT_POINTS (point, element) pairs before it starts."""
    elements = case.blade.sections * case.sectors
    if points * elements > MAX_ELEMENT_POINTS:
        raise InputError(f"{points:,} operating points x {elements} elements = "
                         f"{points * elements:,} element solves; at most {MAX_ELEMENT_POINTS:,}",
                         key=key, show_value=False)


def run_solver(case: Case, problem: ElementProblem, *, keep_history: bool = False,
               freeze: bool = True, steps: int | None = None,
               full_state: bool = True,
               phi_brackets: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
               elements_per_point: int | None = None) -> ElementSolution:
    """Run the solver the case's model names (``bracket`` or ``fixed-point``).

    ``full_state=False`` (sweeps) returns only what the rotor totals need; ``phi_brackets``
    (the bracket solver only, see :func:`~bem_sheet.hawt.solvers.solve_bracket`) brackets
    per element to try first; ``elements_per_point`` (the bracket solver only) the
    problem's block size, as :func:`build_problem` lays it out.
    """
    m = case.model
    if m.solver == "fixed-point" or keep_history:
        sol = solve_fixed_point(problem, m.initial_a, m.relaxation,
                                steps if steps is not None else m.max_iterations,
                                m.tolerance, freeze=freeze, keep_history=keep_history)
    else:
        sol = solve_bracket(problem, full_state=full_state, phi_brackets=phi_brackets,
                            elements_per_point=elements_per_point)
    if m.skew_correction == "pitt-peters" and not keep_history:  # theory.md eq. 9.11
        sol = correct_solution(sol, problem, case.sectors, case.blade.sections,
                               case.operating.yaw_deg, case.rotor.tilt_deg)
    return sol


@dataclass(frozen=True, eq=False)
class BemResult:
    """The solution of one operating point as Swift's three tables.

    table1: Swift's independent parameters (one row). table2: one row per blade
    section (:class:`Table2Frame`). table3: thrust_N, torque_Nm, power_W, cp, ct, cq (one
    row). ``warnings`` lists elements that did not converge or ran off a polar's table. Its
    repr is a summary (power, thrust, CP, CT, converged, the case's title); in a notebook
    a small table (``_repr_html_``).
    """

    case: Case
    table1: pd.DataFrame
    table2: pd.DataFrame
    table3: pd.DataFrame
    solution: ElementSolution
    warnings: list[str] = field(default_factory=list)
    gradients: dict[str, dict[str, Any]] | None = None
    """``solve(..., derivatives=True)``: ``gradients[output][variable]`` (hawt.gradients;
    floats for scalar variables, arrays of stations for station variables), else None."""

    @property
    def converged(self) -> bool:
        """True when every element converged."""
        return bool(self.table2["converged"].all())

    def to_dict(self) -> dict[str, Any]:
        """``{"table1": {...}, "table2": [{...}, ...], "table3": {...}}`` (JSON-ready). Table
        2's records carry the in-plane coefficient as ``c_inplane`` and, for one minor
        version, under its old key ``ct`` too."""
        rows = []
        for row in _records(self.table2):
            out = {}
            for k, v in row.items():
                out[k] = v
                if k == IN_PLANE_COLUMN:
                    out[DEPRECATED_IN_PLANE_COLUMN] = v
            rows.append(out)
        return {
            "table1": _records(self.table1)[0],
            "table2": rows,
            "table3": _records(self.table3)[0],
            "warnings": list(self.warnings),
        }

    def summary(self) -> dict[str, Any]:
        """Title, power (W), thrust (N), CP, CT (Swift eqs 5.14-5.16) and converged."""
        t3 = self.table3.iloc[0]
        return {"title": self.case.title, "power_W": float(t3["power_W"]),
                "thrust_N": float(t3["thrust_N"]), "cp": float(t3["cp"]),
                "ct": float(t3["ct"]), "converged": self.converged}

    def __repr__(self) -> str:
        s = self.summary()
        return (f"BemResult({s['title']!r}: power {s['power_W']:.6g} W, thrust "
                f"{s['thrust_N']:.6g} N, CP {s['cp']:.4f}, CT {s['ct']:.4f}, converged "
                f"{s['converged']})")

    def _repr_html_(self) -> str:
        s = self.summary()
        rows = [("power", f"{s['power_W']:.6g} W"), ("thrust", f"{s['thrust_N']:.6g} N"),
                ("CP", f"{s['cp']:.4f}"), ("CT", f"{s['ct']:.4f}"),
                ("converged", str(s["converged"]))]
        body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
        return (f"<table><caption>BemResult: {html.escape(s['title'] or '(untitled case)')}"
                f"</caption>{body}</table>")


def _records(df: pd.DataFrame) -> list[dict[str, Any]]:
    out = []
    for row in df.to_dict(orient="records"):
        out.append({k: _plain(v) for k, v in row.items()})
    return out


def _plain(v: Any) -> Any:
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating, float)):
        return float(v)
    return v


def table1_frame(case: Case) -> pd.DataFrame:
    """Swift's Table 1, Independent Parameters (one row), plus the hub radius."""
    op, rot, b = case.operating, case.rotor, case.blade
    row: dict[str, Any] = {
        "wind_speed_m_s": op.wind_speed_m_s,
        "omega_rad_s": op.omega_rad_s,
        "tsr": case.tip_speed_ratio,
        "blades": rot.blades,
        "tip_radius_m": rot.tip_radius_m,
        "sections": b.sections,
    }
    if b.layout == "uniform":
        row["chord_m"] = float(b.chord_m[0])
        row["twist_deg"] = float(b.twist_deg[0])
    else:
        row["stations_file"] = b.stations_file
    row.update({
        "pitch_deg": op.pitch_deg,
        "air_density_kg_m3": op.air_density_kg_m3,
        "hub_radius_m": rot.hub_radius_m,
        "rotor_speed_rpm": op.rotor_speed_rpm,
    })
    return pd.DataFrame([row])


def solve(case: Case, derivatives: bool = False, **overrides: Any) -> BemResult:
    """Solve one operating point of a case and return Swift's three tables.

    Each element's a, a' are found by the case's solver (Ning's residual, docs/theory.md
    section 3, by default; Swift's fixed-point iteration a -> a_new, eqs 5.8-5.9, with
    ``solver="fixed-point"``), with the refinements the case's model switches on (eqs 7.1,
    7.2, the high-induction branch of section 3, section 9).

    Parameters
    ----------
    case : Case
        A :class:`~bem_sheet.model.case.Case` (:func:`bem_sheet.solve` also takes a case
        file or a bundled case's name).
    derivatives : bool, default False
        Also the exact gradients (docs/theory.md section 10) in ``result.gradients``.
    **overrides
        Operating-point or model values to replace, with their units in their names, e.g.
        ``wind_speed_m_s=8`` (m/s), ``rotor_speed_rpm=12`` (rpm), ``pitch_deg=2`` (deg),
        ``tip_loss=True``, ``solver="fixed-point"``.

    Returns
    -------
    BemResult
        ``table2`` columns (units in the names): section, r_m, dr_m, chord_m, twist_deg,
        airfoil, a, a_prime, local_solidity, local_tsr, phi_deg (eq. 5.3/7.1.a),
        v_rel_m_s (5.4), alpha_deg (5.5), cl, cd, cn (5.6), c_inplane (in-plane, 5.7; its
        old name ``ct`` still reads it, deprecated), F, F_tip,
        F_hub, a_new (5.8), a_prime_new (7.1), error (5.9), thrust_per_span_N_m,
        torque_per_span_Nm_m, thrust_N (5.10), torque_Nm (5.11), iterations, residual,
        converged, alpha_in_table. ``table3``: thrust_N (5.12), torque_Nm (5.13),
        power_W (5.14), cp (5.15), ct (5.16), cq.

    References
    ----------
    .. [1] A. Swift, "Rotor aerodynamic modeling using blade element momentum (BEM)
       methods", Texas Tech University (2011), sections 2-5 and 7.
    .. [2] S. A. Ning, "A simple solution method for the blade element momentum equations
       with guaranteed convergence", Wind Energy 17 (2014) 1327-1345.
    """
    require_case(case, "solve")
    if overrides:
        case = case.with_overrides(**overrides)
    op = case.operating
    problem = build_problem(case, op.wind_speed_m_s, op.omega_rad_s, op.pitch_deg)
    sol = run_solver(case, problem)
    res = result_from_solution(case, problem, sol)
    if derivatives:
        from dataclasses import replace

        from .gradients import point_gradients
        pg = point_gradients(case, np.array([op.wind_speed_m_s]), np.array([op.omega_rad_s]),
                             np.array([op.pitch_deg]))
        grads = {o: {v: (float(g[0]) if g.ndim == 1 else g[0].copy()) for v, g in per.items()}
                 for o, per in pg.gradients.items()}
        res = replace(res, gradients=grads, warnings=res.warnings + [
            f"gradients: {n}" for n in pg.notes])
    return res


def result_from_solution(case: Case, problem: ElementProblem,
                         sol: ElementSolution) -> BemResult:
    """Arrange one operating point's element solution as Swift's tables."""
    s = sol.state
    b, op = case.blade, case.operating
    n_sec = case.sectors
    weights = np.tile(integration_weights(case), n_sec)
    thrust_span, torque_span = element_loads_per_span(case, s.v_rel, s.cn, s.c_inplane, problem.chord,
                                                      problem.r)
    in_table = problem.airfoils.in_range(s.alpha_deg, problem.airfoil_index)

    def tile(x: Any) -> Any:
        return np.tile(np.asarray(x), n_sec) if n_sec > 1 else x

    columns: dict[str, Any] = {
        "section": tile(np.arange(1, b.sections + 1)),
        "r_m": tile(b.r_m),
        "dr_m": weights,
        "chord_m": tile(b.chord_m),
        "twist_deg": tile(b.twist_deg),
        "airfoil": list(b.airfoil_names) * n_sec,
    }
    if not case.flat:
        g = case.station_geometry()
        if n_sec > 1:
            columns["azimuth_deg"] = np.repeat(np.degrees(sector_azimuths(n_sec)), b.sections)
        columns.update({"cone_deg": tile(np.degrees(g["cone"])), "z_az_m": tile(g["z_az"]),
                        "vx_m_s": problem.vx, "vy_m_s": problem.vy})
    t2 = Table2Frame({
        **columns,
        "a": s.a,
        "a_prime": s.a_prime,
        "local_solidity": problem.solidity,
        "local_tsr": problem.local_tsr,
        "phi_deg": np.degrees(s.phi),
        "v_rel_m_s": s.v_rel,
        "alpha_deg": s.alpha_deg,
        "cl": s.cl,
        "cd": s.cd,
        "cn": s.cn,
        IN_PLANE_COLUMN: s.c_inplane,
        "F": s.F,
        "F_tip": s.F_tip,
        "F_hub": s.F_hub,
        "a_new": s.a_new,
        "a_prime_new": s.a_prime_new,
        "error": s.error,
        "thrust_per_span_N_m": thrust_span,
        "torque_per_span_Nm_m": torque_span,
        "thrust_N": thrust_span * weights,
        "torque_Nm": torque_span * weights,
        "iterations": sol.iterations,
        "residual": sol.residual,
        "converged": sol.converged,
        "alpha_in_table": in_table,
    })
    thrust = float(t2["thrust_N"].sum())
    torque = float(t2["torque_Nm"].sum())
    t3 = pd.DataFrame([rotor_totals(case, op.wind_speed_m_s, op.omega_rad_s, thrust, torque,
                                    converged=bool(np.all(sol.converged)))])
    warnings = _warnings(t2["section"].to_numpy(), sol.converged, in_table, case)
    return BemResult(case, table1_frame(case), t2, t3, sol, warnings)


def _warnings(section: np.ndarray, converged: np.ndarray, in_table: np.ndarray,
              case: Case, where: str = "") -> list[str]:
    out = []
    if not converged.all():
        bad = ", ".join(str(int(x)) for x in section[~converged])
        out.append(f"{where}section(s) {bad} did not converge ({case.model.solver} solver); "
                   f"their rows show the best estimate, flagged converged = False")
    if not in_table.all():
        bad = ", ".join(str(int(x)) for x in section[~in_table])
        out.append(f"{where}section(s) {bad}: angle of attack outside the airfoil table, "
                   f"coefficients held at the table's end (use post_stall = \"viterna\")")
    return out


def _as_array(name: str, v: Any) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(v, dtype=float))
    if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        raise InputError("must be one finite number or a non-empty list of them", key=name,
                         value=v if np.size(v) < 8 else f"{np.size(v)} values")
    return arr


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s")
def point_loads(case: Case, wind_speed_m_s: np.ndarray, omega_rad_s: np.ndarray,
                pitch_deg: np.ndarray, *,
                progress: Callable[[int, int], None] | None = None,
                chunk: int | None = None,
                phi_brackets: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                phi_out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rotor thrust (N) and torque (N m) at each operating point (arrays of equal length:
    wind speed m/s, omega rad/s, pitch deg), and how many elements did not converge there.

    ``phi_brackets`` (pairs lo, hi: one entry per (point, sector, element), as
    :func:`build_problem` orders them) are brackets for each element's root to try first;
    ``phi_out`` (same length), when given, receives the roots (rad).

    One vectorized solve over the (point, element) pairs, in chunks of about
    :data:`CHUNK_ELEMENTS` elements (arrays that stay in the processor's cache) or of 512
    points when reporting progress.
    The core of :func:`sweep` and of the power curve.
    """
    n_op = wind_speed_m_s.size
    n_el = case.blade.sections * case.sectors  # elements per operating point
    weights = np.tile(integration_weights(case), case.sectors)
    thrust = np.empty(n_op)
    torque = np.empty(n_op)
    bad = np.zeros(n_op, dtype=int)
    if chunk is None:
        if progress is not None:
            chunk = 512
        else:  # equal chunks of at most about CHUNK_ELEMENTS elements
            pieces = max(1, math.ceil(n_op * n_el / CHUNK_ELEMENTS))
            chunk = max(1, math.ceil(n_op / pieces))
    for start in range(0, n_op, chunk):
        sl = slice(start, min(start + chunk, n_op))
        problem = build_problem(case, wind_speed_m_s[sl], omega_rad_s[sl], pitch_deg[sl])
        el = slice(sl.start * n_el, sl.stop * n_el)
        sol = run_solver(case, problem, full_state=False,
                         phi_brackets=[(b_lo[el], b_hi[el]) for b_lo, b_hi in phi_brackets or ()],
                         elements_per_point=n_el)
        s = sol.state
        if phi_out is not None:
            phi_out[el] = s.phi
        t_span, q_span = element_loads_per_span(case, s.v_rel, s.cn, s.c_inplane, problem.chord,
                                                problem.r)
        w = np.tile(weights, sl.stop - sl.start)
        shape = (sl.stop - sl.start, n_el)
        thrust[sl] = (t_span * w).reshape(shape).sum(axis=1)
        torque[sl] = (q_span * w).reshape(shape).sum(axis=1)
        bad[sl] = (~sol.converged).reshape(shape).sum(axis=1)
        if progress is not None:
            progress(sl.stop, n_op)
    return thrust, torque, bad


def residual_and_torque(case: Case, problem: ElementProblem, phi: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """At given inflow angles ``phi`` (rad, one per element of ``problem``, laid out as
    :func:`build_problem` does), not necessarily roots: Ning's residual of each element
    (kernel.residual) and its share of its operating point's torque (N m: the torque per
    span of eq. 5.11 at the a, a' that phi gives, times the element's integration weight),
    the same chain :func:`point_loads` applies at the roots. For derivatives of the rotor
    torque with respect to phi and the operating point (the power curve's joint Newton
    iteration of :mod:`.pitch`, on the problems' inflow angles and the pitch together)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        q = element_quantities(phi, problem)
        res = residual_from(q, phi, problem)
        a, ap = induction_factors(q["k"], q["kp"], q["F"], phi, problem.switches.high_induction,
                                  problem.switches.tangential_induction)
        v_rel = relative_velocity(problem.vx, problem.vy, a, ap)
    _, q_span = element_loads_per_span(case, v_rel, q["cn"], q["c_inplane"], problem.chord,
                                       problem.r)
    n_el = case.blade.sections * case.sectors
    weights = np.tile(integration_weights(case), case.sectors)
    return res, q_span * np.tile(weights, phi.size // n_el)


def _sweep_points(case: Case, tsr: Any, wind_speed_m_s: Any, pitch_deg: Any
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The tip speed ratios (-), wind speeds (m/s), rotor speeds (rad/s) and pitch angles
    (deg) of :func:`sweep`'s points, checked (ranges, the point caps) before any work."""
    R = case.rotor.tip_radius_m
    op = case.operating
    pitches = _as_array("pitch_deg", op.pitch_deg if pitch_deg is None else pitch_deg)
    if np.any(np.abs(pitches) > 90.0):
        raise InputError("pitch angles must be in [-90, 90] deg", key="pitch_deg",
                         value=float(pitches[np.abs(pitches) > 90.0][0]))
    if tsr is not None:
        lam = _as_array("tsr", tsr)
        check_tip_speed_ratio(lam, "sweep", "tsr")
        V = np.full(lam.size, op.wind_speed_m_s)
        omega = lam * V / R
    else:
        V = _as_array("wind_speed_m_s", wind_speed_m_s)
        if np.any(V <= 0) or np.any(V > MAX_WIND_SPEED_M_S):
            raise InputError(f"wind speeds must be in (0, {MAX_WIND_SPEED_M_S:g}] m/s",
                             key="wind_speed_m_s",
                             value=float(V[(V <= 0) | (V > MAX_WIND_SPEED_M_S)][0]))
        omega = np.full(V.size, op.omega_rad_s)
        lam = omega * R / V
        check_tip_speed_ratio(lam, "sweep", "wind_speed_m_s (at the case's rotor speed)")
    if lam.size * pitches.size > MAX_SWEEP_POINTS:
        raise InputError(f"{lam.size} tip speed ratios or wind speeds x {pitches.size} pitch angles "
                         f"= {lam.size * pitches.size} points; at most {MAX_SWEEP_POINTS:,}",
                         key="sweep", show_value=False)
    check_element_points(case, lam.size * pitches.size, "sweep")
    return lam, V, omega, pitches


@renamed_keywords(wind_speed="wind_speed_m_s")
def sweep(case: Case, *, tsr: Sequence[float] | np.ndarray | None = None,
          wind_speed_m_s: Sequence[float] | np.ndarray | None = None,
          pitch_deg: float | Sequence[float] | np.ndarray | None = None,
          progress: Callable[[int, int], None] | None = None, chunk: int | None = None,
          derivatives: bool = False, **overrides: Any) -> pd.DataFrame:
    """Solve many operating points of a case at once; one row per point.

    Every element of every point is solved by the case's solver (Ning's residual,
    docs/theory.md section 3, or Swift's fixed-point iteration, eqs 5.3-5.9), its loads
    summed to the rotor's thrust and torque (eqs 5.10-5.13) and normalised (eqs 2.1, 2.2,
    5.14-5.16; on a coned rotor with the swept radius, eq. G10).

    Parameters
    ----------
    case : Case
        A :class:`~bem_sheet.model.case.Case` (:func:`bem_sheet.sweep` also takes a case file
        or a bundled case's name).
    tsr : array_like of float, optional
        Tip speed ratios lambda = omega R / V (-, eq. 2.7) at the case's wind speed (m/s).
    wind_speed_m_s : array_like of float, optional
        Wind speeds (m/s, in (0, MAX_WIND_SPEED_M_S]) at the case's rotor speed. Give exactly
        one of ``tsr`` and ``wind_speed_m_s``. (Its old name ``wind_speed`` still works, with
        a DeprecationWarning.)
    pitch_deg : float or array_like of float, optional
        Blade pitch (deg, in [-90, 90]); default the case's. With several, every pitch is
        combined with every tsr / wind speed (pitch-major).
    progress : callable, optional
        ``progress(done, total)`` after each chunk of points.
    chunk : int, optional
        Points solved per vectorized chunk (default: chunks of about
        :data:`CHUNK_ELEMENTS` elements, or 512 points when reporting progress).
    derivatives : bool, default False
        Also the exact gradients along the points (docs/theory.md section 10).
    **overrides
        Operating-point or model values to replace, as :func:`solve` takes them.

    Returns
    -------
    pandas.DataFrame
        Columns: tsr (-), wind_speed_m_s, omega_rad_s, pitch_deg, cp (2.1), ct (2.2),
        cq (= cp / tsr), power_W (5.14), thrust_N (5.12), torque_Nm (5.13), converged (every
        element of the point converged), unconverged_elements. ``df.attrs["warnings"]``
        lists unconverged points. With ``derivatives=True``
        ``df.attrs["gradients"][output][variable]`` holds the gradients ((points, stations)
        for station variables) and ``df.attrs["gradient_notes"]`` their notes.

    Raises
    ------
    InputError
        Neither or both of ``tsr`` and ``wind_speed_m_s``; a value out of range; too many
        points.

    References
    ----------
    .. [1] A. Swift, "Rotor aerodynamic modeling using blade element momentum (BEM)
       methods", Texas Tech University (2011), sections 2-5 and 7.
    .. [2] S. A. Ning, "A simple solution method for the blade element momentum equations
       with guaranteed convergence", Wind Energy 17 (2014) 1327-1345.
    """
    require_case(case, "sweep")
    if overrides:
        case = case.with_overrides(**overrides)
    if (tsr is None) == (wind_speed_m_s is None):
        raise InputError("give exactly one of tsr or wind_speed_m_s", key="sweep")
    lam, V, omega, pitches = _sweep_points(case, tsr, wind_speed_m_s, pitch_deg)
    R = case.rotor.tip_radius_m
    V_all = np.tile(V, pitches.size)
    omega_all = np.tile(omega, pitches.size)
    pitch_all = np.repeat(pitches, V.size)
    pg = None
    if derivatives:  # the same solve, with the gradients at its roots
        from .gradients import point_gradients
        pg = point_gradients(case, V_all, omega_all, pitch_all)
        thrust, torque = pg.values["thrust_N"], pg.values["torque_Nm"]
        bad = pg.unconverged_elements
        if progress is not None:  # one step: the derivatives are not solved in chunks
            progress(V_all.size, V_all.size)
    else:
        thrust, torque, bad = point_loads(case, V_all, omega_all, pitch_all, progress=progress,
                                          chunk=chunk)
    n_op = V_all.size
    totals = rotor_totals(case, V_all, omega_all, thrust, torque, converged=bad == 0)
    df = pd.DataFrame({
        # the tip speed ratios as given (not recomputed from omega, which rounds 8 to 7.999...)
        "tsr": np.tile(lam, pitches.size) if tsr is not None else omega_all * R / V_all,
        "wind_speed_m_s": V_all,
        "omega_rad_s": omega_all,
        "pitch_deg": pitch_all,
        "cp": totals["cp"],
        "ct": totals["ct"],
        "cq": totals["cq"],
        "power_W": totals["power_W"],
        "thrust_N": thrust,
        "torque_Nm": torque,
        "converged": bad == 0,
        "unconverged_elements": bad,
    })
    warn = []
    if (bad > 0).any():
        warn.append(f"{int((bad > 0).sum())} of {n_op} operating points have unconverged "
                    f"elements (column unconverged_elements)")
    df.attrs["warnings"] = warn
    if pg is not None:
        df.attrs["gradients"] = pg.gradients
        df.attrs["gradient_notes"] = list(pg.notes)
    return df


# --------------------------------------------------------------------------- for presentation


def operating_problem(case: Case) -> ElementProblem:
    """The elements of ``case`` at its own operating point."""
    op = case.operating
    return build_problem(case, op.wind_speed_m_s, op.omega_rad_s, op.pitch_deg)


def state_at(case: Case, a: np.ndarray, a_prime: np.ndarray) -> ElementState:
    """Swift's Table 2 at the case's operating point for given induction factors (a, a'),
    computed in the order the workbook's formulas compute it."""
    return element_state(np.asarray(a, dtype=float), np.asarray(a_prime, dtype=float),
                         operating_problem(case))


def loads_per_span(case: Case, state: ElementLoads) -> tuple[np.ndarray, np.ndarray]:
    """Thrust and torque per unit span (N/m, N m/m) of each element in ``state`` (eqs 5.10
    and 5.11 without dr; projected to the shaft on a coned or curved blade)."""
    b = case.blade
    reps = state.a.size // b.sections
    return element_loads_per_span(case, state.v_rel, state.cn, state.c_inplane, np.tile(b.chord_m, reps),
                                  np.tile(b.r_m, reps))


@dataclass(frozen=True, eq=False)
class FixedPointRun:
    """Swift's fixed-point iteration of one operating point (``fixed_point``).

    ``history[j]`` is (a, a') before step j (shape (steps + 1, 2, elements));
    ``converged`` and ``iterations`` per element; :meth:`state` gives Table 2 at a step.
    """

    case: Case
    history: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray

    @property
    def steps(self) -> int:
        return int(self.history.shape[0] - 1)

    def state(self, step: int) -> ElementState:
        """Table 2 from (a, a') before step ``step`` (``-1``: after the last)."""
        return state_at(self.case, self.history[step, 0], self.history[step, 1])


def fixed_point(case: Case, *, steps: int | None = None, relaxation: float | None = None,
                initial_a: float | None = None, tolerance: float | None = None,
                every_step: bool = False) -> FixedPointRun:
    """Run Swift's fixed-point iteration at the case's operating point, keeping every step.

    Each step computes a_new from a (eqs 5.3-5.8; a'_new by eq. 7.1 where the model has
    tangential induction) and relaxes, a <- a + w (a_new - a) (likewise a'), until the
    error a - a_new (eq. 5.9) is below ``tolerance`` (docs/theory.md section 1).

    Parameters
    ----------
    case : Case
        A :class:`~bem_sheet.model.case.Case`.
    steps : int, optional
        The most steps (default the case's ``max_iterations``).
    relaxation : float, optional
        The relaxation factor w (-), default the case's.
    initial_a : float, optional
        The starting axial induction a (-), default the case's (0.333 in Swift's examples).
    tolerance : float, optional
        |a - a_new| (-) at which an element stops, default the case's.
    every_step : bool, default False
        Every element takes all ``steps`` (as the workbook's unrolled sheet lays them out)
        instead of stopping at ``tolerance``.

    Returns
    -------
    FixedPointRun
        ``history[j]`` the (a, a') before step j, per element; ``converged`` and
        ``iterations`` per element; ``state(j)`` Table 2 at step j.

    References
    ----------
    .. [1] A. Swift, "Rotor aerodynamic modeling using blade element momentum (BEM)
       methods", Texas Tech University (2011), sections 5 and 7.
    """
    require_case(case, "fixed_point")
    m = case.model
    sol = solve_fixed_point(operating_problem(case), m.initial_a if initial_a is None else initial_a,
                            m.relaxation if relaxation is None else relaxation,
                            m.max_iterations if steps is None else steps,
                            (0.0 if every_step else m.tolerance) if tolerance is None else tolerance,
                            freeze=not every_step, keep_history=True)
    return FixedPointRun(case, sol.history, sol.converged, sol.iterations)
