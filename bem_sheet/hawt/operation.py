"""Operating a HAWT across the wind range (docs/theory.md section 6).

* :func:`power_curve` -- the power curve the turbine delivers under its controller
  (the case's ``[control]`` table): region 1 and 4 parked below cut-in and above
  cut-out; region 2 at the optimal tip speed ratio and fine pitch; 1.5 and 2.5 at the
  lower and upper rotor-speed limits, at the pitch of most power from fine pitch up (the
  minimum-pitch schedule, as WISDEM's rotor_power and ROSCO's Cp-maximising pitch
  saturation: :func:`max_power_pitch`); region 3 pitched to feather until the
  electrical power equals the rated power (a bracketing root find in pitch, every wind
  speed at once). The rated wind speed is found, not given. Optional: peak shaving
  (thrust capped at a fraction of its unconstrained peak, ROSCO's PS_Percent) and
  WISDEM's drivetrain-loss model (:func:`drivetrain_efficiency`); a motoring point
  (aerodynamic power < 0) is noted, its electrical power P / eta.
* :func:`aep` -- annual energy by the IEC 61400-12-1 bin formula with a Weibull (or
  Rayleigh) wind distribution, and the capacity factor.
* :func:`cp_surface` -- Cp, Ct, Cq against tip speed ratio and pitch (the tables a
  controller is tuned on), and :func:`write_rosco` / :func:`read_rosco` for the
  ROSCO-style ``Cp_Ct_Cq.txt`` file that controller tools read.

Every number comes from the one solver core (:func:`bem_sheet.hawt.api.point_loads`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import brentq, minimize_scalar
from scipy.special import gamma as gamma_function

from ..errors import InputError
from ..inputs.case import load_case
from ..inputs.fileio import atomic_write_text, read_text
from ..model.case import MAX_WIND_SPEED_M_S, Case, Control
from ..model.checks import check_power_curve
from .api import (
    MAX_SWEEP_POINTS,
    build_problem,
    check_element_points,
    point_loads,
    residual_and_torque,
    rotor_totals,
    sweep,
)
from .gradients import point_gradients
from .hessian import pitch_second_derivatives
from .solvers import chandrupatla, warm_brackets

#: Hours in a year (IEC 61400-12-1: N_h = 8760 h).
HOURS_PER_YEAR = 8760.0
#: Regions of the power curve (the ``region`` column).
REGION_PARKED_LOW, REGION_MIN_SPEED, REGION_2, REGION_MAX_SPEED, REGION_3, REGION_PARKED_HIGH = (
    1.0, 1.5, 2.0, 2.5, 3.0, 4.0)
#: Pitch of a parked rotor (feathered), deg.
PARKED_PITCH_DEG = 90.0
#: Relative tolerance on the electrical power held in region 3.
RATED_RTOL = 1e-9

POWER_CURVE_COLUMNS = ["wind_speed_m_s", "region", "rotor_speed_rpm", "pitch_deg", "tsr",
                       "power_W", "electrical_power_W", "cp", "ct", "cq", "thrust_N",
                       "torque_Nm", "converged", "parked", "note"]


def _control(case: Case) -> Control:
    if case.control is None:
        raise InputError("the case has no [control] table (rated_power_W, cut_in_wind_m_s, "
                         "cut_out_wind_m_s, min_rotor_speed_rpm, max_rotor_speed_rpm); see "
                         "templates/README.md", source=case.path or "case", key="control")
    return case.control


def _case(case: Case | str) -> Case:
    return case if isinstance(case, Case) else load_case(case)


#: WISDEM's floor on the drivetrain efficiency of ``drivetrain_losses`` (rotor_power.py:
#: eff = max(eff, 1e-3)), where c/P exceeds 1 at small power.
MIN_EFFICIENCY = 1e-3


def drivetrain_efficiency(ctrl: Control, power_W: Any) -> np.ndarray:
    """The drivetrain efficiency at aerodynamic power ``power_W`` (W): the constant
    ``drivetrain_efficiency``, or with ``drivetrain_losses`` = (c, l, q) WISDEM's
    (rotor_power.compute_P_and_eff) eta = 1 - (c/P + l + q P), P = min(|P_aero|/P_rated, 1)
    (P_rated the rated power; |.| for a motoring rotor, and at most 1, as WISDEM's smoothed
    abs and min do, without the smoothing), at least :data:`MIN_EFFICIENCY`."""
    P = np.asarray(power_W, dtype=float)
    if ctrl.drivetrain_losses is None:
        return np.full(P.shape, ctrl.drivetrain_efficiency)
    c, l, q = ctrl.drivetrain_losses
    Pb = np.minimum(np.abs(P) / ctrl.rated_power_W, 1.0)
    with np.errstate(divide="ignore"):
        eta = 1.0 - (c / Pb + l + q * Pb)
    return np.maximum(eta, MIN_EFFICIENCY)


def electrical_power(ctrl: Control, power_W: Any) -> np.ndarray:
    """Electrical power (W) from aerodynamic power (W): eta P where the rotor generates
    (P >= 0), P / eta where it motors (P < 0: the generator draws P / eta from the grid to
    supply P at the shaft), eta from :func:`drivetrain_efficiency`."""
    P = np.asarray(power_W, dtype=float)
    eta = drivetrain_efficiency(ctrl, P)
    return np.where(P >= 0, eta * P, P / eta)


def at_rated(ctrl: Control) -> Control:
    """The controller with ``drivetrain_efficiency`` the efficiency at rated power (with
    ``drivetrain_losses``: 1 - (c + l + q), constant wherever P_aero >= P_rated, so in
    region 3 and at the rated wind speed) and no ``drivetrain_losses``."""
    if ctrl.drivetrain_losses is None:
        return ctrl
    return replace(ctrl, drivetrain_efficiency=1.0 - sum(ctrl.drivetrain_losses),
                   drivetrain_losses=None)


def optimal_tsr(case: Case | str, pitch_deg: float | None = None) -> tuple[float, float]:
    """The tip speed ratio of maximum Cp at ``pitch_deg`` (default: the fine pitch) and that
    Cp: a 0.05 grid over TSR 1-20, refined by a bounded scalar minimisation to 1e-7."""
    case = _case(case)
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


def speed_schedule_rpm(ctrl: Control, optimal: float, tip_radius_m: float,
                       wind_speed_m_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The controller's rotor speed (rpm) at each wind speed: the optimal tip speed ratio's
    lambda V / R, and that clipped to [min, max] rpm (in rpm, so that the limits come out
    exactly as given). Returns (wanted, scheduled)."""
    wanted = optimal * np.asarray(wind_speed_m_s, dtype=float) / tip_radius_m * 30.0 / math.pi
    return wanted, np.clip(wanted, ctrl.min_rotor_speed_rpm, ctrl.max_rotor_speed_rpm)


def _points(case: Case, V: np.ndarray, omega: np.ndarray, pitch: np.ndarray,
            progress: Callable[[int, int], None] | None = None, *,
            phi_brackets: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
            phi_out: np.ndarray | None = None) -> dict[str, np.ndarray]:
    thrust, torque, bad = point_loads(case, V, omega, pitch, progress=progress,
                                      phi_brackets=phi_brackets, phi_out=phi_out)
    tot = rotor_totals(case, V, omega, thrust, torque, converged=bad == 0)
    tot["converged"] = bad == 0
    return tot


