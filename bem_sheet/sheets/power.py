"""The Power curve sheet: the controller's schedule and live annual-energy formulas.

The schedule (one row per wind speed: region, rotor speed, pitch, power, Cp, Ct, thrust)
comes from :func:`bem_sheet.hawt.control.power_curve` as numbers; the energy is live:
the mean wind speed and the Weibull shape are input cells (defined names ``PC_Mean_wind``,
``PC_Weibull_k``), and the Weibull CDF column, the IEC 61400-12-1 bin sum, the AEP and the
capacity factor are formulas, so changing the mean wind recomputes them in any
spreadsheet (docs/theory.md section 6). The formulas are those of the engine's functions
(:data:`bem_sheet.hawt.energy.ENERGY_EQUATIONS`), and their cached values the engine's
result (:func:`bem_sheet.hawt.energy.aep`).
"""

from __future__ import annotations

from openpyxl import Workbook

from ..hawt.control import power_curve
from ..hawt.energy import (
    HOURS_PER_YEAR,
    aep,
    bin_energy_Wh,
    bin_wind_speeds,
    first_bin_wind_speed,
    weibull_cdf,
    weibull_scale,
)
from ..model.case import Case
from . import style
from .cells import BLANK_FILL, HEADER_FONT, NOTE_FONT, TITLE_FONT, WRAP, SheetWriter
from .charts import add_scatter_chart, column_letter

SHEET = "Power curve"
#: The mean wind speed and Weibull shape the sheet starts with (inputs a user changes).
DEFAULT_MEAN_WIND_M_S = 7.5
DEFAULT_WEIBULL_K = 2.0
FIRST_ROW = 14

#: Table columns: key, header, number format.
COLUMNS = [
    ("V", "Wind speed V (m/s)", "0.00"),
    ("region", "Region (1, 4 parked; 1.5, 2.5 speed limit; 2 optimal TSR; 3 pitch to rated)",
     "0.0"),
    ("rpm", "Rotor speed (rpm)", style.ROTOR_SPEED),
    ("pitch", "Pitch (deg)", style.ANGLE),
    ("P", "Aerodynamic power (W)", "load"),
    ("Pel", "Electrical power P_i (W)", "load"),
    ("cp", "Cp", style.COEFFICIENT),
    ("ct", "Ct", style.COEFFICIENT),
    ("T", "Thrust (N)", "load"),
    ("F", "Weibull F(V_i) = 1 - exp(-(V/A)^k)", style.RATIO),
    ("E", "Bin energy (MWh): N_h [F(V_i) - F(V_i-1)] (P_i-1 + P_i)/2", "#,##0.00"),
    ("note", "Note (why a point is flagged; motoring: P < 0, P_i = P / eta)", "@"),
]
#: the load columns' format follows their largest value (style.load)
LOAD_SOURCE = {"P": "power_W", "Pel": "electrical_power_W", "T": "thrust_N"}


