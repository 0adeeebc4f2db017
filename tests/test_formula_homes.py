"""The stall delay's, Pitt-Peters', the polar lookup's and the annual energy's spreadsheet
formulas compute what their numeric functions compute (issue 31: each equation's formula
comes from the same entry as its function).

For every entry of :data:`bem_sheet.hawt.stall_delay.STALL_DELAY_EQUATIONS` (eqs 9.1-9.8),
:data:`bem_sheet.hawt.skew.PITT_PETERS_EQUATIONS` (eqs 9.10-9.12),
:data:`bem_sheet.model.airfoil.AIRFOIL_EQUATIONS` (the polar lookup, section 2) and
:data:`bem_sheet.hawt.energy.ENERGY_EQUATIONS` (eqs O5-O6), the Excel text is evaluated with the
``formulas`` package at seeded random points, every model switch value included (the four
stall-delay models; Pitt-Peters with and without skew; full-circle and clamped tables), and
compared with the function, as tests/test_element_formulas.py does for the element's. The
sheets write these formulas (sheets/bem_formulas.py, sheets/power.py); the last tests
recompute such workbooks in Gnumeric.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from bem_sheet.hawt import energy, skew, stall_delay
from bem_sheet.model import airfoil, lookup

from .test_element_formulas import POINTS, _assert_close, _seed, _uniform, excel, excel_many

formulas = pytest.importorskip("formulas")

MODELS = stall_delay.MODELS  # none, snel, du-selig, chaviaropoulos-hansen


def _models(n: int) -> np.ndarray:
    return np.array([MODELS[i % len(MODELS)] for i in range(n)])


def _per_point(fn, *names):
    """``fn`` at each point (its arguments ``names``), for a function of one model name."""
    return lambda x: np.array([float(np.asarray(fn(*(x[n][i] for n in names))).ravel()[0])
                               for i in range(len(x[names[0]]))])


# --------------------------------------------------------------------------- stall delay


def _sd_inputs(rng):
    n = POINTS
    cr = np.concatenate([_uniform(rng, 0.001, 0.8, n - 2), [0.0, 0.5]])
    r_over_R = _uniform(rng, 0.05, 1.0, n)
    lam = _uniform(rng, 0.2, 1.0, n)
    return {"model": _models(n), "cr": cr, "rR": r_over_R, "lam": lam,
            "theta": _uniform(rng, -40.0, 70.0, n), "expo": _uniform(rng, 0.3, 12.0, n),
            "omega": _uniform(rng, 0.5, 12.0, n), "tip": _uniform(rng, 2.0, 70.0, n),
            "wind": _uniform(rng, 0.5, 30.0, n), "slope": np.where(rng.random(n) < 0.3, 0.0,
                                                                 _uniform(rng, 3.0, 7.0, n))}


def _window_inputs(rng):
    n = POINTS
    a0 = _uniform(rng, -6.0, 1.0, n)
    amax = _uniform(rng, 5.0, 25.0, n)
    # every branch: below alpha_0, the plateau, the fade, past 90, wrapped from far outside,
    # and exactly on alpha_0, alpha_max and 90 deg
    alpha = np.concatenate([_uniform(rng, -400.0, 400.0, n - 9), a0[:3], amax[3:6], [90.0] * 3])
    return {"alpha": alpha, "a0": a0, "amax": amax}


def _increment_inputs(rng):
    return {k: _uniform(rng, lo, hi) for k, lo, hi in (
        ("f", -0.3, 0.8), ("w", 0.0, 1.0), ("c1", -1.5, 2.0), ("c2", -1.5, 2.0))}


SD = stall_delay
STALL_CASES = {
    "du_selig_speed_ratio": (("omega", "tip", "wind"), _sd_inputs,
                             lambda x: SD.du_selig_speed_ratio(x["omega"], x["tip"], x["wind"])),
    "du_selig_exponent": (("lam", "rR"), _sd_inputs,
                          lambda x: SD.du_selig_exponent(x["lam"], x["rR"])),
    "du_selig_factor": (("cr", "expo"), _sd_inputs,
                        lambda x: SD.du_selig_factor(x["cr"], x["expo"])),
    "snel_lift_factor": (("cr",), _sd_inputs, lambda x: SD.snel_lift_factor(x["cr"])),
    "chaviaropoulos_hansen_factor": (("cr", "theta"), _sd_inputs,
                                     lambda x: SD.chaviaropoulos_hansen_factor(x["cr"],
                                                                               x["theta"])),
    "window": (("alpha", "a0", "amax"), _window_inputs,
               lambda x: SD.window(x["alpha"], x["a0"], x["amax"])),
    "reference_slope": (("model", "slope"), _sd_inputs,
                        _per_point(lambda m, s: SD.reference_slope(str(m), np.array([s])),
                                   "model", "slope")),
    "linear_lift_coefficient": (("slope", "theta", "expo"), _sd_inputs,
                                lambda x: SD.linear_lift_coefficient(x["slope"], x["theta"],
                                                                     x["expo"])),
    "lift_increment": (("f", "w", "c1", "c2"), _increment_inputs,
                       lambda x: SD.lift_increment(x["f"], x["w"], x["c1"], x["c2"])),
    "drag_increment": (("f", "w", "c1", "c2"), _increment_inputs,
                       lambda x: SD.drag_increment(x["f"], x["w"], x["c1"], x["c2"])),
}
#: factors is checked below, once for f_L and once for g_D.
STALL_SEPARATE = {"factors"}


def test_every_stall_delay_equation_has_a_case():
    assert set(STALL_CASES) | STALL_SEPARATE == set(SD.STALL_DELAY_EQUATIONS)
    assert not set(STALL_CASES) & STALL_SEPARATE


@pytest.mark.parametrize("name", sorted(STALL_CASES))
def test_stall_delay_formula_matches_function(name):
    names, draw, numeric = STALL_CASES[name]
    x = draw(np.random.default_rng(_seed(name)))
    _assert_close(excel_many(SD.STALL_DELAY_EQUATIONS[name].formula, names, x), numeric(x))


def _factors_numeric(x, which):
    return _per_point(lambda m, c, r, lam, th: SD.factors(
        str(m), np.array([c]), np.array([r]), np.array([lam]), np.array([th]))[which],
        "model", "cr", "rR", "lam", "theta")(x)


@pytest.mark.parametrize("which", [0, 1], ids=["f_L", "g_D"])
@pytest.mark.parametrize("f_l_cell", [False, True], ids=["inline", "f_L cell"])
def test_stall_delay_factors_formula_on_every_model(which, f_l_cell):
    """factors.formula switched on the model's cell, every model (none, snel, du-selig,
    chaviaropoulos-hansen) at every fourth point; g_D either inline or from an f_L cell
    holding the engine's f_L (the sheet's form)."""
    x = _sd_inputs(np.random.default_rng(_seed(f"factors{which}")))
    names = ("model", "cr", "rR", "lam", "theta")
    assert set(x["model"]) == set(MODELS)
    if f_l_cell:
        x["fl"] = _factors_numeric(x, 0)
        got = excel_many(lambda *c: SD.factors.formula(*c[:-1], f_l=c[-1])[which],
                         (*names, "fl"), x)
    else:
        got = excel_many(lambda *c: SD.factors.formula(*c)[which], names, x)
    want = _factors_numeric(x, which)
    assert np.any(want != 0.0)
    _assert_close(got, want)


def test_stall_delay_chain_formula_is_apply():
    """The sheet's chain (window, C_L,lin of the model's slope, the increments) composed from
    the formulas equals stall_delay.apply with element_constants' arrays, every model."""
    rng = np.random.default_rng(31)
    af = airfoil.Polar("t", np.linspace(-180, 180, 73), np.sin(np.radians(np.linspace(-180, 180, 73))),
                       0.02 + np.abs(np.sin(np.radians(np.linspace(-180, 180, 73)))))
    n = 12
    kw = dict(chord_m=_uniform(rng, 0.3, 1.2, n), r_m=_uniform(rng, 0.8, 5.0, n), tip_radius_m=5.0,
              wind_speed_m_s=_uniform(rng, 5, 20, n), omega_rad_s=_uniform(rng, 5, 9, n),
              theta_deg=_uniform(rng, -3, 25, n))
    alpha = _uniform(rng, -30.0, 120.0, n)
    cl2, cd2 = af.coefficients(alpha)
    m, a0, cd0, amax = SD.linear_lift(af)
    for model in MODELS:
        const = SD.element_constants(model, airfoil.AirfoilSet([af]), np.zeros(n, int), **kw)
        cl3, cd3 = SD.apply(cl2.copy(), cd2.copy(), alpha, const)
        xw = f"({SD.wrap.formula('B2')})"
        w = f"({SD.window.formula('B2', 'C2', 'D2')})"
        cl_lin = f"({SD.linear_lift_coefficient.formula(SD.reference_slope.formula('H2', 'E2'), xw, 'C2')})"
        t_cl = f"F2+{SD.lift_increment.formula('I2', w, cl_lin, 'F2')}"
        t_cd = f"G2+{SD.drag_increment.formula('J2', w, 'G2', 'K2')}"
        for text, want in ((t_cl, cl3), (t_cd, cd3)):
            got = [excel(text, {"B2": alpha[i], "C2": a0, "D2": amax, "E2": m, "F2": cl2[i],
                                "G2": cd2[i], "H2": model, "I2": const["sd_fl"][i],
                                "J2": const["sd_gd"][i], "K2": cd0}) for i in range(n)]
            _assert_close(np.array(got), want)


