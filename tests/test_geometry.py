"""Rotor geometry (docs/theory.md section 7): precone, tilt, prebend, presweep, shear, yaw.

The reference numbers are CCBlade's (wisdem), recorded in templates/data by
benchmarks/bench_geometry.py --record with the same blades, linear polar lookup and corrections; the flat reference is
bem_sheet itself before the geometry landed (commit 7c029fd).
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import bem_sheet
from bem_sheet.errors import InputError
from bem_sheet.model.geometry import arc_length, local_cone
from bem_sheet.resources import templates_dir

DATA = Path(__file__).parent / "data"
CCBLADE = json.loads((templates_dir() / "data" / "ccblade_geometry.json").read_text())
FLAT = json.loads((DATA / "flat_reference.json").read_text())

#: the cases of benchmarks/bench_geometry.py, as it recorded them: bundled case, overrides
CASES = {name: (c["base"], c["overrides"]) for name, c in CCBLADE["cases"].items()}


def load(name: str):
    base, overrides = CASES[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        case = bem_sheet.load_case(base)
    return case.with_overrides(**overrides) if overrides else case


@pytest.mark.parametrize("name", list(CASES))
def test_power_and_thrust_equal_ccblade(name):
    """TSR 3-12 against CCBlade: the issue asks 1e-6; the worst measured is 1.7e-12."""
    ref = CCBLADE["cases"][name]
    df = bem_sheet.sweep(load(name), tsr=CCBLADE["tsr"])
    assert df.converged.all()
    np.testing.assert_allclose(df.power_W, ref["power_W"], rtol=1e-9)
    np.testing.assert_allclose(df.thrust_N, ref["thrust_N"], rtol=1e-9)
    np.testing.assert_allclose(df.cp, ref["cp"], rtol=1e-9)
    np.testing.assert_allclose(df.ct, ref["ct"], rtol=1e-9)


def test_each_geometry_term_moves_the_power():
    """The terms are not silently ignored: each changes Cp at TSR 8 by more than 1e-4."""
    base = bem_sheet.sweep(load("iea15mw_flat"), tsr=[8.0]).cp.iloc[0]
    case = load("iea15mw")
    for overrides in ({"precone_deg": 4.0}, {"tilt_deg": 6.0}, {"yaw_deg": 10.0},
                      {"shear_exponent": 0.2, "hub_height_m": 150.0}):
        flat = load("iea15mw_flat").with_overrides(**overrides)
        assert abs(bem_sheet.sweep(flat, tsr=[8.0]).cp.iloc[0] - base) > 1e-4, overrides
    assert abs(bem_sheet.sweep(case, tsr=[8.0]).cp.iloc[0] - base) > 1e-3


@pytest.mark.parametrize("name", ["swift_example1", "swift_example1_refined", "nrel5mw_flat"])
def test_flat_rotor_reproduces_the_engine_before_geometry(name):
    ref = FLAT["nrel5mw" if name == "nrel5mw_flat" else name]
    df = bem_sheet.sweep(name, tsr=FLAT["tsr"])
    for col in ("cp", "ct", "power_W", "thrust_N"):
        np.testing.assert_allclose(df[col], ref[col], rtol=1e-12, atol=0)
    r = bem_sheet.solve(name)
    np.testing.assert_allclose(r.table2.a, ref["table2_a"], rtol=1e-12, atol=1e-15)
    for col, value in ref["table3"].items():
        assert r.table3[col].iloc[0] == pytest.approx(value, rel=1e-12)


def test_zero_geometry_given_explicitly_is_the_flat_rotor():
    flat = bem_sheet.load_case("nrel5mw_flat")
    zero = bem_sheet.load_case("nrel5mw").with_overrides(precone_deg=0.0, tilt_deg=0.0)
    assert zero.flat and zero.sectors == 1
    a = bem_sheet.sweep(flat, tsr=[4.0, 8.0, 11.0])
    b = bem_sheet.sweep(zero, tsr=[4.0, 8.0, 11.0])
    np.testing.assert_array_equal(a.cp.to_numpy(), b.cp.to_numpy())


def test_precone_alone_is_the_cosine_rotor_at_light_loading():
    """A coned straight blade: V_x = V cos(beta), V_y = omega r cos(beta) at every station
    (cone = precone), thrust projected by cos(beta), swept radius R cos(beta)."""
    case = load("nrel5mw_precone")
    res = bem_sheet.solve(case)
    t2 = res.table2
    beta = math.radians(2.5)
    np.testing.assert_allclose(t2.cone_deg, 2.5, rtol=1e-12)
    np.testing.assert_allclose(t2.vx_m_s, 8.0 * math.cos(beta), rtol=1e-14)
    np.testing.assert_allclose(t2.vy_m_s, case.operating.omega_rad_s * t2.r_m * math.cos(beta),
                               rtol=1e-14)
    assert case.rotor.swept_radius_m == pytest.approx(63.0 * math.cos(beta), rel=1e-15)


def test_sectors_average_and_symmetry():
    """Tilt alone on an unconed rotor: at azimuth 0 and 180 deg the blade is vertical and
    sees V cos(tilt) with no in-plane wind, so those rows agree; at 90 and 270 deg the
    tilt's in-plane wind V sin(tilt) adds to and subtracts from omega r (eq. G8), so they
    differ. CCBlade's default 4 sectors."""
    case = load("nrel5mw_tilt")
    assert case.sectors == 4
    t2 = bem_sheet.solve(case).table2
    at = {az: t2[np.isclose(t2.azimuth_deg, az)] for az in (0.0, 90.0, 180.0, 270.0)}
    np.testing.assert_allclose(at[0.0].a.to_numpy(), at[180.0].a.to_numpy(), rtol=1e-12)
    assert not np.allclose(at[90.0].a.to_numpy(), at[270.0].a.to_numpy(), rtol=1e-3)
    vy = case.operating.omega_rad_s * at[90.0].r_m.to_numpy()
    np.testing.assert_allclose(at[90.0].vy_m_s - vy, 8.0 * math.sin(math.radians(5.0)),
                               rtol=1e-12)
    # Table 3 is the sum of every row (each row carries its share 1/sectors)
    r = bem_sheet.solve(case)
    assert r.table3.thrust_N.iloc[0] == pytest.approx(r.table2.thrust_N.sum(), rel=1e-13)
    more = bem_sheet.sweep(case.with_overrides(sectors=8), tsr=[8.0]).cp.iloc[0]
    four = bem_sheet.sweep(case, tsr=[8.0]).cp.iloc[0]
    assert more == pytest.approx(four, abs=2e-4)


