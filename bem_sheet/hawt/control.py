"""The controller and the power curve it gives (docs/theory.md section 6).

:func:`power_curve` -- the power curve the turbine delivers under its controller (the
case's ``[control]`` table): region 1 and 4 parked below cut-in and above cut-out; region
2 at the optimal tip speed ratio and fine pitch; 1.5 and 2.5 at the lower and upper
rotor-speed limits, at the pitch of most power from fine pitch up (the minimum-pitch
schedule, as WISDEM's rotor_power and ROSCO's Cp-maximising pitch saturation:
:func:`~bem_sheet.hawt.pitch.max_power_pitch`); region 3 pitched to feather until the
electrical power equals the rated power (a bracketing root find in pitch, every wind speed
at once: :func:`~bem_sheet.hawt.pitch.rated_roots`). The rated wind speed is found, not
given. Optional: peak shaving (thrust capped at a fraction of its unconstrained peak,
ROSCO's PS_Percent: :func:`~bem_sheet.hawt.pitch.peak_shave`) and WISDEM's drivetrain-loss
model (:func:`~bem_sheet.hawt.drivetrain.drivetrain_efficiency`); a motoring point
(aerodynamic power < 0) is noted, its electrical power P / eta.

The power curve runs in named steps (:func:`power_curve` calls them in order): the wind
speeds, the speed schedule, one merged first solve (fine pitch, the pitch steps that
bracket region 3, the minimum-pitch scan), region 3 with the rated wind speed, the
speed-limited regions, peak shaving, and the table.

Every number comes from the one solver core (:func:`bem_sheet.hawt.rotor.point_loads`).

References
----------
.. [1] NREL ROSCO, ``rosco/toolbox/controller.py``.
.. [2] NREL WISDEM, ``wisdem/rotorse/rotor_power.py``.
.. [3] J. M. Jonkman et al., "Definition of a 5-MW Reference Wind Turbine for Offshore
   System Development", NREL/TP-500-38060 (2009), ch. 7 (the baseline control system).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize_scalar

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.case import MAX_WIND_SPEED_M_S, Case, Control
from ..model.checks import check_power_curve
from ..model.constants import BETZ_LIMIT, RPM_TO_RAD_S
from .curve_gradients import (
    KIND_FINE,
    KIND_FIXED,
    KIND_MAX_POWER,
    KIND_PARKED,
    KIND_RATED,
    MAX_GRADIENT_VALUES,
    curve_gradients,
)
from .drivetrain import at_rated, electrical_power
from .gradients import point_gradients
from .operating_points import (
    TOTAL_KEYS,
    RootHistory,
    point_totals,
    require_control,
    speed_schedule_rpm,
)
from .pitch import (
    PITCH_BRACKET_STEPS_DEG,
    PROBE_SPAN,
    max_power_pitch,
    min_pitch_scan,
    peak_shave,
    rated_roots,
)
from .rotor import MAX_SWEEP_POINTS, check_element_points, sweep
from .rotor_coefficients import wind_power

#: Regions of the power curve (the ``region`` column).
REGION_PARKED_LOW, REGION_MIN_SPEED, REGION_2, REGION_MAX_SPEED, REGION_3, REGION_PARKED_HIGH = (
    1.0, 1.5, 2.0, 2.5, 3.0, 4.0)
#: Pitch of a parked rotor (feathered), deg.
PARKED_PITCH_DEG = 90.0

POWER_CURVE_COLUMNS = ["wind_speed_m_s", "region", "rotor_speed_rpm", "pitch_deg", "tsr",
                       "power_W", "electrical_power_W", "cp", "ct", "cq", "thrust_N",
                       "torque_Nm", "converged", "parked", "note"]
#: Most element roots (wind speeds x elements x 16) the power curve keeps for its warm
#: starts: 20 million (160 MB), some 73,000 wind speeds of a 17-element blade.
WARM_START_MAX_VALUES = 20_000_000
#: The default wind speeds' step, cut-in to cut-out (m/s).
WIND_STEP_M_S = 0.5
_OUTPUTS = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq")


def optimal_tsr(case: Case, pitch_deg: float | None = None) -> tuple[float, float]:
    """The tip speed ratio of maximum power coefficient at a pitch (docs/theory.md section 6,
    region 2).

    Parameters
    ----------
    case : Case
        The rotor.
    pitch_deg : float, optional
        The blade pitch (deg); default the controller's fine pitch, or the operating pitch
        of a case without ``[control]``.

    Returns
    -------
    tsr, cp : float
        The tip speed ratio lambda (-) of the largest Cp (eq. 5.15 of the BEM solve; the
        lambda_opt of eq. O2) and that Cp: a 0.05 grid over TSR 1-20, refined by a bounded scalar minimisation
        (scipy's ``minimize_scalar``) to 1e-7.
    """
    if pitch_deg is None:
        pitch_deg = case.control.fine_pitch_deg if case.control else case.operating.pitch_deg
    grid = np.round(np.arange(1.0, 20.0 + 1e-9, 0.05), 10)
    df = sweep(case, tsr=grid, pitch_deg=pitch_deg)
    i = int(np.argmax(df.cp.to_numpy()))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]

    def neg_cp(x: float) -> float:
        return -float(sweep(case, tsr=[x], pitch_deg=pitch_deg).cp.iloc[0])

    res = minimize_scalar(neg_cp, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-7})
    best = float(res.x) if -res.fun >= df.cp.iloc[i] else float(grid[i])
    return best, -neg_cp(best)


@dataclass
class _Curve:
    """The power curve between its steps: one entry per wind speed (``n`` of them)."""

    case: Case
    ctrl: Control  # at rated (eta at rated power: region 3 and the rated wind speed)
    lam_opt: float
    V: np.ndarray
    running: np.ndarray
    wanted: np.ndarray  # the speed schedule before its limits (rpm)
    rpm_run: np.ndarray
    omega: np.ndarray
    region: np.ndarray
    pitch: np.ndarray
    kind: np.ndarray  # how each point's pitch is set (curve_gradients): parked, fine, ...
    out: dict[str, np.ndarray]
    converged: np.ndarray
    note: np.ndarray
    n_keep: int  # element roots kept per wind speed for the warm starts (0: none)
    phi_fine: np.ndarray


def curve_wind_speeds(case: Case, wind_speed_m_s: Sequence[float] | np.ndarray | None = None
                      ) -> np.ndarray:
    """The wind speeds (m/s) :func:`power_curve` solves for ``case`` (with the same checks):
    ``wind_speed_m_s`` as given, or cut-in to cut-out by :data:`WIND_STEP_M_S`."""
    return _wind_speeds(case, require_control(case), wind_speed_m_s)


def _wind_speeds(case: Case, ctrl: Control,
                 wind_speed_m_s: Sequence[float] | np.ndarray | None) -> np.ndarray:
    """The curve's wind speeds (m/s): as given (checked), or cut-in to cut-out by
    :data:`WIND_STEP_M_S`."""
    if wind_speed_m_s is None:
        n = int(math.floor((ctrl.cut_out_wind_m_s - ctrl.cut_in_wind_m_s) / WIND_STEP_M_S
                           + 1e-9)) + 1
        V = np.round(ctrl.cut_in_wind_m_s + WIND_STEP_M_S * np.arange(n), 10)
    else:
        V = np.atleast_1d(np.asarray(wind_speed_m_s, dtype=float))
    if V.ndim != 1 or V.size == 0 or not np.all(np.isfinite(V)) or np.any(V < 0) or \
            np.any(V > MAX_WIND_SPEED_M_S):
        raise InputError(f"wind speeds must be finite numbers in [0, {MAX_WIND_SPEED_M_S:g}] m/s",
                         key="wind_speed_m_s", value=V.tolist()[:5])
    if V.size > MAX_SWEEP_POINTS:
        raise InputError(f"{V.size} wind speeds; at most {MAX_SWEEP_POINTS:,}",
                         key="wind_speed_m_s", show_value=False)
    check_element_points(case, V.size, "wind_speed_m_s")
    return V


def _refuse_derivatives(case: Case, V: np.ndarray) -> None:
    """A model point_gradients refuses, or too many values: refused now, before the
    curve's work."""
    values = V.size * (2 * case.blade.sections + 2)
    if values > MAX_GRADIENT_VALUES:
        raise InputError(f"derivatives of {V.size:,} wind speeds x "
                         f"{2 * case.blade.sections + 2} variables = {values:,} values per "
                         f"column; at most {MAX_GRADIENT_VALUES:,}", key="wind_speed_m_s",
                         show_value=False)
    op = case.operating
    point_gradients(case, np.array([op.wind_speed_m_s]), np.array([op.omega_rad_s]),
                    np.array([op.pitch_deg]))


def _schedule(case: Case, ctrl: Control, lam_opt: float, V: np.ndarray) -> _Curve:
    """The speed schedule and the regions it gives (before region 3 is known)."""
    R = case.rotor.tip_radius_m
    n = V.size
    running = (V >= ctrl.cut_in_wind_m_s) & (V <= ctrl.cut_out_wind_m_s)
    wanted, rpm_run = speed_schedule_rpm(ctrl, lam_opt, R, V)
    omega = rpm_run * RPM_TO_RAD_S
    region = np.where(wanted < ctrl.min_rotor_speed_rpm, REGION_MIN_SPEED,
                      np.where(wanted > ctrl.max_rotor_speed_rpm, REGION_MAX_SPEED, REGION_2))
    region = np.where(V < ctrl.cut_in_wind_m_s, REGION_PARKED_LOW,
                      np.where(V > ctrl.cut_out_wind_m_s, REGION_PARKED_HIGH, region))
    n_el = case.blade.sections * case.sectors
    # the element roots kept for the pitch iteration's warm starts: none where they would
    # take more memory than WARM_START_MAX_VALUES (the solves then start cold)
    n_keep = n_el if n * n_el * RootHistory.COLUMNS <= WARM_START_MAX_VALUES else 0
    return _Curve(case, ctrl, lam_opt, V, running, wanted, rpm_run, omega, region,
                  pitch=np.full(n, ctrl.fine_pitch_deg),
                  kind=np.where(running, KIND_FINE, KIND_PARKED),
                  out={k: np.zeros(n) for k in _OUTPUTS},
                  converged=np.ones(n, dtype=bool), note=np.array([""] * n, dtype=object),
                  n_keep=n_keep, phi_fine=np.full((n, n_keep), np.nan))


def _first_solve(c: _Curve, progress: Callable[[int, int], None] | None
                 ) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                            np.ndarray]:
    """One solve: every running wind speed at fine pitch, the pitch steps of region 3
    where Betz's limit allows it, the minimum-pitch scan of region 1.5 and the probe of
    region 2.5. Fills ``c.out``, ``c.converged`` and ``c.phi_fine`` from the fine pitch.
    Returns (the solve's totals, the wind speeds stepped, the pitch steps, the scanned,
    the probed, the scan's pitches)."""
    case, ctrl, V, running, region = c.case, c.ctrl, c.V, c.running, c.region
    idx = np.flatnonzero(running)
    steps = _pitch_steps(ctrl.fine_pitch_deg)
    # region 3 needs eff x P > rated, so eff x (Betz's 16/27) x 1/2 rho A V^3 > rated: the
    # pitch steps that bracket its pitch are solved there in the same solve as fine pitch
    wind = wind_power(case.operating.air_density_kg_m3, case.rotor.swept_radius_m, V)
    maybe = np.flatnonzero(running & (ctrl.drivetrain_efficiency * BETZ_LIMIT * wind
                                      > ctrl.rated_power_W))
    # the minimum-pitch scan (max_power_pitch) of region 1.5 in the same solve; of region
    # 2.5 by the schedule (mostly region 3) only the probe, whether the power rises from
    # fine pitch: the rest of its scan waits for the fine-pitch power
    scan_idx = np.flatnonzero(running & (region == REGION_MIN_SPEED)) \
        if not ctrl.fix_pitch_region_1_5 else np.zeros(0, dtype=int)
    # (those up to PROBE_SPAN x the wind speed where region 2.5 begins: rated lies there)
    start_25 = ctrl.max_rotor_speed_rpm * RPM_TO_RAD_S * case.rotor.tip_radius_m / c.lam_opt
    probe_idx = np.flatnonzero(running & (region == REGION_MAX_SPEED)
                               & (V <= PROBE_SPAN * start_25))
    scan_deg = min_pitch_scan(ctrl.fine_pitch_deg)
    tot = _points_at_steps(case, V, c.omega, idx, maybe, steps, progress,
                           keep_phi=c.n_keep > 0,
                           scans=[(scan_idx, scan_deg), (probe_idx, scan_deg[:1])])
    if idx.size:
        for k in c.out:
            c.out[k][idx] = tot["fine"][k]
        c.converged[idx] = tot["fine"]["converged"]
        c.phi_fine[idx] = tot["fine"]["phi"]
    return tot, maybe, steps, scan_idx, probe_idx, scan_deg