def power_curve(case: Case | str, wind_speed_m_s: Sequence[float] | np.ndarray | None = None,
                *, progress: Callable[[int, int], None] | None = None,
                derivatives: bool = False) -> pd.DataFrame:
    """The power curve under the case's controller, one row per wind speed.

    Columns: wind_speed_m_s, region (1, 1.5, 2, 2.5, 3, 4), rotor_speed_rpm, pitch_deg, tsr,
    power_W (aerodynamic), electrical_power_W (:func:`electrical_power`: eta x power_W, or
    power_W / eta where the rotor motors), cp, ct, cq, thrust_N, torque_Nm, converged,
    parked, note (why a point is flagged, or "motoring").
    Regions 1.5 and 2.5 at the pitch of most power (:func:`max_power_pitch`; region 1.5 at
    fine pitch with ``fix_pitch_region_1_5``); with ``peak_shaving`` the thrust capped
    (:func:`_peak_shave`).
    ``df.attrs``: rated_wind_speed_m_s (found: where the fine-pitch power at the speed
    schedule reaches rated), optimal_tsr, rated_power_W, drivetrain_efficiency (at rated
    power), drivetrain_losses, peak_shaving, warnings.
    Default wind speeds: cut-in to cut-out by 0.5 m/s.

    ``derivatives=True``: also ``df.attrs["gradients"][column][variable]`` (the curve's
    exact derivatives, docs/theory.md section 6.1, :func:`curve_gradients`: columns
    :data:`GRADIENT_COLUMNS`, variables chord_m and twist_deg as (wind speeds, stations)
    arrays, optimal_tsr and fine_pitch_deg as (wind speeds,)), ``rated_wind_speed_gradients``
    and ``rated_thrust_gradients`` ({variable: (stations,) array or float}, eq. O14),
    ``rated_thrust_N``, ``gradient_wind_speeds_m_s`` (the rows the gradients are of) and
    ``gradient_notes``; the curve's numbers are the same. Refused (InputError) where
    point_gradients refuses the case's model, and above :data:`MAX_GRADIENT_VALUES`.
    """
    case = _case(case)
    ctrl = _control(case)
    if wind_speed_m_s is None:
        n = int(math.floor((ctrl.cut_out_wind_m_s - ctrl.cut_in_wind_m_s) / 0.5 + 1e-9)) + 1
        V = np.round(ctrl.cut_in_wind_m_s + 0.5 * np.arange(n), 10)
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
    if derivatives:  # a model point_gradients refuses: refused now, before the curve's work
        values = V.size * (2 * case.blade.sections + 2)
        if values > MAX_GRADIENT_VALUES:
            raise InputError(f"derivatives of {V.size:,} wind speeds x "
                             f"{2 * case.blade.sections + 2} variables = {values:,} values per "
                             f"column; at most {MAX_GRADIENT_VALUES:,}", key="wind_speed_m_s",
                             show_value=False)
        op = case.operating
        _point_gradients(case, np.array([op.wind_speed_m_s]), np.array([op.omega_rad_s]),
                         np.array([op.pitch_deg]))
    R = case.rotor.tip_radius_m
    losses = ctrl.drivetrain_losses
    ctrl = at_rated(ctrl)  # region 3 and the rated wind speed: eta at rated power
    eff = ctrl.drivetrain_efficiency
    lam_opt = ctrl.optimal_tsr if ctrl.optimal_tsr is not None else optimal_tsr(case)[0]
    n = V.size
    running = (V >= ctrl.cut_in_wind_m_s) & (V <= ctrl.cut_out_wind_m_s)
    wanted, rpm_run = speed_schedule_rpm(ctrl, lam_opt, R, V)
    omega = rpm_run * math.pi / 30.0
    region = np.where(wanted < ctrl.min_rotor_speed_rpm, REGION_MIN_SPEED,
                      np.where(wanted > ctrl.max_rotor_speed_rpm, REGION_MAX_SPEED, REGION_2))
    region = np.where(V < ctrl.cut_in_wind_m_s, REGION_PARKED_LOW,
                      np.where(V > ctrl.cut_out_wind_m_s, REGION_PARKED_HIGH, region))
    pitch = np.full(n, ctrl.fine_pitch_deg)
    # how each point's pitch is set (curve_gradients): parked, at fine pitch, ...
    kind = np.where(running, KIND_FINE, KIND_PARKED)
    out = {k: np.zeros(n) for k in ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq")}
    converged = np.ones(n, dtype=bool)
    note = np.array([""] * n, dtype=object)
    idx = np.flatnonzero(running)
    n_el = case.blade.sections * case.sectors
    # the element roots kept for the pitch iteration's warm starts: none where they would
    # take more memory than WARM_START_MAX_VALUES (the solves then start cold)
    n_keep = n_el if n * n_el * _RootHistory.COLUMNS <= WARM_START_MAX_VALUES else 0
    steps = _pitch_steps(ctrl.fine_pitch_deg)
    # region 3 needs eff x P > rated, so eff x (Betz's 16/27) x 1/2 rho A V^3 > rated: the
    # pitch steps that bracket its pitch are solved there in the same solve as fine pitch
    dyn_v = 0.5 * case.operating.air_density_kg_m3 * math.pi * \
        case.rotor.swept_radius_m ** 2 * V ** 3
    maybe = np.flatnonzero(running & (eff * BETZ_CP * dyn_v > ctrl.rated_power_W))
    # the minimum-pitch scan (max_power_pitch) of region 1.5 in the same solve; of region
    # 2.5 by the schedule (mostly region 3) only the probe, whether the power rises from
    # fine pitch: the rest of its scan waits for the fine-pitch power
    scan_idx = np.flatnonzero(running & (region == REGION_MIN_SPEED)) \
        if not ctrl.fix_pitch_region_1_5 else np.zeros(0, dtype=int)
    # (those up to PROBE_SPAN x the wind speed where region 2.5 begins: rated lies there)
    start_25 = ctrl.max_rotor_speed_rpm * math.pi / 30.0 * R / lam_opt
    probe_idx = np.flatnonzero(running & (region == REGION_MAX_SPEED)
                               & (V <= PROBE_SPAN * start_25))
    scan_deg = min_pitch_scan(ctrl.fine_pitch_deg)
    tot = _points_at_steps(case, V, omega, idx, maybe, steps, progress, keep_phi=n_keep > 0,
                           scans=[(scan_idx, scan_deg), (probe_idx, scan_deg[:1])])
    phi_fine = np.full((n, n_keep), np.nan)
    if idx.size:
        for k in out:
            out[k][idx] = tot["fine"][k]
        converged[idx] = tot["fine"]["converged"]
        phi_fine[idx] = tot["fine"]["phi"]
    fine_power = out["power_W"].copy()
    # region 3 (pitch to feather until the electrical power equals the rated power) and the
    # rated wind speed: one vectorized root find over all of them (_rated_roots)
    fine = eff * fine_power
    above = np.flatnonzero(running & (fine > ctrl.rated_power_W))
    below = np.flatnonzero(running & (fine < ctrl.rated_power_W))
    over = np.flatnonzero(running & (fine >= ctrl.rated_power_W))
    bracket = None
    if below.size and over.size and V[below].max() < V[over].min():
        lo_i, hi_i = below[np.argmax(V[below])], over[np.argmin(V[over])]
        ends = [lo_i, hi_i]
        beyond = np.flatnonzero(running & (V > V[hi_i]))
        if beyond.size:  # a third point for the first interpolation step
            ends.append(beyond[np.argmin(V[beyond])])
        bracket = [(float(V[i]), (fine[i] - ctrl.rated_power_W) / ctrl.rated_power_W,
                    phi_fine[i]) for i in ends]
    # the pitch steps where they are not solved yet (a power above Betz's: not expected)
    have = np.isin(above, maybe)
    grid = {k: np.zeros((above.size, steps.size) + v.shape[2:], dtype=v.dtype)
            for k, v in tot["steps"].items()}
    at = np.searchsorted(maybe, above[have])
    for k, v in tot["steps"].items():
        grid[k][have] = v[at]
    if not have.all():
        extra = _points_at_steps(case, V, omega, np.zeros(0, dtype=int), above[~have],
                                 steps, keep_phi=n_keep > 0)["steps"]
        for k, v in extra.items():
            grid[k][~have] = v
    roots = _rated_roots(case, ctrl, lam_opt, V[above], omega[above],
                         (fine[above] - ctrl.rated_power_W) / ctrl.rated_power_W,
                         phi_fine[above], steps, grid, bracket)
    if above.size:
        pitch[above] = roots["pitch"]
        kind[above] = np.where(roots["held"], KIND_RATED, KIND_FIXED)
        region[above] = REGION_3
        for k in out:
            out[k][above] = roots["totals"][k]
        held, solved = roots["held"], roots["solved"]
        converged[above] = held & solved & roots["totals"]["converged"]
        note[above[~held]] = "rated power cannot be held: power stays above it even " \
                             "at 90 deg pitch"
        note[above[held & ~solved]] = "the pitch root find did not reach the rated power"
        note[above[held & solved & ~roots["totals"]["converged"]]] = "elements did not converge"
    # regions 1.5 and 2.5 (the rotor speed at a limit, below rated): the minimum-pitch
    # schedule, the pitch of most power (max_power_pitch); kept at fine pitch where that
    # power would exceed rated (a wind speed just below rated in region 2.5), and in
    # region 1.5 with fix_pitch_region_1_5 (WISDEM's fix_pitch_regI12)
    low = scan_idx[region[scan_idx] == REGION_MIN_SPEED]
    # region 2.5 where the power rises from fine pitch to the probe: the rest of the scan
    # (the whole scan where the probe was not solved)
    probe = tot["scans"][1]
    at = np.searchsorted(probe_idx, probe_idx[region[probe_idx] == REGION_MAX_SPEED])
    rises = probe["power_W"][at, 0] > out["power_W"][probe_idx[at]]
    high = probe_idx[at[rises]]
    unprobed = np.setdiff1d(np.flatnonzero(running & (region == REGION_MAX_SPEED)), probe_idx)
    limited = np.concatenate([low, high, unprobed])
    if limited.size:
        scan = {k: v[np.searchsorted(scan_idx, low)] for k, v in tot["scans"][0].items()}
        if high.size or unprobed.size:  # solved now
            rest = scan_deg[1:]
            sel = np.concatenate([np.repeat(high, rest.size), np.repeat(unprobed, scan_deg.size)])
            x = np.concatenate([np.tile(rest, high.size), np.tile(scan_deg, unprobed.size)])
            phi_h = np.empty(sel.size * n_keep)
            more = _points(case, V[sel], omega[sel], x, phi_out=phi_h if n_keep else None)
            more["phi"] = phi_h.reshape(sel.size, n_keep)
            k = high.size * rest.size
            shape = (high.size, rest.size), (unprobed.size, scan_deg.size)
            scan = {name: np.concatenate([
                scan[name],
                np.concatenate([probe[name][at[rises]],
                                more[name][:k].reshape(shape[0] + scan[name].shape[2:])], axis=1),
                more[name][k:].reshape(shape[1] + scan[name].shape[2:])]) for name in scan}
        mp = max_power_pitch(case, ctrl, V[limited], omega[limited],
                             {k: (converged if k == "converged" else out[k])[limited]
                              for k in TOTAL_KEYS}, phi_fine[limited], scan=scan)
        use = electrical_power(ctrl, mp["totals"]["power_W"]) < ctrl.rated_power_W
        idx_l = limited[use]
        pitch[idx_l] = mp["pitch"][use]
        for k in out:
            out[k][idx_l] = mp["totals"][k][use]
        converged[idx_l] = mp["totals"]["converged"][use] & mp["found"][use]
        kind[idx_l] = np.where(mp["pitch"][use] > ctrl.fine_pitch_deg, KIND_MAX_POWER, KIND_FINE)
        note[idx_l[~mp["found"][use]]] = "the maximum-power pitch was not found"
    pre_shave = (pitch.copy(), kind.copy(), out["thrust_N"].copy())
    shaved = None
    if ctrl.peak_shaving is not None:
        shaved = _peak_shave(case, ctrl, V, omega, running, pitch, out, converged, note,
                             roots["rated_wind_speed"] if bracket is not None else None,
                             lam_opt)
    note[running & ~converged & (note == "")] = "elements did not converge"
    motoring = running & (out["power_W"] < 0)
    note[motoring] = np.where(note[motoring] == "", "motoring",
                              np.char.add(note[motoring].astype(str), "; motoring"))
    rpm = np.where(running, rpm_run, 0.0)
    df = pd.DataFrame({
        "wind_speed_m_s": V,
        "region": region,
        "rotor_speed_rpm": rpm,
        "pitch_deg": np.where(running, pitch, PARKED_PITCH_DEG),
        "tsr": np.where(running, omega * R / np.where(V > 0, V, 1.0), 0.0),
        "power_W": out["power_W"],
        "electrical_power_W": electrical_power(replace(ctrl, drivetrain_losses=losses),
                                               out["power_W"]),
        "cp": out["cp"],
        "ct": out["ct"],
        "cq": out["cq"],
        "thrust_N": out["thrust_N"],
        "torque_Nm": out["torque_Nm"],
        "converged": converged,
        "parked": ~running,
        "note": note.astype(str),
    })
    check_power_curve(df["electrical_power_W"], df["parked"], str(case.path or case.title),
                      "control (fine_pitch_deg, rated_power_W, min/max_rotor_speed_rpm)")
    rated_V = roots["rated_wind_speed"] if bracket is not None else \
        rated_wind_speed(case, lam_opt)
    warn = []
    if (~converged).any():
        warn.append(f"{int((~converged).sum())} of {n} wind speeds are flagged (column note)")
    if motoring.any():
        warn.append(f"{int(motoring.sum())} of {n} wind speeds motor: aerodynamic power below "
                    "zero (column note)")
    df.attrs.update({"rated_wind_speed_m_s": rated_V, "optimal_tsr": lam_opt,
                     "rated_power_W": ctrl.rated_power_W, "drivetrain_efficiency": eff,
                     "drivetrain_losses": losses, "peak_shaving": ctrl.peak_shaving,
                     "warnings": warn})
    if derivatives:
        grads, rated_grads, notes, rated_thrust = curve_gradients(
            case, replace(ctrl, drivetrain_losses=losses), lam_opt, V, omega, wanted, running,
            pitch, kind, out["power_W"], pre_shave, shaved, rated_V)
        df.attrs.update({"gradients": grads, "rated_wind_speed_gradients": rated_grads,
                         "rated_thrust_N": rated_thrust[0],
                         "rated_thrust_gradients": rated_thrust[1],
                         "gradient_wind_speeds_m_s": V.copy(), "gradient_notes": notes})
    return df


#: Pitch steps above fine pitch (deg) tried at once to bracket each region-3 pitch: the
#: first step at which the power falls below rated closes the bracket; 90 deg is tried only
#: where none of them does.
PITCH_BRACKET_STEPS_DEG = (2.0, 6.0, 12.0, 20.0, 35.0)
#: Betz's limit on the power coefficient, 16/27 (docs/theory.md section 1, eq. 3.8).
BETZ_CP = 16.0 / 27.0
#: Most element roots (wind speeds x elements x 16) the power curve keeps for its warm
#: starts: 20 million (160 MB), some 73,000 wind speeds of a 17-element blade.
WARM_START_MAX_VALUES = 20_000_000


def _pitch_steps(fine_pitch_deg: float) -> np.ndarray:
    """The pitch steps of :data:`PITCH_BRACKET_STEPS_DEG` below 90 deg (deg); 90 deg
    alone when there are none."""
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
    minimum-pitch scan of :func:`max_power_pitch`). Returns the rotor totals and element
    roots (``phi``, rad; none, a width of 0, unless ``keep_phi``) of each: "fine" one row
    per wind speed, "steps" and each of "scans" (wind speed, pitch) arrays, phi (wind
    speed, pitch, element)."""
    ctrl = _control(case)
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
        tot = _points(case, Vs, ws, ps, progress, phi_out=phi if keep_phi else None)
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


class _RootHistory:
    """The element roots (phi, rad) each problem of a root find over an operating
    parameter (pitch or wind speed) has been solved at, by parameter value: for the next
    solve of a problem, the roots at the nearest values either side of it give each
    element's brackets (solvers.warm_brackets). With n_el = 0 it keeps nothing and gives
    no brackets."""

    #: Values recorded per problem before the arrays grow (the steps and the iterations).
    COLUMNS = 16

    def __init__(self, n: int, n_el: int, columns: int = COLUMNS) -> None:
        self.x = np.full((n, columns), np.nan)
        self.phi = np.full((n, columns, n_el), np.nan)
        self.used = np.zeros(n, dtype=int)

    def add(self, sel: np.ndarray, x: np.ndarray, phi: np.ndarray) -> None:
        """Record ``phi`` (len(sel), n_el) at ``x`` for the problems ``sel`` (distinct)."""
        if sel.size == 0 or self.phi.shape[2] == 0:
            return
        col = self.used[sel]
        if col.max() >= self.x.shape[1]:
            grow = self.x.shape[1]
            self.x = np.concatenate([self.x, np.full((self.x.shape[0], grow), np.nan)], axis=1)
            self.phi = np.concatenate([self.phi, np.full(
                (self.x.shape[0], grow, self.phi.shape[2]), np.nan)], axis=1)
        self.x[sel, col] = x
        self.phi[sel, col] = phi
        self.used[sel] += 1

    def brackets(self, sel: np.ndarray, x: np.ndarray
                 ) -> list[tuple[np.ndarray, np.ndarray]] | None:
        """Per-element brackets at ``x`` for the problems ``sel`` (solvers.warm_brackets;
        flattened problem-major, nan where there is no recorded value on one side); None
        when nothing is kept."""
        if self.phi.shape[2] == 0:
            return None
        X = self.x[sel]
        rows = np.arange(sel.size)
        xx = x[:, None]
        below = np.where(X <= xx, X, -np.inf)  # nan compares False: left out
        above = np.where(X >= xx, X, np.inf)
        jb, ja = below.argmax(axis=1), above.argmin(axis=1)
        ok = np.isfinite(below[rows, jb]) & np.isfinite(above[rows, ja])
        far = np.abs(X - xx)  # the third point: the nearest other recorded value
        far[rows, jb] = np.inf
        far[rows, ja] = np.inf
        far[~np.isfinite(far)] = np.inf
        jc = far.argmin(axis=1)
        third = np.isfinite(far[rows, jc])
        if not third.any():
            jc = None
        out = warm_brackets(xx, X[rows, jb][:, None], self.phi[sel, jb], X[rows, ja][:, None],
                            self.phi[sel, ja],
                            None if jc is None else X[rows, jc][:, None],
                            None if jc is None else self.phi[sel, jc])
        flat = []
        for k, (lo, hi) in enumerate(out):
            bad = ~ok if k == len(out) - 1 else ~(ok & third)
            lo[bad] = np.nan
            hi[bad] = np.nan
            flat.append((lo.ravel(), hi.ravel()))
        return flat


def _rated_roots(case: Case, ctrl: Control, lam_opt: float, V: np.ndarray, omega: np.ndarray,
                 f_fine: np.ndarray, phi_fine: np.ndarray, steps: np.ndarray,
                 grid: dict[str, np.ndarray],
                 bracket: list[tuple[float, float, np.ndarray]] | None) -> dict[str, Any]:
    """Region 3 and the rated wind speed in one vectorized root find.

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
    (:class:`_RootHistory`, solvers.warm_brackets), the first also from brackets about
    the Newton roots. On the NREL 5-MW and IEA 15-MW (flat and coned) the first solve
    meets RATED_RTOL everywhere: one BEM solve after the pitch steps, where the
    Chandrupatla iteration from the cubic's points took four. Each problem returns the
    evaluated point of least |excess|, with its rotor totals (no solve is repeated).
    """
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
        scheduled = speed_schedule_rpm(ctrl, lam_opt, R, x)[1] * (math.pi / 30.0)
        return np.where(w, x, Vp[sel]), np.where(w, scheduled, wp[sel]), np.where(w, fine, x)

    keys = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq", "converged")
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
    history = _RootHistory(n, n_el)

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
        tot = _points(case, *operating_point(x, sel), phi_brackets=tiers,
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
        lo[:n_pitch], hi[:n_pitch] = ends[rows, j], ends[rows, j + 1]
        f_lo[:n_pitch], f_hi[:n_pitch] = f_ends[rows, j], f_ends[rows, j + 1]
        nxt = np.minimum(j + 2, ends.shape[1] - 1)  # the step beyond: a third point
        has = (j + 2 < ends.shape[1]) & np.isfinite(f_ends[rows, nxt])
        x3[:n_pitch] = np.where(has, ends[rows, nxt], np.nan)
        f3[:n_pitch] = np.where(has, f_ends[rows, nxt], np.nan)
        first[:n_pitch] = cubic_first_point(ends, f_ends, j)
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
    differences (:data:`NEWTON_PHI_STEP`, :data:`NEWTON_X_STEP_REL`): one evaluation of
    3 x m x n_el elements per step (:func:`~bem_sheet.hawt.api.residual_and_torque`), where
    each step of the pitch iteration is a whole BEM solve. Near the root it converges
    quadratically: on the NREL 5-MW power curve from the cubic's first point (largest
    |g| 1.6e-2) the first bracketed solve at its x then meets RATED_RTOL, where the
    Chandrupatla iteration alone takes four solves.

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
    side. nan where there are not four finite points. The pitch iteration's first point:
    the excess power is smooth in pitch, and on the NREL 5-MW the cubic's root leaves
    |excess| <= 1.6e-2 where the inverse quadratic step leaves 0.1."""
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

