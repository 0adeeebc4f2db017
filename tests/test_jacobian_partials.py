"""The Jacobian sheet's element partials, each an entry of hawt/element.py (a numeric function
with its spreadsheet formula), held to the engine's forward-mode pass through the element
equations (hawt.element_chain.element_partials, whose values the sheet caches; docs/theory.md
eqs 10.14-10.22), over random points and every model switch (issue 31).

- Each closed-form partial (dF/dphi, dk/dphi, dk'/dphi, dk/dtheta, dk'/dtheta, dR/dphi, dR/dc,
  dR/dtheta, dQ'/dphi, dQ'/dc, dQ'/dtheta and, where the Viterna extension takes the blade's
  own aspect ratio, dk/dAR, dk'/dAR, dR/dAR, dQ'/dAR) against element_partials' dual
  numbers at random inflow angles (the brake's phi < 0 included) and operating points, on
  every high-induction model, tip and hub loss on and off, tangential induction on and off,
  on the nominal airfoil and on tables (with and without the blade's own aspect ratio).
- Each entry's ``formula``, evaluated with Excel's semantics (the ``formulas`` package),
  against its numeric function at random points.
- dAR/dc_j (element.aspect_ratio_chord_slope) against model.case.default_aspect_ratio on
  forward-mode numbers; lambda_r (element.local_speed_ratio) against the solver's
  ElementProblem.local_tsr; the element widths' formula against numerics.quadrature.
"""

from __future__ import annotations

import itertools
import string

import numpy as np
import pytest

import bem_sheet
from bem_sheet.hawt import element as el
from bem_sheet.hawt.element_chain import element_partials
from bem_sheet.hawt.gradient_polar import aspect_ratio_terms, polar_duals
from bem_sheet.hawt.problem import build_problem
from bem_sheet.model.case import default_aspect_ratio
from bem_sheet.numerics.dual import Dual
from bem_sheet.numerics.quadrature import element_widths

from .spreadsheet import need_formulas
from .test_jacobian_sheet import short_polar_case

RNG_SEED = 1031
#: closed form against dual numbers: the same derivative by two routes, to rounding
RTOL, ATOL = 1e-11, 1e-13
#: (high_induction, tip_loss, hub_loss, tangential_induction): every combination
SWITCHES = list(itertools.product(("none", "glauert", "buhl", "spera"), (True, False),
                                  (True, False), (True, False)))
#: the nominal airfoil with the blade's own Viterna aspect ratio (Swift's Example 1 with a
#: 2 m hub, so that hub loss applies); tables (full circle);
#: a short table that Viterna extends with the blade's own aspect ratio
BASES = ("swift-viterna", "nrel5mw_flat", "short-viterna")


@pytest.fixture(scope="module")
def bases(tmp_path_factory):
    from bem_sheet.course.assignment import case_with

    folder = tmp_path_factory.mktemp("partials")
    swift = case_with(bem_sheet.load_case("swift_example1"), {"rotor.hub_radius_m": 2.0}, "test")
    return {"swift-viterna": swift.with_overrides(post_stall="viterna"),
            "nrel5mw_flat": bem_sheet.load_case("nrel5mw_flat"),
            "short-viterna": case_with(short_polar_case(folder, "viterna"),
                                       {"rotor.hub_radius_m": 2.0}, "test")}


def sample(case, rng: np.random.Generator, points: int = 8):
    """Random operating points (tip speed ratio 2-12, pitch -4..8 deg) and a random inflow
    angle at every element: phi in (0.03, 1.35) rad; two fifths of them at an angle of
    attack of 3-16 deg (phi 0.03 rad at least), where a small phi and a lifting airfoil
    load the element past every branch point; a fifth in the brake's (-0.5, -0.03)."""
    V = rng.uniform(5.0, 12.0, points)
    omega = rng.uniform(2.0, 12.0, points) * V / case.rotor.tip_radius_m
    p = build_problem(case, V, omega, rng.uniform(-4.0, 8.0, points))
    phi = rng.uniform(0.03, 1.35, p.size)
    kind = rng.random(p.size)
    lift = kind < 0.4
    phi[lift] = np.maximum(np.radians((p.twist_deg + p.pitch_deg)[lift]
                                      + rng.uniform(3.0, 16.0, int(lift.sum()))), 0.03)
    brake = kind > 0.8
    phi[brake] = -rng.uniform(0.03, 0.5, int(brake.sum()))
    return p, phi


