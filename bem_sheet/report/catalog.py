"""Comparison reports: models against each other and against measured data.

Each report is a :class:`Report` of figures (matplotlib, each with its plotted data as a
DataFrame and a caption), tables and checked findings. :func:`write_report` writes a
self-contained HTML page (figures embedded), the figures as PNG and the plotted data as
CSV. The builders only present what the solver (:mod:`bem_sheet.api`) and Beans' model
(:mod:`bem_sheet.vawt`) compute.

For your own comparisons: :func:`compare_cases` (several case files or model settings,
Cp and Ct against tip speed ratio) and :func:`compare_spanwise`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from ..hawt.api import BETZ_LIMIT, fixed_point, solve, sweep
from ..inputs.case import Case, load_case
from ..resources import templates_dir
from ..vawt.beans import DarrieusRotor, load_vawt_case
from .document import (
    Finding,
    Report,
    ReportFigure,
    ReportTable,
    _finish,
    bounded,
    new_figure,
    write_report,
)
from .measured_hawt import build_measured_hawt
from .rotor_optimisation import build_rotor_optimisation

# --------------------------------------------------------------------------- user API


def compare_cases(cases: Sequence[Case | str], tsr: Sequence[float] | np.ndarray, *,
                  labels: Sequence[str] | None = None,
                  overrides: Sequence[dict[str, Any]] | None = None) -> tuple[pd.DataFrame, Any]:
    """Cp and Ct against tip speed ratio for several cases or model settings, side by side.

    ``overrides[i]`` are :func:`bem_sheet.solve` overrides for ``cases[i]`` (e.g.
    ``{"tip_loss": True}``), so one case can be compared with itself under other
    settings. Returns a long DataFrame (label, tsr, cp, ct, converged) and a figure.
    """
    cases = [c if isinstance(c, Case) else load_case(c) for c in cases]
    if not cases:
        raise InputError("give at least one case", key="cases")
    overrides = list(overrides) if overrides is not None else [{}] * len(cases)
    labels = list(labels) if labels is not None else [c.title or f"case {i + 1}"
                                                      for i, c in enumerate(cases)]
    if not (len(labels) == len(cases) == len(overrides)):
        raise InputError("cases, labels and overrides must have the same length", key="labels")
    frames = []
    for case, label, ov in zip(cases, labels, overrides, strict=True):
        df = sweep(case, tsr=tsr, **ov)
        frames.append(pd.DataFrame({"label": label, "tsr": df.tsr, "cp": df.cp, "ct": df.ct,
                                    "converged": df.converged}))
    data = pd.concat(frames, ignore_index=True)
    fig, ax = new_figure("Power coefficient against tip speed ratio", "tip speed ratio (-)",
                         "CP (-)")
    for label, g in data.groupby("label", sort=False):
        ax.plot(g.tsr, g.cp, label=label)
    ax.axhline(BETZ_LIMIT, color="k", ls=":", lw=1, label="Betz limit 16/27")
    _finish(fig, ax)
    return data, fig


def compare_spanwise(results: dict[str, Any], columns: Sequence[str]) -> pd.DataFrame:
    """Stack Table 2 columns of several :class:`~bem_sheet.api.BemResult` s (long format)."""
    frames = []
    for label, res in results.items():
        t2 = res.table2
        frames.append(t2[["section", "r_m", *columns]].assign(label=label))
    return pd.concat(frames, ignore_index=True)


# --------------------------------------------------------------------------- reports


def _swift_variants() -> list[tuple[str, dict[str, Any]]]:
    """Swift's Example 1 with his Section 7 refinements added one at a time."""
    return [
        ("basic", {}),
        ("+ post-stall (Viterna)", {"post_stall": "viterna"}),
        ("+ tangential induction", {"post_stall": "viterna", "tangential_induction": True}),
        ("+ tip loss", {"post_stall": "viterna", "tangential_induction": True, "tip_loss": True}),
        ("+ high induction (Buhl)", {"post_stall": "viterna", "tangential_induction": True,
                                     "tip_loss": True, "high_induction": "buhl"}),
    ]