# --------------------------------------------------------------------------- Pitt-Peters


def _pp_inputs(rng):
    n = POINTS
    # skewed (yaw, tilt or both) and unskewed (chi_0 = 0: Pitt-Peters changes nothing)
    yaw = np.where(np.arange(n) % 4 == 0, 0.0, _uniform(rng, -45.0, 45.0, n))
    tilt = np.where(np.arange(n) % 4 == 0, 0.0, np.where(np.arange(n) % 3 == 0, 0.0,
                                                          _uniform(rng, -8.0, 8.0, n)))
    chi0 = np.array([skew.inflow_skew(y, t) for y, t in zip(yaw, tilt, strict=True)])
    return {"az": _uniform(rng, 0.0, 360.0, n), "yaw": yaw, "tilt": tilt,
            "chi0_deg": np.degrees(chi0), "chi0": chi0, "a": _uniform(rng, -0.2, 0.9, n),
            "rR": _uniform(rng, 0.05, 1.0, n), "cos": _uniform(rng, -1.0, 1.0, n)}


PP_CASES = {
    "cos_downwind_azimuth": (("az", "yaw", "tilt", "chi0_deg"), _pp_inputs, _per_point(
        lambda az, y, t: skew.cos_downwind_azimuth(np.array([math.radians(az)]), y, t),
        "az", "yaw", "tilt")),
    "inflow_skew_cosine": (("yaw", "tilt"), _pp_inputs,
                           lambda x: skew.inflow_skew_cosine(np.radians(x["yaw"]),
                                                             np.radians(x["tilt"]))),
    "inflow_skew": (("yaw", "tilt"), _pp_inputs,  # the formula gives degrees
                    _per_point(lambda y, t: math.degrees(skew.inflow_skew(y, t)), "yaw", "tilt")),
    "wake_skew_angle": (("a", "chi0"), _pp_inputs,
                        lambda x: skew.wake_skew_angle(x["a"], x["chi0"])),
    "pitt_peters_induction": (("a", "rR", "cos", "chi0"), _pp_inputs,
                              lambda x: skew.pitt_peters_induction(x["a"], x["rR"], x["cos"],
                                                                   x["chi0"])),
}


