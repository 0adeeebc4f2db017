"""The BEM.Basic and BEM.Refined sheets: Swift's Table 1 (inputs, defined names), Table 2
(one row per blade section, every dependent cell a formula) and Table 3 (sums, power, CP,
CT); Swift 2011 section 5, docs/theory.md sections 1-3.

This module lays the sheet out and writes it: each Table 2 formula's text comes from
:mod:`bem_sheet.sheets.bem_formulas` (the element equations' from hawt/element.py), each
cached value from :mod:`bem_sheet.sheets.bem_values` (the engine's solution). The unrolled
iteration sheet is in :mod:`bem_sheet.sheets.iteration`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from openpyxl import Workbook
from openpyxl.worksheet.datavalidation import DataValidation

from ..errors import InputError
from ..hawt import skew, stall_delay
from ..hawt.corrections import SKEW_MOMENTUM_STEPS
from ..hawt.element import HIGH_INDUCTION
from ..hawt.rotor import loads_per_span, rotor_totals
from ..hawt.rotor_coefficients import power_coefficient, thrust_coefficient
from ..model.case import Case
from ..model.geometry import swept_radius
from . import style
from .airfoil import AirfoilSheet
from .bem_formulas import Table2Formulas, Table2Layout
from .bem_values import (
    SheetModel,
    element_values,
    engine_skewed_state,
    geometry_values,
    pitt_peters_values,
    skew_momentum_values,
    stall_values,
)
from .cells import (
    BLANK_FILL,
    HEADER_FONT,
    INPUT_FILL,
    NOTE_COLUMN,
    NOTE_FONT,
    TITLE_FONT,
    WRAP,
    SheetWriter,
)
from .charts import column_letter
from .design import COLUMN as DESIGN_COLUMN
from .design import SHEET as DESIGN_SHEET

#: Height (pt) of the empty rows between Table 1 and Table 2 (a body row is 12.75 pt).
SPACER_ROW_PT = 4.0

#: Excel's limit on the length of one formula.
EXCEL_FORMULA_LIMIT = 8192


# --------------------------------------------------------------------------- models


def basic_model(case: Case) -> Case:
    """Swift's basic spreadsheet: every refinement off, the rotor flat (no precone, tilt,
    blade curvature, yaw or shear: those are refinements too, on the refined sheet)."""
    return case.flattened().with_overrides(tangential_induction=False, tip_loss=False, hub_loss=False,
                               high_induction="none", post_stall="none", solver="bracket",
                               stall_delay="none", skew_correction="none", skew_momentum=False)


def refined_model(case: Case) -> Case:
    """The case's own corrections; a case with none gets every correction on."""
    m = case.model
    if any([m.tangential_induction, m.tip_loss, m.hub_loss, m.high_induction != "none",
            m.post_stall != "none"]):
        refined = case.with_overrides(solver="bracket")
    else:
        refined = case.with_overrides(tangential_induction=True, tip_loss=True,
                                      hub_loss=case.rotor.hub_radius_m > 0, high_induction="buhl",
                                      post_stall="viterna", solver="bracket")
    return refined


# --------------------------------------------------------------------------- BEM sheets