def _region_3(c: _Curve, tot: dict[str, Any], maybe: np.ndarray, steps: np.ndarray
              ) -> tuple[dict[str, Any], list[tuple[float, float, np.ndarray]] | None]:
    """Region 3 (pitch to feather until the electrical power equals the rated power) and
    the rated wind speed: one vectorized root find over all of them (rated_roots).
    Updates the curve's rows; returns (rated_roots' result, the rated wind speed's
    bracket or None)."""
    case, ctrl, V, running, omega = c.case, c.ctrl, c.V, c.running, c.omega
    rated = ctrl.rated_power_W
    fine = ctrl.drivetrain_efficiency * c.out["power_W"].copy()
    above = np.flatnonzero(running & (fine > rated))
    below = np.flatnonzero(running & (fine < rated))
    over = np.flatnonzero(running & (fine >= rated))
    bracket = None
    if below.size and over.size and V[below].max() < V[over].min():
        lo_i, hi_i = below[np.argmax(V[below])], over[np.argmin(V[over])]
        ends = [lo_i, hi_i]
        beyond = np.flatnonzero(running & (V > V[hi_i]))
        if beyond.size:  # a third point for the first interpolation step
            ends.append(beyond[np.argmin(V[beyond])])
        bracket = [(float(V[i]), (fine[i] - rated) / rated, c.phi_fine[i]) for i in ends]
    # the pitch steps where they are not solved yet (a power above Betz's: not expected)
    have = np.isin(above, maybe)
    grid = {k: np.zeros((above.size, steps.size) + v.shape[2:], dtype=v.dtype)
            for k, v in tot["steps"].items()}
    at = np.searchsorted(maybe, above[have])
    for k, v in tot["steps"].items():
        grid[k][have] = v[at]
    if not have.all():
        extra = _points_at_steps(case, V, omega, np.zeros(0, dtype=int), above[~have],
                                 steps, keep_phi=c.n_keep > 0)["steps"]
        for k, v in extra.items():
            grid[k][~have] = v
    roots = rated_roots(case, ctrl, c.lam_opt, V[above], omega[above],
                        (fine[above] - rated) / rated, c.phi_fine[above], steps, grid, bracket)
    if above.size:
        c.pitch[above] = roots["pitch"]
        c.kind[above] = np.where(roots["held"], KIND_RATED, KIND_FIXED)
        c.region[above] = REGION_3
        for k in c.out:
            c.out[k][above] = roots["totals"][k]
        held, solved = roots["held"], roots["solved"]
        c.converged[above] = held & solved & roots["totals"]["converged"]
        c.note[above[~held]] = "rated power cannot be held: power stays above it even " \
                               "at 90 deg pitch"
        c.note[above[held & ~solved]] = "the pitch root find did not reach the rated power"
        c.note[above[held & solved & ~roots["totals"]["converged"]]] = \
            "elements did not converge"
    return roots, bracket


