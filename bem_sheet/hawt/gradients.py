"""Exact gradients of a solve: implicit differentiation of Ning's residual (docs/theory.md
section 10).

At a converged element the inflow angle phi is a root of Ning's residual R(phi, x) = 0
(kernel.residual), x the element's inputs. The implicit function theorem gives

    d phi / d x = -(dR/dx) / (dR/dphi)                                          (10.1)

per element; the loads per span L(phi, x) then change by dL/dx + dL/dphi d phi/dx (10.3),
and the rotor totals by the integration weights' own derivatives (10.4-10.5). The steps:

- :mod:`.element_chain`: the partials of R and L along the element inputs (eq. 10.2), from
  forward-mode numbers run through the equations of :mod:`.element` (the ones the kernel
  evaluates at the root), one seed per element input (:class:`.element_chain.ElementSeeds`);
  where a case qualifies (:func:`.fastchain.qualifies`) the same partials in closed form
  (:mod:`.fastchain`, while :data:`USE_FAST_CHAIN`), tested against the forward-mode ones
  (tests/test_gradient_speed_paths.py);
- :mod:`.gradient_geometry`: the station geometry (eqs G1-G10) on forward-mode numbers, three
  seeds for the radii (eq. 10.6);
- :mod:`.gradient_polar`: the polars' slopes (eqs 10.7, 10.12);
- :mod:`.gradient_totals`: eq. 10.1, and the sums into the totals' derivatives (10.3-10.6).

No finite differences: the result is the derivative of the converged solution, whatever
the root finder's path.

Kinks (the notes): the polar is linear between table nodes; at a node the slope of the
segment above it is used (the right-hand derivative, as the lookup's row choice); outside
a clamped table the slope is 0; at a high-induction branch point momentum theory's side
is used (the branch is taken for k above it).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.case import Case
from ..model.constants import RPM_TO_RAD_S
from . import element_chain, fastchain
from .gradient_geometry import cached_geometry
from .gradient_polar import NODE_TOL_DEG
from .gradient_totals import GradientRun, finish_block
from .kernel import ElementProblem
from .problem import (
    CHUNK_ELEMENTS,
    build_problem,
    element_loads_per_span,
    integration_weights,
    rotor_totals,
)
from .rotor_coefficients import power_coefficient, thrust_coefficient, torque_coefficient

OUTPUTS = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq")
#: Per element, with respect to its own station's variables (N/m and N m/m).
SPAN_OUTPUTS = ("thrust_per_span_N_m", "torque_per_span_Nm_m")
STATION_VARIABLES = ("chord_m", "twist_deg", "r_m")
SCALAR_VARIABLES = ("pitch_deg", "rotor_speed_rpm", "wind_speed_m_s", "precone_deg", "tilt_deg",
                    "yaw_deg", "tip_radius_m", "hub_radius_m", "shear_exponent")
#: Output keys renamed (old -> new), the old ones kept working with a DeprecationWarning.
RENAMED_OUTPUTS = {"torque_per_span_N": "torque_per_span_Nm_m"}
#: Most derivative values one point_gradients call returns (160 MB of float64).
MAX_GRADIENT_VALUES = 20_000_000
#: Elements per block of the derivative evaluation (point_gradients): arrays that stay in
#: the processor's cache (benchmarks/README.md).
BLOCK_ELEMENTS = 20_000
_DEG = math.pi / 180.0
#: Where a case qualifies (fastchain.qualifies), the element chain's partials in closed form
#: (:mod:`.fastchain`) in place of the forward-mode evaluation (element_chain.dual_partials),
#: which they equal to 1e-12.
USE_FAST_CHAIN = True


class RenamedKeys(dict):
    """A dict whose renamed keys (:data:`RENAMED_OUTPUTS`) still read, with a
    DeprecationWarning naming the new key (for one minor version)."""

    def _new(self, key: Any) -> Any:
        if key in RENAMED_OUTPUTS and not super().__contains__(key):
            warnings.warn(f"{key!r} is renamed {RENAMED_OUTPUTS[key]!r}; the old name goes "
                          "in the next minor version", DeprecationWarning, stacklevel=3)
            return RENAMED_OUTPUTS[key]
        return key

    def __getitem__(self, key: Any) -> Any:
        return super().__getitem__(self._new(key))

    def __contains__(self, key: object) -> bool:
        return super().__contains__(key) or (key in RENAMED_OUTPUTS and super().__contains__(
            RENAMED_OUTPUTS[key]))

    def get(self, key: Any, default: Any = None) -> Any:
        return super().get(self._new(key), default)


@dataclass(frozen=True, eq=False)
class PointGradients:
    """Values and exact derivatives at n operating points (docs/theory.md section 10).

    ``values[output]``: (n,) for :data:`OUTPUTS` (the numbers point_loads and rotor_totals
    give), (n, stations) for :data:`SPAN_OUTPUTS` (loads per unit span, N/m and N m/m,
    averaged over the azimuth sectors). ``gradients[output][variable]``: (n,) for a
    scalar variable, (n, stations) for a station variable, per unit of the variable's name;
    for the span outputs d(load at station j)/d(variable at station j) (station variables
    only). ``converged``: (n,) every element of the point converged. ``notes``: the
    one-sided derivatives given at kinks, and anything not differentiated. Its repr is a
    summary (points, stations, outputs, variables, power, converged); in a notebook a small
    table (``_repr_html_``).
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

    def summary(self) -> dict[str, Any]:
        """Points, stations, the outputs and variables differentiated (their counts), the
        points converged, the power's range (W), the notes' count and the chain check."""
        power = np.asarray(self.values["power_W"], float)
        span = np.asarray(self.values.get("thrust_per_span_N_m", np.empty((power.size, 0))))
        variables = sorted({v for g in self.gradients.values() for v in g})
        return {"points": int(power.size), "stations": int(span.shape[-1]) if span.ndim else 0,
                "outputs": len(self.gradients), "variables": len(variables),
                "converged": int(np.count_nonzero(self.converged)),
                "power_min_W": float(np.min(power)) if power.size else math.nan,
                "power_max_W": float(np.max(power)) if power.size else math.nan,
                "notes": len(self.notes), "chain_mismatch": float(self.chain_mismatch)}

    def __repr__(self) -> str:
        s = self.summary()
        power = (f"{s['power_min_W']:.6g} W" if s["power_min_W"] == s["power_max_W"]
                 else f"{s['power_min_W']:.6g} to {s['power_max_W']:.6g} W")
        points = f"{s['points']} point{'' if s['points'] == 1 else 's'}"
        notes = f"{s['notes']} note{'' if s['notes'] == 1 else 's'}"
        return (f"PointGradients({points} x {s['stations']} stations: {s['outputs']} outputs x "
                f"{s['variables']} variables, power {power}, converged "
                f"{s['converged']}/{s['points']}, {notes})")

    def _repr_html_(self) -> str:
        s = self.summary()
        rows = [("points", str(s["points"])), ("stations", str(s["stations"])),
                ("outputs", str(s["outputs"])), ("variables", str(s["variables"])),
                ("power", f"{s['power_min_W']:.6g} to {s['power_max_W']:.6g} W"),
                ("converged", f"{s['converged']}/{s['points']}"), ("notes", str(s["notes"])),
                ("chain check", f"{s['chain_mismatch']:.2g}")]
        body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
        return f"<table><caption>PointGradients</caption>{body}</table>"


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s")
def operating_arrays(wind_speed_m_s: Any, omega_rad_s: Any, pitch_deg: Any, key: str
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The operating points as equal-length 1-D float arrays.

    Parameters
    ----------
    wind_speed_m_s, omega_rad_s, pitch_deg : array_like
        Wind speed (m/s), rotor speed (rad/s) and blade pitch (deg) of each point (or
        scalars). The former keywords ``wind_speed`` and ``omega`` still work, with a
        DeprecationWarning.
    key : str
        What the InputError names where their lengths differ (the calling function).

    Returns
    -------
    tuple of numpy.ndarray
        The wind speeds (m/s), rotor speeds (rad/s) and pitches (deg), 1-D and float.
    """
    wind_speed = np.atleast_1d(np.asarray(wind_speed_m_s, float))
    omega = np.atleast_1d(np.asarray(omega_rad_s, float))
    pitch = np.atleast_1d(np.asarray(pitch_deg, float))
    if not wind_speed.size == omega.size == pitch.size:
        raise InputError(f"wind_speed_m_s, omega_rad_s and pitch_deg must have one value per "
                         f"point (got {wind_speed.size}, {omega.size}, {pitch.size})",
                         key=key, show_value=False)
    return wind_speed, omega, pitch


def point_gradients(case: Case, wind_speed_m_s: Any = None, omega_rad_s: Any = None,
                    pitch_deg: Any = None, **old_names: Any) -> PointGradients:
    """Values and exact gradients of the rotor loads at n operating points, docs/theory.md
    section 10.

    The elements are solved as :func:`bem_sheet.hawt.rotor.point_loads` solves them; then, at
    each root, eq. 10.1 per element and eqs 10.3-10.6 for the totals, vectorized over all
    (point, sector, element) triples.

    Parameters
    ----------
    case : Case
        The rotor and its models.
    wind_speed_m_s, omega_rad_s, pitch_deg : array_like
        Wind speed (m/s), rotor speed (rad/s) and blade pitch (deg) of each point:
        equal-length 1-D arrays (or scalars). The former keywords ``wind_speed`` and
        ``omega`` still work, with a DeprecationWarning.

    Returns
    -------
    PointGradients
        ``values[output]`` and ``gradients[output][variable]`` per unit of the names in
        :data:`OUTPUTS`, :data:`SPAN_OUTPUTS`, :data:`SCALAR_VARIABLES` and
        :data:`STATION_VARIABLES` (the old output key ``torque_per_span_N`` still reads, with
        a DeprecationWarning).

    References
    ----------
    .. [1] S. A. Ning, "A simple solution method for the blade element momentum equations
       with guaranteed convergence", Wind Energy 17 (2014) 1327-1345 (the residual R(phi, x)
       differentiated, eq. 10.1).
    .. [2] A. Swift, "Rotor aerodynamic modeling using blade element momentum (BEM)
       methods", Texas Tech University (2011), sections 5 and 7 (the loads and totals,
       eqs 10.3-10.6).
    """
    wind_speed_m_s, omega_rad_s = _renamed_arguments(wind_speed_m_s, omega_rad_s, old_names)
    wind_speed, omega, pitch_deg = operating_arrays(wind_speed_m_s, omega_rad_s, pitch_deg,
                                                    "point_gradients")
    per_point = len(OUTPUTS) * (len(SCALAR_VARIABLES) + len(STATION_VARIABLES) * case.blade.sections) \
        + len(SPAN_OUTPUTS) * len(STATION_VARIABLES) * case.blade.sections
    if wind_speed.size * per_point > MAX_GRADIENT_VALUES:
        raise InputError(f"derivatives of {wind_speed.size:,} operating points x {per_point} = "
                         f"{wind_speed.size * per_point:,} values; at most "
                         f"{MAX_GRADIENT_VALUES:,}", key="derivatives", show_value=False)
    geo, gnames, notes = cached_geometry(case)
    notes = list(notes)
    lay = (case.sectors, case.blade.sections)
    seeds = element_chain.element_seeds(case, np.broadcast_to(geo["npsi"].v, lay).ravel())
    run = GradientRun(case, wind_speed, omega, pitch_deg, seeds, geo, gnames,
                      case.operating.air_density_kg_m3,
                      {"node": False, "clamped": False, "branch": False, "unconverged": False},
                      SCALAR_VARIABLES, STATION_VARIABLES)
    fast = USE_FAST_CHAIN and fastchain.qualifies(case, list(seeds.names), seeds.ar_terms)
    n_op, n_el = wind_speed.size, case.blade.sections * case.sectors
    loads = _Loads(n_op, case.blade.sections)
    pieces = max(1, math.ceil(n_op * n_el / CHUNK_ELEMENTS))
    chunk = max(1, math.ceil(n_op / pieces))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for start in range(0, n_op, chunk):
            _solve_chunk(run, loads, slice(start, min(start + chunk, n_op)), fast)
    conv = loads.bad == 0
    tot = rotor_totals(case, wind_speed, omega, loads.thrust, loads.torque, converged=conv)
    values = RenamedKeys({o: np.asarray(tot[o], float) for o in OUTPUTS})
    values["thrust_per_span_N_m"] = loads.span_t
    values["torque_per_span_Nm_m"] = loads.span_q
    grads = _output_gradients(run, values, loads.torque)
    notes += kink_notes(run.flags)
    return PointGradients(values, grads, conv, notes, loads.bad, run.mismatch)


def _renamed_arguments(wind_speed_m_s: Any, omega_rad_s: Any, old: dict[str, Any]
                       ) -> tuple[Any, Any]:
    """point_gradients' former keywords ``wind_speed`` and ``omega`` (DeprecationWarning)."""
    for name, new in (("wind_speed", "wind_speed_m_s"), ("omega", "omega_rad_s")):
        if name not in old:
            continue
        warnings.warn(f"point_gradients: the argument {name!r} is renamed {new!r}",
                      DeprecationWarning, stacklevel=3)
        if name == "wind_speed":
            wind_speed_m_s = old.pop(name)
        else:
            omega_rad_s = old.pop(name)
    if old:
        raise TypeError(f"point_gradients() got unexpected keyword arguments {sorted(old)}")
    if wind_speed_m_s is None or omega_rad_s is None:
        raise TypeError("point_gradients() needs wind_speed_m_s and omega_rad_s")
    return wind_speed_m_s, omega_rad_s


