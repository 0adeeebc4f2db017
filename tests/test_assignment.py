"""Course assignments: generation, rosters, and grading of returned workbooks."""

from __future__ import annotations

import json
import re
import shutil
import time
from pathlib import Path

import openpyxl
import pandas as pd
import pytest

import bem_sheet
from bem_sheet.cli import main
from bem_sheet.course.assignment import generate, parse_vary, read_roster, safe_file_stem
from bem_sheet.course.grading import grade
from bem_sheet.errors import InputError

from .spreadsheet import need_libreoffice


def roster(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "roster.csv"
    p.write_text(text, encoding="utf-8")
    return p


def fill_from_key(student: Path, key: Path, out: Path, graded, sheet="BEM.Basic",
                  edit=None) -> Path:
    """A student who copies the key's formulas (and Solver's a values) into every shaded cell;
    saved by openpyxl, so the formulas have no saved values (as an unrecalculated file)."""
    kw = openpyxl.load_workbook(key)
    sw = openpyxl.load_workbook(student)
    for g in graded:
        sw[sheet][g["cell"]].value = kw[sheet][g["cell"]].value
    if edit:
        edit(sw[sheet])
    sw.save(out)
    return out


@pytest.fixture
def cls(tmp_path):
    r = roster(tmp_path, "student_id,name,operating.wind_speed_m_s\n"
                         "s01,Ada Lovelace,\ns02,\"=HYPERLINK(\"\"http://x\"\",\"\"y\"\")\",8.5\n"
                         "../../etc/passwd,+Bob,\n.hidden,@Carol,9.0\n")
    vary = parse_vary(["operating.wind_speed_m_s=7:11", "blade.chord_m=1.2:1.8"])
    res = generate("swift_example1", r, tmp_path / "out", vary=vary, seed=5)
    return tmp_path, res


def test_generate_layout_values_and_safety(cls):
    tmp_path, res = cls
    out = res.folder
    manifest = json.loads((out / "manifest.json").read_text())
    ids = list(manifest["students"])
    assert ids == ["s01", "s02", "../../etc/passwd", ".hidden"]
    names = sorted(p.name for p in (out / "students").iterdir())
    assert names == ["etc_passwd.xlsx", "hidden.xlsx", "s01.xlsx", "s02.xlsx"]
    for p in list((out / "students").iterdir()) + list((out / "keys").iterdir()):
        assert p.parent.parent == out and not p.name.startswith(".")
    # roster values win, others drawn and rounded to 3 significant digits
    assert manifest["students"]["s02"]["inputs"]["operating.wind_speed_m_s"] == 8.5
    drawn = manifest["students"]["s01"]["inputs"]
    assert 7 <= drawn["operating.wind_speed_m_s"] <= 11
    assert re.fullmatch(r"\d+\.\d{1,2}", str(drawn["operating.wind_speed_m_s"]))
    # hostile names are text in every workbook
    for stem, sid, name in [("s02", "s02", '=HYPERLINK("http://x","y")'),
                            ("etc_passwd", "../../etc/passwd", "+Bob"), ("hidden", ".hidden",
                                                                          "@Carol")]:
        for path in (out / "students" / f"{stem}.xlsx", out / "keys" / f"{stem}_key.xlsx"):
            wb = openpyxl.load_workbook(path)
            cells = {c.value: c for row in wb["About"].iter_rows() for c in row if c.value}
            assert cells[name].data_type == "s" and cells[sid].data_type == "s"
            assert not any(c.data_type == "f" for row in wb["About"].iter_rows() for c in row)
    stu = openpyxl.load_workbook(out / "students" / "s01.xlsx")
    assert stu.sheetnames == ["BEM.Basic", "Airfoil", "About"]
    ws = stu["BEM.Basic"]
    assert ws["A7"].value == drawn["operating.wind_speed_m_s"]  # Table 1 filled with their inputs
    for g in manifest["students"]["s01"]["graded"]:
        assert ws[g["cell"]].value is None  # empty for the student
    assert ws["D14"].value.startswith("Inflow Angle") and "[5.3]" in ws["D14"].value
    assert "Ada Lovelace" in ws["A2"].value
    # answers: the API's numbers
    ans = pd.read_csv(out / "answers.csv")
    s01 = ans[ans.student_id == "s01"]
    case = bem_sheet.load_case("swift_example1").with_overrides(
        wind_speed_m_s=drawn["operating.wind_speed_m_s"])
    assert len(s01) == 10
    xw = openpyxl.load_workbook(out / "answers.xlsx")
    assert xw.sheetnames == ["Students", "Table2"]
    assert any(c.value == '=HYPERLINK("http://x","y")' and c.data_type == "s"
               for row in xw["Students"].iter_rows() for c in row)
    assert case.operating.wind_speed_m_s == s01.wind_speed_m_s.iloc[0]


def test_same_seed_same_draws(tmp_path):
    r = roster(tmp_path, "student_id,name\na,A\nb,B\n")
    g1 = generate("swift_example1", r, tmp_path / "x", vary={"operating.pitch_deg": (-2, 2)},
                  seed=7)
    g2 = generate("swift_example1", r, tmp_path / "y", vary={"operating.pitch_deg": (-2, 2)},
                  seed=7)
    assert [s.values for s in g1.students] == [s.values for s in g2.students]
    g3 = generate("swift_example1", r, tmp_path / "z", vary={"operating.pitch_deg": (-2, 2)},
                  seed=8)
    assert [s.values for s in g1.students] != [s.values for s in g3.students]


@pytest.mark.parametrize("text,match", [
    ("id,name\na,A\n", "missing column 'student_id'"),
    ("student_id\na\n", "missing column 'name'"),
    ("student_id,name\na,A\na,B\n", "line 3: 'a': duplicate student_id .first on line 2"),
    ("student_id,name\na/b,A\na_b,B\n", "give the same file name 'a_b'"),
    ("student_id,name,operating.colour\na,A,3\n", "unknown column"),
    ("student_id,name,operating.wind_speed_m_s\na,A,fast\n", "line 2: operating.wind_speed_m_s: 'fast'"),
    ("student_id,name,rotor.blades\na,A,2.5\n", "whole number"),
    ("student_id,name\n", "lists no students"),
    ("student_id,name\n,A\n", "line 2: empty student_id"),
    ("student_id,name\na,A,extra\n", "line 2: .*expected 2 fields"),
    ("", "empty roster"),
])
def test_bad_rosters(tmp_path, text, match):
    with pytest.raises(InputError, match=match):
        read_roster(roster(tmp_path, text))


def test_bad_values_name_the_student(tmp_path):
    r = roster(tmp_path, "student_id,name,operating.wind_speed_m_s\nok,A,9\nbad,B,-3\n")
    with pytest.raises(InputError, match=r"student 'bad' \(roster line 3\).*wind_speed_m_s: -3"):
        generate("swift_example1", r, tmp_path / "o")
    with pytest.raises(InputError, match="KEY=LOW:HIGH"):
        parse_vary(["operating.pitch_deg"])
    with pytest.raises(InputError, match="need finite LOW <= HIGH"):
        parse_vary(["operating.pitch_deg=3:1"])
    assert main(["assignment", "swift_example1", "--roster", str(r), "-o", str(tmp_path / "p"),
                 "--vary", "rotor.colour=1:2"]) == 2


def test_safe_file_stem():
    assert safe_file_stem("../../x") == "x"
    assert safe_file_stem(".bashrc") == "bashrc"
    assert safe_file_stem("..") == "student"
    assert safe_file_stem("a b/c\\d") == "a_b_c_d"


def test_grading_perfect_planted_mistake_and_problem_files(cls):
    need_libreoffice()
    tmp_path, res = cls
    out = res.folder
    manifest = json.loads((out / "manifest.json").read_text())
    subs = tmp_path / "returned"
    subs.mkdir()
    m01 = manifest["students"]["s01"]
    # s01 copies the key: recalculated by LibreOffice it must match exactly
    fill_from_key(out / "students" / "s01.xlsx", out / "keys" / "s01_key.xlsx",
                  subs / "anything.xlsx", m01["graded"])
    # s02 computes CL with alpha in degrees (the planted mistake)
    m02 = manifest["students"]["s02"]

    def degrees_in_cl(ws):
        for r in range(15, 25):
            ws[f"G{r}"].value = f"=Lift_slope*F{r}"

    fill_from_key(out / "students" / "s02.xlsx", out / "keys" / "s02_key.xlsx",
                  subs / "s02.xlsx", m02["graded"], edit=degrees_in_cl)
    # ../../etc/passwd returns garbage; .hidden returns an encrypted file; plus an unrelated one
    (subs / "etc_passwd.xlsx").write_bytes(b"this is not a workbook")
    (subs / "hidden.xlsx").write_bytes(b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + b"\0" * 504)
    shutil.copy(out / "answers.xlsx", subs / "random.xlsx")
    report = tmp_path / "grades.xlsx"
    results = {r.student_id: r for r in grade(out, subs, report)}
    assert results["s01"].status == "graded" and results["s01"].score_pct == 100.0
    assert "recalculated with LibreOffice" in results["s01"].note
    r2 = results["s02"]
    assert r2.status == "graded" and r2.score_pct < 100.0
    fb = r2.feedback
    cl = fb[fb.quantity.str.startswith("CL")]
    assert (cl.status == "wrong").all()
    assert cl.likely_cause.str.contains("degrees was used where radians were expected").all()
    cd = fb[fb.quantity.str.startswith("CN")]
    assert cd.likely_cause.str.contains("may follow from CL").all()
    assert (fb[fb.quantity.str.startswith("Inflow")].status == "correct").all()
    assert results["../../etc/passwd"].status == "unreadable"
    assert "password-protected" in results[".hidden"].note
    # copying the key and recalculating reproduces it exactly, not just to 1e-3
    strict = {r.student_id: r for r in grade(out, subs, tmp_path / "strict.xlsx", rtol=1e-9)}
    assert strict["s01"].score_pct == 100.0 and strict["s01"].graded == len(m01["graded"])
    summary = pd.read_csv(report.with_suffix(".csv"))
    assert "unmatched file" in set(summary.status)
    assert summary[summary.student_id == "s01"].score_pct.iloc[0] == 100.0
    wb = openpyxl.load_workbook(report)
    assert wb.sheetnames[0] == "Summary" and len(wb.sheetnames) == 5
    assert any("degrees was used" in str(c.value) for row in wb["s02"].iter_rows() for c in row)


def test_grade_missing_submission_and_bad_folders(cls):
    tmp_path, res = cls
    empty = tmp_path / "none"
    empty.mkdir()
    results = grade(res.folder, empty, tmp_path / "g.xlsx")
    assert {r.status for r in results} == {"missing"}
    with pytest.raises(InputError, match="no manifest.json"):
        grade(tmp_path, empty, tmp_path / "g2.xlsx")
    with pytest.raises(InputError, match="no such folder"):
        grade(res.folder, tmp_path / "nope", tmp_path / "g2.xlsx")
    assert main(["grade", str(res.folder), str(tmp_path / "nope")]) == 2


def test_class_of_200_generates_and_grades_in_one_command_each(tmp_path, capsys):
    lines = "".join(f"st{i:03d},Student {i}\n" for i in range(200))
    r = roster(tmp_path, "student_id,name\n" + lines)
    t0 = time.perf_counter()
    assert main(["assignment", "swift_example1", "--roster", str(r), "-o", str(tmp_path / "c"),
                 "--vary", "operating.wind_speed_m_s=6:12", "--seed", "1"]) == 0
    t_gen = time.perf_counter() - t0
    subs = tmp_path / "subs"
    subs.mkdir()
    manifest = json.loads((tmp_path / "c" / "manifest.json").read_text())
    # every student returns the key itself (values saved): grading needs no recalculation
    for sid in manifest["students"]:
        shutil.copy(tmp_path / "c" / "keys" / f"{sid}_key.xlsx", subs / f"{sid}.xlsx")
    t0 = time.perf_counter()
    assert main(["grade", str(tmp_path / "c"), str(subs), "-o", str(tmp_path / "g.xlsx")]) == 0
    t_grade = time.perf_counter() - t0
    summary = pd.read_csv(tmp_path / "g.csv")
    assert len(summary) == 200 and (summary.score_pct == 100.0).all()
    print(f"200 students: generate {t_gen:.1f} s, grade {t_grade:.1f} s")


def test_refined_sheet_assignment_grades_a_prime_and_switches(tmp_path):
    r = roster(tmp_path, "student_id,name\nr1,Rae\n")
    res = generate("swift_example1", r, tmp_path / "o", sheet="refined")
    manifest = json.loads((res.folder / "manifest.json").read_text())
    assert manifest["sheet"] == "BEM.Refined"
    graded = manifest["students"]["r1"]["graded"]
    quantities = {g["quantity"].split(" [")[0] for g in graded}
    assert {"Tang. Ind. Factor a'", "Tip loss F_tip", "CN"} <= quantities
    stu = openpyxl.load_workbook(res.folder / "students" / "r1.xlsx")
    assert stu.sheetnames == ["BEM.Refined", "Airfoil", "About"]
    subs = tmp_path / "s"
    subs.mkdir()
    shutil.copy(res.folder / "keys" / "r1_key.xlsx", subs / "r1.xlsx")
    (result,) = grade(res.folder, subs, tmp_path / "g.xlsx")
    assert result.score_pct == 100.0 and result.graded == len(graded)
