"""Report ``vawt-tow-tank``: the double-multiple streamtube model of an H-rotor as built (struts,
mounting offset, flow curvature, dynamic stall, tank blockage) against the UNH-RVAT measured in
the UNH tow tank (Bachant & Wosnik 2016), with no constant tuned to the data."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ..inputs.reference_data import rvat_measured as rvat_measured
from ..inputs.vawt_case import load_dmst_case
from ..vawt.dmst import DmstRotor, dmst
from .document import Finding, Report, ReportFigure, ReportTable, finish_figure, new_figure

#: The bundled case of the rotor.
CASE = "unh_rvat"
#: The tow speed of the performance curve (m/s) and the tip speed ratio of the Reynolds sweep.
CURVE_SPEED_M_S = 1.0
SWEEP_TSR = 1.9
#: The tip speed ratios of the model's curves (plot and peak).
FINE_TSR = np.round(np.arange(0.1, 3.601, 0.02), 10)
#: The measured points of the Reynolds sweep: runs within this of SWEEP_TSR.
SWEEP_TSR_TOLERANCE = 0.02


@dataclass(frozen=True)
class Variant:
    """One model setting: its label, the rotor's changed fields, whether the result is read
    at the tank's blockage (cp_blocked against x_blocked) and its line style."""

    label: str
    changes: dict[str, Any]
    blocked: bool
    style: tuple[str, str]


def variants(blockage: float) -> list[Variant]:
    """The settings the report compares, from the bare blades to every effect at once."""
    free = {"blockage_ratio": 0.0}
    return [
        Variant("blades only (no struts)", {**free, "struts": ()}, False, ("tab:gray", ":")),
        Variant("with struts", free, False, ("tab:blue", "-")),
        Variant("struts + flow curvature (Migliore)", {**free, "flow_curvature": "migliore"},
                False, ("tab:green", "--")),
        Variant("struts + dynamic stall (Gormont-Berg)",
                {**free, "dynamic_stall": "gormont-berg"}, False, ("tab:red", "-.")),
        Variant(f"struts + tank blockage (B = {blockage:g})", {}, True, ("tab:purple", "-")),
        Variant("struts + curvature + dynamic stall + blockage",
                {"flow_curvature": "migliore", "dynamic_stall": "gormont-berg"}, True,
                ("k", "--")),
    ]


def model_cp(rotor: DmstRotor, variant: Variant, tsr: np.ndarray) -> pd.DataFrame:
    """The variant's curve at the tip speed ratios ``tsr`` as measured in the tank: columns
    tsr, cp, strut_cp, converged. A blocked variant is solved on :data:`FINE_TSR` in the open
    flow and its (x_blocked, cp_blocked) interpolated at ``tsr``; where the correction is out
    of its range (the open-flow Ct past 1, ``blockage_in_range`` false) its Cp is NaN."""
    rot = rotor.with_values(**variant.changes)
    if not variant.blocked:
        cv = dmst(rot, tsr).curve
        return pd.DataFrame({"tsr": tsr, "cp": cv.cp.to_numpy(), "strut_cp": cv.strut_cp,
                             "converged": cv.converged})
    return blocked_at(rot, FINE_TSR, tsr)


def blocked_at(rot: DmstRotor, grid: np.ndarray, tsr: np.ndarray) -> pd.DataFrame:
    """The blocked result of ``rot`` (solved on the open-flow ``grid``) at the tank's tip
    speed ratios ``tsr``: linear in x_blocked between the in-range points, NaN elsewhere."""
    cv = dmst(rot, grid).curve
    ok = cv.blockage_in_range.to_numpy()
    xb = cv.x_blocked.to_numpy()[ok]
    order = np.argsort(xb)

    def at(col: str) -> np.ndarray:
        v = cv[col].to_numpy(dtype=float)[ok][order]
        return np.interp(tsr, xb[order], v, left=np.nan, right=np.nan) if xb.size > 1 \
            else np.full(np.shape(tsr), np.nan)

    conv = at("converged") > 0.999
    return pd.DataFrame({"tsr": tsr, "cp": at("cp_blocked"), "strut_cp": at("strut_cp"),
                         "converged": conv})


