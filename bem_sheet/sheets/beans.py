"""The "Beans VAWT" workbook sheet: Beans' closed-form Darrieus model as live formulas.

Inputs are named cells (``VAWT_m``, ``VAWT_chord_ratio``, ``VAWT_phi_m_deg``,
``VAWT_h_r``, ``VAWT_SL``, ``VAWT_CD``); every derived quantity (gamma, r_m/r, A/r^2,
C_i, J_i, S_i, I_3, T_i, K_i, beta, delta, x_m, Cp_max, x_0) is a formula, and the Cp-x
table's Cp is a formula of its x. Changing m between 2 and 3 switches the constants
between Beans' eq. (54) and eq. (55).
"""

from __future__ import annotations

from openpyxl import Workbook

from ..inputs.vawt_case import load_vawt_case
from ..vawt.beans import DarrieusRotor
from . import style
from .cells import HEADER_FONT, NOTE_FONT, TITLE_FONT, SheetWriter
from .charts import add_scatter_chart

SHEET = "Beans VAWT"
DEFAULT_VAWT_CASE = "beans_base"


def write_vawt_sheet(wb: Workbook, rotor: DarrieusRotor | None = None) -> SheetWriter:
    """Add the Beans VAWT sheet for ``rotor`` (default: Beans' base case) to ``wb``."""
    r = load_vawt_case(DEFAULT_VAWT_CASE) if rotor is None else rotor
    w = SheetWriter(wb, SHEET)
    w.text(1, 1, f"Beans (1987) closed-form Darrieus model: {r.title or 'VAWT'}", TITLE_FONT)
    w.text(2, 1, "J. Wind Eng. Ind. Aerodyn. 25, 131-150. Yellow cells are inputs; all else is "
                 "formulas. Valid from x_m (max Cp) to the cut-in x_0; below x_m the real airfoil "
                 "stalls.", NOTE_FONT)
    w.text(3, 1, f"Airfoil constants: {r.airfoil.source}", NOTE_FONT)
    row = [5]

    def put(label: str, name: str, value, formula: str | None = None, is_input: bool = False):
        rr = row[0]
        w.text(rr, 1, label)
        if formula is None:
            w.number(rr, 2, value, is_input=is_input)
        else:
            w.formula(rr, 2, formula, value,
                      fmt=style.significant(value) if isinstance(value, float) else None)
        w.name(name, rr, 2)
        row[0] += 1
        return name

    w.text(4, 1, "Inputs", HEADER_FONT)
    put("Blades m (1-6)", "VAWT_m", r.blades, is_input=True)
    put("Chord ratio c/r", "VAWT_chord_ratio", r.chord_ratio, is_input=True)
    put("Maximum blade angle phi_m (deg)", "VAWT_phi_m_deg", r.phi_m_deg, is_input=True)
    put("Semi-height ratio h/r", "VAWT_h_r", r.height_ratio, is_input=True)
    put("Lift slope SL (1/rad)", "VAWT_SL", r.airfoil.lift_slope_per_rad, is_input=True)
    put("Profile drag CD", "VAWT_CD", r.airfoil.drag_coefficient, is_input=True)
    row[0] += 1
    w.text(row[0], 1, "Geometry and blade parameters", HEADER_FONT)
    row[0] += 1
    put("phi_m (rad)", "VAWT_phi_m", r.phi_m, "RADIANS(VAWT_phi_m_deg)")
    put("gamma = r_c/r [eq. 4]", "VAWT_gamma", r.gamma,
        "IF(VAWT_phi_m_deg=90,1,(VAWT_h_r*SIN(VAWT_phi_m)-COS(VAWT_phi_m))/(1-COS(VAWT_phi_m)))")
    put("r_m/r [eq. 2]", "VAWT_rm_r", r.rm_r, "1-VAWT_gamma*(1-COS(VAWT_phi_m))")
    put("b_s/r [eq. 5]", "VAWT_bs_r", r.bs_r, "VAWT_rm_r/SIN(VAWT_phi_m)")
    put("A/r^2 [eq. 6]", "VAWT_area_r2", r.area_r2,
        "2*(VAWT_gamma^2*VAWT_phi_m+VAWT_gamma*(1-VAWT_gamma)*SIN(VAWT_phi_m)+VAWT_h_r*VAWT_rm_r)")
    put("C_alpha = SL + CD", "VAWT_C_alpha", r.c_alpha, "VAWT_SL+VAWT_CD")
    put("delta = CD / C_alpha", "VAWT_delta", r.delta, "VAWT_CD/VAWT_C_alpha")
    put("beta = m C_alpha (c/r) / 8 [eq. 28]", "VAWT_beta", r.beta,
        "VAWT_m*VAWT_C_alpha*VAWT_chord_ratio/8")
    row[0] += 1
    w.text(row[0], 1, "Integrals [eqs 36, 37, 44, 45]", HEADER_FONT)
    row[0] += 1
    C, J, S, T = r.C, r.J, r.S, r.T
    put("C_0", "VAWT_C_0", C[0], "VAWT_phi_m")
    put("C_1", "VAWT_C_1", C[1], "SIN(VAWT_phi_m)")
    for i in range(2, 6):
        put(f"C_{i}", f"VAWT_C_{i}", C[i],
            f"COS(VAWT_phi_m)^{i - 1}*SIN(VAWT_phi_m)/{i}+{i - 1}/{i}*VAWT_C_{i - 2}")
    for i in range(5):
        put(f"J_{i} = (1-gamma) C_{i} + gamma C_{i + 1}", f"VAWT_J_{i}", J[i],
            f"(1-VAWT_gamma)*VAWT_C_{i}+VAWT_gamma*VAWT_C_{i + 1}")
    for i in range(5):
        put(f"S_{i} = (r_m/r)^2 cos^{i} phi_m / (2 sin phi_m)", f"VAWT_S_{i}", S[i],
            f"VAWT_rm_r^2*COS(VAWT_phi_m)^{i}/(2*SIN(VAWT_phi_m))")
    put("I_3", "VAWT_I_3", r.I3,
        "(1-VAWT_gamma)^2*VAWT_J_0+2*VAWT_gamma*(1-VAWT_gamma)*VAWT_J_1+VAWT_gamma^2*VAWT_J_2")
    for i in range(5):
        put(f"T_{i} = gamma J_{i} + S_{i}", f"VAWT_T_{i}", T[i], f"VAWT_gamma*VAWT_J_{i}+VAWT_S_{i}")
    row[0] += 1
    w.text(row[0], 1, "Constants of eq. 53: eq. 54 for m = 1, 2; eq. 55 for m >= 3", HEADER_FONT)
    row[0] += 1
    K = r.K
    put("K_0", "VAWT_K_0", K[0], "((1-VAWT_delta)*VAWT_T_2-VAWT_delta*VAWT_T_0)/2")
    put("K_1", "VAWT_K_1", K[1], "IF(VAWT_m<=2,(3*(1-VAWT_delta)*VAWT_T_3-VAWT_delta*VAWT_T_1)/4,"
        "((1-VAWT_delta)*VAWT_T_3-VAWT_delta*VAWT_T_1)/2)")
    put("K_2", "VAWT_K_2", K[2], "IF(VAWT_m<=2,(5*(1-VAWT_delta)*VAWT_T_4-VAWT_delta*VAWT_T_2)/16,"
        "((1-VAWT_delta)*VAWT_T_4-VAWT_delta*VAWT_T_2)/8)")
    put("K_3", "VAWT_K_3", K[3], "VAWT_gamma*VAWT_I_3+VAWT_S_0/2*VAWT_rm_r^2")
    c3 = K[2] * r.beta ** 2 - K[3] * r.delta
    put("c_3 = K_2 beta^2 - K_3 delta", "VAWT_c3", c3, "VAWT_K_2*VAWT_beta^2-VAWT_K_3*VAWT_delta")
    row[0] += 1
    w.text(row[0], 1, "Performance", HEADER_FONT)
    row[0] += 1
    mp, x0 = r.max_point(), r.cut_in()
    put("x_m = 2 K_0 / (2 K_1 beta + sqrt(4 K_1^2 beta^2 - 12 c_3 K_0))", "VAWT_x_m",
        mp[0] if mp else "none",
        'IF(4*VAWT_K_1^2*VAWT_beta^2-12*VAWT_c3*VAWT_K_0<0,"none",2*VAWT_K_0/(2*VAWT_K_1*VAWT_beta'
        '+SQRT(4*VAWT_K_1^2*VAWT_beta^2-12*VAWT_c3*VAWT_K_0)))')
    put("Cp_max [eq. 53 at x_m]", "VAWT_Cp_max", mp[1] if mp else "none",
        'IF(ISNUMBER(VAWT_x_m),16*VAWT_beta*VAWT_x_m/VAWT_area_r2*(VAWT_K_0-VAWT_K_1*VAWT_beta'
        '*VAWT_x_m+VAWT_K_2*(VAWT_beta*VAWT_x_m)^2-VAWT_K_3*VAWT_delta*VAWT_x_m^2),"none")')
    put("x_0 (cut-in) = 2 K_0 / (K_1 beta + sqrt(K_1^2 beta^2 - 4 c_3 K_0))", "VAWT_x_0",
        x0 if x0 is not None else "none",
        'IF(VAWT_K_1^2*VAWT_beta^2-4*VAWT_c3*VAWT_K_0<0,"none",2*VAWT_K_0/(VAWT_K_1*VAWT_beta'
        '+SQRT(VAWT_K_1^2*VAWT_beta^2-4*VAWT_c3*VAWT_K_0)))')
    put("x where a reaches 1 (a = beta x cos phi cos^2 theta, or / 2 for m >= 3)", "VAWT_x_a1",
        r.x_limit(), "IF(VAWT_m<=2,1,2)/VAWT_beta")

    # Cp-x table
    x = r.default_x(0.1)
    df = r.curve(x)
    t0 = 5
    col = 5
    for j, h in enumerate(["x = omega r / V", "Cp [eq. 53]", "valid (x_m <= x <= x_0, or the "
                           "x of a = 1 without a cut-in)",
                           "largest a"]):
        w.text(t0 - 1, col + j, h, HEADER_FONT).alignment = style.WRAP
    for i, xi in enumerate(x):
        rr = t0 + i
        xc = f"{_letter(col)}{rr}"
        w.number(rr, col, float(xi), fmt="0.00")
        w.formula(rr, col + 1, f"16*VAWT_beta*{xc}/VAWT_area_r2*(VAWT_K_0-VAWT_K_1*VAWT_beta*{xc}"
                  f"+VAWT_K_2*(VAWT_beta*{xc})^2-VAWT_K_3*VAWT_delta*{xc}^2)", df.cp[i],
                  fmt=style.COEFFICIENT)
        w.formula(rr, col + 2, f"IF(ISNUMBER(VAWT_x_m),AND({xc}>=VAWT_x_m,{xc}<=IF("
                  f"ISNUMBER(VAWT_x_0),VAWT_x_0,VAWT_x_a1)),FALSE)", bool(df.valid[i]))
        w.formula(rr, col + 3, f"IF(VAWT_m<=2,1,0.5)*VAWT_beta*{xc}", df.a_max[i], fmt=style.INDUCTION)
    last = t0 + len(x) - 1
    add_scatter_chart(w.ws, "Beans model: average power coefficient against tip speed ratio",
                      "tip speed ratio x (-)", "Cp (-)", col, t0, last, [(col + 1, "Cp, eq. 53")], "J4",
                      x_fmt="0", y_fmt="0.00")
    w.widths({1: 62})
    return w


def _letter(c: int) -> str:
    from openpyxl.utils import get_column_letter

    return get_column_letter(c)


__all__ = ["SHEET", "write_vawt_sheet"]
