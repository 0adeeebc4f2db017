"""The "VAWT DMST" workbook sheet: the double-multiple streamtube model of the equatorial
slice as live formulas (bem_sheet.vawt.dmst, eqs D1-D11).

One row per disc, upwind then downwind, for one height slice at the equator (r = R,
delta = 0, a slice of height dz). The induction factor a of each disc is the solver's
(a yellow input, like Swift's a column); every other column is a formula: the velocity
entering the disc (V_inf upwind, V_e = (1 - 2 a_up) V_inf downwind, D8), V_x, W_t, W_n,
W, alpha (D1-D2), Re (D3), C_L and C_D by linear interpolation in alpha and in log Re on
the "DMST airfoil" sheet (INDEX/MATCH on its table, the engine's rule), C_n and C_t (D4),
the blade's thrust coefficient (D5), the momentum thrust coefficient (D6-D7), their
difference (the residual, ~0 at the solver's a) and the disc's torque (D10); the slice's
Cp is a formula of the torques (D11 for the slice: P over (1/2) rho V^3 2R dz). The sheet
is the static model: Gormont-Berg dynamic stall, where the case asks for it, is in the
solver's curve only (the sheet says so).

An H-rotor as built adds only what it uses: a fixed free stream (Omega = x V / R), a mount
off the quarter chord (D1'), a preset pitch or flow curvature (C4), the struts (ST1-ST10,
on a sheet of their own, "VAWT DMST struts": their inputs, their torque, Cp and Ct, and a
row per Gauss-Legendre element and junction at each azimuth, in the flow of its disc on the
DMST sheet, so that each sheet prints under its own table's header); a tapered blade at its
equatorial chord. Else the sheet is as before.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from openpyxl import Workbook

from ..hawt.element import inplane_force_coefficient, normal_force_coefficient
from ..model.constants import rpm_to_rad_s_formula
from ..model.reynolds_polars import (
    bilinear_interpolation,
    bracket_index,
    clamp_to_table,
    interpolation_weight,
    lookup_angle,
    reynolds_number,
)
from ..vawt.curvature import lookup_shift
from ..vawt.disc import (
    area_power_coefficient,
    blade_thrust_coefficient,
    disc_torque,
    disc_velocity,
    flow_angle,
    normal_velocity,
    relative_speed,
    rotor_torque,
    tangential_velocity,
    wake_velocity,
)
from ..vawt.dmst import DmstRotor, azimuths, dmst
from ..vawt.momentum import streamtube_thrust
from . import style
from .cells import HEADER_FONT, INPUT_FILL, NOTE_FONT, TITLE_FONT, WRAP, SheetWriter
from .charts import column_letter
from .dmst_struts import headers, write_struts_sheet

SHEET = "VAWT DMST"
TABLE_SHEET = "DMST airfoil"
#: The struts' sheet (an H-rotor with struts): their inputs, totals and elements, each
#: element in the flow of its disc on :data:`SHEET`.
STRUT_SHEET = "VAWT DMST struts"
#: The equatorial tip speed ratio the sheet is solved at.
SHEET_TSR = 5.0
#: Number format of each column.
FORMAT = {"j": style.INTEGER, "theta": style.ANGLE, "a": style.INDUCTION, "vin": style.SPEED,
          "vu": style.SPEED, "wt": style.SPEED, "wn": style.SPEED, "w": style.SPEED,
          "alpha": style.ANGLE, "re": style.REYNOLDS, "aw": style.ANGLE, "k": style.INTEGER,
          "u": style.RATIO, "lnre": style.LOG, "i": style.INTEGER, "t": style.RATIO,
          "cl": style.COEFFICIENT, "cd": style.COEFFICIENT, "cn": style.COEFFICIENT,
          "c_tangential": style.COEFFICIENT, "ctb": style.COEFFICIENT, "ctm": style.COEFFICIENT,
          "res": style.SCIENTIFIC}

COLUMNS = [
    ("side", "Side"), ("j", "Tube j"), ("theta", "Azimuth theta (deg)"),
    ("a", "Induction a (solver; input)"), ("vin", "V entering the disc (m/s) [D8]"),
    ("vu", "V at the disc (1-a) V_in (m/s)"), ("wt", "W_t (m/s) [D1]"), ("wn", "W_n (m/s) [D1]"),
    ("w", "W (m/s) [D2]"), ("alpha", "alpha (deg) [D2]"), ("re", "Re = W c / nu [D3]"),
    ("aw", "alpha wrapped (deg)"), ("k", "alpha row (MATCH)"), ("u", "alpha weight"),
    ("lnre", "ln Re, clamped to the blocks"), ("i", "Re block (MATCH)"), ("t", "log Re weight"),
    ("cl", "C_L"), ("cd", "C_D"), ("cn", "C_n [D4]"), ("c_tangential", "C_t [D4]"),
    ("ctb", "C_T blade [D5]"), ("ctm", "C_T momentum [D6, D7]"),
    ("res", "Residual C_T blade - C_T momentum"), ("q", "Torque of the disc (N m) [D10]"),
]


def equator_rotor(rotor: DmstRotor) -> DmstRotor:
    """The equatorial slice of ``rotor`` as a rotor of its own: r = R, delta = 0, height
    dz = 1 m, one slice, no dynamic stall (the sheet's static model); a tapered blade at its
    equatorial chord, the blades on (a ``blades_removed`` case is the solver's only), no
    blockage (the sheet is the open flow)."""
    kw: dict[str, Any] = {"shape": "straight", "slices": 1,
                          "height_ratio": 0.5 / rotor.radius_m, "dynamic_stall": "none"}
    if rotor.tapered:
        kw.update(chord_m=float(rotor.chord_at(0.0)), chords_m=(), chord_z_over_half_height=())
    if rotor.blades_removed:
        kw["blades_removed"] = False
    if rotor.blockage_ratio:
        kw["blockage_ratio"] = 0.0
    return rotor.with_values(**kw)


def write_polar_table(wb: Workbook, rotor: DmstRotor) -> SheetWriter:
    """The airfoil's Reynolds blocks as two tables, C_L and below it C_D: alpha down, one
    column per block, ln Re and Re on top (repeated on every printed page); defined names
    DMST_alpha, DMST_lnRe, DMST_CL, DMST_CD."""
    p = rotor.polars
    w = SheetWriter(wb, TABLE_SHEET)
    w.text(1, 1, f"{p.name}: C_L and C_D against alpha, one column per Reynolds block "
                 f"({p.source})", TITLE_FONT)
    n_re, n_a = p.reynolds.size, p.alpha_deg.size
    w.text(2, 1, "ln Re")
    w.text(3, 1, "Re")
    for b in range(n_re):
        w.formula(2, 2 + b, f"LN({column_letter(2 + b)}3)", float(np.log(p.reynolds[b])), fmt=style.LOG)
        w.number(3, 2 + b, float(p.reynolds[b]), is_input=True, fmt=style.REYNOLDS)
    # C_L at rows first.., C_D below it (the same Reynolds columns)
    w.text(4, 1, "alpha (deg)", HEADER_FONT)
    w.spans.add(w.text(4, 2, "C_L at each Re block", HEADER_FONT).coordinate)
    first = 5
    d_head = first + n_a + 1
    w.text(d_head - 1, 1, "Re", HEADER_FONT)
    w.text(d_head, 1, "alpha (deg)", HEADER_FONT)
    w.spans.add(w.text(d_head, 2, "C_D at each Re block", HEADER_FONT).coordinate)
    d_first = d_head + 1
    for b in range(n_re):
        w.number(d_head - 1, 2 + b, float(p.reynolds[b]), fmt=style.REYNOLDS)
    for k in range(n_a):
        w.number(first + k, 1, float(p.alpha_deg[k]), is_input=True, fmt=style.ANGLE)
        w.number(d_first + k, 1, float(p.alpha_deg[k]), fmt=style.ANGLE)
        for b in range(n_re):
            w.number(first + k, 2 + b, float(p.cl[b, k]), is_input=True, fmt=style.COEFFICIENT)
            w.number(d_first + k, 2 + b, float(p.cd[b, k]), is_input=True,
                     fmt=style.COEFFICIENT)
    last = first + n_a - 1
    w.name("DMST_alpha", first, 1, last, 1)
    w.name("DMST_lnRe", 2, 2, 2, 1 + n_re)
    w.name("DMST_CL", first, 2, last, 1 + n_re)
    w.name("DMST_CD", d_first, 2, d_first + n_a - 1, 1 + n_re)
    w.title_rows = "2:3"
    return w


def sheet_tsr(rotor: DmstRotor) -> float:
    """The sheet's tip speed ratio: :data:`SHEET_TSR` for a rotor at a fixed speed; at a
    fixed free stream (a tow tank), the solver's best converged x of 1 to 6 by 0.5."""
    if rotor.wind_speed_m_s is None:
        return SHEET_TSR
    cv = dmst(equator_rotor(rotor), np.arange(1.0, 6.01, 0.5)).curve
    ok = cv[cv.converged]
    return float(ok.x[ok.cp.idxmax()]) if len(ok) else SHEET_TSR


def write_dmst_sheet(wb: Workbook, rotor: DmstRotor, tsr: float | None = None
                     ) -> list[SheetWriter]:
    """Add the VAWT DMST sheet and its airfoil table (:func:`write_polar_table`) for ``rotor``.

    Parameters
    ----------
    wb
        The workbook the two sheets are added to.
    rotor
        The DMST case; the sheet solves its equatorial slice (:func:`equator_rotor`).
    tsr
        The equatorial tip speed ratio x = Omega R / V_inf (-); default :func:`sheet_tsr`.

    Returns
    -------
    list of SheetWriter
        The airfoil table's writer and the sheet's, holding their cached values.
    """
    tsr = sheet_tsr(rotor) if tsr is None else tsr
    eq = equator_rotor(rotor)
    res = dmst(eq, [tsr])
    N = rotor.streamtubes // 2
    table = write_polar_table(wb, rotor)
    w = SheetWriter(wb, SHEET)
    _write_inputs(w, rotor, eq, tsr, N)
    head = 9
    cols = headers(w, head, COLUMNS)
    w.title_rows = f"{head}:{head}"
    first = head + 1
    last = _write_discs(w, eq, tsr, res.tubes, cols, first)
    end = _write_totals(w, rotor, eq, tsr, res, cols, first, last)
    w.table_end = last
    w.title_cols = "A:C"  # side, tube and azimuth on every printed page
    w.ws.freeze_panes = w.ws.cell(row=first, column=4)
    if not eq.struts:
        return [table, w]
    w.text(end + 1, 1, f"The struts: sheet '{STRUT_SHEET}' (their elements in these discs' "
                       "flow; their torque, Cp and Ct).", NOTE_FONT)
    s = SheetWriter(wb, STRUT_SHEET)
    write_struts_sheet(s, w, eq, tsr, (_omega(eq, tsr), _wind(eq, tsr)), res, cols, first,
                       float(rotor.swept_area_m2))
    return [table, w, s]


def _omega(eq: DmstRotor, tsr: float) -> float:
    """The rotor speed (rad/s) of the sheet's point."""
    return float(eq.omega_at(tsr))


def _wind(eq: DmstRotor, tsr: float) -> float:
    """The free stream V_inf (m/s) of the sheet's point."""
    fixed = eq.wind_speed_m_s
    return _omega(eq, tsr) * eq.radius_m / tsr if fixed is None else float(fixed)


def _offset(eq: DmstRotor) -> float | None:
    """The quarter chord's distance ahead of the mount circle (m; D1'), or None at the
    quarter-chord mount."""
    return None if eq.mount_fraction == 0.25 else (eq.mount_fraction - 0.25) * eq.chord_m


def _shift(eq: DmstRotor) -> float | None:
    """The polar lookup's shift (rad; preset pitch and flow curvature, C4), or None."""
    if eq.preset_pitch_deg == 0.0 and eq.flow_curvature != "migliore":
        return None
    sh = -math.radians(eq.preset_pitch_deg)
    if eq.flow_curvature == "migliore":
        sh += float(lookup_shift(eq.chord_m / eq.radius_m, eq.mount_fraction))
    return sh


def _input_items(eq: DmstRotor, tsr: float, N: int, area: float
                 ) -> list[tuple[str, str, Any, str | None]]:
    """The inputs and derived constants of rows 5-6: (label, defined name, value, formula);
    ``area``: the whole rotor's swept area (m^2), the struts' reference."""
    fixed = eq.wind_speed_m_s is not None
    omega, V = _omega(eq, tsr), _wind(eq, tsr)
    speed = (("Free stream V_inf (m/s)", "DMST_V", V, None) if fixed else
             ("Rotor speed (rpm)", "DMST_rpm", eq.rotor_speed_rpm, None))
    items = [
        ("Blades B", "DMST_B", eq.blades, None),
        ("Equatorial radius R (m)", "DMST_R", eq.radius_m, None),
        ("Chord c (m)", "DMST_c", eq.chord_m, None),
        speed,
        ("Equatorial tip speed ratio x", "DMST_x", float(tsr), None),
        ("Fluid density (kg/m^3)" if fixed else "Air density (kg/m^3)", "DMST_rho",
         eq.air_density_kg_m3, None),
        ("Kinematic viscosity (m^2/s)", "DMST_nu", eq.kinematic_viscosity_m2_s, None),
        ("Streamtubes across the rotor N", "DMST_N", N, None),
        ("Slice height dz (m)", "DMST_dz", 1.0, None),
        ("High-thrust relation: glauert | buhl | none", "DMST_high", eq.high_induction, None),
    ]
    if fixed:
        items.append(("Omega = x V_inf / R (rad/s)", "DMST_omega", omega,
                      "DMST_x*DMST_V/DMST_R"))
    else:
        items += [("Omega (rad/s)", "DMST_omega", omega,
                   rpm_to_rad_s_formula("DMST_rpm")),
                  ("V_inf = Omega R / x (m/s)", "DMST_V", V, "DMST_omega*DMST_R/DMST_x")]
    items.append(("dtheta = pi / N (rad)", "DMST_dtheta", math.pi / N, "PI()/DMST_N"))
    off = _offset(eq)
    if off is not None:
        items += [("Mount point behind the leading edge x_p (of c)", "DMST_mount",
                   eq.mount_fraction, None),
                  ("Quarter chord ahead of the mount (x_p - 1/4) c (m) [D1']", "DMST_off", off,
                   "(DMST_mount-0.25)*DMST_c")]
    sh = _shift(eq)
    if sh is not None:
        mount = "DMST_mount" if off is not None else repr(eq.mount_fraction)  # 0.25: no cell
        curvature = lookup_shift.formula("DMST_c/DMST_R", mount)  # C4, = c / (2R)
        items += [("Preset pitch (deg, positive nose-out)", "DMST_pitch", eq.preset_pitch_deg,
                   None),
                  ("Flow curvature: none | migliore", "DMST_fc", eq.flow_curvature, None),
                  ("Lookup shift (rad) [C4]", "DMST_shift", sh,
                   f'-RADIANS(DMST_pitch)+IF(DMST_fc="migliore",{curvature},0)')]
    if eq.struts:
        items.append(("Rotor swept area A (m^2)", "DMST_A", area, None))
        if eq.thickness_ratio is not None:
            items.append(("Blade thickness ratio t/c", "DMST_tb", eq.thickness_ratio, None))
    return items


def _write_inputs(w: SheetWriter, rotor: DmstRotor, eq: DmstRotor, tsr: float, N: int) -> None:
    """The title, the notes and the inputs (each a defined name DMST_*) in rows 1-6."""
    w.text(1, 1, f"Double-multiple streamtube model, equatorial slice: {rotor.title or 'VAWT'}",
           TITLE_FONT)
    w.text(2, 1, "Paraschivoiu (2002) ch. 4, Strickland (1975); eqs D1-D11, docs/theory.md section 8. "
                 "Yellow cells are inputs; the a column holds the solver's roots (the residual "
                 "column shows ~0); after changing an input, drive the residuals to 0 again with "
                 "Excel's Solver by changing the a column.", NOTE_FONT)
    ds_note = ("Static model (no dynamic stall)." if rotor.dynamic_stall == "none" else
               f"Static model: the case's dynamic stall ({rotor.dynamic_stall}) is in the "
               "solver's curve only, not on this sheet.")
    w.text(3, 1, ds_note + f" High-thrust relation past a = 0.4: {rotor.high_induction}."
           + _scope_note(rotor), NOTE_FONT)
    r0 = 5
    items = _input_items(eq, tsr, N, float(rotor.swept_area_m2))
    for j, (label, name, value, formula) in enumerate(items):
        col = j + 1
        w.text(r0, col, label, HEADER_FONT).alignment = WRAP
        if formula:
            w.formula(r0 + 1, col, formula, value, fmt=style.significant(value, 5))
        elif isinstance(value, str):
            c = w.text(r0 + 1, col, value)
            c.fill = INPUT_FILL
        else:
            w.number(r0 + 1, col, value, is_input=True)
        w.name(name, r0 + 1, col)


def _scope_note(rotor: DmstRotor) -> str:
    """What of an H-rotor as built the sheet leaves to the solver ("" for none)."""
    parts = [text for cond, text in (
        (rotor.tapered, "the tapered blade is taken at its equatorial chord"),
        (rotor.blades_removed, "blades_removed is the solver's only: the sheet shows the rotor "
                               "with its blades"),
        (rotor.blockage_ratio, f"the blockage correction (B = {rotor.blockage_ratio:g}) is "
                               "the solver's only: the sheet is the open flow"),
        (rotor.struts, "the struts see this slice's discs (the solver: the slice at the "
                       "strut's height, the same for a constant-chord H-rotor)")) if cond]
    return (" " + "; ".join(parts).capitalize() + ".") if parts else ""


def _write_discs(w: SheetWriter, eq: DmstRotor, tsr: float, tubes: Any,
                 cols: dict[str, int], first: int) -> int:
    """One row per disc from row ``first``, upwind then downwind: the solver's a (an input)
    and every other column a formula with the engine's value cached. Returns the last row."""
    p = eq.polars
    N = eq.streamtubes // 2
    rows_up: dict[int, int] = {}

    def ref(key: str, row: int) -> str:
        return f"{column_letter(cols[key])}{row}"

    q_fmt = style.load(tubes.torque_Nm)
    order = [("upwind", j) for j in range(N)] + [("downwind", j) for j in range(N)]
    frame = {"omega": _omega(eq, tsr), "offset": _offset(eq), "shift": _shift(eq),
             "full_circle": eq.polars.full_circle}
    flow = _disc_flow(eq, tubes, _wind(eq, tsr), frame)
    for n, (side, j) in enumerate(order):
        row = first + n
        w.text(row, cols["side"], side)
        w.number(row, cols["j"], j + 1)
        if side == "upwind":
            rows_up[j] = row
            theta_f = f"-90+({ref('j', row)}-0.5)*180/DMST_N"
            vin_f = "DMST_V"
        else:
            theta_f = f"90+(DMST_N-{ref('j', row)}+0.5)*180/DMST_N"
            vin_f = wake_velocity.formula(ref("a", rows_up[j]), "DMST_V")
        values = _disc_values(eq, tubes.iloc[n], {k: float(v[n]) for k, v in flow.items()})
        formulas = _disc_formulas(ref, row, theta_f, vin_f, p.alpha_deg.size, p.reynolds.size,
                                  frame)
        w.number(row, cols["a"], values["a"], is_input=True, fmt=FORMAT["a"])
        for key, text in formulas.items():
            w.formula(row, cols[key], text, values[key], fmt=FORMAT.get(key, q_fmt))
    return first + len(order) - 1


def _disc_flow(eq: DmstRotor, tubes: Any, V: float, frame: dict[str, Any]
               ) -> dict[str, np.ndarray]:
    """The flow columns of the discs (upwind then downwind, the engine's order of ``tubes``)
    by the engine's functions on its arrays, D1-D2, D5-D8: the velocity entering the disc
    (``V`` the free stream, m/s), at it, W_t, W_n, the flow angle (deg), the blade's and the
    momentum thrust coefficients and their difference."""
    N = eq.streamtubes // 2
    _, theta_up, theta_dn = azimuths(eq.streamtubes)
    a = tubes.a.to_numpy(dtype=float)
    sin = np.concatenate([np.sin(theta_up), np.sin(theta_dn)])
    cos = np.concatenate([np.cos(theta_up), np.cos(theta_dn)])
    vin = np.concatenate([np.full(N, V), wake_velocity(a[:N], V)])
    vu = disc_velocity(a, vin)
    omega = frame["omega"]
    wt = tangential_velocity(omega, eq.radius_m, vu, sin)
    wn = normal_velocity(vu, cos, omega=omega, offset=frame["offset"])
    ctb = blade_thrust_coefficient(eq.blades, eq.chord_m, eq.radius_m,
                                   tubes.W_m_s.to_numpy(dtype=float), vin,
                                   tubes.cn.to_numpy(dtype=float),
                                   tubes.c_tangential.to_numpy(dtype=float), sin, cos)
    ctm = streamtube_thrust(a, eq.high_induction)
    # the sheet's alpha column is the flow angle; the engine's alpha_deg the lookup angle
    return {"vin": vin, "vu": vu, "wt": wt, "wn": wn, "alpha": np.degrees(flow_angle(wt, wn)),
            "ctb": ctb, "ctm": ctm, "res": ctb - ctm}


def _disc_values(eq: DmstRotor, t: Any, flow: dict[str, float]) -> dict[str, float]:
    """The cached value of every column of one disc: the engine's tube ``t``, its ``flow``
    (:func:`_disc_flow`) and the lookup helpers the sheet shows besides."""
    a, W, alpha_deg, re = float(t.a), float(t.W_m_s), float(t.alpha_deg), float(t.Re)
    # the engine's lookup (ReynoldsPolars.coefficients): 0-based rows, the sheet's MATCH 1-based
    look = eq.polars.lookup_weights(np.array([alpha_deg]), np.array([re]))
    return {**flow, "theta": float(t.theta_deg), "a": a, "w": W, "re": re,
            "aw": float(look.alpha_deg[0]), "k": int(look.j[0]) + 1, "u": float(look.u[0]),
            "lnre": float(look.log_reynolds[0]), "i": int(look.i[0]) + 1, "t": float(look.t[0]),
            "cl": float(t.cl), "cd": float(t.cd),
            "cn": float(t.cn), "c_tangential": float(t.c_tangential), "q": float(t.torque_Nm)}


def _disc_formulas(ref: Any, row: int, theta_f: str, vin_f: str, n_a: int,
                   n_re: int, frame: dict[str, Any]) -> dict[str, str]:
    """The formula of every computed column of the disc in ``row`` (``theta_f`` and ``vin_f``
    differ upwind and downwind); ``n_a``, ``n_re``: the airfoil table's angles and blocks;
    ``frame``: a mount offset and a lookup shift add their terms (None: the plain rotor's)."""
    th = f"RADIANS({ref('theta', row)})"
    k, uu, i, tw = (ref(c, row) for c in ("k", "u", "i", "t"))

    def look(tab: str) -> str:  # C_L or C_D at the row's weights (bilinear_interpolation)
        return bilinear_interpolation.formula(
            f"INDEX({tab},{k},{i})", f"INDEX({tab},{k}+1,{i})", f"INDEX({tab},{k},{i}+1)",
            f"INDEX({tab},{k}+1,{i}+1)", uu, tw)

    def alpha_at(j: str) -> str:
        return f"INDEX(DMST_alpha,{j})"

    def ln_re_at(j: str) -> str:  # DMST_lnRe is a row: Gnumeric's INDEX needs the 1 (row)
        return f"INDEX(DMST_lnRe,1,{j})"

    off = "DMST_off" if frame["offset"] is not None else None
    lookup = (f"{ref('alpha', row)}+DEGREES(DMST_shift)" if frame["shift"] is not None
              else ref("alpha", row))
    sin_a, cos_a = (f"{fn}(RADIANS({ref('alpha', row)}))" for fn in ("SIN", "COS"))
    formulas = {
        "theta": theta_f,
        "vin": vin_f,
        "vu": disc_velocity.formula(ref("a", row), ref("vin", row)),
        "wt": tangential_velocity.formula("DMST_omega", "DMST_R", ref("vu", row), f"SIN({th})"),
        "wn": normal_velocity.formula(ref("vu", row), f"COS({th})", omega="DMST_omega",
                                      offset=off),
        "w": relative_speed.formula(ref("wt", row), ref("wn", row)),
        "alpha": f"DEGREES({flow_angle.formula(ref('wt', row), ref('wn', row))})",
        "re": reynolds_number.formula(ref("w", row), "DMST_c", "DMST_nu"),
        # the engine's lookup (ReynoldsPolars.lookup_weights), step by step: the angle wrapped
        # on a full-circle table, else clipped to the table's angles; ln Re clipped to the
        # blocks; each one's bracket (MATCH, 1-based) and weight
        "aw": lookup_angle.formula(lookup, alpha_at("1"), alpha_at(str(n_a)),
                                   frame.get("full_circle", True)),
        "k": bracket_index.formula(ref("aw", row), "DMST_alpha", n_a),
        "u": interpolation_weight.formula(ref("aw", row), alpha_at(k), alpha_at(f"{k}+1")),
        "lnre": clamp_to_table.formula(f"LN({ref('re', row)})", ln_re_at("1"),
                                       ln_re_at(str(n_re))),
        "i": bracket_index.formula(ref("lnre", row), "DMST_lnRe", n_re),
        "t": interpolation_weight.formula(ref("lnre", row), ln_re_at(i), ln_re_at(f"{i}+1")),
        "cl": look("DMST_CL"),
        "cd": look("DMST_CD"),
        "cn": normal_force_coefficient.formula(ref("cl", row), ref("cd", row), sin_a, cos_a),
        "c_tangential": inplane_force_coefficient.formula(ref("cl", row), ref("cd", row), sin_a, cos_a),
        "ctb": blade_thrust_coefficient.formula(
            "DMST_B", "DMST_c", "DMST_R", ref("w", row), ref("vin", row), ref("cn", row),
            ref("c_tangential", row), f"SIN({th})", f"COS({th})"),
        "ctm": streamtube_thrust.formula(ref("a", row), "DMST_high"),
        "res": f"{ref('ctb', row)}-{ref('ctm', row)}",
        "q": disc_torque.formula("DMST_B", "DMST_dtheta", "DMST_rho", ref("w", row), "DMST_c",
                                 "DMST_dz", ref("c_tangential", row), "DMST_R", ref("cn", row), off),
    }
    return formulas


def _write_totals(w: SheetWriter, rotor: DmstRotor, eq: DmstRotor, tsr: float, res: Any,
                  cols: dict[str, int], first: int, last: int) -> int:
    """The slice's torque, power, Cp and sum of squared residuals below the discs, and the
    whole rotor's Cp by the solver (a number). Returns the last row written."""
    tubes = res.tubes
    r1 = last + 2
    q = f"{column_letter(cols['q'])}{first}:{column_letter(cols['q'])}{last}"
    rs = f"{column_letter(cols['res'])}{first}:{column_letter(cols['res'])}{last}"
    Q = float(rotor_torque(*(tubes[tubes.side == side].torque_Nm.to_numpy(dtype=float)
                             .reshape(1, 1, -1) for side in ("upwind", "downwind")))[0])
    omega, V = _omega(eq, tsr), _wind(eq, tsr)
    P = omega * Q
    totals = [
        ("Slice torque Q (N m) [D10]", f"SUM({q})", Q, "DMST_Q"),
        ("Slice power P = Omega Q (W)", "DMST_omega*DMST_Q", P, "DMST_P"),
        ("Slice Cp = P / (0.5 rho V^3 2R dz) [D11]",
         area_power_coefficient.formula("DMST_P", "DMST_rho", "DMST_V", "(2*DMST_R*DMST_dz)"),
         float(area_power_coefficient(P, eq.air_density_kg_m3, V, 2.0 * eq.radius_m * 1.0)),
         "DMST_Cp_slice"),
        ("Sum of squared residuals", f"SUMSQ({rs})", float(np.sum(_residuals(w, cols, first,
                                                                              last) ** 2)),
         "DMST_SSE"),
    ]
    for j, (label, formula, value, name) in enumerate(totals):
        w.text(r1, j + 1, label, HEADER_FONT).alignment = WRAP
        fmt = (style.SCIENTIFIC if name == "DMST_SSE" else style.COEFFICIENT
               if name == "DMST_Cp_slice" else style.load(value))
        w.formula(r1 + 1, j + 1, formula, value, fmt=fmt)
        w.name(name, r1 + 1, j + 1)
    whole = dmst(rotor, [tsr]).curve.iloc[0]
    struts = f", of which the struts {float(whole.strut_cp):.6f}" if rotor.struts else ""
    w.text(r1 + 3, 1, f"The whole rotor by the solver ({rotor.slices} slices x "
                      f"{rotor.streamtubes} discs): Cp {float(whole.cp):.6f}{struts} "
                      f"at x = {tsr:g} (a number, not a formula).", NOTE_FONT)
    return r1 + 3


def _residuals(w: SheetWriter, cols: dict[str, int], first: int, last: int) -> np.ndarray:
    """The cached residual values just written (for the SSE cell's cached value)."""
    col = cols["res"]
    return np.array([w.cached[w.ref(first + k, col)] for k in range(last - first + 1)],
                    dtype=float)