def curve_stats(label: str, meas: pd.DataFrame, at_meas: pd.DataFrame,
                fine: pd.DataFrame) -> dict[str, Any]:
    """rms and mean of model minus measured over the measured points, the peaks."""
    diff = at_meas.cp.to_numpy() - meas.cp.to_numpy()
    ok = np.isfinite(diff)
    k = int(np.nanargmax(fine.cp.to_numpy()))
    bad = (~fine.converged.astype(bool) & np.isfinite(fine.cp)).to_numpy()
    j = int(meas.cp.idxmax())
    return {"model": label, "points": int(ok.sum()),
            "rms_difference": float(np.sqrt(np.mean(diff[ok] ** 2))),
            "mean_difference": float(np.mean(diff[ok])),
            "max_abs_difference": float(np.max(np.abs(diff[ok]))),
            "cp_max": float(fine.cp.iloc[k]), "tsr_at_cp_max": float(fine.tsr.iloc[k]),
            "measured_cp_max": float(meas.cp.loc[j]),
            "measured_tsr_at_cp_max": float(meas.tsr.loc[j]),
            "strut_cp_at_measured_peak": float(np.interp(meas.tsr.loc[j], fine.tsr,
                                                         fine.strut_cp)),
            "unconverged_from_tsr": float(fine.tsr[bad].min()) if bad.any() else float("nan")}


def build_vawt_tow_tank() -> Report:
    """The ``vawt-tow-tank`` report: the UNH-RVAT at 1.0 m/s and its Reynolds sweep."""
    base = load_dmst_case(CASE)
    blockage = base.blockage_ratio
    rep = Report("vawt-tow-tank", "H-rotor as built against the UNH-RVAT tow-tank measurements",
                 "UNH-RVAT (Bachant & Wosnik 2016, Energies 9(2) 73; data UNH-CORE/RVAT-Re-dep, CC-BY 4.0): "
                 "3 straight NACA 0020 blades of 0.14 m chord mounted at half chord, D = H = 1.0 m (c/R "
                 "0.28, solidity B c / (2 pi R) = 0.134), one NACA 0020 strut per blade at mid-height, in "
                 "water (rho 1000 kg/m^3, nu 1e-6 m^2/s) in the UNH tow tank (3.66 m x 2.44 m, blockage "
                 "0.112; the measured Cp is not corrected for it). The bundled case unh_rvat: the "
                 "double-multiple streamtube model (10 slices x 36 streamtubes, Glauert's high-thrust "
                 "relation) with the Sheldahl & Klimas NACA 0021 table, the nearest shipped (every Reynolds "
                 "block, linear in log Re); the quarter chord is 0.25 c ahead of the mount circle (the "
                 "virtual pitch of a half-chord mount); struts with CACTUS's Hoerner drag and the "
                 "blade-strut junction term; the shaft's drag (0.09 m, White's cylinder fit) in the thrust, "
                 "so in the blockage correction. Variants: no struts; struts; Migliore's flow curvature; "
                 "Gormont-Berg dynamic stall; the result expressed at the tank's blockage by Barnsley & "
                 "Wellicome's momentum correction (as Bahaj et al. 2007 use it for tidal turbines in tow "
                 "tanks); all together. Every constant is a published one: nothing is tuned to the "
                 "measurements. High solidity is where streamtube models are known to fail (CACTUS also "
                 "over-predicts this rotor: Michelen et al. 2014, as Bachant et al. 2016 report it); the gap"
                 " is shown as it is.")
    runs = rvat_measured()
    meas = (runs[np.isclose(runs.tow_speed_nominal_m_s, CURVE_SPEED_M_S)]
            .sort_values("tsr", ignore_index=True))
    rows = _curves(rep, base, blockage, meas)
    table = pd.DataFrame(rows)
    rep.tables.append(ReportTable("variants", table, (
        "Each variant against the 31 measured runs at 1.0 m/s (TSR 0.1-3.1): rms, mean and "
        "largest of model minus measured over the measured points (a blocked variant: those "
        "where the correction is in range, the open-flow Ct below 1), the model's peak Cp and "
        "its TSR (on a grid of 0.02), the measured peak, the struts' Cp at the measured peak's "
        "TSR (negative: a loss) and the lowest TSR with a streamtube that has no root (none: "
        "blank).")))
    sweep = _reynolds_sweep(rep, base, blockage, runs)
    _findings(rep, table, sweep, meas)
    return rep


