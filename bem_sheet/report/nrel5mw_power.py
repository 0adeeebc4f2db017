"""Report ``nrel5mw-power``: the NREL 5-MW power curve under its controller against the
published curve, and the AEP of both."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..api import power_curve
from ..hawt.energy import aep
from ..inputs.case import load_case
from ..inputs.reference_data import published_power_curve
from .document import Finding, Report, ReportFigure, ReportTable, bounded, finish_figure, new_figure


def build_nrel5mw_power() -> Report:
    """The ``nrel5mw-power`` report: the power curve under the controller, and AEP."""
    rep = Report("nrel5mw-power", "NREL 5-MW: power curve under its controller, and AEP",
                 "The NREL 5-MW rotor under the controller of its definition report (Jonkman et "
                 "al. 2009: 5 MW electrical, drivetrain efficiency 94.4 %, 6.9-12.1 rpm, optimal "
                 "TSR 7.55, cut-in 3 / cut-out 25 m/s), by bem_sheet's power_curve, against the "
                 "published power curve (NREL/turbine-models). The published curve comes from an "
                 "aeroelastic model with precone 2.5 deg, shaft tilt 5 deg, tower shadow and "
                 "blade deflection; bem_sheet models the precone and tilt (4 azimuth sectors, "
                 "the nrel5mw case) but not tower shadow or deflection (a rigid rotor in uniform "
                 "inflow).")
    case = load_case("nrel5mw")
    V = np.round(np.arange(0.0, 26.001, 0.25), 10)
    curve = power_curve(case, V)
    pub = published_power_curve("nrel5mw")
    ctrl = case.control
    rated = curve.attrs["rated_wind_speed_m_s"]
    # the published curve's rated wind speed: where its power first reaches 5 MW
    pub_rated = float(pub.wind_speed_m_s[pub.electrical_power_W >= ctrl.rated_power_W * 0.999]
                      .min())
    for col, label, unit, scale in (("electrical_power_W", "electrical power", "MW", 1e-6),
                                    ("cp", "Cp", "-", 1.0), ("thrust_N", "thrust", "kN", 1e-3)):
        fig, ax = new_figure(f"NREL 5-MW: {label} against wind speed", "wind speed (m/s)",
                             f"{label} ({unit})")
        ax.plot(curve.wind_speed_m_s, curve[col] * scale, label="bem_sheet (power_curve)")
        ax.plot(pub.wind_speed_m_s, pub[col] * scale, "o", ms=3, label="published")
        finish_figure(fig, ax)
        data = curve[["wind_speed_m_s", "region", col]].merge(
            pub[["wind_speed_m_s", col]].rename(columns={col: f"published_{col}"}),
            on="wind_speed_m_s", how="left")
        rep.figures.append(ReportFigure(f"{col}_wind", fig, f"{label.capitalize()} of the NREL "
                                        "5-MW rotor against wind speed: bem_sheet under the "
                                        "controller, and the published curve.", data))
    fig, ax = new_figure("NREL 5-MW: pitch and rotor speed against wind speed",
                         "wind speed (m/s)", "pitch (deg), rotor speed (rpm)")
    run = curve[~curve.parked]
    ax.plot(run.wind_speed_m_s, run.pitch_deg, label="pitch (deg)")
    ax.plot(run.wind_speed_m_s, run.rotor_speed_rpm, label="rotor speed (rpm)")
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("pitch_rpm_wind", fig, "The controller's schedule: rotor "
                                    "speed (regions 1.5, 2, 2.5) and pitch (region 3).",
                                    run[["wind_speed_m_s", "region", "rotor_speed_rpm",
                                         "pitch_deg"]]))
    # deviations at the published wind speeds
    common = pub[(pub.wind_speed_m_s >= ctrl.cut_in_wind_m_s)
                 & (pub.wind_speed_m_s <= ctrl.cut_out_wind_m_s)]
    ours = np.interp(common.wind_speed_m_s, curve.wind_speed_m_s, curve.electrical_power_W)
    dev = pd.DataFrame({"wind_speed_m_s": common.wind_speed_m_s,
                        "published_W": common.electrical_power_W, "bem_sheet_W": ours,
                        "difference_W": ours - common.electrical_power_W.to_numpy()})
    dev["relative"] = dev.difference_W / dev.published_W
    worst = dev.reindex(dev.difference_W.abs().sort_values(ascending=False).index).head(5)
    rep.tables.append(ReportTable("largest_deviations", worst.reset_index(drop=True),
                                  "The five wind speeds where bem_sheet's electrical power "
                                  "differs most from the published curve."))
    rows = []
    pub_curve = pub.assign(parked=False)
    for mean in (6.0, 7.5, 8.5, 10.0):
        ours_e = aep(curve, mean_wind_m_s=mean)
        pub_e = aep(pub_curve, mean_wind_m_s=mean, rated_power_W=ctrl.rated_power_W)
        rows.append({"mean_wind_m_s": mean, "aep_MWh_bem_sheet": ours_e.aep_MWh,
                     "aep_MWh_published": pub_e.aep_MWh,
                     "relative_difference": ours_e.aep_MWh / pub_e.aep_MWh - 1,
                     "capacity_factor_bem_sheet": ours_e.capacity_factor,
                     "capacity_factor_published": pub_e.capacity_factor})
    table = pd.DataFrame(rows)
    rep.tables.append(ReportTable("aep", table, "AEP (IEC 61400-12-1 bins, Rayleigh, 100 % "
                                  "availability) of both curves at four mean wind speeds."))
    rep.tables.append(ReportTable("rated", pd.DataFrame([{
        "rated_wind_speed_m_s_bem_sheet": rated, "rated_wind_speed_m_s_published": pub_rated,
        "optimal_tsr": curve.attrs["optimal_tsr"]}]), "Rated wind speed: bem_sheet's found by "
        "the solver; the published curve's where its power first reaches 5 MW."))
    r3 = curve[curve.region == 3.0]
    rep.findings.append(Finding("Region 3 holds rated electrical power (to 1e-6)",
                                bool(np.allclose(r3.electrical_power_W, ctrl.rated_power_W,
                                                 rtol=1e-6)),
                                f"{len(r3)} wind speeds, largest relative error "
                                + bounded(float(np.abs(r3.electrical_power_W
                                                       / ctrl.rated_power_W - 1).max()))))
    rep.findings.append(Finding("Pitch rises with wind speed in region 3",
                                bool((np.diff(r3.pitch_deg) > 0).all()),
                                f"{r3.pitch_deg.min():.2f} to {r3.pitch_deg.max():.2f} deg"))
    return rep
