"""Report ``measured-hawt``: the NREL Phase VI rotor against its measured sequence S.

Power and torque of the bundled case ``nrel_phase6`` (bem_sheet, each stall-delay model
of :mod:`bem_sheet.hawt.stall_delay` and none) against the measured low-speed-shaft power
and torque (templates/data/nrel_phase6_measured_S_power.csv, each point at its own rotor
speed and air density), with CCBlade's numbers for the same rotor
(templates/data/ccblade_phase6.json, benchmarks/bench_phase6.py) for reference; and the
NREL 5-MW and IEA 15-MW power curves under their controllers beside their published curves
(templates/data/nrel5mw_published_power_curve.csv, iea15mw_published_power_curve.csv, both
from NREL/turbine-models).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pandas as pd

from ..api import power_curve, solve
from ..inputs.case import Case, load_case
from ..inputs.polars import load_airfoil
from ..inputs.reference_data import ccblade_phase6 as load_ccblade
from ..inputs.reference_data import phase6_measured as load_measured
from ..inputs.reference_data import published_power_curve as load_published
from ..model.airfoil import Polar
from ..model.constants import RPM_TO_RAD_S
from .document import Finding, Report, ReportFigure, ReportTable, bounded, finish_figure, new_figure

#: Wind-speed bands of the rms errors (m/s, inclusive).
BANDS = ((5.0, 8.0), (9.0, 15.0), (16.0, 25.0))


#: The models compared, in the order of the plots (bem_sheet.hawt.stall_delay.MODELS).
MODELS = ("none", "snel", "du-selig", "chaviaropoulos-hansen")
#: Yaw angles (deg) and wind speeds (m/s) of the skewed-inflow table.
YAW_DEG = (10.0, 20.0, 30.0)
YAW_WIND_M_S = (5.0, 7.0)
#: Azimuth sectors of the yawed solves.
YAW_SECTORS = 8


def measured_comparison(case: Case | None = None) -> pd.DataFrame:
    """One row per (model, measured point): power and torque of ``nrel_phase6`` (or
    ``case``) with that stall-delay model at the point's wind speed, rotor speed and air
    density, beside the measured ones. Columns: model, wind_speed_m_s, power_W,
    torque_Nm, measured_power_W, measured_torque_Nm, power_error and torque_error
    (relative), converged."""
    case = case if case is not None else load_case("nrel_phase6")
    m = load_measured()
    rows = []
    for model in MODELS:
        for v, n, rho, p_m, q_m in zip(m["wind_speed_m_s"], m["rpm"], m["rho_kg_m3"],
                                       m["rotor_power_W"], m["lss_torque_Nm"], strict=True):
            res = solve(case, wind_speed_m_s=float(v), rotor_speed_rpm=float(n),
                        air_density_kg_m3=float(rho), stall_delay=model)
            t3 = res.table3.iloc[0]
            rows.append({"model": model, "wind_speed_m_s": float(v), "power_W": t3["power_W"],
                         "torque_Nm": t3["torque_Nm"], "measured_power_W": float(p_m),
                         "measured_torque_Nm": float(q_m),
                         "power_error": t3["power_W"] / float(p_m) - 1.0,
                         "torque_error": t3["torque_Nm"] / float(q_m) - 1.0,
                         "converged": bool(res.converged)})
    return pd.DataFrame(rows)


def band_rms(df: pd.DataFrame, column: str = "power_error") -> pd.DataFrame:
    """rms of ``column`` per model and wind-speed band (:data:`BANDS`)."""
    out = []
    for model, g in df.groupby("model", sort=False):
        row: dict[str, Any] = {"model": model}
        for lo, hi in BANDS:
            sel = g[(g.wind_speed_m_s >= lo) & (g.wind_speed_m_s <= hi)][column].to_numpy()
            row[f"rms_{lo:g}_{hi:g}_m_s"] = float(np.sqrt(np.mean(sel ** 2)))
        out.append(row)
    return pd.DataFrame(out)


def yaw_ratios(case: Case | None = None) -> pd.DataFrame:
    """P(yaw)/P(0) of ``nrel_phase6`` at :data:`YAW_WIND_M_S` and :data:`YAW_DEG`, 72 rpm:
    the plain BEM, the Pitt-Peters correction (docs/theory.md eq. 9.11), Glauert's yawed
    momentum (eq. 9.13) and both."""
    case = case if case is not None else load_case("nrel_phase6")
    rows = []
    for v in YAW_WIND_M_S:
        p0 = float(solve(case, wind_speed_m_s=v).table3["power_W"].iloc[0])
        for yaw in YAW_DEG:
            row: dict[str, Any] = {"wind_speed_m_s": v, "yaw_deg": yaw}
            for name, kw in (("none", {}), ("pitt_peters", {"skew_correction": "pitt-peters"}),
                             ("skew_momentum", {"skew_momentum": True}),
                             ("both", {"skew_correction": "pitt-peters",
                                       "skew_momentum": True})):
                p = float(solve(case, wind_speed_m_s=v, yaw_deg=yaw, sectors=YAW_SECTORS,
                                **kw).table3["power_W"].iloc[0])
                row[f"ratio_{name}"] = p / p0
            row["cos3_yaw"] = float(np.cos(np.radians(yaw)) ** 3)
            rows.append(row)
    return pd.DataFrame(rows)


#: The S809 tables of the polar study (airfoils/) and the post-stall model of each run: the
#: case may choose its polar, the stall-delay constants stay the papers' (theory.md 9.5).
POLAR_STUDY = (("S809_OSU_Re1M_total", "none"), ("S809_OSU_Re1M_viterna", "none"),
               ("S809_OSU_Re1M_pressure", "none"), ("S809_OSU_Re1M_measured", "viterna"),
               ("S809_CSU_Re0.65M_total", "none"), ("S809_DUT_Re1M_total", "none"))
#: The Phase VI root cylinder's end, the first S809 station (m) and the cylinder's C_D
#: (benchmarks/make_nrel_phase6.py, which blends the default table the same way).
CYLINDER_END_M, S809_START_M, CYLINDER_CD = 0.8835, 1.2575, 0.30


def polar_variant(case: Case, polar: str, post_stall: str = "none") -> Case:
    """``nrel_phase6`` (``case``) with the bundled S809 table ``polar`` at its S809 stations
    and, at the three transition stations, that table blended linearly in r with the root
    cylinder (C = w C_S809 + (1 - w) C_cyl, w = (r - 0.8835)/(1.2575 - 0.8835), on the union of
    the table's angles and -180, 0, 180 deg, as make_nrel_phase6.py blends the default), with
    ``[model] post_stall``. Built in memory (no files)."""
    tab = load_airfoil(polar)
    b = case.blade
    airfoils = []
    for k, af in enumerate(b.airfoils):
        if af.name == "S809_OSU_Re1M_total":
            af = tab
        elif af.name.startswith("S809_Phase6_transition"):
            r = float(b.r_m[np.flatnonzero(b.airfoil_index == k)[0]])
            w = (r - CYLINDER_END_M) / (S809_START_M - CYLINDER_END_M)
            a = np.unique(np.concatenate([tab.alpha_deg, [-180.0, 0.0, 180.0]]))
            af = Polar(f"{polar}_transition_r{r:.4f}", a,
                       w * np.interp(a, tab.alpha_deg, tab.cl),
                       w * np.interp(a, tab.alpha_deg, tab.cd) + (1.0 - w) * CYLINDER_CD)
        airfoils.append(af)
    names = tuple(airfoils[k].name for k in b.airfoil_index)  # one per station
    blade = dataclasses.replace(b, airfoils=tuple(airfoils), airfoil_names=names)
    return dataclasses.replace(case, blade=blade).with_overrides(post_stall=post_stall)


def polar_study(case: Case | None = None) -> pd.DataFrame:
    """rms power error per band (:data:`BANDS`) of each stall-delay model with each table of
    :data:`POLAR_STUDY` (:func:`polar_variant`): columns polar, post_stall, model and
    rms_<band>."""
    case = case if case is not None else load_case("nrel_phase6")
    out = []
    for polar, post in POLAR_STUDY:
        df = measured_comparison(polar_variant(case, polar, post))
        rms = band_rms(df)
        rms.insert(0, "post_stall", post)
        rms.insert(0, "polar", polar)
        out.append(rms)
    return pd.concat(out, ignore_index=True)


#: Wind-speed grid of the power-curve plots (m/s), to which the published speeds are added.
CURVE_GRID_M_S = (3.0, 25.0, 0.25)


def published_comparison(case_name: str) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, Any]]:
    """(curve, at_published, summary) for ``nrel5mw`` or ``iea15mw``: bem_sheet's power curve
    under the case's controller on :data:`CURVE_GRID_M_S` plus the published wind speeds;
    the published rows with bem_sheet's values at the same wind speeds beside them
    (columns ``<quantity>`` published and ``model_<quantity>``); and a summary: rated wind
    speeds (bem_sheet's found by the solver; the published one where its power first
    reaches 99.9 % of rated), rms and largest relative differences below rated (power, Cp,
    Ct) and above it (Ct), and the smallest power of the curve between cut-in and cut-out."""
    case = load_case(case_name)
    pub = load_published(case_name)
    lo, hi, step = CURVE_GRID_M_S
    grid = lo + step * np.arange(int(round((hi - lo) / step)) + 1)
    V = np.unique(np.round(np.concatenate([grid, pub.wind_speed_m_s.to_numpy()]), 9))
    curve = power_curve(case, V)
    rated_power = float(curve.attrs["rated_power_W"])
    model = curve.set_index(np.round(curve.wind_speed_m_s.to_numpy(), 9))
    at = pub.copy()
    key = np.round(at.wind_speed_m_s.to_numpy(), 9)
    for col in ("electrical_power_W", "cp", "thrust_N", "ct", "pitch_deg", "rotor_speed_rpm"):
        at[f"model_{col}"] = model.loc[key, col].to_numpy(float)
    pub_rated = float(pub.wind_speed_m_s[pub.electrical_power_W >= 0.999 * rated_power].min())
    below = at.wind_speed_m_s < min(pub_rated, curve.attrs["rated_wind_speed_m_s"]) - 0.05
    above = at.wind_speed_m_s > max(pub_rated, curve.attrs["rated_wind_speed_m_s"]) + 0.05

    def rel(col: str, sel) -> np.ndarray:
        return at.loc[sel, f"model_{col}"].to_numpy() / at.loc[sel, col].to_numpy() - 1.0

    summary: dict[str, Any] = {
        "case": case_name,
        "rated_wind_speed_m_s_bem_sheet": float(curve.attrs["rated_wind_speed_m_s"]),
        "rated_wind_speed_m_s_published": pub_rated}
    for col, sel, tag in (("electrical_power_W", below, "below_rated"),
                          ("cp", below, "below_rated"), ("ct", below, "below_rated"),
                          ("ct", above, "above_rated")):
        d = rel(col, sel)
        name = "power" if col == "electrical_power_W" else col
        summary[f"rms_{name}_{tag}"] = float(np.sqrt(np.mean(d ** 2)))
        summary[f"max_abs_{name}_{tag}"] = float(np.max(np.abs(d)))
    from4 = below & (at.wind_speed_m_s >= 4.0)
    summary["max_abs_power_4_m_s_to_rated"] = float(np.max(np.abs(rel("electrical_power_W",
                                                                     from4))))
    for v in (3.0, 3.5):
        hit = np.isclose(at.wind_speed_m_s, v)
        summary[f"power_rel_{v:g}_m_s"] = float(rel("electrical_power_W", hit)[0]) \
            if hit.any() else float("nan")
    summary["min_power_W"] = float(curve.power_W[~curve.parked.astype(bool)].min())
    summary["unflagged_negative_power"] = int(np.sum((curve.power_W < 0)
                                                     & (curve.note.astype(str) == "")))
    return curve, at, summary


def _published_figures(rep: Report, case_name: str, title: str, thrust_col: str, curve: pd.DataFrame,
                       at: pd.DataFrame, caption_note: str) -> None:
    """Power, thrust (or Ct), and pitch with rotor speed: bem_sheet against published."""
    labels = {"electrical_power_W": ("electrical power", "MW", 1e-6),
              "thrust_N": ("thrust", "kN", 1e-3), "ct": ("thrust coefficient Ct", "-", 1.0)}
    for col in ("electrical_power_W", thrust_col):
        label, unit, scale = labels[col]
        fig, ax = new_figure(f"{title}: {label}", "wind speed (m/s)", f"{label} ({unit})")
        ax.plot(curve.wind_speed_m_s, curve[col] * scale, "-", label="bem_sheet (power_curve)")
        ax.plot(at.wind_speed_m_s, at[col] * scale, "o", ms=3, color="k",
                label="published (NREL/turbine-models)")
        finish_figure(fig, ax)
        rep.figures.append(ReportFigure(
            f"{case_name}_{col}_wind", fig, f"{title}: {label} against wind speed, bem_sheet "
            f"under the case's controller and the published curve. {caption_note}",
            at[["wind_speed_m_s", col, f"model_{col}"]]))
    fig, ax = new_figure(f"{title}: pitch and rotor speed (bem_sheet)", "wind speed (m/s)",
                         "pitch (deg), rotor speed (rpm)")
    ax.plot(curve.wind_speed_m_s, curve.pitch_deg, "-", label="pitch (deg)")
    ax.plot(curve.wind_speed_m_s, curve.rotor_speed_rpm, "--", label="rotor speed (rpm)")
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure(
        f"{case_name}_pitch_rpm_wind", fig, f"{title}: the controller's pitch and rotor speed "
        "in bem_sheet (the published curve file has no pitch or rotor-speed column, so there "
        "is nothing published to set beside them here).",
        curve[["wind_speed_m_s", "region", "rotor_speed_rpm", "pitch_deg"]]))


def _phase6_figures(rep: Report, df: pd.DataFrame, meas: pd.DataFrame,
                    cc_power: np.ndarray) -> None:
    """Power and torque against wind speed (measured, each stall-delay model, CCBlade) and the
    relative power error of each model."""
    omega = meas["rpm"].to_numpy() * RPM_TO_RAD_S
    labels = {"none": "BEM, 2-D polars (none)", "snel": "Snel et al. 1994",
              "du-selig": "Du & Selig 1998", "chaviaropoulos-hansen": "Chaviaropoulos & Hansen 2000"}
    source = {"measured_power_W": "rotor_power_W", "measured_torque_Nm": "lss_torque_Nm"}
    for col, mcol, label, unit, scale, cc_vals in (
            ("power_W", "measured_power_W", "power", "kW", 1e-3, cc_power),
            ("torque_Nm", "measured_torque_Nm", "torque", "kN m", 1e-3, cc_power / omega)):
        fig, ax = new_figure(f"NREL Phase VI, sequence S: {label}", "wind speed (m/s)",
                             f"{label} ({unit})")
        ax.plot(meas.wind_speed_m_s, meas[source[mcol]] * scale, "ko",
                label="measured (sequence S)")
        for model in MODELS:
            g = df[df.model == model]
            ax.plot(g.wind_speed_m_s, g[col] * scale, "-", label=labels[model])
        ax.plot(meas.wind_speed_m_s, cc_vals * scale, "x", color="grey", ms=5,
                label="CCBlade (none)")
        finish_figure(fig, ax)
        data = df.pivot(index="wind_speed_m_s", columns="model", values=col)[list(MODELS)]
        data.columns = [f"{col}_{c}" for c in data.columns]
        data = data.reset_index()
        data[mcol] = meas[source[mcol]].to_numpy()
        data[f"{col}_ccblade"] = cc_vals
        rep.figures.append(ReportFigure(f"{label}_wind", fig, f"Phase VI {label} against wind "
                                        "speed: measured, bem_sheet with each stall-delay "
                                        "model, and CCBlade (2-D polars).", data))
    fig, ax = new_figure("NREL Phase VI: power error against wind speed", "wind speed (m/s)",
                         "(model - measured) / measured (%)")
    for model in MODELS:
        g = df[df.model == model]
        ax.plot(g.wind_speed_m_s, 100 * g.power_error, "-o", ms=3, label=labels[model])
    ax.axhline(0.0, color="k", lw=0.8)
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("power_error_wind", fig, "Relative power error of each "
                                    "model against the measured power.",
                                    df[["model", "wind_speed_m_s", "power_error"]]))


def _phase6_tables(rep: Report, df: pd.DataFrame, meas: pd.DataFrame,
                   cc_power: np.ndarray) -> tuple[pd.DataFrame, pd.DataFrame, np.ndarray]:
    """The rms errors per band, CCBlade's agreement, the polar study and the yaw table; returns
    (rms per band, polar study, bem_sheet / CCBlade - 1 per measured point)."""
    rms = band_rms(df)
    none_p = df[df.model == "none"].power_W.to_numpy()
    cc_rel = none_p / cc_power - 1.0
    cc_row = {"model": "CCBlade (none)"}
    err_cc = cc_power / meas.rotor_power_W.to_numpy() - 1.0
    v = meas.wind_speed_m_s.to_numpy()
    for lo, hi in BANDS:
        sel = (v >= lo) & (v <= hi)
        cc_row[f"rms_{lo:g}_{hi:g}_m_s"] = float(np.sqrt(np.mean(err_cc[sel] ** 2)))
    rep.tables.append(ReportTable(
        "rms_error_per_band", pd.concat([rms, pd.DataFrame([cc_row])], ignore_index=True),
        "rms of (model - measured) / measured power per wind-speed band (inclusive)."))
    rep.tables.append(ReportTable(
        "torque_rms_error_per_band", band_rms(df, "torque_error"),
        "rms of (model - measured) / measured low-speed-shaft torque per wind-speed band "
        "(the measured torque is gravity-corrected; power = torque x Omega)."))
    rep.tables.append(ReportTable(
        "ccblade_agreement", pd.DataFrame({"wind_speed_m_s": v, "bem_sheet_none_W": none_p,
                                           "ccblade_W": cc_power, "relative": cc_rel}),
        "bem_sheet (stall delay none) against CCBlade at each measured point. At ten of "
        "them one element's residual has three roots close together (the S809 table's lift "
        "plateau); the case's root_choice = \"ning\" takes the one CCBlade's brentq reaches "
        "(docs/theory.md section 9.8)."))
    study = polar_study()
    rep.tables.append(ReportTable(
        "polar_study", study, "rms of (model - measured) / measured power per band with each "
        "bundled S809 table at the S809 stations (blended with the root cylinder at the three "
        "transition stations) and each stall-delay model at its published constants "
        "(docs/theory.md section 9.5): the polar is the case's choice, the constants are "
        "not. S809_OSU_Re1M_measured stops at 26.1 deg and is run with post_stall = "
        "\"viterna\"."))
    yaw = yaw_ratios()
    rep.tables.append(ReportTable(
        "yaw_power_ratio", yaw, "P(yaw)/P(0) at 72 rpm, 8 azimuth sectors: the plain BEM "
        "(CCBlade's formulation), with the Pitt-Peters skewed-wake correction (docs/theory.md "
        "eq. 9.11), with Glauert's momentum of a yawed rotor (eq. 9.13), and both; cos^3(yaw) "
        "for scale. No yawed measurement is bundled (the measured data are sequence S, at "
        "0 deg yaw, only), so the models are not compared with one."))
    return rms, study, cc_rel


def _phase6_findings(rep: Report, rms: pd.DataFrame, study: pd.DataFrame,
                     cc_rel: np.ndarray) -> None:
    """The findings on CCBlade's agreement, the stall-delay models and issue 24's bounds."""
    by = {r["model"]: r for r in rms.to_dict("records")}
    best = min(MODELS[1:], key=lambda mdl: by[mdl]["rms_9_15_m_s"])
    rep.findings.append(Finding(
        "bem_sheet with stall delay none reproduces CCBlade to 1e-6 at every measured point",
        bool(np.all(np.abs(cc_rel) < 1e-6)),
        f"largest |dP|/P {bounded(float(np.max(np.abs(cc_rel))), 1e-11)}; "
        f"{int(np.sum(np.abs(cc_rel) < 1e-6))} points within 1e-6"))
    rep.findings.append(Finding(
        "Attached flow: stall delay none within 6 % rms of the measured power over 5-8 m/s",
        by["none"]["rms_5_8_m_s"] < 0.06, f"{100 * by['none']['rms_5_8_m_s']:.1f} %"))
    ratio = by[best]["rms_9_15_m_s"] / by["none"]["rms_9_15_m_s"]
    rep.findings.append(Finding(
        "The best stall-delay model at its published constants cuts the rms power error over "
        "9-15 m/s by at least a third against none (issue 24 asked for half, 11 % or better: "
        "not reached)", ratio <= 2.0 / 3.0,
        f"best {best}: {100 * by[best]['rms_9_15_m_s']:.1f} % against none "
        f"{100 * by['none']['rms_9_15_m_s']:.1f} % (ratio {ratio:.2f}; halving needs 0.50)"))
    rep.findings.append(Finding(
        "The best model keeps 5-8 m/s within 6 %", by[best]["rms_5_8_m_s"] < 0.06,
        f"{best}: {100 * by[best]['rms_5_8_m_s']:.1f} %"))
    rep.findings.append(Finding(
        "16-25 m/s (deep stall, where no model is expected to be good): the best 9-15 m/s "
        "model also has a smaller rms error than none", by[best]["rms_16_25_m_s"]
        < by["none"]["rms_16_25_m_s"],
        ", ".join(f"{mdl} {100 * by[mdl]['rms_16_25_m_s']:.1f} %" for mdl in MODELS)))
    rep.findings.append(Finding(
        "Issue 24's target, 11 % rms or better over 9-15 m/s at the published constants with "
        "the case's OSU polar, is not reached by any model (every model over-predicts from "
        "10 m/s: docs/theory.md section 9.5)", all(by[mdl]["rms_9_15_m_s"] > 0.11
                                                   for mdl in MODELS),
        ", ".join(f"{mdl} {100 * by[mdl]['rms_9_15_m_s']:.1f} %" for mdl in MODELS)))
    both = study[(study.rms_9_15_m_s <= 0.11) & (study.rms_5_8_m_s <= 0.06)
                 & (study.model != "none")]
    near = study[study.model != "none"].sort_values("rms_9_15_m_s").iloc[0]
    rep.findings.append(Finding(
        "No bundled S809 table meets both of issue 24's bounds (9-15 m/s at 11 % or better and "
        "5-8 m/s within 6 %) with any stall-delay model at its published constants",
        both.empty, f"lowest 9-15 m/s: {near.model} with {near.polar} "
        f"{100 * near.rms_9_15_m_s:.1f} %, whose 5-8 m/s is {100 * near.rms_5_8_m_s:.1f} %"))


def build_measured_hawt() -> Report:
    """The ``measured-hawt`` report (registered in :mod:`bem_sheet.report.registry`)."""

    rep = Report(
        "measured-hawt", "NREL Phase VI: power and torque against the measured sequence S",
        "The NREL Phase VI rotor (NASA Ames, Hand et al. 2001, NREL/TP-500-29955; the bundled "
        "case nrel_phase6: 2 blades, tip 5.029 m, S809 OSU Re 1e6 polars, 3 deg tip pitch) "
        "at the 21 measured wind speeds of sequence S (upwind, 0 deg yaw), each at its own "
        "rotor speed and air density, by bem_sheet with each stall-delay model of "
        "docs/theory.md section 9 and with none, against the measured low-speed-shaft power "
        "and torque. CCBlade (wisdem, the same blade and polars with linear lookup; "
        "benchmarks/bench_phase6.py, recorded in templates/data/ccblade_phase6.json) is the "
        "independent BEM for reference. Then the NREL 5-MW and IEA 15-MW power curves under "
        "their cases' controllers (bem_sheet's power_curve, rigid rotors in uniform inflow) "
        "beside their published curves (NREL/turbine-models; templates/data/README.md). No "
        "yawed Phase VI measurement is bundled and none with provenance was found: the yaw "
        "table gives the model's numbers only, and the comparison waits for data.")
    df = measured_comparison()
    meas = load_measured()
    cc_power = np.asarray(load_ccblade()["power_W"])
    _phase6_figures(rep, df, meas, cc_power)
    rms, study, cc_rel = _phase6_tables(rep, df, meas, cc_power)
    _phase6_findings(rep, rms, study, cc_rel)
    _published_section(rep)
    return rep


def _published_section(rep: Report) -> None:
    """The NREL 5-MW and IEA 15-MW power curves beside their published curves."""
    rows = []
    for name, title, thrust_col, note in (
            ("nrel5mw", "NREL 5-MW", "thrust_N", "The nrel5mw case: precone 2.5 deg, tilt "
             "5 deg (4 azimuth sectors), 94.4 % drivetrain efficiency."),
            ("iea15mw", "IEA 15-MW", "ct", "The iea15mw case (the published OpenFAST deck). "
             "Ct, not thrust: the published thrust column exceeds Ct x 1/2 rho pi R^2 V^2 "
             "(rho 1.225, R 120 m) by 340-390 kN at every wind speed, while Ct, Cp and power "
             "agree with each other, so the thrust column carries another force.")):
        curve, at, summ = published_comparison(name)
        _published_figures(rep, name, title, thrust_col, curve, at, note)
        rows.append(summ)
    table = pd.DataFrame(rows)
    rep.tables.append(ReportTable(
        "published_power_curves", table, "bem_sheet's power curves under the cases' "
        "controllers against the published ones (NREL/turbine-models), at the published wind "
        "speeds: rated wind speeds, rms and largest relative differences of electrical power, "
        "Cp and Ct below rated and of Ct above rated, the smallest aerodynamic power of the "
        "curve and the number of negative-power points without a note."))
    by = {r["case"]: r for r in rows}
    n5, i15 = by["nrel5mw"], by["iea15mw"]
    rep.findings.append(Finding(
        "NREL 5-MW: rated wind speed within 0.3 m/s of the published curve's, electrical "
        "power below rated within 3 % rms of it",
        abs(n5["rated_wind_speed_m_s_bem_sheet"] - n5["rated_wind_speed_m_s_published"]) < 0.3
        and n5["rms_power_below_rated"] < 0.03,
        f"rated {n5['rated_wind_speed_m_s_bem_sheet']:.2f} against "
        f"{n5['rated_wind_speed_m_s_published']:.2f} m/s; power rms "
        f"{100 * n5['rms_power_below_rated']:.1f} % (largest "
        f"{100 * n5['max_abs_power_below_rated']:.1f} %); Ct above rated rms "
        f"{100 * n5['rms_ct_above_rated']:.1f} %"))
    rep.findings.append(Finding(
        "IEA 15-MW: positive aerodynamic power from cut-in, no negative point unflagged",
        i15["min_power_W"] > 0 and i15["unflagged_negative_power"] == 0,
        f"smallest power {i15['min_power_W'] / 1e3:.1f} kW"))
    rep.findings.append(Finding(
        "IEA 15-MW: rated wind speed within 0.3 m/s of the published curve's, electrical "
        "power within 4 % of it at every published wind speed from 4 m/s to rated (at 3 and "
        "3.5 m/s, below)",
        abs(i15["rated_wind_speed_m_s_bem_sheet"] - i15["rated_wind_speed_m_s_published"])
        < 0.3 and i15["max_abs_power_4_m_s_to_rated"] < 0.04,
        f"rated {i15['rated_wind_speed_m_s_bem_sheet']:.2f} against "
        f"{i15['rated_wind_speed_m_s_published']:.2f} m/s; 4 m/s to rated largest "
        f"{100 * i15['max_abs_power_4_m_s_to_rated']:.1f} %; at 3 / 3.5 m/s "
        f"{100 * i15['power_rel_3_m_s']:+.0f} / {100 * i15['power_rel_3.5_m_s']:+.0f} %; "
        f"Ct below / above rated rms "
        f"{100 * i15['rms_ct_below_rated']:.1f} / {100 * i15['rms_ct_above_rated']:.1f} %"))
