"""Airfoil loaders, case-file validation and the command line's handling of bad input."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import bem_sheet
from bem_sheet.cli import main
from bem_sheet.errors import InputError
from bem_sheet.inputs.polars import load_airfoil, load_polar
from bem_sheet.model.airfoil import (
    NominalAirfoil,
    Polar,
    PolarWarning,
    viterna_constants,
)

from .conftest import ROOT, write

AERODYN_HEAD = "title\nline2\nline3\n1 Number of airfoil tables in this file\n1.0 Re\n" + \
    "".join(f"0.0 header {i}\n" for i in range(8))


def aerodyn(rows: str) -> str:
    return AERODYN_HEAD + rows + "EOT\n"


# ------------------------------------------------------------------- airfoil loaders

def test_du25_loads_without_a_warning():
    """The shipped DU25_A17 had a repeated alpha row (airfoils/README.md); it is gone."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", PolarWarning)
        p = load_airfoil("DU25_A17")
    assert np.all(np.diff(p.alpha_deg) > 0)
    assert p.full_circle and p.reynolds == 1e6


def test_all_bundled_polars_load_and_cylinders_have_three_rows():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PolarWarning)
        for name in ["Cylinder1", "Cylinder2", "DU21_A17", "DU25_A17", "DU30_A17", "DU35_A17", "DU40_A17",
                     "NACA64_A17", "NACA_0012_Re3.6M_aerodyn", "NACA_0021_Re0.36M_aerodyn"]:
            p = load_airfoil(name)
            assert p.full_circle
    cyl = load_airfoil("Cylinder1")
    assert len(cyl.alpha_deg) == 3
    cl, cd = cyl.coefficients(np.array([-170.0, 10.0, 400.0]))
    assert np.allclose(cd, 0.5) and np.allclose(cl, 0.0)


def test_cactus_file_picks_nearest_reynolds_block_and_says_which():
    p = load_airfoil("NACA_0015", reynolds=3.0e5)
    assert p.reynolds == 3.6e5
    assert "Reynolds Number: 360000" in p.source and "nearest" in p.source
    assert load_airfoil("NACA_0015", reynolds=9e6).reynolds == 1e7
    with pytest.raises(InputError, match="choose one with reynolds"):
        load_airfoil("NACA_0015")


def test_cactus_blocks_differ(shared):
    a = load_polar(shared / "data/sheldahl_klimas/NACA_0018.dat", reynolds=1e5)
    b = load_polar(shared / "data/sheldahl_klimas/NACA_0018.dat", reynolds=2e6)
    assert a.reynolds != b.reynolds
    assert a.coefficients(12.0)[0] != b.coefficients(12.0)[0]


@pytest.mark.parametrize("rows,match", [
    ("0 0.1 0.01\n0 0.2 0.01\n", r"line 15.*appears twice with different"),
    ("5 0.1 0.01\n0 0.2 0.01\n", r"line 15.*must increase"),
    ("0 nan 0.01\n5 0.2 0.01\n", r"line 14.*NaN"),
    ("0 0.1 0.01\n", r"at least two rows"),
    ("0 0.1\n5 0.2 0.3\n", r"line 14.*expected 3 or 4 numbers"),
    ("0 x 0.01\n5 0.2 0.3\n", r"line 14.*not a number"),
])
def test_bad_aerodyn_tables_name_file_and_line(tmp_path, rows, match):
    f = write(tmp_path / "bad.dat", aerodyn(rows))
    with pytest.raises(InputError, match=match) as e:
        load_polar(f)
    assert "bad.dat" in str(e.value)


def test_csv_polar_and_linear_lookup(tmp_path):
    f = write(tmp_path / "p.csv", "# my polar\nalpha_deg,cl,cd\n-10,-1.0,0.02\n0,0.0,0.01\n"
              "10,1.0,0.03\n")
    p = load_polar(f)
    cl, cd = p.coefficients(np.array([5.0, -2.5, 20.0]))
    assert np.allclose(cl, [0.5, -0.25, 1.0]) and np.allclose(cd, [0.02, 0.01 + 0.25 * 0.01, 0.03])
    assert list(p.in_range(np.array([5.0, 20.0]))) == [True, False]
    with pytest.raises(InputError, match="header must be"):
        load_polar(write(tmp_path / "q.csv", "a,b,c\n1,2,3\n2,3,4\n"))


