"""Report ``beans-paper``: Beans (1987) Figs. 5-12 recomputed by his closed-form Darrieus
model, each of the paper's stated findings checked."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from ..inputs.vawt_case import load_vawt_case
from ..vawt.beans import DarrieusRotor
from .document import Finding, Report, ReportFigure, bounded, finish_figure, new_figure


def _beans_base() -> DarrieusRotor:
    """Beans' base case (the bundled beans_base)."""
    return load_vawt_case("beans_base")


def _param_sweep(values: np.ndarray, make: Callable[[float], DarrieusRotor]) -> pd.DataFrame:
    """Cp_max, x_m and x_0 of the rotor ``make(v)`` for each design value ``v``."""
    rows = []
    for v in values:
        r = make(float(v))
        mp, x0 = r.max_point(), r.cut_in()
        rows.append({"value": float(v), "cp_max": mp[1] if mp else np.nan,
                     "x_m": mp[0] if mp else np.nan, "x_0": x0 if x0 is not None else np.nan})
    return pd.DataFrame(rows)


def _optimum_figure(title: str, xlabel: str, data: pd.DataFrame) -> Any:
    """Cp_max (left axis) and x_m, x_0 (right axis) against a swept design parameter."""
    fig, ax = new_figure(title, xlabel, "Cp_max (-)")
    ax.plot(data.value, data.cp_max, color="tab:blue", label="Cp_max")
    ax2 = ax.twinx()
    ax2.plot(data.value, data.x_m, color="tab:green", ls="--", label="x_m (max Cp)")
    ax2.plot(data.value, data.x_0, color="tab:red", ls="-.", label="x_0 (cut-in)")
    ax2.set_ylabel("tip speed ratio (-)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def _curve_figure(rep: Report, name: str, title: str, variants: list[tuple[str, DarrieusRotor]],
                  caption: str) -> None:
    """Average Cp (eq. 53) against tip speed ratio for each ``(label, rotor)`` of ``variants``."""
    fig, ax = new_figure(title, "tip speed ratio x (-)", "average Cp (-)")
    frames = []
    for label, rot in variants:
        df = rot.curve().assign(label=label)
        frames.append(df)
        ax.plot(df.x, df.cp, label=label)
    ax.axhline(0, color="k", lw=0.5)
    finish_figure(fig, ax)
    data = pd.concat(frames, ignore_index=True)[["label", "x", "cp", "valid"]]
    rep.figures.append(ReportFigure(name, fig, caption, data))


def _drag_and_lift_slope(rep: Report, base: DarrieusRotor) -> None:
    """Figs. 5-7: profile drag and lift slope, their effect on Cp_max, x_m and x_0."""
    drags = [0.006, 0.008, 0.010, 0.012]
    _curve_figure(rep, "fig5_profile_drag", "Fig. 5: effect of profile drag",
                  [(f"CD = {d:g}", base.with_values(drag_coefficient=d)) for d in drags],
                  "Average Cp against tip speed ratio for four profile drags (eq. 53).")
    # Fig 6 and 7: SL and CD effects on Cp_max, x_m, x_0
    for fig_no, key, values, label in [
            (6, "lift_slope_per_rad", np.linspace(5.0, 7.0, 21), "lift slope SL (1/rad)"),
            (7, "drag_coefficient", np.linspace(0.004, 0.016, 25), "profile drag CD (-)")]:
        data = _param_sweep(values, lambda v, key=key: base.with_values(**{key: v}))
        fig = _optimum_figure(f"Fig. {fig_no}: effect of {label.split(' (')[0]}", label, data)
        rep.figures.append(ReportFigure(f"fig{fig_no}_{key}", fig,
                                        f"Maximum Cp (left) and the tip speed ratios of maximum Cp "
                                        f"and of cut-in (right) against {label}.", data))
    cp0 = base.max_point()[1]
    sl = base.with_values(lift_slope_per_rad=5.4)
    ch = sl.max_point()[1] / cp0 - 1
    rep.findings.append(Finding("Fig. 6: max Cp falls about 2 % for a 10 % fall in SL",
                                bool(-0.03 < ch < -0.01), f"SL 6.0 -> 5.4: Cp_max {cp0:.4f} -> "
                                f"{sl.max_point()[1]:.4f} ({100 * ch:+.2f} %)"))
    cd = base.with_values(drag_coefficient=0.0088)
    dx_cd = cd.cut_in() / base.cut_in() - 1
    dx_sl = sl.cut_in() / base.cut_in() - 1
    rep.findings.append(Finding("Fig. 7: drag matters more than lift slope, above all for the "
                                "cut-in x_0", bool(abs(dx_cd) > abs(dx_sl)),
                                f"x_0 change: +10 % CD {100 * dx_cd:+.2f} %, -10 % SL "
                                f"{100 * dx_sl:+.2f} %"))


