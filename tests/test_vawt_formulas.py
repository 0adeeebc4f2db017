"""Each VAWT equation's spreadsheet formula computes what its numeric function computes.

For every entry of :data:`bem_sheet.vawt.disc.DISC_EQUATIONS` (the DMST disc's kinematics,
blade thrust and torque, the rotor's Cp and Ct, D1-D2, D5, D8, D10-D12, ST11), :data:`bem_sheet.vawt.momentum.MOMENTUM_EQUATIONS`
(its momentum relations, D6-D7) and :data:`bem_sheet.vawt.struts.STRUT_EQUATIONS` (the struts'
flow path, drag and loads, ST3-ST10) and :data:`bem_sheet.model.reynolds_polars.LOOKUP_EQUATIONS`
(the Reynolds number, D3, and the polar lookup's steps), the Excel text is evaluated with the ``formulas`` package at seeded random
points on every branch and compared with the function, as tests/test_element_formulas.py
does for the blade element's; and the DMST sheets write these formulas.
"""

from __future__ import annotations

import numpy as np
import pytest

from bem_sheet.model import lookup
from bem_sheet.model import reynolds_polars as rp
from bem_sheet.model.constants import RPM_TO_RAD_S, rpm_to_rad_s_formula
from bem_sheet.vawt import disc, momentum, struts

from .test_element_formulas import POINTS, Case, _assert_close, _seed, _uniform, excel, excel_many

HIGH = ("glauert", "buhl", "none")


def _induction_inputs(rng):
    # both sides of the branch point, and on it
    a = np.concatenate([_uniform(rng, -0.5, 1.0), [momentum.A_CRIT, 0.0, 1.0]])
    return {"a": a, "high_induction": np.array([HIGH[i % 3] for i in range(a.size)])}


def _per_point(fn, *names):
    """``fn`` at each point (its arguments ``names``), for a function of scalars."""
    return lambda x: np.array([float(np.asarray(fn(*(x[n][i] for n in names))).item())
                               for i in range(len(x[names[0]]))])


MOMENTUM_CASES = {
    "glauert_thrust": Case(("a",), _induction_inputs, lambda x: momentum.glauert_thrust(x["a"])),
    "streamtube_thrust": Case(
        ("a", "high_induction"), _induction_inputs,
        _per_point(lambda a, h: momentum.streamtube_thrust(np.array([a]), str(h))[0],
                   "a", "high_induction")),
}


def _disc_inputs(rng):
    # azimuths all round but off |cos theta| = 0; a on both sides of the wake's clamp (1/2)
    theta = _uniform(rng, -np.pi, np.pi)
    theta = np.where(np.abs(np.cos(theta)) < 0.05, theta + 0.3, theta)
    delta = _uniform(rng, 0.0, 1.2)
    wt, wn = _uniform(rng, -10.0, 30.0), _uniform(rng, -10.0, 10.0)
    return {"a": np.concatenate([_uniform(rng, -0.5, 1.0, POINTS - 2), [0.5, 0.75]]),
            "v_in": _uniform(rng, 0.1, 25.0), "v_inf": _uniform(rng, 0.1, 25.0),
            "omega": _uniform(rng, 0.1, 50.0), "r": _uniform(rng, 0.05, 10.0),
            "v": _uniform(rng, 0.0, 25.0), "sin_theta": np.sin(theta),
            "cos_theta": np.cos(theta), "cos_delta": np.cos(delta),
            "offset": _uniform(rng, -0.05, 0.05), "wt": wt, "wn": wn,
            "w": np.hypot(wt, wn), "blades": rng.integers(1, 5, POINTS).astype(float),
            "chord": _uniform(rng, 0.01, 0.5), "cn": _uniform(rng, -2.0, 2.0),
            "ct": _uniform(rng, -0.5, 0.5), "dtheta": np.pi / rng.integers(2, 40, POINTS),
            "density": _uniform(rng, 1.0, 1000.0), "span": _uniform(rng, 0.01, 2.0),
            "power": _uniform(rng, -1e5, 1e6), "thrust": _uniform(rng, -1e3, 1e5),
            "area": _uniform(rng, 0.1, 1e4)}


def _args(fn, *names, **fixed):
    """``fn`` of the inputs ``names`` (vectorized), with ``fixed`` keyword arguments."""
    return lambda x: fn(*(x[n] for n in names), **fixed)


_BLADE_THRUST = ("blades", "chord", "r", "w", "v_in", "cn", "ct", "sin_theta", "cos_theta")
_DISC_TORQUE = ("blades", "dtheta", "density", "w", "chord", "span", "ct", "r")

