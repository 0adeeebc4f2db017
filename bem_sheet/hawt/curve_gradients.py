"""The exact derivatives of the power curve (docs/theory.md section 6.1, eqs. O8-O15).

:func:`curve_gradients` differentiates every row of :func:`~bem_sheet.hawt.control.power_curve`
with respect to the blade (chord and twist at each station) and the controller (optimal
tip speed ratio, fine pitch), region by region, from the exact point derivatives of
:func:`~bem_sheet.hawt.gradients.point_gradients` at each point's operating point and
the rule that sets the point's pitch and rotor speed (its ``kind``): each controller relation
(a pitch held at rated power, at the pitch of most power, at the thrust cap; the rated wind
speed) is the implicit-function step of :mod:`bem_sheet.numerics.implicit`
(``implicit_slope``, eq. 10.1) on the point derivatives, and eq. O8 its total derivative
(``total_slope``, eq. 10.3); tests/test_energy_gradients.py holds them to central
differences and to the point derivatives of forward mode.

References
----------
.. [1] J. R. R. A. Martins and A. Ning, "Engineering Design Optimization", Cambridge
   University Press (2021), ch. 6 (implicit analytic derivatives).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..model.case import Case, Control
from ..model.constants import RAD_S_TO_RPM
from ..numerics.implicit import implicit_slope, total_slope
from .drivetrain import electrical_power_slope
from .gradients import point_gradients
from .hessian import pitch_second_derivatives
from .operating_points import speed_schedule_rpm

#: Most derivative values per column of a curve with derivatives (wind speeds x (2 x stations
#: + 2) variables): 2 million, 16 MB per column (some 55,000 wind speeds of a 17-station blade).
MAX_GRADIENT_VALUES = 2_000_000
#: The power curve's columns whose derivatives ``power_curve(derivatives=True)`` gives.
GRADIENT_COLUMNS = ("power_W", "electrical_power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq",
                    "pitch_deg", "rotor_speed_rpm", "tsr")
#: Their variables: the blade's, one value per station ((wind speeds, stations) arrays), and
#: the controller's ((wind speeds,) arrays).
CURVE_STATION_VARIABLES = ("chord_m", "twist_deg")
CURVE_CONTROL_VARIABLES = ("optimal_tsr", "fine_pitch_deg")
#: How a point's pitch is set (power_curve's ``kind``, for :func:`curve_gradients`): parked;
#: at fine pitch (its lower bound); the interior maximum of power over pitch (regions 1.5 and
#: 2.5); held at rated power (region 3); fixed at 90 deg (rated power not held); at the
#: peak-shaving thrust cap.
KIND_PARKED, KIND_FINE, KIND_MAX_POWER, KIND_RATED, KIND_FIXED, KIND_SHAVED = range(6)
_POINT_OUTPUTS = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq")

Block = dict[str, dict[str, np.ndarray]]


@dataclass
class _PointDerivatives:
    """The point derivatives of every operating point the curve needs, in parts (0: the
    curve's running points before peak shaving, 1: the shaved points, 2: the rated wind
    speed's point), with S stations and nv = 2 S + 2 variables."""

    pg: Any
    sizes: list[int]
    bounds: np.ndarray
    S: int
    nv: int

    def block(self, k: int) -> Block:
        """Part k's point derivatives: y -> {"x": direct (m, nv), "rpm", "pitch", "V": (m,)}."""
        sl = slice(self.bounds[k], self.bounds[k + 1])
        m, S = self.sizes[k], self.S
        out = {}
        for y in _POINT_OUTPUTS:
            g = self.pg.gradients[y] if self.pg is not None else {}
            direct = np.zeros((m, self.nv))
            if m:
                direct[:, :S] = g["chord_m"][sl]
                direct[:, S:2 * S] = g["twist_deg"][sl]
            out[y] = {"x": direct,
                      "rpm": g["rotor_speed_rpm"][sl] if m else np.zeros(0),
                      "pitch": g["pitch_deg"][sl] if m else np.zeros(0),
                      "V": g["wind_speed_m_s"][sl] if m else np.zeros(0)}
        return out


def _chain(b: Block, drpm: np.ndarray, dpitch: np.ndarray) -> dict[str, np.ndarray]:
    """Eq. O8 for every output (at a maximum-power pitch also for the power: eq. O11)."""
    out = {y: total_slope(total_slope(b[y]["x"], b[y]["rpm"][:, None], drpm),
                          b[y]["pitch"][:, None], dpitch)
           for y in _POINT_OUTPUTS}
    out["pitch_deg"], out["rotor_speed_rpm"] = dpitch, drpm
    return out


def _differentiate_points(case: Case, parts: list[tuple[np.ndarray, ...]], notes: list[str]
                          ) -> _PointDerivatives:
    """One point_gradients call for every part's operating points (V, omega, pitch)."""
    S = case.blade.sections
    sizes = [p[0].size for p in parts]
    bounds = np.concatenate([[0], np.cumsum(sizes)])
    pg = None
    if bounds[-1]:
        pg = point_gradients(case, *(np.concatenate([p[i] for p in parts]) for i in range(3)))
        notes += list(pg.notes)
        if not np.all(pg.converged):
            notes.append(f"{int((~np.asarray(pg.converged)).sum())} of {bounds[-1]} operating "
                         "points differentiated have elements that did not converge: their "
                         "derivatives are of the best estimate")
    return _PointDerivatives(pg, sizes, bounds, S, 2 * S + 2)


def _running_points(case: Case, b: Block, drpm_run: np.ndarray, k_run: np.ndarray,
                    V: np.ndarray, omega: np.ndarray, pitch: np.ndarray, nv: int,
                    notes: list[str]) -> dict[str, np.ndarray]:
    """Eq. O8 at the running points before peak shaving (``k_run`` their kinds; ``V``,
    ``omega``, ``pitch`` the whole curve's, for the maximum-power points ``kind ==
    KIND_MAX_POWER`` among them, which ``pitch`` indexes)."""
    S = case.blade.sections
    LAM, FINE = 2 * S, 2 * S + 1
    m = k_run.size
    drpm = np.zeros((m, nv))
    drpm[:, LAM] = drpm_run
    dpitch = np.zeros((m, nv))
    dpitch[k_run == KIND_FINE, FINE] = 1.0  # eq. O9
    rated_rows = k_run == KIND_RATED
    if rated_rows.any():  # eq. O10: eta P(x, pitch, omega) = P_rated
        P = b["power_W"]
        with np.errstate(divide="ignore", invalid="ignore"):
            dpitch[rated_rows] = implicit_slope(
                P["x"][rated_rows] + P["rpm"][rated_rows, None] * drpm[rated_rows],
                P["pitch"][rated_rows, None])
    maxp_rows = np.flatnonzero(k_run == KIND_MAX_POWER)
    if maxp_rows.size:  # eq. O12: dP/dpitch (x, pitch) = 0, second derivatives eq. 10.25
        hess = pitch_second_derivatives(case, V, omega, pitch)
        notes += [nt for nt in hess.notes if nt not in notes]
        p_pp = hess.power_pitch_pitch
        p_px = np.zeros((V.size, nv))
        p_px[:, :S] = hess.power_pitch_chord
        p_px[:, S:2 * S] = hess.power_pitch_twist
        concave = p_pp < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(concave[:, None], implicit_slope(p_px, p_pp[:, None]), 0.0)
        d[:, LAM:] = 0.0  # the speed at its limit, the pitch off its bound
        dpitch[maxp_rows] = d
        drpm[maxp_rows] = 0.0
        if not concave.all():
            notes.append(f"{int((~concave).sum())} maximum-power pitch(es) where the power is "
                         "not concave in pitch (a polar kink): d pitch/dx given as 0")
    return _chain(b, drpm, dpitch)


def _rated_point(br: Block | None, rated_V: float, R: float, lam_opt: float, on_r: bool,
                 S: int, nv: int) -> tuple[np.ndarray, np.ndarray | None]:
    """Eq. O14: the rated wind speed's derivatives dV_r/dx, and the thrust's there at fine
    pitch on the schedule (None without the rated point's block ``br``)."""
    LAM, FINE = 2 * S, 2 * S + 1
    dV = np.zeros(nv)
    if br is None:
        return dV, None
    drpm_r = np.zeros((1, nv))
    drpm_r[0, LAM] = rated_V / R * RAD_S_TO_RPM if on_r else 0.0
    rpm_per_V = lam_opt / R * RAD_S_TO_RPM if on_r else 0.0
    dpitch_r = np.zeros((1, nv))
    dpitch_r[0, FINE] = 1.0
    P = br["power_W"]
    along = P["V"][0] + P["rpm"][0] * rpm_per_V
    dV = implicit_slope(P["x"][0] + P["rpm"][0] * drpm_r[0] + P["pitch"][0] * dpitch_r[0], along)
    T = br["thrust_N"]
    dT_rated = (T["x"][0] + T["rpm"][0] * (drpm_r[0] + rpm_per_V * dV)
                + T["pitch"][0] * dpitch_r[0] + T["V"][0] * dV)
    return dV, dT_rated


def _by_variable(d: np.ndarray, S: int) -> dict[str, Any]:
    """A derivative vector (nv,) by variable: chord_m, twist_deg (stations,), optimal_tsr,
    fine_pitch_deg."""
    return {"chord_m": d[:S].copy(), "twist_deg": d[S:2 * S].copy(),
            "optimal_tsr": float(d[2 * S]), "fine_pitch_deg": float(d[2 * S + 1])}


def _shaved_points(bs: Block, d_cap: np.ndarray, drpm_cut: np.ndarray, peak_shaving: float,
                   S: int, nv: int) -> dict[str, np.ndarray]:
    """Eq. O15 at the points pitched to the thrust cap: T(x, pitch, omega) = F T_peak(x)
    (``d_cap`` = dT_peak/dx)."""
    shaved_cap = peak_shaving * d_cap
    drpm_s = np.zeros((drpm_cut.size, nv))
    drpm_s[:, 2 * S] = drpm_cut
    T = bs["thrust_N"]
    with np.errstate(divide="ignore", invalid="ignore"):
        # the implicit step (implicit_slope) of T - F T_peak = 0, the cap on the right
        dpitch_s = (shaved_cap[None, :] - T["x"] - T["rpm"][:, None] * drpm_s) / \
            T["pitch"][:, None]
    return _chain(bs, drpm_s, dpitch_s)


@renamed_keywords(lam_opt="optimal_tsr", V="wind_speed_m_s", omega="omega_rad_s",
                  pitch="pitch_deg", rated_V="rated_wind_speed_m_s")
def curve_gradients(case: Case, ctrl: Control, optimal_tsr: float, wind_speed_m_s: np.ndarray,
                    omega_rad_s: np.ndarray, wanted_rpm: np.ndarray, running: np.ndarray,
                    pitch_deg: np.ndarray, kind: np.ndarray, power_W: np.ndarray,
                    pre_shave: tuple[np.ndarray, np.ndarray, np.ndarray],
                    shaved: dict[str, Any] | None, rated_wind_speed_m_s: float | None
                    ) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, Any] | None,
                               list[str], tuple[float | None, dict[str, Any] | None]]:
    """The exact derivatives of the power curve (docs/theory.md section 6.1), region by
    region, from the exact point derivatives of :func:`bem_sheet.hawt.gradients.point_gradients`
    at each point's operating point (V m/s, omega rad/s, pitch deg).

    ``ctrl`` the controller with its drivetrain losses (for eq. O13), ``optimal_tsr`` the
    region-2 tip speed ratio, ``wanted_rpm`` the speed schedule before its limits (rpm),
    ``kind`` (:data:`KIND_FINE`, ...) how each point's pitch is set, ``power_W`` the
    aerodynamic power (W), ``pre_shave`` (pitch, kind, thrust) before peak shaving,
    ``shaved`` what :func:`~bem_sheet.hawt.pitch.peak_shave` returned,
    ``rated_wind_speed_m_s`` the rated wind speed (m/s). Every point's operating point
    moves with the variables x (chord, twist of each station; optimal TSR; fine pitch):

        dy/dx = dy/dx|_op + (dy/drpm) drpm/dx + (dy/dpitch) dpitch/dx        (O8)

    with drpm/d lambda = V/R 30/pi on the schedule (region 2), 0 at a speed limit; at fine
    pitch dpitch/d fine_pitch = 1 (O9); held at rated, eq. O10; at the maximum of power over
    pitch, eqs. O11-O12; at the thrust cap, eq. O15; parked: 0. Returns
    (gradients[column][variable]: (wind speeds, stations) or (wind speeds,) arrays, the
    rated wind speed's derivatives {variable: (stations,) array or float} (eq. O14; None
    without a rated wind speed), notes: which one-sided derivatives were given, (the thrust
    at the rated wind speed at fine pitch on the schedule, N, and its derivatives, eq. O14;
    None, None without a rated wind speed above cut-in))."""
    lam_opt, V, omega, pitch = optimal_tsr, wind_speed_m_s, omega_rad_s, pitch_deg
    rated_V = rated_wind_speed_m_s
    R = case.rotor.tip_radius_m
    S = case.blade.sections
    n = V.size
    nv = 2 * S + 2
    lo_rpm, hi_rpm = ctrl.min_rotor_speed_rpm, ctrl.max_rotor_speed_rpm
    on_schedule = running & (wanted_rpm > lo_rpm) & (wanted_rpm < hi_rpm)
    drpm_dlam = np.where(on_schedule, V / R * RAD_S_TO_RPM, 0.0)
    pitch_pre, kind_pre, _ = pre_shave
    run = np.flatnonzero(running)
    maxp = np.flatnonzero(kind_pre == KIND_MAX_POWER)
    cut = shaved["shaved"] if shaved is not None else np.zeros(0, dtype=int)
    has_rated = rated_V is not None and rated_V > ctrl.cut_in_wind_m_s
    # one call for every point needed: the curve's points (before peak shaving), the
    # shaved points, the rated wind speed's point (fine pitch on the schedule)
    parts = [(V[run], omega[run], pitch_pre[run]),
             (V[cut], omega[cut], pitch[cut])]
    on_r = False
    if has_rated:
        wanted_r, rpm_r = speed_schedule_rpm(ctrl, lam_opt, R, np.array([rated_V]))
        on_r = bool(lo_rpm < wanted_r[0] < hi_rpm)
        parts.append((np.array([rated_V]), rpm_r / RAD_S_TO_RPM,
                      np.array([ctrl.fine_pitch_deg])))
    notes: list[str] = []
    points = _differentiate_points(case, parts, notes)
    pre = _running_points(case, points.block(0), drpm_dlam[run], kind_pre[run], V[maxp],
                          omega[maxp], pitch_pre[maxp], nv, notes)
    # the rated wind speed (eq. O14) and the thrust there
    rated_grads: dict[str, Any] | None = None
    dT_rated = None
    rated_thrust: tuple[float | None, dict[str, Any] | None] = (None, None)
    if rated_V is not None:
        dV, dT_rated = _rated_point(points.block(2) if has_rated else None, rated_V, R,
                                    lam_opt, on_r, S, nv)
        rated_grads = _by_variable(dV, S)
        if dT_rated is not None:
            rated_thrust = (float(points.pg.values["thrust_N"][points.bounds[2]]),
                            _by_variable(dT_rated, S))
    # assembled over all wind speeds (parked: 0)
    full = {y: np.zeros((n, nv)) for y in (*_POINT_OUTPUTS, "pitch_deg", "rotor_speed_rpm")}
    for y in full:
        full[y][run] = pre[y]
    kind_final = kind_pre.copy()
    if cut.size:  # eq. O15: T(x, pitch, omega) = F T_peak(x)
        peak = shaved["peak_index"]
        if peak is None:
            d_cap = dT_rated if dT_rated is not None else np.zeros(nv)
        else:
            d_cap = full["thrust_N"][peak]
        post = _shaved_points(points.block(1), d_cap, drpm_dlam[cut], ctrl.peak_shaving, S, nv)
        for y in full:
            full[y][cut] = post[y]
        kind_final[cut] = KIND_SHAVED
    electrical = electrical_power_slope(ctrl, power_W)[:, None] * full["power_W"]
    held = kind_final == KIND_RATED
    electrical[held] = 0.0  # held at rated exactly
    for y in ("power_W", "cp"):
        full[y][held] = 0.0
    full["electrical_power_W"] = electrical
    full["tsr"] = full["rotor_speed_rpm"] * (R / np.where(V > 0, V, 1.0) / RAD_S_TO_RPM)[:, None]
    grads = {col: {"chord_m": full[col][:, :S], "twist_deg": full[col][:, S:2 * S],
                   "optimal_tsr": full[col][:, 2 * S], "fine_pitch_deg": full[col][:, 2 * S + 1]}
             for col in GRADIENT_COLUMNS}
    return grads, rated_grads, notes, rated_thrust
