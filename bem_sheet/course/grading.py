"""Grading returned workbooks against their answer keys (see the README's grading rules).

``grade`` reads returned workbooks (the values the student's spreadsheet saved;
recalculated with LibreOffice where a file has formulas but no saved values), matches
each to its key by the student id stored in the workbook or its file name, compares
every graded cell with a relative tolerance, and writes per-student feedback and a
class summary. One bad file never stops the class: every problem is a status.
"""

from __future__ import annotations

import json
import math
import re
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import openpyxl
import pandas as pd
from openpyxl.utils import get_column_letter
from openpyxl.utils.cell import coordinate_to_tuple

from ..errors import BemSheetError, InputError
from ..inputs.fileio import atomic_path, check_writable, read_text, write_csv
from ..progress import iterate
from ..sheets.cells import HEADER_FONT, NOTE_FONT, SheetWriter, clean_text
from .assignment import DEFAULT_RTOL, SHEETS, write_frame
from .roster import safe_file_stem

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
    """One student's grade: status (graded, missing, unreadable, unrelated), score (%),
    cells correct of graded, a note, the per-cell feedback and the file graded."""

    student_id: str
    name: str
    status: str
    score_pct: float
    correct: int
    graded: int
    note: str = ""
    feedback: pd.DataFrame | None = None
    file: str = ""


#: Limits on LibreOffice recalculating one submission (setrlimit in its process, and a
#: wall-clock timeout): a course workbook needs about 200 MiB and 2 s of CPU; a formula
#: that asks for more (SUMPRODUCT over a 12000 x 12000 array needs gigabytes) is refused.
RECALC_ADDRESS_SPACE_BYTES = 1024 * 2**20
RECALC_CPU_SECONDS = 30
RECALC_TIMEOUT_S = 90.0


def recalc_limits() -> Any:
    """The :class:`~bem_sheet.sheets.libreoffice.Limits` of one recalculation (read from the
    module constants at call time, so they can be changed)."""
    from ..sheets.libreoffice import Limits

    return Limits(RECALC_ADDRESS_SPACE_BYTES, RECALC_CPU_SECONDS, RECALC_TIMEOUT_S)


class Values:
    """The saved values of one workbook that grading reads: its sheet names and, of the
    graded sheet, the cells in the graded cells' bounding box (never the whole used range)."""

    def __init__(self, sheetnames: list[str], cells: dict[str, dict[str, Any]]) -> None:
        self.sheetnames = sheetnames
        self.cells = cells

    def get(self, sheet: str, ref: str) -> Any:
        return self.cells.get(sheet, {}).get(ref)


@dataclass
class Submission:
    """One returned file, checked and parsed once.

    ``values`` is the workbook's saved values (None when the file cannot be graded, with
    the reason in ``problem``); ``unsaved`` counts formula cells without a saved value and
    ``pending`` lists them per sheet (they count as filled: LibreOffice computes them).
    """

    path: Path
    values: Values | None = None
    stored_id: str | None = None
    unsaved: int = 0
    problem: str = ""
    pending: dict[str, set[str]] = field(default_factory=dict)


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
_REF = re.compile(rb'\br="([A-Z]{1,3}[0-9]{1,7})"')


def pending_formulas(path: Path) -> dict[str, set[str]]:
    """Formula cells with no saved value, per worksheet part: {part name: {cell refs}},
    over the cells the sheets store (never the whole used range: one cell at XFD1048576
    costs nothing)."""
    out: dict[str, set[str]] = {}
    with zipfile.ZipFile(path) as z:
        for info in z.infolist():
            if not (info.filename.startswith("xl/worksheets/") and info.filename.endswith(".xml")):
                continue
            xml = z.read(info)
            refs = out.setdefault(info.filename, set())
            for m in _C_ELEMENT.finditer(xml):
                body = m.group(3) or b""
                if _HAS_FORMULA.search(body) and not _HAS_VALUE.search(body):
                    ref = _REF.search(m.group(1))
                    refs.add(ref.group(1).decode("ascii") if ref else f"?{len(refs)}")
    return out


