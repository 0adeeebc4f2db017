"""An instructor's template workbook: opened safely, checked, and its named cells filled."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path
from typing import Any

from openpyxl import Workbook, load_workbook
from openpyxl.cell.cell import MergedCell
from openpyxl.utils.cell import column_index_from_string

from .._version import __version__
from ..errors import InputError
from ..inputs.archive import require_archive
from ..inputs.fileio import FORMULA_TRIGGERS
from ..model.case import Case
from .cells import clean_text
from .style import mark_template_workbook

#: The sheet of a template that holds its named cells, and those names.
TEMPLATE_SHEET = "Cover"
TEMPLATE_NAMES = ("Cover_case_title", "Cover_generated")
#: Every sheet bem_sheet writes (HAWT and VAWT workbooks): a template may hold none of them,
#: compared without letter case as Excel compares sheet names.
GENERATED_SHEETS = ("Design", "BEM.Basic", "BEM.Refined", "Jacobian", "Iteration (Basic)",
                    "Iteration (Refined)", "Beans VAWT", "VAWT DMST", "DMST airfoil", "Cp-TSR",
                    "Power curve", "Airfoil", "About")
#: Most uncompressed bytes of the XML parts openpyxl parses into memory (a cover sheet and
#: notes are a few kB; openpyxl holds about 20x the XML): checked on the zip directory
#: before anything is decompressed, after the archive checks every handed-in .xlsx gets
#: (inputs.archive: size, parts, expansion ratio).
MAX_TEMPLATE_XML_BYTES = 16 * 2**20
#: Parts of an .xlsx a template may not carry: code, or links out of the workbook.
UNSAFE_PARTS = (("vbaProject", "macros (VBA)"), ("xl/macrosheets/", "Excel 4 macro sheets"),
                ("xl/externalLinks/", "external links to other workbooks"),
                ("xl/connections.xml", "external data connections"),
                ("xl/queryTables/", "external data queries"), ("xl/activeX/", "ActiveX controls"),
                ("xl/embeddings/", "embedded objects"))
#: Functions a template's formulas may not call: they reach the network or run code.
UNSAFE_FUNCTIONS = ("WEBSERVICE", "FILTERXML", "CALL", "REGISTER", "REGISTER.ID", "EXEC", "RTD")
_STRING = re.compile(r'"(?:[^"]|"")*"')
_UNSAFE_CALL = re.compile(r"(?<![A-Za-z0-9_.])(?:_xlfn\.)?(" + "|".join(
    re.escape(f) for f in sorted(UNSAFE_FUNCTIONS, key=len, reverse=True)) + r")\s*\(", re.I)
_EXTERNAL = re.compile(r"'[^']*\[[^\]]*\][^']*'!|\[[^\]]+\][\w.]*!")
_CELL_REF = re.compile(r"^\$?([A-Z]{1,3})\$?([1-9][0-9]{0,6})$")


def formula_danger(formula: str) -> str:
    """Why a template's formula (or defined name) is refused, "" if it is not: a DDE link
    (``=cmd|' /C calc'!A0``), an external reference (``'[other.xlsx]Sheet1'!A1``), an
    add-in call (``_xll.``) or one of :data:`UNSAFE_FUNCTIONS`. Text in quotes is ignored."""
    code = _STRING.sub('""', formula)
    if "|" in code:
        return "a DDE link (program|topic!item), which runs a program"
    if _EXTERNAL.search(code):
        return "an external reference to another workbook"
    if "_xll." in code.lower():
        return "an add-in (XLL) function"
    m = _UNSAFE_CALL.search(code)
    if m:
        return f"the function {m.group(1).upper()}, which reaches the network or runs code"
    return ""


def open_template(template: str | Path) -> Workbook:
    """Open an instructor's template workbook safely and check it.

    openpyxl parses with defusedxml when it is installed (bem_sheet requires it). The
    template must have the sheet :data:`TEMPLATE_SHEET` with the defined names
    :data:`TEMPLATE_NAMES` (each pointing at a cell of one of its sheets), none of the sheets
    bem_sheet writes (:data:`GENERATED_SHEETS`, in any letter case), no part of
    :data:`UNSAFE_PARTS`, no formula :func:`formula_danger` refuses and no sheet whose name
    a spreadsheet would read as a formula.

    Parameters
    ----------
    template
        The .xlsx file (``--template``).

    Returns
    -------
    openpyxl.Workbook
        The template, marked as one (its own default font stays).

    Raises
    ------
    InputError
        No such file, not a readable .xlsx, unsafe XML, macros or external links, an unsafe
        formula, or a missing, clashing or hostile sheet or name.
    """
    import openpyxl

    p = Path(template)
    if not p.is_file():
        raise InputError("no such template file", key="--template", value=str(p))
    if not openpyxl.DEFUSEDXML:  # pragma: no cover - defusedxml is a dependency
        raise InputError("refusing to parse a template without defusedxml installed",
                         key="--template", value=str(p))
    require_archive(p, key="--template")
    _check_parts(p)
    try:
        wb = load_workbook(p)
    except Exception as exc:  # openpyxl and defusedxml raise many kinds for a bad file
        cause = exc.__context__ or exc.__cause__
        if cause is not None and type(cause).__module__.startswith("defusedxml"):
            raise InputError(f"refused, unsafe XML ({type(cause).__name__}: the file declares "
                             "XML entities or external references, as entity-expansion attacks "
                             "do)", key="--template", value=str(p)) from None
        raise InputError(f"not a readable .xlsx template ({type(exc).__name__}: {exc})",
                         key="--template", value=str(p)) from None
    _check_sheet_names(wb, p)
    _check_names(wb, p)
    _check_formulas(wb, p)
    mark_template_workbook(wb)  # its own default font stays (style.body_font)
    return wb


def _refuse(p: Path, why: str) -> InputError:
    return InputError(why, key="--template", value=str(p))


def _check_parts(p: Path) -> None:
    """The zip directory only: no part of UNSAFE_PARTS, at most MAX_TEMPLATE_XML_BYTES of
    XML to parse."""
    try:
        with zipfile.ZipFile(p) as z:
            infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise _refuse(p, f"not a readable .xlsx template ({type(exc).__name__}: {exc})") from None
    for info in infos:
        for part, what in UNSAFE_PARTS:
            if part in info.filename:
                raise _refuse(p, f"refused: the template carries {what} ({info.filename}); "
                                 "a template holds only plain sheets (cover, notes)")
    xml = sum(i.file_size for i in infos if i.filename.endswith((".xml", ".rels")))
    if xml > MAX_TEMPLATE_XML_BYTES:
        raise _refuse(p, f"refused: its XML expands to {xml / 2**20:.0f} MiB; a template holds "
                         f"at most {MAX_TEMPLATE_XML_BYTES / 2**20:.0f} MiB (a cover sheet and "
                         "notes are a few kB)")


def _check_sheet_names(wb: Workbook, p: Path) -> None:
    """No sheet named like a formula (``=evil``), none bem_sheet writes (without case)."""
    for title in wb.sheetnames:
        if title.startswith(FORMULA_TRIGGERS) or clean_text(title) != title:
            raise _refuse(p, f"refused: the sheet name {title!r} starts with a formula "
                             "character (= + - @) or holds control characters; rename it")
    ours = {t.casefold(): t for t in GENERATED_SHEETS}
    clash = [f"{t} (as {ours[t.casefold()]})" if t != ours[t.casefold()] else t
             for t in wb.sheetnames if t.casefold() in ours]
    if clash:
        raise _refuse(p, f"the template already has sheet(s) {', '.join(clash)}; a template "
                         "holds only its own sheets (cover, notes), and sheet names compare "
                         "without letter case, as in Excel")
    if TEMPLATE_SHEET not in wb.sheetnames:
        raise _refuse(p, f"a template needs a sheet named '{TEMPLATE_SHEET}' (it has: "
                         f"{', '.join(wb.sheetnames)}); see templates/make_course_template.py")


def _check_names(wb: Workbook, p: Path) -> None:
    """Each of TEMPLATE_NAMES points at cells of the template's worksheets."""
    missing = [n for n in TEMPLATE_NAMES if n not in wb.defined_names]
    if missing:
        raise _refuse(p, f"a template needs the defined names {', '.join(TEMPLATE_NAMES)} on "
                         f"its '{TEMPLATE_SHEET}' sheet; missing: {', '.join(missing)}")
    sheets = {ws.title: ws for ws in wb.worksheets}
    for name in TEMPLATE_NAMES:
        text = wb.defined_names[name].attr_text
        try:
            dests = list(wb.defined_names[name].destinations)
        except Exception:  # openpyxl's tokenizer on a malformed name
            dests = []
        if not dests:
            raise _refuse(p, f"the defined name {name} = {text!r} points at no cell; it must "
                             f"be a cell such as '{TEMPLATE_SHEET}'!$B$3")
        for sheet, ref in dests:
            first = ref.split(":")[0]
            if sheet not in sheets:
                raise _refuse(p, f"the defined name {name} = {text!r} points at the sheet "
                                 f"{sheet!r}, which the template does not have (its worksheets: "
                                 f"{', '.join(sheets)})")
            m = _CELL_REF.match(first)
            if not m or column_index_from_string(m.group(1)) > 16384 or int(m.group(2)) > 2**20:
                raise _refuse(p, f"the defined name {name} = {text!r} is not a cell reference "
                                 f"such as '{TEMPLATE_SHEET}'!$B$3")
            if isinstance(sheets[sheet][first.replace("$", "")], MergedCell):
                raise _refuse(p, f"the defined name {name} = {text!r} points inside a merged "
                                 "range; point it at the range's first cell")


