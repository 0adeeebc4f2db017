"""Swift's BEM spreadsheet as a live Excel workbook (Swift 2011 section 5; docs/theory.md sections 1-3).

Sheets:

* ``BEM.Basic`` -- Table 1 (inputs, with workbook-level defined names), Table 2 (one row
  per section, Swift's columns in his order, every dependent cell a formula) and
  Table 3 (sums, power, CP, CT). Swift's basic model: every refinement off.
* ``BEM.Refined`` -- the same with tangential induction, tip and hub loss, the
  high-induction correction and post-stall, each a switch cell in Table 1.
* ``Iteration (Basic)``, ``Iteration (Refined)`` -- with ``iteration="unrolled"``: the
  fixed-point iteration of a (and a') laid out step by step in plain formulas.
* ``Airfoil`` -- the polars (nominal: constants and formulas; tables: the rows, looked
  up by linear interpolation with INDEX/MATCH) and a chart of CL and CD.
* ``Cp-TSR`` -- a sweep computed by the solver, with scatter charts of CP and CT.
* ``About`` -- the case, every switch, versions, units and equations.

Every formula cell carries its cached value: the solver's number for that cell.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from openpyxl import Workbook

from .._version import __version__
from ..errors import InputError
from ..hawt.rotor import fixed_point, integration_weights, operating_problem, solve
from ..inputs.case import load_case
from ..model.airfoil import NominalAirfoil
from ..model.case import Case
from .about import write_about_sheet
from .airfoil import AirfoilSheet
from .beans import write_vawt_sheet
from .bem import (  # noqa: F401  (circular_guard, EXCEL_FORMULA_LIMIT: part of this module's API)
    EXCEL_FORMULA_LIMIT,
    BemSheet,
    SheetModel,
    basic_model,
    circular_guard,
    refined_model,
)
from .cells import HEADER_FONT, TITLE_FONT, SheetWriter, save_workbook
from .design import FIRST_ROW as DESIGN_FIRST_ROW
from .design import write_design_sheet
from .iteration import write_iteration_sheet
from .power import write_power_sheet
from .sweep import write_sweep_sheet
from .template import (  # noqa: F401  (TEMPLATE_NAMES, TEMPLATE_SHEET: this module's API)
    TEMPLATE_NAMES,
    TEMPLATE_SHEET,
    check_generated_titles,
    fill_template,
    open_template,
)

_ROTOR_KEYS = ("rotor.blades", "rotor.tip_radius_m", "rotor.hub_radius_m")
_BLADE_KEYS = ("blade.sections", "blade.chord_m", "blade.twist_deg")
_DESIGN_KEYS = ("design.design_tsr", "design.cl_design")
#: The case keys (TOML key paths a class's roster or ``--vary`` may set) that each sheet a
#: class is handed (basic, refined, power, design) computes its graded cells from. The BEM
#: sheets fly the operating point, not the controller or the site; the Power curve sheet is
#: the controller's schedule at any operating point; the Design sheet is the design's
#: inputs. Design keys redesign the blade the other sheets fly.
SHEET_KEYS = {
    "basic": ("operating.wind_speed_m_s", "operating.omega_rad_s", "operating.rotor_speed_rpm",
              "operating.pitch_deg", "operating.air_density_kg_m3", *_ROTOR_KEYS, *_BLADE_KEYS,
              *_DESIGN_KEYS),
    "power": ("operating.air_density_kg_m3", *_ROTOR_KEYS, *_BLADE_KEYS, *_DESIGN_KEYS,
              "site.mean_wind_m_s", "site.weibull_k", "control.rated_power_W",
              "control.cut_in_wind_m_s", "control.cut_out_wind_m_s",
              "control.min_rotor_speed_rpm", "control.max_rotor_speed_rpm",
              "control.optimal_tsr", "control.fine_pitch_deg", "control.drivetrain_efficiency"),
    "design": (*_ROTOR_KEYS, "blade.sections", *_DESIGN_KEYS),
}
SHEET_KEYS["refined"] = SHEET_KEYS["basic"]


def keys_text(keys: tuple[str, ...]) -> str:
    """Case keys grouped by table: ``operating.wind_speed_m_s, pitch_deg; rotor.blades``."""
    tables: dict[str, list[str]] = {}
    for k in keys:
        table, name = k.split(".", 1)
        tables.setdefault(table, []).append(name)
    return "; ".join(f"{t}.{', '.join(names)}" for t, names in tables.items())


ITERATION_MODES = ("solver", "unrolled", "circular")
DEFAULT_OUTPUT = "bem_sheet_example1.xlsx"
DEFAULT_CASE = "swift_example1"
#: Iterative-calculation settings written for ``iteration="circular"``.
CIRCULAR_COUNT = 1000
CIRCULAR_DELTA = 1e-13


# --------------------------------------------------------------------------- entry point


def _sheet_model(case: Case, refined: bool, iteration: str, steps: int):
    res = solve(case)
    problem = operating_problem(case)
    state = res.solution.state
    if case.model.skew_correction != "none":
        # the a column holds the uniform solution the Pitt-Peters correction redistributes
        # (docs/theory.md section 9.6; BemSheet evaluates the chain at a_skew)
        state = solve(case.with_overrides(skew_correction="none")).solution.state
    run = None
    if iteration == "unrolled":
        run = fixed_point(case, steps=steps, every_step=True)
        state = run.state(-1)
    model = SheetModel(case, refined, "Ref_" if refined else "", problem, state,
                       np.tile(integration_weights(case), case.sectors))
    return model, res, run


def unrolled_iteration(case: Case, minimum: int = 40, maximum: int = 400) -> tuple[Case, int]:
    """The relaxation and step count for the unrolled sheet.

    The case's relaxation is tried first, then 0.5, 0.3 and 0.2; the first that makes
    Swift's fixed point converge to 1e-13 is used, with twice the steps it needed.
    """
    tried = []
    for w in dict.fromkeys([case.model.relaxation, 0.5, 0.3, 0.2]):
        fp = fixed_point(case, steps=maximum, relaxation=w, tolerance=1e-13)
        tried.append(w)
        if fp.converged.all():
            steps = int(min(maximum, max(minimum, 2 * fp.iterations.max())))
            return case.with_overrides(relaxation=w), steps
    bad = ", ".join(str(i + 1) for i in np.flatnonzero(~fp.converged))
    raise InputError(
        f"Swift's fixed-point iteration does not converge for sections {bad} within {maximum} "
        f"steps with relaxation {', '.join(f'{w:g}' for w in tried)}; use --iteration solver",
        key="--iteration unrolled", show_value=False)


#: Most formula rows of an unrolled iteration sheet (elements x steps; the bundled iea15mw
#: refined sheet has 15,360): a sheet past it takes minutes and gigabytes to write and is no
#: help to a reader; the solver mode has no such sheet.
MAX_UNROLLED_ROWS = 16_000


def check_unrolled_size(case: Case, steps: int, iteration: str) -> None:
    """Refuse an unrolled iteration sheet of more than MAX_UNROLLED_ROWS rows, before it is
    built (exit 2 naming --iteration, the counts and the cap)."""
    elements = case.blade.sections * case.sectors
    if elements * steps > MAX_UNROLLED_ROWS:
        raise InputError(f"{elements} elements x {steps} fixed-point steps = "
                         f"{elements * steps:,} formula rows of iteration; at most "
                         f"{MAX_UNROLLED_ROWS:,}: use --iteration solver", key=f"--iteration {iteration}",
                         show_value=False)


#: Most cells of Table 2 in one workbook (elements x columns, summed over its BEM sheets):
#: the cap keeps a workbook within 1 GB of memory and 60 s to write (the measured cost of a
#: cell is in benchmarks/README.md).
MAX_TABLE2_CELLS = 200_000


def table2_columns(case: Case, refined: bool) -> int:
    """The Table 2 columns a BEM sheet of ``case`` has at most (sheets/bem.py's column
    lists: Swift's and the helpers; on the refined sheet its corrections, and the geometry,
    stall-delay and skew columns its case may need)."""
    from . import bem

    n = len(bem.SWIFT_COLUMNS) + len(bem.HELPER_COLUMNS)
    if not refined:
        return n
    m = case.model
    n += len(bem.REFINED_COLUMNS)
    if not case.flat:
        n += len(bem.GEOMETRY_COLUMNS)
        n += len(bem.SKEW_MOMENTUM_COLUMNS) if m.skew_momentum else 0
        n += len(bem.PITT_PETERS_COLUMNS) if m.skew_correction == "pitt-peters" else 0
    return n + (len(bem.STALL_COLUMNS) if m.stall_delay != "none" else 0)


def check_workbook_size(case: Case, *, sheets: tuple[str, ...] = ("basic", "refined"),
                        sweep_points: int = 0) -> None:
    """Refuse a workbook whose Table 2 would hold more than MAX_TABLE2_CELLS cells
    (stations x sectors x columns, over the BEM sheets in ``sheets``), or whose Cp-TSR sweep
    (``sweep_points`` of each model; 0: none) more than hawt.rotor.MAX_ELEMENT_POINTS element
    solves: before any work, one line naming the counts and the cap."""
    from ..hawt.rotor import MAX_ELEMENT_POINTS

    parts, elements = [], 0
    for key, title, model, is_ref in (("basic", "BEM.Basic", basic_model(case), False),
                                      ("refined", "BEM.Refined", refined_model(case), True)):
        n = model.blade.sections * model.sectors
        elements += n
        if key in sheets:
            parts.append((title, model, n, table2_columns(model, is_ref)))
    total = sum(n * cols for _, _, n, cols in parts)
    where = case.path.name if case.path else None
    if total > MAX_TABLE2_CELLS:
        what = " + ".join(f"{title} {m.blade.sections:,} stations x {m.sectors} "
                          f"sector{'s' if m.sectors > 1 else ''} x {cols} columns"
                          for title, m, _, cols in parts)
        raise InputError(f"{what} = {total:,} cells of Table 2; a workbook holds at most "
                         f"{MAX_TABLE2_CELLS:,} (about 1 GB and 60 s to write): use fewer "
                         "stations (blade) or sectors (model.sectors), or 'bem-sheet solve'",
                         source=where, key="stations x sectors", show_value=False)
    if sweep_points * elements > MAX_ELEMENT_POINTS:
        raise InputError(f"the Cp-TSR sheet's {sweep_points} points x {elements:,} elements of "
                         f"the two models = {sweep_points * elements:,} element solves; at most "
                         f"{MAX_ELEMENT_POINTS:,}", key="--sweep-points", value=sweep_points)


def check_circular(case: Case, maximum: int = CIRCULAR_COUNT) -> None:
    """The circular sheet iterates a <- a + w (a_new - a): it must converge for this case."""
    fp = fixed_point(case, steps=maximum, tolerance=1e-13)
    if not fp.converged.all():
        bad = ", ".join(str(i + 1) for i in np.flatnonzero(~fp.converged))
        raise InputError(f"the iteration a <- a + w (a_new - a), w = {case.model.relaxation:g}, does "
                         f"not converge for sections {bad}; lower model.relaxation or use "
                         "--iteration unrolled or solver", key="--iteration circular",
                         show_value=False)


def write_workbook(case: Case | str | Path | None = None, path: str | Path = DEFAULT_OUTPUT, *,
                   iteration: str = "solver", force: bool = False, sweep_points: int = 41,
                   template: str | Path | None = None, include_vawt: bool | None = None,
                   jacobian: bool = True) -> Path:
    """Write the BEM workbook of ``case`` (default: Swift's Example 1 plus the Beans sheet).

    Parameters
    ----------
    case
        A Case, a case file, a bundled case name, or None for the built-in default. A VAWT
        case file gives the VAWT workbook (:func:`write_vawt_workbook`).
    path
        The .xlsx to write; it is written atomically (temporary file, then rename).
    iteration
        ``solver`` (converged a as numbers), ``unrolled`` (fixed-point steps as formulas) or
        ``circular`` (a refers to itself; iterative calculation on).
    force
        Overwrite an existing file.
    sweep_points
        Points of the Cp-TSR sheet.
    template
        An instructor's .xlsx whose own sheets are kept (the BEM sheets are added).
    include_vawt
        Add the Beans VAWT sheet (default: only for the built-in default).
    jacobian
        Add the Jacobian sheet where its model is covered (docs/theory.md section 10.1).

    Returns
    -------
    pathlib.Path
        The workbook written.

    Raises
    ------
    InputError
        An unknown iteration mode, a name not ending in .xlsx, an existing file without
        ``force``, or a case the chosen sheets cannot hold.

    References
    ----------
    .. [1] A. Swift, "Rotor aerodynamic modeling using blade element momentum (BEM)
       methods", Texas Tech University (2011): Tables 1-3 (docs/theory.md sections 1-3).
    .. [2] E. W. Beans, "Approximate aerodynamic analysis for multi-blade Darrieus wind
       turbines", J. Wind Eng. Ind. Aerodyn. 25 (1987) 131-150: the Beans sheet
       (docs/theory.md section 4).
    """
    if iteration not in ITERATION_MODES:
        raise InputError(f"must be one of: {', '.join(ITERATION_MODES)}", key="--iteration",
                         value=iteration)
    default = case is None
    if default:
        case = load_case(DEFAULT_CASE)
    elif not isinstance(case, Case):
        from ..inputs.casefile import read_toml, resolve_case_path

        if "vawt" in read_toml(resolve_case_path(case)):
            return write_vawt_workbook(case, path, force=force, template=template)
        case = load_case(case)
    if include_vawt is None:
        include_vawt = default
    path = Path(path)
    if path.suffix.lower() != ".xlsx":
        raise InputError("the workbook file name must end in .xlsx", key="-o", value=str(path))
    from ..inputs.fileio import check_writable

    check_writable(path, force=force)
    wb, writers, _ = build_workbook(case, iteration=iteration, sweep_points=sweep_points,
                                    template=template, include_vawt=include_vawt,
                                    jacobian=jacobian)
    return save_workbook(wb, path, writers, force=force)


def build_workbook(case: Case, *, iteration: str = "solver", sweep_points: int = 41,
                   template: str | Path | None = None, include_vawt: bool = False,
                   sheets: tuple[str, ...] = ("basic", "refined"), blank: bool = False,
                   student: dict[str, str] | None = None, jacobian: bool = False
                   ) -> tuple[Workbook, list[SheetWriter], list[BemSheet]]:
    """Build the workbook of ``case`` in memory (:func:`write_workbook` saves it).

    Parameters
    ----------
    case
        The validated case.
    iteration, sweep_points, template, include_vawt
        As for :func:`write_workbook`.
    sheets
        The BEM sheets to write: ``"basic"``, ``"refined"``, or both.
    blank
        Leave every dependent cell of the BEM sheets empty (a student's copy: no Cp-TSR
        sheet, no results).
    student
        ``{"id", "name"}``, written as text on the About sheet under the names Student_id
        and Student_name.
    jacobian
        Add the Jacobian sheet after BEM.Refined where its model is covered (else the About
        sheet says why).

    Returns
    -------
    workbook : openpyxl.Workbook
    writers : list of SheetWriter
        The writers holding each sheet's cached values (:func:`save_workbook` injects them).
    bem_sheets : list of BemSheet
        The BEM sheets written.
    """
    check_workbook_size(case, sheets=sheets, sweep_points=0 if blank else sweep_points)
    basic = basic_model(case)
    refined = refined_model(case)
    wb = open_template(template) if template else Workbook()
    theirs = list(wb.sheetnames) if template else []
    if template:
        fill_template(wb, case)
    else:
        wb.remove(wb.active)
    writers: list[SheetWriter] = []
    airfoil = AirfoilSheet(wb, refined)
    if any(isinstance(a, NominalAirfoil) for a in case.blade.airfoils):
        airfoil.nominal()
    built = _write_bem_sheets(wb, case, basic, refined, airfoil, writers, iteration=iteration,
                              sheets=sheets, blank=blank)
    extra: list[tuple[str, str]] = []
    if jacobian and not blank and "refined" in sheets:
        from .jacobian import SHEET as JACOBIAN
        from .jacobian import not_covered, write_jacobian_sheet

        why = not_covered(refined)
        if why is None:
            writers.append(write_jacobian_sheet(wb, next(b for b in built if b.m.refined)))
            extra.append((JACOBIAN, "dCP/d(chord, twist) per station of BEM.Refined, live "
                                    "formulas of the implicit differentiation "
                                    "(docs/theory.md section 10.1)"))
        else:
            extra.append((JACOBIAN, f"not written: {why}"))
    power_sheet = None
    design_sheet = None
    if case.design is not None and (not blank or "design" in sheets):
        dw, design_blanked = write_design_sheet(wb, case, blank=blank and "design" in sheets)
        writers.append(dw)
        design_sheet = PowerSheet(dw, design_blanked)
        extra.append(("Design", f"the blade as designed ({case.design.method}), live formulas "
                                "(Design sheet)"))
    if include_vawt:
        writers.append(write_vawt_sheet(wb))
        extra.append(("Beans VAWT", "Beans (1987) closed-form Darrieus model, base case "
                                    "(templates/beans_base.toml): see its sheet"))
    if not blank:
        writers.append(write_sweep_sheet(wb, basic, refined, sweep_points))
    if case.control is not None and (not blank or "power" in sheets):
        pw, power_blanked = write_power_sheet(wb, case, blank=blank and "power" in sheets)
        writers.append(pw)
        power_sheet = PowerSheet(pw, power_blanked)
        extra.append(("Power curve", "the power curve under the case's [control] and live "
                                     "IEC 61400-12-1 AEP formulas (Power curve sheet)"))
    writers.append(airfoil.w)
    about = write_about_sheet(wb, case, refined, iteration, extra)
    if student is not None:
        _write_student(about, student)
    writers.append(about)
    if template:
        check_generated_titles(wb, theirs, template)
    _order_sheets(wb, iteration)
    for key, extra_sheet in (("power", power_sheet), ("design", design_sheet)):
        if extra_sheet is not None and key in sheets:
            built.append(extra_sheet)  # type: ignore[arg-type]  # graded like a BEM sheet
    return wb, writers, built


def _write_bem_sheets(wb: Workbook, case: Case, basic: Case, refined: Case, airfoil: AirfoilSheet,
                      writers: list[SheetWriter], *, iteration: str, sheets: tuple[str, ...],
                      blank: bool) -> list[BemSheet]:
    """BEM.Basic and BEM.Refined (those in ``sheets``), each with its iteration sheet when
    unrolled; their writers are appended to ``writers``. Returns the sheets written."""
    built: list[BemSheet] = []
    for title, c, is_ref, key in (("BEM.Basic", basic, False, "basic"),
                                  ("BEM.Refined", refined, True, "refined")):
        if key not in sheets:
            continue
        mode = iteration
        if iteration == "circular" and is_ref:
            # the refined chain inlined is far over Excel's formula limit, and LibreOffice
            # iterates only linear cycles correctly: the refined sheet iterates unrolled
            mode = "unrolled"
        steps = 0
        if mode == "unrolled":
            c, steps = unrolled_iteration(c)
            check_unrolled_size(c, steps, iteration)
        elif mode == "circular":
            check_circular(c)
        model, res, run = _sheet_model(c, is_ref, mode, steps)
        sheet = BemSheet(wb, title, model, airfoil, mode, steps, blank=blank)
        sheet.requested_iteration = iteration
        if case.design is not None and not blank:
            sheet.design_first_row = DESIGN_FIRST_ROW
        sheet.write_table1()
        if mode == "unrolled":
            write_iteration_sheet(sheet, run)
            writers.append(sheet.iter_writer)
        sheet.write_table2()
        sheet.write_table3()
        writers.append(sheet.w)
        built.append(sheet)
    return built


def _write_student(about: SheetWriter, student: dict[str, str]) -> None:
    """The student's id and name, as text, below the About sheet's rows, under the names
    Student_id and Student_name."""
    r0 = about.ws.max_row + 2
    for k, (label, name) in enumerate([("Student id", "Student_id"),
                                       ("Student name", "Student_name")]):
        about.text(r0 + k, 1, label, HEADER_FONT)
        about.text(r0 + k, 2, student["id" if k == 0 else "name"])
        about.name(name, r0 + k, 2)


def _order_sheets(wb: Workbook, iteration: str) -> None:
    """The template's sheets first, then ours in a readable order; the calculation settings
    (iterative for ``iteration="circular"``, a full recalculation on load)."""
    order = ["Design", "BEM.Basic", "BEM.Refined", "Jacobian", "Iteration (Basic)",
             "Iteration (Refined)", "Beans VAWT", "Cp-TSR", "Power curve", "Airfoil", "About"]
    ours = {ws.title: ws for ws in wb.worksheets if ws.title in order}
    others = [ws for ws in wb.worksheets if ws.title not in order]
    wb._sheets = others + [ours[t] for t in order if t in ours]
    wb.active = len(others)
    if iteration == "circular":
        wb.calculation.iterate = True
        wb.calculation.iterateCount = CIRCULAR_COUNT
        wb.calculation.iterateDelta = CIRCULAR_DELTA
    wb.calculation.fullCalcOnLoad = True


@dataclass
class PowerSheet:
    """The Power curve or Design sheet as ``build_workbook`` reports it: its writer and, in
    a student's copy, the graded cells left empty."""

    w: SheetWriter
    blanked: list[tuple[str, str, int | None]]


def write_vawt_workbook(case: str | Path, path: str | Path, *, force: bool = False,
                        template: str | Path | None = None) -> Path:
    """A workbook of a VAWT case file: the Beans VAWT sheet (a Darrieus case), the VAWT DMST
    sheet (and its airfoil table) when the case gives the rotor's real dimensions (an H-rotor,
    ``shape = "straight"``, has only this one: Beans' closed form is for the curved blade), and
    an About sheet; after the sheets of ``template`` (an instructor's .xlsx, filled as for a
    HAWT case)."""
    from ..inputs.casefile import read_toml, resolve_case_path
    from ..inputs.fileio import check_writable
    from ..inputs.vawt_case import load_dmst_case, load_vawt_case
    from .dmst import STRUT_SHEET, sheet_tsr, write_dmst_sheet

    path = Path(path)
    if path.suffix.lower() != ".xlsx":
        raise InputError("the workbook file name must end in .xlsx", key="-o", value=str(path))
    check_writable(path, force=force)
    table = read_toml(resolve_case_path(case)).get("vawt", {})
    straight = isinstance(table, dict) and table.get("shape") == "straight"
    has_dimensions = isinstance(table, dict) and "equatorial_radius_m" in table
    beans = None if straight else load_vawt_case(case)
    dmst_rotor = load_dmst_case(case) if has_dimensions or straight else None
    title = beans.title if beans is not None else dmst_rotor.title
    wb = open_template(template) if template else Workbook()
    theirs = list(wb.sheetnames) if template else []
    if template:
        fill_template(wb, title=title, case_file=Path(case).name)
    else:
        wb.remove(wb.active)
    writers = [write_vawt_sheet(wb, beans)] if beans is not None else []
    extra: list[tuple[str, str]] = []
    if dmst_rotor is not None:
        x = sheet_tsr(dmst_rotor)
        writers += write_dmst_sheet(wb, dmst_rotor, x)
        extra.append(("VAWT DMST", "double-multiple streamtube model of the equatorial slice at "
                                   f"x = {x:g}, live formulas (Paraschivoiu 2002)"))
        if STRUT_SHEET in wb.sheetnames:
            extra.append((STRUT_SHEET, "the struts' elements at the same x, each "
                                              "referring to its disc on 'VAWT DMST' "
                                              "(docs/theory.md, ST1-ST11)"))
    model = ("Beans (1987) closed-form Darrieus model, eqs 1-55" if beans is not None else
             "double-multiple streamtube model (Paraschivoiu 2002; docs/theory.md section 8); "
             "Beans' closed form is for the curved Darrieus blade, not this H-rotor")
    airfoil = beans.airfoil.source if beans is not None else dmst_rotor.polars.source
    w = SheetWriter(wb, "About")
    w.text(1, 1, "About this workbook", TITLE_FONT)
    for i, (k, v) in enumerate([("Written by", f"bem_sheet {__version__}"),
                                ("Case file", Path(case).name), ("Case title", title),
                                ("Model", model),
                                ("Airfoil constants" if beans is not None else "Airfoil",
                                 airfoil), *extra]):
        w.text(3 + i, 1, k, HEADER_FONT)
        w.text(3 + i, 2, v)
    w.widths({1: 30, 2: 84})
    writers.append(w)
    if template:
        check_generated_titles(wb, theirs, template)
        wb.active = len(theirs)
    wb.calculation.fullCalcOnLoad = True
    return save_workbook(wb, path, writers, force=force)
