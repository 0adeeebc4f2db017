"""Rotor design: Betz, Schmitz and Glauert-with-tip-loss-and-drag blades, the ideal CP."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import bem_sheet
from bem_sheet.api import design_rotor
from bem_sheet.cli import main
from bem_sheet.hawt.design import ideal_cp

SLOPE = 0.9 * 2 * math.pi


@pytest.fixture
def dragless(tmp_path):
    """Linear lift and no drag, as a table (alpha -30..30 deg): the ideal designs' airfoil."""
    alpha = np.arange(-30.0, 30.01, 1.0)
    df = pd.DataFrame({"alpha_deg": alpha, "cl": SLOPE * np.radians(alpha), "cd": 0.0})
    path = tmp_path / "dragless.csv"
    df.to_csv(path, index=False)
    return path


def test_ideal_cp_against_its_tabulated_values():
    """Glauert's ideal Cp with wake rotation (docs/theory.md section 5; Manwell Table 3.2 gives
    them rounded): 0.4155, 0.5454, 0.5795, 0.5852 at lambda 1, 3, 7, 10; Betz as lambda grows."""
    got = ideal_cp([1.0, 3.0, 7.0, 10.0])
    np.testing.assert_allclose(got, [0.4155, 0.5454, 0.5795, 0.5852], atol=6e-5)
    assert np.all(np.diff(ideal_cp([0.5, 1, 2, 4, 8, 16, 32])) > 0)
    assert ideal_cp([50.0])[0] < 16 / 27 and ideal_cp([50.0])[0] > 0.592


def test_betz_design_gives_a_one_third_everywhere(dragless):
    d = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=7.0, airfoil=str(dragless),
                     sections=25, hub_radius_m=2.0, method="betz", cl_design=SLOPE *
                     math.radians(5.0), alpha_design_deg=5.0)
    case = d.case.with_overrides(tangential_induction=False, tip_loss=False, hub_loss=False,
                                 high_induction="none")
    res = bem_sheet.solve(case)
    assert res.converged
    np.testing.assert_allclose(res.table2.a, 1 / 3, atol=1e-9)
    np.testing.assert_allclose(res.table2.alpha_deg, 5.0, atol=1e-7)


@pytest.mark.parametrize("lam,gap", [(1.0, 5e-6), (3.0, 5e-6), (6.0, 5e-6), (10.0, 5e-6)])
def test_schmitz_design_approaches_the_ideal_cp(dragless, lam, gap):
    """The Glauert-optimum (Schmitz) blade at its design TSR, analysed with C_D = 0, no tip
    loss, 200 sections: CP within ``gap`` of the ideal CP(lambda) (measured 1.2e-6 to 1.3e-6
    below it; 2e-5 with 50 sections: the gap falls as 1/n^2)."""
    d = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=lam, airfoil=str(dragless),
                     sections=200, method="schmitz", cl_design=SLOPE * math.radians(6.0),
                     alpha_design_deg=6.0)
    case = d.case.with_overrides(tangential_induction=True, tip_loss=False, hub_loss=False,
                                 high_induction="none")
    res = bem_sheet.solve(case)
    assert res.converged
    cp, ideal = res.table3.cp.iloc[0], ideal_cp([lam])[0]
    assert abs(cp - ideal) < gap, (lam, cp, ideal, cp - ideal)


def test_drag_and_tip_loss_lower_the_designed_cp():
    d = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=7.0, sections=60, method="schmitz")
    base = dict(tangential_induction=True, hub_loss=False, high_induction="none")
    with_drag = bem_sheet.solve(d.case.with_overrides(tip_loss=False, **base)).table3.cp.iloc[0]
    with_both = bem_sheet.solve(d.case.with_overrides(tip_loss=True, **base)).table3.cp.iloc[0]
    assert with_both < with_drag < ideal_cp([7.0])[0]


def test_tiploss_design_beats_the_schmitz_blade_with_tip_loss_on():
    kw = dict(blades=3, tip_radius_m=40.0, design_tsr=7.0, sections=60, hub_radius_m=2.0)
    on = dict(tangential_induction=True, tip_loss=True, hub_loss=False, high_induction="buhl")
    cps = {m: bem_sheet.solve(design_rotor(method=m, **kw).case.with_overrides(**on))
           .table3.cp.iloc[0] for m in ("schmitz", "glauert-tiploss-drag")}
    assert cps["glauert-tiploss-drag"] > cps["schmitz"] - 1e-3, cps