def unsaved_formulas(path: Path) -> int:
    """How many formula cells have no saved value (see :func:`pending_formulas`)."""
    return sum(len(v) for v in pending_formulas(path).values())


def _bounds(refs: list[str]) -> tuple[int, int, int, int] | None:
    """(min_row, max_row, min_col, max_col) of cell references, None for none."""
    if not refs:
        return None
    rc = [coordinate_to_tuple(r) for r in refs]
    rows, cols = [r for r, _ in rc], [c for _, c in rc]
    return min(rows), max(rows), min(cols), max(cols)


def read_values(fh: Any, sheet: str | None, refs: list[str]
                ) -> tuple[Values, str | None, dict[str, str]]:
    """Read a workbook (file object) once, read-only and values only: (the values of
    ``refs`` on ``sheet``, the stored student id, {sheet title: its part name})."""
    wb = openpyxl.load_workbook(fh, read_only=True, data_only=True)
    try:
        names = list(wb.sheetnames)
        parts = {}
        for ws in wb.worksheets:
            part = getattr(ws, "_worksheet_path", None)
            if isinstance(part, str):
                parts[ws.title] = part.lstrip("/")
        cells: dict[str, dict[str, Any]] = {}
        box = _bounds(refs)
        if sheet is not None and sheet in names and box is not None:
            want = set(refs)
            got: dict[str, Any] = {}
            r0, r1, c0, c1 = box
            for i, row in enumerate(wb[sheet].iter_rows(min_row=r0, max_row=r1, min_col=c0,
                                                        max_col=c1, values_only=True)):
                for j, v in enumerate(row):
                    ref = f"{get_column_letter(c0 + j)}{r0 + i}"
                    if ref in want:
                        got[ref] = v
            cells[sheet] = got
        stored = _student_id_of(wb)
    finally:
        wb.close()
    return Values(names, cells), stored, parts


def read_submission(path: Path, sheet: str | None = None,
                    refs: list[str] | None = None) -> Submission:
    """Check a returned file and parse it once (the saved values of ``refs`` on ``sheet``,
    the stored student id, and which formulas have no saved value)."""
    sub = Submission(path)
    sub.problem = check_archive(path)
    if sub.problem:
        return sub
    try:
        with path.open("rb") as fh:  # a file object: openpyxl then ignores the suffix's case
            sub.values, sub.stored_id, parts = read_values(fh, sheet, refs or [])
        pending = pending_formulas(path)
    except Exception as exc:  # openpyxl raises many kinds for a damaged file
        sub.values = None
        sub.problem = f"unreadable workbook ({type(exc).__name__})"
        return sub
    sub.unsaved = sum(len(v) for v in pending.values())
    sub.pending = {title: pending.get(part, set()) for title, part in parts.items()}
    return sub


def recalculated(sub: Submission, workdir: Path, sheet: str | None = None,
                 refs: list[str] | None = None) -> tuple[Values | None, str]:
    """The submission's values, recalculated by LibreOffice when formulas lack saved values.

    The file is copied into a private folder under a fixed name first, so neither its name
    nor the student id ever becomes part of a path LibreOffice writes to. LibreOffice runs
    under :func:`recalc_limits`; a file that hits one is refused (values None, the reason).
    """
    if not sub.unsaved:
        return sub.values, ""
    from ..sheets.libreoffice import LimitExceeded, recalculate, soffice_path

    if soffice_path() is None:
        return sub.values, ("formulas without saved values, and LibreOffice is not installed to "
                            "recalculate them: those cells count as empty")
    private = Path(tempfile.mkdtemp(prefix="sub_", dir=workdir))
    src = private / ("submission" + sub.path.suffix.lower())
    src.write_bytes(sub.path.read_bytes())
    limits = recalc_limits()
    try:
        out = recalculate([src], private / "out", limits=limits)[0]
    except LimitExceeded as exc:
        return None, f"refused: recalculating it, {exc} (limits: {limits.describe()})"
    problem = check_archive(out)
    if problem:
        return None, f"after recalculation with LibreOffice: {problem}"
    with out.open("rb") as fh:
        values, _, _ = read_values(fh, sheet, refs or [])
    return values, "formulas had no saved values: recalculated with LibreOffice"