def _check_formulas(wb: Workbook, p: Path) -> None:
    """No formula (cell, defined name, data validation, conditional format) that
    :func:`formula_danger` refuses; the message names the sheet and cell."""
    for name, dn in wb.defined_names.items():
        why = formula_danger(str(dn.attr_text or ""))
        if why:
            raise _refuse(p, f"refused: the defined name {name} holds {why}")
    for ws in wb.worksheets:
        for name, dn in ws.defined_names.items():
            why = formula_danger(str(dn.attr_text or ""))
            if why:
                raise _refuse(p, f"refused: the defined name {name} of sheet {ws.title!r} "
                                 f"holds {why}")
        for row in ws.iter_rows():
            for cell in row:
                text = _formula_text(cell.value)
                why = formula_danger(text) if text else ""
                if why:
                    raise _refuse(p, f"refused: sheet {ws.title!r} cell {cell.coordinate} holds "
                                     f"{why}")
        for dv in ws.data_validations.dataValidation:
            for f in (dv.formula1, dv.formula2):
                why = formula_danger(str(f)) if f else ""
                if why:
                    raise _refuse(p, f"refused: sheet {ws.title!r} data validation {dv.sqref} "
                                     f"holds {why}")
        for cf in ws.conditional_formatting:
            for rule in cf.rules:
                for f in rule.formula or ():
                    why = formula_danger(str(f))
                    if why:
                        raise _refuse(p, f"refused: sheet {ws.title!r} conditional format "
                                         f"{cf.sqref} holds {why}")


