"""Exact gradients of a solve (bem_sheet.hawt.gradients; docs/theory.md section 10).

Checked against two independent results: CCBlade's analytic derivatives (wisdem, Tapenade
plus implicit differentiation; stored in tests/data/ccblade_gradients.json by
benchmarks/make_ccblade_gradients.py) and central differences of bem_sheet's own solve.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import bem_sheet
from bem_sheet.hawt import rotor
from bem_sheet.hawt.gradients import (
    OUTPUTS,
    SCALAR_VARIABLES,
    SPAN_OUTPUTS,
    STATION_VARIABLES,
    point_gradients,
)
from bem_sheet.inputs.case import load_case

DATA = Path(__file__).parent / "data"
ROOT_TEMPLATES = Path(__file__).resolve().parents[1] / "templates"
TOTALS = ("thrust_N", "torque_Nm", "power_W", "cp", "ct", "cq")


def operating(case, tsr=(4.0, 7.5, 10.0), V=10.0, pitch=0.0):
    tsr = np.asarray(tsr, float)
    Vs = np.full(tsr.size, V)
    return Vs, tsr * Vs / case.rotor.tip_radius_m, np.full(tsr.size, pitch)


def totals(case, V, om, pitch):
    T, Q, _ = rotor.point_loads(case, V, om, pitch)
    t = rotor.rotor_totals(case, V, om, T, Q)
    return {k: np.asarray(t[k], float) for k in TOTALS}


def perturbed(case, var, delta, V, om, pitch, j=None):
    """(case, V, omega, pitch) with one variable moved by delta (the sector count held at the
    one the derivative is of: 4 where tilt, yaw or shear make the flow azimuth-dependent)."""
    sectors = 4 if var in ("tilt_deg", "yaw_deg", "shear_exponent") and case.sectors == 1 \
        else case.sectors
    model = replace(case.model, sectors=sectors if case.model.sectors is None and sectors > 1
                    else case.model.sectors)
    if var in STATION_VARIABLES:
        arr = getattr(case.blade, var).copy()
        arr[j] += delta
        return replace(case, blade=replace(case.blade, **{var: arr})), V, om, pitch
    if var == "pitch_deg":
        return case, V, om, pitch + delta
    if var == "wind_speed_m_s":
        return case, V + delta, om, pitch
    if var == "rotor_speed_rpm":
        return case, V, om + delta * math.pi / 30.0, pitch
    if var in ("precone_deg", "tilt_deg", "tip_radius_m", "hub_radius_m"):
        rot = replace(case.rotor, **{var: getattr(case.rotor, var) + delta})
        return replace(case, rotor=rot, model=model), V, om, pitch
    op = replace(case.operating, **{var: getattr(case.operating, var) + delta})
    return replace(case, operating=op, model=model), V, om, pitch


STEP = {"chord_m": 1e-5, "twist_deg": 1e-4, "r_m": 1e-5, "pitch_deg": 1e-4,
        "rotor_speed_rpm": 1e-4, "wind_speed_m_s": 1e-4, "precone_deg": 1e-4, "tilt_deg": 1e-4,
        "yaw_deg": 1e-4, "tip_radius_m": 1e-4, "hub_radius_m": 1e-5, "shear_exponent": 1e-4}


def central(case, var, V, om, pitch, j=None, h=None):
    h = STEP[var] if h is None else h
    a = totals(*perturbed(case, var, h, V, om, pitch, j))
    b = totals(*perturbed(case, var, -h, V, om, pitch, j))
    return {k: (a[k] - b[k]) / (2 * h) for k in TOTALS}


def check_against_central(case, V, om, pitch, variables=None, rtol=1e-5, stations=None):
    """Every output's gradient against central differences: the error relative to the
    largest magnitude of that derivative (over the points and stations) or, where the
    derivative is zero (to the differences' noise), to 1e-6 of the output per unit of the variable."""
    pg = point_gradients(case, V, om, pitch)
    assert pg.converged.all()
    assert pg.chain_mismatch < 1e-12  # the dual evaluation is the solver's chain
    worst = {}
    for var in variables or (*SCALAR_VARIABLES, *STATION_VARIABLES):
        if var == "shear_exponent" and case.rotor.hub_height_m is None:
            continue
        cols = [None] if var in SCALAR_VARIABLES else (
            stations if stations is not None else range(case.blade.sections))
        for j in cols:
            fd = central(case, var, V, om, pitch, j)
            fd_small = None
            for o in TOTALS:
                g = pg.gradients[o][var] if j is None else pg.gradients[o][var][:, j]
                full = np.abs(pg.gradients[o][var]).max()
                scale = max(full, 1e-4 * np.abs(pg.values[o]).max())
                err = np.abs(g - fd[o]) / scale
                if err.max() > rtol:  # a polar node or a window's corner within h: h / 10
                    fd_small = fd_small or central(case, var, V, om, pitch, j, STEP[var] / 10)
                    err = np.minimum(err, np.abs(g - fd_small[o]) / scale)
                worst[(var, o)] = max(worst.get((var, o), 0.0), float(err.max()))
    bad = {k: v for k, v in worst.items() if v > rtol}
    assert not bad, bad
    return pg


@pytest.fixture(scope="module")
def flat():
    return load_case("nrel5mw_flat")


def test_interface(flat):
    V, om, pitch = operating(flat)
    pg = point_gradients(flat, V, om, pitch)
    n, st = V.size, flat.blade.sections
    assert set(pg.gradients) == set(OUTPUTS) | set(SPAN_OUTPUTS)
    for o in OUTPUTS:
        assert pg.values[o].shape == (n,)
        for v in SCALAR_VARIABLES:
            assert pg.gradients[o][v].shape == (n,)
        for v in STATION_VARIABLES:
            assert pg.gradients[o][v].shape == (n, st)
    for o in SPAN_OUTPUTS:
        assert pg.values[o].shape == (n, st)
        assert set(pg.gradients[o]) == set(STATION_VARIABLES)
    # the values are point_loads' and rotor_totals' numbers
    T, Q, bad = rotor.point_loads(flat, V, om, pitch)
    np.testing.assert_array_equal(pg.values["thrust_N"], T)
    np.testing.assert_array_equal(pg.values["torque_Nm"], Q)
    assert (bad == 0).all() and pg.converged.all()
    # the dual evaluation at the roots reproduces the solver's loads (rounding only)
    assert pg.chain_mismatch < 1e-12
    # cp = P / (q A V): its derivative in V by the quotient rule, a second route
    dyn = 0.5 * flat.operating.air_density_kg_m3 * math.pi * flat.rotor.tip_radius_m ** 2 * V ** 2
    np.testing.assert_allclose(
        pg.gradients["cp"]["wind_speed_m_s"],
        pg.gradients["power_W"]["wind_speed_m_s"] / (dyn * V) - 3 * pg.values["cp"] / V,
        rtol=1e-12)


def test_flat_against_central_differences(flat):
    V, om, pitch = operating(flat)
    pg = check_against_central(flat, V, om, pitch)
    # at the flat rotor the precone, tilt and yaw derivatives of the totals vanish
    for v in ("precone_deg", "tilt_deg", "yaw_deg"):
        assert np.abs(pg.gradients["power_W"][v]).max() < 1e-9 * pg.values["power_W"].max()


def test_coned_tilted_yawed_sheared_against_central_differences():
    case = load_case("nrel5mw").with_overrides(yaw_deg=10.0, shear_exponent=0.2)
    assert case.sectors == 4 and case.rotor.precone_deg > 0 and case.rotor.tilt_deg > 0
    V, om, pitch = operating(case, pitch=1.0)
    check_against_central(case, V, om, pitch)


@pytest.mark.parametrize("overrides", [
    {"high_induction": "glauert"}, {"high_induction": "spera"}, {"high_induction": "none"},
    {"tip_loss": False, "hub_loss": False, "tangential_induction": False},
    {"integration": "midpoint"},
    {"skew_correction": "pitt-peters", "yaw_deg": 15.0},
    {"skew_momentum": True, "yaw_deg": 20.0},
    {"stall_delay": "snel"}, {"stall_delay": "du-selig"},
    {"stall_delay": "chaviaropoulos-hansen", "skew_correction": "pitt-peters"},
])
def test_corrections_against_central_differences(overrides):
    case = load_case("nrel5mw").with_overrides(**overrides)
    V, om, pitch = operating(case, tsr=(5.0, 9.0))
    check_against_central(case, V, om, pitch, stations=(0, 5, 8, 16))


def test_nominal_airfoil_viterna_against_central_differences():
    case = load_case("swift_example1").with_overrides(
        tip_loss=True, high_induction="glauert", tangential_induction=True, post_stall="viterna",
        aspect_ratio=10.0)
    V, om, pitch = operating(case, tsr=(3.0, 6.0, 9.0))
    check_against_central(case, V, om, pitch)


def test_solve_and_sweep_agree(flat):
    case = load_case("nrel5mw")
    res = rotor.solve(case, derivatives=True)
    df = rotor.sweep(case, tsr=[case.tip_speed_ratio, 6.0], derivatives=True)
    plain = rotor.sweep(case, tsr=[case.tip_speed_ratio, 6.0])
    np.testing.assert_array_equal(df["power_W"], plain["power_W"])
    g = df.attrs["gradients"]
    for o in OUTPUTS:
        for v in SCALAR_VARIABLES:
            assert isinstance(res.gradients[o][v], float)
            np.testing.assert_allclose(res.gradients[o][v], g[o][v][0], rtol=1e-9,
                                       atol=1e-12 * abs(g[o][v]).max())
        for v in STATION_VARIABLES:
            assert res.gradients[o][v].shape == (case.blade.sections,)
            np.testing.assert_allclose(res.gradients[o][v], g[o][v][0], rtol=1e-9,
                                       atol=1e-12 * abs(g[o][v]).max())
    assert rotor.solve(case).gradients is None
    assert "gradients" not in plain.attrs


@pytest.mark.parametrize("name", ["nrel5mw_flat", "nrel5mw"])
def test_span_outputs(name):
    """d(load per span at station j)/d(variable at station j), against central differences
    of the solver's own per-span loads (Table 2; averaged over the sectors on the coned,
    tilted rotor)."""
    case = load_case(name)
    V, om, pitch = operating(case)
    pg = point_gradients(case, V, om, pitch)
    n_st = case.blade.sections

    def span(c):
        res = [rotor.solve(c, wind_speed_m_s=v, omega_rad_s=o, pitch_deg=p)
               for v, o, p in zip(V, om, pitch, strict=True)]
        return tuple(np.array([r.table2[col].to_numpy().reshape(-1, n_st).mean(axis=0)
                               for r in res])
                     for col in ("thrust_per_span_N_m", "torque_per_span_Nm_m"))

    t0, q0 = span(case)
    np.testing.assert_allclose(pg.values["thrust_per_span_N_m"], t0, rtol=1e-10)
    np.testing.assert_allclose(pg.values["torque_per_span_Nm_m"], q0, rtol=1e-10)
    for var in STATION_VARIABLES:
        for j in (0, 6, 12, 16):
            h = STEP[var]
            tp, qp = span(perturbed(case, var, h, V, om, pitch, j)[0])
            tm, qm = span(perturbed(case, var, -h, V, om, pitch, j)[0])
            for out, fd in (("thrust_per_span_N_m", (tp - tm)[:, j] / (2 * h)),
                            ("torque_per_span_Nm_m", (qp - qm)[:, j] / (2 * h))):
                g = pg.gradients[out][var][:, j]
                scale = np.abs(pg.gradients[out][var]).max()
                assert np.max(np.abs(g - fd)) < 1e-5 * scale, (var, j, out, g, fd)


def test_polar_slope_at_a_node_is_the_segment_above(flat):
    """At a table node the derivative is the slope of the segment above it (right-hand)."""
    from bem_sheet.hawt.gradient_polar import polar_duals
    from bem_sheet.numerics.dual import Dual
    airfoils = flat.solver_airfoils
    k = 5
    af = airfoils.airfoils[k]
    i = int(np.searchsorted(af.alpha_deg, 4.0))
    node, above, below = af.alpha_deg[i], af.alpha_deg[i + 1], af.alpha_deg[i - 1]
    flags = {"node": False, "clamped": False}
    cl, cd = polar_duals(airfoils, Dual.seed(np.array([node]), 0, 1), np.array([k]), flags)
    right = (af.cl[i + 1] - af.cl[i]) / (above - node)
    left = (af.cl[i] - af.cl[i - 1]) / (node - below)
    assert right != left
    assert cl.d[0, 0] == pytest.approx(right, rel=1e-12)
    assert cd.d[0, 0] == pytest.approx((af.cd[i + 1] - af.cd[i]) / (above - node), rel=1e-12)
    assert cl.v[0] == af.cl[i] and flags["node"]


def test_kink_note_near_a_table_node(flat):
    """A point whose element sits on a polar node (to 1e-10 deg) says so in the notes."""
    V, om, pitch = operating(flat, tsr=(7.5,))
    assert not any("table node" in n for n in point_gradients(flat, V, om, pitch).notes)
    j = 10

    def alpha_at(p):
        return rotor.run_solver(flat, rotor.build_problem(flat, V, om, p)).state.alpha_deg[j]

    af = flat.solver_airfoils.airfoils[flat.blade.airfoil_index[j]]
    a0 = alpha_at(pitch)
    node = af.alpha_deg[np.argmin(np.abs(af.alpha_deg - a0))]
    p0, p1 = pitch, pitch + 0.01
    f0, f1 = a0 - node, alpha_at(p1) - node
    for _ in range(30):  # secant steps on the pitch (alpha is linear in it between nodes)
        if abs(f1) < 1e-10 or f1 == f0:
            break
        p0, p1, f0 = p1, p1 - f1 * (p1 - p0) / (f1 - f0), f1
        f1 = alpha_at(p1) - node
    assert abs(f1) < 1e-10
    notes = point_gradients(flat, V, om, p1).notes
    assert any("table node" in n and "right-hand" in n for n in notes), notes


def test_fixed_point_solver_gives_the_same_gradients():
    case = load_case("nrel5mw_flat")
    a = rotor.solve(case, derivatives=True)
    b = rotor.solve(case, derivatives=True, solver="fixed-point")
    for o in ("power_W", "thrust_N"):
        for v in ("pitch_deg", "chord_m", "twist_deg", "r_m", "wind_speed_m_s"):
            np.testing.assert_allclose(b.gradients[o][v], a.gradients[o][v], rtol=1e-6,
                                       atol=1e-6 * np.abs(a.gradients[o][v]).max())


CCBLADE = DATA / "ccblade_gradients.json"
#: Derivatives CCBlade defines otherwise on a rotor it solves in one sector: its tilt, yaw and
#: shear derivatives are those of the single sector at azimuth 0 (and its shear uses a hub
#: height of its own default); bem_sheet's are those of the 4-sector average the rotor
#: becomes once they leave zero (docs/theory.md eq. 10.10). Compared on the 4-sector set.
ONE_SECTOR_ONLY = ("tilt_deg", "yaw_deg", "shear_exponent")


@pytest.mark.parametrize("name", ["flat", "coned", "tilted"])
def test_against_ccblade(name):
    """CCBlade's analytic derivatives (tests/data/ccblade_gradients.json, made by
    benchmarks/make_ccblade_gradients.py with wisdem): the flat NREL 5-MW at TSR 4, 7.5 and
    10 (10 m/s, pitch 0), the same with 2.5 deg precone, and the bundled NREL 5-MW (precone,
    tilt) with 10 deg yaw and shear 0.2 in 4 sectors: every output, every variable CCBlade
    has, to 1e-6 of the largest magnitude of that derivative."""
    ref = json.loads(CCBLADE.read_text())["sets"][name]
    case = load_case(ref["case"]).with_overrides(**ref["overrides"])
    V, om, pitch = (np.array(ref["V"]), np.array(ref["rpm"]) * math.pi / 30, np.array(ref["pitch"]))
    pg = point_gradients(case, V, om, pitch)
    for o, v in ref["values"].items():
        np.testing.assert_allclose(pg.values[o], v, rtol=1e-9)
    checked = 0
    for o, per in ref["gradients"].items():
        for v, g in per.items():
            if case.sectors == 1 and v in ONE_SECTOR_ONLY:
                continue
            g = np.asarray(g)
            scale = max(np.abs(g).max(), 1e-9 * np.abs(pg.values[o]).max())
            err = np.max(np.abs(pg.gradients[o][v] - g)) / scale
            assert err < 1e-6, (o, v, err)
            checked += 1
    assert checked >= 6 * 9


def test_viterna_aspect_ratio_of_the_blade_against_central_differences(viterna_cases):
    """Without model.aspect_ratio the Viterna extension uses the blade's span / mean chord,
    so past stall every chord and radius (and R, R_hub) moves every element's polar (eq.
    10.12): the nominal airfoil, and a table that stops short of +-180 deg, at low tip speed
    ratios where most elements are stalled."""
    nominal, table = viterna_cases
    assert not table.blade.airfoils[0].full_circle
    for case in (nominal, table):
        V, om, pitch = operating(case, tsr=(1.5, 2.5, 3.5))
        prob = rotor.build_problem(case, V, om, pitch)
        assert (rotor.run_solver(case, prob).state.alpha_deg > 20.0).mean() > 0.5  # stalled
        check_against_central(case, V, om, pitch)


def test_too_many_derivatives_refused_with_one_line():
    from bem_sheet.errors import InputError
    from bem_sheet.hawt.gradients import MAX_GRADIENT_VALUES
    case = load_case("nrel5mw_flat")
    n = MAX_GRADIENT_VALUES // 400 + 1  # 462 values per point on 17 stations
    with pytest.raises(InputError) as e:
        rotor.sweep(case, tsr=np.linspace(4.0, 9.0, n), derivatives=True)
    assert "derivatives" in str(e.value) and "\n" not in str(e.value)


def test_curved_blade_against_central_differences():
    """The IEA 15-MW deck: prebend and presweep (the weights along the arc length, eq. G9),
    precone 4 deg, tilt 6 deg, 4 sectors, 50 polars."""
    case = load_case("iea15mw")
    assert case.blade.prebend_m is not None and case.blade.presweep_m is not None
    V, om, pitch = operating(case, tsr=(6.0, 9.0), pitch=1.0)
    check_against_central(case, V, om, pitch, stations=(0, 12, 25, 37, case.blade.sections - 1))


def test_unequal_point_arrays_refused(flat):
    from bem_sheet.errors import InputError
    with pytest.raises(InputError):
        point_gradients(flat, np.array([8.0, 9.0]), np.array([1.0]), np.array([0.0, 0.0]))


def test_renamed_arguments_and_key_still_work_with_a_warning():
    """point_gradients(case, wind_speed_m_s, omega_rad_s, pitch_deg); the former keywords
    wind_speed and omega, and the former output key torque_per_span_N, warn and still
    give the same numbers."""
    case = load_case("nrel5mw_flat")
    V, om, pitch = operating(case)
    new = point_gradients(case, wind_speed_m_s=V, omega_rad_s=om, pitch_deg=pitch)
    with pytest.warns(DeprecationWarning) as caught:
        old = point_gradients(case, wind_speed=V, omega=om, pitch_deg=pitch)
    assert {str(w.message).split("renamed ")[1] for w in caught} == {"'wind_speed_m_s'",
                                                                     "'omega_rad_s'"}
    np.testing.assert_array_equal(old.values["power_W"], new.values["power_W"])
    with pytest.warns(DeprecationWarning, match="torque_per_span_Nm_m"):
        q_old = new.values["torque_per_span_N"]
    np.testing.assert_array_equal(q_old, new.values["torque_per_span_Nm_m"])
    with pytest.warns(DeprecationWarning):
        g_old = new.gradients["torque_per_span_N"]["chord_m"]
    np.testing.assert_array_equal(g_old, new.gradients["torque_per_span_Nm_m"]["chord_m"])
    assert "torque_per_span_N" not in list(new.values)  # only the new name is listed
    with pytest.raises(TypeError):
        point_gradients(case, V, om, pitch, windspeed=V)


@pytest.mark.parametrize("overrides", [{}, {"high_induction": "buhl"},
                                       {"high_induction": "glauert", "hub_loss": False}])
def test_element_partials_against_central_differences(overrides):
    """element_chain.element_partials (the Jacobian sheet's partials) against central
    differences of the kernel's own residual and loads in phi, theta and chord."""
    from bem_sheet.hawt import element_chain, kernel
    from bem_sheet.hawt.problem import build_problem
    case = load_case("nrel5mw_flat").with_overrides(**overrides) if overrides else \
        load_case("nrel5mw_flat")
    V, om, pitch = operating(case, tsr=(5.0, 8.0))
    p = build_problem(case, V, om, pitch)
    phi = np.full(p.size, 0.3) + 0.2 * np.linspace(0.0, 1.0, p.size)
    rho = case.operating.air_density_kg_m3
    got = element_chain.element_partials(p, phi, rho)

    def quantities(phi_, prob):
        R = kernel.residual(phi_, prob)
        st = kernel.element_quantities(phi_, prob)
        inv = kernel.residual_parts(st, phi_, prob)[0] / st["sin"]
        return {"R": R, "k": st["k"], "F": st["F"], "cn": st["cn"], "inv": inv}

    h = 1e-6
    up, dn = quantities(phi + h, p), quantities(phi - h, p)
    for name in ("R", "k", "F", "cn", "inv"):
        np.testing.assert_allclose(got[name]["value"], quantities(phi, p)[name], rtol=1e-12)
        fd = (up[name] - dn[name]) / (2 * h)
        np.testing.assert_allclose(got[name]["phi"], fd, rtol=2e-6, atol=1e-7 * np.max(np.abs(fd)))
    for var, dx in (("theta", 1e-5), ("chord", 1e-6)):
        def moved(sign, var=var, dx=dx):
            q = replace(p, twist_deg=p.twist_deg + sign * dx) if var == "theta" else \
                replace(p, chord=p.chord + sign * dx)
            return quantities(phi, q)
        fd = (moved(1)["R"] - moved(-1)["R"]) / (2 * dx)
        np.testing.assert_allclose(got["R"][var], fd, rtol=2e-6, atol=1e-7 * np.max(np.abs(fd)))


@pytest.mark.parametrize("alpha_deg", [0.0, 360.0, -360.0, 1e-300, -1e-300, 5.0, -5.0, 20.0, -20.0,
                                       120.0, -120.0])
def test_nominal_viterna_slope_at_zero_angle_of_attack(alpha_deg):
    """dC_L/dalpha of the nominal airfoil with Viterna: the pre-stall slope 0.9 * 2 pi per rad
    at and near alpha = 0 (np.absolute's derivative there is 0), and a central difference of
    NominalAirfoil.coefficients elsewhere."""
    from bem_sheet.hawt.gradient_polar import nominal_duals
    from bem_sheet.model.airfoil import NOMINAL_LIFT_SLOPE_PER_RAD, NominalAirfoil
    from bem_sheet.numerics.dual import Dual

    af = NominalAirfoil(post_stall=True, aspect_ratio=12.0)
    cl, cd = nominal_duals(af, Dual.seed(np.array([alpha_deg]), 0, 1))
    h = 1e-6
    cl_p, cd_p = af.coefficients(np.array([alpha_deg + h]))
    cl_m, cd_m = af.coefficients(np.array([alpha_deg - h]))
    if abs(alpha_deg) % 360.0 < 1.0:
        assert cl.d[0][0] == pytest.approx(NOMINAL_LIFT_SLOPE_PER_RAD * math.pi / 180, rel=1e-12)
    assert cl.d[0][0] == pytest.approx((cl_p - cl_m)[0] / (2 * h), rel=1e-6, abs=1e-9)
    assert cd.d[0][0] == pytest.approx((cd_p - cd_m)[0] / (2 * h), rel=1e-6, abs=1e-9)
    cl_v, cd_v = af.coefficients(np.array([alpha_deg]))
    assert cl.v[0] == cl_v[0] and cd.v[0] == cd_v[0]


# --------------------------------------------------------------------------- hand-chained totals

#: Every switch of the element chain on two rotors (Swift's has no hub: no hub loss there), and
#: on the NREL 5 MW coned (2.5 deg of precone, no tilt), solved with one sector and with three.
FORM_SWITCHES = [(name, tip, hub, tang, hi)
                 for name in ("nrel5mw_flat", "swift_example1_refined")
                 for tip in (False, True) for hub in (False, True) for tang in (False, True)
                 for hi in ("none", "glauert", "buhl", "spera")
                 if not (hub and name.startswith("swift"))] + [
    (name, True, True, tang, hi) for name in ("nrel5mw_coned", "nrel5mw_coned_3_sectors")
    for tang in (False, True) for hi in ("none", "glauert", "buhl", "spera")]


def form_case(name):
    """A bundled case by name, or the NREL 5 MW's coned rotor without its tilt (one sector,
    or three)."""
    if not name.startswith("nrel5mw_coned"):
        return bem_sheet.load_case(name)
    case = bem_sheet.load_case("nrel5mw").with_overrides(tilt_deg=0.0)
    assert case.rotor.precone_deg > 0 and case.sectors == 1
    return case.with_overrides(sectors=3) if name.endswith("sectors") else case


@pytest.mark.parametrize(("case_name", "tip", "hub", "tang", "hi"), FORM_SWITCHES)
def test_hand_chained_totals_equal_the_generated_form(case_name, tip, hub, tang, hi):
    """The rotor totals' gradients as point_gradients chains them by hand (the element
    partials along the element inputs, eq. 10.1, then back to c, r, R, R_hub, V_x, V_y and
    summed with the weights' own derivatives: gradient_totals.py; the quotient rules of CP,
    CT, CQ and dR_s of the tip radius and precone: gradients._output_gradients) against the
    form generated by forward-mode numbers alone (gradient_forward.forward_gradients: every
    variable a seed, the coned geometry, the implicit step of numerics.implicit, the loads,
    weights and totals on the same duals), at random operating points under every model
    switch, on flat and coned rotors, one sector or three (benchmarks/bench_gradient_forms.py
    times the two)."""
    import zlib

    from bem_sheet.hawt.gradient_forward import FORWARD_OUTPUTS, covered, forward_gradients

    case = form_case(case_name).with_overrides(
        tip_loss=tip, hub_loss=hub, tangential_induction=tang, high_induction=hi)
    assert covered(case) is None
    rng = np.random.default_rng(zlib.crc32(repr((case_name, tip, hub, tang, hi)).encode()))
    n = 5
    V = rng.uniform(4.0, 14.0, n)
    omega = rng.uniform(3.0, 12.0, n) * V / case.rotor.tip_radius_m
    pitch = rng.uniform(-3.0, 8.0, n)
    res = point_gradients(case, V, omega, pitch)
    ok = res.converged
    assert ok.sum() >= 3
    gen = forward_gradients(case, V, omega, pitch)
    assert set(gen) == set(FORWARD_OUTPUTS) and "cq" in gen
    for out, by_var in gen.items():
        assert "precone_deg" in by_var
        # (d CQ/d precone is 0 on a coned rotor: Q and R_s^3 both go as cos^3(precone))
        floor = 1e-6 * float(np.max(np.abs(res.values[out])))
        for var, got in by_var.items():
            want = np.asarray(res.gradients[out][var])[ok]
            scale = max(float(np.max(np.abs(want))), floor, 1e-300)
            np.testing.assert_allclose(np.asarray(got)[ok], want, rtol=0, atol=1e-9 * scale,
                                       err_msg=f"{out} / {var}")


def test_generated_form_covers_every_case():
    """forward_gradients covers tilt, yaw, shear, prebend and presweep now (it refused them
    before the geometry was written once for floats and duals): the bundled decks with
    them are covered, and it runs on them (tests/test_gradient_forward.py compares it)."""
    from bem_sheet.hawt.gradient_forward import covered, forward_gradients

    for name in ("nrel5mw", "iea15mw"):
        case = bem_sheet.load_case(name)
        assert covered(case) is None
        got = forward_gradients(case, [8.0], [8.0 * 7.0 / case.rotor.tip_radius_m], [0.0])
        assert np.all(np.isfinite(got["power_W"]["tilt_deg"]))
