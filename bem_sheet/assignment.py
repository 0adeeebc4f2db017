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
import io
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
from .errors import BemSheetError, InputError
from .fileio import atomic_path, check_writable, read_text, write_csv
from .workbook import build_workbook
from .xlsx import HEADER_FONT, NOTE_FONT, SheetWriter, clean_text, save_workbook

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


#: Characters a student id may not hold: control characters (tab, newline, bell, ...).
_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def read_roster(path: str | Path) -> list[Student]:
    """Read ROSTER.csv: ``student_id,name`` and optional case-key columns.

    UTF-8 with or without Excel's byte-order mark. Fields are trimmed of spaces only, so a
    tab that hides a leading ``=`` stays visible (and is neutralised on output). Control
    characters in a name are replaced by U+FFFD; in a student id they are an error.
    """
    path = Path(path)
    text = read_text(path, "the roster")
    try:  # quoted fields may hold line breaks: parse the text, not its lines
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise InputError(f"not a valid CSV file ({exc})", source=path) from None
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
        rec = dict(zip(header, (c.strip(" ") for c in row), strict=True))
        sid, name = rec["student_id"].strip(), clean_text(rec["name"])
        if not sid:
            raise InputError("empty student_id", source=path, key=f"line {lineno}")
        if _CONTROL.search(sid):
            raise InputError("a student_id may not hold control characters (tab, newline, ...)",
                             source=path, key=f"line {lineno}", value=sid)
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
            if rec[h].strip() == "":
                continue
            kind = ASSIGNABLE[h]
            try:
                v = kind(float(rec[h])) if kind is int else float(rec[h])
                if kind is int and float(rec[h]) != int(float(rec[h])):
                    raise ValueError
            except (ValueError, OverflowError):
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
    rng = np.random.default_rng(seed)
    manifest: dict[str, Any] = {"bem_sheet": __version__, "sheet": SHEETS[sheet],
                                "case": str(case.path) if case.path else case.title,
                                "seed": seed, "vary": {k: list(v) for k, v in vary.items()},
                                "students": {}}
    answer_rows = []
    t2_rows = []
    # every student's case first: a bad value stops the run before any file is written
    cases: list[Case] = []
    for st in students:
        values: dict[str, Any] = {}
        for key, (lo, hi) in vary.items():
            drawn = sensible_round(float(rng.uniform(lo, hi)), ASSIGNABLE[key])
            values[key] = drawn
        values.update(st.fixed)  # the roster's own values win (draws stay reproducible)
        st.values = values
        try:
            cases.append(case_with(case, values, str(roster)))
        except InputError as exc:
            raise InputError(f"student {st.student_id!r} (roster line {st.line}): {exc}") from None
    for sub in ("students", "keys"):
        try:
            (out / sub).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create the output folder: {exc.strerror}",
                             source=out / sub) from None
    for st, scase in zip(students, cases, strict=True):
        values = st.values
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
    write_csv(long, out / "answers.csv", float_format="%.10g")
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

#: Limits on one returned workbook, checked on the file and its zip directory before
#: anything is decompressed or parsed (a "zip bomb" is refused, never expanded). An
#: .xlsx is a zip of XML parts; a course workbook is well under 1 MB of XML.
MAX_SUBMISSION_BYTES = 20 * 2**20  # the file on disk
MAX_ARCHIVE_MEMBERS = 1000  # parts in the zip
MAX_PART_BYTES = 50 * 2**20  # one part, uncompressed
MAX_TOTAL_BYTES = 100 * 2**20  # all parts, uncompressed
MAX_COMPRESSION_RATIO = 100.0  # uncompressed / compressed, for parts over RATIO_FLOOR_BYTES
RATIO_FLOOR_BYTES = 2**20
_OLE_MAGIC = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
_ZIP_MAGIC = b"PK\x03\x04"
#: File suffixes graded (any letter case); other files in the folder are reported.
WORKBOOK_SUFFIXES = (".xlsx", ".xlsm")
#: Copy marks that file managers and course sites add: "s025 (1)", "s025 - Copy", "s025-2".
_COPY_MARK = re.compile(r"(\s*\(\d+\)|\s*-\s*copy(\s*\(\d+\))?|\s+copy)$", re.I)
_CELL = re.compile(r"^[A-Z]{1,3}[1-9]\d{0,6}$")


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
    file: str = ""