def test_cone_and_arc_length_helpers():
    r = np.array([1.0, 2.0, 3.0])
    x = -r * math.sin(0.1)
    z = r * math.cos(0.1)
    np.testing.assert_allclose(local_cone(x, z), 0.1, rtol=1e-14)
    s = arc_length(np.array([0.0, 3.0]), np.array([0.0, 4.0]), np.array([0.0, 0.0]))
    assert s[-1] == 5.0


@pytest.mark.parametrize("overrides, key", [
    ({"precone_deg": 50.0}, "rotor.precone_deg"),
    ({"tilt_deg": -46.0}, "rotor.tilt_deg"),
    ({"yaw_deg": 75.0}, "operating.yaw_deg"),
    ({"shear_exponent": 0.2}, "operating.shear_exponent"),
    ({"shear_exponent": 0.2, "hub_height_m": 40.0}, "rotor.hub_height_m"),
    ({"sectors": 0}, "model.sectors"),
])
def test_bad_geometry_is_one_clear_error(overrides, key):
    with pytest.raises(InputError) as err:
        bem_sheet.load_case("nrel5mw_flat").with_overrides(**overrides)
    assert key in str(err.value)


def test_station_geometry_columns_and_tip_extrapolation(tmp_path):
    (tmp_path / "b.csv").write_text("r_m,chord_m,twist_deg,airfoil,prebend_m,presweep_m\n"
                                    "2.0,1.0,10,nominal,0.0,0.0\n5.0,0.8,5,nominal,-0.1,0.05\n"
                                    "8.0,0.6,2,nominal,-0.3,0.1\n")
    (tmp_path / "c.toml").write_text(
        "[rotor]\nblades = 3\ntip_radius_m = 10.0\nhub_radius_m = 1.0\nprecone_deg = 3.0\n"
        "[blade]\nstations = \"b.csv\"\n[operating]\nwind_speed_m_s = 8.0\nrotor_speed_rpm = 60\n"
        "[model]\ntip_loss = true\ntangential_induction = true\n")
    case = bem_sheet.load_case(tmp_path / "c.toml")
    np.testing.assert_allclose(case.blade.prebend_m, [0.0, -0.1, -0.3])
    # the tip continues the last two stations: -0.3 + (-0.2) * 2/3
    assert case.rotor.prebend_tip_m == pytest.approx(-0.3 - 0.2 * 2 / 3)
    assert case.rotor.presweep_tip_m == pytest.approx(0.1 + 0.05 * 2 / 3)
    res = bem_sheet.solve(case)
    assert res.converged and {"cone_deg", "z_az_m", "vx_m_s", "vy_m_s"} <= set(res.table2)
    (tmp_path / "b.csv").write_text("r_m,chord_m,twist_deg,airfoil,prebend\n2.0,1.0,10,nominal,0\n")
    with pytest.raises(InputError, match="header"):
        bem_sheet.load_case(tmp_path / "c.toml")


def test_cli_geometry_flags(capsys):
    import json as _json

    from bem_sheet.cli import main

    assert main(["sweep", "nrel5mw_flat", "--tsr", "8:8:1", "--yaw", "10", "--format",
                 "csv"]) == 0
    csv_out = capsys.readouterr().out
    want_yaw = bem_sheet.sweep(load("nrel5mw_yaw"), tsr=[8.0]).cp.iloc[0]
    assert repr(float(want_yaw))[:10] in csv_out
    assert main(["solve", "nrel5mw_flat", "--precone", "2.5", "--tilt", "5", "--format",
                 "json"]) == 0
    out = _json.loads(capsys.readouterr().out)
    want = bem_sheet.solve(load("nrel5mw_precone").with_overrides(tilt_deg=5.0))
    assert out["table3"]["cp"] == pytest.approx(want.table3.cp.iloc[0], rel=1e-12)
    assert len(out["table2"]) == 17 * 4
    assert main(["sweep", "nrel5mw_flat", "--tsr", "8:8:1", "--shear", "0.2"]) == 2
    assert "hub_height_m" in capsys.readouterr().err
    assert main(["sweep", "nrel5mw_flat", "--tsr", "8:8:1", "--shear", "0.2", "--hub-height",
                 "90"]) == 0