def test_an_airfoil_file_relative_to_the_working_folder(dragless, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(dragless.parent)
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--airfoil",
                 dragless.name, "--cl", "0.5", "--alpha", "5", "-o", str(tmp_path / "d.toml")]) == 0
    case = bem_sheet.load_case(tmp_path / "d.toml")
    assert Path(case.blade.airfoil_names[0]).is_absolute()


def test_max_chord_clips_and_marks(tmp_path):
    d = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=7.0, sections=20, max_chord_m=3.0)
    assert d.table.chord_m.max() == 3.0 and d.table.clipped.any() and not d.table.clipped.all()
    assert (d.table.chord_m[~d.table.clipped] < 3.0).all()


def test_design_case_file_round_trip(tmp_path, capsys):
    out = tmp_path / "rotor.toml"
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--hub-radius", "2",
                 "--sections", "15", "-o", str(out)]) == 0
    assert (tmp_path / "rotor_blade.csv").is_file()
    d = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=7.0, hub_radius_m=2.0, sections=15)
    case = bem_sheet.load_case(out)
    np.testing.assert_allclose(case.blade.chord_m, d.table.chord_m, rtol=1e-11)
    np.testing.assert_allclose(case.blade.twist_deg, d.table.twist_deg, rtol=1e-11)
    assert case.tip_speed_ratio == pytest.approx(7.0, rel=1e-14)
    cp_file = bem_sheet.solve(case).table3.cp.iloc[0]
    assert cp_file == pytest.approx(bem_sheet.solve(d.case).table3.cp.iloc[0], rel=1e-10)
    assert main(["solve", str(out), "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["table3"]["cp"] == pytest.approx(cp_file)
    assert main(["workbook", str(out), "-o", str(tmp_path / "r.xlsx"), "--sweep-points", "5"]) == 0
    # never clobbers
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--format",
                 "json"]) == 0
    assert set(json.loads(capsys.readouterr().out)["stations"][0]) == {
        "r_m", "r_over_R", "local_tsr", "phi_deg", "chord_m", "twist_deg", "cl", "alpha_deg",
        "a", "a_prime", "clipped"}


@pytest.mark.parametrize("argv,word", [
    (["--blades", "0", "--radius", "40", "--tsr", "7"], "--blades"),
    (["--blades", "3", "--radius", "40", "--tsr", "0"], "--tsr"),
    (["--blades", "3", "--radius", "40", "--tsr", "7", "--cl", "-1", "--alpha", "5"], "--cl"),
    (["--blades", "3", "--radius", "40", "--tsr", "7", "--hub-radius", "40"], "--hub-radius"),
    (["--blades", "3", "--radius", "40", "--tsr", "7", "--cl", "1.0"], "both --cl and --alpha"),
])
def test_bad_design_inputs_are_one_line(capsys, argv, word):
    assert main(["design", *argv, "--format", "table"]) == 2
    err = capsys.readouterr().err.strip()
    assert word in err and "\n" not in err


def test_glauert_optimum_closed_form_is_the_cubics_root():
    """The closed form (from phi = (2/3) atan(1/x)) against brentq on Hansen's cubic."""
    from scipy.optimize import brentq

    from bem_sheet.hawt.design import glauert_optimum_a

    x = np.concatenate([np.linspace(0.01, 2, 100), np.linspace(2, 50, 100)])
    ref = [brentq(lambda a, x=x: 16 * a**3 - 24 * a**2 + a * (9 - 3 * x**2) - 1 + x**2,
                  0.25, 1 / 3, xtol=1e-16) for x in x]
    np.testing.assert_allclose(glauert_optimum_a(x), ref, rtol=0, atol=2e-15)