def test_every_pitt_peters_equation_has_a_case():
    assert set(PP_CASES) == set(skew.PITT_PETERS_EQUATIONS)


@pytest.mark.parametrize("name", sorted(PP_CASES))
def test_pitt_peters_formula_matches_function(name):
    names, draw, numeric = PP_CASES[name]
    x = draw(np.random.default_rng(_seed(name)))
    assert np.any(x["chi0"] == 0.0) and np.any(x["chi0"] > 0.0)
    _assert_close(excel_many(skew.PITT_PETERS_EQUATIONS[name].formula, names, x), numeric(x))


def test_pitt_peters_formula_with_the_wake_skew_cell():
    """The sheet's form: a_skew of the chi cell (the engine's wake skew), and the unskewed
    rotor's a_skew = a (chi_0 = 0 gives cos psi_d = 0)."""
    x = _pp_inputs(np.random.default_rng(11))
    x["chi"] = skew.wake_skew_angle(x["a"], x["chi0"])
    x["cos_d"] = _per_point(lambda az, y, t: skew.cos_downwind_azimuth(
        np.array([math.radians(az)]), y, t), "az", "yaw", "tilt")(x)
    got = excel_many(lambda a, r, c, chi0, chi: skew.pitt_peters_induction.formula(
        a, r, c, chi0, chi=chi), ("a", "rR", "cos_d", "chi0", "chi"), x)
    want = skew.pitt_peters_induction(x["a"], x["rR"], x["cos_d"], x["chi0"])
    _assert_close(got, want)
    off = x["chi0"] == 0.0
    np.testing.assert_array_equal(want[off], x["a"][off])