# Table 2 columns: Swift's 14 in his order (A..N), then helpers from P.
SWIFT_COLUMNS = [
    ("a", "Ind. Vel. Factor a"),
    ("SN", "Sect. No. SN"),
    ("r", "Sect. Radius r (m) [5.2]"),
    ("phi", "Inflow Angle phi (deg) [5.3]"),
    ("vrel", "Rel. Vel. V_rel (m/s) [5.4]"),
    ("alpha", "Angle of Attack alpha (deg) [5.5]"),
    ("cl", "CL [Sec. 6]"),
    ("cd", "CD [Sec. 6]"),
    ("cn", "CN [5.6]"),
    ("c_inplane", "CIN-PL [5.7]"),
    ("a_new", "New Ind. Factor a_new [5.8]"),
    ("error", "Error a - a_new [5.9]"),
    ("dT", "Thrust dT (N) [5.10]"),
    ("dQ", "Torque dQ (N m) [5.11]"),
]
HELPER_COLUMNS = [
    ("dr", "Element width dr (m)"),
    ("c", "Chord c (m)"),
    ("twist", "Twist (deg)"),
    ("airfoil", "Airfoil"),
    ("sigma", "Local solidity sigma' = B c/(2 pi r)"),
    ("alook", "alpha looked up (deg)"),
    ("row", "Table row (MATCH)"),
]
REFINED_COLUMNS = [
    ("ap", "Tang. Ind. Factor a' [7.1]"),
    ("ap_new", "New a' [7.1]"),
    ("error_p", "Error a' - a'_new"),
    ("F_tip", "Tip loss F_tip [7.2]"),
    ("F_hub", "Hub loss F_hub [7.2]"),
    ("F", "F = F_tip F_hub"),
    ("k", "k = sigma' CN/(4F sin^2 phi)"),
    ("kp", "k' = sigma' CIN-PL/(4F sin phi cos phi)"),
    # helper cells of the high-induction corrections that need them (Glauert's Newton steps)
    *[h for model in HIGH_INDUCTION.values() for h in model.helpers],
]
#: Extra columns of a refined sheet whose rotor is not flat (docs/theory.md section 7).
GEOMETRY_COLUMNS = [
    ("azimuth", "Azimuth psi (deg) of the sector"),
    ("prebend", "Prebend (m)"),
    ("presweep", "Presweep (m)"),
    ("x_az", "x_az (m) [G1]"),
    ("z_az", "z_az = torque arm (m) [G2]"),
    ("cone", "Local cone (deg) [G4]"),
    ("cone_T", "Cone projecting the thrust (deg) [G4 with hub and tip]"),
    ("vx", "V_x normal to the element (m/s) [G7]"),
    ("vy", "V_y in the rotor plane (m/s) [G8]"),
]
#: Extra columns of a refined sheet with rotational augmentation (docs/theory.md section 9.1-9.4):
#: the 2-D polar's values, the model's factors and the increments; CL and CD (Swift's columns
#: G, H) are then the 3-D values C_N and C_T use.
STALL_COLUMNS = [
    ("c_r", "Chord ratio c/r [9.5-9.8]"),
    ("sd_fl", "Lift factor f_L (Snel 9.5, Du-Selig 9.6, Chaviaropoulos-Hansen 9.8)"),
    ("sd_gd", "Drag factor g_D (Snel 0, Du-Selig -f_D 9.7, Chaviaropoulos-Hansen 9.8)"),
    ("sd_w", "Window w(alpha) [9.4]"),
    ("cl2d", "CL,2D of the polar [Sec. 6]"),
    ("cd2d", "CD,2D of the polar [Sec. 6]"),
    ("cl_lin", "Linear lift CL,lin = m (alpha - alpha_0) [9.3]"),
    ("d_cl", "Delta CL = f_L w (CL,lin - CL,2D) [9.1]"),
    ("d_cd", "Delta CD = g_D w (CD,2D - CD,0) [9.2]"),
]
#: Extra columns of a refined sheet in skew (yaw or tilt) with Glauert's yawed momentum
#: (docs/theory.md section 9.7): the axial k, Newton's steps on b = 1 - a of eq. 9.13; k is
#: then k_eff of eq. 9.14.
SKEW_MOMENTUM_COLUMNS = [
    ("k_ax", "k axial = sigma' CN/(4F sin^2 phi) [Sec. 3]"),
    *[(f"skb_{j}", f"b = 1 - a, Newton step {j} on eq. 9.13")
      for j in range(1, SKEW_MOMENTUM_STEPS + 1)],
]
#: Extra columns of a refined sheet in skew with the Pitt-Peters redistribution (section
#: 9.6): the solved, uniform a of the a column redistributed, and the loads (dT, dQ) from
#: the chain of Table 2 evaluated at (a_skew, a').
PITT_PETERS_COLUMNS = [
    ("cos_psi_d", "cos psi_d, azimuth from downwind [9.12]"),
    ("chi", "Wake skew chi = (1 + 0.6 a) chi_0 (deg) [9.10]"),
    ("a_skew", "a_skew = a (1 + 15 pi/32 (r/R) tan(chi/2) cos psi_d) [9.11]"),
    ("phi_s", "phi at a_skew (deg) [5.3, 9.11]"),
    ("alpha_s", "alpha at a_skew (deg) [5.5]"),
    ("alook_s", "alpha looked up at a_skew (deg)"),
    ("row_s", "Table row at a_skew (MATCH)"),
    ("cl_s", "CL at a_skew"),
    ("cd_s", "CD at a_skew"),
    ("cn_s", "CN at a_skew [5.6]"),
    ("c_inplane_s", "CIN-PL at a_skew [5.7]"),
    ("vrel_s", "V_rel at a_skew (m/s) [5.4]"),
]
#: Swift's CL and CD headers on a sheet with stall delay: the 3-D values.
STALL_HEADERS = {"cl": "CL,3D = CL,2D + Delta CL [9.1]", "cd": "CD,3D = CD,2D + Delta CD [9.2]"}