DISC_CASES = {
    "disc_velocity": Case(("a", "v_in"), _disc_inputs, _args(disc.disc_velocity, "a", "v_in")),
    "wake_velocity": Case(("a", "v_inf"), _disc_inputs, _args(disc.wake_velocity, "a", "v_inf")),
    "tangential_velocity": Case(("omega", "r", "v", "sin_theta"), _disc_inputs,
                                _args(disc.tangential_velocity, "omega", "r", "v", "sin_theta")),
    "normal_velocity": Case(
        ("v", "cos_theta", "cos_delta", "omega", "offset"), _disc_inputs,
        _args(disc.normal_velocity, "v", "cos_theta", "cos_delta", "omega", "offset")),
    "relative_speed": Case(("wt", "wn"), _disc_inputs, _args(disc.relative_speed, "wt", "wn")),
    "flow_angle": Case(("wt", "wn"), _disc_inputs, _args(disc.flow_angle, "wt", "wn")),
    "blade_thrust_coefficient": Case(
        (*_BLADE_THRUST, "cos_delta"), _disc_inputs,
        _args(disc.blade_thrust_coefficient, *_BLADE_THRUST, "cos_delta")),
    "disc_torque": Case((*_DISC_TORQUE, "cn", "offset"), _disc_inputs,
                        _args(disc.disc_torque, *_DISC_TORQUE, "cn", "offset")),
    "area_power_coefficient": Case(("power", "density", "v_inf", "area"), _disc_inputs,
                              _args(disc.area_power_coefficient, "power", "density", "v_inf", "area")),
    "area_thrust_coefficient": Case(
        ("thrust", "density", "v_inf", "area"), _disc_inputs,
        _args(disc.area_thrust_coefficient, "thrust", "density", "v_inf", "area")),
    "area_torque_coefficient": Case(
        ("thrust", "density", "v_inf", "area", "r"), _disc_inputs,
        _args(disc.area_torque_coefficient, "thrust", "density", "v_inf", "area", "r")),
    "tube_thrust": Case(
        ("density", "area", "v_inf", "cn", "v_in", "ct"), _disc_inputs,
        _args(disc.tube_thrust, "density", "area", "v_inf", "cn", "v_in", "ct")),
}

#: The optional terms' other branches: the formula without the argument (None) against the
#: function at its default.
DISC_BRANCHES = {
    ("normal_velocity", "no mount offset"): Case(
        ("v", "cos_theta", "cos_delta"), _disc_inputs,
        _args(disc.normal_velocity, "v", "cos_theta", "cos_delta")),
    ("normal_velocity", "a strut's W_s: no slope, no offset"): Case(
        ("v", "cos_theta"), _disc_inputs, _args(disc.normal_velocity, "v", "cos_theta")),
    ("blade_thrust_coefficient", "straight blade"): Case(
        _BLADE_THRUST, _disc_inputs, _args(disc.blade_thrust_coefficient, *_BLADE_THRUST)),
    ("disc_torque", "quarter-chord mount"): Case(
        _DISC_TORQUE, _disc_inputs, _args(disc.disc_torque, *_DISC_TORQUE)),
}


def _foil_inputs(rng):
    return {"re": 10.0 ** _uniform(rng, 3.0, 7.0), "t": _uniform(rng, 0.02, 0.5),
            "re_crit": 10.0 ** _uniform(rng, 4.5, 6.5), "cd_lam": _uniform(rng, 0.005, 0.2),
            "cd_turb": _uniform(rng, 0.005, 0.2), "weight": _uniform(rng, 0.0, 1.0),
            "path": _uniform(rng, 1.0, 4.0)}


def _cylinder_inputs(rng):
    # White's range, its held value, both sides of the join, the crisis and past it
    re = np.concatenate([10.0 ** _uniform(rng, -1.0, 7.0),
                         [1.0, struts.CYLINDER_RE_MAX, struts.CYLINDER_RE_JOIN,
                          struts.CYLINDER_RE_JOIN * (1 + 1e-9), 3.8e5, 5.3e5]])
    return {"re": re}


def _load_inputs(rng):
    # the relative speed W of W_t and W_s, and W = W_t = 0 (a still element: the IF's branch);
    # the flow path on both sides of its cap
    wt, ws = _uniform(rng, -10.0, 30.0), _uniform(rng, -20.0, 20.0)
    wt[:2], ws[:2] = 0.0, 0.0
    w = np.hypot(wt, ws)
    return {"w": w, "wt": wt, "max_ratio": _uniform(rng, 1.0, 4.0),
            "density": _uniform(rng, 1.0, 1000.0), "cd": _uniform(rng, 0.005, 1.5),
            "width": _uniform(rng, 0.005, 0.3), "dr": _uniform(rng, 0.001, 0.5),
            "drag": _uniform(rng, -5.0, 50.0), "r": _uniform(rng, 0.0, 3.0),
            "v": _uniform(rng, 0.0, 25.0), "omega": _uniform(rng, 0.1, 50.0),
            "sin_theta": np.sin(_uniform(rng, -np.pi, np.pi))}


def _junction_inputs(rng):
    return {"strut_thickness": _uniform(rng, 0.05, 0.4),
            "blade_thickness": _uniform(rng, 0.05, 0.4)}


