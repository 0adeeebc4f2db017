"""Course assignments: one workbook per student, an answer key for each, and grading.

``generate`` writes, into an output folder::

    students/<id>.xlsx      the student's workbook: Table 1 with their inputs, Table 2 and
                            Table 3 with headers but empty cells to fill, the Airfoil sheet
    keys/<id>_key.xlsx      the answer key: the full live workbook with cached values
    answers.csv, .xlsx      per student: inputs, P, CP, CT and Table 2
    manifest.json           which cells are graded, for ``grade``

``grade`` reads returned workbooks (the values the student's spreadsheet saved;
recalculated with LibreOffice where a file has formulas but no saved values), matches
each to its key by the student id stored in the workbook, compares every graded cell
with a relative tolerance, and writes per-student feedback and a class summary.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import re
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import openpyxl
import pandas as pd

from . import __version__
from .api import solve
from .case import Case, case_from_dict, load_case
from .errors import InputError
from .fileio import atomic_path
from .workbook import build_workbook
from .xlsx import HEADER_FONT, NOTE_FONT, SheetWriter, save_workbook

#: Case keys a roster column or --vary may set (TOML key paths).
ASSIGNABLE = {
    "operating.wind_speed_m_s": float, "operating.omega_rad_s": float,
    "operating.rotor_speed_rpm": float, "operating.pitch_deg": float,
    "operating.air_density_kg_m3": float, "rotor.blades": int, "rotor.tip_radius_m": float,
    "rotor.hub_radius_m": float, "blade.sections": int, "blade.chord_m": float,
    "blade.twist_deg": float,
}
SHEETS = {"basic": "BEM.Basic", "refined": "BEM.Refined"}
DEFAULT_RTOL = 1e-3
_UNSAFE = re.compile(r"[^A-Za-z0-9_-]+")


# --------------------------------------------------------------------------- roster


@dataclass
class Student:
    student_id: str
    name: str
    fixed: dict[str, Any]
    line: int
    values: dict[str, Any] = field(default_factory=dict)

    @property
    def file_stem(self) -> str:
        return safe_file_stem(self.student_id)


def safe_file_stem(student_id: str) -> str:
    """A file name from a student id: letters, digits, '-' and '_' only, no leading dot or
    dash, never empty or '..'."""
    stem = _UNSAFE.sub("_", student_id).strip("._-")
    return stem[:64] or "student"


def read_roster(path: str | Path) -> list[Student]:
    """Read ROSTER.csv: ``student_id,name`` and optional case-key columns."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"cannot read the roster: {exc.strerror}", source=path) from None
    except UnicodeDecodeError:
        raise InputError("the roster is not UTF-8 text", source=path) from None
    rows = list(csv.reader(text.splitlines()))
    if not rows or not any(c.strip() for c in rows[0]):
        raise InputError("empty roster; the first line must be the header student_id,name[,...]",
                         source=path)
    header = [h.strip() for h in rows[0]]
    for need in ("student_id", "name"):
        if need not in header:
            raise InputError(f"missing column '{need}' (the header is {','.join(header)})",
                             source=path, key="line 1")
    if len(set(header)) != len(header):
        raise InputError("a column appears twice in the header", source=path, key="line 1",
                         value=",".join(header))
    extra = [h for h in header if h not in ("student_id", "name")]
    for h in extra:
        if h not in ASSIGNABLE:
            raise InputError(f"unknown column; case keys allowed: {', '.join(ASSIGNABLE)}",
                             source=path, key="line 1", value=h)
    students: list[Student] = []
    seen: dict[str, int] = {}
    stems: dict[str, tuple[str, int]] = {}
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise InputError(f"expected {len(header)} fields, found {len(row)}", source=path,
                             key=f"line {lineno}", value=",".join(row))
        rec = dict(zip(header, (c.strip() for c in row), strict=True))
        sid, name = rec["student_id"], rec["name"]
        if not sid:
            raise InputError("empty student_id", source=path, key=f"line {lineno}")
        if sid in seen:
            raise InputError(f"duplicate student_id (first on line {seen[sid]})", source=path,
                             key=f"line {lineno}", value=sid)
        seen[sid] = lineno
        stem = safe_file_stem(sid)
        if stem in stems:
            other, oline = stems[stem]
            raise InputError(f"student ids {other!r} (line {oline}) and {sid!r} give the same "
                             f"file name {stem!r}; make them differ in letters or digits",
                             source=path, key=f"line {lineno}", show_value=False)
        stems[stem] = (sid, lineno)
        fixed = {}
        for h in extra:
            if rec[h] == "":
                continue
            kind = ASSIGNABLE[h]
            try:
                v = kind(float(rec[h])) if kind is int else float(rec[h])
                if kind is int and float(rec[h]) != int(float(rec[h])):
                    raise ValueError
            except ValueError:
                raise InputError(f"must be {'a whole number' if kind is int else 'a number'}",
                                 source=path, key=f"line {lineno}: {h}", value=rec[h]) from None
            fixed[h] = v
        students.append(Student(sid, name, fixed, lineno))
    if not students:
        raise InputError("the roster lists no students", source=path)
    return students