@dataclass
class Submission:
    """One returned file, checked and parsed once.

    ``values`` is the workbook's saved values (None when the file cannot be graded, with
    the reason in ``problem``); ``unsaved`` counts formula cells without a saved value.
    """

    path: Path
    values: openpyxl.Workbook | None = None
    stored_id: str | None = None
    unsaved: int = 0
    problem: str = ""


def check_archive(path: Path) -> str:
    """Why ``path`` cannot be a gradable workbook ("" when it can), from its first 8 bytes
    and its zip directory only (limits above)."""
    try:
        size = path.stat().st_size
        with path.open("rb") as fh:
            head = fh.read(8)
    except OSError as exc:
        return f"unreadable: {exc.strerror}"
    if head.startswith(_OLE_MAGIC):
        return ("password-protected (encrypted) or legacy .xls workbook; save it unprotected "
                "as .xlsx")
    if not head.startswith(_ZIP_MAGIC):
        return "unreadable: not an .xlsx file"
    if size > MAX_SUBMISSION_BYTES:
        return (f"refused: the file is {size / 2**20:.1f} MiB, over the limit of "
                f"{MAX_SUBMISSION_BYTES / 2**20:.0f} MiB")
    try:
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        return f"unreadable: damaged .xlsx archive ({exc})"
    if len(infos) > MAX_ARCHIVE_MEMBERS:
        return f"refused: the archive holds {len(infos)} parts (limit {MAX_ARCHIVE_MEMBERS})"
    total = 0
    for info in infos:
        total += info.file_size
        if info.file_size > MAX_PART_BYTES:
            return (f"refused: part {info.filename!r} expands to {info.file_size / 2**20:.0f} MiB "
                    f"(limit {MAX_PART_BYTES / 2**20:.0f} MiB per part)")
        if info.file_size > RATIO_FLOOR_BYTES and \
                info.file_size > MAX_COMPRESSION_RATIO * max(info.compress_size, 1):
            ratio = info.file_size / max(info.compress_size, 1)
            return (f"refused: part {info.filename!r} expands {ratio:.0f}-fold (limit "
                    f"{MAX_COMPRESSION_RATIO:.0f}), as archive bombs do")
    if total > MAX_TOTAL_BYTES:
        return (f"refused: the archive expands to {total / 2**20:.0f} MiB (limit "
                f"{MAX_TOTAL_BYTES / 2**20:.0f} MiB)")
    return ""


_C_ELEMENT = re.compile(rb"<(?:\w+:)?c\b([^>]*?)(/>|>(.*?)</(?:\w+:)?c>)", re.S)
_HAS_FORMULA = re.compile(rb"<(?:\w+:)?f\b")
_HAS_VALUE = re.compile(rb"<(?:\w+:)?v>[^<]+</(?:\w+:)?v>|<(?:\w+:)?is>")


def unsaved_formulas(path: Path) -> int:
    """Formula cells with no saved value, counted over the cells the sheets store (never the
    whole used range: one cell at XFD1048576 costs nothing)."""
    count = 0
    with zipfile.ZipFile(path) as z:
        for info in z.infolist():
            if not (info.filename.startswith("xl/worksheets/") and info.filename.endswith(".xml")):
                continue
            xml = z.read(info)
            for m in _C_ELEMENT.finditer(xml):
                body = m.group(3) or b""
                if _HAS_FORMULA.search(body) and not _HAS_VALUE.search(body):
                    count += 1
    return count


def read_submission(path: Path) -> Submission:
    """Check a returned file and parse it once (saved values and the stored student id)."""
    sub = Submission(path)
    sub.problem = check_archive(path)
    if sub.problem:
        return sub
    try:
        with path.open("rb") as fh:  # a file object: openpyxl then ignores the suffix's case
            sub.values = openpyxl.load_workbook(fh, data_only=True)
        sub.unsaved = unsaved_formulas(path)
    except Exception as exc:  # openpyxl raises many kinds for a damaged file
        sub.values = None
        sub.problem = f"unreadable workbook ({type(exc).__name__})"
        return sub
    sub.stored_id = _student_id_of(sub.values)
    return sub