# --------------------------------------------------------------------------- polar lookup


def _tables():
    a_full = np.linspace(-180.0, 180.0, 61)
    a_clip = np.array([-12.0, -8.0, -4.5, 0.0, 2.0, 5.5, 9.0, 14.0, 20.0])
    rng = np.random.default_rng(5)
    return {"full": airfoil.Polar("f", a_full, np.sin(np.radians(2 * a_full)),
                                  rng.uniform(0.01, 1.0, a_full.size)),
            "clipped": airfoil.Polar("c", a_clip, rng.uniform(-1, 1.5, a_clip.size),
                                     rng.uniform(0.01, 0.3, a_clip.size))}


def _table_cells(p):
    n = p.alpha_deg.size
    return (f"C2:C{n + 1}", f"D2:D{n + 1}", f"E2:E{n + 1}"), {
        f"C2:C{n + 1}": p.alpha_deg[:, None], f"D2:D{n + 1}": p.cl[:, None],
        f"E2:E{n + 1}": p.cd[:, None]}


def _angles(p, rng):
    # inside, on the nodes, outside (clamped or wrapped) and far outside
    return np.concatenate([rng.uniform(-500.0, 500.0, POINTS), p.alpha_deg[::2],
                           rng.uniform(p.alpha_deg[0], p.alpha_deg[-1], POINTS)])


@pytest.mark.parametrize("kind", ["full", "clipped"])
def test_polar_lookup_formulas_are_the_polars_lookup(kind):
    """table_angle (wrap or clamp), lookup.bracket_index (MATCH) and table_value (INDEX interpolation)
    as the BEM sheets write them against Polar.lookup_angle, the MATCH row and
    Polar.coefficients, on a full-circle and a clamped table."""
    p = _tables()[kind]
    assert p.full_circle == (kind == "full")
    x = _angles(p, np.random.default_rng(_seed(kind)))
    (al, cl, cd), ranges = _table_cells(p)
    look = p.lookup_angle(x)
    rows = lookup.bracket_index(look, p.alpha_deg) + 1  # MATCH is 1-based
    want_cl, want_cd = p.coefficients(x)
    t_look = airfoil.table_angle.formula("B2", p.alpha_deg)
    t_row = lookup.bracket_index.formula("F2", al, p.alpha_deg.size)
    t_cl = airfoil.table_value.formula("F2", "G2", al, cl)
    t_cd = airfoil.table_value.formula("F2", "G2", al, cd)
    got = np.array([[excel(t_look, {"B2": float(xi)}),
                     excel(t_row, {"F2": float(li), **ranges}),
                     excel(t_cl, {"F2": float(li), "G2": float(ri), **ranges}),
                     excel(t_cd, {"F2": float(li), "G2": float(ri), **ranges})]
                    for xi, li, ri in zip(x, look, rows, strict=True)])
    _assert_close(got[:, 0], look)
    np.testing.assert_array_equal(got[:, 1], rows)
    _assert_close(got[:, 2], want_cl)
    _assert_close(got[:, 3], want_cd)
    # the row is the segment numpy.interp takes (the lower node, 1-based)
    i = rows.astype(int) - 1
    assert np.all((p.alpha_deg[i] <= look) & (look <= p.alpha_deg[i + 1]))


def test_airfoil_primitives_and_nominal_lines():
    rng = np.random.default_rng(3)
    x = rng.uniform(-700.0, 700.0, POINTS)
    _assert_close(np.array([excel(lookup.wrap_deg.formula("B2"), {"B2": v}) for v in x]),
                  lookup.wrap_deg(x))
    _assert_close(np.array([excel(lookup.clamp_to_table.formula("B2", "-7.5", "12.25"), {"B2": v})
                            for v in x]), lookup.clamp_to_table(x, -7.5, 12.25))
    a = np.radians(rng.uniform(-15.0, 15.0, POINTS))
    nom = airfoil.NominalAirfoil()
    cl, cd = nom.coefficients(np.degrees(a))
    t_cl = airfoil.nominal_lift.formula("B2", repr(airfoil.NOMINAL_LIFT_SLOPE_PER_RAD))
    t_cd = airfoil.nominal_drag.formula("B2", repr(airfoil.NOMINAL_CD0),
                                        repr(airfoil.NOMINAL_CD2))
    _assert_close(np.array([excel(t_cl, {"B2": v}) for v in a]), cl)
    _assert_close(np.array([excel(t_cd, {"B2": v}) for v in a]), cd)


