"""The Airfoil sheet: the nominal airfoil's constants and formulas (Viterna-Corrigan past
stall) and every tabulated polar the BEM sheets look up (INDEX/MATCH), with charts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from openpyxl import Workbook

from ..model.airfoil import (
    NOMINAL_CD0,
    NOMINAL_CD2,
    NOMINAL_LIFT_SLOPE_PER_RAD,
    NOMINAL_STALL_DEG,
    REFLECTED_LIFT_SCALE,
    NominalAirfoil,
    Polar,
)
from ..model.case import Case
from ..model.lookup import wrap_deg
from . import style
from .cells import HEADER_FONT, NOTE_FONT, TITLE_FONT, WRAP, SheetWriter
from .charts import add_scatter_chart, column_letter, fix_chart

#: the nominal airfoil's values (their labels run on over the columns left of it)
NOMINAL_VALUE_COL = 5
#: the columns of each half of the nominal airfoil's chart table
CHART_TABLE_COLS = 5
#: the nominal airfoil's chart (cm): beside its constants, over the second half's columns
NOMINAL_CHART_CM = (9.5, 7.0)


@dataclass
class TableRef:
    """Where a tabulated polar sits on the Airfoil sheet."""

    key: str  # defined-name prefix, e.g. AF1
    polar: Polar
    count: int
    col: int = 1  # the table's first column (alpha)
    first: int = 8  # its first row


class AirfoilSheet:
    """The Airfoil sheet: nominal constants and every tabulated polar the BEM sheets use."""

    def __init__(self, wb: Workbook, case: Case) -> None:
        self.w = SheetWriter(wb, "Airfoil")
        self.case = case
        self.tables: dict[int, TableRef] = {}
        self.next_col = 1
        self.nominal_written = False
        #: the last row of the nominal airfoil's block (its chart table)
        self.nominal_end = 0
        #: defined-name prefixes of the stall-delay constants written, by id of the airfoil
        self.stall_keys: dict[int, str] = {}
        w = self.w
        w.text(1, 1, "Airfoil data (Swift section 6)", TITLE_FONT)
        w.text(2, 1, "Tabulated polars are looked up by linear interpolation in alpha "
                     "(INDEX/MATCH), the rule bem_sheet's solver uses.", NOTE_FONT)

    def nominal(self) -> None:
        """Nominal airfoil constants (named cells) and the Viterna constants as formulas."""
        if self.nominal_written:
            return
        self.nominal_written = True
        w = self.w
        ar = self.case.aspect_ratio
        nom = NominalAirfoil(post_stall=True, aspect_ratio=ar)
        cd_max, k_l, k_d = nom.viterna()
        r0 = 4
        w.text(r0, 1, "Nominal airfoil", HEADER_FONT)
        rows = [
            ("Lift slope 0.9*2*pi (1/rad): CL = slope*alpha", "Lift_slope", "=0.9*2*PI()",
             NOMINAL_LIFT_SLOPE_PER_RAD, False),
            ("CD0: CD = CD0 + CD2*alpha^2", "CD0_nominal", None, NOMINAL_CD0, True),
            ("CD2 (1/rad^2)", "CD2_nominal", None, NOMINAL_CD2, True),
            ("Stall angle alpha_s (deg)", "Stall_deg", None, NOMINAL_STALL_DEG, True),
            ("CL at stall", "CL_stall", "=Lift_slope*RADIANS(Stall_deg)", nom.cl_stall, False),
            ("CD at stall", "CD_stall", "=CD0_nominal+CD2_nominal*RADIANS(Stall_deg)^2",
             nom.cd_stall, False),
            ("Aspect ratio AR (default: span / mean chord)", "Aspect_ratio", None, ar, True),
            ("CD_max = 1.11 + 0.018 AR (AR <= 50), else 2.01 [E&S 2.106]", "CD_max",
             "=IF(Aspect_ratio<=50,1.11+0.018*Aspect_ratio,2.01)", cd_max, False),
            ("K_L = (CL_s - CD_max sin a_s cos a_s) sin a_s / cos^2 a_s [2.107]", "K_L",
             "=(CL_stall-CD_max*SIN(RADIANS(Stall_deg))*COS(RADIANS(Stall_deg)))"
             "*SIN(RADIANS(Stall_deg))/COS(RADIANS(Stall_deg))^2", k_l, False),
            ("K_D = (CD_s - CD_max sin^2 a_s) / cos a_s [2.108]", "K_D",
             "=(CD_stall-CD_max*SIN(RADIANS(Stall_deg))^2)/COS(RADIANS(Stall_deg))", k_d, False),
            ("Lift scale past 90 deg (reflection about 90 deg)", "Reflected_lift", None,
             REFLECTED_LIFT_SCALE, True),
        ]
        # the labels run on over B..D (the table's columns, empty in these rows) to the
        # values in E: the constants, the folded table below and the chart beside the
        # constants print on one A4 page (portrait, 85 % or more)
        for i, (label, name, formula, value, is_input) in enumerate(rows):
            r = r0 + 1 + i
            w.text(r, 1, label)
            if formula is None:
                w.number(r, NOMINAL_VALUE_COL, value, is_input=is_input)
            else:
                w.formula(r, NOMINAL_VALUE_COL, formula, value, fmt=style.COEFFICIENT)
            w.name(name, r, NOMINAL_VALUE_COL)
        # a chart table: pre-stall and Viterna, -180..180 by 5 deg, folded in two halves
        # side by side (-180..0 in A..E, 5..180 in G..K) so that it fits one page
        t0 = r0 + len(rows) + 3
        alphas = np.arange(-180.0, 180.1, 5.0)
        cl_p, cd_p = NominalAirfoil().coefficients(alphas)
        cl_v, cd_v = nom.coefficients(alphas)
        half = (len(alphas) + 1) // 2
        firsts = (1, 1 + CHART_TABLE_COLS + 1)
        for c0 in firsts:
            for j, head in enumerate(("alpha (deg)", "CL pre stall", "CD pre stall",
                                      "CL Viterna", "CD Viterna")):
                w.text(t0 - 1, c0 + j, head, HEADER_FONT).alignment = WRAP
        # the headers wrap, alpha (a multiple of 5) shows no decimals: narrow enough for a
        # portrait page at 85 %
        w.widths({NOMINAL_VALUE_COL: 9.0})
        w.ws.column_dimensions[column_letter(CHART_TABLE_COLS + 1)].width = 2.0  # the gap
        w.title_rows = f"{t0 - 1}:{t0 - 1}"
        for i, a in enumerate(alphas):
            c0 = firsts[i // half]
            r = t0 + i % half
            w.number(r, c0, float(a), fmt="0")
            x = f"{column_letter(c0)}{r}"
            w.formula(r, c0 + 1, f"Lift_slope*RADIANS({x})", cl_p[i], fmt=style.COEFFICIENT)
            w.formula(r, c0 + 2, f"CD0_nominal+CD2_nominal*RADIANS({x})^2", cd_p[i],
                      fmt=style.COEFFICIENT)
            cl_f, cd_f = nominal_viterna_formulas(x)
            w.formula(r, c0 + 3, cl_f, cl_v[i], fmt=style.COEFFICIENT)
            w.formula(r, c0 + 4, cd_f, cd_v[i], fmt=style.COEFFICIENT)
        last = t0 + half - 1
        tail = t0 + len(alphas) - half - 1
        chart = add_scatter_chart(
            w.ws, "Nominal airfoil: CL and CD", "alpha (deg)", "coefficient",
            1, t0, last, [(4, "CL"), (5, "CD")], column_letter(firsts[1]) + str(r0),
            x_fmt="0", y_fmt="0.0")
        # each series reads both halves: one curve from -180 to 180 deg
        sheet = w.ws.title

        def both(col: int) -> str:
            a, b = column_letter(col), column_letter(col - 1 + firsts[1])
            return f"('{sheet}'!${a}${t0}:${a}${last},'{sheet}'!${b}${t0}:${b}${tail})"

        for s, col in zip(chart.series, (4, 5), strict=True):
            s.xVal.numRef.f = both(1)
            s.yVal.numRef.f = both(col)
        # beside the constants (over G..K, empty there), where the writer put it
        fix_chart(w, chart, column_letter(firsts[1]) + str(r0), NOMINAL_CHART_CM)
        self.next_col = max(self.next_col, firsts[1] + CHART_TABLE_COLS + 1)
        self.nominal_end = last

    def stall_constants(self, airfoil: NominalAirfoil | Polar) -> str:
        """The constants of rotational augmentation (docs/theory.md eqs 9.3, 9.4) of one
        airfoil, written once below its table as the names KEY_SD_m (lift slope, 1/rad),
        KEY_SD_alpha0 (deg), KEY_SD_cd0 and KEY_SD_alpha_max (deg), as
        hawt/stall_delay.linear_lift fits them; returns KEY (AFk, or Nominal)."""
        if id(airfoil) in self.stall_keys:
            return self.stall_keys[id(airfoil)]
        from ..hawt.stall_delay import ALPHA_MAX_RANGE_DEG, LINEAR_RANGE_DEG, linear_lift

        w = self.w
        if isinstance(airfoil, Polar):
            t = self.table(airfoil)
            key, col, r0 = t.key, t.col, t.first + t.count + 1
        else:
            self.nominal()
            key, col, r0 = "Nominal", 1, self.nominal_end + 2
        m, a0, cd0, amax = linear_lift(airfoil)
        lo, hi = LINEAR_RANGE_DEG
        a_lo, a_hi = ALPHA_MAX_RANGE_DEG
        w.text(r0, col, f"{key}: stall-delay constants, fitted by bem_sheet "
                        "(hawt/stall_delay.linear_lift)", HEADER_FONT)
        rows = [(f"m (1/rad): least-squares slope of CL over {lo:g}..{hi:g} deg [9.3]", "m", m,
                 style.COEFFICIENT),
                ("alpha_0 (deg): zero of that line [9.3]", "alpha0", a0, style.ANGLE),
                ("CD,0: CD at alpha_0 [9.2]", "cd0", cd0, style.COEFFICIENT),
                (f"alpha_max (deg): largest CL in {a_lo:g}..{a_hi:g} deg [9.4]", "alpha_max",
                 amax, style.ANGLE)]
        for i, (label, name, value, fmt) in enumerate(rows):
            w.text(r0 + 1 + i, col, label, NOTE_FONT)
            w.number(r0 + 1 + i, col + 2, float(value), fmt=fmt)
            w.name(f"{key}_SD_{name}", r0 + 1 + i, col + 2)
        self.stall_keys[id(airfoil)] = key
        return key

    def table(self, polar: Polar) -> TableRef:
        """Write a tabulated polar (once) and name its columns AFk_alpha, AFk_cl, AFk_cd."""
        if id(polar) in self.tables:
            return self.tables[id(polar)]
        w = self.w
        k = len(self.tables) + 1
        key = f"AF{k}"
        col = max(self.next_col, 2 * CHART_TABLE_COLS + 3 if self.nominal_written else 1)
        r0 = 4
        w.text(r0, col, f"{key}: {polar.name}", HEADER_FONT)
        w.text(r0 + 1, col, polar.source or polar.name, NOTE_FONT)
        if polar.notes:
            w.text(r0 + 2, col, "; ".join(polar.notes), NOTE_FONT)
        w.text(r0 + 3, col, "alpha (deg)", HEADER_FONT)
        w.text(r0 + 3, col + 1, "CL", HEADER_FONT)
        w.text(r0 + 3, col + 2, "CD", HEADER_FONT)
        first = r0 + 4
        if not self.nominal_written:
            w.title_rows = f"{r0 + 3}:{r0 + 3}"
        for i, (a, cl, cd) in enumerate(zip(polar.alpha_deg, polar.cl, polar.cd, strict=True)):
            w.number(first + i, col, float(a), fmt=style.ANGLE)
            w.number(first + i, col + 1, float(cl), fmt=style.COEFFICIENT)
            w.number(first + i, col + 2, float(cd), fmt=style.COEFFICIENT)
        last = first + len(polar.alpha_deg) - 1
        w.name(f"{key}_alpha", first, col, last, col)
        w.name(f"{key}_cl", first, col + 1, last, col + 1)
        w.name(f"{key}_cd", first, col + 2, last, col + 2)
        if len(self.tables) < 8:
            anchor = f"{column_letter(col + 4)}{r0 + 3 + 18 * 0}"
            if k > 1:
                anchor = f"{column_letter(col + 4)}{r0 + 3}"
            add_scatter_chart(w.ws, f"{key} {polar.name}: CL and CD", "alpha (deg)", "coefficient", col,
                              first, last, [(col + 1, "CL"), (col + 2, "CD")], anchor, x_fmt="0",
                              y_fmt="0.0")
        self.next_col = col + 4  # the charts go right of all tables
        ref = TableRef(key, polar, len(polar.alpha_deg), col, first)
        self.tables[id(polar)] = ref
        return ref


def nominal_viterna_formulas(x: str) -> tuple[str, str]:
    """CL, CD of the nominal airfoil with Viterna post-stall, for an angle in cell ``x`` (deg).

    The module convention (model/airfoil.py): wrap to [-180, 180), b = |x| or 180 - |x| past 90,
    Viterna past the stall angle, CL odd, CL scaled by -0.7 past 90 deg.
    """
    w = f"({wrap_deg.formula(x)})"
    m = f"ABS({w})"
    b = f"IF({m}>90,180-{m},{m})"
    rb = f"RADIANS({b})"
    cl_b = (f"IF({b}>Stall_deg,CD_max/2*SIN(2*{rb})+K_L*COS({rb})^2/SIN({rb}),"
            f"Lift_slope*{rb})")
    cd_b = (f"IF({b}>Stall_deg,CD_max*SIN({rb})^2+K_D*COS({rb}),"
            f"CD0_nominal+CD2_nominal*{rb}^2)")
    cl = f"IF({w}<0,-1,1)*IF({m}>90,-Reflected_lift,1)*{cl_b}"
    return cl, cd_b
