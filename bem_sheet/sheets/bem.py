"""The BEM.Basic and BEM.Refined sheets: Swift's Table 1 (inputs, defined names), Table 2
(one row per blade section, every dependent cell a formula) and Table 3 (sums, power, CP,
CT); Swift 2011 section 5, docs/theory.md sections 1-3. The unrolled iteration sheet is in
:mod:`bem_sheet.sheets.iteration`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from openpyxl import Workbook
from openpyxl.worksheet.datavalidation import DataValidation

from ..errors import InputError
from ..hawt import skew as skew_
from ..hawt import stall_delay as sd
from ..hawt.api import loads_per_span, rotor_totals
from ..hawt.corrections import HIGH_INDUCTION, SKEW_MOMENTUM_STEPS
from ..hawt.geometry import sector_azimuths
from ..hawt.kernel import ElementProblem, ElementState, element_state
from ..model.airfoil import NominalAirfoil, Polar
from ..model.case import Case
from . import style as st_
from .airfoil import AirfoilSheet, nominal_viterna_formulas
from .cells import BLANK_FILL, HEADER_FONT, INPUT_FILL, NOTE_FONT, TITLE_FONT, WRAP, SheetWriter
from .charts import _col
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
    ("ct", "CIN-PL [5.7]"),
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
    ("ct_s", "CIN-PL at a_skew [5.7]"),
    ("vrel_s", "V_rel at a_skew (m/s) [5.4]"),
]
#: The Table 2 columns the Pitt-Peters chain evaluates again at a_skew.
PITT_PETERS_CHAIN = {"phi": "phi_s", "alpha": "alpha_s", "alook": "alook_s", "row": "row_s",
                     "cl": "cl_s", "cd": "cd_s", "cn": "cn_s", "ct": "ct_s"}
#: Swift's CL and CD headers on a sheet with stall delay: the 3-D values.
STALL_HEADERS = {"cl": "CL,3D = CL,2D + Delta CL [9.1]", "cd": "CD,3D = CD,2D + Delta CD [9.2]"}


#: Number format of each Table 2 column (style.load for the loads: set per sheet).
COLUMN_FORMAT = {
    "a": st_.INDUCTION, "SN": st_.INTEGER, "r": st_.LENGTH, "phi": st_.ANGLE, "vrel": st_.SPEED,
    "alpha": st_.ANGLE, "cl": st_.COEFFICIENT, "cd": st_.COEFFICIENT, "cn": st_.COEFFICIENT,
    "ct": st_.COEFFICIENT, "a_new": st_.INDUCTION, "error": st_.SCIENTIFIC, "dr": st_.LENGTH,
    "c": st_.LENGTH, "twist": st_.ANGLE, "sigma": st_.RATIO, "alook": st_.ANGLE,
    "row": st_.INTEGER, "ap": st_.INDUCTION, "ap_new": st_.INDUCTION, "error_p": st_.SCIENTIFIC,
    "F_tip": st_.RATIO, "F_hub": st_.RATIO, "F": st_.RATIO, "k": st_.RATIO, "kp": st_.RATIO,
    "azimuth": st_.ANGLE, "prebend": st_.LENGTH, "presweep": st_.LENGTH, "x_az": st_.LENGTH,
    "z_az": st_.LENGTH, "cone": st_.ANGLE, "cone_T": st_.ANGLE, "vx": st_.SPEED,
    "vy": st_.SPEED, "c_r": st_.RATIO, "sd_fl": st_.RATIO, "sd_gd": st_.RATIO,
    "sd_w": st_.RATIO, "cl2d": st_.COEFFICIENT, "cd2d": st_.COEFFICIENT,
    "cl_lin": st_.COEFFICIENT, "d_cl": st_.COEFFICIENT, "d_cd": st_.COEFFICIENT,
    "k_ax": st_.RATIO, "cos_psi_d": st_.RATIO, "chi": st_.ANGLE, "a_skew": st_.INDUCTION,
    "phi_s": st_.ANGLE, "alpha_s": st_.ANGLE, "alook_s": st_.ANGLE, "row_s": st_.INTEGER,
    "cl_s": st_.COEFFICIENT, "cd_s": st_.COEFFICIENT, "cn_s": st_.COEFFICIENT,
    "ct_s": st_.COEFFICIENT, "vrel_s": st_.SPEED,
}


def column_format(key: str) -> str:
    """The number format of a Table 2 (or iteration sheet) column; a correction's helper
    cells (Glauert's Newton steps on b = 1 - a) as ratios."""
    return COLUMN_FORMAT.get(key, st_.RATIO)


@dataclass
class SheetModel:
    """What one BEM sheet shows: its case, solution and cell layout."""

    case: Case
    refined: bool
    prefix: str  # defined-name prefix: "" or "Ref_"
    problem: ElementProblem
    state: ElementState
    weights: np.ndarray
    #: with the Pitt-Peters correction: the state at (a_skew, a') whose loads the sheet
    #: sums (the engine's solution); ``state`` is then the uniform one the a column holds
    skewed: ElementState | None = None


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
        self.chi0 = skew_.inflow_skew(cm.operating.yaw_deg, cm.rotor.tilt_deg)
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
            model.skewed = self.skewed_state(model.state)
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

    def nm(self, name: str) -> str:
        return self.m.prefix + name

    def cell(self, key: str, i: int) -> str:
        return f"{_col(self.cols[key])}{self.first + i}"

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
            items.append(("Stall delay [9.1-9.8]: " + " | ".join(sd.MODELS), "Stall_delay",
                          c.model.stall_delay, None))
            extra_choices.append('"' + ",".join(sd.MODELS) + '"')
        if self.skew_k or self.pitt:
            items.append(("Inflow skew chi_0 (deg) [9.9]", "Chi0_deg", math.degrees(self.chi0),
                          f"DEGREES(ACOS(COS(RADIANS({self.nm('Yaw_deg')}))*"
                          f"COS(RADIANS({self.nm('Tilt_deg')}))))"))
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
                w.text(row + 1, col, "not given (no shear)" if name == "Hub_height"
                       else "station table (Table 2)")
                continue
            if formula:
                w.formula(row + 1, col, formula, value,
                          fmt=st_.ANGLE if name == "Chi0_deg" else st_.TSR)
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
                dv.add(f"{_col(col)}{row + 1}")
                w.ws.add_data_validation(dv)

    # ------------------------------------------------------------------ formulas
    def element_formulas(self, ref: dict[str, str], airfoil_index: int) -> dict[str, str]:
        """The formulas of one element, given the cells of its inputs and intermediates."""
        nm = self.nm
        f: dict[str, str] = {}
        r, a = ref["r"], ref["a"]
        rad_phi = f"RADIANS({ref['phi']})"
        if self.m.refined:
            if self.geometry:  # tan phi = V_x (1-a) / (V_y (1+a')), section 7
                f["phi"] = f"DEGREES(ATAN2({ref['vy']}*(1+{ref['ap']}),{ref['vx']}*(1-{a})))"
            else:
                f["phi"] = (f"DEGREES(ATAN2({nm('Omega')}*{r}*(1+{ref['ap']}),"
                            f"{nm('U_inf')}*(1-{a})))")
            f["F_tip"] = (f"IF({nm('Tip_loss')}=1,2/PI()*ACOS(EXP(-{nm('N_blades')}/2*({nm('R_tip')}"
                          f"-{r})/({r}*ABS(SIN({rad_phi}))))),1)")
            f["F_hub"] = (f"IF({nm('Hub_loss')}=1,2/PI()*ACOS(EXP(-{nm('N_blades')}/2*({r}-"
                          f"{nm('R_hub')})/({nm('R_hub')}*ABS(SIN({rad_phi}))))),1)")
            f["F"] = f"{ref['F_tip']}*{ref['F_hub']}"
        else:
            f["phi"] = f"DEGREES(ATAN({nm('U_inf')}*(1-{a})/({nm('Omega')}*{r})))"
        f["alpha"] = f"{ref['phi']}-({nm('Pitch_deg')}+{ref['twist']})"
        airfoil = self.m.problem.airfoils.airfoils[airfoil_index]
        x = ref["alpha"]
        if isinstance(airfoil, NominalAirfoil):
            lin_cl = f"Lift_slope*RADIANS({x})"
            lin_cd = f"CD0_nominal+CD2_nominal*RADIANS({x})^2"
            if self.m.refined:
                v_cl, v_cd = nominal_viterna_formulas(x)
                f["cl"] = f'IF({nm("Post_stall")}="viterna",{v_cl},{lin_cl})'
                f["cd"] = f'IF({nm("Post_stall")}="viterna",{v_cd},{lin_cd})'
            else:
                f["cl"], f["cd"] = lin_cl, lin_cd
        else:
            t = self.af.table(airfoil)
            if airfoil.full_circle:
                f["alook"] = f"MOD({x}+180,360)-180"
            else:
                # plain floats: numpy 2's repr (np.float64(-12.0)) is no formula
                lo, hi = float(airfoil.alpha_deg[0]), float(airfoil.alpha_deg[-1])
                f["alook"] = f"MAX({lo!r},MIN({hi!r},{x}))"
            xl, i = ref["alook"], ref["row"]
            f["row"] = f"MIN(MATCH({xl},{t.key}_alpha,1),{t.count - 1})"
            for q in ("cl", "cd"):
                tab = f"{t.key}_{q}"
                al = f"{t.key}_alpha"
                f[q] = (f"INDEX({tab},{i})+({xl}-INDEX({al},{i}))*(INDEX({tab},{i}+1)-INDEX({tab},{i}))"
                        f"/(INDEX({al},{i}+1)-INDEX({al},{i}))")
        if self.stall:
            self._stall_formulas(f, ref, airfoil)
        f["cn"] = f"{ref['cl']}*COS({rad_phi})+{ref['cd']}*SIN({rad_phi})"
        f["ct"] = f"{ref['cl']}*SIN({rad_phi})-{ref['cd']}*COS({rad_phi})"
        if self.m.refined:
            s, F = ref["sigma"], ref["F"]
            f["k"] = f"{s}*{ref['cn']}/(4*{F}*SIN({rad_phi})^2)"
            if self.skew_k:
                self._skew_momentum_formulas(f, ref)
            f["kp"] = (f"IF({nm('Tangential')}=1,{s}*{ref['ct']}/(4*{F}*SIN({rad_phi})*COS({rad_phi})),0)")
            k = ref["k"]
            hi = nm("High_induction")
            # momentum theory, or past its branch point the correction named in the switch cell
            a_new = f"{k}/(1+{k})"
            for model in reversed(HIGH_INDUCTION.values()):
                if model.sheet is None:
                    continue
                forms = model.sheet(k, F, {key: ref.get(key, "") for key, _ in model.helpers})
                for key, _ in model.helpers:
                    f[key] = forms[key]
                a_new = (f'IF(AND({hi}="{model.name}",{k}>{model.branch_formula}),{forms["a"]},'
                         f"{a_new})")
            f["a_new"] = f'IF({ref["phi"]}<0,IF({k}>1,{k}/({k}-1),0),{a_new})'
            f["ap_new"] = f"IF({nm('Tangential')}=1,{ref['kp']}/(1-{ref['kp']}),0)"
        else:
            # Swift's eq. 5.8; for phi < 0 (propeller brake) Ning's branch, as the solver
            k = f"{ref['sigma']}*{ref['cn']}/(4*SIN({rad_phi})^2)"
            f["a_new"] = (f"IF({ref['phi']}<0,IF({k}>1,{k}/({k}-1),0),"
                          f"1/(1+4*SIN({rad_phi})^2/({ref['sigma']}*{ref['cn']})))")
        return f

    def _stall_formulas(self, f: dict[str, str], ref: dict[str, str], airfoil) -> None:
        """Rotational augmentation of the 2-D lookup in ``f`` (docs/theory.md eqs 9.1-9.8):
        f["cl"], f["cd"] become the 2-D values plus the increments; the intermediate
        quantities are cells where ``ref`` has them (Table 2) and inline otherwise (the
        iteration sheet, which takes c/r, f_L and g_D from Table 2)."""
        nm = self.nm

        def use(key: str, text: str) -> str:
            f[key] = text
            return ref[key] if ref.get(key) else f"({text})"

        key = self.af.stall_constants(airfoil)
        m, a0, cd0, amax = (f"{key}_SD_{q}" for q in ("m", "alpha0", "cd0", "alpha_max"))
        model = nm("Stall_delay")
        cr = use("c_r", f"{ref['c']}/{ref['r']}" if ref.get("c") else "")
        # Du & Selig's speed ratio Lambda = Omega R / sqrt(V^2 + (Omega R)^2) and exponent
        # d R / (Lambda r) (eqs 9.6, 9.7)
        omega_r = f"{nm('Omega')}*{nm('R_tip')}"
        lam = f"{omega_r}/SQRT({nm('U_inf')}^2+({omega_r})^2)"
        expo = f"{sd.DU_SELIG_D!r}/(({lam})*{ref['r']}/{nm('R_tip')})"

        def du_selig(e: str) -> str:
            p = f"{cr}^({e})"
            return (f"MAX(({sd.DU_SELIG_K!r}*{cr}*({sd.DU_SELIG_A!r}-{p})/({sd.DU_SELIG_B!r}+{p})"
                    f"-1)/(2*PI()),0)")

        ch = (f"{sd.CH_A!r}*{cr}^{sd.CH_H!r}*COS(RADIANS({ref['twist']}+{nm('Pitch_deg')}))"
              f"^{sd.CH_N!r}")
        fl = use("sd_fl", f'IF({model}="snel",{sd.SNEL_A!r}*{cr}^2,IF({model}="du-selig",'
                          f'{du_selig(expo)},IF({model}="chaviaropoulos-hansen",{ch},0)))')
        gd = use("sd_gd", f'IF({model}="du-selig",-{du_selig(f"0.5*{expo}")},'
                          f'IF({model}="chaviaropoulos-hansen",{fl},0))')
        x = f"(MOD({ref['alpha']}+180,360)-180)"  # alpha wrapped to [-180, 180)
        w = use("sd_w", f"IF(AND({x}>={a0},{x}<=90),IF({x}<={amax},1,((90-{x})/(90-{amax}))^2),0)")
        slope = f'IF({model}="du-selig",IF({m}<>0,2*PI(),0),{m})'
        cl_lin = use("cl_lin", f"{slope}*RADIANS({x}-{a0})")
        cl2d = use("cl2d", f["cl"])
        cd2d = use("cd2d", f["cd"])
        d_cl = use("d_cl", f"{fl}*{w}*({cl_lin}-{cl2d})")
        d_cd = use("d_cd", f"{gd}*{w}*({cd2d}-{cd0})")
        f["cl"] = f"{cl2d}+{d_cl}"
        f["cd"] = f"{cd2d}+{d_cd}"

    def _skew_momentum_formulas(self, f: dict[str, str], ref: dict[str, str]) -> None:
        """Glauert's momentum of a yawed rotor (docs/theory.md eqs 9.13-9.14, as
        corrections.effective_k): f["k"] (the axial k) moves to k_ax; Newton's steps on
        b = 1 - a from b = 1/(1 + k_ax); k = k_eff = 1/b - 1 where the switch is 1."""
        nm = self.nm
        k = ref["k_ax"]
        f["k_ax"] = f["k"]
        t2 = f"TAN(RADIANS({nm('Chi0_deg')}))^2"
        b = f"IF({k}>-0.5,1/(1+{k}),1)"
        for j in range(1, SKEW_MOMENTUM_STEPS + 1):
            sq = f"SQRT({b}^2+{t2})"
            f[f"skb_{j}"] = (f"{b}-((1-{b})*{sq}-{k}*{b}^2)/(-{sq}+(1-{b})*{b}/{sq}"
                             f"-2*{k}*{b})")
            b = ref[f"skb_{j}"]
        f["k"] = (f"IFERROR(IF(AND({nm('Skew_momentum')}=1,{k}>-0.5,{b}>0,{b}<=10),1/{b}-1,{k}),"
                  f"{k})")

    def skew_momentum_values(self, state: ElementState) -> dict[str, np.ndarray]:
        """Cached values of the yawed-momentum columns at ``state``: the axial k from the
        state's loads (sigma' C_N / (4 F sin^2 phi)) and Newton's steps of
        corrections.effective_k, whose result is the state's k (k_eff)."""
        sig, s2 = self.m.problem.solidity, np.sin(state.phi) ** 2
        k = sig * state.cn / (4.0 * state.F * s2)
        t2 = math.tan(self.chi0) ** 2
        out = {"k_ax": k}
        with np.errstate(divide="ignore", invalid="ignore"):
            b = np.where(k > -0.5, 1.0 / (1.0 + k), 1.0)
            for j in range(1, SKEW_MOMENTUM_STEPS + 1):
                sq = np.sqrt(b * b + t2)
                b = b - ((1.0 - b) * sq - k * b * b) / (-sq + (1.0 - b) * b / sq - 2.0 * k * b)
                out[f"skb_{j}"] = b
        return out

    def skewed_state(self, state: ElementState) -> ElementState:
        """The Pitt-Peters state of the uniform ``state`` (docs/theory.md eqs 9.9-9.12):
        a redistributed by skew.pitt_peters_induction and the chain evaluated at
        (a_skew, a') by kernel.element_state, as the engine's skew.correct_solution does."""
        c, p = self.m.case, self.m.problem
        op, rot = c.operating, c.rotor
        sector = np.arange(p.size) // self.n_el
        cos_psi = skew_.cos_downwind_azimuth(sector_azimuths(c.sectors)[sector], op.yaw_deg,
                                             rot.tilt_deg)
        a = skew_.pitt_peters_induction(state.a, p.r / p.tip_radius, cos_psi, self.chi0)
        return element_state(a, state.a_prime, p)

    def pitt_peters_values(self) -> dict[str, np.ndarray]:
        """Cached values of the Pitt-Peters columns (the sheet model's skewed state)."""
        c, m = self.m.case, self.m
        sk = m.skewed
        sector = np.arange(m.problem.size) // self.n_el
        cos_psi = skew_.cos_downwind_azimuth(sector_azimuths(c.sectors)[sector],
                                             c.operating.yaw_deg, c.rotor.tilt_deg)
        alook, rows = _lookup_values(m, sk)
        out = {"cos_psi_d": cos_psi,
               "chi": np.degrees((skew_.WAKE_SKEW_SLOPE * m.state.a + 1.0) * self.chi0),
               "a_skew": sk.a, "phi_s": np.degrees(sk.phi), "alpha_s": sk.alpha_deg,
               "alook_s": alook, "row_s": rows, "cl_s": sk.cl, "cd_s": sk.cd, "cn_s": sk.cn,
               "ct_s": sk.ct, "vrel_s": sk.v_rel}
        return out

    def _pitt_peters_cells(self, i: int, row: int, ref: dict[str, str], af_index: int,
                           values: dict[str, np.ndarray]) -> None:
        """Row i's a_skew (eqs 9.10-9.12) and Table 2's chain at (a_skew, a')."""
        nm = self.nm
        g, t = f"RADIANS({nm('Yaw_deg')})", f"RADIANS({nm('Tilt_deg')})"
        az = f"RADIANS({ref['azimuth']})"
        chi0 = f"RADIANS({nm('Chi0_deg')})"
        put = self._put
        put(row, "cos_psi_d", f"IF({nm('Chi0_deg')}=0,0,(COS({g})*SIN({t})*COS({az})+SIN({g})*"
                              f"SIN({az}))/SIN({chi0}))", values["cos_psi_d"][i], i)
        put(row, "chi", f"DEGREES(({skew_.WAKE_SKEW_SLOPE!r}*{ref['a']}+1)*{chi0})",
            values["chi"][i], i)
        put(row, "a_skew", f'IF({nm("Skew_correction")}="pitt-peters",{ref["a"]}*(1+'
                           f"{skew_.PITT_PETERS_FACTOR!r}*{ref['r']}/{nm('R_tip')}*"
                           f"TAN(RADIANS({ref['chi']})/2)*{ref['cos_psi_d']}),{ref['a']})",
            values["a_skew"][i], i)
        # Table 2's chain again, at a_skew: its own phi ... CIN-PL cells, the stall
        # delay's intermediate values (if any) inline
        inline = ("sd_w", "cl_lin", "cl2d", "cd2d", "d_cl", "d_cd")
        ref_s = {k: v for k, v in ref.items() if k not in inline}
        ref_s["a"] = ref["a_skew"]
        for key, sk in PITT_PETERS_CHAIN.items():
            ref_s[key] = ref[sk]
        fs = self.element_formulas(ref_s, af_index)
        for key, sk in PITT_PETERS_CHAIN.items():
            if key in fs:
                put(row, sk, fs[key], values[sk][i], i)
        put(row, "vrel_s", f"{ref['vx']}*(1-{ref['a_skew']})/SIN(RADIANS({ref['phi_s']}))",
            values["vrel_s"][i], i)

    def stall_values(self, state: ElementState) -> dict[str, np.ndarray]:
        """Cached values of the stall-delay columns, from the engine's own functions
        (hawt/stall_delay.py: element_constants, factors, window, apply) at the sheet's
        state: the 3-D CL and CD they give are the engine's state.cl, state.cd."""
        p, case = self.m.problem, self.m.case
        const = sd.element_constants(case.model.stall_delay, p.airfoils, p.airfoil_index,
                                     p.chord, p.r, p.tip_radius, p.wind_speed, p.omega,
                                     p.twist_deg + p.pitch_deg)
        alpha = state.alpha_deg
        cl2d, cd2d = p.airfoils.coefficients(alpha, p.airfoil_index)
        cl2d, cd2d = np.array(cl2d, float), np.array(cd2d, float)
        cl3, cd3 = sd.apply(cl2d.copy(), cd2d.copy(), alpha, const)
        a = sd.wrap(alpha)
        return {
            "c_r": p.chord / p.r, "sd_fl": const["sd_fl"], "sd_gd": const["sd_gd"],
            "sd_w": sd.window(a, const["sd_alpha0"], const["sd_alpha_max"]),
            "cl2d": cl2d, "cd2d": cd2d,
            "cl_lin": const["sd_slope"] * np.radians(a - const["sd_alpha0"]),
            "d_cl": cl3 - cl2d, "d_cd": cd3 - cd2d,
        } if case.model.stall_delay != "none" else {}

    def inline_a_new(self, i: int) -> str:
        """a_new of element i as one formula of its a cell and inputs (no intermediate cells)."""
        order = ["phi", "alpha", "alook", "row", "cl", "cd", "cn", "a_new"]
        ref = {k: "" for k in order}
        ref.update({key: self.cell(key, i) for key in ("a", "r", "twist", "sigma")})
        for key in order:
            f = self.element_formulas(ref, int(self.m.case.blade.airfoil_index[i % self.n_el]))
            if key in f:
                ref[key] = f"({f[key]})"
        return ref["a_new"]

    # ------------------------------------------------------------------ Table 2
    def write_table2(self) -> None:
        w, m = self.w, self.m
        b = m.case.blade
        st = m.state
        nm = self.nm
        w.text(self.T2_HEAD - 1, 1, "Table 2: Dependent Parameters", HEADER_FONT)
        # the empty rows between Table 1 and Table 2 (row T2_HEAD - 2 may carry a short
        # note, e.g. an assignment's) are thin spacers: page 1 carries Table 2's rows
        for r in range(self.T1_HEAD + 2, self.T2_HEAD - 2):
            w.ws.row_dimensions[r].height = SPACER_ROW_PT
        note = self.notes.append
        if self.iteration == "solver":
            note("The a column holds converged values. After changing an input, re-run Excel's "
                 "Solver (Data > Solver): set the objective cell 'Sum of squared errors' of "
                 "Table 3 to its minimum (0) by changing the a column"
                 + (" and the a' column" if m.refined else "") + ".")
        elif self.iteration == "unrolled":
            if getattr(self, "requested_iteration", "") == "circular":
                note("Circular mode: this refined sheet iterates unrolled instead; its chain "
                     "written as one self-referencing formula would exceed Excel's "
                     "8192-character limit.")
            note(f"The a column is the result of {self.steps} relaxed fixed-point steps on the "
                 f"sheet '{self.iter_title}', in plain formulas: the sheet re-converges by itself "
                 "when an input changes.")
        else:
            note("Each a cell refers to itself, a <- a + w (a_new(a) - a) with a_new written out "
                 "(a circular reference; an empty or error cell restarts from Initial_a); "
                 "iterative calculation is switched on in this workbook (Excel: File > Options > "
                 "Formulas; LibreOffice: Tools > Options > Calc > Calculate), so the sheet "
                 "re-converges when an input changes.")
        note("a_new [5.8]: where phi < 0 (propeller brake) Ning's (2014) branch, a = k/(k - 1) "
             "for k > 1, else 0, as the solver.")
        if self.stall:
            note("Stall delay (docs/theory.md 9.1-9.4): CL and CD are the 2-D polar's plus "
                 "f_L w (CL,lin - CL,2D) and g_D w (CD,2D - CD,0); the polar's m, alpha_0, CD,0 "
                 "and alpha_max are named on the Airfoil sheet (KEY_SD_m, ...).")
        if self.skew_k:
            note("Yawed momentum (9.13-9.14): k_eff replaces k in a_new; it is 1/b - 1 after "
                 f"{SKEW_MOMENTUM_STEPS} Newton steps on eq. 9.13 for b = 1 - a from "
                 "b = 1/(1 + k).")
        if self.pitt:
            note("Pitt-Peters (9.9-9.12): the a column holds the uniform solution; dT and dQ "
                 "come from the chain evaluated again at a_skew, as AeroDyn (its momentum "
                 "balance then no longer holds exactly).")
        for key, col in self.cols.items():
            hc = w.text(self.T2_HEAD, col, self.headers[key], HEADER_FONT)
            hc.alignment = WRAP
        w.title_rows = f"{self.T2_HEAD}:{self.T2_HEAD}"
        w.title_cols = "A:C"  # a, section number, r on every printed page
        alook, rows = _lookup_values(m)
        values = {
            "phi": np.degrees(st.phi), "vrel": st.v_rel, "alpha": st.alpha_deg,
            "cl": st.cl, "cd": st.cd, "cn": st.cn, "ct": st.ct,
            "a_new": st.a_new, "error": st.error, "F_tip": st.F_tip,
            "F_hub": st.F_hub, "F": st.F, "k": st.k, "kp": st.kp,
            "ap_new": st.a_prime_new, "error_p": st.error_prime,
            "alook": alook, "row": rows, "sigma": m.problem.solidity,
            **correction_helper_values(st),
        }
        t_span, q_span = self.loads_per_span()
        values["dT"] = t_span * m.weights
        values["dQ"] = q_span * m.weights
        self.formats = {"dT": st_.load(values["dT"]), "dQ": st_.load(values["dQ"])}
        if self.geometry:
            values.update(self.geometry_values())
        if self.stall:
            values.update(self.stall_values(st))
        if self.skew_k:
            values.update(self.skew_momentum_values(st))
        if self.pitt:
            values.update(self.pitt_peters_values())
        n_el = self.n_el
        for i in range(self.n):
            e = i % n_el  # the element of row i (rows repeat per azimuth sector)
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
                w.formula(row, self.cols["r"],
                          f"{nm('R_hub')}+({ref['SN']}-0.5)*({nm('R_tip')}-{nm('R_hub')})/"
                          f"{nm('N_sections')}", b.r_m[e], fmt=st_.LENGTH)
                w.formula(row, self.cols["c"], nm("Chord_m"), b.chord_m[e])
                w.formula(row, self.cols["twist"], nm("Twist_deg"), b.twist_deg[e])
            elif self.design_first_row is not None:
                # a designed blade: chord and twist follow the Design sheet's formulas
                d_row = self.design_first_row + e
                w.number(row, self.cols["r"], float(b.r_m[e]), is_input=True, fmt=st_.LENGTH)
                src = f"'{DESIGN_SHEET}'!"
                w.formula(row, self.cols["c"], f"{src}{DESIGN_COLUMN['chord']}{d_row}",
                          b.chord_m[e], fmt=st_.LENGTH)
                w.formula(row, self.cols["twist"], f"{src}{DESIGN_COLUMN['twist']}{d_row}",
                          b.twist_deg[e], fmt=st_.ANGLE)
            else:
                w.number(row, self.cols["r"], float(b.r_m[e]), is_input=True, fmt=st_.LENGTH)
                w.number(row, self.cols["c"], float(b.chord_m[e]), is_input=True,
                         fmt=st_.LENGTH)
                w.number(row, self.cols["twist"], float(b.twist_deg[e]), is_input=True,
                         fmt=st_.ANGLE)
            w.text(row, self.cols["airfoil"], b.airfoil_names[e])
            if self.geometry:
                self._geometry_cells(i, row, ref, values)
            self._put(row, "dr", self._width_formula(i), m.weights[i], i)
            self._put(row, "sigma", f"{nm('N_blades')}*{ref['c']}/(2*PI()*{ref['r']})",
                      values["sigma"][i], i)
            if self.pitt:
                self._pitt_peters_cells(i, row, ref, af_index, values)
            formulas = self.element_formulas(ref, af_index)
            formulas["error"] = f"{ref['a']}-{ref['a_new']}"
            v_axial = ref["vx"] if self.geometry else nm("U_inf")
            formulas["vrel"] = f"{v_axial}*(1-{ref['a']})/SIN(RADIANS({ref['phi']}))"
            # the loads: at a_skew with the Pitt-Peters correction (section 9.6)
            vrel, cn, ct = ((ref["vrel_s"], ref["cn_s"], ref["ct_s"]) if self.pitt
                            else (ref["vrel"], ref["cn"], ref["ct"]))
            formulas["dT"] = (f"{nm('N_blades')}*0.5*{nm('Rho_air')}*{vrel}^2*{ref['c']}*"
                              f"{ref['dr']}*{cn}")
            formulas["dQ"] = (f"{nm('N_blades')}*0.5*{nm('Rho_air')}*{vrel}^2*{ref['c']}*"
                              f"{ref['dr']}*{ct}*{ref['r']}")
            if self.geometry:  # projected to the shaft, torque arm z_az (section 7)
                formulas["dT"] += f"*COS(RADIANS({ref['cone_T']}))"
                formulas["dQ"] = formulas["dQ"][: -len(ref["r"])] + ref["z_az"]
            if m.refined:
                formulas["error_p"] = f"{ref['ap']}-{ref['ap_new']}"
            for key, text in formulas.items():
                self._put(row, key, text, values[key][i], i)

    # ------------------------------------------------------------------ geometry (section 7)
    def geometry_values(self) -> dict[str, np.ndarray]:
        """Cached values of the geometry columns, from the solver's own geometry."""
        c, p = self.m.case, self.m.problem
        g = c.station_geometry()
        n_sec, n_el = c.sectors, self.n_el
        zeros = np.zeros(n_el)
        b = c.blade
        return {
            "azimuth": np.repeat(np.degrees(sector_azimuths(n_sec)), n_el),
            "prebend": np.tile(zeros if b.prebend_m is None else b.prebend_m, n_sec),
            "presweep": np.tile(zeros if b.presweep_m is None else b.presweep_m, n_sec),
            "x_az": np.tile(g["x_az"], n_sec), "z_az": np.tile(g["z_az"], n_sec),
            "cone": np.tile(np.degrees(g["cone"]), n_sec),
            "cone_T": np.tile(np.degrees(g["thrust_cone"]), n_sec), "vx": p.vx, "vy": p.vy,
        }

    def _geometry_cells(self, i: int, row: int, ref: dict[str, str],
                        values: dict[str, np.ndarray]) -> None:
        """Row i's azimuth, prebend and presweep (inputs) and x_az, z_az, cone, V_x, V_y
        (formulas, eqs G1-G8)."""
        w, nm, c = self.w, self.nm, self.m.case
        for key in ("azimuth", "prebend", "presweep"):
            w.number(row, self.cols[key], float(values[key][i]), is_input=True,
                     fmt=column_format(key))
        beta = f"RADIANS({nm('Precone_deg')})"
        r, pb = ref["r"], ref["prebend"]
        self._put(row, "x_az", f"-{r}*SIN({beta})+{pb}*COS({beta})", values["x_az"][i], i)
        self._put(row, "z_az", f"{r}*COS({beta})+{pb}*SIN({beta})", values["z_az"][i], i)
        e, first = i % self.n_el, i - i % self.n_el  # element, first row of its sector block

        def seg(j: int) -> str:  # angle of the chord from station j to j + 1 (rad), eq. G4
            x0, x1 = self.cell("x_az", first + j), self.cell("x_az", first + j + 1)
            z0, z1 = self.cell("z_az", first + j), self.cell("z_az", first + j + 1)
            return f"ATAN2({z1}-{z0},-({x1}-{x0}))"  # Excel's ATAN2(x, y) = atan(y / x)

        if self.n_el == 1:
            cone = "0"
        elif e == 0:
            cone = f"DEGREES({seg(0)})"
        elif e == self.n_el - 1:
            cone = f"DEGREES({seg(e - 1)})"
        else:
            cone = f"DEGREES(({seg(e - 1)}+{seg(e)})/2)"
        self._put(row, "cone", cone, values["cone"][i], i)
        # the cone projecting the thrust: the same with the hub and tip points (CCBlade)
        hub_x, hub_z = f"(-{nm('R_hub')}*SIN({beta}))", f"({nm('R_hub')}*COS({beta}))"
        tip_x = f"(-{nm('R_tip')}*SIN({beta})+{nm('Prebend_tip')}*COS({beta}))"
        tip_z = f"({nm('R_tip')}*COS({beta})+{nm('Prebend_tip')}*SIN({beta}))"
        x_e, z_e = ref["x_az"], ref["z_az"]
        left = (f"ATAN2({z_e}-{hub_z},-({x_e}-{hub_x}))" if e == 0 else seg(e - 1))
        right = (f"ATAN2({tip_z}-{z_e},-({tip_x}-{x_e}))" if e == self.n_el - 1 else seg(e))
        self._put(row, "cone_T", f"DEGREES(({left}+{right})/2)", values["cone_T"][i], i)
        sc, cc = f"SIN(RADIANS({ref['cone']}))", f"COS(RADIANS({ref['cone']}))"
        V = nm("U_inf")
        if c.operating.shear_exponent != 0:
            az = f"RADIANS({ref['azimuth']})"
            tilt = f"RADIANS({nm('Tilt_deg')})"
            height = (f"(({ref['presweep']}*SIN({az})+{ref['z_az']}*COS({az}))*COS({tilt})"
                      f"-{ref['x_az']}*SIN({tilt}))")
            V = f"{V}*(1+{height}/{nm('Hub_height')})^{nm('Shear_exp')}"
        omega = nm("Omega")
        if c.azimuth_dependent:
            az = f"RADIANS({ref['azimuth']})"
            st, ct = f"SIN(RADIANS({nm('Tilt_deg')}))", f"COS(RADIANS({nm('Tilt_deg')}))"
            sy, cy = f"SIN(RADIANS({nm('Yaw_deg')}))", f"COS(RADIANS({nm('Yaw_deg')}))"
            vx = (f"({V})*(({cy}*{st}*COS({az})+{sy}*SIN({az}))*{sc}+{cy}*{ct}*{cc})"
                  f"-{omega}*{ref['presweep']}*{sc}")
            vy = f"({V})*({cy}*{st}*SIN({az})-{sy}*COS({az}))+{omega}*{ref['z_az']}"
        else:
            vx = f"({V})*{cc}-{omega}*{ref['presweep']}*{sc}"
            vy = f"{omega}*{ref['z_az']}"
        self._put(row, "vx", vx, values["vx"][i], i)
        self._put(row, "vy", vy, values["vy"][i], i)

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

    def _width_formula(self, i: int) -> str:
        nm = self.nm
        c = self.m.case
        e, first = i % self.n_el, i - i % self.n_el
        n = self.n_el
        r = [self.cell("r", first + j) for j in range(n)]
        hub, tip = nm("R_hub"), nm("R_tip")
        per_sector = f"/{nm('Sectors')}" if self.geometry and c.sectors > 1 else ""
        if self.geometry and (c.blade.prebend_m is not None or c.blade.presweep_m is not None):
            # path length along the curved blade (eq. G9): the hub end at prebend 0
            pb = [self.cell("prebend", first + j) for j in range(n)]
            ps = [self.cell("presweep", first + j) for j in range(n)]

            def seg(j: int) -> str:  # length from station j to j + 1; -1 the hub, n the tip
                r0, p0, q0 = (hub, "0", "0") if j < 0 else (r[j], pb[j], ps[j])
                r1, p1, q1 = ((tip, nm("Prebend_tip"), nm("Presweep_tip")) if j + 1 >= n
                              else (r[j + 1], pb[j + 1], ps[j + 1]))
                return f"SQRT(({r1}-{r0})^2+({p1}-{p0})^2+({q1}-{q0})^2)"

            if c.model.integration == "trapezoid":
                return f"({seg(e - 1)}+{seg(e)})/2{per_sector}"
            left = seg(-1) if e == 0 else f"{seg(e - 1)}/2"
            right = seg(n - 1) if e == n - 1 else f"{seg(e)}/2"
            return f"({left}+{right}){per_sector}"
        if c.model.integration == "trapezoid":
            left = hub if e == 0 else r[e - 1]
            right = tip if e == n - 1 else r[e + 1]
            return f"({right}-{left})/2{per_sector}"
        if c.blade.layout == "uniform":
            return f"({tip}-{hub})/{nm('N_sections')}{per_sector}"
        left = hub if e == 0 else f"({r[e - 1]}+{r[e]})/2"
        right = tip if e == n - 1 else f"({r[e]}+{r[e + 1]})/2"
        return f"({right}-{left}){per_sector}" if per_sector else f"{right}-{left}"

    def _a_cells(self, i: int, row: int) -> None:
        w, st = self.w, self.m.state
        a_ref, ap_ref = self.cell("a", i), (self.cell("ap", i) if self.m.refined else None)
        if self.iteration == "solver":
            w.number(row, self.cols["a"], float(st.a[i]), is_input=True, fmt=st_.INDUCTION)
            if ap_ref:
                w.number(row, self.cols["ap"], float(st.a_prime[i]), is_input=True, fmt=st_.INDUCTION)
        elif self.iteration == "unrolled":
            a_src, ap_src = self.iter_final[i]
            w.formula(row, self.cols["a"], a_src, st.a[i], fmt=st_.INDUCTION)
            if ap_ref:
                w.formula(row, self.cols["ap"], ap_src, st.a_prime[i], fmt=st_.INDUCTION)
        else:
            # One self-referencing cell per element, a <- a + w (a_new(a) - a), with a_new
            # written out in full: LibreOffice iterates a cycle correctly only when it is
            # linear (a cycle with a shortcut, a -> phi -> a_new -> a beside
            # a -> phi -> alpha -> CL -> CN -> a_new, leaves the cells off its first path
            # at their first value).
            relax = self.nm("Relaxation")
            start = self.nm("Initial_a")
            inline = self.inline_a_new(i)
            # guarded: a cell that is empty (0 in a cycle's first pass, as in a file saved
            # without values) or holds an error restarts from Initial_a; an error inside a
            # cycle would otherwise never leave it
            text = circular_guard(a_ref, start, f"{a_ref}+{relax}*({inline}-{a_ref})")
            if len(text) > EXCEL_FORMULA_LIMIT:
                raise InputError(
                    f"the circular formula of section {i + 1} would be {len(text)} characters, "
                    f"over Excel's limit of {EXCEL_FORMULA_LIMIT}; use --iteration unrolled",
                    key="--iteration circular", show_value=False)
            w.formula(row, self.cols["a"], text, st.a[i], fmt=st_.INDUCTION)

    def loads_per_span(self) -> tuple[np.ndarray, np.ndarray]:
        """The solver's thrust and torque per unit span at the sheet's state (eqs 5.10, 5.11)."""
        return loads_per_span(self.m.case, self.m.state if self.m.skewed is None
                              else self.m.skewed)

    # ------------------------------------------------------------------ Table 3
    def write_table3(self) -> dict[str, float]:
        w, m, nm = self.w, self.m, self.nm
        r0 = self.last + 3
        w.text(r0 - 1, 1, "Table 3: Performance Parameters", HEADER_FONT)
        dT = f"{_col(self.cols['dT'])}{self.first}:{_col(self.cols['dT'])}{self.last}"
        dQ = f"{_col(self.cols['dQ'])}{self.first}:{_col(self.cols['dQ'])}{self.last}"
        err = f"{_col(self.cols['error'])}{self.first}:{_col(self.cols['error'])}{self.last}"
        st, op = m.state, m.case.operating
        t_span, q_span = self.loads_per_span()
        T = float(np.sum(t_span * m.weights))
        Q = float(np.sum(q_span * m.weights))
        # the solve behind the sheet has already checked its CP against Betz's limit
        tot = rotor_totals(m.case, op.wind_speed_m_s, op.omega_rad_s, T, Q, converged=False)
        P, cp, ct = tot["power_W"], tot["cp"], tot["ct"]
        sse = float(np.sum(st.error ** 2) + (np.sum(st.error_prime ** 2) if m.refined else 0))
        if m.refined:
            e2 = f"{_col(self.cols['error_p'])}{self.first}:{_col(self.cols['error_p'])}{self.last}"
            sse_f = f"SUMSQ({err})+SUMSQ({e2})"
        else:
            sse_f = f"SUMSQ({err})"
        T_ref, Q_ref, P_ref = f"A{r0 + 1}", f"B{r0 + 1}", f"C{r0 + 1}"
        # the swept radius R cos(precone) of eq. G10 on a refined sheet that is not flat
        R = (f"({nm('R_tip')}*COS(RADIANS({nm('Precone_deg')})))" if self.geometry
             else nm("R_tip"))
        items = [
            ("Sum Thrust T (N) [5.12]", f"SUM({dT})", T, "Thrust_N"),
            ("Sum Torque Q (N m) [5.13]", f"SUM({dQ})", Q, "Torque_Nm"),
            ("Power P = Omega Q (W) [5.14]", f"{nm('Omega')}*{Q_ref}", P, "Power_W"),
            ("CP [5.15]", f"{P_ref}/(0.5*{nm('Rho_air')}*PI()*{R}^2*{nm('U_inf')}^3)",
             cp, "CP_rotor"),
            ("CT [5.16]", f"{T_ref}/(0.5*{nm('Rho_air')}*PI()*{R}^2*{nm('U_inf')}^2)",
             ct, "CT_rotor"),
            ("Sum of squared errors (Solver objective)", sse_f, sse, "SSE"),
        ]
        for j, (label, formula, value, name) in enumerate(items):
            hc = w.text(r0, j + 1, label, HEADER_FONT)
            hc.alignment = WRAP
            if self.blank:
                if name != "SSE":
                    self._leave_blank(name, None, cell=f"{_col(j + 1)}{r0 + 1}")
                    self.blanked[-1] = (self.blanked[-1][0], label, None)
            else:
                fmt = (st_.load(value) if j < 3 else st_.SCIENTIFIC if name == "SSE"
                       else st_.COEFFICIENT)
                w.formula(r0 + 1, j + 1, formula, value, fmt=fmt)
            w.name(self.nm(name), r0 + 1, j + 1)
        # a student's sheet (blank) carries the assignment's own notes above Table 1 instead
        # (a note in the key columns would print on every column page of its rows)
        for j, text in enumerate([] if self.blank else self.notes):
            w.text(r0 + 3 + j, 1, text, NOTE_FONT)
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


def correction_helper_values(state: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Cached values of the high-induction corrections' helper cells (e.g. Glauert's Newton
    steps), computed by the same functions the solver uses."""
    out: dict[str, np.ndarray] = {}
    for model in HIGH_INDUCTION.values():
        if model.helper_values is not None:
            out.update(model.helper_values(state.k, state.F))
    return out


def _lookup_values(m: SheetModel, state: dict[str, np.ndarray] | None = None):
    """Cached values of the lookup helpers: the angle looked up and the MATCH row."""
    st = m.state if state is None else state
    n_el = m.case.blade.sections
    n = st.alpha_deg.size  # elements x azimuth sectors
    alook = np.zeros(n)
    rows = np.zeros(n)
    for i in range(n):
        af = m.problem.airfoils.airfoils[int(m.case.blade.airfoil_index[i % n_el])]
        if isinstance(af, Polar):
            x = float(af.lookup_angle(np.array([st.alpha_deg[i]]))[0])
            alook[i] = x
            idx = int(np.searchsorted(af.alpha_deg, x, side="right"))
            rows[i] = min(max(idx, 1), len(af.alpha_deg) - 1)
    return alook, rows
