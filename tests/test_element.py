"""bem_sheet.hawt.element: each element equation once, its formula text and its numbers.

The expected formula texts are the ones sheets/bem.py, sheets/design.py and
sheets/jacobian.py wrote before they took them from element.py (so that switching a sheet to
the entries changes no workbook cell).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bem_sheet.hawt import element as el
from bem_sheet.numerics.dual import Dual


def test_every_entry_has_formula_and_equation():
    assert len(el.EQUATIONS) >= 20
    for name, fn in el.EQUATIONS.items():
        assert callable(fn.formula), name
        assert fn.equation, name


def test_prandtl_formulas_are_the_sheets():
    B, R, Rh, r, S = "N_blades", "R_tip", "R_hub", "B12", "SIN(RADIANS(D12))"
    tip = el.prandtl_factor.formula(el.tip_loss_exponent.formula(B, r, R, S))
    assert tip == f"2/PI()*ACOS(EXP(-{B}/2*({R}-{r})/({r}*ABS({S}))))"
    hub = el.prandtl_factor.formula(el.hub_loss_exponent.formula(B, r, Rh, S))
    assert hub == f"2/PI()*ACOS(EXP(-{B}/2*({r}-{Rh})/({Rh}*ABS({S}))))"
    # the Design sheet's
    design = el.prandtl_factor.formula(el.tip_loss_exponent.formula("Des_Blades", "B5", "Des_R_tip",
                                                                    "SIN(RADIANS(D5))"))
    assert design == "2/PI()*ACOS(EXP(-Des_Blades/2*(Des_R_tip-B5)/(B5*ABS(SIN(RADIANS(D5))))))"
    # the Jacobian sheet's dF/dphi of one factor times the other
    f, C = "(X)", "COS(RADIANS(D12))"
    text = el.prandtl_slope.formula(f, f"*(-{f})*{C}/{S}") + "*G12"
    assert text == (f"IF({f}>=50,0,2/PI()*EXP(-{f})/SQRT(1-EXP(-2*{f}))*(-{f})"
                    f"*{C}/{S})*G12")


def test_element_formulas_are_the_sheets():
    S, C = "SIN(RADIANS(D5))", "COS(RADIANS(D5))"
    assert el.normal_force_coefficient.formula("F5", "G5", S, C) == f"F5*{C}+G5*{S}"
    assert el.inplane_force_coefficient.formula("F5", "G5", S, C) == f"F5*{S}-G5*{C}"
    assert el.load_parameter.formula("J5", "H5", "K5", S) == f"J5*H5/(4*K5*{S}^2)"
    assert el.load_parameter.formula("J5", "H5", None, S) == f"J5*H5/(4*{S}^2)"
    assert el.inplane_load_parameter.formula("J5", "I5", "K5", S, C) == f"J5*I5/(4*K5*{S}*{C})"
    assert el.tangential_induction.formula("M5") == "M5/(1-M5)"
    assert el.local_solidity.formula("N_blades", "C5", "B5") == "N_blades*C5/(2*PI()*B5)"
    assert (el.inflow_angle.formula("V5", "W5", "N5", "O5")
            == "DEGREES(ATAN2(W5*(1+O5),V5*(1-N5)))")
    assert (el.basic_inflow_angle.formula("U_inf", "N5", "Omega", "B5")
            == "DEGREES(ATAN(U_inf*(1-N5)/(Omega*B5)))")
    assert el.angle_of_attack.formula("D5", "Pitch_deg", "E5") == "D5-(Pitch_deg+E5)"
    assert (el.relative_velocity.formula("U_inf", "N5", "SIN(RADIANS(D5))")
            == "U_inf*(1-N5)/SIN(RADIANS(D5))")
    assert (el.thrust_per_span.formula("N_blades", "Rho_air", "P5", "C5", "Q5", "H5")
            == "N_blades*0.5*Rho_air*P5^2*C5*Q5*H5")
    assert (el.torque_per_span.formula("N_blades", "Rho_air", "P5", "C5", "Q5", "I5", "B5")
            == "N_blades*0.5*Rho_air*P5^2*C5*Q5*I5*B5")
    assert el.ning_residual.formula(S, C, "X5", "L5", "Y5") == f"{S}*X5-{C}*(1-L5)/Y5"
    assert (el.residual_inverse_formula("B5", "K5", "N5")
            == 'IF(B5="brake",1-K5,IF(B5="momentum",1+K5,1/(1-N5)))')


def _bem_a_new(k, F, phi, hi, cells):
    """sheets/bem.py's a_new loop as it was written there."""
    f = {}
    a_new = f"{k}/(1+{k})"
    for model in reversed(el.HIGH_INDUCTION.values()):
        if model.sheet is None:
            continue
        forms = model.sheet(k, F, {key: cells.get(key, "") for key, _ in model.helpers})
        for key, _ in model.helpers:
            f[key] = forms[key]
        a_new = (f'IF(AND({hi}="{model.name}",{k}>{model.branch_formula}),{forms["a"]},'
                 f"{a_new})")
    f["a_new"] = f'IF({phi}<0,IF({k}>1,{k}/({k}-1),0),{a_new})'
    return f