def test_every_airfoil_equation_is_checked():
    assert set(airfoil.AIRFOIL_EQUATIONS) == {
        "table_angle", "table_value", "nominal_lift", "nominal_drag"}
    assert set(lookup.TABLE_LOOKUP_EQUATIONS) == {
        "wrap_deg", "clamp_to_table", "bracket_index", "interpolation_weight"}


# --------------------------------------------------------------------------- energy


def _energy_inputs(rng):
    n = POINTS
    return {"mean": _uniform(rng, 3.0, 12.0, n), "k": _uniform(rng, 0.5, 10.0, n),
            "v": np.concatenate([_uniform(rng, -2.0, 35.0, n - 2), [0.0, -0.5]]),
            "a": _uniform(rng, 3.0, 14.0, n), "f0": _uniform(rng, 0.0, 0.5, n),
            "f1": _uniform(rng, 0.5, 1.0, n), "p0": _uniform(rng, -1e5, 5e6, n),
            "p1": _uniform(rng, 0.0, 5e6, n), "hours": _uniform(rng, 8000.0, 8800.0, n)}


ENERGY_CASES = {
    "weibull_scale": (("mean", "k"), lambda x: energy.weibull_scale(x["mean"], x["k"])),
    "weibull_cdf": (("v", "a", "k"), _per_point(
        lambda v, a, k: energy.weibull_cdf(np.array([v]), weibull_k=k, weibull_a_m_s=a),
        "v", "a", "k")),
    "first_bin_wind_speed": (("v",), lambda x: energy.first_bin_wind_speed(x["v"])),
    "bin_energy_Wh": (("f0", "f1", "p0", "p1", "hours"),
                      lambda x: energy.bin_energy_Wh(x["f0"], x["f1"], x["p0"], x["p1"],
                                                     x["hours"])),
}


def test_every_energy_equation_has_a_case():
    assert set(ENERGY_CASES) == set(energy.ENERGY_EQUATIONS)


@pytest.mark.parametrize("name", sorted(ENERGY_CASES))
def test_energy_formula_matches_function(name):
    names, numeric = ENERGY_CASES[name]
    x = _energy_inputs(np.random.default_rng(_seed(name)))
    _assert_close(excel_many(energy.ENERGY_EQUATIONS[name].formula, names, x), numeric(x))


def test_aep_is_the_bins_of_the_functions():
    """aep's bins are bin_energy_Wh of weibull_cdf at bin_wind_speeds (V_0 = V_1 - 0.5) and
    its A weibull_scale: the functions the Power curve sheet writes."""
    import pandas as pd

    v = np.arange(3.0, 26.0)
    curve = pd.DataFrame({"wind_speed_m_s": v, "electrical_power_W": np.minimum(v ** 3, 5e3)})
    curve.attrs["rated_power_W"] = 5e3
    res = energy.aep(curve, mean_wind_m_s=7.5, weibull_k=2.0)
    assert res.weibull_a_m_s == energy.weibull_scale(7.5, 2.0)
    vb = energy.bin_wind_speeds(v)
    assert vb[0] == v[0] - 0.5
    F = energy.weibull_cdf(vb, weibull_k=2.0, weibull_a_m_s=res.weibull_a_m_s)
    p = np.concatenate([[0.0], curve.electrical_power_W.to_numpy()])
    np.testing.assert_array_equal(res.bins.energy_MWh.to_numpy(),
                                  energy.bin_energy_Wh(F[:-1], F[1:], p[:-1], p[1:]) / 1e6)