#: Number format of each Table 2 column (style.load for the loads: set per sheet).
COLUMN_FORMAT = {
    "a": style.INDUCTION, "SN": style.INTEGER, "r": style.LENGTH, "phi": style.ANGLE, "vrel": style.SPEED,
    "alpha": style.ANGLE, "cl": style.COEFFICIENT, "cd": style.COEFFICIENT, "cn": style.COEFFICIENT,
    "c_inplane": style.COEFFICIENT, "a_new": style.INDUCTION, "error": style.SCIENTIFIC, "dr": style.LENGTH,
    "c": style.LENGTH, "twist": style.ANGLE, "sigma": style.RATIO, "alook": style.ANGLE,
    "row": style.INTEGER, "ap": style.INDUCTION, "ap_new": style.INDUCTION, "error_p": style.SCIENTIFIC,
    "F_tip": style.RATIO, "F_hub": style.RATIO, "F": style.RATIO, "k": style.RATIO, "kp": style.RATIO,
    "azimuth": style.ANGLE, "prebend": style.LENGTH, "presweep": style.LENGTH, "x_az": style.LENGTH,
    "z_az": style.LENGTH, "cone": style.ANGLE, "cone_T": style.ANGLE, "vx": style.SPEED,
    "vy": style.SPEED, "c_r": style.RATIO, "sd_fl": style.RATIO, "sd_gd": style.RATIO,
    "sd_w": style.RATIO, "cl2d": style.COEFFICIENT, "cd2d": style.COEFFICIENT,
    "cl_lin": style.COEFFICIENT, "d_cl": style.COEFFICIENT, "d_cd": style.COEFFICIENT,
    "k_ax": style.RATIO, "cos_psi_d": style.RATIO, "chi": style.ANGLE, "a_skew": style.INDUCTION,
    "phi_s": style.ANGLE, "alpha_s": style.ANGLE, "alook_s": style.ANGLE, "row_s": style.INTEGER,
    "cl_s": style.COEFFICIENT, "cd_s": style.COEFFICIENT, "cn_s": style.COEFFICIENT,
    "c_inplane_s": style.COEFFICIENT, "vrel_s": style.SPEED,
}


def column_format(key: str) -> str:
    """The number format of a Table 2 (or iteration sheet) column; a correction's helper
    cells (Glauert's Newton steps on b = 1 - a) as ratios."""
    return COLUMN_FORMAT.get(key, style.RATIO)