def test_axial_induction_formula_is_the_sheets():
    cells = {f"glauert_b{n}": f"Z{n}" for n in range(1, 5)}
    got = el.axial_induction_formula("D5", "K5", "J5", "High_induction", cells)
    assert got == _bem_a_new("K5", "J5", "D5", "High_induction", cells)
    S = "SIN(RADIANS(D5))"
    assert el.basic_axial_induction_formula("D5", "J5", "H5", S) == (
        f"IF(D5<0,IF(J5*H5/(4*{S}^2)>1,J5*H5/(4*{S}^2)/(J5*H5/(4*{S}^2)-1),0),"
        f"1/(1+4*{S}^2/(J5*H5)))")


def test_branch_and_slope_formulas_are_the_jacobians():
    X_phi, k, F, a, hi, b = "D5", "K5", "J5", "N5", "High_induction", "B5"
    br = '"momentum"'
    for model in reversed(el.HIGH_INDUCTION.values()):
        if model.sheet is None:
            continue
        br = f'IF(AND({hi}="{model.name}",{k}>{model.branch_formula}),"{model.name}",{br})'
    assert el.branch_formula(X_phi, k, hi) == f'IF({X_phi}<=0,"brake",{br})'
    g1 = f"(2*{F}*{k}-(10/9-{F}))"
    g2 = f"MAX(2*{F}*{k}-{F}*(4/3-{F}),0)"
    g3 = f"(2*{F}*{k}-(25/9-2*{F}))"
    D = f"({g1}+SQRT({g2}))"
    h = f"(1/(2*SQRT({g2})))"
    a_s = f"((2*{F}*{k}-4/9)/{D})"
    buhl_k = (f"IF({g1}>0,2*{F}*(1-{a_s}*(1+{h}))/{D},"
              f"IF(ABS({g3})<1E-6,{F}*(1-2*{a})/{g1},"
              f"2*{F}*(1-1/(2*SQRT({g2}))-{a})/{g3}))")
    buhl_F = (f"IF({g1}>0,(2*{k}-{a_s}*((2*{k}+1)+{h}*(2*{k}-4/3+2*{F})))/{D},"
              f"IF(ABS({g3})<1E-6,({k}-{a}*(2*{k}+1))/{g1},"
              f"((2*{k}+1)-(2*{k}-4/3+2*{F})/(2*SQRT({g2}))-{a}*(2*{k}+2))/{g3}))")
    glauert_k = f"4*(1-{a})^2/((9*(1-{a})+8*({k}-1))*(1-{a})+3)"
    ac = repr(el.SPERA_AC)
    spera_k = f"(1-(1-{ac})^2/SQRT(4*{k}*(1-{ac})^2+(1-2*{ac})^2)-{a})/{k}"
    a_k = (f'IF({b}="buhl",{buhl_k},IF({b}="glauert",{glauert_k},'
           f'IF({b}="spera",{spera_k},IF({b}="brake",IF({k}>1,-1/({k}-1)^2,0),'
           f"1/(1+{k})^2))))")
    a_F = f'IF({b}="buhl",{buhl_F},0)'
    assert el.induction_slope_formulas(b, k, F, a) == (a_k, a_F)
    S, C = "SIN(RADIANS(D5))", "COS(RADIANS(D5))"
    assert (el.load_parameter_phi_slope_formula("J5", "U5*180/PI()-I5", F, S, C, k, "T5")
            == f"J5/(4*{F}*{S}^2)*(U5*180/PI()-I5)-{k}*(T5/{F}+2*{C}/{S})")
    assert (el.inplane_load_parameter_phi_slope_formula("J5", "V5*180/PI()+H5", F, S, C, "L5",
                                                        "T5")
            == f"J5/(4*{F}*{S}*{C})*(V5*180/PI()+H5)-L5*(T5/{F}+{C}/{S}-{S}/{C})")


