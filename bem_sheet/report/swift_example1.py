"""Report ``swift-example1``: Swift's Example 1 with his Section 7 refinements added one at a
time, and his fixed-point iteration against the bracketing solver."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from ..api import fixed_point, solve
from ..inputs.case import load_case
from ..model.constants import BETZ_LIMIT
from .compare import compare_spanwise
from .document import Finding, Report, ReportFigure, ReportTable, bounded, finish_figure, new_figure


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
    """The ``swift-example1`` report: Swift's refinements one at a time."""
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
        finish_figure(fig, ax)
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
    finish_figure(fig, ax)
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