STRUT_CASES = {
    "path_reynolds_number": Case(("re", "path"), _foil_inputs,
                                 _args(struts.path_reynolds_number, "re", "path")),
    "path_thickness_ratio": Case(("t", "path"), _foil_inputs,
                                 _args(struts.path_thickness_ratio, "t", "path")),
    "hoerner_laminar_cd": Case(("re", "t"), _foil_inputs,
                               lambda x: struts.hoerner_laminar_cd(x["re"], x["t"])),
    "hoerner_turbulent_cd": Case(("re", "t"), _foil_inputs,
                                 lambda x: struts.hoerner_turbulent_cd(x["re"], x["t"])),
    "hoerner_blend_weight": Case(("re", "re_crit"), _foil_inputs,
                                 _per_point(struts.hoerner_blend_weight, "re", "re_crit")),
    "hoerner_blended_cd": Case(
        ("cd_lam", "cd_turb", "weight"), _foil_inputs,
        lambda x: struts.hoerner_blended_cd(x["cd_lam"], x["cd_turb"], x["weight"])),
    "hoerner_foil_cd": Case(("re", "t", "re_crit"), _foil_inputs,
                            _per_point(struts.hoerner_foil_cd, "re", "t", "re_crit")),
    "sharpe_cylinder_cd": Case(("re",), _cylinder_inputs,
                               lambda x: struts.sharpe_cylinder_cd(x["re"])),
    "white_cylinder_cd": Case(("re",), _cylinder_inputs,
                              lambda x: struts.white_cylinder_cd(x["re"])),
    "cylinder_cd": Case(("re",), _cylinder_inputs, lambda x: struts.cylinder_cd(x["re"])),
    "junction_cd": Case(("strut_thickness", "blade_thickness"), _junction_inputs,
                        lambda x: struts.junction_cd(x["strut_thickness"],
                                                     x["blade_thickness"])),
    "flow_path_ratio": Case(("w", "wt", "max_ratio"), _load_inputs,
                            _args(struts.flow_path_ratio, "w", "wt", "max_ratio")),
    "foil_strut_drag": Case(("density", "cd", "width", "w", "dr"), _load_inputs,
                            _args(struts.foil_strut_drag, "density", "cd", "width", "w", "dr")),
    "junction_drag_force": Case(("density", "cd", "width", "w"), _load_inputs,
                                _args(struts.junction_drag_force, "density", "cd", "width", "w")),
    "cross_flow_drag": Case(("density", "cd", "width", "wt", "dr"), _load_inputs,
                            _args(struts.cross_flow_drag, "density", "cd", "width", "wt", "dr")),
    "strut_torque": Case(("r", "drag", "wt", "w"), _load_inputs,
                         _args(struts.strut_torque, "r", "drag", "wt", "w")),
    "strut_streamwise_force": Case(
        ("drag", "v", "omega", "r", "sin_theta", "w"), _load_inputs,
        _args(struts.strut_streamwise_force, "drag", "v", "omega", "r", "sin_theta", "w")),
    "cross_flow_torque": Case(("r", "drag"), _load_inputs,
                              _args(struts.cross_flow_torque, "r", "drag")),
    "cross_flow_streamwise_force": Case(
        ("drag", "sin_theta"), _load_inputs,
        _args(struts.cross_flow_streamwise_force, "drag", "sin_theta")),
}

#: The grid :func:`bem_sheet.model.reynolds_polars.bracket_index` is checked on (an array
#: constant in the formula's MATCH), uneven as a polar's angles are.
GRID = np.array([-180.0, -20.0, -5.0, 0.0, 0.5, 3.0, 10.0, 45.0, 180.0])
GRID_TEXT = "{" + ",".join(repr(float(g)) for g in GRID) + "}"


def _lookup_inputs(rng):
    # angles several turns round and on the wrap's seams; values on the grid's nodes, its ends
    # and between; Re on both sides of its floor (W = 0 included)
    x = np.concatenate([_uniform(rng, GRID[0], GRID[-1], POINTS - GRID.size), GRID])
    lo, hi = _uniform(rng, -50.0, 5.0), _uniform(rng, 5.5, 60.0)
    speed = np.concatenate([_uniform(rng, 0.0, 60.0, POINTS - 2), [0.0, 1e-7]])
    corners = {f"f{k}": _uniform(rng, -2.0, 2.0) for k in ("00", "01", "10", "11")}
    return {"alpha": np.concatenate([_uniform(rng, -720.0, 720.0, POINTS - 4),
                                     [-180.0, 180.0, 540.0, -540.0]]),
            "x": x, "lo": lo, "hi": hi, "v": _uniform(rng, -80.0, 80.0),
            "speed": speed, "length": _uniform(rng, 0.005, 0.5),
            "viscosity": _uniform(rng, 1e-6, 2e-5), "u": _uniform(rng, 0.0, 1.0),
            "t": _uniform(rng, 0.0, 1.0), **corners}


LOOKUP_CASES = {
    "reynolds_number": Case(("speed", "length", "viscosity"), _lookup_inputs,
                            _args(rp.reynolds_number, "speed", "length", "viscosity")),
    "lookup_angle": Case(("alpha", "lo", "hi"), _lookup_inputs,
                         _args(rp.lookup_angle, "alpha", "lo", "hi", full_circle=True),
                         extra={"full_circle": True}),
    "bilinear_interpolation": Case(
        ("f00", "f01", "f10", "f11", "u", "t"), _lookup_inputs,
        _args(rp.bilinear_interpolation, "f00", "f01", "f10", "f11", "u", "t")),
}

#: The steps every table's lookup shares (bem_sheet.model.lookup; docs/theory.md section 2,
#: the DMST sheets' section 8 lookup too), on the harness of the VAWT tables.
TABLE_LOOKUP_CASES = {
    "wrap_deg": Case(("alpha",), _lookup_inputs, _args(lookup.wrap_deg, "alpha")),
    "clamp_to_table": Case(("v", "lo", "hi"), _lookup_inputs,
                           _args(lookup.clamp_to_table, "v", "lo", "hi")),
    "bracket_index": Case(("x",), _lookup_inputs,
                          lambda x: lookup.bracket_index(x["x"], GRID) + 1,  # MATCH is 1-based
                          extra={"grid": GRID_TEXT, "size": GRID.size}),
    "interpolation_weight": Case(("v", "lo", "hi"), _lookup_inputs,
                                 _args(lookup.interpolation_weight, "v", "lo", "hi")),
}