def _formula_text(value: Any) -> str:
    """A cell's formula text ("" for a value): a plain formula, an array formula's text."""
    if isinstance(value, str):
        return value if value.startswith("=") else ""
    text = getattr(value, "text", None)  # openpyxl's ArrayFormula
    return text if isinstance(text, str) else ""


def fill_template(wb: Workbook, case: Case | None = None, *, title: str | None = None,
                  case_file: str | None = None) -> None:
    """Write the case title and a generation note (bem_sheet's version, the date, the case
    file's name) into the template's named cells :data:`TEMPLATE_NAMES`, as text.

    ``case`` gives both (a HAWT case); ``title`` and ``case_file`` (a VAWT case) override."""
    import datetime

    if title is None:
        title = case.title if case is not None else ""
    if case_file is None:
        case_file = case.path.name if case is not None and case.path else "(built in)"
    texts = {
        "Cover_case_title": title or "(untitled case)",
        "Cover_generated": (f"bem_sheet {__version__}, {datetime.date.today().isoformat()}, "
                            f"case {case_file}"),
    }
    for name, text in texts.items():
        for sheet, ref in wb.defined_names[name].destinations:
            cell = wb[sheet][ref.replace("$", "").split(":")[0]]
            cell.value = clean_text(text)
            cell.data_type = "s"


_NUMBERED = re.compile(r"^(.+?)\d+$")


def check_generated_titles(wb: Workbook, template_titles: list[str], template: str | Path
                           ) -> None:
    """After the sheets are written: none was renamed by openpyxl (``About1``) because the
    template has a sheet of that name in another letter case (a sheet GENERATED_SHEETS does
    not list yet)."""
    theirs = {t.casefold(): t for t in template_titles}
    for title in wb.sheetnames:
        m = _NUMBERED.match(title)
        if title not in template_titles and m and m.group(1).casefold() in theirs:
            raise _refuse(Path(template), f"the template's sheet {theirs[m.group(1).casefold()]!r} "
                                          "has the name of a sheet bem_sheet writes (sheet names "
                                          "compare without letter case, as in Excel); rename it")