def build_swift_example1() -> Report:
    rep = Report("swift-example1", "Swift's Example 1: what each refinement does",
                 "Swift (2011) Example 1 (GE 1.5 MW: V = 10 m/s, omega = 2.2 rad/s, R = 38.5 m, "
                 "3 blades, chord 1.5 m, 10 sections, nominal airfoil), solved with his basic "
                 "model and then with the refinements of his Section 7 added one at a time. "
                 "Bracketing solver (Ning's residual); the last figure compares Swift's own "
                 "fixed-point iteration from a = 0.333.")
    case = load_case("swift_example1")
    results = {label: solve(case, **ov) for label, ov in _swift_variants()}
    rows = []
    for label, res in results.items():
        t3 = res.table3.iloc[0]
        rows.append({"variant": label, "thrust_N": t3.thrust_N, "torque_Nm": t3.torque_Nm,
                     "power_W": t3.power_W, "cp": t3.cp, "ct": t3.ct,
                     "converged": res.converged})
    rep.tables.append(ReportTable("totals", pd.DataFrame(rows),
                                  "Table 3 of each variant: thrust T (N), torque Q (N m), power P "
                                  "(W), CP and CT."))
    span = compare_spanwise(results, ["a", "a_prime", "alpha_deg", "thrust_N", "torque_Nm"])
    for col, ylabel, name in [("a", "axial induction a (-)", "spanwise_a"),
                              ("a_prime", "tangential induction a' (-)", "spanwise_a_prime"),
                              ("alpha_deg", "angle of attack alpha (deg)", "spanwise_alpha"),
                              ("thrust_N", "section thrust dT (N)", "spanwise_dT"),
                              ("torque_Nm", "section torque dQ (N m)", "spanwise_dQ")]:
        fig, ax = new_figure(f"Swift Example 1: {ylabel.split(' (')[0]} along the blade",
                             "section radius r (m)", ylabel)
        for label, g in span.groupby("label", sort=False):
            ax.plot(g.r_m, g[col], marker="o", ms=3, label=label)
        _finish(fig, ax)
        rep.figures.append(ReportFigure(name, fig, f"{ylabel} at the 10 section centres for each "
                                        "variant of Swift's Example 1 (bracketing solver).",
                                        span[["label", "section", "r_m", col]]))
    # Swift's fixed-point iteration against the bracketing solver, per element
    br = results["basic"]
    fp = fixed_point(case.with_overrides(wind_speed_m_s=10.0, omega_rad_s=2.2, pitch_deg=0.0),
                     steps=30, relaxation=1.0, initial_a=0.333, every_step=True)
    hist = fp.history[:, 0, :]
    err = np.abs(hist - br.table2.a.to_numpy()[None, :])
    conv = pd.DataFrame({"iteration": np.repeat(np.arange(hist.shape[0]), hist.shape[1]),
                         "section": np.tile(np.arange(1, hist.shape[1] + 1), hist.shape[0]),
                         "a": hist.ravel(), "abs_error_vs_bracket": err.ravel()})
    fig, ax = new_figure("Swift's iteration from a = 0.333 against the bracketing solver",
                         "iteration (-)", "|a_k - a_bracket| (-)")
    for s in (1, 2, 4, 7, 10):
        g = conv[conv.section == s]
        ax.semilogy(g.iteration, np.maximum(g.abs_error_vs_bracket, 1e-17), marker=".",
                    label=f"section {s}")
    _finish(fig, ax)
    rep.figures.append(ReportFigure(
        "fixed_point_convergence", fig,
        "Swift's spreadsheet iteration (a = 0.333, a_new, repeat; no relaxation) for the basic "
        "model: distance of each iterate from the bracketing solver's root, per section. It "
        "contracts linearly to round-off (about 1e-16) within 30 steps.", conv))
    final = err[-1].max()
    rep.findings.append(Finding("Swift's fixed-point iteration converges to the bracketing "
                                "solver's root in every section", bool(final < 1e-12),
                                f"max |a_30 - a_bracket| {bounded(final)}"))
    cps = [r["cp"] for r in rows]
    rep.findings.append(Finding("CP stays below the Betz limit 16/27 in every variant",
                                all(c < BETZ_LIMIT for c in cps),
                                ", ".join(f"{r['variant']}: {r['cp']:.4f}" for r in rows)))
    rep.findings.append(Finding("Tip loss lowers CP", rows[3]["cp"] < rows[2]["cp"],
                                f"{rows[2]['cp']:.4f} -> {rows[3]['cp']:.4f}"))
    return rep