TOTAL_KEYS = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq", "converged")


def min_pitch_scan(fine_pitch_deg: float) -> np.ndarray:
    """The probe and scan pitches (deg) of :func:`max_power_pitch` below 90 deg."""
    x = fine_pitch_deg + np.array([MIN_PITCH_PROBE_DEG, *MIN_PITCH_SCAN_DEG])
    return x[x < 90.0]


def max_power_pitch(case: Case, ctrl: Control, V: np.ndarray, omega: np.ndarray,
                    fine: dict[str, np.ndarray], phi_fine: np.ndarray,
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
    h = :data:`MIN_PITCH_STEP_DEG` or a quarter of the bracket),
    warm-started from the element roots at the nearest pitches solved
    (:class:`_RootHistory`); the bracket shrinks to the side of more power, and where
    the power is not concave or the step leaves the bracket the step is the bracket's
    midpoint (so it converges where the power is not smooth, as in stall). Done where
    Newton's step is at most :data:`MIN_PITCH_XTOL_DEG` (the linearly interpolated polars
    leave kinks in P(pitch) of about that scale) or the bracket is narrower. Returns pitch
    (deg) and the rotor totals there (the point of most power evaluated: at least the
    scan's), and ``found`` (False where :data:`MIN_PITCH_MAXITER` steps did not do).
    """
    m = V.size
    fine_deg = ctrl.fine_pitch_deg
    n_el = phi_fine.shape[1]
    grid_deg = min_pitch_scan(fine_deg)
    history = _RootHistory(m, n_el)
    rows = np.arange(m)
    history.add(rows, np.full(m, fine_deg), phi_fine)
    best = {k: np.asarray(fine[k]).copy() for k in TOTAL_KEYS}
    best_x = np.full(m, fine_deg)
    found = np.ones(m, dtype=bool)
    if m == 0 or grid_deg.size == 0:
        return {"pitch": best_x, "totals": best, "found": found}

    def solve(x: np.ndarray, sel: np.ndarray) -> dict[str, np.ndarray]:
        phi = np.empty(sel.size * n_el)
        tot = _points(case, V[sel], omega[sel], x, phi_brackets=history.brackets(sel, x),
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
        tot = _points(case, V[sel], omega[sel], np.tile(grid_deg, m),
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
    h = MIN_PITCH_STEP_DEG
    u = _vertex(a, b, c, P[open_, jo - 1], P[open_, jo], P[open_, jc])
    u = np.where(last | ~np.isfinite(u) | (u <= a) | (u >= c), b, u)
    active = np.ones(open_.size, dtype=bool)
    for _ in range(MIN_PITCH_MAXITER):
        k = np.flatnonzero(active)
        if k.size == 0:
            break
        uk = u[k]
        # the difference step: h, or a quarter of the bracket when that is narrower
        hk = np.minimum(h, 0.25 * (c[k] - a[k]))
        x3 = uk[:, None] + hk[:, None] * np.array([-1.0, 0.0, 1.0])
        tot = {key: v.reshape(k.size, 3) for key, v in solve(x3.ravel(), np.repeat(open_[k], 3)).items()}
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
    found[open_[active]] = False
    return {"pitch": best_x, "totals": best, "found": found}


#: Relative tolerance on the thrust held at the peak-shaving cap.
THRUST_RTOL = 1e-9


def _peak_shave(case: Case, ctrl: Control, V: np.ndarray, omega: np.ndarray,
                running: np.ndarray, pitch: np.ndarray, out: dict[str, np.ndarray],
                converged: np.ndarray, note: np.ndarray, rated_V: float | None,
                lam_opt: float) -> dict[str, Any] | None:
    """Peak shaving (ROSCO's PS_Mode with PS_Percent = ``ctrl.peak_shaving`` = F): the
    thrust capped at F x the unconstrained peak thrust (the largest thrust of the curve
    as operated, and at the rated wind speed, fine pitch, where it peaks), by pitching
    to feather: where the thrust exceeds the cap, the smallest pitch above the
    scheduled one at which T = cap (the steps of :data:`PITCH_BRACKET_STEPS_DEG` above
    it bracket it, then the vectorized Chandrupatla to :data:`THRUST_RTOL`). Updates
    ``pitch``, ``out``, ``converged`` and ``note`` in place; in region 3 the power then
    falls below rated, as it does under ROSCO's minimum-pitch limit. Returns, where some
    point was pitched to the cap (for :func:`curve_gradients`), {"shaved": their indices,
    "peak_index": the point of the peak thrust (None: the rated wind speed's), "cap": N},
    else None."""
    idx = np.flatnonzero(running)
    if idx.size == 0:
        return None
    peak_index: int | None = int(idx[np.argmax(out["thrust_N"][idx])])
    peak = float(out["thrust_N"][peak_index])
    if rated_V is not None:
        w = speed_schedule_rpm(ctrl, lam_opt, case.rotor.tip_radius_m,
                               np.array([rated_V]))[1] * (math.pi / 30.0)
        at = _points(case, np.array([rated_V]), w, np.array([ctrl.fine_pitch_deg]))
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
    tot = _points(case, V[sel], omega[sel], X.ravel())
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
        return (_points(case, V[i], omega[i], x)["thrust_N"] - cap) / cap

    root, solved, _, _ = chandrupatla(excess, lo[k], hi[k], f_lo[k], f_hi[k], xatol=1e-10,
                                      fatol=THRUST_RTOL)
    i = over[k]
    final = _points(case, V[i], omega[i], root)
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


def rated_wind_speed(case: Case | str, optimal: float | None = None,
                     bracket: tuple[float, float] | None = None) -> float | None:
    """The wind speed (m/s) at which the electrical power at fine pitch, on the controller's
    speed schedule, reaches the rated power (brentq on a single operating point, in
    ``bracket`` when given); None when it does not between cut-in and cut-out."""
    case = _case(case)
    ctrl = at_rated(_control(case))
    lam = optimal if optimal is not None else (ctrl.optimal_tsr or optimal_tsr(case)[0])
    R = case.rotor.tip_radius_m

    def excess(v: float) -> float:
        w = speed_schedule_rpm(ctrl, lam, R, np.array([v]))[1] * (math.pi / 30.0)
        tot = _points(case, np.array([v]), w, np.array([ctrl.fine_pitch_deg]))
        return float(ctrl.drivetrain_efficiency * tot["power_W"][0] - ctrl.rated_power_W)

    if bracket is not None:
        fa, fb = excess(bracket[0]), excess(bracket[1])
        if fa < 0 <= fb:
            return float(brentq(excess, bracket[0], bracket[1], xtol=1e-10, rtol=1e-14))
    a, b = ctrl.cut_in_wind_m_s, ctrl.cut_out_wind_m_s
    if excess(a) >= 0:
        return a
    if excess(b) < 0:
        return None
    return float(brentq(excess, a, b, xtol=1e-10, rtol=1e-14))


# --------------------------------------------------------------------------- derivatives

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


def electrical_power_slope(ctrl: Control, power_W: Any) -> np.ndarray:
    """d P_el / d P_aero of :func:`electrical_power` (eq. O13): eta for a constant
    efficiency (1/eta motoring); with ``drivetrain_losses`` (c, l, q), where
    eta = 1 - (c/p + l + q p), p = |P|/P_rated < 1 and eta above its floor:
    d(eta P)/dP = 1 - l - 2 q p generating, 1/eta + P eta'/eta^2 motoring (eta' = d eta/d|P|
    = (c/p^2 - q)/P_rated); eta itself where eta is constant (p >= 1, or at the floor)."""
    P = np.asarray(power_W, dtype=float)
    eta = drivetrain_efficiency(ctrl, P)
    if ctrl.drivetrain_losses is None:
        return np.where(P >= 0, eta, 1.0 / eta)
    c, _, q = ctrl.drivetrain_losses
    rated = ctrl.rated_power_W
    p = np.minimum(np.abs(P) / rated, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        raw = 1.0 - (c / p + ctrl.drivetrain_losses[1] + q * p)
        varies = (np.abs(P) < rated) & (raw > MIN_EFFICIENCY)
        d_eta = np.where(varies, (c / p ** 2 - q) / rated, 0.0)
        slope = np.where(P >= 0, eta + P * d_eta, 1.0 / eta + P * d_eta / eta ** 2)
    return np.where(np.isfinite(slope), slope, 0.0)


def _point_gradients(case: Case, V: np.ndarray, omega: np.ndarray, pitch: np.ndarray) -> Any:
    """The exact point derivatives (:func:`bem_sheet.hawt.gradients.point_gradients`)."""
    return point_gradients(case, V, omega, pitch)


def curve_gradients(case: Case, ctrl: Control, lam_opt: float, V: np.ndarray,
                    omega: np.ndarray, wanted_rpm: np.ndarray, running: np.ndarray,
                    pitch: np.ndarray, kind: np.ndarray, power_W: np.ndarray,
                    pre_shave: tuple[np.ndarray, np.ndarray, np.ndarray],
                    shaved: dict[str, Any] | None, rated_V: float | None
                    ) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, Any] | None,
                               list[str], tuple[float | None, dict[str, Any] | None]]:
    """The exact derivatives of the power curve (docs/theory.md section 6.1), region by
    region, from the exact point derivatives of :func:`bem_sheet.hawt.gradients.point_gradients`
    at each point's operating point (V, omega, pitch).

    ``ctrl`` the controller with its drivetrain losses (for eq. O13), ``wanted_rpm`` the speed
    schedule before its limits, ``kind`` (:data:`KIND_FINE`, ...) how each point's pitch is
    set, ``power_W`` the aerodynamic power, ``pre_shave`` (pitch, kind, thrust) before peak
    shaving, ``shaved`` what :func:`_peak_shave` returned. Every point's operating point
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
    R = case.rotor.tip_radius_m
    S = case.blade.sections
    n = V.size
    nv = 2 * S + 2
    LAM, FINE = 2 * S, 2 * S + 1
    rpm_per_rad_s = 30.0 / math.pi
    lo_rpm, hi_rpm = ctrl.min_rotor_speed_rpm, ctrl.max_rotor_speed_rpm
    on_schedule = running & (wanted_rpm > lo_rpm) & (wanted_rpm < hi_rpm)
    drpm_dlam = np.where(on_schedule, V / R * rpm_per_rad_s, 0.0)
    pitch_pre, kind_pre, _ = pre_shave
    run = np.flatnonzero(running)
    maxp = np.flatnonzero(kind_pre == KIND_MAX_POWER)
    cut = shaved["shaved"] if shaved is not None else np.zeros(0, dtype=int)
    has_rated = rated_V is not None and rated_V > ctrl.cut_in_wind_m_s
    # the rated wind speed's point: fine pitch on the schedule
    if has_rated:
        wanted_r, rpm_r = speed_schedule_rpm(ctrl, lam_opt, R, np.array([rated_V]))
        on_r = bool(lo_rpm < wanted_r[0] < hi_rpm)
    # one call for every point needed: the curve's points (before peak shaving), the
    # shaved points, the rated wind speed's point
    parts = [(V[run], omega[run], pitch_pre[run]),
             (V[cut], omega[cut], pitch[cut])]
    if has_rated:
        parts.append((np.array([rated_V]), rpm_r / rpm_per_rad_s,
                      np.array([ctrl.fine_pitch_deg])))
    sizes = [p[0].size for p in parts]
    bounds = np.concatenate([[0], np.cumsum(sizes)])
    notes: list[str] = []
    if bounds[-1]:
        pg = _point_gradients(case, *(np.concatenate([p[i] for p in parts]) for i in range(3)))
        notes += list(pg.notes)
        if not np.all(pg.converged):
            notes.append(f"{int((~np.asarray(pg.converged)).sum())} of {bounds[-1]} operating "
                         "points differentiated have elements that did not converge: their "
                         "derivatives are of the best estimate")
    else:
        pg = None

    def block(k: int) -> dict[str, dict[str, np.ndarray]]:
        """Part k's point derivatives: y -> {"x": direct (m, nv), "rpm", "pitch", "V": (m,)}."""
        sl = slice(bounds[k], bounds[k + 1])
        m = sizes[k]
        out = {}
        for y in _POINT_OUTPUTS:
            g = pg.gradients[y] if pg is not None else {}
            direct = np.zeros((m, nv))
            if m:
                direct[:, :S] = g["chord_m"][sl]
                direct[:, S:2 * S] = g["twist_deg"][sl]
            out[y] = {"x": direct,
                      "rpm": g["rotor_speed_rpm"][sl] if m else np.zeros(0),
                      "pitch": g["pitch_deg"][sl] if m else np.zeros(0),
                      "V": g["wind_speed_m_s"][sl] if m else np.zeros(0)}
        return out

    def chain(b: dict[str, dict[str, np.ndarray]], drpm: np.ndarray, dpitch: np.ndarray
              ) -> dict[str, np.ndarray]:
        """Eq. O8 for every output (at a maximum-power pitch also for the power: eq. O11)."""
        out = {y: b[y]["x"] + b[y]["rpm"][:, None] * drpm + b[y]["pitch"][:, None] * dpitch
               for y in _POINT_OUTPUTS}
        out["pitch_deg"], out["rotor_speed_rpm"] = dpitch, drpm
        return out

    # the curve's points before peak shaving
    b = block(0)
    m = run.size
    k_run = kind_pre[run]
    drpm = np.zeros((m, nv))
    drpm[:, LAM] = drpm_dlam[run]
    dpitch = np.zeros((m, nv))
    dpitch[k_run == KIND_FINE, FINE] = 1.0  # eq. O9
    rated_rows = k_run == KIND_RATED
    if rated_rows.any():  # eq. O10: eta P(x, pitch, omega) = P_rated
        P = b["power_W"]
        with np.errstate(divide="ignore", invalid="ignore"):
            dpitch[rated_rows] = -(P["x"][rated_rows] + P["rpm"][rated_rows, None]
                                   * drpm[rated_rows]) / P["pitch"][rated_rows, None]
    maxp_rows = np.flatnonzero(k_run == KIND_MAX_POWER)
    if maxp_rows.size:  # eq. O12: dP/dpitch (x, pitch) = 0, second derivatives eq. 10.25
        hess = pitch_second_derivatives(case, V[maxp], omega[maxp], pitch_pre[maxp])
        notes += [nt for nt in hess.notes if nt not in notes]
        p_pp = hess.power_pitch_pitch
        p_px = np.zeros((maxp.size, nv))
        p_px[:, :S] = hess.power_pitch_chord
        p_px[:, S:2 * S] = hess.power_pitch_twist
        concave = p_pp < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            d = np.where(concave[:, None], -p_px / p_pp[:, None], 0.0)
        d[:, LAM:] = 0.0  # the speed at its limit, the pitch off its bound
        dpitch[maxp_rows] = d
        drpm[maxp_rows] = 0.0
        if not concave.all():
            notes.append(f"{int((~concave).sum())} maximum-power pitch(es) where the power is "
                         "not concave in pitch (a polar kink): d pitch/dx given as 0")
    pre = chain(b, drpm, dpitch)
    # the rated wind speed (eq. O14) and the thrust there
    rated_grads: dict[str, Any] | None = None
    dT_rated = None
    rated_thrust: tuple[float | None, dict[str, Any] | None] = (None, None)
    if rated_V is not None:
        dV = np.zeros(nv)
        if has_rated:
            br = block(2)
            drpm_r = np.zeros((1, nv))
            drpm_r[0, LAM] = rated_V / R * rpm_per_rad_s if on_r else 0.0
            rpm_per_V = lam_opt / R * rpm_per_rad_s if on_r else 0.0
            dpitch_r = np.zeros((1, nv))
            dpitch_r[0, FINE] = 1.0
            P = br["power_W"]
            along = P["V"][0] + P["rpm"][0] * rpm_per_V
            dV = -(P["x"][0] + P["rpm"][0] * drpm_r[0] + P["pitch"][0] * dpitch_r[0]) / along
            T = br["thrust_N"]
            dT_rated = (T["x"][0] + T["rpm"][0] * (drpm_r[0] + rpm_per_V * dV)
                        + T["pitch"][0] * dpitch_r[0] + T["V"][0] * dV)

        def by_variable(d: np.ndarray) -> dict[str, Any]:
            return {"chord_m": d[:S].copy(), "twist_deg": d[S:2 * S].copy(),
                    "optimal_tsr": float(d[LAM]), "fine_pitch_deg": float(d[FINE])}

        rated_grads = by_variable(dV)
        if dT_rated is not None:
            rated_thrust = (float(pg.values["thrust_N"][bounds[2]]), by_variable(dT_rated))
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
        shaved_cap = ctrl.peak_shaving * d_cap
        bs = block(1)
        drpm_s = np.zeros((cut.size, nv))
        drpm_s[:, LAM] = drpm_dlam[cut]
        T = bs["thrust_N"]
        with np.errstate(divide="ignore", invalid="ignore"):
            dpitch_s = (shaved_cap[None, :] - T["x"] - T["rpm"][:, None] * drpm_s) / \
                T["pitch"][:, None]
        post = chain(bs, drpm_s, dpitch_s)
        for y in full:
            full[y][cut] = post[y]
        kind_final[cut] = KIND_SHAVED
    electrical = electrical_power_slope(ctrl, power_W)[:, None] * full["power_W"]
    held = kind_final == KIND_RATED
    electrical[held] = 0.0  # held at rated exactly
    for y in ("power_W", "cp"):
        full[y][held] = 0.0
    full["electrical_power_W"] = electrical
    full["tsr"] = full["rotor_speed_rpm"] * (R / np.where(V > 0, V, 1.0) / rpm_per_rad_s)[:, None]
    grads = {col: {"chord_m": full[col][:, :S], "twist_deg": full[col][:, S:2 * S],
                   "optimal_tsr": full[col][:, LAM], "fine_pitch_deg": full[col][:, FINE]}
             for col in GRADIENT_COLUMNS}
    return grads, rated_grads, notes, rated_thrust


# --------------------------------------------------------------------------- energy


def weibull_cdf(v: np.ndarray, *, mean_wind_m_s: float | None = None, k: float = 2.0,
                a_m_s: float | None = None) -> np.ndarray:
    """Weibull F(V) = 1 - exp(-(V/A)^k), A = V_ave / Gamma(1 + 1/k); k = 2 is Rayleigh,
    F = 1 - exp(-(pi/4)(V/V_ave)^2) (IEC 61400-12-1). F = 0 for V <= 0."""
    A = a_m_s if a_m_s is not None else mean_wind_m_s / gamma_function(1.0 + 1.0 / k)
    v = np.asarray(v, dtype=float)
    return np.where(v > 0, 1.0 - np.exp(-(np.clip(v, 0.0, None) / A) ** k), 0.0)


@dataclass(frozen=True)
class AepResult:
    """Annual energy production (IEC 61400-12-1 bin method, availability 100 %)."""

    aep_MWh: float
    capacity_factor: float
    mean_wind_m_s: float
    weibull_k: float
    weibull_a_m_s: float
    bins: pd.DataFrame
    #: {"aep_MWh": {variable: d AEP / d variable}} (MWh per unit of the variable; an array
    #: per station for chord_m and twist_deg, a float for optimal_tsr and fine_pitch_deg)
    #: when the curve carries its gradients (power_curve(derivatives=True); eq. O16); None
    #: when it does not.
    gradients: dict[str, dict[str, Any]] | None = None


def aep(curve: pd.DataFrame, *, mean_wind_m_s: float | None = None, weibull_k: float = 2.0,
        weibull_a_m_s: float | None = None, rated_power_W: float | None = None,
        power_column: str = "electrical_power_W") -> AepResult:
    """Annual energy of a power curve (IEC 61400-12-1, the bin formula):

        AEP = N_h sum_{i=1..N} [F(V_i) - F(V_{i-1})] (P_{i-1} + P_i) / 2,  N_h = 8760 h,

    over the curve's wind speeds V_1 < ... < V_N with, as the standard has it,
    V_0 = V_1 - 0.5 m/s and P_0 = 0; F is the Weibull distribution of :func:`weibull_cdf`
    (give the mean wind, or the scale ``weibull_a_m_s``; k = 2 is Rayleigh). Availability
    100 %. Capacity factor = AEP / (N_h x rated power) (rated power from the curve's
    attrs, or given). Returns AEP in MWh; ``gradients``: the exact derivatives of that sum
    through the curve's (docs/theory.md eq. O16) when the curve carries them.
    """
    if (mean_wind_m_s is None) == (weibull_a_m_s is None):
        raise InputError("give exactly one of mean_wind_m_s and weibull_a_m_s", key="aep")
    for name, value in (("mean_wind_m_s", mean_wind_m_s), ("weibull_a_m_s", weibull_a_m_s)):
        if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value)
                                      and 0 < value <= 100):
            raise InputError("must be a number in (0, 100] m/s", key=name, value=value)
    if not (isinstance(weibull_k, (int, float)) and math.isfinite(weibull_k)
            and 0.5 <= weibull_k <= 10):
        raise InputError("must be a number in [0.5, 10]", key="weibull_k", value=weibull_k)
    if "wind_speed_m_s" not in curve or power_column not in curve:
        raise InputError(f"the curve needs columns wind_speed_m_s and {power_column}",
                         key="aep", show_value=False)
    order = np.argsort(curve["wind_speed_m_s"].to_numpy(), kind="stable")
    V = curve["wind_speed_m_s"].to_numpy(dtype=float)[order]
    P = curve[power_column].to_numpy(dtype=float)[order]
    if V.size == 0 or np.any(np.diff(V) <= 0) or not np.all(np.isfinite(P)):
        raise InputError("the curve's wind speeds must be distinct and its powers finite",
                         key="aep", show_value=False)
    A = weibull_a_m_s if weibull_a_m_s is not None else \
        mean_wind_m_s / gamma_function(1.0 + 1.0 / weibull_k)
    v_all = np.concatenate([[V[0] - 0.5], V])
    p_all = np.concatenate([[0.0], P])
    F = weibull_cdf(v_all, k=weibull_k, a_m_s=A)
    energy_Wh = HOURS_PER_YEAR * (np.diff(F) * 0.5 * (p_all[:-1] + p_all[1:]))
    rated = rated_power_W if rated_power_W is not None else curve.attrs.get("rated_power_W")
    if rated is None or not rated > 0:
        raise InputError("the rated power is not known: give rated_power_W", key="aep")
    total = float(energy_Wh.sum())
    bins = pd.DataFrame({"wind_speed_m_s": V, "probability": np.diff(F),
                         "mean_power_W": 0.5 * (p_all[:-1] + p_all[1:]),
                         "energy_MWh": energy_Wh / 1e6})
    mean = mean_wind_m_s if mean_wind_m_s is not None else A * gamma_function(1 + 1 / weibull_k)
    grads = _aep_gradients(curve, power_column, V, np.diff(F))
    return AepResult(total / 1e6, total / (HOURS_PER_YEAR * rated), float(mean),
                     float(weibull_k), float(A), bins, grads)


def _aep_gradients(curve: pd.DataFrame, power_column: str, V: np.ndarray,
                   probability: np.ndarray) -> dict[str, dict[str, Any]] | None:
    """d AEP / dx (MWh per unit of x) of the bin sum O5 through the curve's gradients
    (eq. O16): N_h/2 sum_i dF_i (dP_(i-1) + dP_i) / 1e6, i.e. each point's dP weighted by
    N_h (dF_i + dF_(i+1)) / 2 (dF_(N+1) = 0; P_0 = 0 does not move). ``V`` the curve's wind
    speeds sorted, ``probability`` dF_i of those bins. None when the curve has no
    gradients of ``power_column``."""
    grads = curve.attrs.get("gradients")
    if not isinstance(grads, dict) or power_column not in grads:
        return None
    at = np.asarray(curve.attrs.get("gradient_wind_speeds_m_s", ()), dtype=float)
    order = np.argsort(at, kind="stable")
    pos = np.searchsorted(at[order], V)
    found = pos < at.size
    found[found] = at[order][pos[found]] == V[found]
    if not found.all():
        raise InputError("the curve's gradients (attrs) are of other wind speeds than its "
                         "rows: make the curve again with power_curve(..., derivatives=True)",
                         key="aep", show_value=False)
    rows = order[pos]
    weight = HOURS_PER_YEAR * 0.5 * (probability + np.append(probability[1:], 0.0)) / 1e6
    out: dict[str, Any] = {}
    for var, g in grads[power_column].items():
        d = np.tensordot(weight, np.asarray(g, dtype=float)[rows], axes=1)
        out[var] = float(d) if np.ndim(d) == 0 else d
    return {"aep_MWh": out}


# --------------------------------------------------------------------------- Cp surface


def cp_surface(case: Case | str, *, tsr: Sequence[float] | np.ndarray,
               pitch_deg: Sequence[float] | np.ndarray,
               progress: Callable[[int, int], None] | None = None) -> pd.DataFrame:
    """Cp, Ct and Cq against tip speed ratio and pitch (a tidy table: one row per pair,
    pitch-major, TSRs as given): columns tsr, pitch_deg, cp, ct, cq, converged. The same
    numbers as :func:`~bem_sheet.hawt.api.sweep` at those points."""
    df = sweep(case, tsr=tsr, pitch_deg=pitch_deg, progress=progress)
    out = df[["tsr", "pitch_deg", "cp", "ct", "cq", "converged"]].reset_index(drop=True)
    out.attrs["wind_speed_m_s"] = float(df.wind_speed_m_s.iloc[0])
    return out


def _matrices(surface: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    tsr = np.unique(surface.tsr.to_numpy())
    pitch = np.unique(surface.pitch_deg.to_numpy())
    mats = {}
    for q in ("cp", "ct", "cq"):
        table = surface.pivot(index="tsr", columns="pitch_deg", values=q)
        mats[q] = table.loc[tsr, pitch].to_numpy()
    return tsr, pitch, mats


def write_rosco(surface: pd.DataFrame, path: str | Path, *, wind_speed_m_s: float | None = None,
                title: str = "bem_sheet", force: bool = False) -> Path:
    """Write a Cp surface as a ROSCO-style performance file (``Cp_Ct_Cq.txt``): the pitch
    vector (matrix columns, deg), the TSR vector (matrix rows), the wind speed, then the
    power, thrust and torque coefficient matrices."""
    tsr, pitch, mats = _matrices(surface)
    V = wind_speed_m_s if wind_speed_m_s is not None else surface.attrs.get("wind_speed_m_s", 0.0)

    def row(values: np.ndarray) -> str:
        return " ".join(f"{v:.10g}" for v in values)

    safe_title = re.sub(r"[\x00-\x1f]", " ", title)
    lines = [f"# ----- Rotor performance tables for the wind turbine: {safe_title} -----",
             "# ------------ Written by bem_sheet (blade-element momentum) ------------", "",
             f"# Pitch angle vector, {pitch.size} entries - x axis (matrix columns) (deg)",
             row(pitch),
             f"# TSR vector, {tsr.size} entries - y axis (matrix rows) (-)", row(tsr),
             "# Wind speed vector - z axis (m/s)", f"{V:.10g}", ""]
    for label, q in (("Power", "cp"), ("Thrust", "ct"), ("Torque", "cq")):
        lines += [f"# {label} coefficient", ""]
        lines += [row(r) for r in mats[q]]
        lines.append("")
    path = Path(path)
    atomic_write_text(path, "\n".join(lines), force=force)
    return path


def read_rosco(path: str | Path) -> dict[str, Any]:
    """Read a ROSCO-style ``Cp_Ct_Cq.txt``: {"pitch_deg", "tsr", "wind_speed_m_s", "cp", "ct",
    "cq"} (matrices of shape (TSRs, pitches))."""
    path = Path(path)
    text = read_text(path, "the performance file")
    blocks: list[tuple[str, list[list[float]]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            blocks.append((s.lower(), []))
            continue
        if not blocks:
            raise InputError("numbers before the first '#' heading", source=path,
                             key=f"line {lineno}")
        try:
            blocks[-1][1].append([float(x) for x in s.split()])
        except ValueError:
            raise InputError("not a row of numbers", source=path, key=f"line {lineno}",
                             value=s[:80]) from None

    def find(word: str) -> list[list[float]]:
        for head, rows in blocks:
            if word in head and rows:
                return rows
        raise InputError(f"no '{word}' block", source=path, show_value=False)

    pitch = np.array(find("pitch angle vector")[0])
    tsr = np.array(find("tsr vector")[0])
    wind = np.array(find("wind speed vector")[0])
    out: dict[str, Any] = {"pitch_deg": pitch, "tsr": tsr, "wind_speed_m_s": wind}
    for word, q in (("power coefficient", "cp"), ("thrust coefficient", "ct"),
                    ("torque coefficient", "cq")):
        m = np.array(find(word), dtype=float)
        if m.shape != (tsr.size, pitch.size):
            raise InputError(f"the {word} matrix is {m.shape}, expected ({tsr.size}, "
                             f"{pitch.size})", source=path, show_value=False)
        out[q] = m
    return out