def _curves(rep: Report, base: DmstRotor, blockage: float, meas: pd.DataFrame
            ) -> list[dict[str, Any]]:
    fig, ax = new_figure("UNH-RVAT at 1.0 m/s: measured Cp and the streamtube model",
                         "tip speed ratio x (-)", "Cp (-)")
    rows, frames = [], []
    tsr_m = meas.tsr.to_numpy()
    for v in variants(blockage):
        fine = model_cp(base, v, FINE_TSR)
        at = model_cp(base, v, tsr_m)
        rows.append(curve_stats(v.label, meas, at, fine))
        ax.plot(fine.tsr, fine.cp, color=v.style[0], ls=v.style[1], label=v.label)
        frames.append(fine.assign(model=v.label))
    ax.errorbar(meas.tsr, meas.cp, yerr=meas.cp_uncertainty, fmt="ko", ms=4, capsize=2,
                label="measured, 1.0 m/s (95 % uncertainty)")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlim(0, 3.6)
    finish_figure(fig, ax)
    data = pd.concat([*frames, pd.DataFrame({"tsr": meas.tsr, "cp": meas.cp,
                                             "model": "measured"})], ignore_index=True)
    rep.figures.append(ReportFigure("cp_tsr_1_0", fig, (
        "Power coefficient against tip speed ratio at a tow speed of 1.0 m/s (chord Reynolds "
        "number about 2.7e5 at x = 1.9): measured (UNH-CORE/RVAT-Re-dep, with its 95 % "
        "expanded uncertainty) and the streamtube model's variants. The blocked curves are the "
        "open-flow result expressed at the tank's blockage ratio (their Cp and x both move); "
        "they stop where the open-flow Ct passes 1, past the correction's range. Past about "
        "x = 2.5 some downwind streamtubes, in the slow wake of the upwind half, have no "
        "momentum solution: their blade-element thrust exceeds the momentum thrust at every "
        "induction up to a = 1 (the variants table says from where), so the curves there are "
        "not converged solutions."),
        data))
    return rows


def _reynolds_sweep(rep: Report, base: DmstRotor, blockage: float,
                    runs: pd.DataFrame) -> pd.DataFrame:
    """Measured and modelled Cp at x = 1.9 against the tow speed (0.3-1.3 m/s)."""
    near = runs[np.abs(runs.tsr - SWEEP_TSR) <= SWEEP_TSR_TOLERANCE]
    meas = (near.groupby("tow_speed_nominal_m_s", as_index=False)
            .agg(cp=("cp", "mean"), cp_uncertainty=("cp_uncertainty", "mean"),
                 runs=("cp", "size")))
    speeds = meas.tow_speed_nominal_m_s.to_numpy()
    out = meas.rename(columns={"tow_speed_nominal_m_s": "tow_speed_m_s", "cp": "cp_measured"})
    out.insert(1, "chord_reynolds", SWEEP_TSR * speeds * base.chord_m
               / base.kinematic_viscosity_m2_s)
    out.insert(1, "diameter_reynolds", speeds * 2 * base.radius_m
               / base.kinematic_viscosity_m2_s)
    fig, ax = new_figure(f"UNH-RVAT at x = {SWEEP_TSR:g}: Cp against tow speed",
                         "tow speed U (m/s)", "Cp (-)")
    x = np.array([SWEEP_TSR])
    grid = np.round(np.arange(1.5, 2.301, 0.05), 10)
    for v in variants(blockage):
        cps = []
        for u in speeds:
            rot = base.with_values(wind_speed_m_s=float(u))
            cv = (blocked_at(rot.with_values(**v.changes), grid, x) if v.blocked
                  else model_cp(rot, v, x))
            cps.append(float(cv.cp.iloc[0]))
        out[v.label] = cps
        ax.plot(speeds, cps, color=v.style[0], ls=v.style[1], marker=".", label=v.label)
    ax.errorbar(speeds, meas.cp, yerr=meas.cp_uncertainty, fmt="ko", ms=5, capsize=2,
                label="measured (95 % uncertainty)")
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("reynolds_sweep_tsr_1_9", fig, (
        f"Cp at x = {SWEEP_TSR:g} against the tow speed, 0.3-1.3 m/s (diameter Reynolds "
        "number 3e5-1.3e6, chord Reynolds number x U c / nu 8e4-3.5e5): measured (the mean "
        f"of the runs within {SWEEP_TSR_TOLERANCE:g} of x = {SWEEP_TSR:g} at each speed) and "
        "each variant, the rotor speed set by x and the tow speed (a blocked variant takes "
        "the tow speed as its open-flow speed)."), out))
    rep.tables.append(ReportTable("reynolds_sweep", out, (
        "The Reynolds sweep: measured and modelled Cp at each tow speed.")))
    return out