TABLES = {"disc": (disc.DISC_EQUATIONS, DISC_CASES),
          "lookup": (rp.LOOKUP_EQUATIONS, LOOKUP_CASES),
          "table": (lookup.TABLE_LOOKUP_EQUATIONS, TABLE_LOOKUP_CASES),
          "momentum": (momentum.MOMENTUM_EQUATIONS, MOMENTUM_CASES),
          "struts": (struts.STRUT_EQUATIONS, STRUT_CASES)}


@pytest.mark.parametrize("table", sorted(TABLES))
def test_every_vawt_equation_has_a_case(table):
    equations, cases = TABLES[table]
    assert set(cases) == set(equations)
    for fn in equations.values():
        assert callable(fn.formula) and fn.equation.startswith(
            "section 2" if table == "table" else "section 8")


@pytest.mark.parametrize(("table", "name"),
                         [(t, n) for t in sorted(TABLES) for n in sorted(TABLES[t][1])])
def test_vawt_formula_matches_function(table, name):
    equations, cases = TABLES[table]
    case = cases[name]
    x = case.draw(np.random.default_rng(_seed(name)))
    got = excel_many(equations[name].formula, case.names, x, case.extra)
    _assert_close(got, case.numeric(x))


@pytest.mark.parametrize(("name", "branch"), sorted(DISC_BRANCHES))
def test_disc_formula_without_its_optional_terms(name, branch):
    case = DISC_BRANCHES[(name, branch)]
    x = case.draw(np.random.default_rng(_seed(name + branch)))
    got = excel_many(disc.DISC_EQUATIONS[name].formula, case.names, x, case.extra)
    _assert_close(got, case.numeric(x))


def test_lookup_angle_formula_on_a_table_that_is_not_a_full_circle():
    """The clipped branch of lookup_angle (MAX/MIN to the table's angles)."""
    x = _lookup_inputs(np.random.default_rng(_seed("lookup_angle clipped")))
    got = excel_many(rp.lookup_angle.formula, ("alpha", "lo", "hi"), x, {"full_circle": False})
    _assert_close(got, rp.lookup_angle(x["alpha"], x["lo"], x["hi"], False))
    assert (x["alpha"] < x["lo"]).any() and (x["alpha"] > x["hi"]).any()


def test_lookup_draws_cover_every_branch():
    """Re's floor, the wrap's seams and the clamps' both sides, the bracket's grid nodes
    (its last entry, where the last interval is taken) are all drawn."""
    x = _lookup_inputs(np.random.default_rng(_seed("reynolds_number")))
    re = x["speed"] * x["length"] / x["viscosity"]
    assert (re < rp.MIN_REYNOLDS).any() and (re > rp.MIN_REYNOLDS).any()
    assert ((x["v"] < x["lo"]).any() and (x["v"] > x["hi"]).any()
            and ((x["v"] > x["lo"]) & (x["v"] < x["hi"])).any())
    assert np.isin(GRID, x["x"]).all() and np.isin([-180.0, 180.0], x["alpha"]).all()


def test_the_engines_lookup_is_these_functions():
    """ReynoldsPolars.lookup_weights and coefficients compose the lookup functions: on a
    bundled airfoil table (full circle) and on a cut of it (clipped), at random angles and
    Reynolds numbers in and outside the blocks, the weights and coefficients are the
    functions' to the last bit."""
    import dataclasses

    from bem_sheet.inputs.vawt_case import load_dmst_case

    p = load_dmst_case("sandia_5m").polars
    keep = (p.alpha_deg >= -4) & (p.alpha_deg <= 4)
    short = dataclasses.replace(p, alpha_deg=p.alpha_deg[keep], cl=p.cl[:, keep],
                                cd=p.cd[:, keep])
    rng = np.random.default_rng(31)
    alpha = rng.uniform(-400.0, 400.0, 500)
    re = np.exp(rng.uniform(np.log(p.reynolds[0]) - 1, np.log(p.reynolds[-1]) + 1, 500))
    for table in (p, short):
        w = table.lookup_weights(alpha, re)
        a = rp.lookup_angle(alpha, table.alpha_deg[0], table.alpha_deg[-1], table.full_circle)
        logs = np.log(table.reynolds)
        lr = lookup.clamp_to_table(np.log(re), logs[0], logs[-1])
        j, i = lookup.bracket_index(a, table.alpha_deg), lookup.bracket_index(lr, logs)
        u = lookup.interpolation_weight(a, table.alpha_deg[j], table.alpha_deg[j + 1])
        t = lookup.interpolation_weight(lr, logs[i], logs[i + 1])
        for got, want in zip(w[:6], (a, lr, i, t, j, u), strict=True):
            assert np.array_equal(got, want)
        cl, cd, _ = table.coefficients(alpha, re)
        for got, tab in ((cl, table.cl), (cd, table.cd)):
            assert np.array_equal(got, rp.bilinear_interpolation(
                tab[i, j], tab[i, j + 1], tab[i + 1, j], tab[i + 1, j + 1], u, t))


