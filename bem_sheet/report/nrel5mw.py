"""Report ``nrel5mw``: the NREL 5-MW rotor's Cp and Ct against the two published tables."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..api import solve, sweep
from ..inputs.case import load_case
from ..inputs.reference_data import nrel5mw_published_cp_ct
from .document import Finding, Report, ReportFigure, ReportTable, betz_line, finish_figure, new_figure


def build_nrel5mw() -> Report:
    """The ``nrel5mw`` report: Cp and Ct against the two published tables, and the induction."""
    rep = Report("nrel5mw", "NREL 5-MW: Cp and Ct against published tables",
                 "The NREL 5-MW reference rotor (17 AeroDyn stations, hub 1.5 m, tip 63 m, "
                 "tangential induction, Prandtl tip and hub loss, Buhl, trapezoid integration, no "
                 "precone, tilt or shear: the bundled case nrel5mw_flat) at pitch 0 against the "
                 "two published tables, shown as the band between them; the real rotor "
                 "(nrel5mw: precone 2.5 deg, tilt 5 deg, 4 azimuth sectors) for comparison.")
    case = load_case("nrel5mw_flat")
    real = load_case("nrel5mw")
    pub = nrel5mw_published_cp_ct()
    tsr = np.round(np.arange(3.0, 14.001, 0.1), 10)
    df = sweep(case, tsr=tsr)
    df_real = sweep(real, tsr=tsr)
    grid = np.arange(4.0, 12.001, 0.5)
    for col, label in (("cp", "CP"), ("ct", "CT")):
        curves = np.array([np.interp(tsr, t.tsr, t[col]) for _, t in pub])
        lo, hi = curves.min(axis=0), curves.max(axis=0)
        data = pd.DataFrame({"tsr": tsr, col: df[col], f"published_{col}_low": lo,
                             f"published_{col}_high": hi, f"{col}_precone_tilt": df_real[col]})
        fig, ax = new_figure(f"NREL 5-MW: {label} against tip speed ratio, pitch 0",
                             "tip speed ratio (-)", f"{label} (-)")
        ax.fill_between(tsr, lo, hi, color="tab:orange", alpha=0.3,
                        label="published band (two tables)")
        ax.plot(tsr, df[col], color="tab:blue", label="bem_sheet, flat rotor")
        ax.plot(tsr, df_real[col], color="tab:green", ls="--",
                label="bem_sheet, precone 2.5 deg, tilt 5 deg")
        if col == "cp":
            betz_line(ax)
        finish_figure(fig, ax)
        rep.figures.append(ReportFigure(f"{col}_tsr", fig, (
            f"{label} of the NREL 5-MW rotor at pitch 0 from bem_sheet's solver against the band "
            f"between the two published tables ({pub[0][0]}; {pub[1][0]}); dashed: the same "
            f"rotor with its precone and tilt (Cp normalised by the swept area, R cos 2.5 deg)."),
            data))
        g_ours = np.interp(grid, tsr, df[col])
        g_lo, g_hi = np.interp(grid, tsr, lo), np.interp(grid, tsr, hi)
        outside = np.maximum(g_lo - g_ours, g_ours - g_hi).clip(min=0)
        rep.findings.append(Finding(
            f"{label} lies in (or within 0.012 of) the published band for TSR 4-12",
            bool(outside.max() < 0.012),
            f"largest distance outside the band {outside.max():.4f} at TSR "
            f"{grid[outside.argmax()]:.1f}"))
    best = df.loc[df.cp.idxmax()]
    rep.findings.append(Finding("Cp max about 0.47-0.49 near TSR 7.5-8 (published)",
                                bool(0.465 <= best.cp <= 0.49 and 7.0 <= best.tsr <= 8.5),
                                f"Cp max {best.cp:.4f} at TSR {best.tsr:.2f}"))
    res = solve(case, omega_rad_s=7.5 * case.operating.wind_speed_m_s / case.rotor.tip_radius_m)
    t2 = res.table2
    fig, ax = new_figure("NREL 5-MW at TSR 7.5: induction along the blade", "radius r (m)",
                         "induction factor (-)")
    ax.plot(t2.r_m, t2.a, marker="o", ms=3, label="axial a")
    ax.plot(t2.r_m, t2.a_prime, marker="s", ms=3, label="tangential a'")
    ax.plot(t2.r_m, t2.F, ls="--", label="Prandtl F = F_tip F_hub")
    ax.axhline(1 / 3, color="k", ls=":", lw=1, label="a = 1/3 (Betz)")
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("spanwise_induction_tsr7p5", fig,
                                    "Axial and tangential induction and the Prandtl loss factor "
                                    "at the 17 stations at TSR 7.5, pitch 0.",
                                    t2[["section", "r_m", "a", "a_prime", "F", "alpha_deg"]]))
    rep.tables.append(ReportTable("peak", pd.DataFrame([{"tsr": best.tsr, "cp": best.cp,
                                                         "ct": best.ct}]),
                                  "bem_sheet's maximum CP on the 0.1 TSR grid."))
    return rep