def recalculated(sub: Submission, workdir: Path) -> tuple[openpyxl.Workbook | None, str]:
    """The submission's values, recalculated by LibreOffice when formulas lack saved values.

    The file is copied into a private folder under a fixed name first, so neither its name
    nor the student id ever becomes part of a path LibreOffice writes to.
    """
    if not sub.unsaved:
        return sub.values, ""
    from .libreoffice import recalculate, soffice_path

    if soffice_path() is None:
        return sub.values, ("formulas without saved values, and LibreOffice is not installed to "
                            "recalculate them: those cells count as empty")
    private = Path(tempfile.mkdtemp(prefix="sub_", dir=workdir))
    src = private / ("submission" + sub.path.suffix.lower())
    src.write_bytes(sub.path.read_bytes())
    out = recalculate([src], private / "out")[0]
    problem = check_archive(out)
    if problem:
        return None, f"after recalculation with LibreOffice: {problem}"
    with out.open("rb") as fh:
        wb = openpyxl.load_workbook(fh, data_only=True)
    return wb, "formulas had no saved values: recalculated with LibreOffice"


def _student_id_of(wb: openpyxl.Workbook) -> str | None:
    if "Student_id" not in wb.defined_names:
        return None
    try:
        for sheet, ref in wb.defined_names["Student_id"].destinations:
            if sheet in wb.sheetnames:
                v = wb[sheet][ref.replace("$", "").split(":")[0]].value
                return None if v is None else str(v)
    except (ValueError, KeyError, AttributeError):
        return None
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


def answered_cells(wb: openpyxl.Workbook | None, sheet: str, graded: list[dict[str, Any]]) -> int:
    """How many graded cells hold something (a value, or a formula awaiting recalculation)."""
    if wb is None or sheet not in wb.sheetnames:
        return 0
    ws = wb[sheet]
    return sum(ws[g["cell"]].value not in (None, "") for g in graded)


def grade_values(key: openpyxl.Workbook, sub: openpyxl.Workbook, entry: dict[str, Any],
                 sheet: str, rtol: float) -> tuple[int, pd.DataFrame]:
    """Compare every graded cell: (cells correct, feedback table)."""
    ks, ss = key[sheet], sub[sheet]
    rows = []
    correct = 0
    first_bad_in_row: dict[int | None, str] = {}
    table2_wrong = False
    for g in entry["graded"]:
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
        elif not math.isfinite(given):
            status, cause = "wrong", "not a finite number"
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
                     "expected": expected, "given": given if not isinstance(given, str)
                     else given[:200], "status": status, "likely_cause": cause})
    fb = pd.DataFrame(rows, columns=["cell", "quantity", "section", "expected", "given",
                                     "status", "likely_cause"])
    return correct, fb


def grade_one(key_path: Path, sub: Submission | None, entry: dict[str, Any], sheet: str,
              rtol: float, workdir: Path, note: str = "") -> StudentGrade:
    """Grade one student's chosen submission; every failure is a status, never an exception."""
    sid, name = entry["_id"], entry["name"]
    n_graded = len(entry["graded"])

    def result(status: str, why: str, **kw: Any) -> StudentGrade:
        text = "; ".join(t for t in (why, note) if t)
        return StudentGrade(sid, name, status, kw.pop("score", 0.0), kw.pop("correct", 0),
                            kw.pop("graded", n_graded), text, file=sub.path.name if sub else "",
                            **kw)

    if sub is None:
        return result("missing", "no submission found")
    if sub.values is None:
        return result("unreadable" if not sub.problem.startswith("refused") else "refused",
                      f"{sub.path.name}: {sub.problem}")
    if sheet not in sub.values.sheetnames:
        return result("unrelated", f"{sub.path.name}: no sheet {sheet!r} (sheets: "
                                   f"{', '.join(sub.values.sheetnames)[:200]})")
    try:
        with key_path.open("rb") as fh:
            key = openpyxl.load_workbook(fh, data_only=True)
    except (OSError, zipfile.BadZipFile, KeyError, ValueError) as exc:
        return result("no key", f"the answer key {key_path.name} cannot be read "
                                f"({getattr(exc, 'strerror', None) or type(exc).__name__}): "
                                "regenerate it with 'bem-sheet assignment'")
    if sheet not in key.sheetnames:
        return result("no key", f"the answer key {key_path.name} has no sheet {sheet!r}")
    try:
        values, how = recalculated(sub, workdir)
    except BemSheetError as exc:
        return result("unreadable", f"{sub.path.name}: recalculation failed ({exc})")
    if values is None:
        return result("refused", f"{sub.path.name}: {how}")
    correct, fb = grade_values(key, values, entry, sheet, rtol)
    n = len(fb)
    return result("graded", how, score=100.0 * correct / n if n else 0.0, correct=correct,
                  graded=n, feedback=fb)