def test_lookup_shift_formula_is_the_functions():
    """Flow curvature's lookup shift (C4, vawt.curvature.lookup_shift), the DMST sheet's
    DMST_shift, computes what the function computes (c/R and x_p drawn)."""
    from bem_sheet.vawt.curvature import lookup_shift

    rng = np.random.default_rng(_seed("lookup_shift"))
    x = {"cr": _uniform(rng, 0.01, 0.6), "xp": _uniform(rng, 0.0, 1.0)}
    got = excel_many(lookup_shift.formula, ("cr", "xp"), x)
    _assert_close(got, lookup_shift(x["cr"], x["xp"]))
    _assert_close(got, x["cr"] / 2)  # = c / (2R), docs/theory.md section 8.4


def test_load_draws_cover_every_branch():
    """The wake's clamp, the still element (W = 0) and the flow path's cap are all drawn."""
    x = _disc_inputs(np.random.default_rng(_seed("wake_velocity")))
    assert (x["a"] > 0.5).any() and (x["a"] < 0.5).any()
    y = _load_inputs(np.random.default_rng(_seed("flow_path_ratio")))
    moving = y["w"] > 0
    path = y["w"][moving] / np.abs(y["wt"][moving])
    assert (~moving).any() and (path > y["max_ratio"][moving]).any() and \
        (path < y["max_ratio"][moving]).any()


def test_streamtube_thrust_draw_covers_every_relation_on_both_sides_of_the_branch():
    x = _induction_inputs(np.random.default_rng(_seed("streamtube_thrust")))
    for h in HIGH:
        a = x["a"][x["high_induction"] == h]
        assert (a > momentum.A_CRIT).any() and (a <= momentum.A_CRIT).any(), h


def test_rpm_formula_is_the_engines_conversion_to_the_last_bit():
    """``rpm*(PI()/30)``: the engine's rpm x RPM_TO_RAD_S in the same order, so the same
    double (``rpm*PI()/30`` rounds differently at some speeds)."""
    text = rpm_to_rad_s_formula("B2")
    for rpm in np.random.default_rng(30).uniform(1.0, 3000.0, POINTS):
        assert excel(text, {"B2": float(rpm)}) == float(rpm) * RPM_TO_RAD_S