def parse_vary(specs: list[str]) -> dict[str, tuple[float, float]]:
    """``KEY=LOW:HIGH`` items to {key: (low, high)}."""
    out: dict[str, tuple[float, float]] = {}
    for spec in specs or []:
        if "=" not in spec or ":" not in spec.split("=", 1)[1]:
            raise InputError("expected KEY=LOW:HIGH", key="--vary", value=spec)
        key, rng = spec.split("=", 1)
        key = key.strip()
        if key not in ASSIGNABLE:
            raise InputError(f"unknown key; allowed: {', '.join(ASSIGNABLE)}", key="--vary",
                             value=key)
        try:
            lo, hi = (float(v) for v in rng.split(":"))
        except ValueError:
            raise InputError("LOW and HIGH must be numbers", key="--vary", value=spec) from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo:
            raise InputError("need finite LOW <= HIGH", key="--vary", value=spec)
        out[key] = (lo, hi)
    return out


def sensible_round(value: float, kind: type) -> float | int:
    """Round a drawn value as a person would write it: 3 significant digits (whole numbers
    for integer keys)."""
    if kind is int:
        return int(round(value))
    if value == 0:
        return 0.0
    digits = 2 - int(math.floor(math.log10(abs(value))))
    return round(value, max(digits, 0))


def case_with(case: Case, values: dict[str, Any], source: str) -> Case:
    """The case with TOML key paths replaced, validated as a case file would be."""
    raw = copy.deepcopy(case.raw)
    for key, v in values.items():
        table, name = key.split(".", 1)
        raw.setdefault(table, {})
        if name == "rotor_speed_rpm":
            raw[table].pop("omega_rad_s", None)
        if name == "omega_rad_s":
            raw[table].pop("rotor_speed_rpm", None)
        if table == "blade" and "stations" in raw["blade"]:
            raise InputError("a station-table blade has no uniform chord, twist or sections to "
                             "vary", key=key)
        raw[table][name] = v
    return case_from_dict(raw, source=case.path if case.path else source)


# --------------------------------------------------------------------------- generate


@dataclass
class GenerateResult:
    folder: Path
    students: list[Student]
    answers: pd.DataFrame