def element_inputs(case, p, phi: np.ndarray) -> dict:
    """Everything the closed forms read, at (p, phi): element_partials' values (the cells of
    the sheet's referenced columns), the polar's slopes in alpha and AR where the lookup is
    (polar_duals), the branch's slopes (element.induction_slope) and I's."""
    rho = case.operating.air_density_kg_m3
    terms = aspect_ratio_terms(case)
    part = element_partials(p, phi, rho, terms)
    val = {name: q["value"] for name, q in part.items()}
    s, c = np.sin(phi), np.cos(phi)
    alpha = np.degrees(phi) - (p.twist_deg + p.pitch_deg)
    flags = {"node": False, "clamped": False}
    if terms is None:
        cl, cd = polar_duals(p.airfoils, Dual.seed(alpha, 0, 1), p.airfoil_index, flags)
        cl_ar = cd_ar = None
    else:
        cl, cd = polar_duals(p.airfoils, Dual.seed(alpha, 0, 2), p.airfoil_index, flags,
                             (terms, 1))
        cl_ar, cd_ar = cl.d[1], cd.d[1]
    cl_a, cd_a = cl.d[0], cd.d[0]
    sw, B = p.switches, p.blades
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        f_tip = el.tip_loss_exponent(B, p.r, p.tip_radius, s)
        f_hub = (el.hub_loss_exponent(B, p.r, p.hub_radius, s) if p.hub_radius > 0
                 else np.full(p.size, np.inf))
    hub = sw.hub_loss and p.hub_radius > 0
    F_tip = el.prandtl_factor(f_tip) if sw.tip_loss else np.ones(p.size)
    F_hub = el.prandtl_factor(f_hub) if hub else np.ones(p.size)
    k, F, a = val["k"], val["F"], val["a"]
    hi = sw.high_induction
    _, on_branch, _ = el.residual_inverse(k, F, phi, hi)
    branch = el.residual_branch(phi, on_branch, hi)
    a_k, a_F = el.induction_slope(k, F, a, phi, hi)
    brake, mom = branch == "brake", branch == "momentum"
    return {
        "part": part, "terms": terms, "branch": branch, "s": s, "c": c,
        "sigma": el.local_solidity(B, p.chord, p.r), "chord": p.chord,
        "tip": sw.tip_loss, "hub": hub, "tang": sw.tangential_induction,
        "f_tip": f_tip, "f_hub": f_hub, "F_tip": F_tip, "F_hub": F_hub,
        "cn_a": el.normal_force_coefficient(cl_a, cd_a, s, c),
        "ct_a": el.inplane_force_coefficient(cl_a, cd_a, s, c),
        "cl_ar": cl_ar, "cd_ar": cd_ar,
        "inv_k": el.residual_inverse_k_slope(a_k, a, brake, mom),
        "inv_F": el.residual_inverse_F_slope(a_F, a, brake, mom),
        "lam": el.local_speed_ratio(p.vy, p.vx),
        "qf": el.torque_load_factor(B, rho, p.chord, p.r, p.vy / p.r, c, val["kp"]), **val}