def _speed_limited(c: _Curve, tot: dict[str, Any], scan_idx: np.ndarray,
                   probe_idx: np.ndarray, scan_deg: np.ndarray) -> None:
    """Regions 1.5 and 2.5 (the rotor speed at a limit, below rated): the minimum-pitch
    schedule, the pitch of most power (max_power_pitch); kept at fine pitch where that
    power would exceed rated (a wind speed just below rated in region 2.5), and in region
    1.5 with fix_pitch_region_1_5 (WISDEM's fix_pitch_regI12). Updates the curve's rows."""
    case, ctrl, V, omega, region, out = c.case, c.ctrl, c.V, c.omega, c.region, c.out
    n_keep = c.n_keep
    if not scan_deg.size:  # a fine pitch at feather (90 deg): no pitch above it to scan
        return
    low = scan_idx[region[scan_idx] == REGION_MIN_SPEED]
    # region 2.5 where the power rises from fine pitch to the probe: the rest of the scan
    # (the whole scan where the probe was not solved)
    probe = tot["scans"][1]
    at = np.searchsorted(probe_idx, probe_idx[region[probe_idx] == REGION_MAX_SPEED])
    rises = probe["power_W"][at, 0] > out["power_W"][probe_idx[at]]
    high = probe_idx[at[rises]]
    unprobed = np.setdiff1d(np.flatnonzero(c.running & (region == REGION_MAX_SPEED)),
                            probe_idx)
    limited = np.concatenate([low, high, unprobed])
    if not limited.size:
        return
    scan = {k: v[np.searchsorted(scan_idx, low)] for k, v in tot["scans"][0].items()}
    if high.size or unprobed.size:  # solved now
        rest = scan_deg[1:]
        sel = np.concatenate([np.repeat(high, rest.size), np.repeat(unprobed, scan_deg.size)])
        x = np.concatenate([np.tile(rest, high.size), np.tile(scan_deg, unprobed.size)])
        phi_h = np.empty(sel.size * n_keep)
        more = point_totals(case, V[sel], omega[sel], x, phi_out=phi_h if n_keep else None)
        more["phi"] = phi_h.reshape(sel.size, n_keep)
        k = high.size * rest.size
        shape = (high.size, rest.size), (unprobed.size, scan_deg.size)
        scan = {name: np.concatenate([
            scan[name],
            np.concatenate([probe[name][at[rises]],
                            more[name][:k].reshape(shape[0] + scan[name].shape[2:])], axis=1),
            more[name][k:].reshape(shape[1] + scan[name].shape[2:])]) for name in scan}
    mp = max_power_pitch(case, ctrl, V[limited], omega[limited],
                         {k: (c.converged if k == "converged" else out[k])[limited]
                          for k in TOTAL_KEYS}, c.phi_fine[limited], scan=scan)
    use = electrical_power(ctrl, mp["totals"]["power_W"]) < ctrl.rated_power_W
    idx_l = limited[use]
    c.pitch[idx_l] = mp["pitch"][use]
    for k in out:
        out[k][idx_l] = mp["totals"][k][use]
    c.converged[idx_l] = mp["totals"]["converged"][use] & mp["found"][use]
    c.kind[idx_l] = np.where(mp["pitch"][use] > ctrl.fine_pitch_deg, KIND_MAX_POWER, KIND_FINE)
    c.note[idx_l[~mp["found"][use]]] = "the maximum-power pitch was not found"