def generate(case: Case | str, roster: str | Path, outdir: str | Path, *,
             vary: dict[str, tuple[float, float]] | None = None, seed: int = 0,
             sheet: str = "basic", force: bool = False) -> GenerateResult:
    """Write student workbooks, answer keys, answers.csv/.xlsx and manifest.json."""
    if sheet not in SHEETS:
        raise InputError(f"must be one of: {', '.join(SHEETS)}", key="--sheet", value=sheet)
    case = case if isinstance(case, Case) else load_case(case)
    students = read_roster(roster)
    vary = vary or {}
    out = Path(outdir)
    if out.exists() and not out.is_dir():
        raise InputError("is a file, not a folder", source=out)
    if out.exists() and any(out.iterdir()) and not force:
        raise InputError("the output folder is not empty; pass --force to write into it",
                         source=out)
    for sub in ("students", "keys"):
        try:
            (out / sub).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create the output folder: {exc.strerror}",
                             source=out / sub) from None
    rng = np.random.default_rng(seed)
    manifest: dict[str, Any] = {"bem_sheet": __version__, "sheet": SHEETS[sheet],
                                "case": str(case.path) if case.path else case.title,
                                "seed": seed, "vary": {k: list(v) for k, v in vary.items()},
                                "students": {}}
    answer_rows = []
    t2_rows = []
    for st in students:
        values: dict[str, Any] = {}
        for key, (lo, hi) in vary.items():
            drawn = sensible_round(float(rng.uniform(lo, hi)), ASSIGNABLE[key])
            values[key] = drawn
        values.update(st.fixed)  # the roster's own values win (draws stay reproducible)
        st.values = values
        try:
            scase = case_with(case, values, str(roster))
        except InputError as exc:
            raise InputError(f"student {st.student_id!r} (roster line {st.line}): {exc}") from None
        who = {"id": st.student_id, "name": st.name}
        key_path = out / "keys" / f"{st.file_stem}_key.xlsx"
        stu_path = out / "students" / f"{st.file_stem}.xlsx"
        wb, writers, _ = build_workbook(scase, sweep_points=21, student=who)
        save_workbook(wb, key_path, writers, force=True)
        wb, writers, built = build_workbook(scase, sheets=(sheet,), blank=True, student=who)
        bem = built[0]
        _instructions(bem, st, sheet)
        save_workbook(wb, stu_path, writers, force=True)
        manifest["students"][st.student_id] = {
            "name": st.name, "key": f"keys/{key_path.name}", "student": f"students/"
            f"{stu_path.name}", "inputs": values,
            "graded": [{"cell": c, "quantity": q, "section": s} for c, q, s in bem.blanked]}
        res = solve(bem.m.case)
        t3 = res.table3.iloc[0]
        inputs = _inputs_of(bem.m.case)
        answer_rows.append({"student_id": st.student_id, "name": st.name, **inputs,
                            "power_W": t3.power_W, "cp": t3.cp, "ct": t3.ct,
                            "thrust_N": t3.thrust_N, "torque_Nm": t3.torque_Nm})
        t2 = res.table2[["section", "r_m", "a", "a_prime", "phi_deg", "v_rel_m_s", "alpha_deg",
                         "cl", "cd", "cn", "ct", "a_new", "error", "thrust_N", "torque_Nm"]]
        t2_rows.append(t2.assign(student_id=st.student_id, name=st.name))
    answers = pd.DataFrame(answer_rows)
    table2 = pd.concat(t2_rows, ignore_index=True)
    table2 = table2[["student_id", "name", *[c for c in table2.columns
                                             if c not in ("student_id", "name")]]]
    long = answers.merge(table2.rename(columns={"thrust_N": "section_thrust_N",
                                                "torque_Nm": "section_torque_Nm",
                                                "ct": "c_in_plane"}),
                         on=["student_id", "name"])
    with atomic_path(out / "answers.csv", force=True) as tmp:
        long.to_csv(tmp, index=False, float_format="%.10g")
    xwb = openpyxl.Workbook()
    xwb.remove(xwb.active)
    _frame_to_sheet(xwb, "Students", answers)
    _frame_to_sheet(xwb, "Table2", table2)
    with atomic_path(out / "answers.xlsx", force=True) as tmp:
        xwb.save(tmp)
    with atomic_path(out / "manifest.json", force=True) as tmp:
        tmp.write_text(json.dumps(manifest, indent=1), encoding="utf-8")
    return GenerateResult(out, students, answers)


def _frame_to_sheet(wb: openpyxl.Workbook, title: str, df: pd.DataFrame) -> None:
    """A DataFrame as a new sheet."""
    _write_frame(SheetWriter(wb, title), df, 1)


def _write_frame(w: SheetWriter, df: pd.DataFrame, header_row: int) -> None:
    """Header and rows of a DataFrame: numbers as numbers, every text (ids, names) as text."""
    for j, col in enumerate(df.columns):
        w.text(header_row, j + 1, str(col), HEADER_FONT)
    for i, row in enumerate(df.itertuples(index=False)):
        for j, v in enumerate(row):
            _cell(w, header_row + 1 + i, j + 1, v)