def _student_id_of(wb: openpyxl.Workbook) -> str | None:
    if "Student_id" not in wb.defined_names:
        return None
    try:
        for sheet, ref in wb.defined_names["Student_id"].destinations:
            if sheet in wb.sheetnames:
                v = wb[sheet][ref.replace("$", "").split(":")[0]].value
                return None if v is None else str(v)
    except (ValueError, KeyError, AttributeError, TypeError):
        return None
    return None


_ANGLE = ("phi", "alpha", "Inflow Angle", "Angle of Attack")


def _likely_cause(quantity: str, expected: float, given: float, rtol: float,
                  radius: float | None = None) -> str:
    if expected == 0 or given == 0:
        return ""
    ratio = given / expected
    if radius and radius != 1.0:
        if math.isclose(ratio, 1.0 / radius, rel_tol=10 * rtol):
            return "r/R used where the radius r (m) was expected"
        if math.isclose(ratio, radius, rel_tol=10 * rtol):
            return "the radius r (m) used where r/R was expected"
    if math.isclose(ratio, math.pi / 180, rel_tol=10 * rtol):
        return "degrees expected, radians given (use DEGREES())"
    if math.isclose(ratio, 180 / math.pi, rel_tol=10 * rtol):
        if any(a in quantity for a in _ANGLE):
            return "radians expected, degrees given"
        return "an angle in degrees was used where radians were expected (use RADIANS())"
    if math.isclose(ratio, -1.0, rel_tol=10 * rtol):
        return "sign error"
    return ""


def answered_cells(sub: Submission | None, sheet: str, graded: list[dict[str, Any]]) -> int:
    """How many graded cells hold something: a saved value, or a formula without a saved
    value (it counts as filled: LibreOffice computes it before grading)."""
    if sub is None or sub.values is None or sheet not in sub.values.sheetnames:
        return 0
    pending = sub.pending.get(sheet, set())
    return sum(sub.values.get(sheet, g["cell"]) not in (None, "") or g["cell"] in pending
               for g in graded)


def grade_values(expected_of: Any, sub: Values, entry: dict[str, Any], sheet: str,
                 rtol: float) -> tuple[int, pd.DataFrame]:
    """Compare every graded cell: (cells correct, feedback table). ``expected_of(cell)`` is
    the key's value of a cell."""
    rows = []
    correct = 0
    first_bad_in_row: dict[int | None, str] = {}
    table2_wrong = False
    for g in entry["graded"]:
        cell, quantity, section = g["cell"], g["quantity"], g["section"]
        expected = expected_of(cell)
        given = sub.get(sheet, cell)
        status, cause = "correct", ""
        if isinstance(expected, bool) or not isinstance(expected, (int, float)):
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
                cause = _likely_cause(quantity, float(expected), float(given), rtol,
                                      entry.get("tip_radius_m"))
            first_bad_in_row.setdefault(section, quantity.split(" [")[0])
            table2_wrong = table2_wrong or section is not None
        rows.append({"cell": cell, "quantity": quantity, "section": section,
                     "expected": expected, "given": given if not isinstance(given, str)
                     else given[:200], "status": status, "likely_cause": cause})
    fb = pd.DataFrame(rows, columns=["cell", "quantity", "section", "expected", "given",
                                     "status", "likely_cause"])
    return correct, fb