@pytest.mark.parametrize("name", ["glauert", "buhl", "spera"])
def test_branch_slopes_are_the_derivative_of_the_branch(name):
    """Each correction's slope against a central difference of its own a(k, F)."""
    rng = np.random.default_rng(7)
    model = el.HIGH_INDUCTION[name]
    k = model.branch_k + rng.uniform(0.05, 20.0, 200)
    F = rng.uniform(0.3, 1.0, 200)
    a = model.induction(k, F)
    a_k, a_F = model.slope(k, F, a)
    h = 1e-6 * k
    fd_k = (model.induction(k + h, F) - model.induction(k - h, F)) / (2 * h)
    np.testing.assert_allclose(a_k, fd_k, rtol=1e-6, atol=1e-9)
    if a_F is not None:
        fd_F = (model.induction(k, F + 1e-7) - model.induction(k, F - 1e-7)) / 2e-7
        np.testing.assert_allclose(a_F, fd_F, rtol=1e-5, atol=1e-8)


def test_equations_run_on_dual_numbers():
    """The same definitions differentiate themselves (the derivative passes use them)."""
    s = Dual.seed(np.array([0.3, 0.5]), 0, 1)
    f = el.tip_loss_exponent(3, np.array([10.0, 20.0]), 30.0, s)
    F = el.prandtl_factor(f)
    slope = el.prandtl_slope(f.v) * f.d[0]
    np.testing.assert_allclose(F.d[0], slope, rtol=1e-12)
    k = el.load_parameter(0.05, 1.1, F, s)
    assert isinstance(k, Dual)
    a = el.momentum_induction(k)
    np.testing.assert_allclose(a.d[0], el.momentum_induction_slope(k.v) * k.d[0], rtol=1e-12)


def test_buhl_thrust_and_momentum_meet_at_the_branch_point():
    a = np.array([0.4])
    np.testing.assert_allclose(el.buhl_thrust(a), el.momentum_thrust(a), rtol=1e-15)


def test_design_sheet_formulas_are_the_sheets():
    """The Design sheet's normal force and Schmitz induction (sheets/design.py)."""
    rad, c, r = "RADIANS(D5)", "H5", "B5"
    assert (el.normal_force_coefficient.formula("Des_CL", "Des_CD", f"SIN({rad})", f"COS({rad})")
            == f"Des_CL*COS({rad})+Des_CD*SIN({rad})")
    sigma = el.local_solidity.formula("Des_Blades", c, r)
    assert (el.swift_induction.formula(sigma, f"Des_CL*COS({rad})", f"SIN({rad})")
            == f"1/(1+4*SIN({rad})^2/(Des_Blades*{c}/(2*PI()*{r})*Des_CL*COS({rad})))")


@pytest.mark.parametrize("name", list(el.HIGH_INDUCTION))
def test_residual_inverse_on_every_branch_arrays_and_duals(name):
    """I of Ning's residual: 1 - k on the brake, 1/(1 - a) past the branch point, 1 + k on
    momentum theory's; the same numbers on arrays (with and without ``out``) and on duals,
    the dual's slope that of the branch's I, and the formula the Jacobian sheet's."""
    rng = np.random.default_rng(7)
    branch_k = el.HIGH_INDUCTION[name].branch_k if name != "none" else 1.0
    k = np.concatenate([rng.uniform(-0.4, 3.0, 40), [branch_k]])
    F = rng.uniform(0.3, 1.0, k.size)
    phi = rng.uniform(-0.3, 1.2, k.size)
    inv, on, a_b = el.residual_inverse(k, F, phi, name)
    a = el.axial_induction(k, F, phi, name)
    expect = np.where(phi <= 0, 1.0 - k, 1.0 + k)
    if on is not None:
        assert not on[-1]  # the branch starts past its point
        past = on & (phi > 0)
        expect[past] = 1.0 / (1.0 - a[past])
        np.testing.assert_array_equal(a_b, el.empirical_induction(k[on], F[on], name))
    np.testing.assert_allclose(inv, expect, rtol=1e-14)
    buf = np.empty_like(k)
    got = el.residual_inverse(k, F, phi, name, out=buf)[0]
    assert got is buf
    np.testing.assert_array_equal(buf, inv)
    if name != "glauert":  # Glauert's a runs on arrays; its dual is the implicit slope
        kd = Dual.seed(k, 0, 1)
        inv_d = el.residual_inverse(kd, Dual.const(F, 1), Dual.const(phi, 1), name)[0]
        np.testing.assert_array_equal(inv_d.v, inv)
        h = 1e-7
        fd = (el.residual_inverse(k + h, F, phi, name)[0]
              - el.residual_inverse(k - h, F, phi, name)[0]) / (2 * h)
        near = np.abs(k - branch_k) < 1e-5
        np.testing.assert_allclose(inv_d.d[0][~near], fd[~near], rtol=1e-5, atol=1e-6)
    assert el.residual_inverse.formula("X1", "K1", "A1") == el.residual_inverse_formula(
        "X1", "K1", "A1")
    assert el.residual_inverse.branch_formula is el.branch_formula


