"""Report ``rotor-optimisation``: the NREL 5-MW blade optimised for annual energy.

The bundled ``nrel5mw`` (precone 2.5 deg, tilt 5 deg, 4 sectors, its controller) optimised by
:func:`bem_sheet.hawt.optimize.optimize_blade` for the AEP at a Rayleigh mean wind of 7.5 m/s
(the IEC class II-III mean at hub height), its largest thrust on the power curve (at rated)
held at or below the baseline's, the chord at most the baseline's largest (4.652 m) with its
peak where the baseline's is (r = 15.85 m), the tip speed at most 80 m/s; from two starts:
the baseline blade, and the Betz design of :func:`bem_sheet.hawt.design.design_rotor` for
the controller's TSR 7.55 on the same stations and airfoils (clipped at the largest chord).
Against both starts and the Schmitz ideal blade; the AEP and thrust before and after; the
convergence history; each constraint and its margin; whether both starts meet.
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..api import design_rotor, optimize_blade, power_curve
from ..hawt.energy import aep
from ..inputs.case import Case, load_case
from ..inputs.case_writer import write_case
from .document import Finding, Report, ReportFigure, ReportTable, bounded, finish_figure, new_figure

#: The site and the limits of the report's optimisation.
MEAN_WIND_M_S = 7.5
WEIBULL_K = 2.0
MAX_TIP_SPEED_M_S = 80.0
CONTROL_POINTS = 8
#: The report's restarts: SLSQP restarted from its own result while a run gains more than
#: RESTART_RTOL of the AEP, at most RESTARTS times (tighter than optimize's defaults, 1e-6
#: and 3, which left the Betz start 2.6e-5 short of the baseline's optimum).
RESTARTS = 6
RESTART_RTOL = 1e-8
#: Both starts reach the same optimum when their AEPs agree to this (relative): a hundred
#: times the restarts' rule ...
SAME_AEP_RTOL = 100 * RESTART_RTOL
#: ... and their chords (m) outboard of the root cylinders (r/R > ROOT_FRACTION) to this.
SAME_CHORD_ATOL_M = 0.02
ROOT_FRACTION = 0.25


def betz_start(case: Case, max_chord_m: float) -> tuple[Case, Any]:
    """The Betz blade of design_rotor for ``case``'s rotor and controller TSR, its chord and
    twist interpolated onto ``case``'s stations (which keep their airfoils), the chord
    clipped at ``max_chord_m`` (m). The design airfoil: the outboard NREL 5-MW section,
    NACA64_A17, at its maximum C_L / C_D. Returns (the start case, the design)."""
    rot = case.rotor
    d = design_rotor(blades=rot.blades, tip_radius_m=rot.tip_radius_m,
                     hub_radius_m=rot.hub_radius_m, design_tsr=case.control.optimal_tsr,
                     sections=60, method="betz", airfoil="NACA64_A17",
                     max_chord_m=max_chord_m)
    r = case.blade.r_m
    chord = np.interp(r, d.table.r_m, d.table.chord_m)
    twist = np.interp(r, d.table.r_m, d.table.twist_deg)
    return replace(case, blade=replace(case.blade, chord_m=chord, twist_deg=twist)), d


def schmitz_ideal(case: Case) -> pd.DataFrame:
    """The Schmitz blade for ``case``'s rotor, controller TSR and the design airfoil: r_m (m),
    chord_m (m), twist_deg (deg), 60 sections."""
    rot = case.rotor
    d = design_rotor(blades=rot.blades, tip_radius_m=rot.tip_radius_m,
                     hub_radius_m=rot.hub_radius_m, design_tsr=case.control.optimal_tsr,
                     sections=60, method="schmitz", airfoil="NACA64_A17")
    return d.table[["r_m", "chord_m", "twist_deg"]]


def _optimise(base: Case, max_chord: float, peak_r: float) -> tuple[dict[str, Any], Case, Any]:
    """Both optimisations: (runs by start, the Betz start, its design) for ``base`` with the
    largest chord ``max_chord`` (m) peaking at ``peak_r`` (m)."""
    betz, betz_design = betz_start(base, max_chord)
    kw = dict(mean_wind_m_s=MEAN_WIND_M_S, weibull_k=WEIBULL_K, max_chord_m=max_chord,
              thrust_ratio=1.0, max_tip_speed_m_s=MAX_TIP_SPEED_M_S,
              control_points=CONTROL_POINTS, max_chord_radius_m=peak_r, restarts=RESTARTS,
              restart_rtol=RESTART_RTOL)
    runs = {"baseline blade": optimize_blade(base, "aep", **kw),
            "Betz blade": optimize_blade(base, "aep", start=betz, **kw)}
    return runs, betz, betz_design


def _report(max_chord: float, peak_r: float) -> Report:
    """The report, titled and introduced, before its figures."""
    return Report("rotor-optimisation", "Rotor optimisation: the NREL 5-MW blade for annual "
                 "energy, with exact gradients", (
                     f"The bundled nrel5mw (precone 2.5 deg, tilt 5 deg, 4 azimuth sectors, "
                     f"its controller: 5 MW, 6.9-12.1 rpm, TSR 7.55, fine pitch 0) optimised "
                     f"for AEP at a Rayleigh mean wind of {MEAN_WIND_M_S:g} m/s by SLSQP "
                     f"(bem_sheet.hawt.optimize.optimize_blade: ftol 1e-10 on AEP / AEP_start, "
                     f"at most 100 iterations a run, restarted from its own result while a run "
                     f"gains more than {RESTART_RTOL:g}, at most {RESTARTS} times) fed the "
                     f"exact gradients of the power curve and AEP (implicit differentiation "
                     f"of the BEM residual, no finite differences). Design variables: chord and twist at "
                     f"{CONTROL_POINTS} control points from the first to the last station, a "
                     f"not-a-knot cubic spline to the 17 stations (linear in the control "
                     f"values). Constraints: the largest thrust on the power curve (at rated) "
                     f"no higher than the baseline blade's; chord at most {max_chord:g} m (the "
                     f"baseline's largest) and at least 0.63 m (1 % of R), rising to its peak "
                     f"at r = {peak_r:g} m (the baseline's) and falling outboard; tip speed at "
                     f"most {MAX_TIP_SPEED_M_S:g} m/s (the controller's 12.1 rpm gives 79.8 "
                     f"m/s). Two starts: the baseline blade and the Betz blade of bem-sheet "
                     f"design (TSR 7.55, NACA64_A17 at its best lift-to-drag, clipped at the "
                     f"largest chord), each as the spline's least-squares fit. Airfoils stay at "
                     f"their stations; the Viterna aspect ratio at the baseline's."))


def _blade_figures(rep: Report, base: Case, runs: dict[str, Any], betz: Case,
                   max_chord: float) -> None:
    """Chord and twist before and after, with the Betz start and the Schmitz ideal."""
    ideal = schmitz_ideal(base)
    R = base.rotor.tip_radius_m
    for col, label, unit in (("chord", "chord", "m"), ("twist", "twist", "deg")):
        fig, ax = new_figure(f"NREL 5-MW: {label} before and after, and the Schmitz ideal",
                             "r/R (-)", f"{label} ({unit})")
        first = runs["baseline blade"].stations
        r = first.r_m.to_numpy()
        data = pd.DataFrame({"r_m": r, "r_over_R": r / R,
                             f"{col}_baseline": first[f"{col}_baseline_{unit}"]})
        ax.plot(r / R, first[f"{col}_baseline_{unit}"], "k-o", ms=3, label="baseline blade")
        ax.plot(r / R, getattr(betz.blade, f"{col}_m" if col == "chord" else "twist_deg"),
                "-s", color="tab:gray", ms=3, label="Betz blade (second start)")
        data[f"{col}_betz_start"] = getattr(betz.blade, f"{col}_m" if col == "chord"
                                            else "twist_deg")
        for (name, res), style in zip(runs.items(), ("-", "--"), strict=True):
            v = res.stations[f"{col}_m" if col == "chord" else "twist_deg"]
            ax.plot(r / R, v, style, lw=2, label=f"optimum from the {name}")
            data[f"{col}_optimum_from_{name.split()[0].lower()}"] = v.to_numpy()
            c = res.controls
            ax.plot(c.r_m / R, c[f"{col}_m" if col == "chord" else "twist_deg"], "x", ms=7,
                    color=ax.lines[-1].get_color())
        shown = ideal[ideal[f"{col}_m" if col == "chord" else "twist_deg"]
                      <= (1.6 * max_chord if col == "chord" else 40.0)]
        ax.plot(shown.r_m / R, shown[f"{col}_m" if col == "chord" else "twist_deg"], ":",
                color="tab:purple", label="Schmitz ideal (TSR 7.55, NACA64_A17)")
        if col == "chord":
            ax.axhline(max_chord, color="k", ls=":", lw=1, label=f"max chord {max_chord:g} m")
        finish_figure(fig, ax)
        rep.figures.append(ReportFigure(f"{col}_before_after", fig, (
            f"The {label} of the baseline blade, the Betz start, the optimum reached from each "
            f"(control points as crosses) and the Schmitz ideal blade (shown where its {label} "
            f"is below {'1.6 x the max chord' if col == 'chord' else '40 deg'}). "
            + ("Inboard the optimiser shrinks the root cylinders' chord to the smallest allowed "
               "(1 % of R): a cylinder's polar has drag and no lift, so there the chord buys "
               "thrust and no power; a real root is sized by the structure, which these "
               "constraints leave out." if col == "chord" else
               "The twist of the root cylinders does not act on their loads (a cylinder's "
               "polar does not depend on the angle of attack); the root control value acts "
               "through the spline on the DU40 and DU35 stations alone, so it wanders far "
               "before the optimum settles (its AEP gain is 0.03 %).")), data))


def _convergence_figures(rep: Report, runs: dict[str, Any]) -> None:
    """AEP, its gap to the optimum and the largest thrust against SLSQP iteration."""
    fig, ax = new_figure("Convergence: AEP against SLSQP iteration", "iteration (-)",
                         "AEP (GWh)")
    frames = []
    for name, res in runs.items():
        h = res.history
        ax.plot(h.iteration, h.aep_MWh / 1e3, "-o", ms=3, label=f"from the {name}")
        color = ax.lines[-1].get_color()
        for it in h.iteration[h.run.diff() > 0]:
            ax.axvline(it, color=color, lw=0.8, ls="--")
        frames.append(h.assign(start=name))
    base_aep = float(runs["baseline blade"].figures.set_index("rotor").loc["baseline",
                                                                           "aep_MWh"])
    ax.axhline(base_aep / 1e3, color="k", ls=":", lw=1, label="baseline blade (as given)")
    finish_figure(fig, ax)
    history = pd.concat(frames, ignore_index=True)
    rep.figures.append(ReportFigure("convergence_aep", fig, (
        "AEP at each SLSQP iteration from both starts (iteration 0: the start as the spline "
        "represents it; dashed lines: SLSQP restarted from its own result, a fresh "
        "quasi-Newton Hessian), and the baseline blade as given."), history))
    fig, ax = new_figure("Convergence: AEP against the optimum's, against iteration",
                         "iteration (-)", "|AEP - AEP_opt| / AEP_opt (-)")
    best = max(float(r.figures.aep_MWh.iloc[2]) for r in runs.values())
    gaps = []
    for name, res in runs.items():
        h = res.history
        gap = np.maximum(np.abs(h.aep_MWh.to_numpy() - best) / best, 1e-12)
        ax.semilogy(h.iteration, gap, "-o", ms=2, label=f"from the {name}")
        gaps.append(pd.DataFrame({"start": name, "iteration": h.iteration, "run": h.run,
                                  "aep_gap": gap, "thrust_violation_N": h.thrust_violation_N}))
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("convergence_gap", fig, (
        "How far each iterate's AEP is from AEP_opt, the higher of the two optima (relative, "
        "held at 1e-12 where it is smaller), on a log scale. SLSQP's iterates need not meet "
        "the thrust limit until the end (column thrust_violation_N): an iterate may lie "
        "above AEP_opt."), pd.concat(gaps, ignore_index=True)))
    fig, ax = new_figure("Convergence: the largest thrust against SLSQP iteration",
                         "iteration (-)", "largest thrust on the power curve (kN)")
    limit = runs["baseline blade"].settings["thrust_limit_N"]
    for name, res in runs.items():
        ax.plot(res.history.iteration, res.history.max_thrust_N / 1e3, "-o", ms=3,
                label=f"from the {name}")
    ax.axhline(limit / 1e3, color="k", ls=":", lw=1, label="limit: the baseline's rated thrust")
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("convergence_thrust", fig, (
        "The largest thrust on the power curve at each iteration, against its limit."),
        history[["start", "iteration", "max_thrust_N"]]))


def _curve_figures(rep: Report, base: Case, runs: dict[str, Any], limit: float) -> None:
    """Thrust and Cp under the controller, the baseline blade and both optima."""
    cases = {"baseline blade": base, "optimum from the baseline blade":
             runs["baseline blade"].case, "optimum from the Betz blade": runs["Betz blade"].case}
    curves = {k: power_curve(c) for k, c in cases.items()}
    fig, ax = new_figure("Thrust against wind speed, before and after", "wind speed (m/s)",
                         "thrust (kN)")
    frames = []
    for k, cv in curves.items():
        ax.plot(cv.wind_speed_m_s, cv.thrust_N / 1e3, label=k)
        frames.append(cv[["wind_speed_m_s", "region", "pitch_deg", "electrical_power_W", "cp",
                          "thrust_N"]].assign(rotor=k))
    ax.axhline(limit / 1e3, color="k", ls=":", lw=1, label="thrust limit")
    finish_figure(fig, ax)
    curve_data = pd.concat(frames, ignore_index=True)
    rep.figures.append(ReportFigure("thrust_curve", fig, (
        "Thrust under the controller, the baseline blade and both optima (the two optima "
        "coincide: one line hides the other)."), curve_data))
    fig, ax = new_figure("Power coefficient against wind speed, before and after",
                         "wind speed (m/s)", "Cp (-)")
    for k, cv in curves.items():
        ax.plot(cv.wind_speed_m_s, cv.cp, label=k)
    finish_figure(fig, ax)
    rep.figures.append(ReportFigure("cp_curve", fig, (
        "Cp under the controller (region 2 at TSR 7.55 and fine pitch, region 3 pitched to "
        "rated; the two optima coincide)."),
        curve_data[["rotor", "wind_speed_m_s", "region", "cp"]]))


def _tables(rep: Report, runs: dict[str, Any], betz_design: Any) -> pd.DataFrame:
    """The AEP and thrust, constraint, run, station and Betz-design tables; returns the
    constraints of both runs."""
    fig_rows = []
    for name, res in runs.items():
        for _, row in res.figures.iterrows():
            fig_rows.append({"start": name, **row.to_dict()})
    figures = pd.DataFrame(fig_rows)
    rep.tables.append(ReportTable("aep_and_thrust", figures, (
        f"AEP (MWh, Rayleigh mean {MEAN_WIND_M_S:g} m/s), largest thrust (N), rated wind "
        "speed (m/s), tip speed (m/s) and largest chord (m): the baseline blade as given, "
        "the start as the spline represents it, and the optimum, for each start.")))
    cons = pd.concat([res.constraints.assign(start=name) for name, res in runs.items()],
                     ignore_index=True)
    rep.tables.append(ReportTable("constraints", cons, (
        "Each constraint at the optimum: its limit, its value and the margin (positive: met, "
        "in the constraint's unit).")))
    iters = pd.DataFrame([{"start": name, "success": res.success, "message": res.message,
                           "iterations": res.iterations, "evaluations": res.evaluations,
                           "aep_MWh": float(res.figures.aep_MWh.iloc[2]),
                           "gain_percent": 100 * res.gain}
                          for name, res in runs.items()])
    rep.tables.append(ReportTable("runs", iters, "SLSQP's outcome from each start: iterations, "
                                  "power-curve evaluations (each with its gradient), the AEP "
                                  "reached and its gain over the baseline blade as given."))
    a, b = runs["baseline blade"], runs["Betz blade"]
    rep.tables.append(ReportTable("stations", a.stations.assign(
        chord_from_betz_m=b.stations.chord_m, twist_from_betz_deg=b.stations.twist_deg),
        "Per station: chord (m) and twist (deg) of the baseline, the start and the optimum "
        "from the baseline blade, and the optimum from the Betz blade."))
    rep.tables.append(ReportTable("betz_design", betz_design.table[
        ["r_m", "chord_m", "twist_deg", "clipped"]], "The Betz design of the second start "
        "(design_rotor, 60 sections) before it is put on the NREL stations."))
    return cons


def _findings(rep: Report, runs: dict[str, Any], cons: pd.DataFrame, limit: float,
              R: float) -> None:
    """The gain, the constraints, the two starts' agreement and the written case's AEP."""
    a = runs["baseline blade"]
    fa = a.figures.set_index("rotor")
    rep.findings.append(Finding(
        "The optimised blade gains AEP with its rated thrust no higher than the baseline's",
        bool(a.gain > 0 and fa.loc["optimum", "max_thrust_N"] <= limit * (1 + 1e-6)),
        f"AEP {fa.loc['baseline', 'aep_MWh']:.1f} -> {fa.loc['optimum', 'aep_MWh']:.1f} MWh "
        f"({100 * a.gain:+.3f} %); largest thrust {fa.loc['baseline', 'max_thrust_N']:.0f} -> "
        f"{fa.loc['optimum', 'max_thrust_N']:.0f} N"))
    worst = cons.loc[cons.margin.idxmin()]
    thrust_margins = ", ".join(bounded(float(m) / limit, 1e-9) for m in
                               cons[cons.constraint.str.startswith("thrust")].margin)
    tol = {"thrust": 1e-6 * limit}
    rep.findings.append(Finding(
        "Every constraint is met at both optima",
        bool(all(row.margin >= -(tol["thrust"] if row.constraint.startswith("thrust")
                                 else 1e-6) for row in cons.itertuples())),
        f"least margin {bounded(float(worst.margin))} ({worst.constraint}, from the "
        f"{worst.start}; a margin of rounding size is a constraint held active); thrust "
        f"margins relative to the limit {thrust_margins}"))
    b = runs["Betz blade"]
    aep_a, aep_b = float(a.figures.aep_MWh.iloc[2]), float(b.figures.aep_MWh.iloc[2])
    outboard = a.stations.r_m.to_numpy() > ROOT_FRACTION * R
    dchord = float(np.max(np.abs(a.stations.chord_m - b.stations.chord_m)[outboard]))
    dtwist = float(np.max(np.abs(a.stations.twist_deg - b.stations.twist_deg)[outboard]))
    same = abs(aep_a / aep_b - 1) <= SAME_AEP_RTOL and dchord <= SAME_CHORD_ATOL_M
    rep.findings.append(Finding(
        f"Both starts reach the same optimum (AEP to {SAME_AEP_RTOL:g} relative, a hundred "
        f"times the restarts' rule, chord "
        f"outboard of r/R {ROOT_FRACTION:g} to {SAME_CHORD_ATOL_M:g} m)", bool(same),
        f"AEP {aep_a:.2f} and {aep_b:.2f} MWh (relative difference {aep_a / aep_b - 1:+.2e}); "
        f"largest chord difference {dchord:.3f} m, twist {dtwist:.3f} deg outboard of r/R "
        f"{ROOT_FRACTION:g}"))
    # the written case file reads back to the reported AEP
    with tempfile.TemporaryDirectory() as tmp:
        path = write_case(a.case, Path(tmp) / "optimised.toml")
        again = aep(power_curve(load_case(path)), mean_wind_m_s=MEAN_WIND_M_S,
                    weibull_k=WEIBULL_K).aep_MWh
    rep.findings.append(Finding(
        "The optimum written as a case file reads back to the reported AEP",
        bool(abs(again / fa.loc["optimum", "aep_MWh"] - 1) < 1e-9),
        f"{again:.4f} MWh against {fa.loc['optimum', 'aep_MWh']:.4f} MWh"))


def build_rotor_optimisation() -> Report:
    """The ``rotor-optimisation`` report (registered in :mod:`bem_sheet.report.registry`)."""
    base = load_case("nrel5mw")
    max_chord = float(base.blade.chord_m.max())
    peak_r = float(base.blade.r_m[int(np.argmax(base.blade.chord_m))])
    runs, betz, betz_design = _optimise(base, max_chord, peak_r)
    rep = _report(max_chord, peak_r)
    limit = runs["baseline blade"].settings["thrust_limit_N"]
    _blade_figures(rep, base, runs, betz, max_chord)
    _convergence_figures(rep, runs)
    _curve_figures(rep, base, runs, limit)
    cons = _tables(rep, runs, betz_design)
    _findings(rep, runs, cons, limit, base.rotor.tip_radius_m)
    return rep