def _inputs_of(case: Case) -> dict[str, Any]:
    op, rot, b = case.operating, case.rotor, case.blade
    d = {"wind_speed_m_s": op.wind_speed_m_s, "omega_rad_s": op.omega_rad_s,
         "pitch_deg": op.pitch_deg, "air_density_kg_m3": op.air_density_kg_m3,
         "blades": rot.blades, "tip_radius_m": rot.tip_radius_m, "hub_radius_m": rot.hub_radius_m,
         "sections": b.sections}
    if b.layout == "uniform":
        d["chord_m"] = float(b.chord_m[0])
        d["twist_deg"] = float(b.twist_deg[0])
    return d


def _instructions(bem, st: Student, sheet: str) -> None:
    w = bem.w
    w.text(2, 1, f"Assignment for {st.name} (id {st.student_id}). Fill every shaded cell of "
                 "Table 2 and Table 3 with formulas, using the equations named in the headers "
                 "(Swift 2011, section 5) and your inputs in Table 1.", NOTE_FONT)
    w.text(3, 1, "Find a (and a' on the refined sheet) for each section so that the error column "
                 "is close to zero (Excel: Data > Solver, or iterate a = a_new). Angles are in "
                 "degrees in the table; Excel's SIN, COS, ATAN use radians (RADIANS, DEGREES). "
                 "Save as .xlsx and return this file.", NOTE_FONT)
    w.text(bem.T2_HEAD - 2, 1, "Shaded cells: yours to fill.", NOTE_FONT)


# --------------------------------------------------------------------------- grade


@dataclass
class StudentGrade:
    student_id: str
    name: str
    status: str
    score_pct: float
    correct: int
    graded: int
    note: str = ""
    feedback: pd.DataFrame | None = None


def _read_values(path: Path, recalc_dir: Path) -> tuple[openpyxl.Workbook, str]:
    """The saved values of a workbook, recalculated with LibreOffice when it has formulas
    but no saved values. Raises InputError with the reason when it cannot be read."""
    head = path.read_bytes()[:8]
    if head.startswith(b"\xd0\xcf\x11\xe0"):
        raise InputError("password-protected (encrypted) or legacy .xls workbook; save it "
                         "unprotected as .xlsx", source=path.name)
    if not zipfile.is_zipfile(path):
        raise InputError("unreadable: not an .xlsx file", source=path.name)
    try:
        wb_f = openpyxl.load_workbook(path)
        wb_v = openpyxl.load_workbook(path, data_only=True)
    except Exception as exc:
        raise InputError(f"unreadable workbook ({type(exc).__name__})", source=path.name) from None
    missing = any(c.data_type == "f" and wb_v[ws.title][c.coordinate].value is None
                  for ws in wb_f.worksheets for row in ws.iter_rows() for c in row)
    if not missing:
        return wb_v, ""
    from .libreoffice import recalculate, soffice_path

    if soffice_path() is None:
        return wb_v, ("formulas without saved values, and LibreOffice is not installed to "
                      "recalculate them: those cells count as empty")
    out = recalculate([path], recalc_dir)[0]
    return openpyxl.load_workbook(out, data_only=True), ("formulas had no saved values: "
                                                         "recalculated with LibreOffice")


def _student_id_of(wb: openpyxl.Workbook) -> str | None:
    if "Student_id" not in wb.defined_names:
        return None
    for sheet, ref in wb.defined_names["Student_id"].destinations:
        if sheet in wb.sheetnames:
            v = wb[sheet][ref.replace("$", "")].value
            return None if v is None else str(v)
    return None


_ANGLE = ("phi", "alpha", "Inflow Angle", "Angle of Attack")


def _likely_cause(quantity: str, expected: float, given: float, rtol: float) -> str:
    if expected == 0 or given == 0:
        return ""
    ratio = given / expected
    if math.isclose(ratio, math.pi / 180, rel_tol=10 * rtol):
        return "degrees expected, radians given (use DEGREES())"
    if math.isclose(ratio, 180 / math.pi, rel_tol=10 * rtol):
        if any(a in quantity for a in _ANGLE):
            return "radians expected, degrees given"
        return "an angle in degrees was used where radians were expected (use RADIANS())"
    if math.isclose(ratio, -1.0, rel_tol=10 * rtol):
        return "sign error"
    return ""