@pytest.mark.parametrize("method", ["betz", "schmitz", "glauert-tiploss-drag"])
def test_design_sheet_recomputes_and_follows_its_inputs(tmp_path, method):
    """The Design sheet of a designed case: LibreOffice recomputes every formula to its
    cached value (1e-9); after the design TSR (and the method) change in the sheet, the
    chord and twist columns equal design_rotor's for the new inputs."""

    from .spreadsheet import compare_recalculated, need_libreoffice
    from .test_workbook import _edit

    need_libreoffice()
    out = tmp_path / "rotor.toml"
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--hub-radius", "2",
                 "--sections", "12", "--max-chord", "3.5", "--method", method, "-o", str(out)]) == 0
    # without the Jacobian sheet: at a designed optimum its dQ'/dc = Q'_c + Q'_phi dphi/dc
    # cancels (6370.6 - 6370.4 = 0.23 N/m for glauert-tiploss-drag), so the recomputed
    # inputs' last digits (1e-13) show at 2e-9 there, above this comparison's 1e-9
    path = bem_sheet.write_workbook(out, tmp_path / "rotor.xlsx", sweep_points=5, jacobian=False)
    other = "schmitz" if method != "schmitz" else "betz"
    edited = _edit(path, tmp_path / "e.xlsx", {"Des_TSR": 5.0, "Des_Method": other})
    got = compare_recalculated(path, tmp_path / "lo", also=[edited])  # one LibreOffice run
    rows = range(20, 32)
    want = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=7.0, hub_radius_m=2.0,
                        sections=12, max_chord_m=3.5, method=method).table
    np.testing.assert_allclose([got[("Design", f"J{r}")] for r in rows], want.chord_m, rtol=1e-9)
    got = got.also[0]
    want = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=5.0, hub_radius_m=2.0,
                        sections=12, max_chord_m=3.5, method=other,
                        cl_design=want.cl.iloc[0], alpha_design_deg=want.alpha_deg.iloc[0]).table
    np.testing.assert_allclose([got[("Design", f"J{r}")] for r in rows], want.chord_m, rtol=1e-9)
    np.testing.assert_allclose([got[("Design", f"M{r}")] for r in rows], want.twist_deg,
                               rtol=1e-9, atol=1e-9)
    assert [bool(got[("Design", f"N{r}")]) for r in rows] == list(want.clipped)


def test_design_sheet_in_the_excel_semantics_engine(tmp_path):
    from .spreadsheet import compare_with_formulas, need_formulas

    need_formulas()
    out = tmp_path / "rotor.toml"
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--sections", "10",
                 "--method", "glauert-tiploss-drag", "-o", str(out)]) == 0
    compare_with_formulas(bem_sheet.write_workbook(out, tmp_path / "r.xlsx", sweep_points=5))


def test_changing_the_design_tsr_reshapes_the_blade_and_its_cp(tmp_path):
    """The designed case's BEM.Refined sheet takes chord and twist from the Design sheet:
    after Des_TSR changes, the unrolled iteration re-converges to the engine's CP of the
    blade designed for the new TSR (at the sheet's own operating point), to 1e-9. The sheet
    lays out twice the steps the original design needed: enough for TSR 7 -> 6.5; for
    7 -> 6 it stops 2e-7 short (measured), as any unrolled sheet does after a large change."""
    import dataclasses

    from bem_sheet.sheets.workbook import refined_model

    from .spreadsheet import compare_recalculated, need_libreoffice
    from .test_workbook import _edit, name_cell

    need_libreoffice()
    out = tmp_path / "rotor.toml"
    # a hub of 6 m keeps the inner stations at lambda_r > 1.3, where Swift's iteration
    # (which the unrolled sheet lays out) does not pass through phi ~ 90 deg on its way
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--hub-radius", "6",
                 "--sections", "10", "-o", str(out)]) == 0
    path = bem_sheet.write_workbook(out, tmp_path / "rotor.xlsx", iteration="unrolled",
                                    sweep_points=5)
    edited = _edit(path, tmp_path / "e.xlsx", {"Des_TSR": 6.5})
    got = compare_recalculated(path, tmp_path / "lo", also=[edited]).also[0]  # one LibreOffice run
    case = bem_sheet.load_case(out)
    new = design_rotor(blades=3, tip_radius_m=40.0, design_tsr=6.5, hub_radius_m=6.0,
                       sections=10, cl_design=case.design.cl_design,
                       alpha_design_deg=case.design.alpha_design_deg).table
    blade = dataclasses.replace(case.blade, chord_m=new.chord_m.to_numpy(),
                                twist_deg=new.twist_deg.to_numpy())
    want = bem_sheet.solve(refined_model(dataclasses.replace(case, blade=blade))).table3
    before = bem_sheet.solve(refined_model(case)).table3.cp.iloc[0]
    cp_cell = name_cell(path, "Ref_CP_rotor")
    assert got[cp_cell] == pytest.approx(want.cp.iloc[0], rel=1e-9)
    assert abs(want.cp.iloc[0] - before) > 1e-3