def test_dmst_sheets_write_these_formulas(tmp_path):
    """The VAWT DMST sheet's kinematics, C_n, C_t, blade and momentum thrust, torque, rotor
    speed and slice Cp, and the struts sheet's kinematics, flow path, Re_p, t_p, Hoerner,
    junction and cylinder C_d, loads, Cp and Ct, are the functions' formulas (the text, not a
    copy of it)."""
    import openpyxl
    from openpyxl import Workbook

    from bem_sheet.hawt.element import inplane_force_coefficient, normal_force_coefficient
    from bem_sheet.inputs.vawt_case import load_dmst_case
    from bem_sheet.sheets.cells import save_workbook
    from bem_sheet.sheets.dmst import SHEET, STRUT_SHEET, write_dmst_sheet

    def sheet(rotor, tsr, name):
        wb = Workbook()
        wb.remove(wb.active)
        path = save_workbook(wb, tmp_path / name, write_dmst_sheet(wb, rotor, tsr), force=True)
        return openpyxl.load_workbook(path)

    def row_of(ws, first_label, start=1):
        head = next(r for r in ws.iter_rows(min_row=start, max_row=ws.max_row)
                    if r[0].value == first_label)
        return head[0].row, {c.value: c.column_letter for c in head if c.value}

    wb = sheet(load_dmst_case("sandia_5m"), 5.0, "s.xlsx")
    ws = wb[SHEET]
    head, col = row_of(ws, "Side")
    r = head + 1
    a, cl, cd, al = (f"{col[k]}{r}" for k in ("Induction a (solver; input)", "C_L", "C_D",
                                               "alpha (deg) [D2]"))
    sin_a, cos_a = f"SIN(RADIANS({al}))", f"COS(RADIANS({al}))"
    assert ws[f"{col['C_T momentum [D6, D7]']}{r}"].value == "=" + momentum.streamtube_thrust.formula(
        a, "DMST_high")
    assert ws[f"{col['C_n [D4]']}{r}"].value == "=" + normal_force_coefficient.formula(
        cl, cd, sin_a, cos_a)
    assert ws[f"{col['C_t [D4]']}{r}"].value == "=" + inplane_force_coefficient.formula(
        cl, cd, sin_a, cos_a)
    (_, ref), = list(wb.defined_names["DMST_omega"].destinations)
    assert ws[ref.replace("$", "")].value == "=" + rpm_to_rad_s_formula("DMST_rpm")

    def disc_formulas(ws, r, off=None):
        k = {key: f"{col[label]}{r}" for key, label in (
            ("a", "Induction a (solver; input)"), ("vin", "V entering the disc (m/s) [D8]"),
            ("vu", "V at the disc (1-a) V_in (m/s)"), ("wt", "W_t (m/s) [D1]"),
            ("wn", "W_n (m/s) [D1]"), ("w", "W (m/s) [D2]"), ("alpha", "alpha (deg) [D2]"),
            ("cn", "C_n [D4]"), ("ct", "C_t [D4]"), ("ctb", "C_T blade [D5]"),
            ("q", "Torque of the disc (N m) [D10]"))}
        sin_t, cos_t = (f"{fn}(RADIANS({col['Azimuth theta (deg)']}{r}))" for fn in ("SIN", "COS"))
        want = {
            "vu": disc.disc_velocity.formula(k["a"], k["vin"]),
            "wt": disc.tangential_velocity.formula("DMST_omega", "DMST_R", k["vu"], sin_t),
            "wn": disc.normal_velocity.formula(k["vu"], cos_t, omega="DMST_omega", offset=off),
            "w": disc.relative_speed.formula(k["wt"], k["wn"]),
            "alpha": f"DEGREES({disc.flow_angle.formula(k['wt'], k['wn'])})",
            "ctb": disc.blade_thrust_coefficient.formula(
                "DMST_B", "DMST_c", "DMST_R", k["w"], k["vin"], k["cn"], k["ct"], sin_t, cos_t),
            "q": disc.disc_torque.formula("DMST_B", "DMST_dtheta", "DMST_rho", k["w"], "DMST_c",
                                          "DMST_dz", k["ct"], "DMST_R", k["cn"], off)}
        for key, text in want.items():
            assert ws[k[key]].value == "=" + text, key
        return k

    disc_formulas(ws, r)
    (_, ref), = list(wb.defined_names["DMST_Cp_slice"].destinations)
    assert ws[ref.replace("$", "")].value == "=" + disc.area_power_coefficient.formula(
        "DMST_P", "DMST_rho", "DMST_V", "(2*DMST_R*DMST_dz)")
    down = next(c.row for c in ws[col["Side"]] if c.value == "downwind")
    k = disc_formulas(ws, down)
    assert ws[k["vin"]].value == "=" + disc.wake_velocity.formula(a, "DMST_V")
    mounted = sheet(load_dmst_case("unh_rvat").with_values(streamtubes=4, mount_fraction=0.4),
                    2.0, "m.xlsx")[SHEET]
    disc_formulas(mounted, r, "DMST_off")

    def load_formulas(ws, r, radius=None, junction=False):
        k = {key: f"{col[label]}{r}" for key, label in (
            ("theta", "Azimuth theta (deg)"), ("v", "V at the strut: the disc's (1-a) V_in (m/s)"),
            ("r", "r (m)"), ("dr", "dr (m): Gauss-Legendre weight"), ("wt", "W_t (m/s) [ST1]"),
            ("ws", "W_s (m/s) [ST1]"), ("w", "W (m/s) [ST2]"), ("p", "Flow path p/c"),
            ("cd", "C_d [ST6, ST7, ST8]"), ("d", "Drag D (N) [ST3]"), ("q", "Torque (N m) [ST9]"),
            ("fx", "Streamwise force (N) [ST10]"))}
        sin_t = f"SIN(RADIANS({k['theta']}))"
        rr = radius or k["r"]
        want = {"wt": disc.tangential_velocity.formula("DMST_omega", rr, k["v"], sin_t),
                "ws": disc.normal_velocity.formula(k["v"], f"COS(RADIANS({k['theta']}))"),
                "w": disc.relative_speed.formula(k["wt"], k["ws"]),
                "d": (struts.junction_drag_force.formula("DMST_rho", k["cd"], "DMST_S1_c", k["w"])
                      if junction else struts.foil_strut_drag.formula("DMST_rho", k["cd"],
                                                                      "DMST_S1_c", k["w"],
                                                                      k["dr"])),
                "q": struts.strut_torque.formula(rr, k["d"], k["wt"], k["w"]),
                "fx": struts.strut_streamwise_force.formula(k["d"], k["v"], "DMST_omega", rr,
                                                            sin_t, k["w"])}
        if not junction:
            want["p"] = struts.flow_path_ratio.formula(k["w"], k["wt"], "DMST_S1_L/DMST_S1_c")
        for key, text in want.items():
            assert ws[k[key]].value == "=" + text, key
        return k

    rvat = load_dmst_case("unh_rvat")
    book = sheet(rvat.with_values(streamtubes=4), 2.0, "r.xlsx")
    ws = book[STRUT_SHEET]
    for name, fn, load in (("DMST_Cp_struts", disc.area_power_coefficient, "DMST_Ps"),
                           ("DMST_Ct_struts", disc.area_thrust_coefficient, "DMST_Fs")):
        (_, ref), = list(book.defined_names[name].destinations)
        assert ws[ref.replace("$", "")].value == "=" + fn.formula(load, "DMST_rho", "DMST_V",
                                                                  "DMST_A")
    head, col = row_of(ws, "Side")
    r = head + 1
    c = {k: f"{col[label]}{r}" for k, label in (
        ("rep", "Re_p = Re p/c"), ("tp", "t_p = (t/c) / (p/c)"), ("cdl", "C_d laminar [ST4]"),
        ("cdt", "C_d turbulent [ST5]"), ("f", "Blend F [ST6]"), ("cd", "C_d [ST6, ST7, ST8]"))}
    assert ws[c["rep"]].value == "=" + struts.path_reynolds_number.formula(
        f"{col['Re = W c_s / nu']}{r}", f"{col['Flow path p/c']}{r}")
    assert ws[c["tp"]].value == "=" + struts.path_thickness_ratio.formula(
        "DMST_S1_tc", f"{col['Flow path p/c']}{r}")
    assert ws[c["cdl"]].value == "=" + struts.hoerner_laminar_cd.formula(c["rep"], c["tp"])
    assert ws[c["cdt"]].value == "=" + struts.hoerner_turbulent_cd.formula(c["rep"], c["tp"])
    assert ws[c["f"]].value == "=" + struts.hoerner_blend_weight.formula(c["rep"],
                                                                         "DMST_S1_rec")
    assert ws[c["cd"]].value == "=" + struts.hoerner_blended_cd.formula(c["cdl"], c["cdt"],
                                                                        c["f"])
    load_formulas(ws, r)
    load_formulas(ws, next(c.row for c in ws[col["Element"]] if c.value == "junction"),
                  "DMST_R", junction=True)
    _, icol = row_of(ws, "Strut")
    assert ws[f"{icol['Junction C_dj [ST8]']}5"].value == "=" + struts.junction_cd.formula(
        "DMST_S1_tc", "DMST_tb")

    cyl = rvat.with_values(streamtubes=4, struts=(struts.Strut(
        section="cylinder", diameter_m=0.02, inner_radius_m=0.05),))
    ws = sheet(cyl, 2.0, "c.xlsx")[STRUT_SHEET]
    head, col = row_of(ws, "Side")
    r = head + 1
    assert ws[f"{col['C_d [ST6, ST7, ST8]']}{r}"].value == "=" + struts.cylinder_cd.formula(
        f"{col['Re = W c_s / nu']}{r}")
    k = {key: f"{col[label]}{r}" for key, label in (
        ("cd", "C_d [ST6, ST7, ST8]"), ("wt", "W_t (m/s) [ST1]"), ("dr", "dr (m): Gauss-Legendre weight"),
        ("d", "Drag D (N) [ST3]"), ("r", "r (m)"), ("theta", "Azimuth theta (deg)"))}
    assert ws[f"{col['Drag D (N) [ST3]']}{r}"].value == "=" + struts.cross_flow_drag.formula(
        "DMST_rho", k["cd"], "DMST_S1_c", k["wt"], k["dr"])
    assert ws[f"{col['Torque (N m) [ST9]']}{r}"].value == "=" + struts.cross_flow_torque.formula(
        k["r"], k["d"])
    assert ws[f"{col['Streamwise force (N) [ST10]']}{r}"].value == (
        "=" + struts.cross_flow_streamwise_force.formula(k["d"], f"SIN(RADIANS({k['theta']}))"))