def test_nominal_airfoil_values_and_viterna_continuity():
    nom = NominalAirfoil()
    cl, cd = nom.coefficients(np.array([10.0]))
    a = math.radians(10)
    assert cl[0] == pytest.approx(0.9 * 2 * math.pi * a) and cd[0] == pytest.approx(0.01 + 0.5 * a * a)
    v = NominalAirfoil(post_stall=True, aspect_ratio=25.67)
    assert v.cl_stall == pytest.approx(1.48, abs=0.001) and v.cd_stall == pytest.approx(0.044, abs=5e-4)
    cd_max, kl, kd = v.viterna()
    assert cd_max == pytest.approx(1.11 + 0.018 * 25.67)
    for edge in (15.0, -15.0, 90.0, -90.0, 180.0, -180.0, 165.0, -165.0):
        lo, hi = v.coefficients(np.array([edge - 1e-7, edge + 1e-7]))
        assert abs(lo[0] - lo[1]) < 1e-5 and abs(hi[0] - hi[1]) < 1e-5, edge
    # symmetric section: CL odd, CD even
    x = np.linspace(-179, 179, 359)
    cl, cd = v.coefficients(x)
    cl_m, cd_m = v.coefficients(-x)
    assert np.allclose(cl, -cl_m) and np.allclose(cd, cd_m)
    # at 90 deg: CL = 0, CD = CD_max; past 90 reflected with 0.7
    cl90, cd90 = v.coefficients(np.array([90.0]))
    assert abs(cl90[0]) < 1e-12 and cd90[0] == pytest.approx(cd_max)
    c120 = v.coefficients(np.array([120.0, 60.0]))
    assert c120[0][0] == pytest.approx(-0.7 * c120[0][1]) and c120[1][0] == pytest.approx(c120[1][1])


def test_viterna_extension_of_short_table_is_continuous(tmp_path):
    alpha = np.arange(-10, 16, 1.0)
    cl = 0.1 * alpha + 0.2
    f = write(tmp_path / "short.csv", "alpha_deg,cl,cd\n" + "".join(
        f"{a},{c},{0.01 + 0.0002 * a * a}\n" for a, c in zip(alpha, cl, strict=True)))
    p = load_polar(f)
    assert not p.full_circle
    e = p.viterna_extended(10.0)
    assert e.full_circle
    assert np.allclose(e.coefficients(alpha)[0], cl)
    grid = np.linspace(-180, 180, 7201)
    c_l, c_d = e.coefficients(grid)
    assert np.max(np.abs(np.diff(c_l))) < 0.05 and np.max(np.abs(np.diff(c_d))) < 0.05
    cd_max, kl, kd = viterna_constants(math.radians(15), cl[-1], 0.01 + 0.0002 * 225, 10.0)
    assert e.coefficients(60.0)[1] == pytest.approx(cd_max * math.sin(math.radians(60)) ** 2 +
                                                    kd * math.cos(math.radians(60)), rel=1e-3)
    assert p.viterna_extended(10.0) is not p and load_airfoil("Cylinder1").viterna_extended(5) \
        .full_circle
    full = load_airfoil("Cylinder2")
    assert full.viterna_extended(5.0) is full  # already full circle: unchanged


# ------------------------------------------------------------------- case files

GOOD = """
title = "t"
[rotor]
blades = 3
tip_radius_m = 38.5
hub_radius_m = 1.0
[blade]
sections = 10
chord_m = 1.5
twist_deg = 0.0
airfoil = "nominal"
[operating]
wind_speed_m_s = 10.0
omega_rad_s = 2.2
[model]
tip_loss = true
"""


def case_text(**subs: str) -> str:
    text = GOOD
    for old, new in subs.items():
        old = old.replace("__", " = ").replace("_EQ_", " = ")
        text = text.replace(old, new)
    return text


def test_good_case_loads(tmp_path):
    c = bem_sheet.load_case(write(tmp_path / "c.toml", GOOD))
    assert c.rotor.hub_radius_m == 1.0 and c.model.tip_loss and c.blade.sections == 10
    assert c.blade.r_m[0] == pytest.approx(1.0 + 0.5 * 37.5 / 10)
    assert c.aspect_ratio == pytest.approx(37.5 / 1.5)