def test_power_sheet_takes_a_and_f_from_the_engine(tmp_path):
    """The Power curve sheet's A cell caches the engine's result's weibull_a_m_s and its F
    column weibull_cdf at the bins' wind speeds; their formulas are the functions'."""
    import openpyxl

    from bem_sheet.api import load_case, power_curve
    from bem_sheet.sheets.power import FIRST_ROW, write_power_sheet

    case = load_case("nrel5mw")
    wb = openpyxl.Workbook()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        w, _ = write_power_sheet(wb, case, mean_wind_m_s=8.2, weibull_k=2.4)
    res = energy.aep(power_curve(case), mean_wind_m_s=8.2, weibull_k=2.4)
    ws = wb["Power curve"]
    cache = w.cached
    assert ws["B7"].value == "=" + energy.weibull_scale.formula("PC_Mean_wind", "PC_Weibull_k")
    assert cache["B7"] == res.weibull_a_m_s
    vb = energy.bin_wind_speeds(power_curve(case).wind_speed_m_s.to_numpy())
    F = energy.weibull_cdf(vb, weibull_k=2.4, weibull_a_m_s=res.weibull_a_m_s)
    col = [c for c in range(1, ws.max_column + 1)
           if str(ws.cell(FIRST_ROW - 1, c).value).startswith("Weibull F")][0]
    letter = openpyxl.utils.get_column_letter(col)
    got = np.array([cache[f"{letter}{FIRST_ROW + i}"] for i in range(vb.size)])
    np.testing.assert_array_equal(got, F)
    assert ws[f"{letter}{FIRST_ROW}"].value == "=" + energy.weibull_cdf.formula(
        f"A{FIRST_ROW}", "PC_Weibull_A", "PC_Weibull_k")


# --------------------------------------------------------------------------- whole workbooks


def _worst(path, got) -> float:
    """The largest relative difference between ``path``'s cached values and ``got``."""
    from .spreadsheet import formula_cells, values

    cached, worst = values(path), 0.0
    for (sheet, ref) in formula_cells(path):
        c = cached.get((sheet, ref))
        r = got.get((sheet, ref), got.get((sheet.upper(), ref)))
        if (isinstance(c, (int, float)) and isinstance(r, (int, float))
                and not isinstance(c, bool) and max(abs(c), abs(r)) > 1e-9 and c != r):
            worst = max(worst, abs(c - r) / max(abs(c), abs(r)))
    return worst


#: label -> the Phase VI overrides of a workbook whose BEM sheets carry these formulas
WORKBOOKS = {
    # yawed: Pitt-Peters with Du & Selig's stall delay, on the measured-range (clamped) S809
    "pitt-peters du-selig clamped": ({"yaw_deg": 20.0, "skew_correction": "pitt-peters",
                                      "stall_delay": "du-selig", "wind_speed_m_s": 13.0},
                                     "S809_OSU_Re1M_measured"),
    # in stall: Chaviaropoulos & Hansen on the full-circle tables
    "chaviaropoulos-hansen full": ({"stall_delay": "chaviaropoulos-hansen",
                                    "wind_speed_m_s": 13.0}, None),
}


@pytest.mark.xdist_group("gnumeric")
@pytest.mark.parametrize("label", sorted(WORKBOOKS))
def test_workbooks_with_these_formulas_recompute_everywhere(tmp_path, label, capsys):
    """A workbook with stall delay (and Pitt-Peters, on a clamped table) recomputes to its
    cached values in LibreOffice, `formulas` and Gnumeric (1e-9)."""
    import bem_sheet
    from bem_sheet.report.measured_hawt import polar_variant
    from bem_sheet.sheets.workbook import write_workbook

    from .spreadsheet import (
        compare_recalculated,
        compare_with_formulas,
        compare_with_gnumeric,
        need_formulas,
        need_gnumeric,
        need_libreoffice,
    )

    need_libreoffice()
    need_formulas()
    need_gnumeric()
    overrides, polar = WORKBOOKS[label]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        case = bem_sheet.load_case("nrel_phase6")
        if polar:
            case = polar_variant(case, polar)
            assert any(isinstance(a, airfoil.Polar) and not a.full_circle
                       for a in case.blade.airfoils)
        case = case.with_overrides(**overrides)
        path = write_workbook(case, tmp_path / "book.xlsx", sweep_points=5)
    lo = _worst(path, compare_recalculated(path, tmp_path / "lo"))
    fo = _worst(path, compare_with_formulas(path))
    gn = compare_with_gnumeric(path, tmp_path / "gn")
    with capsys.disabled():
        print(f"\n{label}: largest relative difference LibreOffice {lo:.2e}, formulas {fo:.2e},"
              f" Gnumeric {gn:.2e}", end="")