def write_power_sheet(wb: Workbook, case: Case, *, blank: bool = False,
                      mean_wind_m_s: float | None = None,
                      weibull_k: float | None = None) -> tuple[SheetWriter, list]:
    """Add the Power curve sheet: the controller's schedule and live IEC AEP formulas.

    Parameters
    ----------
    wb
        The workbook.
    case
        A case with a ``[control]`` table.
    blank
        A student's copy: the graded cells are left empty.
    mean_wind_m_s
        The annual mean wind speed (m/s) of the AEP cells (default: the case's ``[site]``,
        else DEFAULT_MEAN_WIND_M_S).
    weibull_k
        The Weibull shape (-) (default: the case's ``[site]``, else DEFAULT_WEIBULL_K).

    Returns
    -------
    writer : SheetWriter
        The sheet's writer, holding its cached values.
    blanked : list
        The graded cells left empty, [(cell, quantity, None)] (none unless ``blank``).
    """
    site = case.site
    if mean_wind_m_s is None:
        mean_wind_m_s = (site.mean_wind_m_s if site and site.mean_wind_m_s is not None
                         else DEFAULT_MEAN_WIND_M_S)
    if weibull_k is None:
        weibull_k = site.weibull_k if site else DEFAULT_WEIBULL_K
    curve = power_curve(case)
    energy = aep(curve, mean_wind_m_s=mean_wind_m_s, weibull_k=weibull_k)
    ctrl = case.control
    w = SheetWriter(wb, SHEET)
    blanked: list[tuple[str, str, int | None]] = []
    w.text(1, 1, f"Power curve and annual energy: {case.title or 'HAWT'}", TITLE_FONT)
    w.text(2, 1, "The schedule is bem_sheet's solver under the case's [control] (numbers); the "
                 "energy columns are live formulas of the yellow inputs (IEC 61400-12-1 bin "
                 "method, availability 100 %, V_0 = V_1 - 0.5 m/s with P_0 = 0).", NOTE_FONT)
    rated_V = curve.attrs["rated_wind_speed_m_s"]
    w.text(3, 1, f"Rated wind speed {rated_V:.4f} m/s (found by the solver), optimal TSR "
                 f"{curve.attrs['optimal_tsr']:.4g}; precone, tilt and shear are not modelled."
           if rated_V is not None else "Rated power is not reached below cut-out.", NOTE_FONT)
    # inputs and results (column A labels, column B values)
    A = energy.weibull_a_m_s
    items = [
        ("Annual mean wind speed V_ave (m/s)", "PC_Mean_wind", mean_wind_m_s, None, True),
        ("Weibull shape k (2 = Rayleigh)", "PC_Weibull_k", weibull_k, None, True),
        ("Weibull scale A = V_ave / Gamma(1 + 1/k) (m/s)", "PC_Weibull_A", A,
         weibull_scale.formula("PC_Mean_wind", "PC_Weibull_k"), False),
        ("Rated (electrical) power (W)", "PC_Rated_power", ctrl.rated_power_W, None, False),
        ("Hours per year N_h", "PC_Hours", HOURS_PER_YEAR, None, False),
    ]
    for i, (label, name, value, formula, is_input) in enumerate(items):
        r = 5 + i
        w.text(r, 1, label, HEADER_FONT)
        if formula:
            w.formula(r, 2, formula, value, fmt=style.SPEED)
        else:
            w.number(r, 2, value, is_input=is_input)
        w.name(name, r, 2)
    cols = {key: j + 1 for j, (key, _, _) in enumerate(COLUMNS)}
    head = FIRST_ROW - 1
    for key, label, _ in COLUMNS:
        c = w.text(head, cols[key], label, HEADER_FONT)
        c.alignment = WRAP
    w.title_rows = f"{head}:{head}"
    fmt = {key: (style.load(curve[LOAD_SOURCE[key]]) if f == "load" else f)
           for key, _, f in COLUMNS}
    # row V_0 = V_1 - 0.5 m/s, P_0 = 0 (IEC 61400-12-1)
    r0 = FIRST_ROW
    v = lambda key, r: f"{column_letter(cols[key])}{r}"  # noqa: E731
    V = bin_wind_speeds(curve.wind_speed_m_s.to_numpy())
    F = weibull_cdf(V, weibull_k=weibull_k, weibull_a_m_s=A)
    w.formula(r0, cols["V"], first_bin_wind_speed.formula(v("V", r0 + 1)), float(V[0]),
              fmt="0.00")
    w.text(r0, cols["region"], "V_0: P_0 = 0")
    w.number(r0, cols["Pel"], 0.0, fmt=fmt["Pel"])
    rows = len(curve)
    _f_formula(w, r0, cols, F[0], blank, blanked)
    for i, row in enumerate(curve.itertuples(index=False)):
        r = r0 + 1 + i
        for key, value in (("V", row.wind_speed_m_s), ("region", row.region),
                           ("rpm", row.rotor_speed_rpm), ("pitch", row.pitch_deg),
                           ("P", row.power_W), ("Pel", row.electrical_power_W), ("cp", row.cp),
                           ("ct", row.ct), ("T", row.thrust_N)):
            w.number(r, cols[key], float(value), fmt=fmt[key])
        if row.note:
            w.text(r, cols["note"], str(row.note))
        _f_formula(w, r, cols, F[i + 1], blank, blanked)
        _put(w, r, cols["E"], _bin_energy_formula(v, r), float(energy.bins.energy_MWh.iloc[i]),
             fmt["E"], blank, blanked, "Bin energy (MWh)")
    last = r0 + rows
    e_rng = f"{v('E', r0 + 1)}:{v('E', last)}"
    for i, (label, name, formula, value, fmt) in enumerate([
            ("Annual energy AEP (MWh)", "PC_AEP_MWh", f"SUM({e_rng})", energy.aep_MWh,
             "#,##0.00"),
            ("Capacity factor AEP / (N_h P_rated)", "PC_Capacity_factor",
             "PC_AEP_MWh*1000000/(PC_Hours*PC_Rated_power)", energy.capacity_factor,
             style.RATIO)]):
        r = 10 + i
        w.text(r, 1, label, HEADER_FONT)
        _put(w, r, 2, formula, value, fmt, blank, blanked, label)
        w.name(name, r, 2)
    first_data = r0 + 1
    add_scatter_chart(w.ws, "Power against wind speed", "wind speed (m/s)", "power (W)", cols["V"],
                      first_data, last, [(cols["P"], "aerodynamic"), (cols["Pel"], "electrical")],
                      f"{column_letter(len(COLUMNS) + 2)}4", x_fmt="0", y_fmt="#,##0")
    add_scatter_chart(w.ws, "Cp against wind speed", "wind speed (m/s)", "Cp (-)", cols["V"], first_data,
                      last, [(cols["cp"], "Cp")], f"{column_letter(len(COLUMNS) + 2)}21", x_fmt="0",
                      y_fmt="0.00")
    add_scatter_chart(w.ws, "Pitch and rotor speed against wind speed", "wind speed (m/s)",
                      "pitch (deg), rotor speed (rpm)", cols["V"], first_data, last,
                      [(cols["pitch"], "pitch (deg)"), (cols["rpm"], "rotor speed (rpm)")],
                      f"{column_letter(len(COLUMNS) + 2)}38", x_fmt="0", y_fmt="0")
    w.widths({1: 20})  # the inputs' labels wrap: the table prints one page wide
    return w, blanked


def _bin_energy_formula(v, r: int) -> str:
    """Row r's bin energy (MWh), energy.bin_energy_Wh's formula of the cells ``v(key, row)``."""
    return bin_energy_Wh.formula(v("F", r - 1), v("F", r), v("Pel", r - 1), v("Pel", r),
                                 "PC_Hours") + "/1000000"


def _f_formula(w: SheetWriter, r: int, cols: dict[str, int], value: float, blank: bool,
               blanked: list) -> None:
    vref = f"{column_letter(cols['V'])}{r}"
    formula = weibull_cdf.formula(vref, "PC_Weibull_A", "PC_Weibull_k")
    _put(w, r, cols["F"], formula, float(value), style.RATIO, blank, blanked, "Weibull F(V)")


def _put(w: SheetWriter, r: int, c: int, formula: str, value: float, fmt: str, blank: bool,
         blanked: list, quantity: str) -> None:
    if blank:
        cell = f"{column_letter(c)}{r}"
        w.ws[cell].fill = BLANK_FILL
        w.ws[cell].number_format = fmt
        blanked.append((cell, quantity, None))
    else:
        w.formula(r, c, formula, value, fmt=fmt)