@pytest.mark.parametrize("old,new,match", [
    ("blades = 3", "", r"rotor.blades: missing key"),
    ("blades = 3", 'blades = "three"', r"rotor.blades: 'three': must be a whole number"),
    ("chord_m = 1.5", "chord_m = -1.5", r"blade.chord_m: -1.5: must be a number > 0"),
    ("tip_radius_m = 38.5", "tip_radius_m = -3.0", r"rotor.tip_radius_m: -3.0"),
    ("hub_radius_m = 1.0", "hub_radius_m = 40.0", r"rotor.hub_radius_m: 40.0: the hub radius must be smaller"),
    ("sections = 10", "sections = 0", r"blade.sections: 0: must be a whole number in \[1, 1000\]"),
    ('airfoil = "nominal"', 'airfoil = "NACA9999"', r"NACA9999.*bundled airfoils are"),
    ("tip_loss = true", 'tip_loss = "yes"', r"model.tip_loss: 'yes': must be true or false"),
    ("tip_loss = true", 'high_induction = "magic"', r"model.high_induction: 'magic': must be one of: none, glauert, buhl, spera"),
    ("tip_loss = true", 'post_stall = "x"', r"model.post_stall: 'x': must be one of: none, viterna"),
    ("tip_loss = true", 'solver = "newton"', r"model.solver: 'newton'"),
    ("tip_loss = true", "tipp_loss = true", r"model.tipp_loss: unknown key"),
    ("[rotor]", "colour = 3\n[rotor]", r"colour: unknown key"),
    ("omega_rad_s = 2.2", "", r"operating.omega_rad_s: missing key"),
    ("omega_rad_s = 2.2", "omega_rad_s = 2.2\nrotor_speed_rpm = 21", r"not both"),
    ("wind_speed_m_s = 10.0", "wind_speed_m_s = 0.0", r"operating.wind_speed_m_s: 0.0: must be a number in \(0, 200\]"),
    ("hub_radius_m = 1.0", "hub_radius_m = 0.0\n", None),
    ("[operating]", "[operating]\nair_density_kg_m3 = nan", r"air_density_kg_m3: nan"),
    ("title = \"t\"", "title = 3", r"title: 3: must be a text string"),
    ("[blade]", "[blade]\nstations = 'x.csv'", r"blade.stations: unknown key|allowed here"),
])
def test_bad_case_values_name_file_key_value_and_range(tmp_path, old, new, match):
    text = GOOD.replace(old, new, 1)
    path = write(tmp_path / "bad.toml", text)
    if match is None:  # hub radius 0 with hub loss off is fine; with hub loss, an error
        text2 = text.replace("tip_loss = true", "hub_loss = true")
        with pytest.raises(InputError, match=r"model.hub_loss: True: hub loss needs"):
            bem_sheet.load_case(write(tmp_path / "bad2.toml", text2))
        return
    with pytest.raises(InputError, match=match) as e:
        bem_sheet.load_case(path)
    assert "bad.toml" in str(e.value)


def test_not_toml_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="not valid TOML"):
        bem_sheet.load_case(write(tmp_path / "x.toml", "title = \n"))
    with pytest.raises(InputError, match="no such case file"):
        bem_sheet.load_case(tmp_path / "missing.toml")


def test_station_table_errors(tmp_path):
    base = GOOD.replace("sections = 10\nchord_m = 1.5\ntwist_deg = 0.0\nairfoil = \"nominal\"",
                        'stations = "blade.csv"')
    case = write(tmp_path / "c.toml", base)
    write(tmp_path / "blade.csv", "r_m,chord_m,twist_deg,airfoil\n5,1.0,2,nominal\n3,1.0,2,nominal\n")
    with pytest.raises(InputError, match=r"blade.csv: line 3: r_m: 3.0: radii must increase"):
        bem_sheet.load_case(case)
    write(tmp_path / "blade.csv", "r_m,chord_m,twist_deg,airfoil\n5,-1.0,2,nominal\n")
    with pytest.raises(InputError, match=r"line 2: chord_m: -1.0"):
        bem_sheet.load_case(case)
    write(tmp_path / "blade.csv", "r_m,chord_m,twist_deg,airfoil\n50,1.0,2,nominal\n")
    with pytest.raises(InputError, match=r"line 2: r_m: 50.0: must be a number in \(1, 38.5\)"):
        bem_sheet.load_case(case)
    write(tmp_path / "blade.csv", "r,c\n5,1\n")
    with pytest.raises(InputError, match="header must be"):
        bem_sheet.load_case(case)
    write(tmp_path / "blade.csv", "r_m,chord_m,twist_deg,airfoil\n5,1.0,2,mine.csv\n")
    write(tmp_path / "mine.csv", "alpha_deg,cl,cd\n-180,0,1\n180,0,1\n")
    assert bem_sheet.load_case(case).blade.airfoils[0].name == "mine"


