"""Blade optimisation (issue 25 items 3-4): the spline's matrix, the chain rule through it,
gains with every constraint met, the case file that reads back, bad input, the CLI."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import bem_sheet
from bem_sheet.api import optimize_blade, power_curve
from bem_sheet.cli import main
from bem_sheet.errors import InputError, InternalError
from bem_sheet.hawt.energy import aep
from bem_sheet.hawt.optimize_problem import build_blade_problem as _problem
from bem_sheet.hawt.parametrisation import blade_case, control_radii, interpolation_matrix
from bem_sheet.inputs.case_writer import write_case

#: A coarse power curve (1 m/s) keeps the AEP runs short; the report uses the full one.
WIND = np.arange(3.0, 25.001, 1.0)


def one_line_2(capsys, argv: list[str]) -> str:
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, (code, err)
    assert err.startswith("bem-sheet: error:") and "\n" not in err and "Traceback" not in err, err
    return err


# --------------------------------------------------------------------------- the interpolant


def test_the_matrix_reproduces_polynomials_of_the_splines_degree():
    """Independent of scipy's evaluation: a not-a-knot spline of N >= 4 points reproduces
    every cubic, of 3 points every parabola, of 2 points every line (eq. 11.1)."""
    r = bem_sheet.load_case("nrel5mw_flat").blade.r_m
    for n, degree in ((2, 1), (3, 2), (4, 3), (6, 3), (9, 3)):
        rc = control_radii(r, n)
        M = interpolation_matrix(rc, r)
        assert M.shape == (r.size, n)
        coef = [0.7, -0.05, 2e-3, -3e-5][: degree + 1]
        p = np.polynomial.Polynomial(coef)
        assert np.allclose(M @ p(rc), p(r), rtol=1e-12, atol=1e-12), n
        # the control radii themselves: interpolation, rows of the identity
        Mc = interpolation_matrix(rc, rc) if n < r.size else M
        assert np.allclose(Mc, np.eye(n), atol=1e-12)
    assert np.array_equal(interpolation_matrix(r, r), np.eye(r.size))
    # and equal to the spline of the values itself
    rc = control_radii(r, 5)
    y = np.array([3.0, 4.6, 3.9, 2.6, 1.5])
    assert np.allclose(interpolation_matrix(rc, r) @ y, CubicSpline(rc, y)(r), rtol=1e-13)


def test_control_radii_span_the_stations():
    r = np.array([1.0, 2.0, 4.0, 8.0, 9.0])
    assert np.array_equal(control_radii(r, 5), r)
    assert np.allclose(control_radii(r, 3), [1.0, 5.0, 9.0])


# --------------------------------------------------------------------------- the chain rule


def test_the_optimisers_gradient_is_the_derivative_of_its_objective():
    """The objective's and the thrust constraint's Jacobians through M (eq. 11.2) against
    central differences of the same scaled functions, objective cp with the TSR."""
    case = bem_sheet.load_case("swift_example1_refined")
    prob, _ = _problem(case, "cp", None, None, None, None, None, 1.0, None, 4, True, None,
                       None, None, 50, 1e-7)
    M = prob.M
    cc, *_ = np.linalg.lstsq(M, case.blade.chord_m * np.linspace(1.2, 0.8, 10), rcond=None)
    tc = np.array([8.0, 4.0, 2.0, 1.0])
    x = prob.join(cc, tc, 7.0)
    g, J = prob.jac(x), prob.thrust_jac(x)
    h = 1e-6
    for i in range(x.size):
        e = np.zeros(x.size)
        e[i] = h
        fd = (prob.fun(x + e) - prob.fun(x - e)) / (2 * h)
        fdt = (prob.thrust_fun(x + e) - prob.thrust_fun(x - e)) / (2 * h)
        assert fd == pytest.approx(g[i], rel=1e-5, abs=1e-9), i
        assert fdt[0] == pytest.approx(J[0, i], rel=1e-5, abs=1e-9), i


def test_the_linear_constraints_are_the_chord_limits_and_the_monotone_chord():
    case = bem_sheet.load_case("nrel5mw_flat")
    prob, _ = _problem(case, "aep", 7.5, None, 4.652, None, None, None, None, 5, False, None,
                       WIND, None, 50, 1e-7)
    A, b = prob.linear_rows(), prob.linear_offset()
    cc, *_ = np.linalg.lstsq(prob.M, case.blade.chord_m, rcond=None)
    x = prob.join(cc, np.zeros(5), 7.55)
    g = A @ x + b
    chord = prob.M @ cc
    m = chord.size
    assert np.allclose(g[:m], 1 - chord / 4.652)
    assert np.allclose(g[m:2 * m], (chord - prob.min_chord) / 4.652)
    k = prob.peak_index
    assert case.blade.r_m[k] == 15.85  # the baseline's largest chord
    d = np.diff(chord) / 4.652
    assert np.allclose(g[2 * m:], np.where(np.arange(m - 1) < k, d, -d))


# --------------------------------------------------------------------------- optimising


@pytest.fixture(scope="module")
def aep_run():
    case = bem_sheet.load_case("nrel5mw_flat")
    return case, optimize_blade(case, "aep", mean_wind_m_s=7.5, control_points=4,
                                wind_speed_m_s=WIND, max_iterations=4, thrust_ratio=1.0)


def test_aep_gains_with_thrust_no_higher_and_every_constraint_met(aep_run):
    case, res = aep_run
    f = res.figures.set_index("rotor")
    base = aep(power_curve(case, WIND), mean_wind_m_s=7.5)
    assert f.loc["baseline", "aep_MWh"] == pytest.approx(base.aep_MWh, rel=1e-12)
    assert f.loc["optimum", "aep_MWh"] > 1.001 * f.loc["baseline", "aep_MWh"]
    assert res.gain > 1e-3
    limit = float(power_curve(case, WIND).thrust_N.max())
    assert res.settings["thrust_limit_N"] == pytest.approx(limit, rel=1e-12)
    curve = power_curve(res.case, WIND)
    assert curve.thrust_N.max() <= limit * (1 + 1e-6)
    chord = res.case.blade.chord_m
    k = int(np.argmax(case.blade.chord_m))
    assert chord.max() <= float(case.blade.chord_m.max()) + 1e-9
    assert chord.min() >= 0.01 * 63.0 - 1e-9
    assert np.all(np.diff(chord[k:]) <= 1e-9)  # monotone outboard of its maximum
    assert int(np.argmax(chord)) == k or chord[k] >= chord.max() - 1e-9
    assert (res.constraints.margin >= -1e-6 * res.constraints.limit.abs().clip(lower=1)).all()
    assert res.settings["feasible"]
    h = res.history
    assert list(h.iteration) == list(range(len(h))) and len(h) >= 2
    assert h.aep_MWh.iloc[-1] == pytest.approx(f.loc["optimum", "aep_MWh"], rel=1e-12)
    assert h.aep_MWh.iloc[0] == pytest.approx(f.loc["start", "aep_MWh"], rel=1e-12)


def test_the_written_case_reads_back_to_the_reported_aep(aep_run, tmp_path):
    _, res = aep_run
    path = write_case(res.case, tmp_path / "opt.toml")
    again = bem_sheet.load_case(path)
    assert np.array_equal(again.blade.chord_m, res.case.blade.chord_m)
    assert np.array_equal(again.blade.twist_deg, res.case.blade.twist_deg)
    got = aep(power_curve(again, WIND), mean_wind_m_s=7.5).aep_MWh
    want = float(res.figures.set_index("rotor").loc["optimum", "aep_MWh"])
    assert got == pytest.approx(want, rel=1e-12)
    # no replacing without force; with force the same files
    with pytest.raises(InputError, match="--force"):
        write_case(res.case, path)
    write_case(res.case, path, force=True)


@pytest.mark.parametrize("name", ["nrel5mw", "iea15mw", "swift_example1_refined",
                                  "nrel_phase6"])
def test_write_case_round_trips_every_kind_of_case(name, tmp_path):
    """Coned and tilted, a deck with prebend and presweep, uniform sections, a two-bladed
    rotor with its own root choice: the case file solves to the same numbers."""
    case = bem_sheet.load_case(name)
    again = bem_sheet.load_case(write_case(case, tmp_path / f"{name}.toml"))
    a, b = bem_sheet.solve(case).table3, bem_sheet.solve(again).table3
    for col in ("thrust_N", "torque_Nm", "power_W"):
        assert float(b[col].iloc[0]) == float(a[col].iloc[0]), col
    assert again.control == case.control and again.model.solver == case.model.solver


def test_cp_gains_on_swift_example1(tmp_path):
    """Swift's untwisted 1.5 m blade at TSR 7 shaped for Cp: the thrust no higher, the
    chord within its 1.5 m."""
    case = bem_sheet.load_case("swift_example1_refined")
    res = optimize_blade(case, "cp", control_points=4, thrust_ratio=1.0)
    f = res.figures.set_index("rotor")
    base = bem_sheet.solve(case).table3
    assert f.loc["baseline", "cp"] == pytest.approx(float(base.cp.iloc[0]), rel=1e-12)
    assert f.loc["optimum", "cp"] > f.loc["baseline", "cp"] + 0.01
    got = bem_sheet.solve(bem_sheet.load_case(write_case(res.case, tmp_path / "s.toml"))).table3
    assert float(got.cp.iloc[0]) == pytest.approx(f.loc["optimum", "cp"], rel=1e-12)
    assert float(got.thrust_N.iloc[0]) <= float(base.thrust_N.iloc[0]) * (1 + 1e-6)
    assert res.case.blade.chord_m.max() <= 1.5 + 1e-9
    assert res.settings["feasible"] and res.success


def test_cp_with_the_tsr_keeps_the_tip_speed():
    case = bem_sheet.load_case("swift_example1_refined")
    V, R = case.operating.wind_speed_m_s, case.rotor.tip_radius_m
    tip = 0.9 * case.operating.omega_rad_s * R  # below the case's own: the TSR must fall
    res = optimize_blade(case, "cp", control_points=3, optimize_tsr=True,
                         max_tip_speed_m_s=tip, max_iterations=30)
    assert res.settings["tsr"] <= tip / V * (1 + 1e-9)
    assert res.case.operating.omega_rad_s * R <= tip * (1 + 1e-9)
    assert math.isclose(res.case.tip_speed_ratio, res.settings["tsr"], rel_tol=1e-12)


def test_blade_case_replaces_only_the_blade():
    case = bem_sheet.load_case("nrel5mw_flat")
    out = blade_case(case, case.blade.chord_m * 0.9, case.blade.twist_deg + 1, 8.0, "aep")
    assert out.control.optimal_tsr == 8.0 and out.rotor == case.rotor
    assert np.allclose(out.blade.chord_m, 0.9 * case.blade.chord_m)
    with pytest.raises(InternalError):
        blade_case(case, -case.blade.chord_m, case.blade.twist_deg, None, "aep")


# --------------------------------------------------------------------------- bad input


@pytest.fixture
def fixed_point_case(tmp_path):
    case = bem_sheet.load_case("nrel5mw_flat").with_overrides(solver="fixed-point")
    return str(write_case(case, tmp_path / "fp.toml"))


@pytest.mark.parametrize("argv, words", [
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--control-points", "18"],
     "control_points: 18: must be a whole number in [2, 17]"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--control-points", "1"],
     "[2, 17]"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--thrust-ratio", "0"],
     "thrust_ratio: 0.0: must be a number > 0"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--max-thrust", "-5"],
     "max_thrust_N"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--max-chord", "0.5"],
     "the constraints cannot be met"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--max-tip-speed", "30"],
     "min_rotor_speed_rpm"),
    (["swift_example1", "--objective", "aep", "--mean-wind", "7.5"], "[control]"),
    (["nrel5mw_flat", "--objective", "aep"], "mean wind"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "0"], "mean_wind_m_s"),
    (["swift_example1_refined", "--objective", "cp", "--max-tip-speed", "10"],
     "tip speed"),
    (["nrel5mw_flat", "--objective", "aep", "--mean-wind", "7.5", "--thrust-ratio", "1",
      "--max-thrust", "1e6"], "not allowed with argument"),
    (["nrel5mw_flat", "--objective", "nope"], "invalid choice"),
    (["swift_example1_refined", "--objective", "cp", "--max-thrust", "1", "--max-iterations",
      "3"], "ended without meeting the constraints (none written): thrust (N)"),
])
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, argv, words):
    err = one_line_2(capsys, ["optimize", *argv, "-o", str(tmp_path / "o.toml")])
    assert words in err, err
    assert not (tmp_path / "o.toml").exists() and not (tmp_path / "o_blade.csv").exists()


def test_a_fixed_point_case_is_refused(capsys, tmp_path, fixed_point_case):
    err = one_line_2(capsys, ["optimize", fixed_point_case, "--objective", "aep",
                              "--mean-wind", "7.5", "-o", str(tmp_path / "o.toml")])
    assert "model.solver" in err and "bracket" in err, err


def test_output_must_be_toml_and_is_not_replaced_without_force(capsys, tmp_path):
    err = one_line_2(capsys, ["optimize", "nrel5mw_flat", "--objective", "aep",
                              "--mean-wind", "7.5", "-o", str(tmp_path / "o.csv")])
    assert ".toml" in err
    (tmp_path / "o.toml").write_text("keep", encoding="utf-8")
    err = one_line_2(capsys, ["optimize", "nrel5mw_flat", "--objective", "aep",
                              "--mean-wind", "7.5", "-o", str(tmp_path / "o.toml")])
    assert "--force" in err or "exists" in err, err
    assert (tmp_path / "o.toml").read_text(encoding="utf-8") == "keep"


def test_a_start_of_other_stations_is_refused():
    case = bem_sheet.load_case("nrel5mw_flat")
    other = replace(case, blade=replace(case.blade, r_m=case.blade.r_m + 0.1))
    with pytest.raises(InputError, match="stations"):
        optimize_blade(case, "aep", mean_wind_m_s=7.5, start=other)


# --------------------------------------------------------------------------- the CLI


def test_cli_writes_a_case_every_command_reads(capsys, tmp_path):
    out = tmp_path / "opt.toml"
    code = main(["optimize", "swift_example1_refined", "--objective", "cp", "--control-points",
                 "3", "--max-iterations", "30", "-o", str(out)])
    o, err = capsys.readouterr()
    assert code == 0, err
    assert out.is_file() and (tmp_path / "opt_blade.csv").is_file()
    assert "cp: baseline" in o and "thrust (N)" in o and "margin" in o
    assert main(["solve", str(out), "--format", "json"]) == 0
    assert main(["optimize", "swift_example1_refined", "--objective", "cp", "--control-points",
                 "3", "--max-iterations", "2", "-o", str(out), "--force"]) == 0


def test_a_trial_blade_past_the_constraints_is_held_at_the_floor():
    """SLSQP's line search may step past the linear constraints: the spline's stations are
    then held at CHORD_FLOOR x the smallest chord (twist at +-180 deg) with derivative 0
    there; a point that meets them is evaluated as it is."""
    from bem_sheet.hawt.optimize_problem import CHORD_FLOOR

    case = bem_sheet.load_case("swift_example1_refined")
    prob, _ = _problem(case, "cp", None, None, None, None, None, 1.0, None, 3, False, None,
                       None, None, 50, 1e-7)
    x = prob.join(np.array([1.0, 0.5, -0.2]), np.array([10.0, 0.0, 200.0]), prob.tsr0)
    chord, twist, c_ok, t_ok = prob.stations_at(x)
    raw_c, raw_t = prob.M @ np.array([1.0, 0.5, -0.2]), prob.M @ np.array([10.0, 0.0, 200.0])
    floor = CHORD_FLOOR * prob.min_chord
    assert (~c_ok).any() and (~t_ok).any()
    assert np.array_equal(chord, np.where(raw_c >= floor, raw_c, floor))
    assert np.all(np.abs(twist) <= 180.0) and np.array_equal(twist[t_ok], raw_t[t_ok])
    g = prob.jac(x)  # finite: the held stations contribute nothing
    assert np.all(np.isfinite(g))
    p = prob.point(x)
    want = -((p.d_chord * c_ok) @ prob.M) * prob.chord_scale / prob.reference
    assert np.allclose(g[:3], want, rtol=1e-14, atol=0)
    x_ok = prob.join(np.full(3, 1.2), np.zeros(3), prob.tsr0)
    assert np.array_equal(prob.stations_at(x_ok)[0], prob.M @ np.full(3, 1.2))


def test_aep_with_the_optimal_tsr_writes_it_into_the_controller(tmp_path):
    case = bem_sheet.load_case("nrel5mw_flat")
    res = optimize_blade(case, "aep", mean_wind_m_s=7.5, control_points=3, optimize_tsr=True,
                         wind_speed_m_s=WIND, max_iterations=3, restarts=0)
    tsr = res.settings["tsr"]
    assert tsr != 7.55 and res.case.control.optimal_tsr == tsr
    assert res.history.tsr.iloc[0] == 7.55 and res.history.tsr.iloc[-1] == tsr
    again = bem_sheet.load_case(write_case(res.case, tmp_path / "t.toml"))
    assert again.control.optimal_tsr == tsr
    got = aep(power_curve(again, WIND), mean_wind_m_s=7.5).aep_MWh
    assert got == pytest.approx(float(res.figures.aep_MWh.iloc[2]), rel=1e-12)


def test_the_aep_gradient_through_the_spline_and_the_tsr():
    """Objective aep: the scaled AEP's and thrusts' Jacobians (energy's exact curve
    derivatives through M, and d/d optimal TSR) against central differences of the same
    functions, on the flat NREL 5-MW (a coarse wind grid)."""
    case = bem_sheet.load_case("nrel5mw_flat")
    prob, _ = _problem(case, "aep", 7.5, None, None, None, None, 1.0, None, 4, True, None,
                       WIND, None, 50, 1e-7)
    cc, *_ = np.linalg.lstsq(prob.M, case.blade.chord_m, rcond=None)
    tc, *_ = np.linalg.lstsq(prob.M, case.blade.twist_deg, rcond=None)
    x = prob.join(cc, tc, 7.4)
    g, J = prob.jac(x), prob.thrust_jac(x)
    h = 1e-5
    for i in (1, 2, 5, 6, 8):  # chord and twist controls mid-span, and the TSR
        e = np.zeros(x.size)
        e[i] = h
        fd = (prob.fun(x + e) - prob.fun(x - e)) / (2 * h)
        fdt = (prob.thrust_fun(x + e) - prob.thrust_fun(x - e)) / (2 * h)
        assert fd == pytest.approx(g[i], rel=1e-4), i
        big = np.abs(J[:, i]) > 1e-3 * np.abs(J[:, i]).max()
        np.testing.assert_allclose(fdt[big], J[big, i], rtol=1e-4, err_msg=str(i))


def test_write_case_keeps_any_title(tmp_path):
    """Quotes, backslashes, control characters and DEL in a title survive the TOML."""
    title = 'a "q" \\ back\nnew\ttab \x7f del \x01 é'
    case = replace(bem_sheet.load_case("swift_example1_refined"), title=title)
    assert bem_sheet.load_case(write_case(case, tmp_path / "t.toml")).title == title