def _table(c: _Curve, losses: tuple[float, float, float] | None) -> pd.DataFrame:
    """The curve's rows as a table (:data:`POWER_CURVE_COLUMNS`), flags noted."""
    running, out, note = c.running, c.out, c.note
    note[running & ~c.converged & (note == "")] = "elements did not converge"
    motoring = running & (out["power_W"] < 0)
    note[motoring] = np.where(note[motoring] == "", "motoring",
                              np.char.add(note[motoring].astype(str), "; motoring"))
    R = c.case.rotor.tip_radius_m
    return pd.DataFrame({
        "wind_speed_m_s": c.V,
        "region": c.region,
        "rotor_speed_rpm": np.where(running, c.rpm_run, 0.0),
        "pitch_deg": np.where(running, c.pitch, PARKED_PITCH_DEG),
        "tsr": np.where(running, c.omega * R / np.where(c.V > 0, c.V, 1.0), 0.0),
        "power_W": out["power_W"],
        "electrical_power_W": electrical_power(replace(c.ctrl, drivetrain_losses=losses),
                                               out["power_W"]),
        "cp": out["cp"],
        "ct": out["ct"],
        "cq": out["cq"],
        "thrust_N": out["thrust_N"],
        "torque_Nm": out["torque_Nm"],
        "converged": c.converged,
        "parked": ~running,
        "note": note.astype(str),
    })