def _published_nrel() -> list[tuple[str, pd.DataFrame]]:
    """The two published Cp, Ct tables, split at their comment headers."""
    text = (templates_dir() / "data" / "nrel5mw_published_cp_ct_vs_tsr.csv").read_text()
    out = []
    for block in text.split("# ")[1:]:
        lines = block.strip().splitlines()
        head = lines[0].strip()
        rows = [ln.split(",") for ln in lines[1:] if ln and not ln.startswith("TSR")]
        out.append((head, pd.DataFrame(np.array(rows, dtype=float), columns=["tsr", "cp", "ct"])))
    return out


def build_nrel5mw() -> Report:
    rep = Report("nrel5mw", "NREL 5-MW: Cp and Ct against published tables",
                 "The NREL 5-MW reference rotor (17 AeroDyn stations, hub 1.5 m, tip 63 m, "
                 "tangential induction, Prandtl tip and hub loss, Buhl, trapezoid integration, no "
                 "precone, tilt or shear: the bundled case nrel5mw_flat) at pitch 0 against the "
                 "two published tables, shown as the band between them; the real rotor "
                 "(nrel5mw: precone 2.5 deg, tilt 5 deg, 4 azimuth sectors) for comparison.")
    case = load_case("nrel5mw_flat")
    real = load_case("nrel5mw")
    pub = _published_nrel()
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
            ax.axhline(BETZ_LIMIT, color="k", ls=":", lw=1, label="Betz limit 16/27")
        _finish(fig, ax)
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
    _finish(fig, ax)
    rep.figures.append(ReportFigure("spanwise_induction_tsr7p5", fig,
                                    "Axial and tangential induction and the Prandtl loss factor "
                                    "at the 17 stations at TSR 7.5, pitch 0.",
                                    t2[["section", "r_m", "a", "a_prime", "F", "alpha_deg"]]))
    rep.tables.append(ReportTable("peak", pd.DataFrame([{"tsr": best.tsr, "cp": best.cp,
                                                         "ct": best.ct}]),
                                  "bem_sheet's maximum CP on the 0.1 TSR grid."))
    return rep


def _published_power_curve() -> pd.DataFrame:
    path = templates_dir() / "data" / "nrel5mw_published_power_curve.csv"
    df = pd.read_csv(path, comment="#")
    return pd.DataFrame({"wind_speed_m_s": df["Wind Speed [m/s]"],
                         "electrical_power_W": df["Power [kW]"] * 1e3, "cp": df["Cp [-]"],
                         "thrust_N": df["Thrust [kN]"] * 1e3, "ct": df["Ct [-]"]})


def build_nrel5mw_power() -> Report:
    from ..hawt.control import power_curve
    from ..hawt.energy import aep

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
    pub = _published_power_curve()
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
        _finish(fig, ax)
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
    _finish(fig, ax)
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


def _beans_base() -> DarrieusRotor:
    return load_vawt_case("beans_base")


