"""Report ``vawt-measured``: Beans' closed form and the double-multiple streamtube model
against the Sandia 5-m measurements."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from ..inputs.reference_data import sandia5m_measured
from ..inputs.vawt_case import load_dmst_case, load_vawt_case
from ..vawt.beans import DarrieusRotor
from ..vawt.dmst import dmst
from .document import Finding, Report, ReportFigure, ReportTable, finish_figure, new_figure

#: The blade chord of the Sandia 5-m (m): 6 in, constant (Sheldahl, Klimas & Feltz 1980,
#: SAND80-0179, as Murray & Barone 2011, AIAA 2011-147, section III.D describe the test;
#: CACTUS's geometry of the rotor, c/R = 0.060957 at R = 2.5 m). The case sandia_5m uses it.
SANDIA_CHORD_M = 0.1524
#: The chord ratio with which Beans (1987) Fig. 4 models the same rotor (0.1875 m at 2.5 m).
BEANS_FIG4_CHORD_RATIO = 0.075


def build_vawt_measured() -> Report:
    """The ``vawt-measured`` report: Beans and DMST against the Sandia 5-m."""
    rot = load_vawt_case("sandia_5m")
    rep = Report("vawt-measured", "Beans' model and the streamtube model against the Sandia "
                 "5-m measurements",
                 "Sandia 5-m Darrieus: 3 extruded NACA 0015 blades of constant 0.1524 m (6 in) "
                 "chord, height-to-radius ratio 2.04, 150 rpm (Sheldahl, Klimas & Feltz 1980, "
                 "SAND80-0179, as described by Murray & Barone 2011, AIAA 2011-147, section "
                 "III.D), with R = 2.5 m (c/r = 0.061) and h/r = 1.02 as in CACTUS's geometry "
                 "of the rotor (c/R = 0.060957); Murray & Barone give its diameter as 15 ft "
                 "(4.57 m). The troposkien is modelled as phi_m = 56 deg. Measured Cp: "
                 "templates/data/sandia5m_3blade_cp_vs_tsr.txt (digitized, 150 rpm), an "
                 "aerodynamic rotor Cp (the published values are corrected for drivetrain "
                 "losses). Beans' closed form, airfoil constants "
                 f"{rot.airfoil.source}: SL = {rot.airfoil.lift_slope_per_rad:.4f} /rad, CD = "
                 f"{rot.airfoil.drag_coefficient:.4f}. The double-multiple streamtube model "
                 "(R = 2.5 m, H = 5.1 m, 150 rpm, every Reynolds block of the table) is shown "
                 "beside it, static and with Gormont-Berg dynamic stall. Both models use the "
                 "rotor's chord, 0.1524 m, which the test report and CACTUS's geometry give; "
                 "Beans (1987) Fig. 4 used c/r = 0.075 (0.1875 m), and his closed form at that "
                 "chord is drawn for comparison with his paper.")
    meas = sandia5m_measured()
    curve = rot.curve()
    x_m, cp_max = rot.max_point()
    x0 = rot.cut_in()
    fig, ax = new_figure("Sandia 5-m: Beans' model against measured Cp", "tip speed ratio x (-)",
                         "Cp (-)")
    ax.axvspan(x_m, x0, color="tab:green", alpha=0.12, label="model valid (x_m to x_0)")
    ax.plot(curve.x, curve.cp, color="tab:blue", label="Beans model (eq. 53), c = 0.1524 m")
    ax.plot(meas.tsr, meas.cp, "ko", ms=4, label="Sandia measured")
    ax.axhline(0, color="k", lw=0.5)
    finish_figure(fig, ax)
    data = pd.concat([curve[["x", "cp", "valid"]].assign(source="model"),
                      pd.DataFrame({"x": meas.tsr, "cp": meas.cp, "valid": np.nan,
                                    "source": "measured"})], ignore_index=True)
    rep.figures.append(ReportFigure("sandia5m_cp", fig, (
        "Average power coefficient from Beans' closed form (c/r = 0.061) against the Sandia "
        "measurements; the shaded band is the model's region of validity, from maximum Cp to "
        "cut-in."), data))
    inside = meas[(meas.tsr >= x_m) & (meas.tsr <= x0)]
    model_at = rot.cp(inside.tsr.to_numpy())
    diff = model_at - inside.cp.to_numpy()
    table = pd.DataFrame({"tsr": inside.tsr, "cp_measured": inside.cp, "cp_model": model_at,
                          "difference": diff})
    rep.tables.append(ReportTable("inside_validity", table,
                                  "Measured points inside the model's region of validity and the "
                                  "model there."))
    rms = float(np.sqrt(np.mean(diff ** 2))) if len(diff) else float("nan")
    stats = pd.DataFrame([{
        "points_in_validity": len(diff), "x_m": x_m, "x_0": x0,
        "mean_model_minus_measured": float(diff.mean()) if len(diff) else float("nan"),
        "rms_difference": rms, "max_abs_difference": float(np.abs(diff).max()) if len(diff)
        else float("nan"), "measured_cp_max": float(meas.cp.max()),
        "measured_x_at_cp_max": float(meas.tsr[meas.cp.idxmax()]), "model_cp_max": cp_max}])
    rep.tables.append(ReportTable("agreement", stats, (
        "How far the model is from the measurements inside its region of validity (Beans calls "
        "the agreement of his Fig. 4, at c/r = 0.075, 'fairly well'). The model's peak, at its x_m, lies "
        "where the real airfoil is near stall; it over-predicts the measured peak.")))
    _dmst_against_measured(rep, rot, meas)
    return rep


def _dmst_against_measured(rep: Report, beans: DarrieusRotor, meas: pd.DataFrame) -> None:
    base = load_dmst_case("sandia_5m")
    chord = base.chord_m
    fig4 = beans.with_values(chord_ratio=BEANS_FIG4_CHORD_RATIO)
    fig4_chord = BEANS_FIG4_CHORD_RATIO * base.radius_m
    x = np.round(np.arange(1.0, 9.001, 0.1), 10)
    fig, ax = new_figure("Sandia 5-m: Beans, DMST (static and Gormont-Berg) and measured Cp",
                         "tip speed ratio x (-)", "Cp (-)")
    ax.plot(x, beans.cp(x), color="tab:blue", label=f"Beans (eq. 53), c = {chord:g} m")
    ax.plot(x, fig4.cp(x), color="tab:gray", lw=1, ls="--",
            label=f"Beans, c/r = {BEANS_FIG4_CHORD_RATIO:g} (his Fig. 4)")
    frames = [pd.DataFrame({"model": "Beans", "chord_m": chord, "x": x, "cp": beans.cp(x)}),
              pd.DataFrame({"model": "Beans, c/r = 0.075 (Beans 1987 Fig. 4)",
                            "chord_m": fig4_chord, "x": x, "cp": fig4.cp(x)})]
    rows = [_model_stats("Beans", chord, beans.cp, meas),
            _model_stats("Beans, c/r = 0.075 (Beans 1987 Fig. 4)", fig4_chord, fig4.cp, meas)]
    styles = {"none": ("tab:orange", "--"), "gormont-berg": ("tab:red", "-")}
    for ds in ("none", "gormont-berg"):
        rot = base.with_values(dynamic_stall=ds)
        cv = dmst(rot, x).curve
        label = f"DMST {'static' if ds == 'none' else 'Gormont-Berg'}, c = {chord:g} m"
        color, ls = styles[ds]
        ax.plot(x, cv.cp, color=color, ls=ls, label=label)
        frames.append(pd.DataFrame({"model": label, "chord_m": chord, "x": x, "cp": cv.cp,
                                    "converged": cv.converged}))
        rows.append(_model_stats(label, chord,
                                 lambda xs, r=rot: dmst(r, xs).curve.cp.to_numpy(), meas))
    ax.plot(meas.tsr, meas.cp, "ko", ms=4, label="Sandia measured")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_ylim(-0.2, 0.6)
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("sandia5m_models", fig, (
        "Beans' closed form and the double-multiple streamtube model (10 slices x 36 discs, "
        "Glauert's high-thrust relation, the Sheldahl & Klimas NACA 0015 blocks in alpha and "
        "log Re) static and with Gormont-Berg dynamic stall, at the rotor's chord of 0.1524 m, "
        "against the measurements; dashed grey, Beans' closed form at the c/r = 0.075 of his "
        "Fig. 4."), pd.concat(frames, ignore_index=True)))
    table = pd.DataFrame(rows)
    rep.tables.append(ReportTable("models", table, (
        "Each model against the measured points: mean and rms of model minus measured over all "
        "points and over x >= 3, the peak and where it is. The columns goal_* say whether Cp "
        "max is within 0.04 of the measured 0.393, x at Cp max within 0.6 of 5.2, and the rms "
        "over x >= 3 at most 0.05.")))
    gb = table[table.model.str.startswith("DMST Gormont")]
    dm = table[table.model.str.startswith("DMST")]
    best = dm.loc[dm.rms_x_ge_3.idxmin()]
    rep.findings.append(Finding(
        "DMST with dynamic stall is nearer the measured peak than Beans (|Cp max - 0.393|)",
        bool((np.abs(gb.cp_max - 0.393) < abs(rows[0]["cp_max"] - 0.393)).all()),
        "; ".join(f"{r.model}: Cp max {r.cp_max:.3f} at x {r.x_at_cp_max:.2f}, rms (x >= 3) "
                  f"{r.rms_x_ge_3:.3f}" for r in table.itertuples())
        + f"; smaller rms over x >= 3 of the two DMST curves: {best.model} "
          f"({best.rms_x_ge_3:.3f})"))


def _model_stats(label: str, chord: float, cp_of, meas: pd.DataFrame) -> dict[str, Any]:
    xs = meas.tsr.to_numpy()
    diff = np.asarray(cp_of(xs)) - meas.cp.to_numpy()
    hi = xs >= 3.0
    fine = np.arange(1.0, 9.001, 0.02)
    cpf = np.asarray(cp_of(fine))
    k = int(np.argmax(cpf))
    stats = {"model": label, "chord_m": chord, "mean_difference": float(diff.mean()),
             "rms_all": float(np.sqrt(np.mean(diff ** 2))),
             "mean_difference_x_ge_3": float(diff[hi].mean()),
             "rms_x_ge_3": float(np.sqrt(np.mean(diff[hi] ** 2))),
             "cp_max": float(cpf[k]), "x_at_cp_max": float(fine[k])}
    stats["goal_cp_max"] = abs(stats["cp_max"] - 0.393) <= 0.04
    stats["goal_x"] = abs(stats["x_at_cp_max"] - 5.2) <= 0.6
    stats["goal_rms"] = stats["rms_x_ge_3"] <= 0.05
    return stats