@dataclass(eq=False)
class _Loads:
    """The solver's totals and loads per span at every point (as point_loads gives them)."""

    n_op: int
    n_st: int
    thrust: np.ndarray = field(init=False)
    torque: np.ndarray = field(init=False)
    bad: np.ndarray = field(init=False)
    span_t: np.ndarray = field(init=False)
    span_q: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.thrust, self.torque = np.empty(self.n_op), np.empty(self.n_op)
        self.bad = np.zeros(self.n_op, dtype=int)
        self.span_t = np.empty((self.n_op, self.n_st))
        self.span_q = np.empty((self.n_op, self.n_st))


def _solve_chunk(run: GradientRun, loads: _Loads, sl: slice, fast: bool) -> None:
    """Solve the points ``sl`` (one chunk), record their loads, and differentiate them in
    blocks of about :data:`BLOCK_ELEMENTS` elements (the arrays then stay in the processor's
    cache), at the roots solved here."""
    case = run.case
    n_sec, n_st = case.sectors, case.blade.sections
    n_el = n_sec * n_st
    npts = sl.stop - sl.start
    problem = build_problem(case, run.wind_speed[sl], run.omega[sl], run.pitch_deg[sl])
    sol, phi_root = element_chain.solve_roots(case, problem, n_el)
    s_ = sol.state
    t_span, q_span = element_loads_per_span(case, s_.v_rel, s_.cn, s_.c_inplane, problem.chord,
                                            problem.r)
    w_el = np.tile(np.tile(integration_weights(case), n_sec), npts)
    shape = (npts, n_el)
    loads.thrust[sl] = (t_span * w_el).reshape(shape).sum(axis=1)
    loads.torque[sl] = (q_span * w_el).reshape(shape).sum(axis=1)
    loads.bad[sl] = (~sol.converged).reshape(shape).sum(axis=1)
    loads.span_t[sl] = t_span.reshape(npts, n_sec, n_st).mean(axis=1)
    loads.span_q[sl] = q_span.reshape(npts, n_sec, n_st).mean(axis=1)
    per = max(1, BLOCK_ELEMENTS // n_el)
    for b0 in range(0, npts, per):
        b1 = min(b0 + per, npts)
        el = slice(b0 * n_el, b1 * n_el)
        sub = slice(sl.start + b0, sl.start + b1)
        block = problem if b0 == 0 and b1 == npts else build_problem(
            case, run.wind_speed[sub], run.omega[sub], run.pitch_deg[sub])
        partials = _element_partials(run, block, phi_root[el], b1 - b0, fast)
        finish_block(run, sub, block, sol.converged[el], t_span[el], q_span[el], partials)


def _element_partials(run: GradientRun, problem: ElementProblem, phi_root: np.ndarray,
                      npts: int, fast: bool) -> tuple:
    """The element chain's values and partials at the roots: in closed form where the case
    qualifies and the block has no edge it leaves out, else on forward-mode numbers."""
    got = element_chain.fast_partials(problem, phi_root, run.rho, run.flags) if fast else None
    if got is not None:
        return got
    return element_chain.dual_partials(run.seeds, problem, phi_root, npts, run.rho, run.flags)


def _output_gradients(run: GradientRun, values: dict[str, np.ndarray], torque: np.ndarray
                      ) -> dict[str, dict[str, np.ndarray]]:
    """Every output's gradient from the thrust's and torque's: P = omega Q; CP = P / (q A V),
    CT = T / (q A), CQ = Q / (q A R_s), q = rho V^2 / 2, A = pi R_s^2, R_s = R cos(precone)
    (eqs 2.1, 2.2, G10, 10.5)."""
    case, wind_speed, omega = run.case, run.wind_speed, run.omega
    rot = case.rotor
    beta = math.radians(rot.precone_deg)
    Rs = rot.swept_radius_m
    dRs = {"tip_radius_m": math.cos(beta), "precone_deg": -rot.tip_radius_m * math.sin(beta) * _DEG}
    grads: dict[str, dict[str, np.ndarray]] = RenamedKeys(
        {o: {} for o in (*OUTPUTS, *SPAN_OUTPUTS)})
    for v in (*SCALAR_VARIABLES, *STATION_VARIABLES):
        station = v in STATION_VARIABLES
        dT = run.sT[v] if station else run.gT[v]
        dQ = run.sQ[v] if station else run.gQ[v]
        col = (slice(None), None) if station else slice(None)
        dOm = RPM_TO_RAD_S if v == "rotor_speed_rpm" else 0.0
        dV = 1.0 if v == "wind_speed_m_s" else 0.0
        rs = dRs.get(v, 0.0) / Rs
        Vc = wind_speed[col]
        dP = omega[col] * dQ + torque[col] * dOm
        grads["thrust_N"][v] = dT
        grads["torque_Nm"][v] = dQ
        grads["power_W"][v] = dP
        # the coefficients are linear in the load: dP / (q A V) is the coefficient of dP
        grads["cp"][v] = power_coefficient(dP, run.rho, Rs, Vc) \
            - values["cp"][col] * (2 * rs + 3 * dV / Vc)
        grads["ct"][v] = thrust_coefficient(dT, run.rho, Rs, Vc) \
            - values["ct"][col] * (2 * rs + 2 * dV / Vc)
        grads["cq"][v] = torque_coefficient(dQ, run.rho, Rs, Vc) \
            - values["cq"][col] * (3 * rs + 2 * dV / Vc)
        if station:
            grads["thrust_per_span_N_m"][v] = run.spT[v]
            grads["torque_per_span_Nm_m"][v] = run.spQ[v]
    return grads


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