def grade_one(key_path: Path, sub_path: Path | None, entry: dict[str, Any], sheet: str,
              rtol: float, recalc_dir: Path) -> StudentGrade:
    sid, name = entry["_id"], entry["name"]
    graded = entry["graded"]
    if sub_path is None:
        return StudentGrade(sid, name, "missing", 0.0, 0, len(graded), "no submission found")
    try:
        sub, note = _read_values(sub_path, recalc_dir)
    except InputError as exc:
        return StudentGrade(sid, name, "unreadable", 0.0, 0, len(graded), str(exc))
    if sheet not in sub.sheetnames:
        return StudentGrade(sid, name, "unrelated", 0.0, 0, len(graded),
                            f"{sub_path.name}: no sheet {sheet!r} (sheets: "
                            f"{', '.join(sub.sheetnames)})")
    key = openpyxl.load_workbook(key_path, data_only=True)
    ks, ss = key[sheet], sub[sheet]
    rows = []
    correct = 0
    first_bad_in_row: dict[int | None, str] = {}
    table2_wrong = False
    for g in graded:
        cell, quantity, section = g["cell"], g["quantity"], g["section"]
        expected = ks[cell].value
        given = ss[cell].value
        status, cause = "correct", ""
        if not isinstance(expected, (int, float)):
            continue
        err_col = quantity.lower().startswith("error")
        if given is None or given == "":
            status = "empty"
        elif isinstance(given, bool) or not isinstance(given, (int, float)):
            status, cause = "wrong", "not a number"
        else:
            scale = 1.0 if err_col else abs(expected)
            status = "correct" if abs(given - expected) <= rtol * max(scale, 1e-12) else "wrong"
        if status == "correct":
            correct += 1
        else:
            # attribute to the first wrong cell upstream in the same row, else look for a
            # recognisable slip (degrees for radians, a sign)
            if section is None and table2_wrong:
                cause = cause or "may follow from the errors in Table 2"
            elif section in first_bad_in_row:
                cause = cause or f"may follow from {first_bad_in_row[section]} in this row"
            elif status == "wrong" and not cause:
                cause = _likely_cause(quantity, float(expected), float(given), rtol)
            first_bad_in_row.setdefault(section, quantity.split(" [")[0])
            table2_wrong = table2_wrong or section is not None
        rows.append({"cell": cell, "quantity": quantity, "section": section,
                     "expected": expected, "given": given, "status": status,
                     "likely_cause": cause})
    n = len(rows)
    fb = pd.DataFrame(rows, columns=["cell", "quantity", "section", "expected", "given",
                                     "status", "likely_cause"])
    return StudentGrade(sid, name, "graded", 100.0 * correct / n if n else 0.0, correct, n,
                        note, fb)