@pytest.mark.parametrize("name", list(el.HIGH_INDUCTION))
def test_residual_inverse_slopes_are_its_differences_and_the_jacobians(name):
    """dI/dk and dI/dF (the Jacobian sheet's inv_k, inv_F) against central differences of
    :func:`residual_inverse` on every branch, on arrays and on duals; their formulas and
    q''s (eq. 10.20) the texts sheets/jacobian.py wrote before it took them from here."""
    rng = np.random.default_rng(11)
    branch_k = el.HIGH_INDUCTION[name].branch_k if name != "none" else 1.0
    k = rng.uniform(-0.4, 3.0, 60)
    k = k[np.abs(k - branch_k) > 1e-3]
    F = rng.uniform(0.3, 1.0, k.size)
    phi = rng.uniform(-0.3, 1.2, k.size)
    phi[np.abs(phi) < 1e-3] = 0.5
    _, on, _ = el.residual_inverse(k, F, phi, name)
    brake = phi <= 0
    on_branch = np.zeros(k.size, bool) if on is None else on & ~brake
    momentum = ~brake & ~on_branch
    a = el.axial_induction(k, F, phi, name)
    a_k, a_F = el.induction_slope(k, F, a, phi, name)
    inv_k = el.residual_inverse_k_slope(a_k, a, brake, momentum)
    inv_F = el.residual_inverse_F_slope(a_F, a, brake, momentum)
    h = 1e-7

    def inv(k_, F_):
        return el.residual_inverse(k_, F_, phi, name)[0]

    fd_k = (inv(k + h, F) - inv(k - h, F)) / (2 * h)
    fd_F = (inv(k, F + h) - inv(k, F - h)) / (2 * h)
    np.testing.assert_allclose(inv_k, fd_k, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(inv_F, fd_F, rtol=1e-5, atol=1e-6)
    ad = Dual.seed(a, 0, 1)
    inv_k_d = el.residual_inverse_k_slope(a_k, ad, brake, momentum)
    inv_F_d = el.residual_inverse_F_slope(a_F, ad, brake, momentum)
    np.testing.assert_array_equal(inv_k_d.v, inv_k)
    np.testing.assert_array_equal(inv_F_d.v, inv_F)
    b, ak, aF, an = "AF5", "AG5", "AH5", "P5"
    assert (el.residual_inverse_k_slope.formula(b, ak, an)
            == f'IF({b}="brake",-1,IF({b}="momentum",1,{ak}/(1-{an})^2))')
    assert (el.residual_inverse_F_slope.formula(b, aF, an)
            == f'IF(OR({b}="brake",{b}="momentum"),0,{aF}/(1-{an})^2)')


def test_torque_load_factor_is_eq_10_20_on_arrays_duals_and_the_sheets():
    r, c, kp, co = np.array([5.0, 20.0]), np.array([1.2, 0.8]), np.array([0.01, 0.03]), \
        np.array([0.9, 0.99])
    q = el.torque_load_factor(3, 1.225, c, r, 1.2, co, kp)
    np.testing.assert_allclose(q, 1.5 * 1.225 * c * r * (1.2 * r) ** 2 / (co * (1 - kp)) ** 2,
                               rtol=1e-14)
    qd = el.torque_load_factor(3, 1.225, c, r, 1.2, co, Dual.seed(kp, 0, 1))
    np.testing.assert_array_equal(qd.v, q)
    np.testing.assert_allclose(qd.d[0], 2 * q / (1 - kp), rtol=1e-12)
    C = "COS(RADIANS(D5))"
    assert (el.torque_load_factor.formula("N_blades", "Rho_air", "C5", "B5", "Omega", C, "L5")
            == f"N_blades/2*Rho_air*C5*B5*(Omega*B5)^2/({C}^2*(1-L5)^2)")
    assert el.torque_load_factor.equation == "section 10, eq. 10.20"


def test_effective_k_on_duals_and_jets_is_the_balance_slope():
    """corrections.effective_k on forward-mode numbers: the arrays' value, the slope of
    Glauert's yawed balance (eqs 9.13-9.14) against central differences in k and tan^2
    chi_0, and on a jet the outer part equal to the first-order slope along the outer
    direction; k returned unchanged (and its derivatives) where k <= -1/2."""
    from bem_sheet.hawt.corrections import effective_k
    from bem_sheet.numerics.jet import seed

    k = np.array([-0.7, 0.05, 0.3, 0.8, 2.0])
    t2 = np.array([0.1, 0.2, 0.5, 1.0, 3.0])
    kd, td = Dual.seed(k, 0, 2), Dual.seed(t2, 1, 2)
    ke = effective_k(kd, td)
    np.testing.assert_array_equal(ke.v, effective_k(k, t2))
    h = 1e-6
    dk = (effective_k(k + h, t2) - effective_k(k - h, t2)) / (2 * h)
    dt = (effective_k(k, t2 + h) - effective_k(k, t2 - h)) / (2 * h)
    np.testing.assert_allclose(ke.d[0], dk, rtol=1e-7)
    np.testing.assert_allclose(ke.d[1], dt, rtol=1e-7, atol=1e-12)
    assert ke.d[0][0] == 1.0 and ke.d[1][0] == 0.0  # k <= -1/2: k as it is
    kj, tj = seed(k, 0, 2, outer=1.0), seed(t2, 1, 2, outer=0.5)
    kej = effective_k(kj, tj)
    np.testing.assert_array_equal(kej.v, ke.v)
    np.testing.assert_allclose(kej.b.v, ke.d[0] + 0.5 * ke.d[1], rtol=1e-14)
    # second order: the outer part's slope in k against differences of the first-order slope
    d1 = [effective_k(Dual.seed(k + s, 0, 2), Dual.seed(t2, 1, 2)) for s in (h, -h)]
    second = (d1[0].d[0] + 0.5 * d1[0].d[1] - d1[1].d[0] - 0.5 * d1[1].d[1]) / (2 * h)
    np.testing.assert_allclose(kej.b.d[0], second, rtol=1e-6, atol=1e-9)


def test_pitt_peters_both_forms_and_on_duals():
    """skew.pitt_peters_induction (eq. 9.11): the radial-wind form the derivative passes use
    equals the cos psi_d form, runs on duals with the slope in chi_0 of central differences,
    and at chi_0 = 0 keeps the slope in the radial wind (tan(chi/2)/sin chi_0 -> (0.6a+1)/2)."""
    from bem_sheet.hawt.skew import PITT_PETERS_FACTOR, pitt_peters_induction

    a = np.array([0.1, 0.3, 0.45])
    rR = np.array([0.3, 0.7, 0.95])
    cos_psi = np.array([1.0, -0.4, 0.8])
    chi0 = 0.35
    base = pitt_peters_induction(a, rR, cos_psi, chi0)
    radial = pitt_peters_induction(a, rR, None, chi0, radial_wind=np.sin(chi0) * cos_psi)
    np.testing.assert_allclose(radial, base, rtol=1e-14)
    c = Dual.seed(np.full(3, chi0), 0, 1)
    dual = pitt_peters_induction(a, rR, None, c, radial_wind=np.sin(c) * cos_psi)
    h = 1e-6
    fd = (pitt_peters_induction(a, rR, cos_psi, chi0 + h)
          - pitt_peters_induction(a, rR, cos_psi, chi0 - h)) / (2 * h)
    np.testing.assert_allclose(dual.d[0], fd, rtol=1e-7)
    n = Dual.seed(np.zeros(3), 0, 1)
    at_zero = pitt_peters_induction(a, rR, None, 0.0, radial_wind=n)
    np.testing.assert_array_equal(at_zero.v, a)
    np.testing.assert_allclose(at_zero.d[0], a * PITT_PETERS_FACTOR * rR * 0.5 * (0.6 * a + 1.0),
                               rtol=1e-14)


def test_the_names_a_case_accepts_are_the_element_table_s():
    """model.case.HIGH_INDUCTION_MODELS (what [model] high_induction accepts) names exactly the
    models of the element table (their equations)."""
    from bem_sheet.model.case import HIGH_INDUCTION_MODELS

    assert list(HIGH_INDUCTION_MODELS) == list(el.HIGH_INDUCTION)


def _slope_points(name: str, n: int = 400):
    """Random (k, F, phi) over every branch of ``name``: the brake (phi < 0), momentum theory,
    the high-induction branch from just past its branch point to k = 60, small F (Buhl's
    g1 <= 0), and Buhl's linear limit |g3| < 1e-6."""
    rng = np.random.default_rng(2026)
    k = np.concatenate([rng.uniform(-0.5, 3.0, n), np.exp(rng.uniform(-3.0, math.log(60.0), n))])
    F = rng.uniform(0.02, 1.0, k.size)
    if name == "buhl":  # g3 = 2Fk - (25/9 - 2F) within 1e-6 of 0
        Fl = rng.uniform(0.3, 1.0, 40)
        k = np.concatenate([k, (25.0 / 9.0 - 2.0 * Fl) / (2.0 * Fl) + rng.uniform(-4e-7, 4e-7, 40)])
        F = np.concatenate([F, Fl])
    phi = rng.uniform(-0.5, 1.3, k.size)
    phi[np.abs(phi) < 1e-3] = 0.4
    branch_k = el.HIGH_INDUCTION[name].branch_k
    keep = (np.abs(k - branch_k) > 1e-6) & (np.abs(k - 1.0) > 1e-3)  # kinks: no derivative
    return k[keep], F[keep], phi[keep]


@pytest.mark.parametrize("name", list(el.HIGH_INDUCTION))
def test_every_hand_slope_is_forward_mode_through_its_own_definition(name):
    """Each closed-form slope of :mod:`bem_sheet.hawt.element` (the branch's da/dk and da/dF,
    momentum theory's, the brake's, and I's dI/dk, dI/dF of Ning's residual) against the
    forward-mode derivative of the value function it belongs to, at random points on every
    branch: a slope changed on one side and not the other fails here."""
    k, F, phi = _slope_points(name)
    kd, Fd = Dual.seed(k, 0, 2), Dual.seed(F, 1, 2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv_d = el.residual_inverse(kd, Fd, phi, name)[0]
        inv, on, _ = el.residual_inverse(k, F, phi, name)
        a = el.axial_induction(k, F, phi, name)
        a_k, a_F = el.induction_slope(k, F, a, phi, name)
    brake = phi <= 0
    on_branch = np.zeros(k.size, bool) if on is None else on & ~brake
    momentum = ~brake & ~on_branch
    np.testing.assert_array_equal(inv_d.v, inv)
    np.testing.assert_allclose(el.residual_inverse_k_slope(a_k, a, brake, momentum), inv_d.d[0],
                               rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(el.residual_inverse_F_slope(a_F, a, brake, momentum), inv_d.d[1],
                               rtol=1e-9, atol=1e-12)
    model = el.HIGH_INDUCTION[name]
    past = ~brake & (k > model.branch_k)
    if model.induction is not None and past.any():  # the branch's own a(k, F) on duals
        a_d = el.empirical_induction(kd[past], Fd[past], name)
        s_k, s_F = model.slope(k[past], F[past], a[past])
        np.testing.assert_allclose(s_k, a_d.d[0], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(0.0 if s_F is None else s_F, a_d.d[1], rtol=1e-9, atol=1e-12)
    mom = ~brake & ~past & (k > -0.9)
    np.testing.assert_allclose(el.momentum_induction_slope(k[mom]),
                               el.momentum_induction(kd[mom]).d[0], rtol=1e-12)
    br = brake & (k > 1.0)
    np.testing.assert_allclose(el.brake_induction_slope(k[br]),
                               el.brake_induction(kd[br]).d[0], rtol=1e-12)


def test_prandtl_slope_is_forward_mode_through_the_factor():
    """dF/df of Prandtl's factor (prandtl_slope and prandtl_factor_and_slope, the solver's)
    against forward mode through :func:`prandtl_factor`, from f = 1e-4 to past the exponent's
    cap."""
    f = np.exp(np.random.default_rng(5).uniform(math.log(1e-4), math.log(800.0), 500))
    fd = Dual.seed(f, 0, 1)
    with np.errstate(over="ignore", under="ignore"):
        F_d = el.prandtl_factor(fd)
        slope = el.prandtl_slope(f)
        out, out_slope = np.empty_like(f), np.empty_like(f)
        el.prandtl_factor_and_slope(f, out, out_slope)
    np.testing.assert_allclose(slope, F_d.d[0], rtol=1e-12, atol=1e-300)
    np.testing.assert_array_equal(out, F_d.v)
    np.testing.assert_allclose(out_slope, F_d.d[0], rtol=1e-12, atol=1e-300)
