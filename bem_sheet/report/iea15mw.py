"""Report ``iea15mw``: the IEA 15-MW rotor from its published deck and its windIO file, with and
without its geometry, against CCBlade, and its power curve."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..api import power_curve, sweep
from ..inputs.case import case_from_windio, load_case
from ..inputs.reference_data import ccblade_geometry
from ..resources import templates_dir
from .document import (
    Finding,
    Report,
    ReportFigure,
    ReportTable,
    betz_line,
    bounded,
    finish_figure,
    new_figure,
)


def build_iea15mw() -> Report:
    """The ``iea15mw`` report: the deck and the windIO file, flat and with geometry, against CCBlade."""
    rep = Report("iea15mw", "IEA 15-MW: the published deck and windIO file, rotor geometry, "
                 "CCBlade",
                 "The IEA 15-MW reference rotor (Gaertner et al. 2020) read from its published "
                 "OpenFAST deck (bundled case iea15mw: precone 4 deg, shaft tilt 6 deg with 4 "
                 "azimuth sectors, the blade's prebend and presweep, the 48 stations inside its "
                 "50 AeroDyn nodes and their polars) and from its windIO file (iea15mw_windio: "
                 "polars blended by relative thickness), flat and with its geometry, at pitch 0 "
                 "and 8 m/s; CCBlade's numbers (wisdem, recorded by benchmarks/bench_geometry.py "
                 "with the same blade and linear polar lookup) as points; and the power curve "
                 "under the controller of the definition report.")
    deck = load_case("iea15mw")
    flat = load_case("iea15mw_flat")
    wio = load_case("iea15mw_windio")
    tsr = np.round(np.arange(3.0, 12.001, 0.1), 10)
    runs = {"deck, with geometry": deck, "deck, flat": flat, "windIO, with geometry": wio}
    sweeps = {label: sweep(c, tsr=tsr) for label, c in runs.items()}
    ref = ccblade_geometry()
    cc_tsr = np.asarray(ref["tsr"])
    for col, label in (("cp", "CP"), ("ct", "CT")):
        fig, ax = new_figure(f"IEA 15-MW: {label} against tip speed ratio, pitch 0",
                             "tip speed ratio (-)", f"{label} (-)")
        data = pd.DataFrame({"tsr": tsr})
        for name, df in sweeps.items():
            ax.plot(tsr, df[col], label=f"bem_sheet, {name}")
            data[f"{col} {name}"] = df[col].to_numpy()
        for key, style, name in (("iea15mw", "o", "CCBlade, deck with geometry"),
                                 ("iea15mw_flat", "s", "CCBlade, deck flat")):
            ax.plot(cc_tsr, ref["cases"][key][col], style, ms=4, mfc="none", label=name)
        if col == "cp":
            betz_line(ax)
        finish_figure(fig, ax)
        rep.figures.append(ReportFigure(f"{col}_tsr", fig, (
            f"{label} of the IEA 15-MW rotor against tip speed ratio (8 m/s, pitch 0): the deck "
            "with and without its geometry, the windIO file with it, and CCBlade at the same "
            "settings (points). Cp and Ct are normalised with the swept radius R cos(precone)."),
            data))
    worst = {}
    for key, c in (("iea15mw", deck), ("iea15mw_flat", flat)):
        ours = sweep(c, tsr=cc_tsr)
        worst[key] = max(float(np.max(np.abs(ours.power_W / np.asarray(ref["cases"][key]
                                                                        ["power_W"]) - 1))),
                         float(np.max(np.abs(ours.thrust_N / np.asarray(ref["cases"][key]
                                                                         ["thrust_N"]) - 1))))
        rep.findings.append(Finding(
            f"Power and thrust equal CCBlade's to 1e-6 over TSR 3-12 ({key})",
            worst[key] < 1e-6, "worst relative difference "
            + bounded(worst[key], 1e-11)))  # two codes, two root finders: noise to ~1e-12
    at9 = {label: float(np.interp(9.0, tsr, df.cp)) for label, df in sweeps.items()}
    wio_flat = float(sweep(case_from_windio(templates_dir() / "iea15mw" / "windio"
                                            / "IEA-15-240-RWT.yaml").flattened(),
                           tsr=[9.0]).cp.iloc[0])
    gap = at9["windIO, with geometry"] - at9["deck, with geometry"]
    gap_flat = wio_flat - at9["deck, flat"]
    rep.findings.append(Finding(
        "The windIO file gives the deck's Cp at TSR 9 to within 0.005",
        abs(gap) < 0.005,
        f"windIO {at9['windIO, with geometry']:.4f}, deck {at9['deck, with geometry']:.4f} "
        f"({gap:+.4f}); flat rotors {gap_flat:+.4f} (the polar rule and the stations), the rest "
        "the deck's BlSwpAC presweep, which windIO's reference axis (y = 0) does not have"))
    table = pd.DataFrame([{"rotor": label, "cp_tsr9": v} for label, v in at9.items()]
                         + [{"rotor": "windIO, flat", "cp_tsr9": wio_flat}])
    rep.tables.append(ReportTable("cp_at_tsr9", table, "Cp at TSR 9, pitch 0, 8 m/s."))
    V = np.round(np.arange(3.0, 25.001, 0.5), 10)
    curve = power_curve(deck, V)
    fig, ax = new_figure("IEA 15-MW: electrical power against wind speed", "wind speed (m/s)",
                         "electrical power (MW)")
    ax.plot(curve.wind_speed_m_s, curve.electrical_power_W * 1e-6, label="bem_sheet "
            "(power_curve, deck with geometry)")
    ax.axhline(15.0, color="k", ls=":", lw=1, label="rated 15 MW")
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("electrical_power_W_wind", fig, (
        "Electrical power of the IEA 15-MW under its controller (5.0-7.56 rpm, TSR 9, generator "
        "efficiency 96.55 %, 15 MW rated), by bem_sheet's power_curve."),
        curve[["wind_speed_m_s", "region", "rotor_speed_rpm", "pitch_deg",
               "electrical_power_W", "cp", "thrust_N"]]))
    rated = curve.attrs["rated_wind_speed_m_s"]
    rep.findings.append(Finding(
        "Rated wind speed near the definition report's 10.59 m/s (within 0.5 m/s)",
        abs(rated - 10.59) < 0.5, f"rated wind speed {rated:.2f} m/s"))
    return rep