def _blade_angle(rep: Report, base: DarrieusRotor) -> None:
    """Figs. 8-9: the maximum blade angle phi_m, from the triangle to the circular arc."""
    angles = [45.0, 56.0, 60.0, 70.0, 80.0, 90.0]
    _curve_figure(rep, "fig8_blade_angle", "Fig. 8: effect of the maximum blade angle phi_m (h/r = 1)",
                  [(f"phi_m = {a:g} deg", base.with_values(phi_m_deg=a)) for a in angles],
                  "Average Cp against tip speed ratio for blade angles from the triangle (45 deg) to "
                  "the circular arc (90 deg).")
    grid = np.arange(45.0, 90.001, 0.5)
    data = _param_sweep(grid, lambda v: base.with_values(phi_m_deg=v))
    fig = _optimum_figure("Fig. 9: Cp_max, x_m and x_0 against the blade angle",
                          "maximum blade angle phi_m (deg)", data)
    rep.figures.append(ReportFigure("fig9_blade_angle_sweep", fig,
                                    "Maximum Cp and the tip speed ratios x_m and x_0 against "
                                    "phi_m, h/r = 1.", data))
    a_min = float(data.value[data.cp_max.idxmin()])
    spread = float((data.cp_max.max() - data.cp_max.min()) / data.cp_max.max())
    rep.findings.append(Finding("Fig. 9: max Cp over phi_m is lowest near 56 deg, about 2 % "
                                "below the highest", bool(53 <= a_min <= 59 and 0.01 <= spread
                                                          <= 0.04),
                                f"lowest at {a_min:g} deg, {100 * spread:.2f} % below the highest"))
    xm_down = bool((np.diff(data.x_m) < 0).all())
    x0 = data.x_0.to_numpy()
    x0_down = bool(x0[0] > x0[-1] and (np.diff(x0) < 1e-3 * x0[1:]).all())
    rep.findings.append(Finding("Fig. 9: x_m and x_0 both fall as phi_m grows",
                                xm_down and x0_down,
                                f"x_m {data.x_m.iloc[0]:.3f} -> {data.x_m.iloc[-1]:.3f} "
                                f"(monotone: {xm_down}); x_0 {x0[0]:.3f} -> {x0[-1]:.3f} "
                                f"(lowest {x0.min():.4f} at {grid[x0.argmin()]:g} deg, flat to "
                                f"0.1 % beyond)"))