def test_dmst_sheet_totals_are_the_engines_sums():
    """The cached slice Cp (D11) and the struts' torque, force, Cp and Ct (ST11) are the
    engine's sums to the last bit: sandia_5m's slice Cp is the engine's Cp of the equatorial
    slice, and unh_rvat's struts' Q_s and F_s give the engine's strut_cp and strut_ct."""
    from openpyxl import Workbook

    from bem_sheet.inputs.vawt_case import load_dmst_case
    from bem_sheet.sheets.dmst import equator_rotor, write_dmst_sheet
    from bem_sheet.vawt.dmst import dmst

    def cached(rotor, tsr):
        wb = Workbook()
        wb.remove(wb.active)
        writers = write_dmst_sheet(wb, rotor, tsr)
        values = {}
        for name in ("DMST_Cp_slice", "DMST_Qs", "DMST_Fs"):
            if name in wb.defined_names:
                (title, ref), = list(wb.defined_names[name].destinations)
                w = next(w for w in writers if w.title == title)
                values[name] = w.cached[ref.replace("$", "")]
        return values

    sandia = load_dmst_case("sandia_5m")
    assert cached(sandia, 5.0)["DMST_Cp_slice"] == dmst(equator_rotor(sandia), [5.0]).curve.cp[0]
    rvat = load_dmst_case("unh_rvat").with_values(streamtubes=4)
    eq = equator_rotor(rvat)
    got, curve = cached(rvat, 2.0), dmst(eq, [2.0]).curve.iloc[0]
    rho, V, A = eq.air_density_kg_m3, float(curve.wind_speed_m_s), eq.swept_area_m2
    assert disc.area_power_coefficient(float(eq.omega_at(2.0)) * got["DMST_Qs"], rho, V, A) == \
        curve.strut_cp
    assert disc.area_thrust_coefficient(got["DMST_Fs"], rho, V, A) == curve.strut_ct


def test_dmst_sheet_lookup_helpers_are_the_engines_lookup():
    """The disc rows' wrapped alpha, MATCH row and block and their weights (cached) are the
    engine's polar lookup (ReynoldsPolars.lookup_weights, 1-based) at each tube's alpha and
    Re, as are C_L and C_D (ReynoldsPolars.coefficients)."""
    from openpyxl import Workbook

    from bem_sheet.inputs.vawt_case import load_dmst_case
    from bem_sheet.sheets.dmst import COLUMNS, equator_rotor, write_dmst_sheet
    from bem_sheet.vawt.dmst import dmst

    rotor = load_dmst_case("unh_rvat").with_values(streamtubes=6)
    eq = equator_rotor(rotor)
    wb = Workbook()
    wb.remove(wb.active)
    w = write_dmst_sheet(wb, rotor, 2.5)[1]
    tubes = dmst(eq, [2.5]).tubes
    look = eq.polars.lookup_weights(tubes.alpha_deg.to_numpy(), tubes.Re.to_numpy())
    col = {key: i + 1 for i, (key, _) in enumerate(COLUMNS)}
    for n in range(len(tubes)):
        got = {key: w.cached[w.ref(10 + n, col[key])] for key in ("aw", "k", "u", "lnre", "i",
                                                                  "t", "cl", "cd")}
        assert got == {"aw": look.alpha_deg[n], "k": look.j[n] + 1, "u": look.u[n],
                       "lnre": look.log_reynolds[n], "i": look.i[n] + 1, "t": look.t[n],
                       "cl": tubes.cl[n], "cd": tubes.cd[n]}