def _param_sweep(values: np.ndarray, make: Callable[[float], DarrieusRotor]) -> pd.DataFrame:
    rows = []
    for v in values:
        r = make(float(v))
        mp, x0 = r.max_point(), r.cut_in()
        rows.append({"value": float(v), "cp_max": mp[1] if mp else np.nan,
                     "x_m": mp[0] if mp else np.nan, "x_0": x0 if x0 is not None else np.nan})
    return pd.DataFrame(rows)


def _optimum_figure(title: str, xlabel: str, data: pd.DataFrame):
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


def build_beans_paper() -> Report:
    rep = Report("beans-paper", "Beans (1987), Figs. 5-12, recomputed",
                 "Beans' closed-form Darrieus model for his base case (2 blades, c/r = 0.1, "
                 "phi_m = 60 deg, h/r = 1, SL = 6.0 /rad, CD = 0.008) and the variations of his "
                 "Figs. 5-12. Each of the paper's stated findings is checked and printed beside "
                 "the figure. The model is valid from maximum Cp to cut-in; curves stop where the "
                 "interference factor a reaches 1.")
    base = _beans_base()

    def curve_fig(name, title, variants, caption):
        fig, ax = new_figure(title, "tip speed ratio x (-)", "average Cp (-)")
        frames = []
        for label, rot in variants:
            df = rot.curve().assign(label=label)
            frames.append(df)
            ax.plot(df.x, df.cp, label=label)
        ax.axhline(0, color="k", lw=0.5)
        _finish(fig, ax)
        data = pd.concat(frames, ignore_index=True)[["label", "x", "cp", "valid"]]
        rep.figures.append(ReportFigure(name, fig, caption, data))

    drags = [0.006, 0.008, 0.010, 0.012]
    curve_fig("fig5_profile_drag", "Fig. 5: effect of profile drag",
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
    angles = [45.0, 56.0, 60.0, 70.0, 80.0, 90.0]
    curve_fig("fig8_blade_angle", "Fig. 8: effect of the maximum blade angle phi_m (h/r = 1)",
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
    for fig_no, m in ((11, 2), (12, 3)):
        rot = base.with_values(blades=m)
        az = rot.azimuthal(4.0)
        fig, ax = new_figure(f"Fig. {fig_no}: azimuthal variation, {m} blades, x = 4",
                             "azimuthal angle theta (deg)", "coefficient (-)")
        ax.plot(az.theta_deg, az.cn_blade, label="C_N, one blade (eq. 34)")
        ax.plot(az.theta_deg, az.cp_blade, label="Cp, one blade (eq. 39)")
        ax.plot(az.theta_deg, az.cp_rotor, label=f"Cp, rotor of {m} blades")
        ax.axhline(float(rot.cp(4.0)), color="k", ls=":", lw=1, label="average Cp (eq. 53)")
        _finish(fig, ax)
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
    return rep


def _sandia_measured() -> pd.DataFrame:
    arr = np.loadtxt(templates_dir() / "data" / "sandia5m_3blade_cp_vs_tsr.txt")
    return pd.DataFrame({"tsr": arr[:, 0], "cp": arr[:, 1]}).sort_values("tsr",
                                                                         ignore_index=True)


#: The blade chord of the Sandia 5-m (m): 6 in, constant (Sheldahl, Klimas & Feltz 1980,
#: SAND80-0179, as Murray & Barone 2011, AIAA 2011-147, section III.D describe the test;
#: CACTUS's geometry of the rotor, c/R = 0.060957 at R = 2.5 m). The case sandia_5m uses it.
SANDIA_CHORD_M = 0.1524
#: The chord ratio with which Beans (1987) Fig. 4 models the same rotor (0.1875 m at 2.5 m).
BEANS_FIG4_CHORD_RATIO = 0.075


def build_vawt_measured() -> Report:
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
    meas = _sandia_measured()
    curve = rot.curve()
    x_m, cp_max = rot.max_point()
    x0 = rot.cut_in()
    fig, ax = new_figure("Sandia 5-m: Beans' model against measured Cp", "tip speed ratio x (-)",
                         "Cp (-)")
    ax.axvspan(x_m, x0, color="tab:green", alpha=0.12, label="model valid (x_m to x_0)")
    ax.plot(curve.x, curve.cp, color="tab:blue", label="Beans model (eq. 53), c = 0.1524 m")
    ax.plot(meas.tsr, meas.cp, "ko", ms=4, label="Sandia measured")
    ax.axhline(0, color="k", lw=0.5)
    _finish(fig, ax)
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
    from ..vawt.dmst import dmst, load_dmst_case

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
    _finish(fig, ax)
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


def build_hawt_vs_vawt() -> Report:
    rep = Report("hawt-vs-vawt", "Horizontal- and vertical-axis rotors: Cp against tip speed ratio",
                 "The HAWT cases (BEM, bracketing solver) and the Darrieus cases (Beans' closed "
                 "form, shown where a < 1; the Sandia 5-m also by the double-multiple streamtube "
                 "model, static and with Gormont-Berg dynamic stall) on one plot, with the Betz "
                 "limit.")
    frames = []
    fig, ax = new_figure("Cp against tip speed ratio: HAWT (BEM) and Darrieus (Beans)",
                         "tip speed ratio (-)", "Cp (-)")
    tsr = np.round(np.arange(1.0, 14.001, 0.1), 10)
    for name in ("swift_example1", "swift_example1_refined", "nrel5mw"):
        case = load_case(name)
        df = sweep(case, tsr=tsr)
        frames.append(pd.DataFrame({"rotor": case.title, "kind": "HAWT", "tsr": df.tsr,
                                    "cp": df.cp}))
        ax.plot(df.tsr, df.cp, label=f"HAWT: {case.title}")
    for name in ("beans_base", "sharpe_naca0012", "sandia_5m"):
        rot = load_vawt_case(name)
        df = rot.curve()
        frames.append(pd.DataFrame({"rotor": rot.title, "kind": "VAWT", "tsr": df.x,
                                    "cp": df.cp}))
        ax.plot(df.x, df.cp, ls="--", label=f"VAWT: {rot.title}")
    from ..vawt.dmst import dmst, load_dmst_case

    xv = np.round(np.arange(1.0, 9.001, 0.1), 10)
    for ds, label in (("none", "DMST static"), ("gormont-berg", "DMST Gormont-Berg")):
        cv = dmst(load_dmst_case("sandia_5m").with_values(dynamic_stall=ds), xv).curve
        title = f"Sandia 5-m, {label}"
        frames.append(pd.DataFrame({"rotor": title, "kind": "VAWT", "tsr": cv.x, "cp": cv.cp}))
        ax.plot(cv.x, cv.cp, ls="-.", label=f"VAWT: {title}")
    ax.axhline(BETZ_LIMIT, color="k", ls=":", lw=1, label="Betz limit 16/27")
    ax.set_ylim(-0.1, 0.65)
    _finish(fig, ax)
    data = pd.concat(frames, ignore_index=True)
    rep.figures.append(ReportFigure("cp_tsr_all", fig, (
        "Power coefficient against tip speed ratio of the bundled HAWT cases (solid, BEM) and "
        "Darrieus cases (dashed, Beans' model; dash-dot, the streamtube model), with the Betz "
        "limit."), data))
    peaks = data.loc[data.groupby("rotor", sort=False).cp.idxmax()][["rotor", "kind", "tsr", "cp"]]
    rep.tables.append(ReportTable("peaks", peaks.reset_index(drop=True),
                                  "Maximum Cp of each rotor on the plotted grid."))
    rep.findings.append(Finding("No rotor exceeds the Betz limit",
                                bool((data.cp < BETZ_LIMIT).all()),
                                f"highest Cp {data.cp.max():.4f}"))
    return rep


def build_rotor_design() -> Report:
    from ..api import design_rotor
    from ..hawt.design import METHODS, ideal_cp

    rep = Report("rotor-design", "Rotor design: Betz, Schmitz and Glauert with tip loss and drag",
                 "Three blades designed for 3 blades, R = 38.5 m, hub 1.9 m, design TSR 7, the "
                 "nominal airfoil at its maximum CL/CD, 30 sections (bem_sheet.design_rotor), then "
                 "analysed by the BEM with tangential induction, Prandtl tip and hub loss, Buhl and "
                 "the airfoil's drag; against Glauert's ideal CP with wake rotation and the Betz "
                 "limit. Last, Swift's Example 1 blade (constant 1.5 m chord, no twist) against a "
                 "blade designed for the same radius and TSR.")
    kw = dict(blades=3, tip_radius_m=38.5, hub_radius_m=1.925, sections=30)
    designs = {m: design_rotor(design_tsr=7.0, method=m, **kw) for m in METHODS}
    analysis = dict(tangential_induction=True, tip_loss=True, hub_loss=True,
                    high_induction="buhl")
    for col, label, unit in (("chord_m", "chord", "m"), ("twist_deg", "twist", "deg")):
        fig, ax = new_figure(f"Designed {label} against r/R (design TSR 7)", "r/R (-)",
                             f"{label} ({unit})")
        frames = []
        for m, d in designs.items():
            ax.plot(d.table.r_over_R, d.table[col], marker="o", ms=2, label=m)
            frames.append(d.table[["r_over_R", col]].assign(method=m))
        _finish(fig, ax)
        rep.figures.append(ReportFigure(f"design_{col}", fig, f"The {label} of the three "
                                        "designs.", pd.concat(frames, ignore_index=True)))
    tsr = np.round(np.arange(2.0, 12.001, 0.25), 10)
    fig, ax = new_figure("Designed rotors analysed by the BEM: Cp against tip speed ratio",
                         "tip speed ratio (-)", "Cp (-)")
    frames = []
    peaks = []
    for m, d in designs.items():
        df = sweep(d.case.with_overrides(**analysis), tsr=tsr)
        ax.plot(df.tsr, df.cp, label=f"{m} blade (BEM)")
        frames.append(pd.DataFrame({"method": m, "tsr": df.tsr, "cp": df.cp}))
        at7 = float(df.cp[np.isclose(df.tsr, 7.0)].iloc[0])
        peaks.append({"method": m, "cp_at_design_tsr": at7, "cp_max": float(df.cp.max()),
                      "tsr_at_cp_max": float(df.tsr[df.cp.idxmax()]),
                      "ideal_cp_at_design_tsr": float(ideal_cp([7.0])[0])})
    ideal = ideal_cp(tsr)
    ax.plot(tsr, ideal, "k--", label="ideal Cp with wake rotation (Glauert)")
    ax.axhline(BETZ_LIMIT, color="k", ls=":", lw=1, label="Betz limit 16/27")
    _finish(fig, ax)
    data = pd.concat(frames + [pd.DataFrame({"method": "ideal", "tsr": tsr, "cp": ideal})],
                     ignore_index=True)
    rep.figures.append(ReportFigure("cp_tsr_designs", fig, "Cp of each designed rotor (BEM with "
                                    "drag, tip and hub loss), Glauert's ideal Cp from its "
                                    "integral, and the Betz limit.", data))
    peak_table = pd.DataFrame(peaks)
    rep.tables.append(ReportTable("designs", peak_table, "Cp at the design TSR 7 and the "
                                  "maximum of each designed rotor, with the ideal Cp."))
    designed = data[data.method != "ideal"]
    rep.findings.append(Finding("Every designed rotor stays below the ideal Cp (drag, tip loss)",
                                bool((designed.cp.to_numpy() < np.tile(ideal, len(METHODS)))
                                     .all()),
                                "largest Cp - ideal "
                                f"{(designed.cp.to_numpy() - np.tile(ideal, len(METHODS))).max():.4f}"))
    swift = load_case("swift_example1")
    lam = swift.tip_speed_ratio
    ours = design_rotor(blades=swift.rotor.blades, tip_radius_m=swift.rotor.tip_radius_m,
                        design_tsr=lam, sections=swift.blade.sections, method="schmitz")
    tsr2 = np.round(np.arange(3.0, 14.001, 0.25), 10)
    fig, ax = new_figure("Swift's Example 1 blade against a blade designed for it",
                         "tip speed ratio (-)", "Cp (-)")
    rows = []
    for label, case in (("Swift Example 1 (chord 1.5 m, no twist)", swift),
                        (f"Schmitz design for TSR {lam:.2f}", ours.case)):
        df = sweep(case.with_overrides(**{**analysis, "hub_loss": False, "post_stall": "none"}),
                   tsr=tsr2)
        ax.plot(df.tsr, df.cp, label=label)
        rows.append(pd.DataFrame({"blade": label, "tsr": df.tsr, "cp": df.cp}))
    _finish(fig, ax)
    both = pd.concat(rows, ignore_index=True)
    rep.figures.append(ReportFigure("swift_vs_designed", fig, "Swift's Example 1 blade and a "
                                    "Schmitz blade for the same radius, blade count, sections "
                                    "and TSR, analysed alike (tangential induction, tip loss, "
                                    "Buhl).", both))
    at = {b: float(g.cp[np.isclose(g.tsr, round(lam * 4) / 4)].iloc[0])
          for b, g in both.groupby("blade", sort=False)}
    (s_label, s_cp), (d_label, d_cp) = at.items()
    rep.findings.append(Finding("The designed blade gives more power than Swift's at its TSR",
                                bool(d_cp > s_cp), f"Cp {d_cp:.4f} against {s_cp:.4f} at TSR "
                                f"{round(lam * 4) / 4:g}"))
    return rep


def build_iea15mw() -> Report:
    import json

    from ..hawt.control import power_curve
    from ..inputs.case import case_from_windio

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
    ref = json.loads((templates_dir() / "data" / "ccblade_geometry.json").read_text())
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
            ax.axhline(BETZ_LIMIT, color="k", ls=":", lw=1, label="Betz limit 16/27")
        _finish(fig, ax)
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
    _finish(fig, ax)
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


REPORTS: dict[str, Callable[[], Report]] = {
    "swift-example1": build_swift_example1,
    "nrel5mw": build_nrel5mw,
    "beans-paper": build_beans_paper,
    "vawt-measured": build_vawt_measured,
    "hawt-vs-vawt": build_hawt_vs_vawt,
    "nrel5mw-power": build_nrel5mw_power,
    "rotor-design": build_rotor_design,
    "iea15mw": build_iea15mw,
    "measured-hawt": build_measured_hawt,
    "rotor-optimisation": build_rotor_optimisation,
}


def build(name: str) -> Report:
    """Build one named report (see :data:`REPORTS`)."""
    if name not in REPORTS:
        raise InputError(f"no such report; available: {', '.join(REPORTS)}", key="report",
                         value=name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return REPORTS[name]()


def write_reports(names: Sequence[str], outdir: str | Path) -> list[Path]:
    """Build and write several reports (``["all"]`` for every one)."""
    if not names or list(names) == ["all"]:
        names = list(REPORTS)
    for n in names:
        if n not in REPORTS:
            raise InputError(f"no such report; available: {', '.join(REPORTS)}", key="report",
                             value=n)
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise InputError("is a file, not a folder", source=outdir)
    probe = outdir if outdir.exists() else next((p for p in outdir.parents if p.exists()),
                                                Path("."))
    import os

    if not os.access(probe, os.W_OK):
        raise InputError("the output folder is not writable", source=probe)
    written = []
    for n in names:
        written += write_report(build(n), outdir)
    return written