def _findings(rep: Report, table: pd.DataFrame, sweep: pd.DataFrame,
              meas: pd.DataFrame) -> None:
    labels = list(table.model)
    peak_m, x_m = float(meas.cp.max()), float(meas.tsr[meas.cp.idxmax()])
    rows = {r.model: r for r in table.itertuples()}
    no_struts, struts, ds = rows[labels[0]], rows[labels[1]], rows[labels[3]]
    best = table.loc[table.rms_difference.idxmin()]
    rep.findings.append(Finding(
        "No variant comes within 0.05 rms of the measured Cp at 1.0 m/s (the high-solidity gap)",
        bool((table.rms_difference > 0.05).all()),
        f"smallest rms: {best.model}, {best.rms_difference:.3f}; " + "; ".join(
            f"{r.model}: rms {r.rms_difference:.3f}, peak {r.cp_max:.3f} at x "
            f"{r.tsr_at_cp_max:.2f}" for r in table.itertuples())
        + f"; measured peak {peak_m:.3f} at x {x_m:.2f}"))
    rep.findings.append(Finding(
        "The static model with struts over-predicts the measured peak, at a higher tip speed "
        "ratio", bool(struts.cp_max > peak_m and struts.tsr_at_cp_max > x_m),
        f"{struts.cp_max:.3f} at x {struts.tsr_at_cp_max:.2f} against {peak_m:.3f} at x "
        f"{x_m:.2f}"))
    rep.findings.append(Finding(
        "The struts lower the model's peak Cp",
        bool(struts.cp_max < no_struts.cp_max),
        f"peak {no_struts.cp_max:.3f} without struts, {struts.cp_max:.3f} with them; the "
        f"struts' Cp at x {x_m:.2f}: {struts.strut_cp_at_measured_peak:.4f}"))
    rep.findings.append(Finding(
        "Gormont-Berg dynamic stall brings the peak nearer the measured tip speed ratio and "
        "lowers the rms", bool(abs(ds.tsr_at_cp_max - x_m) < abs(struts.tsr_at_cp_max - x_m)
                              and ds.rms_difference < struts.rms_difference),
        f"peak at x {ds.tsr_at_cp_max:.2f} (static {struts.tsr_at_cp_max:.2f}), rms "
        f"{ds.rms_difference:.3f} (static {struts.rms_difference:.3f})"))
    m0, m1 = sweep["cp_measured"].iloc[0], sweep["cp_measured"].iloc[-1]
    s0, s1 = sweep[labels[1]].iloc[0], sweep[labels[1]].iloc[-1]
    rep.findings.append(Finding(
        f"From 0.3 to 1.3 m/s at x = {SWEEP_TSR:g} the model's Cp (with struts) changes more "
        "than the measured (the Sheldahl & Klimas low-Reynolds blocks)",
        bool(abs(s1 - s0) > abs(m1 - m0)),
        f"measured {m0:.3f} to {m1:.3f}; model {s0:.3f} to {s1:.3f}"))