class BemSheet:
    """One of BEM.Basic / BEM.Refined."""

    T1_HEAD = 6
    T2_HEAD = 14

    def __init__(self, wb: Workbook, title: str, model: SheetModel, airfoil: AirfoilSheet,
                 iteration: str, iteration_steps: int, *, blank: bool = False) -> None:
        self.wb = wb
        self.blank = blank  # a student's sheet: dependent cells left empty
        self.blanked: list[tuple[str, str, int | None]] = []  # (cell, quantity, section)
        self.m = model
        self.af = airfoil
        self.iteration = iteration
        self.steps = iteration_steps
        self.w = SheetWriter(wb, title)
        #: Table 2 rows: one per element, repeated per azimuth sector (sector-major)
        self.n_el = model.case.blade.sections
        self.n = self.n_el * model.case.sectors
        #: the refined sheet of a rotor that is not flat carries the geometry columns
        self.geometry = model.refined and not model.case.flat
        self.cols = {key: i + 1 for i, (key, _) in enumerate(SWIFT_COLUMNS)}
        start = len(SWIFT_COLUMNS) + 2
        extra = HELPER_COLUMNS + (REFINED_COLUMNS if model.refined else [])
        if self.geometry:
            extra = extra + GEOMETRY_COLUMNS
        #: the refined sheet of a case with rotational augmentation (section 9.1-9.4)
        self.stall = model.refined and model.case.model.stall_delay != "none"
        if self.stall:
            extra = extra + STALL_COLUMNS
        cm = model.case
        #: chi_0 (rad, eq. 9.9): the skewed-inflow cells are written where it is not 0 (the
        #: sheet then has its geometry columns and sectors); at 0 neither switch changes a
        #: number, in the engine or here
        self.chi0 = skew.inflow_skew(cm.operating.yaw_deg, cm.rotor.tilt_deg)
        skewed = self.geometry and self.chi0 > 0
        self.skew_k = skewed and cm.model.skew_momentum
        self.pitt = skewed and cm.model.skew_correction == "pitt-peters"
        if self.skew_k:
            extra = extra + SKEW_MOMENTUM_COLUMNS
        if self.pitt:
            extra = extra + PITT_PETERS_COLUMNS
        for i, (key, _) in enumerate(extra):
            self.cols[key] = start + i
        self.headers = dict(SWIFT_COLUMNS + extra)
        if self.stall:
            self.headers.update(STALL_HEADERS)
        if self.skew_k:
            self.headers["k"] = "k_eff = a/(1 - a) of Glauert's yawed momentum [9.14]"
        if self.pitt and model.skewed is None:
            model.skewed = engine_skewed_state(model)
        if self.pitt:
            self.headers["dT"] = "Thrust dT (N) [5.10] at a_skew [9.11]"
            self.headers["dQ"] = "Torque dQ (N m) [5.11] at a_skew [9.11]"
        self.first = self.T2_HEAD + 1
        self.last = self.first + self.n - 1
        self.iter_writer: SheetWriter | None = None
        #: number formats set from the values (the loads' magnitude), by column key
        self.formats: dict[str, str] = {}
        #: the sheet's notes, written below Table 3
        self.notes: list[str] = []
        #: first station row of the Design sheet when the blade follows it (designed cases)
        self.design_first_row: int | None = None
        #: the text of every Table 2 formula (bem_formulas)
        self.formulas = Table2Formulas(Table2Layout(
            model.case, model.prefix, model.refined, self.geometry, self.stall, self.skew_k,
            self.pitt, self.n_el, self.cols, self.first, tuple(model.problem.airfoils.airfoils),
            airfoil))

    def nm(self, name: str) -> str:
        """The defined name ``name`` of this sheet (with its prefix)."""
        return self.m.prefix + name

    def cell(self, key: str, i: int) -> str:
        """The cell of Table 2's column ``key`` in row i."""
        return self.formulas.cell(key, i)

    # ------------------------------------------------------------------ Table 1
    def write_table1(self) -> None:
        w, m, c = self.w, self.m, self.m.case
        op, rot, b = c.operating, c.rotor, c.blade
        w.text(1, 1, c.title or "bem_sheet case", TITLE_FONT)
        kind = ("refined model: the switches in Table 1 turn each correction on (1) or off (0)"
                if m.refined else "Swift's basic model (no tangential induction, tip or hub loss, "
                "high-induction or post-stall correction)")
        # the notes stand below Table 3 (self.notes), so that page 1 carries the table's rows
        w.text(2, 1, "Yellow cells are inputs; every other number is a formula. Notes: below "
                     "Table 3.", NOTE_FONT)
        self.notes.append(f"Glauert blade-element momentum method, Swift (2011) section 5: "
                          f"{kind}.")
        w.text(self.T1_HEAD - 1, 1, "Table 1: Independent Parameters", HEADER_FONT)
        items: list[tuple[str, str, Any, str | None]] = [
            ("Wind Velocity (m/s)", "U_inf", op.wind_speed_m_s, None),
            ("Rotor Angular Velocity (rad/s)", "Omega", op.omega_rad_s, None),
            ("Tip Speed Ratio [2.7]", "Tip_Speed_Ratio", c.tip_speed_ratio,
             f"={self.nm('Omega')}*{self.nm('R_tip')}/{self.nm('U_inf')}"),
            ("No. of Blades", "N_blades", rot.blades, None),
            ("Rotor Radius (m)", "R_tip", rot.tip_radius_m, None),
            ("No. of Sections", "N_sections", b.sections, None),
            ("Chord (m)", "Chord_m", b.uniform_chord_m, None),
            ("Pitch (deg)", "Pitch_deg", op.pitch_deg, None),
            ("Air Density (kg/m^3)", "Rho_air", op.air_density_kg_m3, None),
            ("Hub Radius (m)", "R_hub", rot.hub_radius_m, None),
            ("Twist (deg)", "Twist_deg", float(b.twist_deg[0]) if b.layout == "uniform" else None,
             None),
            ("Initial a (iteration start)", "Initial_a", c.model.initial_a, None),
            ("Relaxation (iteration)", "Relaxation", c.model.relaxation, None),
        ]
        if self.geometry:
            items += [
                ("Precone (deg) [G1, G2]", "Precone_deg", rot.precone_deg, None),
                ("Shaft tilt (deg) [G5, G7]", "Tilt_deg", rot.tilt_deg, None),
                ("Yaw (deg) [G7, G8]", "Yaw_deg", op.yaw_deg, None),
                ("Shear exponent [G6]", "Shear_exp", op.shear_exponent, None),
                ("Hub height (m) [G6]", "Hub_height", rot.hub_height_m, None),
                ("Tip prebend (m) [G9]", "Prebend_tip", rot.prebend_tip_m, None),
                ("Tip presweep (m) [G9]", "Presweep_tip", rot.presweep_tip_m, None),
                ("Azimuth sectors", "Sectors", c.sectors, None),
            ]
        if m.refined:
            mm = c.model
            items += [
                ("Tangential induction (1/0)", "Tangential", int(mm.tangential_induction), None),
                ("Tip loss (1/0)", "Tip_loss", int(mm.tip_loss), None),
                ("Hub loss (1/0)", "Hub_loss", int(mm.hub_loss), None),
                ("High-induction: " + " | ".join(HIGH_INDUCTION), "High_induction",
                 mm.high_induction, None),
                ("Post-stall: none | viterna", "Post_stall", mm.post_stall, None),
            ]
        n_switches = len(items)
        extra_choices = []
        if self.stall:
            items.append(("Stall delay [9.1-9.8]: " + " | ".join(stall_delay.MODELS), "Stall_delay",
                          c.model.stall_delay, None))
            extra_choices.append('"' + ",".join(stall_delay.MODELS) + '"')
        if self.skew_k or self.pitt:
            items.append(("Inflow skew chi_0 (deg) [9.9]", "Chi0_deg", math.degrees(self.chi0),
                          skew.inflow_skew.formula(self.nm("Yaw_deg"), self.nm("Tilt_deg"))))
        if self.skew_k:
            items.append(("Yawed momentum (1/0) [9.13]", "Skew_momentum", 1, None))
            extra_choices.append('"0,1"')
        if self.pitt:
            items.append(("Skew correction [9.11]: none | pitt-peters", "Skew_correction",
                          c.model.skew_correction, None))
            extra_choices.append('"none,pitt-peters"')
        row = self.T1_HEAD
        for j, (label, name, value, formula) in enumerate(items):
            col = j + 1
            hc = w.text(row, col, label, HEADER_FONT)
            hc.alignment = WRAP
            if value is None:
                # wrapped: the words would widen a column of Table 2 (CL's, for the chord)
                # and part its header from its values
                tc = w.text(row + 1, col, "not given (no shear)" if name == "Hub_height"
                            else "station table (Table 2)")
                tc.alignment = WRAP
                continue
            if formula:
                w.formula(row + 1, col, formula, value,
                          fmt=style.ANGLE if name == "Chi0_deg" else style.TSR)
            elif isinstance(value, str):
                cc = w.text(row + 1, col, value)
                cc.fill = INPUT_FILL
            else:
                w.number(row + 1, col, value, is_input=True)
            w.name(self.nm(name), row + 1, col)
        if m.refined:
            # drop-down lists on the five switch cells (the last five items of Table 1)
            choices = ['"0,1"', '"0,1"', '"0,1"', '"' + ",".join(HIGH_INDUCTION) + '"',
                       '"none,viterna"']
            cells = [n_switches - len(choices) + 1 + k for k in range(len(choices))]
            # and the switches after them (stall delay, skewed inflow): not the chi_0 cell
            cells += [j + 1 for j, it in enumerate(items) if j >= n_switches and it[3] is None]
            for col, allowed in zip(cells, choices + extra_choices, strict=True):
                dv = DataValidation(type="list", formula1=allowed, allow_blank=False)
                dv.add(f"{column_letter(col)}{row + 1}")
                w.ws.add_data_validation(dv)

    # ------------------------------------------------------------------ formulas
    # ------------------------------------------------------------------ Table 2
    def write_table2(self) -> None:
        """Table 2: the headers, the notes on how the a column iterates, and one row per
        element and sector, every dependent cell a formula beside the engine's value."""
        w = self.w
        w.text(self.T2_HEAD - 1, 1, "Table 2: Dependent Parameters", HEADER_FONT)
        # the empty rows between Table 1 and Table 2 (row T2_HEAD - 2 may carry a short
        # note, e.g. an assignment's) are thin spacers: page 1 carries Table 2's rows
        for r in range(self.T1_HEAD + 2, self.T2_HEAD - 2):
            w.ws.row_dimensions[r].height = SPACER_ROW_PT
        self.notes.extend(self._table2_notes())
        for key, col in self.cols.items():
            hc = w.text(self.T2_HEAD, col, self.headers[key], HEADER_FONT)
            hc.alignment = WRAP
        w.title_rows = f"{self.T2_HEAD}:{self.T2_HEAD}"
        w.table_end = self.last  # the header is Table 2's, not Table 3's (style: printing)
        w.title_cols = "A:C"  # a, section number, r on every printed page
        values = self.table2_values()
        self.formats = {"dT": style.load(values["dT"]), "dQ": style.load(values["dQ"])}
        for i in range(self.n):
            self._table2_row(i, values)

    def _table2_notes(self) -> list[str]:
        """The notes on Table 2 (written below Table 3): how the a column iterates, and
        the refinements the sheet writes."""
        notes = []
        if self.iteration == "solver":
            notes.append("The a column holds converged values. After changing an input, re-run "
                         "Excel's Solver (Data > Solver): set the objective cell 'Sum of squared "
                         "errors' of Table 3 to its minimum (0) by changing the a column"
                         + (" and the a' column" if self.m.refined else "") + ".")
        elif self.iteration == "unrolled":
            if getattr(self, "requested_iteration", "") == "circular":
                notes.append("Circular mode: this refined sheet iterates unrolled instead; its "
                             "chain written as one self-referencing formula would exceed Excel's "
                             "8192-character limit.")
            notes.append(f"The a column is the result of {self.steps} relaxed fixed-point steps "
                         f"on the sheet '{self.iter_title}', in plain formulas: the sheet "
                         "re-converges by itself when an input changes.")
        else:
            notes.append("Each a cell refers to itself, a <- a + w (a_new(a) - a) with a_new "
                         "written out (a circular reference; an empty or error cell restarts "
                         "from Initial_a); iterative calculation is switched on in this workbook "
                         "(Excel: File > Options > Formulas; LibreOffice: Tools > Options > Calc "
                         "> Calculate), so the sheet re-converges when an input changes.")
        notes.append("a_new [5.8]: where phi < 0 (propeller brake) Ning's (2014) branch, "
                     "a = k/(k - 1) for k > 1, else 0, as the solver.")
        if self.stall:
            notes.append("Stall delay (docs/theory.md 9.1-9.4): CL and CD are the 2-D polar's "
                         "plus f_L w (CL,lin - CL,2D) and g_D w (CD,2D - CD,0); the polar's m, "
                         "alpha_0, CD,0 and alpha_max are named on the Airfoil sheet (KEY_SD_m, "
                         "...).")
        if self.skew_k:
            notes.append("Yawed momentum (9.13-9.14): k_eff replaces k in a_new; it is 1/b - 1 "
                         f"after {SKEW_MOMENTUM_STEPS} Newton steps on eq. 9.13 for b = 1 - a "
                         "from b = 1/(1 + k).")
        if self.pitt:
            notes.append("Pitt-Peters (9.9-9.12): the a column holds the uniform solution; dT "
                         "and dQ come from the chain evaluated again at a_skew, as AeroDyn (its "
                         "momentum balance then no longer holds exactly).")
        return notes

    def table2_values(self) -> dict[str, np.ndarray]:
        """Every Table 2 column's cached value, by key (bem_values: the engine's state,
        loads per span times the integration weights, geometry and corrections)."""
        m = self.m
        st = m.state
        values = element_values(m)
        t_span, q_span = self.loads_per_span()
        values["dT"] = t_span * m.weights
        values["dQ"] = q_span * m.weights
        if self.geometry:
            values.update(geometry_values(m))
        if self.stall:
            values.update(stall_values(m, st))
        if self.skew_k:
            values.update(skew_momentum_values(m, st, self.chi0))
        if self.pitt:
            values.update(pitt_peters_values(m, self.chi0))
        return values

    def _table2_row(self, i: int, values: dict[str, np.ndarray]) -> None:
        """Row i of Table 2 (element i % n_el of sector i // n_el)."""
        w, m, nm, fx = self.w, self.m, self.nm, self.formulas
        b = m.case.blade
        e = i % self.n_el  # the element of row i (rows repeat per azimuth sector)
        row = self.first + i
        ref = {key: self.cell(key, i) for key in self.cols}
        af_index = int(b.airfoil_index[e])
        # inputs and geometry
        if self.blank:
            self._leave_blank("a", i)
            if self.m.refined:
                self._leave_blank("ap", i)
        else:
            self._a_cells(i, row)
        w.number(row, self.cols["SN"], e + 1)
        if b.layout == "uniform" and self.blank:
            self._leave_blank("r", i)
            w.formula(row, self.cols["c"], nm("Chord_m"), b.chord_m[e])
            w.formula(row, self.cols["twist"], nm("Twist_deg"), b.twist_deg[e])
        elif b.layout == "uniform":
            w.formula(row, self.cols["r"], fx.uniform_radius(ref), b.r_m[e], fmt=style.LENGTH)
            w.formula(row, self.cols["c"], nm("Chord_m"), b.chord_m[e])
            w.formula(row, self.cols["twist"], nm("Twist_deg"), b.twist_deg[e])
        elif self.design_first_row is not None:
            # a designed blade: chord and twist follow the Design sheet's formulas
            d_row = self.design_first_row + e
            w.number(row, self.cols["r"], float(b.r_m[e]), is_input=True, fmt=style.LENGTH)
            src = f"'{DESIGN_SHEET}'!"
            w.formula(row, self.cols["c"], f"{src}{DESIGN_COLUMN['chord']}{d_row}",
                      b.chord_m[e], fmt=style.LENGTH)
            w.formula(row, self.cols["twist"], f"{src}{DESIGN_COLUMN['twist']}{d_row}",
                      b.twist_deg[e], fmt=style.ANGLE)
        else:
            w.number(row, self.cols["r"], float(b.r_m[e]), is_input=True, fmt=style.LENGTH)
            w.number(row, self.cols["c"], float(b.chord_m[e]), is_input=True,
                     fmt=style.LENGTH)
            w.number(row, self.cols["twist"], float(b.twist_deg[e]), is_input=True,
                     fmt=style.ANGLE)
        w.text(row, self.cols["airfoil"], b.airfoil_names[e])
        formulas: dict[str, str] = {}
        if self.geometry:  # the stations' azimuth, prebend and presweep are inputs
            for key in ("azimuth", "prebend", "presweep"):
                w.number(row, self.cols[key], float(values[key][i]), is_input=True,
                         fmt=column_format(key))
            formulas.update(fx.geometry(i, ref))
        formulas["dr"] = fx.width(i)
        formulas["sigma"] = fx.sigma(ref)
        if self.pitt:
            formulas.update(fx.pitt_peters(ref, af_index))
        formulas.update(fx.row(i, ref, af_index))
        for key, text in formulas.items():
            self._put(row, key, text, m.weights[i] if key == "dr" else values[key][i], i)

    def _put(self, row: int, key: str, formula: str, value: Any, i: int) -> None:
        """A dependent cell: its formula, or (student sheet) left empty and listed."""
        if self.blank:
            self._leave_blank(key, i)
        else:
            self.w.formula(row, self.cols[key], formula, value,
                           fmt=self.formats.get(key, column_format(key)))

    def _leave_blank(self, key: str, i: int | None, cell: str | None = None) -> None:
        ref = cell or self.cell(key, i)
        self.w.ws[ref].fill = BLANK_FILL
        self.w.ws[ref].number_format = self.formats.get(key, column_format(key))
        self.blanked.append((ref, self.headers.get(key, key), None if i is None else i + 1))

    def _a_cells(self, i: int, row: int) -> None:
        w, st = self.w, self.m.state
        a_ref, ap_ref = self.cell("a", i), (self.cell("ap", i) if self.m.refined else None)
        if self.iteration == "solver":
            w.number(row, self.cols["a"], float(st.a[i]), is_input=True, fmt=style.INDUCTION)
            if ap_ref:
                w.number(row, self.cols["ap"], float(st.a_prime[i]), is_input=True, fmt=style.INDUCTION)
        elif self.iteration == "unrolled":
            a_src, ap_src = self.iter_final[i]
            w.formula(row, self.cols["a"], a_src, st.a[i], fmt=style.INDUCTION)
            if ap_ref:
                w.formula(row, self.cols["ap"], ap_src, st.a_prime[i], fmt=style.INDUCTION)
        else:
            # One self-referencing cell per element, a <- a + w (a_new(a) - a), with a_new
            # written out in full: LibreOffice iterates a cycle correctly only when it is
            # linear (a cycle with a shortcut, a -> phi -> a_new -> a beside
            # a -> phi -> alpha -> CL -> CN -> a_new, leaves the cells off its first path
            # at their first value).
            relax = self.nm("Relaxation")
            start = self.nm("Initial_a")
            inline = self.formulas.inline_a_new(i)
            # guarded: a cell that is empty (0 in a cycle's first pass, as in a file saved
            # without values) or holds an error restarts from Initial_a; an error inside a
            # cycle would otherwise never leave it
            text = circular_guard(a_ref, start, f"{a_ref}+{relax}*({inline}-{a_ref})")
            if len(text) > EXCEL_FORMULA_LIMIT:
                raise InputError(
                    f"the circular formula of section {i + 1} would be {len(text)} characters, "
                    f"over Excel's limit of {EXCEL_FORMULA_LIMIT}; use --iteration unrolled",
                    key="--iteration circular", show_value=False)
            w.formula(row, self.cols["a"], text, st.a[i], fmt=style.INDUCTION)

    def loads_per_span(self) -> tuple[np.ndarray, np.ndarray]:
        """The solver's thrust and torque per unit span at the sheet's state (eqs 5.10, 5.11)."""
        return loads_per_span(self.m.case, self.m.state if self.m.skewed is None
                              else self.m.skewed)

    # ------------------------------------------------------------------ Table 3
    def write_table3(self) -> dict[str, float]:
        w, m, nm = self.w, self.m, self.nm
        r0 = self.last + 3
        w.text(r0 - 1, 1, "Table 3: Performance Parameters", HEADER_FONT)
        dT = f"{column_letter(self.cols['dT'])}{self.first}:{column_letter(self.cols['dT'])}{self.last}"
        dQ = f"{column_letter(self.cols['dQ'])}{self.first}:{column_letter(self.cols['dQ'])}{self.last}"
        err = (f"{column_letter(self.cols['error'])}{self.first}:"
               f"{column_letter(self.cols['error'])}{self.last}")
        st, op = m.state, m.case.operating
        t_span, q_span = self.loads_per_span()
        T = float(np.sum(t_span * m.weights))
        Q = float(np.sum(q_span * m.weights))
        # the solve behind the sheet has already checked its CP against Betz's limit
        tot = rotor_totals(m.case, op.wind_speed_m_s, op.omega_rad_s, T, Q, converged=False)
        P, cp, ct = tot["power_W"], tot["cp"], tot["ct"]
        sse = float(np.sum(st.error ** 2) + (np.sum(st.error_prime ** 2) if m.refined else 0))
        if m.refined:
            e2 = (f"{column_letter(self.cols['error_p'])}{self.first}:"
                  f"{column_letter(self.cols['error_p'])}{self.last}")
            sse_f = f"SUMSQ({err})+SUMSQ({e2})"
        else:
            sse_f = f"SUMSQ({err})"
        T_ref, Q_ref, P_ref = f"A{r0 + 1}", f"B{r0 + 1}", f"C{r0 + 1}"
        # the swept radius R cos(precone) of eq. G10 on a refined sheet that is not flat
        R = (f"({swept_radius.formula(nm('R_tip'), nm('Precone_deg'))})" if self.geometry
             else nm("R_tip"))
        items = [
            ("Sum Thrust T (N) [5.12]", f"SUM({dT})", T, "Thrust_N"),
            ("Sum Torque Q (N m) [5.13]", f"SUM({dQ})", Q, "Torque_Nm"),
            ("Power P = Omega Q (W) [5.14]", f"{nm('Omega')}*{Q_ref}", P, "Power_W"),
            ("CP [5.15]", power_coefficient.formula(P_ref, nm("Rho_air"), R, nm("U_inf")),
             cp, "CP_rotor"),
            ("CT [5.16]", thrust_coefficient.formula(T_ref, nm("Rho_air"), R, nm("U_inf")),
             ct, "CT_rotor"),
            ("Sum of squared errors (Solver objective)", sse_f, sse, "SSE"),
        ]
        for j, (label, formula, value, name) in enumerate(items):
            hc = w.text(r0, j + 1, label, HEADER_FONT)
            hc.alignment = WRAP
            if self.blank:
                if name != "SSE":
                    self._leave_blank(name, None, cell=f"{column_letter(j + 1)}{r0 + 1}")
                    self.blanked[-1] = (self.blanked[-1][0], label, None)
            else:
                fmt = (style.load(value) if j < 3 else style.SCIENTIFIC if name == "SSE"
                       else style.COEFFICIENT)
                w.formula(r0 + 1, j + 1, formula, value, fmt=fmt)
            w.name(self.nm(name), r0 + 1, j + 1)
        # a student's sheet (blank) carries the assignment's own notes above Table 1 instead.
        # The notes start right of the key columns (A:C, repeated on every printed page), so
        # that they wrap over page 1's width and print there only
        for j, text in enumerate([] if self.blank else self.notes):
            w.text(r0 + 3 + j, NOTE_COLUMN, text, NOTE_FONT)
        w.ws.freeze_panes = w.ws.cell(row=self.first, column=3)
        return {"thrust_N": T, "torque_Nm": Q, "power_W": P, "cp": cp, "ct": ct}

    @property
    def iter_title(self) -> str:
        """The title of this sheet's unrolled-iteration sheet."""
        return "Iteration (Refined)" if self.m.refined else "Iteration (Basic)"


def circular_guard(cell: str, start: str, step: str) -> str:
    """The formula of a self-referencing cell: ``step`` (which refers to ``cell``), but
    ``start`` while ``cell`` is 0 (empty: a cycle's first pass in a file saved without
    values) or an error. Without the guard an error inside a cycle never leaves it."""
    return f"IFERROR(IF({cell}=0,{start},{step}),{start})"