def _chord_ratio(rep: Report, base: DarrieusRotor) -> None:
    """Fig. 10: Cp_max and x_m against the chord ratio c/r, two and three blades."""
    crs = np.linspace(0.04, 0.16, 13)
    frames = []
    fig, ax = new_figure("Fig. 10: effect of the chord ratio c/r", "chord ratio c/r (-)",
                         "Cp_max (-)")
    ax2 = ax.twinx()
    ok = True
    detail = []
    for m, color in ((2, "tab:blue"), (3, "tab:purple")):
        d = _param_sweep(crs, lambda v, m=m: base.with_values(blades=m, chord_ratio=v))
        d["blades"] = m
        frames.append(d)
        ax.plot(d.value, d.cp_max, color=color, label=f"Cp_max, {m} blades")
        ax2.plot(d.value, d.x_m, color=color, ls="--", label=f"x_m, {m} blades")
        ok &= bool((np.diff(d.cp_max) > 0).all() and (np.diff(d.x_m) < 0).all())
        detail.append(f"{m} blades: Cp_max {d.cp_max.iloc[0]:.3f} -> {d.cp_max.iloc[-1]:.3f}, "
                      f"x_m {d.x_m.iloc[0]:.2f} -> {d.x_m.iloc[-1]:.2f}")
    ax2.set_ylabel("x_m (-)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="best", fontsize=8)
    fig.tight_layout()
    rep.figures.append(ReportFigure("fig10_chord_ratio", fig, "Maximum Cp (solid) and x_m "
                                    "(dashed) against chord ratio for two and three blades.",
                                    pd.concat(frames, ignore_index=True)))
    rep.findings.append(Finding("Fig. 10: max Cp rises and x_m falls as c/r grows (2 and 3 "
                                "blades)", ok, "; ".join(detail)))


def _azimuth(rep: Report, base: DarrieusRotor) -> None:
    """Figs. 11-12: the azimuthal variation at x = 4, and where the model is valid."""
    for fig_no, m in ((11, 2), (12, 3)):
        rot = base.with_values(blades=m)
        az = rot.azimuthal(4.0)
        fig, ax = new_figure(f"Fig. {fig_no}: azimuthal variation, {m} blades, x = 4",
                             "azimuthal angle theta (deg)", "coefficient (-)")
        ax.plot(az.theta_deg, az.cn_blade, label="C_N, one blade (eq. 34)")
        ax.plot(az.theta_deg, az.cp_blade, label="Cp, one blade (eq. 39)")
        ax.plot(az.theta_deg, az.cp_rotor, label=f"Cp, rotor of {m} blades")
        ax.axhline(float(rot.cp(4.0)), color="k", ls=":", lw=1, label="average Cp (eq. 53)")
        finish_figure(fig, ax)
        rep.figures.append(ReportFigure(f"fig{fig_no}_azimuth_{m}_blades", fig,
                                        f"Lead-blade normal force and power coefficients and the "
                                        f"rotor's power coefficient against azimuth, {m} blades, "
                                        "x = 4.", az))
    th = np.radians(np.arange(0, 360, 5.0))
    var = {m: float(np.ptp(base.with_values(blades=m).rotor_cp_azimuth(4.0, th)))
           for m in (2, 3, 4, 5, 6)}
    rep.findings.append(Finding("Figs. 11-12: Cp of 3 or more blades does not vary with azimuth; "
                                "2 blades vary cyclically",
                                bool(var[2] > 0.01 and all(var[m] < 1e-12 for m in (3, 4, 5, 6))),
                                ", ".join(f"{m} blades: peak-to-peak "
                                          + (f"{v:.3g}" if m == 2 else bounded(v))
                                          for m, v in var.items())))
    x_m = base.max_point()[0]
    rep.findings.append(Finding("The model is valid from max Cp to cut-in; below x of about 4 "
                                "the real airfoil stalls", bool(x_m < 4.5),
                                f"x_m = {x_m:.3f}, x_0 = {base.cut_in():.3f}; rows below x_m are "
                                "marked invalid in the curves"))


def build_beans_paper() -> Report:
    """The ``beans-paper`` report: Beans (1987) Figs. 5-12 and their stated findings."""
    rep = Report("beans-paper", "Beans (1987), Figs. 5-12, recomputed",
                 "Beans' closed-form Darrieus model for his base case (2 blades, c/r = 0.1, "
                 "phi_m = 60 deg, h/r = 1, SL = 6.0 /rad, CD = 0.008) and the variations of his "
                 "Figs. 5-12. Each of the paper's stated findings is checked and printed beside "
                 "the figure. The model is valid from maximum Cp to cut-in; curves stop where the "
                 "interference factor a reaches 1.")
    base = _beans_base()
    _drag_and_lift_slope(rep, base)
    _blade_angle(rep, base)
    _chord_ratio(rep, base)
    _azimuth(rep, base)
    return rep