def power_curve(case: Case, wind_speed_m_s: Sequence[float] | np.ndarray | None = None,
                *, progress: Callable[[int, int], None] | None = None,
                derivatives: bool = False, refuse_no_power: bool = True) -> pd.DataFrame:
    """The power curve under the case's controller, one row per wind speed (docs/theory.md
    section 6, eqs. O1-O4; its derivatives section 6.1, eqs. O7-O15).

    Parameters
    ----------
    case : Case
        A rotor with a ``[control]`` table.
    wind_speed_m_s : array_like, optional
        The wind speeds (m/s, in [0, 200]); default cut-in to cut-out by 0.5 m/s.
    progress : callable, optional
        ``progress(done, total)`` during the first solve.
    derivatives : bool
        Also the curve's exact derivatives (``df.attrs["gradients"]``, below).
    refuse_no_power : bool
        Refuse a curve that never delivers power (an InputError naming the controller's
        keys); False returns it (the optimiser's trial blades).

    Returns
    -------
    pandas.DataFrame
        Columns wind_speed_m_s, region (1, 1.5, 2, 2.5, 3, 4), rotor_speed_rpm, pitch_deg,
        tsr, power_W (aerodynamic), electrical_power_W
        (:func:`~bem_sheet.hawt.drivetrain.electrical_power`: eta x power_W, or
        power_W / eta where the rotor motors), cp, ct, cq, thrust_N, torque_Nm, converged,
        parked, note (why a point is flagged, or "motoring").
        ``df.attrs``: rated_wind_speed_m_s (found: where the fine-pitch power at the speed
        schedule reaches rated), optimal_tsr, rated_power_W, drivetrain_efficiency (at rated
        power), drivetrain_losses, peak_shaving, warnings.
        With ``derivatives=True`` also ``df.attrs["gradients"][column][variable]`` (the
        curve's exact derivatives, eqs. O8-O15,
        :func:`~bem_sheet.hawt.curve_gradients.curve_gradients`: columns
        :data:`~bem_sheet.hawt.curve_gradients.GRADIENT_COLUMNS`, variables chord_m and
        twist_deg as (wind speeds, stations) arrays, optimal_tsr and fine_pitch_deg as
        (wind speeds,)), ``rated_wind_speed_gradients`` and ``rated_thrust_gradients``
        ({variable: (stations,) array or float}, eq. O14), ``rated_thrust_N``,
        ``gradient_wind_speeds_m_s`` (the rows the gradients are of) and
        ``gradient_notes``; the curve's numbers are the same.

    Raises
    ------
    InputError
        A case without ``[control]``, wind speeds out of range; with ``derivatives``, a
        model point_gradients refuses, or more than :data:`MAX_GRADIENT_VALUES` values.

    Notes
    -----
    Regions 1.5 and 2.5 at the pitch of most power
    (:func:`~bem_sheet.hawt.pitch.max_power_pitch`; region 1.5 at fine pitch with
    ``fix_pitch_region_1_5``); with ``peak_shaving`` the thrust capped
    (:func:`~bem_sheet.hawt.pitch.peak_shave`).
    """
    ctrl = require_control(case)
    V = _wind_speeds(case, ctrl, wind_speed_m_s)
    if derivatives:
        _refuse_derivatives(case, V)
    losses = ctrl.drivetrain_losses
    ctrl = at_rated(ctrl)  # region 3 and the rated wind speed: eta at rated power
    lam_opt = ctrl.optimal_tsr if ctrl.optimal_tsr is not None else optimal_tsr(case)[0]
    c = _schedule(case, ctrl, lam_opt, V)
    tot, maybe, steps, scan_idx, probe_idx, scan_deg = _first_solve(c, progress)
    roots, bracket = _region_3(c, tot, maybe, steps)
    _speed_limited(c, tot, scan_idx, probe_idx, scan_deg)
    pre_shave = (c.pitch.copy(), c.kind.copy(), c.out["thrust_N"].copy())
    unshaved_W = c.out["power_W"][c.running].copy()
    shaved = None
    if ctrl.peak_shaving is not None:
        shaved = peak_shave(case, ctrl, V, c.omega, c.running, c.pitch, c.out, c.converged,
                            c.note, roots["rated_wind_speed"] if bracket is not None else None,
                            lam_opt)
    df = _table(c, losses)
    _check_curve(case, ctrl, df, unshaved_W, refuse_no_power)
    rated_V = roots["rated_wind_speed"] if bracket is not None else \
        rated_wind_speed(case, lam_opt)
    n = V.size
    warn = []
    if (~c.converged).any():
        warn.append(f"{int((~c.converged).sum())} of {n} wind speeds are flagged (column note)")
    motoring = c.running & (c.out["power_W"] < 0)
    if motoring.any():
        warn.append(f"{int(motoring.sum())} of {n} wind speeds motor: aerodynamic power below "
                    "zero (column note)")
    df.attrs.update({"rated_wind_speed_m_s": rated_V, "optimal_tsr": lam_opt,
                     "rated_power_W": ctrl.rated_power_W,
                     "drivetrain_efficiency": ctrl.drivetrain_efficiency,
                     "drivetrain_losses": losses, "peak_shaving": ctrl.peak_shaving,
                     "warnings": warn})
    if derivatives:
        grads, rated_grads, notes, rated_thrust = curve_gradients(
            case, replace(ctrl, drivetrain_losses=losses), lam_opt, V, c.omega, c.wanted,
            c.running, c.pitch, c.kind, c.out["power_W"], pre_shave, shaved, rated_V)
        df.attrs.update({"gradients": grads, "rated_wind_speed_gradients": rated_grads,
                         "rated_thrust_N": rated_thrust[0],
                         "rated_thrust_gradients": rated_thrust[1],
                         "gradient_wind_speeds_m_s": V.copy(), "gradient_notes": notes})
    return df


