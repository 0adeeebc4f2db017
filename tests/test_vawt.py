"""Beans' closed-form Darrieus model against direct numerical integration, and the
paper's own findings (docs/theory.md section 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from bem_sheet.errors import InputError
from bem_sheet.inputs.vawt_case import load_vawt_case
from bem_sheet.vawt import DarrieusRotor

BASE = dict(blades=2, chord_ratio=0.1, phi_m_deg=60.0, height_ratio=1.0,
            lift_slope_per_rad=6.0, drag_coefficient=0.008)


def base(**kw) -> DarrieusRotor:
    args = {**BASE, **kw}
    if "gamma" in kw:
        args.pop("height_ratio")
    return DarrieusRotor.from_planform(args.pop("blades"), args.pop("chord_ratio"),
                                       args.pop("phi_m_deg"), **args)


# ----------------------------------------------------------------- direct integration
# Independent of the closed forms: the blade is walked along its real geometry (the arc
# of radius r_c = gamma r centred at r - r_c on the equator, then the straight line to
# the axis at the semi-height h), the element equations (31) and (38) are integrated
# along it by quadrature, and the azimuth average by quadrature over theta.

def blade_segments(rot: DarrieusRotor):
    """Yield (integrand over s, s range) pieces for a function f(rho, phi) of the local
    radius rho = r'/r and blade angle phi, with ds = db/r the arc length."""
    g, pm = rot.gamma, rot.phi_m
    # arc: point at angle p: rho = 1 - g + g cos p, z = g sin p, ds = g dp
    arc = (lambda f: (lambda p: f(1 - g + g * math.cos(p), p) * g), 0.0, pm)
    # straight: from (rho_m, z_m) to (0, h), length L = rho_m / sin(phi_m)
    rho_m = 1 - g + g * math.cos(pm)
    z_m = g * math.sin(pm)
    L = math.hypot(rho_m, rot.height_ratio - z_m)
    assert math.isclose(L, rot.bs_r, rel_tol=1e-12, abs_tol=1e-14)  # eq. 5
    straight = (lambda f: (lambda s: f(rho_m - s * rho_m / L, pm)), 0.0, L)
    return arc, straight


def integrate(rot, f) -> float:
    total = 0.0
    for make, lo, hi in blade_segments(rot):
        if hi > lo:
            total += quad(make(f), lo, hi, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
    return 2.0 * total  # both halves of the blade, above and below the equator


def area_numeric(rot) -> float:
    """A/r^2 = 4 x (area between the half-blade above the equator and the axis)."""
    g, pm = rot.gamma, rot.phi_m
    arc = quad(lambda p: (1 - g + g * math.cos(p)) * g * math.cos(p), 0, pm, epsabs=1e-15)[0]
    rho_m = 1 - g + g * math.cos(pm)
    tri = 0.5 * rho_m * (rot.height_ratio - g * math.sin(pm))
    return 4.0 * (arc + tri)


def blade_cp_numeric(rot, x, theta, B) -> float:
    """Eq. (38) integrated along the blade: single-blade Cp at azimuth theta."""
    SL, CD = rot.airfoil.lift_slope_per_rad, rot.airfoil.drag_coefficient
    s, c2 = math.sin(theta), math.cos(theta) ** 2

    def f(rho, phi):
        a = B * math.cos(phi)
        return x * (rho * (SL * math.cos(phi) ** 2 * c2 - CD * s * s) * (1 - a) ** 2
                    - CD * rho ** 2 * (rho * x * x - 2 * x * (1 - a) * s))

    return rot.chord_ratio * integrate(rot, f) / area_numeric(rot)


def normal_force_numeric(rot, x, theta) -> float:
    """Eq. (31) integrated along the blade: lead-blade normal force coefficient."""
    B = float(rot.B(x, theta))
    s = math.sin(theta)

    def f(rho, phi):
        a = B * math.cos(phi)
        return rot.c_alpha * (x * rho - (1 - a) * s) * (1 - a) * math.cos(phi) ** 2 * math.cos(theta)

    return rot.chord_ratio * integrate(rot, f) / area_numeric(rot)


def rotor_cp_numeric(rot, x, theta) -> float:
    B = float(rot.B(x, theta))
    return sum(blade_cp_numeric(rot, x, theta + 2 * math.pi * i / rot.blades, B)
               for i in range(rot.blades))


def average_cp_numeric(rot, x) -> float:
    return quad(lambda t: rotor_cp_numeric(rot, x, t), 0, 2 * math.pi, epsabs=1e-12,
                epsrel=1e-11, limit=100)[0] / (2 * math.pi)


planforms = st.fixed_dictionaries({
    "blades": st.integers(1, 6),
    "chord_ratio": st.floats(0.02, 0.3),
    "phi_m_deg": st.floats(15.0, 90.0),
    "gamma": st.floats(0.0, 1.0),
    "SL": st.floats(4.0, 7.0),
    "CD": st.floats(0.0, 0.05),
    "x_frac": st.floats(0.05, 0.95),
    "theta": st.floats(0.0, 2 * math.pi),
})


def make(p) -> DarrieusRotor:
    return DarrieusRotor.from_planform(p["blades"], p["chord_ratio"], p["phi_m_deg"],
                                       gamma=p["gamma"], lift_slope_per_rad=p["SL"],
                                       drag_coefficient=p["CD"])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(planforms)
def test_closed_forms_equal_direct_integration(p):
    rot = make(p)
    x = p["x_frac"] * rot.x_limit()
    th = p["theta"]
    assert rot.area_r2 == pytest.approx(area_numeric(rot), rel=1e-10)
    B = float(rot.B(x, th))
    assert float(rot.blade_cp(x, th)) == pytest.approx(blade_cp_numeric(rot, x, th, B),
                                                       rel=1e-8, abs=1e-10)
    assert float(rot.normal_force(x, th)) == pytest.approx(normal_force_numeric(rot, x, th),
                                                           rel=1e-8, abs=1e-10)
    assert float(rot.rotor_cp_azimuth(x, th)) == pytest.approx(rotor_cp_numeric(rot, x, th),
                                                               rel=1e-8, abs=1e-10)


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5, 6])
def test_average_cp_eq53_equals_azimuth_average(m):
    rng = np.random.default_rng(m)
    rot = DarrieusRotor.from_planform(m, 0.05 + 0.1 * rng.random(), 30 + 60 * rng.random(),
                                      gamma=rng.random(), lift_slope_per_rad=6.0,
                                      drag_coefficient=0.01)
    x = 0.6 * rot.x_limit()
    assert float(rot.cp(x)) == pytest.approx(average_cp_numeric(rot, x), rel=1e-8, abs=1e-10)