def test_overrides_are_validated():
    with pytest.raises(InputError, match="wind_speed_m_s: -1"):
        bem_sheet.solve("swift_example1", wind_speed_m_s=-1)
    with pytest.raises(InputError, match="unknown override"):
        bem_sheet.solve("swift_example1", wnd=3)
    r = bem_sheet.solve("swift_example1", rotor_speed_rpm=21.0)
    assert r.table1.omega_rad_s.iloc[0] == pytest.approx(21 * math.pi / 30)


# ------------------------------------------------------------------- CLI

def test_cli_bad_input_exit_2_one_message_no_traceback(tmp_path):
    bad = write(tmp_path / "bad.toml", GOOD.replace("chord_m = 1.5", "chord_m = -2"))
    proc = subprocess.run([sys.executable, "-m", "bem_sheet.cli", "solve", str(bad)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1 and "blade.chord_m: -2" in proc.stderr


def test_cli_solve_json_shape(capsys):
    assert main(["solve", "swift_example1", "--format", "json", "--wind-speed", "9"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"table1", "table2", "table3"}
    assert out["table1"]["wind_speed_m_s"] == 9.0
    assert len(out["table2"]) == 10
    for key in ["section", "r_m", "a", "a_prime", "a_new", "error", "F", "phi_deg", "alpha_deg",
                "v_rel_m_s", "cl", "cd", "cn", "ct", "thrust_N", "torque_Nm", "converged"]:
        assert key in out["table2"][0]
    assert set(out["table3"]) >= {"thrust_N", "torque_Nm", "power_W", "cp", "ct"}


def test_cli_sweep_csv_to_file_and_cases(tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["sweep", "swift_example1", "--tsr", "4:8:1", "--format", "csv", "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert lines[0].startswith("tsr,wind_speed_m_s,omega_rad_s,pitch_deg,cp,ct,cq")
    assert len(lines) == 6
    assert main(["cases"]) == 0
    assert "swift_example1" in capsys.readouterr().out
    assert main(["sweep", "swift_example1", "--tsr", "4:x:1"]) == 2
    assert main(["sweep", "swift_example1", "--tsr", "4:8:1", "-o", str(tmp_path / "no/such/x.csv")]) == 2


def test_package_does_not_need_shared():
    import bem_sheet.resources as res

    assert "shared" not in str(res.airfoils_dir()) and (ROOT / "airfoils").is_dir()
    polar = load_airfoil("DU21_A17")  # a bundled table, found inside the project
    assert isinstance(polar, Polar) and Path(polar.source).parent == res.airfoils_dir()


def test_original_naca0012_conflicting_duplicate_is_rejected_copy_is_corrected(shared):
    with pytest.raises(InputError, match=r"line 57: alpha -15 deg appears twice with different"):
        load_polar(shared / "data/sheldahl_klimas/NACA_0012_Re3.6M_aerodyn.dat")
    p = load_airfoil("NACA_0012_Re3.6M_aerodyn")
    cl, _ = p.coefficients(np.array([-16.0, 16.0]))
    assert cl[0] == pytest.approx(-cl[1])  # the symmetric section after the correction


def test_sweep_progress_bar_on_a_terminal(monkeypatch, capsys, tmp_path):
    import bem_sheet.cli as cli

    monkeypatch.setattr(cli.sys.stderr, "isatty", lambda: True)
    assert main(["sweep", "swift_example1", "--tsr", "2:12:0.004", "--format", "csv",
                 "-o", str(tmp_path / "s.csv")]) == 0
    err = capsys.readouterr().err
    assert "[########################################] 2501/2501 points" in err
    monkeypatch.setattr(cli.sys.stderr, "isatty", lambda: False)
    assert main(["sweep", "swift_example1", "--tsr", "2:12:0.004", "--format", "csv"]) == 0
    assert "points" not in capsys.readouterr().err


def test_output_to_a_device_writes_through_and_never_replaces_it(tmp_path):
    """-o /dev/stdout or a pipe must be written to, not replaced by a renamed temp file."""
    import os
    import stat

    from bem_sheet.inputs.fileio import atomic_write_text

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    import threading

    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    atomic_write_text(fifo, "hello\n")
    reader.join(5)
    assert got == ["hello\n"]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)  # still a pipe
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]


AIRFOILINFO = """! ------------ AirfoilInfo v1.01.x Input File ----------------------------------
! test polar
DEFAULT                  InterpOrd   ! Interpolation order
@"coords.txt"            NumCoords   ! coordinates (not read)
{ntabs}                  NumTabs     ! Number of airfoil tables in this file.
! data for table 1
{re1}                    Re          ! Reynolds number in millions
0                        Ctrl        ! Control setting
True                     InclUAdata  ! unsteady data follows
-2.5                     alpha0      ! 0-lift angle of attack
14.1                     alpha1      ! stall
Default                  T_f0        ! time constant
! Table of aerodynamics coefficients
{numalf}                 NumAlf      ! Number of data lines in the following table
!    Alpha      Cl      Cd        Cm
-180.0  0.0   0.02   0.0
0.0     0.25  0.01   -0.05
10.0    1.2   0.02   -0.05
180.0   0.0   0.02   0.0
! data for table 2
6.0                      Re          ! Reynolds number in millions
0                        Ctrl        ! Control setting
False                    InclUAdata  ! no unsteady data
4                        NumAlf      ! Number of data lines
-180.0  0.0   0.02   0.0
0.0     0.30  0.009  -0.05
10.0    1.3   0.018  -0.05
180.0   0.0   0.02   0.0
"""


def test_openfast_airfoilinfo_polars(tmp_path, shared):
    """AirfoilInfo v1 (AeroDyn 15): every IEA 15-MW polar loads (its 30-line unsteady block
    skipped, NumAlf rows read), and a two-table file picks the table nearest in Re."""
    import glob

    files = sorted(glob.glob(str(shared / "data/iea15mw/openfast/IEA-15-240-RWT/Airfoils/"
                                          "*Polar*.dat")))
    assert len(files) == 50
    for f in files:
        p = load_polar(f)
        assert p.full_circle and p.reynolds == 3e6 and p.alpha_deg.size == 200, f
    path = write(tmp_path / "two.dat", AIRFOILINFO.format(ntabs=2, re1="3.0", numalf=4))
    with pytest.raises(InputError, match=r"holds 2 tables; choose one with reynolds.*3e\+06, 6e\+06"):
        load_polar(path)
    p = load_polar(path, reynolds=5e6)
    assert p.reynolds == 6e6 and p.cl[1] == 0.30 and "line 24" in p.source
    assert load_polar(path, reynolds=1e6).cl[1] == 0.25
    for kw, match in [(dict(ntabs=2, re1="3.0", numalf=6), r"line 14: NumAlf says 6 rows, found 4"),
                      (dict(ntabs=2, re1="-1", numalf=4), r"line 7: .*Re \(in millions\) must be"),
                      (dict(ntabs=3, re1="3.0", numalf=4), "NumTabs says 3 tables, found 2"),
                      (dict(ntabs="x", re1="3.0", numalf=4), "NumTabs must be a whole number")]:
        bad = write(tmp_path / "bad.dat", AIRFOILINFO.format(**kw))
        with pytest.raises(InputError, match=match):
            load_polar(bad)
    nan = write(tmp_path / "nan.dat", AIRFOILINFO.format(ntabs=2, re1="3.0", numalf=4)
                .replace("0.25  0.01", "nan  0.01"))
    with pytest.raises(InputError, match="line 17.*NaN"):
        load_polar(nan)