def control_keys(ctrl: Control) -> str:
    """The controller keys that set where the rotor delivers power, with their values (for
    the messages that refuse a curve)."""
    return (f"control (fine_pitch_deg = {ctrl.fine_pitch_deg:g}, rated_power_W = "
            f"{ctrl.rated_power_W:g}, min_rotor_speed_rpm = {ctrl.min_rotor_speed_rpm:g}, "
            f"max_rotor_speed_rpm = {ctrl.max_rotor_speed_rpm:g})")


def _check_curve(case: Case, ctrl: Control, df: pd.DataFrame, unshaved_W: np.ndarray,
                 refuse: bool = True) -> None:
    """Refuse a curve that never delivers power, naming the key that made it so: the peak
    shaving where the curve delivered power before its thrust cap (``unshaved_W``, the
    running points' aerodynamic power before it), else the controller's keys with their
    values. Stores the source and those keys in ``df.attrs`` (the AEP's refusal names them)."""
    src = str(case.path or case.title or "case")
    keys = control_keys(ctrl)
    df.attrs.update({"source": src, "control_keys": keys})
    if not refuse:
        return
    running = ~df["parked"].to_numpy(dtype=bool)
    power = df["electrical_power_W"].to_numpy(dtype=float)
    if ctrl.peak_shaving is not None and running.sum() > 1 and not np.any(power[running] > 0) \
            and np.any(unshaved_W > 0):
        raise InputError(f"capping the thrust at this fraction of its peak leaves the power "
                         f"curve negative or zero at every wind speed (largest "
                         f"{float(np.nanmax(power[running])):.6g} W; without the cap "
                         f"{float(np.nanmax(unshaved_W)):.6g} W aerodynamic); allowed: a "
                         "fraction in (0, 1] that leaves the rotor delivering power",
                         source=src, key="control.peak_shaving", value=ctrl.peak_shaving)
    check_power_curve(power, df["parked"], src, keys)