def test_cosine_integrals_and_S_against_quadrature():
    rot = base(phi_m_deg=70.0)
    for i, Ci in enumerate(rot.C):
        assert Ci == pytest.approx(quad(lambda p, i=i: math.cos(p) ** i, 0, rot.phi_m)[0], rel=1e-12)
    # S_0 = integral of r'/r over the straight part (the squared (r_m/r))
    assert rot.S[0] == pytest.approx(quad(lambda s: rot.rm_r - s * math.sin(rot.phi_m), 0,
                                          rot.bs_r)[0], rel=1e-12)
    g = rot.gamma
    assert rot.I3 == pytest.approx(quad(lambda p: (1 - g + g * math.cos(p)) ** 3, 0,
                                        rot.phi_m)[0], rel=1e-12)


# ----------------------------------------------------------------- limits and roots

def test_planform_limits():
    tri = base(phi_m_deg=45.0)
    assert tri.gamma == pytest.approx(0.0, abs=1e-12)
    assert tri.area_r2 == pytest.approx(2.0)  # a rhombus with half-diagonals r and h = r
    circ = base(phi_m_deg=90.0)
    assert circ.gamma == 1.0 and circ.rm_r == pytest.approx(0.0, abs=1e-15)
    assert circ.area_r2 == pytest.approx(math.pi)
    assert base(gamma=0.5).height_ratio == pytest.approx(
        (0.5 + 0.5 * math.cos(math.radians(60))) / math.sin(math.radians(60)))


def test_three_or_more_blades_have_no_azimuthal_variation_two_do():
    th = np.radians(np.arange(0, 360, 7.5))
    for m in (3, 4, 5, 6):
        r = base(blades=m)
        cp = r.rotor_cp_azimuth(4.0, th)
        assert np.ptp(cp) < 1e-12 * max(1, abs(cp).max())
        assert cp[0] == pytest.approx(float(r.cp(4.0)), rel=1e-12)
    two = base(blades=2).rotor_cp_azimuth(4.0, th)
    assert np.ptp(two) > 0.05  # cyclic
    assert np.allclose(two[:24], two[24:])  # period 180 deg
    one = base(blades=1)
    assert np.ptp(one.blade_cp(4.0, th)) > 0.05


def test_max_and_cut_in_roots_are_correct_and_ordered():
    for kw in [{}, {"chord_ratio": 0.01}, {"chord_ratio": 0.3}, {"blades": 3}, {"blades": 6},
               {"drag_coefficient": 0.0}, {"drag_coefficient": 0.03}, {"phi_m_deg": 90.0},
               {"phi_m_deg": 45.0}]:
        r = base(**kw)
        x_m, cp_max = r.max_point()
        grid = np.linspace(0.01, 1.5 * x_m, 20001)  # up to past the local maximum
        cp = r.cp(grid)
        assert x_m == pytest.approx(grid[np.argmax(cp)], abs=1.5 * x_m / 20000), kw
        assert cp_max == pytest.approx(cp.max(), rel=1e-6)
        x0 = r.cut_in()
        if x0 is None:  # Cp never returns to zero: it stays positive past the maximum
            assert (r.cp(np.linspace(x_m, 20 * x_m, 2000)) > 0).all(), kw
            assert kw in ({"chord_ratio": 0.3}, {"drag_coefficient": 0.0})
            continue
        assert x0 > x_m > 0
        assert abs(float(r.cp(x0))) < 1e-12
        assert (r.cp(np.linspace(x_m, x0, 50)[1:-1]) > 0).all()