def _key_values(key_path: Path, entry: dict[str, Any], sheet: str) -> tuple[Any, str]:
    """How to look up the key's value of a graded cell, or why the key cannot be used.

    A manifest written by this version records each graded cell's value (the key's cached
    value, also in answers.csv): the key file must then be present and a sound archive, and
    is not parsed. An older manifest: the key's cells are read (read-only, values only)."""
    graded = entry["graded"]
    problem = check_archive(key_path) if key_path.exists() else "missing"
    if problem:
        return None, problem
    if graded and all("expected" in g for g in graded):
        table = {g["cell"]: g["expected"] for g in graded}
        return table.get, ""
    try:
        with key_path.open("rb") as fh:
            values, _, _ = read_values(fh, sheet, [g["cell"] for g in graded])
    except Exception as exc:  # a damaged key: every kind openpyxl raises
        return None, getattr(exc, "strerror", None) or type(exc).__name__
    if sheet not in values.sheetnames:
        return None, f"no sheet {sheet!r}"
    return (lambda cell: values.get(sheet, cell)), ""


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
    expected_of, problem = _key_values(key_path, entry, sheet)
    if expected_of is None:
        return result("no key", f"the answer key {key_path.name} cannot be read ({problem}): "
                                "regenerate it with 'bem-sheet assignment'")
    refs = [g["cell"] for g in entry["graded"]]
    try:
        values, how = recalculated(sub, workdir, sheet, refs)
    except BemSheetError as exc:
        return result("unreadable", f"{sub.path.name}: recalculation failed ({exc})")
    except Exception as exc:  # the recalculated file is LibreOffice's, but read it warily
        return result("unreadable", f"{sub.path.name}: recalculated file unreadable "
                                    f"({type(exc).__name__})")
    if values is None:
        return result("refused", f"{sub.path.name}: {how}")
    correct, fb = grade_values(expected_of, values, entry, sheet, rtol)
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
        radius = e.get("tip_radius_m")
        if radius is not None and not (isinstance(radius, (int, float))
                                       and not isinstance(radius, bool)
                                       and math.isfinite(radius) and radius > 0):
            raise bad(f"{where}.tip_radius_m", "must be a number > 0")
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

    ``key_dir`` is the folder :func:`bem_sheet.course.assignment.generate` wrote,
    ``submissions_dir`` the returned workbooks; a value is correct within the relative
    tolerance ``rtol`` (-); ``force`` replaces an existing report. Returns one
    :class:`StudentGrade` per student of the manifest.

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
    graded_refs = sorted({g["cell"] for e in students.values() for g in e["graded"]})
    claims: dict[str, list[tuple[Submission, bool]]] = {sid: [] for sid in students}
    notes: dict[str, list[str]] = {sid: [] for sid in students}
    extras: list[tuple[str, str]] = []
    for p in iterate(sorted(sub_dir.iterdir(), key=lambda q: q.name), "reading submissions",
                     unit="files"):
        if p.name.startswith((".", "~$")) or not p.is_file():
            continue  # hidden files, editors' lock files, folders
        named = _id_from_name(p.name, by_stem)
        if p.suffix.lower() not in WORKBOOK_SUFFIXES:
            if named is None:
                extras.append((p.name, "unrelated: not an .xlsx workbook"))
                continue
        sub = read_submission(p, sheet, graded_refs)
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
        for sid, entry in iterate(students.items(), "grading", unit="students"):
            e = dict(entry, _id=sid)
            cands = claims[sid]
            chosen = None
            if cands:
                ranked = sorted(cands, key=lambda c: (not c[1], -answered_cells(
                    c[0], sheet, entry["graded"]), c[0].path.name))
                chosen = ranked[0][0]
                for other, _ in ranked[1:]:
                    n = answered_cells(other, sheet, entry["graded"])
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
    write_frame(w, summary, 3)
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
            write_frame(fw, off, 4)
    with atomic_path(report, force=force) as tmp:
        wb.save(tmp)
    write_csv(summary, csv_path, force=force)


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
