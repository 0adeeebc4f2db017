"""The "VAWT DMST struts" sheet: the struts of the DMST sheet's equatorial slice as live
formulas (ST1-ST10, docs/theory.md section 8.3; bem_sheet.vawt.struts): their inputs, their
torque, power, Cp and Ct, and a row per Gauss-Legendre element and blade junction at each
azimuth, each in the flow (1 - a) V_in of its disc on the "VAWT DMST" sheet (a reference to
that sheet's cells). On a sheet of its own so that the disc table and the strut elements
each print under their own repeated header."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..model.reynolds_polars import reynolds_number
from ..vawt.disc import (
    area_power_coefficient,
    area_thrust_coefficient,
    normal_velocity,
    relative_speed,
    tangential_velocity,
)
from ..vawt.dmst import DmstRotor, azimuths
from ..vawt.struts import (
    cross_flow_drag,
    cross_flow_streamwise_force,
    cross_flow_torque,
    cylinder_cd,
    flow_path_ratio,
    foil_strut_drag,
    has_junction,
    hoerner_blend_weight,
    hoerner_blended_cd,
    hoerner_laminar_cd,
    hoerner_turbulent_cd,
    junction_cd,
    junction_drag_force,
    path_reynolds_number,
    path_thickness_ratio,
    strut_azimuth_load,
    strut_mean_load,
    strut_streamwise_force,
    strut_torque,
)
from . import style
from .cells import HEADER_FONT, INPUT_FILL, NOTE_FONT, TITLE_FONT, WRAP, SheetWriter
from .charts import column_letter

#: The columns of the strut elements' table (ST1-ST10).
STRUT_COLUMNS = [
    ("side", "Side"), ("j", "Tube j"), ("e", "Element"), ("strut", "Strut"),
    ("theta", "Azimuth theta (deg)"), ("v", "V at the strut: the disc's (1-a) V_in (m/s)"),
    ("r", "r (m)"), ("dr", "dr (m): Gauss-Legendre weight"), ("wt", "W_t (m/s) [ST1]"),
    ("ws", "W_s (m/s) [ST1]"), ("w", "W (m/s) [ST2]"), ("re", "Re = W c_s / nu"),
    ("p", "Flow path p/c"), ("rep", "Re_p = Re p/c"), ("tp", "t_p = (t/c) / (p/c)"),
    ("cdl", "C_d laminar [ST4]"), ("cdt", "C_d turbulent [ST5]"), ("f", "Blend F [ST6]"),
    ("cd", "C_d [ST6, ST7, ST8]"), ("d", "Drag D (N) [ST3]"), ("q", "Torque (N m) [ST9]"),
    ("fx", "Streamwise force (N) [ST10]")]
STRUT_FORMAT = {**dict.fromkeys(("strut", "j"), style.INTEGER), "theta": style.ANGLE,
                **dict.fromkeys(("v", "wt", "ws", "w"), style.SPEED), "r": style.LENGTH,
                "dr": style.LENGTH, **dict.fromkeys(("re", "rep"), style.REYNOLDS),
                **dict.fromkeys(("p", "tp", "f"), style.RATIO),
                **dict.fromkeys(("cdl", "cdt", "cd"), style.COEFFICIENT)}
#: The columns of the struts' inputs (one row per strut): key, label.
STRUT_INPUTS = [
    ("k", "Strut"), ("per", "Struts per blade"), ("n", "Struts in all = B x per blade"),
    ("section", "Section: foil | cylinder"), ("c", "Chord or diameter c_s (m)"),
    ("tc", "Thickness t/c"), ("ri", "Inner radius r_i (m)"), ("L", "Length R - r_i (m)"),
    ("rec", "Re_crit [ST6]"), ("cdf", "Fixed C_d"), ("cdj", "Junction C_dj [ST8]"),
    ("z", "Height z/h"), ("Q", "Torque of these struts (N m)"),
    ("F", "Streamwise force of these struts (N)"),
]


def write_struts_sheet(w: SheetWriter, discs: SheetWriter, eq: DmstRotor, tsr: float,
                       speeds: tuple[float, float], res: Any, cols: dict[str, int], first: int,
                       area: float) -> None:
    """The struts' sheet ``w``: their inputs and totals, torque, power, Cp and Ct (ST1-ST10)
    of the rotor's swept ``area`` (m^2), then one row per element and junction at each
    azimuth, each in the flow of its disc on ``discs`` (``cols``: its columns, ``first``:
    its first disc row), at the equatorial tip speed ratio ``tsr`` with ``speeds`` (Omega
    in rad/s, V_inf in m/s)."""
    w.text(1, 1, f"Struts of the equatorial slice's discs on '{discs.title}' at x = {tsr:g}",
           TITLE_FONT)
    w.text(2, 1, "ST1-ST10, docs/theory.md section 8.3; CACTUS's UpdateStrutLoads: elements at "
                 "the Gauss-Legendre nodes of each strut, each in the disc's flow (1 - a) V_in "
                 "at its azimuth; the blade junction on c_s^2. Yellow cells are inputs.",
           NOTE_FONT)
    head = 4
    icol = headers(w, head, STRUT_INPUTS)
    tot_row = head + len(eq.struts) + 2
    row = tot_row + 3
    scol = headers(w, row, STRUT_COLUMNS)
    w.title_rows = f"{row}:{row}"
    w.title_cols = "A:C"  # side, tube and element on every printed page
    w.ws.freeze_panes = w.ws.cell(row=row + 1, column=6)
    row, totals, table = row + 1, [], res.strut_elements
    for k, strut in enumerate(eq.struts, start=1):
        names = _strut_inputs(w, eq, strut, k, head + k, icol)
        sub = table[table.strut == k]
        rows = _strut_rows(w, discs, eq, speeds[0], strut, k, names, sub, cols, first, row,
                           scol)
        q_v, f_v = _strut_means(eq, strut, sub)
        for key, col, v in (("Q", "q", q_v), ("F", "fx", f_v)):
            cl = column_letter(scol[col])
            w.formula(head + k, icol[key], f"{names['n']}*SUM({cl}{row}:{cl}{rows})/(2*DMST_N)",
                      v, fmt=style.load(v))
        totals.append((w.ref(head + k, icol["Q"]), w.ref(head + k, icol["F"]), q_v, f_v))
        row = rows + 1
    w.table_end = row - 1
    _strut_totals(w, eq, speeds, totals, tot_row, area)


def _strut_means(eq: DmstRotor, strut: Any, sub: Any) -> tuple[float, float]:
    """The torque and streamwise force of all the struts like ``strut`` (``sub``: the engine's
    rows of one), as the engine sums them (strut_azimuth_load, strut_mean_load): the cached
    values of the cells that SUM the strut's rows."""
    n_t = 2 * (eq.streamtubes // 2)
    els, junction = sub[sub.element != "junction"], sub[sub.element == "junction"]
    loads = []
    for key in ("torque_Nm", "fx_N"):
        per = els[key].to_numpy(dtype=float).reshape(1, n_t, -1)
        jn = junction[key].to_numpy(dtype=float).reshape(1, n_t) if len(junction) else None
        loads.append(float(strut_mean_load(eq.blades * strut.per_blade,
                                           strut_azimuth_load(per, jn))[0]))
    return loads[0], loads[1]


def headers(w: SheetWriter, row: int, columns: list[tuple[str, str]]) -> dict[str, int]:
    """Write a table's header in ``row``; returns its key -> column number."""
    for i, (_, label) in enumerate(columns):
        w.text(row, i + 1, label, HEADER_FONT).alignment = WRAP
    return {key: i + 1 for i, (key, _) in enumerate(columns)}


def _strut_inputs(w: SheetWriter, eq: DmstRotor, strut: Any, k: int, row: int,
                  icol: dict[str, int]) -> dict[str, str]:
    """One strut's inputs in ``row``, each a defined name DMST_S<k>_*; returns the names."""
    pre = f"DMST_S{k}_"
    names: dict[str, str] = {}

    def put(key: str, value: Any, formula: str | None = None) -> None:
        col = icol[key]
        if formula is not None:
            w.formula(row, col, formula, value, fmt=style.significant(value, 5))
        elif isinstance(value, str):
            w.text(row, col, value).fill = INPUT_FILL
        else:
            w.number(row, col, value, is_input=True)
        names[key] = w.name(pre + key, row, col)

    w.number(row, icol["k"], k)
    put("per", strut.per_blade)
    put("n", eq.blades * strut.per_blade, f"DMST_B*{pre}per")
    put("section", strut.section)
    put("c", strut.width_m)
    foil, fixed = strut.section == "foil", strut.drag_coefficient is not None
    if foil:
        put("tc", float(strut.thickness_ratio))
    put("ri", strut.inner_radius_m)
    put("L", eq.radius_m - strut.inner_radius_m, f"DMST_R-{pre}ri")
    if fixed:
        put("cdf", float(strut.drag_coefficient))
    elif foil:
        put("rec", strut.re_crit)
    if has_junction(eq, strut):
        put("cdj", junction_cd(float(strut.thickness_ratio), float(eq.thickness_ratio)),
            junction_cd.formula(f"{pre}tc", "DMST_tb"))
    w.number(row, icol["z"], strut.z_over_half_height)
    return names


def _strut_rows(w: SheetWriter, discs: SheetWriter, eq: DmstRotor, omega: float, strut: Any,
                k: int, names: dict[str, str], sub: Any, cols: dict[str, int], first: int,
                row: int, scol: dict[str, int]) -> int:
    """The element and junction rows of strut ``k`` from ``row`` (``sub``: the engine's rows
    of the strut; ``discs``: the sheet of the discs whose azimuth and flow they take);
    returns the last row."""
    N, n_e = eq.streamtubes // 2, eq.strut_elements
    nodes, weights = np.polynomial.legendre.leggauss(n_e)
    els, junction = sub[sub.element != "junction"], sub[sub.element == "junction"]
    _, theta_up, theta_dn = azimuths(eq.streamtubes)
    theta = np.concatenate([theta_up, theta_dn])  # the engine's, strut_totals
    sin, cos = np.sin(theta), np.cos(theta)
    for i in range(2 * N):
        side, j = ("upwind", i + 1) if i < N else ("downwind", i - N + 1)
        theta_ref = discs.qualified(first + i, cols["theta"])
        v_ref = discs.qualified(first + i, cols["vu"])
        for e in range(n_e):
            cells = _element_cells(eq, strut, names, els.iloc[i * n_e + e], float(nodes[e]),
                                   float(weights[e]), scol, row, theta_ref, v_ref)
            _put_strut_row(w, row, scol, (k, side, j, str(e + 1)), cells)
            row += 1
        if has_junction(eq, strut):
            cells = _junction_cells(eq, strut, names, junction.iloc[i], omega,
                                    (float(sin[i]), float(cos[i])), scol, row, theta_ref, v_ref)
            _put_strut_row(w, row, scol, (k, side, j, "junction"), cells)
            row += 1
    return row - 1


def _put_strut_row(w: SheetWriter, row: int, scol: dict[str, int], labels: tuple[Any, ...],
                   cells: tuple[dict[str, float], dict[str, str]]) -> None:
    """One strut row: its labels (strut, side, tube, element) and formulas."""
    for key, value in zip(("strut", "side", "j", "e"), labels, strict=True):
        (w.text if isinstance(value, str) else w.number)(row, scol[key], value)
    vals, forms = cells
    for key, text in forms.items():
        w.formula(row, scol[key], text, vals[key],
                  fmt=STRUT_FORMAT.get(key) or style.significant(vals[key], 6))


def _element_cells(eq: DmstRotor, strut: Any, names: dict[str, str], t: Any, node: float,
                   weight: float, scol: dict[str, int], row: int, theta_ref: str, v_ref: str
                   ) -> tuple[dict[str, float], dict[str, str]]:
    """One element's cached values (the engine's row ``t`` and the intermediates) and
    formulas: ST1-ST7, ST9, ST10."""
    def c(key: str) -> str:
        return f"{column_letter(scol[key])}{row}"

    th = f"RADIANS({c('theta')})"
    ri, cs = names["ri"], names["c"]
    forms = {"theta": theta_ref, "v": v_ref,
             "r": f"{ri}+(DMST_R-{ri})*(1+{node!r})/2",
             "dr": f"(DMST_R-{ri})/2*{weight!r}",
             "wt": tangential_velocity.formula("DMST_omega", c("r"), c("v"), f"SIN({th})"),
             "ws": normal_velocity.formula(c("v"), f"COS({th})"),
             "w": relative_speed.formula(c("wt"), c("ws"))}
    W, Wt = float(t.W_m_s), float(t.Wt_m_s)
    vals = {"theta": float(t.theta_deg), "v": float(t.V_m_s), "r": float(t.r_m),
            "dr": float(t.dr_m), "wt": Wt, "ws": float(t.Ws_m_s), "w": W, "re": float(t.Re),
            "cd": float(t.cd), "q": float(t.torque_Nm), "fx": float(t.fx_N)}
    rho, width = eq.air_density_kg_m3, strut.width_m
    fixed = names.get("cdf")
    if strut.section == "foil":
        forms.update({
            "re": reynolds_number.formula(c("w"), cs, "DMST_nu"),  # ST4
            "p": flow_path_ratio.formula(c("w"), c("wt"), f"{names['L']}/{cs}"),
        })
        vals["p"] = float(t.path_ratio)
        if fixed is None:
            rep = float(path_reynolds_number(vals["re"], vals["p"]))
            tp = float(path_thickness_ratio(float(strut.thickness_ratio), vals["p"]))
            cdl, cdt = (float(fn(rep, tp)) for fn in (hoerner_laminar_cd, hoerner_turbulent_cd))
            f = float(hoerner_blend_weight(rep, strut.re_crit))
            vals.update(rep=rep, tp=tp, cdl=cdl, cdt=cdt, f=f)
            forms.update({
                "rep": path_reynolds_number.formula(c("re"), c("p")),
                "tp": path_thickness_ratio.formula(names["tc"], c("p")),
                "cdl": hoerner_laminar_cd.formula(c("rep"), c("tp")),
                "cdt": hoerner_turbulent_cd.formula(c("rep"), c("tp")),
                "f": hoerner_blend_weight.formula(c("rep"), names["rec"]),
                "cd": hoerner_blended_cd.formula(c("cdl"), c("cdt"), c("f"))})
        else:
            forms["cd"] = fixed
        vals["d"] = float(foil_strut_drag(rho, vals["cd"], width, W, vals["dr"]))  # ST3
        forms.update({
            "d": foil_strut_drag.formula("DMST_rho", c("cd"), cs, c("w"), c("dr")),
            "q": strut_torque.formula(c("r"), c("d"), c("wt"), c("w")),
            "fx": strut_streamwise_force.formula(c("d"), c("v"), "DMST_omega", c("r"),
                                                 f"SIN({th})", c("w"))})
    else:
        forms.update({"re": reynolds_number.formula(f"ABS({c('wt')})", cs, "DMST_nu"),
                      "cd": fixed or cylinder_cd.formula(c("re")),
                      "d": cross_flow_drag.formula("DMST_rho", c("cd"), cs, c("wt"), c("dr")),
                      "q": cross_flow_torque.formula(c("r"), c("d")),
                      "fx": cross_flow_streamwise_force.formula(c("d"), f"SIN({th})")})
        vals["d"] = float(cross_flow_drag(rho, vals["cd"], width, Wt, vals["dr"]))  # ST7
    return vals, forms


def _junction_cells(eq: DmstRotor, strut: Any, names: dict[str, str], t: Any, omega: float,
                    sin_cos: tuple[float, float], scol: dict[str, int], row: int,
                    theta_ref: str, v_ref: str) -> tuple[dict[str, float], dict[str, str]]:
    """The blade-strut junction's cached values and formulas at one azimuth (ST8-ST10;
    ``sin_cos``: the engine's sine and cosine of the azimuth)."""
    def c(key: str) -> str:
        return f"{column_letter(scol[key])}{row}"

    th = f"RADIANS({c('theta')})"
    v, W, cd = float(t.V_m_s), float(t.W_m_s), float(t.cd)
    vals = {"theta": float(t.theta_deg), "v": v, "r": eq.radius_m, "w": W, "cd": cd,
            "wt": float(tangential_velocity(omega, eq.radius_m, v, sin_cos[0])),
            "ws": float(normal_velocity(v, sin_cos[1])), "q": float(t.torque_Nm),
            "fx": float(t.fx_N),
            "d": float(junction_drag_force(eq.air_density_kg_m3, cd, strut.width_m, W))}
    cs = names["c"]
    forms = {"theta": theta_ref, "v": v_ref, "r": "DMST_R",
             "wt": tangential_velocity.formula("DMST_omega", "DMST_R", c("v"), f"SIN({th})"),
             "ws": normal_velocity.formula(c("v"), f"COS({th})"),
             "w": relative_speed.formula(c("wt"), c("ws")), "cd": names["cdj"],
             "d": junction_drag_force.formula("DMST_rho", c("cd"), cs, c("w")),
             "q": strut_torque.formula("DMST_R", c("d"), c("wt"), c("w")),
             "fx": strut_streamwise_force.formula(c("d"), c("v"), "DMST_omega", "DMST_R",
                                                  f"SIN({th})", c("w"))}
    return vals, forms


def _strut_totals(w: SheetWriter, eq: DmstRotor, speeds: tuple[float, float],
                  totals: list[tuple[str, str, float, float]], row: int, A: float) -> None:
    """The struts' torque, power, Cp and Ct (of the whole rotor's swept area A) in ``row``."""
    (omega, V), rho = speeds, eq.air_density_kg_m3
    Q, F = sum(t[2] for t in totals), sum(t[3] for t in totals)
    q_f, f_f = "+".join(t[0] for t in totals), "+".join(t[1] for t in totals)
    items = [("Struts' torque Q_s (N m) [ST9]", q_f, Q, "DMST_Qs"),
        ("Struts' power Omega Q_s (W)", "DMST_omega*DMST_Qs", omega * Q, "DMST_Ps"),
        ("Struts' Cp = Omega Q_s / (0.5 rho V^3 A) [ST11]",
         area_power_coefficient.formula("DMST_Ps", "DMST_rho", "DMST_V", "DMST_A"),
         float(area_power_coefficient(omega * Q, rho, V, A)), "DMST_Cp_struts"),
        ("Struts' streamwise force F_s (N) [ST10]", f_f, F, "DMST_Fs"),
        ("Struts' Ct = F_s / (0.5 rho V^2 A) [ST11]",
         area_thrust_coefficient.formula("DMST_Fs", "DMST_rho", "DMST_V", "DMST_A"),
         float(area_thrust_coefficient(F, rho, V, A)), "DMST_Ct_struts")]
    for j, (label, formula, value, name) in enumerate(items):
        w.text(row, j + 1, label, HEADER_FONT).alignment = WRAP
        w.formula(row + 1, j + 1, formula, value, fmt=style.COEFFICIENT if name.startswith(
            ("DMST_Cp", "DMST_Ct")) else style.load(value))
        w.name(name, row + 1, j + 1)