def closed_forms(x: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """column -> (the element.py entry's numeric value, element_partials' dual partial)."""
    P, s, c, sg, F, k, kp = x["part"], x["s"], x["c"], x["sigma"], x["F"], x["k"], x["kp"]
    ct, cn, cn_a, ct_a, lam, qf = (x["c_inplane"], x["cn"], x["cn_a"], x["ct_a"], x["lam"],
                                   x["qf"])
    inv_k, tang = x["inv_k"], x["tang"]
    F_phi, k_phi, kp_phi = P["F"]["phi"], P["k"]["phi"], P["kp"]["phi"]
    k_t, kp_t = P["k"]["theta"], P["kp"]["theta"]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        out = {
            "qf": (qf, P["qf"]["value"]),
            "Q": (el.torque_of_load_factor(qf, ct), P["torque"]["value"]),
            "F_phi": (el.loss_factor_phi_slope(x["f_tip"], x["f_hub"], x["F_tip"], x["F_hub"],
                                               s, c, x["tip"], x["hub"]), F_phi),
            "k_phi": (el.load_parameter_phi_slope(sg, cn_a, ct, F, s, c, k, F_phi), k_phi),
            "kp_phi": (el.inplane_load_parameter_phi_slope(sg, ct_a, cn, F, s, c, kp, F_phi,
                                                           tang), kp_phi),
            "k_t": (el.load_parameter_theta_slope(sg, cn_a, F, s), k_t),
            "kp_t": (el.inplane_load_parameter_theta_slope(sg, ct_a, F, s, c, tang), kp_t),
            "R_phi": (el.residual_phi_slope(s, c, x["inv"], inv_k, k_phi, x["inv_F"], F_phi,
                                            kp, kp_phi, lam), P["R"]["phi"]),
            "R_c": (el.residual_chord_slope(s, c, inv_k, k, kp, x["chord"], lam),
                    P["R"]["chord"]),
            "R_t": (el.residual_theta_slope(s, c, inv_k, k_t, kp_t, lam), P["R"]["theta"]),
            "Q_phi": (el.torque_phi_slope(qf, ct_a, cn, ct, s, c, kp, kp_phi),
                      P["torque"]["phi"]),
            "Q_c": (el.torque_chord_slope(qf, ct, x["chord"], kp), P["torque"]["chord"]),
            "Q_t": (el.torque_theta_slope(qf, ct_a, ct, kp, kp_t), P["torque"]["theta"]),
        }
        if x["terms"] is not None:
            cl_ar, cd_ar = x["cl_ar"], x["cd_ar"]
            k_A, kp_A = P["k"]["AR"], P["kp"]["AR"]
            out.update({
                "k_A": (el.load_parameter_aspect_ratio_slope(sg, cl_ar, cd_ar, F, s, c), k_A),
                "kp_A": (el.inplane_load_parameter_aspect_ratio_slope(sg, cl_ar, cd_ar, F, s, c,
                                                                      tang), kp_A),
                "R_A": (el.residual_aspect_ratio_slope(s, c, inv_k, k_A, kp_A, lam),
                        P["R"]["AR"]),
                "Q_A": (el.torque_aspect_ratio_slope(qf, cl_ar, cd_ar, s, c, ct, kp, kp_A),
                        P["torque"]["AR"]),
            })
    return out


def assert_same(got: np.ndarray, want: np.ndarray, what: str) -> None:
    """Equal to RTOL relative, or ATOL of the column's largest |value|."""
    ok = np.isfinite(want)
    scale = max(float(np.max(np.abs(want[ok]))), 1e-300)
    bad = ok & ~np.isclose(got, want, rtol=RTOL, atol=ATOL * scale)
    assert not bad.any(), (what, int(bad.sum()), got[bad][:4], want[bad][:4])


@pytest.mark.parametrize("hi, tip, hub, tang", SWITCHES,
                         ids=[f"{h}-tip{int(t)}-hub{int(u)}-tang{int(g)}"
                              for h, t, u, g in SWITCHES])
@pytest.mark.parametrize("base", BASES)
def test_each_partial_entry_is_the_forward_mode_pass(bases, base, hi, tip, hub, tang):
    case = bases[base].with_overrides(high_induction=hi, tip_loss=tip, hub_loss=hub,
                                      tangential_induction=tang)
    rng = np.random.default_rng([RNG_SEED, BASES.index(base), SWITCHES.index((hi, tip, hub,
                                                                              tang))])
    p, phi = sample(case, rng)
    x = element_inputs(case, p, phi)
    forms = closed_forms(x)
    assert ("k_A" in forms) == (base != "nrel5mw_flat")
    used = set(x["branch"])
    assert {"brake", "momentum"} <= used and (hi == "none" or hi in used), used
    for key, (got, want) in forms.items():
        assert np.isfinite(want).mean() > 0.9, key
        assert_same(got, want, key)
    if not tang:
        assert not forms["kp_phi"][0].any() and not forms["kp_t"][0].any()
    if not tip and not x["hub"]:
        assert not forms["F_phi"][0].any()


# --------------------------------------------------------------------------- formulas

#: entry -> the arguments that are switch conditions (given as "cell=1" text)
ENTRIES = {
    "local_speed_ratio": 2, "loss_factor_phi_slope": 8, "load_parameter_phi_slope": 8,
    "inplane_load_parameter_phi_slope": 9, "load_parameter_theta_slope": 4,
    "inplane_load_parameter_theta_slope": 6, "load_parameter_aspect_ratio_slope": 6,
    "inplane_load_parameter_aspect_ratio_slope": 7, "residual_phi_slope": 10,
    "residual_theta_slope": 6, "residual_chord_slope": 7, "residual_aspect_ratio_slope": 6,
    "torque_of_load_factor": 2, "torque_phi_slope": 8, "torque_chord_slope": 4,
    "torque_theta_slope": 5, "torque_aspect_ratio_slope": 8,
}
SWITCH_ARGS = {"loss_factor_phi_slope": (6, 7), "inplane_load_parameter_phi_slope": (8,),
               "inplane_load_parameter_theta_slope": (5,),
               "inplane_load_parameter_aspect_ratio_slope": (6,)}


def _arguments(name: str, rng: np.random.Generator) -> list:
    """Random arguments of an entry in their physical ranges: angles' sines and cosines of
    one phi, Prandtl exponents 0-60 (past the cap too), factors and loads near 1."""
    n = ENTRIES[name]
    phi = rng.uniform(0.05, 1.3)
    args = list(rng.uniform(0.2, 2.0, n) * rng.choice([-1.0, 1.0], n))
    names = list(getattr(el, name).__code__.co_varnames[:n])
    for i, a in enumerate(names):
        if a == "sin_phi":
            args[i] = np.sin(phi)
        elif a == "cos_phi":
            args[i] = np.cos(phi)
        elif a.endswith("exponent"):
            args[i] = rng.uniform(0.0, 60.0)
        elif a in ("F", "F_tip", "F_hub", "sigma", "chord", "load_factor", "vx", "lam"):
            args[i] = abs(args[i])
        elif a == "kp":
            args[i] = rng.uniform(-0.2, 0.4)
    for i in SWITCH_ARGS.get(name, ()):
        args[i] = bool(rng.random() < 0.7)
    return args


def test_every_jacobian_entry_is_checked_here():
    """element.JACOBIAN_EQUATIONS (the entries only the Jacobian sheet writes) are the ones
    these tests evaluate, each with its formula and its equation number."""
    assert set(el.JACOBIAN_EQUATIONS) == set(ENTRIES) | {"aspect_ratio_chord_slope"}
    for name, fn in el.JACOBIAN_EQUATIONS.items():
        assert callable(fn.formula) and fn.equation.startswith(("eq", "section")), name
        assert fn.__doc__ and ("(per " in fn.__doc__ or "(-)" in fn.__doc__
                               or "(N" in fn.__doc__), name  # its unit


@pytest.mark.parametrize("name", list(ENTRIES))
def test_each_entrys_formula_is_its_numeric_function(name):
    """The Excel text of each entry (``formula`` of cell references) recomputed by the
    ``formulas`` package at random arguments equals the numeric function."""
    need_formulas()
    import formulas

    fn = getattr(el, name)
    n = ENTRIES[name]
    cells = [f"{string.ascii_uppercase[i]}1" for i in range(n)]
    refs = [f"{c}=1" if i in SWITCH_ARGS.get(name, ()) else c for i, c in enumerate(cells)]
    compiled = formulas.Parser().ast("=" + fn.formula(*refs))[1].compile()
    order = [cells.index(c) for c in compiled.inputs]
    rng = np.random.default_rng([RNG_SEED, list(ENTRIES).index(name)])
    for _ in range(12):
        args = _arguments(name, rng)
        want = float(fn(*[np.float64(a) if not isinstance(a, bool) else a for a in args]))
        xl = [float(args[i]) for i in order]
        got = float(np.asarray(compiled(*xl), dtype=object).item())
        assert got == pytest.approx(want, rel=1e-12, abs=1e-14 * max(1.0, abs(want))), args


# --------------------------------------------------------------------------- aspect ratio


def test_aspect_ratio_chord_slope_is_the_default_aspect_ratios_forward_mode_derivative():
    """dAR/dc_j = -S^2 w_j / (sum c w)^2 (element.aspect_ratio_chord_slope, the sheet's
    column) against model.case.default_aspect_ratio on dual numbers seeded in every chord,
    on random blades; the value on duals is the float's to the bit, and its formula text
    (of ranges) evaluated by ``formulas`` is the number."""
    rng = np.random.default_rng(RNG_SEED + 7)
    for _ in range(40):
        n = int(rng.integers(2, 40))
        hub = rng.uniform(0.0, 5.0)
        tip = hub + rng.uniform(1.0, 80.0)
        r = np.sort(rng.uniform(hub, tip, n))
        chord = rng.uniform(0.05, 6.0, n)
        rot = type("R", (), {"hub_radius_m": hub, "tip_radius_m": tip})()
        blade = type("B", (), {"r_m": r, "chord_m": chord})()
        ar = default_aspect_ratio(rot, blade)
        d = default_aspect_ratio(rot, blade, chord_m=Dual(chord, np.eye(n)))
        assert d.v == ar and isinstance(ar, float)
        w = element_widths(r, hub, tip)
        got = el.aspect_ratio_chord_slope(tip - hub, w, chord * w)
        np.testing.assert_allclose(got, d.d, rtol=1e-12, atol=0)
    need_formulas()
    import formulas

    n = 4
    r, chord = np.array([1.0, 2.5, 3.0, 4.4]), np.array([0.9, 0.7, 0.5, 0.2])
    w = element_widths(r, 0.5, 5.0)
    text = default_aspect_ratio.formula("A1", "B1:B4", "C1:C4")
    got = formulas.Parser().ast("=" + text)[1].compile()(4.5, chord[:, None], w[:, None])
    rot = type("R", (), {"hub_radius_m": 0.5, "tip_radius_m": 5.0})()
    blade = type("B", (), {"r_m": r, "chord_m": chord})()
    assert float(np.asarray(got, dtype=object).item()) == pytest.approx(
        default_aspect_ratio(rot, blade), rel=1e-14)
    text = el.aspect_ratio_chord_slope.formula("A1-D1", "B1", "C1:C4")
    slope = formulas.Parser().ast("=" + text)[1].compile()
    want = el.aspect_ratio_chord_slope(4.5, w, chord * w)
    for j in range(n):
        got = slope(5.0, w[j], (chord * w)[:, None], 0.5)
        assert float(np.asarray(got, dtype=object).item()) == pytest.approx(want[j], rel=1e-14)


def test_speed_ratio_and_widths_are_the_engines():
    """lambda_r of element.local_speed_ratio is the solver's ElementProblem.local_tsr to the
    bit; element_widths.formula, evaluated, is element_widths station by station."""
    case = bem_sheet.load_case("nrel5mw_flat")
    p = build_problem(case, np.array([8.0, 11.0]), np.array([0.9, 1.2]), np.array([0.0, 2.0]))
    np.testing.assert_array_equal(el.local_speed_ratio(p.vy, p.vx), p.local_tsr)
    rng = np.random.default_rng(RNG_SEED + 8)
    for n in (1, 2, 7):
        r = np.sort(rng.uniform(1.0, 9.0, n))
        w = element_widths(r, 0.5, 10.0)
        refs = [f"r{j}" for j in range(n)]
        env = {f"r{j}": r[j] for j in range(n)} | {"hub": 0.5, "tip": 10.0}
        got = [eval(element_widths.formula(refs, i, "hub", "tip"), {}, env)  # noqa: S307
               for i in range(n)]
        np.testing.assert_allclose(got, w, rtol=1e-15, atol=1e-15)