def _pitch_steps(fine_pitch_deg: float) -> np.ndarray:
    """The pitch steps of :data:`~bem_sheet.hawt.pitch.PITCH_BRACKET_STEPS_DEG` below 90 deg
    (deg); 90 deg alone when there are none."""
    steps = [fine_pitch_deg + d for d in PITCH_BRACKET_STEPS_DEG if fine_pitch_deg + d < 90.0]
    return np.array(steps or [90.0])


def _points_at_steps(case: Case, V: np.ndarray, omega: np.ndarray, fine: np.ndarray,
                     stepped: np.ndarray, steps: np.ndarray,
                     progress: Callable[[int, int], None] | None = None, *,
                     keep_phi: bool = True,
                     scans: Sequence[tuple[np.ndarray, np.ndarray]] = ()
                     ) -> dict[str, Any]:
    """One solve: the wind speeds ``V[fine]`` at fine pitch and ``V[stepped]`` at each of
    the pitch ``steps`` (at the scheduled ``omega``), and for each of ``scans`` =
    [(indices, pitches), ...] those wind speeds at each of those pitches (the
    minimum-pitch scan of :func:`~bem_sheet.hawt.pitch.max_power_pitch`). Returns the rotor totals and element
    roots (``phi``, rad; none, a width of 0, unless ``keep_phi``) of each: "fine" one row
    per wind speed, "steps" and each of "scans" (wind speed, pitch) arrays, phi (wind
    speed, pitch, element)."""
    ctrl = require_control(case)
    n_el = case.blade.sections * case.sectors if keep_phi else 0
    ns = steps.size
    Vs = np.concatenate([V[fine], np.repeat(V[stepped], ns),
                         *(np.repeat(V[si], sp.size) for si, sp in scans)])
    ws = np.concatenate([omega[fine], np.repeat(omega[stepped], ns),
                         *(np.repeat(omega[si], sp.size) for si, sp in scans)])
    ps = np.concatenate([np.full(fine.size, ctrl.fine_pitch_deg), np.tile(steps, stepped.size),
                         *(np.tile(sp, si.size) for si, sp in scans)])
    phi = np.empty(Vs.size * n_el)
    if Vs.size:
        tot = point_totals(case, Vs, ws, ps, progress, phi_out=phi if keep_phi else None)
    else:
        tot = {k: np.zeros(0) for k in ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq")}
        tot["converged"] = np.zeros(0, dtype=bool)
    tot["phi"] = phi.reshape(Vs.size, n_el)
    k, k2 = fine.size, fine.size + stepped.size * ns
    out: dict[str, Any] = {
        "fine": {name: v[:k] for name, v in tot.items()},
        "steps": {name: v[k:k2].reshape((stepped.size, ns) + v.shape[1:])
                  for name, v in tot.items()},
        "scans": []}
    for si, sp in scans:
        k3 = k2 + si.size * sp.size
        out["scans"].append({name: v[k2:k3].reshape((si.size, sp.size) + v.shape[1:])
                             for name, v in tot.items()})
        k2 = k3
    return out


def _region_2_tsr(case: Case, ctrl: Control) -> float:
    """The controller's optimal tip speed ratio, or the one :func:`optimal_tsr` finds."""
    return ctrl.optimal_tsr or optimal_tsr(case)[0]


@renamed_keywords(optimal="optimal_tsr", bracket="bracket_m_s")
def rated_wind_speed(case: Case, optimal_tsr: float | None = None,
                     bracket_m_s: tuple[float, float] | None = None) -> float | None:
    """The rated wind speed: where the electrical power at fine pitch, on the controller's
    speed schedule, reaches the rated power (docs/theory.md section 6, eq. O14's V_r).

    Parameters
    ----------
    case : Case
        A rotor with a ``[control]`` table.
    optimal_tsr : float, optional
        The region-2 tip speed ratio (-); default the controller's, else
        :func:`optimal_tsr`'s.
    bracket_m_s : (float, float), optional
        Wind speeds (m/s) either side of it, tried first.

    Returns
    -------
    float or None
        The wind speed (m/s; scipy's brentq on a single operating point, xtol 1e-10), the
        cut-in wind speed where the power is at rated there already, None when it does not
        reach rated between cut-in and cut-out.
    """
    ctrl = at_rated(require_control(case))
    lam = optimal_tsr if optimal_tsr is not None else _region_2_tsr(case, ctrl)
    R = case.rotor.tip_radius_m

    def excess(v: float) -> float:
        w = speed_schedule_rpm(ctrl, lam, R, np.array([v]))[1] * RPM_TO_RAD_S
        tot = point_totals(case, np.array([v]), w, np.array([ctrl.fine_pitch_deg]))
        return float(ctrl.drivetrain_efficiency * tot["power_W"][0] - ctrl.rated_power_W)

    if bracket_m_s is not None:
        fa, fb = excess(bracket_m_s[0]), excess(bracket_m_s[1])
        if fa < 0 <= fb:
            return float(brentq(excess, bracket_m_s[0], bracket_m_s[1], xtol=1e-10,
                                rtol=1e-14))
    a, b = ctrl.cut_in_wind_m_s, ctrl.cut_out_wind_m_s
    if excess(a) >= 0:
        return a
    if excess(b) < 0:
        return None
    return float(brentq(excess, a, b, xtol=1e-10, rtol=1e-14))