def read_manifest(mpath: Path) -> tuple[str, dict[str, dict[str, Any]]]:
    """The graded sheet and the students of a manifest.json, checked: (sheet, students)."""
    try:
        manifest = json.loads(read_text(mpath, "the manifest"))
    except ValueError as exc:
        raise InputError(f"not valid JSON ({exc})", source=mpath) from None

    def bad(key: str, why: str) -> InputError:
        return InputError(f"{why}; not a manifest written by 'bem-sheet assignment'",
                          source=mpath, key=key)

    if not isinstance(manifest, dict):
        raise bad("(top level)", "must be a JSON object")
    sheet = manifest.get("sheet")
    if sheet not in SHEETS.values():
        raise bad("sheet", f"must be one of {', '.join(SHEETS.values())}")
    students = manifest.get("students")
    if not isinstance(students, dict) or not students:
        raise bad("students", "must be a non-empty object of student ids")
    base = mpath.parent.resolve()
    for sid, e in students.items():
        where = f"students.{sid}"
        if not isinstance(e, dict):
            raise bad(where, "must be an object")
        if not isinstance(e.get("name", ""), str):
            raise bad(f"{where}.name", "must be text")
        e.setdefault("name", "")
        key = e.get("key")
        if not isinstance(key, str) or not (base / key).resolve().is_relative_to(base):
            raise bad(f"{where}.key", "must be a file path inside the assignment folder")
        graded = e.get("graded")
        if not isinstance(graded, list) or not all(
                isinstance(g, dict) and isinstance(g.get("cell"), str) and _CELL.match(g["cell"])
                and isinstance(g.get("quantity"), str)
                and (g.get("section") is None or isinstance(g.get("section"), int))
                for g in graded):
            raise bad(f"{where}.graded", "must be a list of {cell, quantity, section}")
    return sheet, students


def _id_from_name(name: str, by_stem: dict[str, str]) -> str | None:
    """The student whose file name this is: the stem less copy marks and _key/_submission/
    _returned suffixes, compared with the students' file stems (exactly, then ignoring case)."""
    stem = Path(name).stem
    for _ in range(3):
        stem = _COPY_MARK.sub("", stem)
        for suffix in ("_key", "_submission", "_returned"):
            stem = stem.removesuffix(suffix)
    if stem in by_stem:
        return by_stem[stem]
    folded = [sid for s, sid in by_stem.items() if s.casefold() == stem.casefold()]
    return folded[0] if len(folded) == 1 else None