def test_curve_marks_validity_and_refuses_a_of_one():
    r = base(blades=3)
    df = r.curve()
    x_m, x0 = r.max_point()[0], r.cut_in()
    assert ((df.x >= x_m) & (df.x <= x0) == df.valid).all()
    assert (df.region[df.x < x_m] == "below x_m (airfoil stalls)").all()
    assert len(df) > 10 and not df.valid.all() and df.valid.any()
    with pytest.raises(InputError, match="interference factor a reaches 1"):
        base().curve([1.0, 7.0])


@pytest.mark.parametrize("kw,match", [
    ({"blades": 0}, "whole number in \\[1, 6\\]"),
    ({"blades": 7}, "whole number in \\[1, 6\\]"),
    ({"chord_ratio": 0.0}, "chord_ratio: 0.0: must be a number > 0"),
    ({"chord_ratio": -0.1}, "chord_ratio"),
    ({"phi_m_deg": 0.0}, "phi_m_deg: 0.0: .*\\(0, 90\\]"),
    ({"phi_m_deg": 95.0}, "phi_m_deg"),
    ({"height_ratio": 3.0}, "h/r is incompatible with phi_m = 60 deg"),
    ({"height_ratio": 0.2}, "incompatible"),
    ({"gamma": 1.5}, "gamma = r_c/r must be in \\[0, 1\\]"),
    ({"drag_coefficient": -0.01}, "drag"),
])
def test_bad_vawt_input_is_a_clear_error(kw, match):
    with pytest.raises(InputError, match=match):
        base(**kw)


# ----------------------------------------------------------------- the paper's findings

def test_fig6_lift_slope_10pc_down_lowers_max_cp_about_2pc():
    cp0 = base().max_point()[1]
    cp1 = base(lift_slope_per_rad=5.4).max_point()[1]
    change = cp1 / cp0 - 1
    assert -0.03 < change < -0.01, change
    # and its effect on x_m and x_0 is much smaller
    assert abs(base(lift_slope_per_rad=5.4).cut_in() / base().cut_in() - 1) < 0.05


def test_fig7_drag_matters_more_than_lift_slope():
    r0 = base()
    sl = base(lift_slope_per_rad=5.4)
    cd = base(drag_coefficient=0.008 * 1.1)
    assert abs(cd.cut_in() / r0.cut_in() - 1) > abs(sl.cut_in() / r0.cut_in() - 1)
    drags = [0.006, 0.008, 0.010, 0.012]
    cps = [base(drag_coefficient=d).max_point()[1] for d in drags]
    assert all(a > b for a, b in zip(cps, cps[1:], strict=False))
    x0s = [base(drag_coefficient=d).cut_in() for d in drags]
    assert all(a > b for a, b in zip(x0s, x0s[1:], strict=False))


def test_fig9_max_cp_over_blade_angle_lowest_near_56_deg_about_2pc_below_highest():
    angles = np.arange(45.0, 90.01, 0.5)
    rows = [base(phi_m_deg=float(a)) for a in angles]
    cps = np.array([r.max_point()[1] for r in rows])
    a_min = angles[np.argmin(cps)]
    assert 53.0 <= a_min <= 59.0, a_min
    spread = (cps.max() - cps.min()) / cps.max()
    assert 0.01 <= spread <= 0.04, spread
    xm = np.array([r.max_point()[0] for r in rows])
    x0 = np.array([r.cut_in() for r in rows])
    assert (np.diff(xm) < 0).all()
    # x_0 falls too: from 45 to 79 deg strictly; from there to 90 deg it is flat within 0.1 %
    assert (np.diff(x0[angles <= 79.0]) < 0).all()
    assert (np.diff(x0) < 1e-3 * x0[1:]).all() and x0[0] > x0[-1]


@pytest.mark.parametrize("m", [2, 3])
def test_fig10_max_cp_rises_and_x_m_falls_with_chord_ratio(m):
    crs = [0.05, 0.075, 0.1, 0.125, 0.15]
    pts = [base(blades=m, chord_ratio=c).max_point() for c in crs]
    assert all(b[1] > a[1] for a, b in zip(pts, pts[1:], strict=False))
    assert all(b[0] < a[0] for a, b in zip(pts, pts[1:], strict=False))


def test_templates_load():
    for name in ("beans_base", "sharpe_naca0012", "sharpe_naca0021", "sandia_5m"):
        r = load_vawt_case(name)
        assert r.max_point() is not None
    s = load_vawt_case("sandia_5m")
    assert s.blades == 3 and "NACA_0015" in s.airfoil.source and "3.6e+05" in s.airfoil.source
