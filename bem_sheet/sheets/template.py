"""An instructor's template workbook: opened safely, checked, and its named cells filled."""

from __future__ import annotations

from pathlib import Path

from openpyxl import Workbook, load_workbook

from .._version import __version__
from ..errors import InputError
from ..model.case import Case
from .cells import clean_text

#: The sheet of a template that holds its named cells, and those names.
TEMPLATE_SHEET = "Cover"
TEMPLATE_NAMES = ("Cover_case_title", "Cover_generated")


def open_template(template: str | Path) -> Workbook:
    """Open an instructor's template workbook safely and check it.

    openpyxl parses with defusedxml when it is installed (bem_sheet requires it). The
    template must have the sheet :data:`TEMPLATE_SHEET` with the defined names
    :data:`TEMPLATE_NAMES`, and none of the sheets bem_sheet writes.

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
        No such file, not a readable .xlsx, unsafe XML, or a missing or clashing sheet or name.
    """
    import openpyxl

    p = Path(template)
    if not p.is_file():
        raise InputError("no such template file", key="--template", value=str(p))
    if not openpyxl.DEFUSEDXML:  # pragma: no cover - defusedxml is a dependency
        raise InputError("refusing to parse a template without defusedxml installed",
                         key="--template", value=str(p))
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
    if TEMPLATE_SHEET not in wb.sheetnames:
        raise InputError(f"a template needs a sheet named '{TEMPLATE_SHEET}' (it has: "
                         f"{', '.join(wb.sheetnames)}); see templates/make_course_template.py",
                         key="--template", value=str(p))
    missing = [n for n in TEMPLATE_NAMES if n not in wb.defined_names]
    if missing:
        raise InputError(f"a template needs the defined names {', '.join(TEMPLATE_NAMES)} on its "
                         f"'{TEMPLATE_SHEET}' sheet; missing: {', '.join(missing)}",
                         key="--template", value=str(p))
    clash = [ws.title for ws in wb.worksheets if ws.title in
             ("BEM.Basic", "BEM.Refined", "Jacobian", "Airfoil", "Cp-TSR", "About", "Beans VAWT",
              "Design", "Power curve", "Iteration (Basic)", "Iteration (Refined)")]
    if clash:
        raise InputError(f"the template already has sheet(s) {', '.join(clash)}; a template "
                         "holds only its own sheets (cover, notes)", key="--template",
                         value=str(p))
    wb._bem_sheet_template = True  # its own default font stays (style.body_font)
    return wb


def fill_template(wb: Workbook, case: Case) -> None:
    """Write the case title and a generation note (bem_sheet's version, the date, the case
    file) into the template's named cells :data:`TEMPLATE_NAMES`, as text."""
    import datetime

    texts = {
        "Cover_case_title": case.title or "(untitled case)",
        "Cover_generated": (f"bem_sheet {__version__}, {datetime.date.today().isoformat()}, "
                            f"case {case.path.name if case.path else '(built in)'}"),
    }
    for name, text in texts.items():
        for sheet, ref in wb.defined_names[name].destinations:
            cell = wb[sheet][ref.replace("$", "").split(":")[0]]
            cell.value = clean_text(text)
            cell.data_type = "s"