def grade(key_dir: str | Path, submissions_dir: str | Path, report: str | Path = "grades.xlsx",
          *, rtol: float = DEFAULT_RTOL, force: bool = False) -> list[StudentGrade]:
    """Grade every submission against its key; write REPORT (.xlsx: Summary plus one feedback
    sheet per student) and REPORT with .csv (the class summary).

    Matching (stated in the README): a file belongs to the student whose id is stored in it
    (the About sheet's Student_id), else to the student its file name names (copy marks
    such as " (1)" ignored). A file named for one student that holds another's id is
    graded for the stored id, and the conflict is noted on both students' rows. When
    several files belong to one student, the one graded is, in this order: the one whose
    name and stored id agree, the one with more graded cells filled in, the first by
    name; the others are listed in the note and in the summary as duplicates.
    """
    key_dir, sub_dir = Path(key_dir), Path(submissions_dir)
    if not (rtol > 0 and math.isfinite(rtol)):
        raise InputError("must be a number > 0", key="--rtol", value=rtol)
    report = Path(report)
    if report.suffix.lower() != ".xlsx":
        raise InputError("the report must be an .xlsx file", key="-o", value=str(report))
    csv_path = report.with_suffix(".csv")
    for p in (report, csv_path):
        check_writable(p, force=force)
    mpath = next((p for p in (key_dir / "manifest.json", key_dir.parent / "manifest.json")
                  if p.is_file()), None)
    if mpath is None:
        raise InputError("no manifest.json here or in the parent folder: give the folder "
                         "that 'bem-sheet assignment' wrote", source=key_dir)
    sheet, students = read_manifest(mpath)
    if not sub_dir.is_dir():
        raise InputError("no such folder", source=sub_dir)
    base = mpath.parent
    by_stem = {safe_file_stem(sid): sid for sid in students}
    claims: dict[str, list[tuple[Submission, bool]]] = {sid: [] for sid in students}
    notes: dict[str, list[str]] = {sid: [] for sid in students}
    extras: list[tuple[str, str]] = []
    for p in sorted(sub_dir.iterdir(), key=lambda q: q.name):
        if p.name.startswith((".", "~$")) or not p.is_file():
            continue  # hidden files, editors' lock files, folders
        named = _id_from_name(p.name, by_stem)
        if p.suffix.lower() not in WORKBOOK_SUFFIXES:
            if named is None:
                extras.append((p.name, "unrelated: not an .xlsx workbook"))
                continue
        sub = read_submission(p)
        stored = sub.stored_id if sub.stored_id in students else None
        sid = stored or named
        if sid is None:
            why = sub.problem or ("unrelated: no student id of this class in the workbook or its "
                                  "file name")
            extras.append((p.name, why))
            continue
        if stored and named and stored != named:
            notes[stored].append(f"{p.name} is named for student {named!r} but holds the "
                                 f"workbook of {stored!r}: graded for {stored!r}")
            notes[named].append(f"{p.name}, named for you, holds the workbook of student "
                                f"{stored!r} and was graded for them")
        elif sub.stored_id and not stored:
            notes[sid].append(f"{p.name} stores the id {sub.stored_id[:60]!r}, not of this class: "
                              "matched by its file name")
        consistent = (stored is not None and (named is None or named == stored)) or \
            (stored is None and sub.stored_id is None)
        claims[sid].append((sub, consistent))
    results = []
    with tempfile.TemporaryDirectory(prefix="bem_sheet_grade_") as tmp:
        for sid, entry in students.items():
            e = dict(entry, _id=sid)
            cands = claims[sid]
            chosen = None
            if cands:
                ranked = sorted(cands, key=lambda c: (not c[1], -answered_cells(
                    c[0].values, sheet, entry["graded"]), c[0].path.name))
                chosen = ranked[0][0]
                for other, _ in ranked[1:]:
                    n = answered_cells(other.values, sheet, entry["graded"])
                    notes[sid].append(f"duplicate: {other.path.name} ({n} graded cells filled) "
                                      f"was not graded; {chosen.path.name} was")
                    extras.append((other.path.name, f"duplicate for student {sid!r}: "
                                                    f"{chosen.path.name} was graded"))
            r = grade_one(base / entry["key"], chosen, e, sheet, rtol, Path(tmp),
                          note="; ".join(notes[sid]))
            results.append(r)
    _write_grade_report(report, csv_path, results, extras, rtol, force)
    return results


def _write_grade_report(report: Path, csv_path: Path, results: list[StudentGrade],
                        extras: list[tuple[str, str]], rtol: float, force: bool) -> None:
    summary = pd.DataFrame([{"student_id": r.student_id, "name": r.name, "status": r.status,
                             "score_pct": round(r.score_pct, 2), "correct": r.correct,
                             "graded_cells": r.graded, "file": r.file, "note": r.note}
                            for r in results])
    for fname, why in extras:
        summary.loc[len(summary)] = {"student_id": "", "name": "", "status": "unmatched file",
                                     "score_pct": float("nan"), "correct": 0, "graded_cells": 0,
                                     "file": fname, "note": f"{fname}: {why}"}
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
    with atomic_path(report, force=force) as tmp:
        wb.save(tmp)
    write_csv(summary, csv_path, force=force)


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
    base = clean_text(re.sub(r"[\[\]:*?/\\']", "_", student_id)).replace("\ufffd", "_").strip()
    base = base.strip("'") or "student"
    base = base[:28]
    title, k = base, 2
    while title.lower() in {u.lower() for u in used}:
        title = f"{base[:25]}~{k}"
        k += 1
    used.add(title)
    return title