def test_dmst_sheets_write_the_lookups_formulas(tmp_path):
    """The VAWT DMST sheet's Re, lookup angle (wrapped on a full circle, clipped on a cut
    table, shifted by pitch and flow curvature), MATCH rows, weights, ln Re and the bilinear
    C_L and C_D, and the struts sheet's Re (a foil's W c_s / nu, a cylinder's |W_t| c_s / nu),
    are the lookup functions' formulas (model/reynolds_polars.py), not copies of them."""
    import dataclasses

    import openpyxl
    from openpyxl import Workbook

    from bem_sheet.inputs.vawt_case import load_dmst_case
    from bem_sheet.sheets.cells import save_workbook
    from bem_sheet.sheets.dmst import COLUMNS, SHEET, STRUT_SHEET, write_dmst_sheet
    from bem_sheet.sheets.dmst_struts import STRUT_COLUMNS

    def book(rotor, tsr, name):
        wb = Workbook()
        wb.remove(wb.active)
        return openpyxl.load_workbook(save_workbook(wb, tmp_path / name,
                                                    write_dmst_sheet(wb, rotor, tsr), force=True))

    letter = {key: openpyxl.utils.get_column_letter(i + 1) for i, (key, _) in enumerate(COLUMNS)}
    sandia = load_dmst_case("sandia_5m")
    p = sandia.polars
    keep = (p.alpha_deg >= -4) & (p.alpha_deg <= 4)
    short = dataclasses.replace(sandia, polars=dataclasses.replace(
        p, alpha_deg=p.alpha_deg[keep], cl=p.cl[:, keep], cd=p.cd[:, keep]))
    rvat = load_dmst_case("unh_rvat").with_values(streamtubes=4)
    curved = rvat.with_values(flow_curvature="migliore", preset_pitch_deg=2.0)
    for rotor, name in ((sandia, "s.xlsx"), (short, "short.xlsx"), (curved, "curved.xlsx")):
        ws = book(rotor, 2.0, name)[SHEET]
        n_a, n_re = rotor.polars.alpha_deg.size, rotor.polars.reynolds.size
        for row in (10, 11 + rotor.streamtubes // 2):  # an upwind and a downwind disc
            c = {key: f"{col}{row}" for key, col in letter.items()}
            shifted = f"{c['alpha']}+DEGREES(DMST_shift)" if rotor is curved else c["alpha"]

            def corner(tab, k, i):
                return f"INDEX({tab},{k},{i})"

            want = {
                "re": rp.reynolds_number.formula(c["w"], "DMST_c", "DMST_nu"),
                "aw": rp.lookup_angle.formula(shifted, "INDEX(DMST_alpha,1)",
                                              f"INDEX(DMST_alpha,{n_a})",
                                              rotor.polars.full_circle),
                "k": lookup.bracket_index.formula(c["aw"], "DMST_alpha", n_a),
                "u": lookup.interpolation_weight.formula(c["aw"], f"INDEX(DMST_alpha,{c['k']})",
                                                     f"INDEX(DMST_alpha,{c['k']}+1)"),
                "lnre": lookup.clamp_to_table.formula(f"LN({c['re']})", "INDEX(DMST_lnRe,1,1)",
                                                  f"INDEX(DMST_lnRe,1,{n_re})"),
                "i": lookup.bracket_index.formula(c["lnre"], "DMST_lnRe", n_re),
                "t": lookup.interpolation_weight.formula(c["lnre"], f"INDEX(DMST_lnRe,1,{c['i']})",
                                                     f"INDEX(DMST_lnRe,1,{c['i']}+1)")}
            for key, tab in (("cl", "DMST_CL"), ("cd", "DMST_CD")):
                k, i = c["k"], c["i"]
                want[key] = rp.bilinear_interpolation.formula(
                    corner(tab, k, i), corner(tab, f"{k}+1", i), corner(tab, k, f"{i}+1"),
                    corner(tab, f"{k}+1", f"{i}+1"), c["u"], c["t"])
            for key, text in want.items():
                assert ws[c[key]].value == "=" + text, (name, key)
        if rotor is short:
            assert ws[f"{letter['aw']}10"].value.startswith("=MAX(INDEX(DMST_alpha,1)")
    from bem_sheet.vawt.curvature import lookup_shift

    wb = book(curved, 2.0, "curved.xlsx")
    (title, ref), = list(wb.defined_names["DMST_shift"].destinations)
    assert wb[title][ref.replace("$", "")].value == (
        '=-RADIANS(DMST_pitch)+IF(DMST_fc="migliore",'
        f'{lookup_shift.formula("DMST_c/DMST_R", "DMST_mount")},0)')
    scol = {key: openpyxl.utils.get_column_letter(i + 1)
            for i, (key, _) in enumerate(STRUT_COLUMNS)}
    cyl = rvat.with_values(struts=(struts.Strut(section="cylinder", diameter_m=0.02,
                                                inner_radius_m=0.05),))
    for rotor, name, speed in ((rvat, "foil.xlsx", "w"), (cyl, "cyl.xlsx", "wt")):
        ws = book(rotor, 2.0, name)[STRUT_SHEET]
        head = next(r[0].row for r in ws.iter_rows() if r[0].value == "Side")
        for row in (head + 1, head + 2):
            w = f"{scol[speed]}{row}"
            want = rp.reynolds_number.formula(w if speed == "w" else f"ABS({w})", "DMST_S1_c",
                                              "DMST_nu")
            assert ws[f"{scol['re']}{row}"].value == "=" + want, name