def grade(key_dir: str | Path, submissions_dir: str | Path, report: str | Path = "grades.xlsx",
          *, rtol: float = DEFAULT_RTOL) -> list[StudentGrade]:
    """Grade every submission against its key; write REPORT (.xlsx: Summary plus one feedback
    sheet per student) and REPORT with .csv (the class summary)."""
    key_dir, sub_dir = Path(key_dir), Path(submissions_dir)
    if not (rtol > 0 and math.isfinite(rtol)):
        raise InputError("must be a number > 0", key="--rtol", value=rtol)
    mpath = next((p for p in (key_dir / "manifest.json", key_dir.parent / "manifest.json")
                  if p.is_file()), None)
    if mpath is None:
        raise InputError("no manifest.json here or in the parent folder: give the folder "
                         "that 'bem-sheet assignment' wrote", source=key_dir)
    try:
        manifest = json.loads(mpath.read_text(encoding="utf-8"))
        students = manifest["students"]
        sheet = manifest["sheet"]
    except (ValueError, KeyError) as exc:
        raise InputError(f"not a bem_sheet manifest ({exc})", source=mpath) from None
    if not sub_dir.is_dir():
        raise InputError("no such folder", source=sub_dir)
    report = Path(report)
    if report.suffix.lower() != ".xlsx":
        raise InputError("the report must be an .xlsx file", key="-o", value=str(report))
    base = mpath.parent
    # match submissions to students: by the Student_id in the workbook, else by file name
    by_stem = {safe_file_stem(sid): sid for sid in students}
    found: dict[str, Path] = {}
    extras: list[tuple[str, str]] = []
    for p in sorted(sub_dir.iterdir()):
        if not p.is_file() or p.name.startswith((".", "~$")):
            continue
        sid = None
        if zipfile.is_zipfile(p):
            try:
                sid = _student_id_of(openpyxl.load_workbook(p, read_only=False))
            except Exception:
                sid = None
        if sid not in students:
            stem = p.stem
            for suffix in ("_key", "_submission", "_returned"):
                stem = stem.removesuffix(suffix)
            sid = by_stem.get(stem)
        if sid is None:
            extras.append((p.name, "unrelated: no student id of this class in the workbook or "
                                   "its file name"))
            continue
        if sid in found:
            extras.append((p.name, f"a second file for student {sid!r} ({found[sid].name} "
                                   "was graded)"))
            continue
        found[sid] = p
    results = []
    with tempfile.TemporaryDirectory(prefix="bem_sheet_grade_") as tmp:
        for sid, entry in students.items():
            e = dict(entry, _id=sid)
            results.append(grade_one(base / entry["key"], found.get(sid), e, sheet, rtol,
                                     Path(tmp) / sid.replace("/", "_")))
    _write_grade_report(report, results, extras, rtol)
    return results


def _write_grade_report(report: Path, results: list[StudentGrade],
                        extras: list[tuple[str, str]], rtol: float) -> None:
    summary = pd.DataFrame([{"student_id": r.student_id, "name": r.name, "status": r.status,
                             "score_pct": round(r.score_pct, 2), "correct": r.correct,
                             "graded_cells": r.graded, "note": r.note} for r in results])
    for fname, why in extras:
        summary.loc[len(summary)] = {"student_id": "", "name": "", "status": "unmatched file",
                                     "score_pct": float("nan"), "correct": 0, "graded_cells": 0,
                                     "note": f"{fname}: {why}"}
    wb = openpyxl.Workbook()
    wb.remove(wb.active)
    w = SheetWriter(wb, "Summary")
    w.text(1, 1, f"Class summary (relative tolerance {rtol:g}; error columns: absolute)",
           HEADER_FONT)
    _write_frame(w, summary, 3)
    used: set[str] = {"Summary"}
    for r in results:
        title = _sheet_title(r.student_id, used)
        fw = SheetWriter(wb, title)
        fw.text(1, 1, f"Feedback for {r.name} ({r.student_id}): {r.status}, "
                      f"{r.score_pct:.1f} % ({r.correct} of {r.graded} cells)", HEADER_FONT)
        if r.note:
            fw.text(2, 1, r.note, NOTE_FONT)
        if r.feedback is not None:
            off = r.feedback[r.feedback.status != "correct"]
            fw.text(3, 1, "Cells that are off:" if len(off) else "Every graded cell is correct.",
                    NOTE_FONT)
            _write_frame(fw, off, 4)
    with atomic_path(report, force=True) as tmp:
        wb.save(tmp)
    with atomic_path(report.with_suffix(".csv"), force=True) as tmp:
        summary.to_csv(tmp, index=False)


def _cell(w: SheetWriter, row: int, col: int, v: Any) -> None:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return
    if isinstance(v, (bool, np.bool_)):
        w.number(row, col, bool(v))
    elif isinstance(v, (int, float, np.integer, np.floating)):
        w.number(row, col, float(v) if isinstance(v, (float, np.floating)) else int(v))
    else:
        w.text(row, col, str(v))  # names and ids: always text, never a formula


def _sheet_title(student_id: str, used: set[str]) -> str:
    base = re.sub(r"[\[\]:*?/\\']", "_", student_id).strip() or "student"
    base = base[:28]
    title, k = base, 2
    while title.lower() in {u.lower() for u in used}:
        title = f"{base[:25]}~{k}"
        k += 1
    used.add(title)
    return title