def test_design_assignment_grades_phi_chord_and_twist(tmp_path):
    """--sheet design: the station columns from phi on are blank; a student who copies the
    key's formulas scores 100 %, one who writes r/R for r in the chord is told so."""
    import openpyxl

    from bem_sheet.course.assignment import generate
    from bem_sheet.course.grading import grade

    from .spreadsheet import need_libreoffice

    case = tmp_path / "rotor.toml"
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--hub-radius", "4",
                 "--sections", "8", "-o", str(case)]) == 0
    roster = tmp_path / "r.csv"
    roster.write_text("student_id,name\nd1,Dee\nd2,Eve\n", encoding="utf-8")
    res = generate(case, roster, tmp_path / "o", sheet="design")
    manifest = json.loads((res.folder / "manifest.json").read_text())
    assert manifest["sheet"] == "Design"
    graded = manifest["students"]["d1"]["graded"]
    assert len(graded) == 3 * 8
    stu = openpyxl.load_workbook(res.folder / "students" / "d1.xlsx")
    assert all(stu["Design"][g["cell"]].value is None for g in graded)
    assert stu["Design"]["D20"].data_type == "f"  # local TSR stays a given formula
    need_libreoffice()
    subs = tmp_path / "subs"
    subs.mkdir()
    for sid, slip in (("d1", False), ("d2", True)):
        key = openpyxl.load_workbook(res.folder / "keys" / f"{sid}_key.xlsx")
        sw = openpyxl.load_workbook(res.folder / "students" / f"{sid}.xlsx")
        for row in range(20, 28):
            for col in "EFGHIJKLMN":
                f = key["Design"][f"{col}{row}"].value
                if slip and col == "I":
                    f = f.replace(f"8*PI()*B{row}", f"8*PI()*C{row}")
                sw["Design"][f"{col}{row}"].value = f
        sw.save(subs / f"{sid}.xlsx")
    results = {r.student_id: r for r in grade(res.folder, subs, tmp_path / "g.xlsx")}
    assert results["d1"].score_pct == 100.0
    fb = results["d2"].feedback
    chord = fb[fb.quantity.str.startswith("Chord")]
    assert (chord.status == "wrong").all()
    assert chord.likely_cause.str.contains("r/R used where the radius").all()


def test_design_equations_are_one_entry_for_engine_and_sheet():
    """hawt.design computes with hawt.design_equations' functions and the Design sheet
    writes their formulas (issue 31: each equation once)."""
    from bem_sheet.hawt import design as hawt_design
    from bem_sheet.hawt import design_equations as deq
    from bem_sheet.sheets.design import station_formulas

    assert hawt_design.glauert_optimum_a is deq.glauert_optimum_a
    x = np.array([0.5, 3.0, 7.0])
    with pytest.warns(DeprecationWarning, match="local_tsr"):  # the old keyword still works
        old = deq.glauert_optimum_a(x=x)
    assert np.array_equal(old, deq.glauert_optimum_a(x))
    cells = {k: f"{k}_cell" for k in ("SN", "r", "rR", "x", "phi", "F", "cn", "aG", "c_ideal",
                                      "chord", "a", "ap", "twist", "clipped")}
    f = station_formulas(cells)
    assert f["aG"] == deq.glauert_optimum_a.formula("x_cell")
    assert deq.optimum_tangential_induction.formula("a_cell") in f["ap"]
    for name in ("betz_ideal_chord", "schmitz_ideal_chord", "glauert_ideal_chord"):
        assert deq.DESIGN_EQUATIONS[name].equation.startswith("section 5")
    assert "8*PI()*r_cell*SIN(RADIANS(phi_cell))/(3*Des_Blades*Des_CL*x_cell)" in f["c_ideal"]
