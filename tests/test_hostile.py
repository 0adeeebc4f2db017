"""Hostile and careless inputs: each case reproduces a reported failure first.

Grading must give every student a row whatever one file holds; nothing bem_sheet writes
runs as a formula; every bad input is exit 2 with one line; outputs respect the umask and
never clobber without --force. Archive bombs are built on the fly (a few MB of work).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np
import openpyxl
import pandas as pd
import pytest

import bem_sheet
from bem_sheet.cli import main, parse_range, to_json
from bem_sheet.course import grading
from bem_sheet.course.assignment import generate, parse_vary, read_roster
from bem_sheet.course.grading import (
    grade,
    read_submission,
    unsaved_formulas,
)
from bem_sheet.errors import InputError
from bem_sheet.inputs import archive
from bem_sheet.inputs.archive import MAX_ARCHIVE_MEMBERS, MAX_PART_BYTES, check_archive
from bem_sheet.inputs.fileio import atomic_path, frame_to_csv, neutralise

from .cli_errors import one_line_exit_2
from .spreadsheet import need_libreoffice
from .test_assignment import fill_from_key

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = (ROOT / "templates" / "swift_example1.toml").read_text(encoding="utf-8")
HOSTILE_NAMES = ['=HYPERLINK("http://x","click")', "+cmd|' /C calc'!A0", "@SUM(1)", "-2+3",
                 "\t=1+1", "\r=2+2"]


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    """A class of four students (one with the id '..'), generated once for this module."""
    tmp = tmp_path_factory.mktemp("klass")
    roster = tmp / "roster.csv"
    lines = ["student_id,name", "s01,Ada", "s02,Bea", "s03,Cy", "..,Dot"]
    roster.write_text("\n".join(lines) + "\n", encoding="utf-8")
    res = generate("swift_example1", roster, tmp / "out",
                   vary={"operating.wind_speed_m_s": (7, 11)}, seed=3)
    manifest = json.loads((res.folder / "manifest.json").read_text())
    return res.folder, manifest


def key_of(folder: Path, stem: str) -> Path:
    return folder / "keys" / f"{stem}_key.xlsx"


def student_of(folder: Path, stem: str) -> Path:
    return folder / "students" / f"{stem}.xlsx"


# --------------------------------------------------------------------------- issue 26: inputs
# Every reader's values go through one validator (bem_sheet/inputs/validate.py) and the parse
# caps of bem_sheet/inputs/limits.py; each bad input below is built on the fly.

IEA = ROOT / "templates" / "iea15mw"
IEA_DECK = "IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_AeroDyn15.dat"
IEA_BLADE = "IEA-15-240-RWT/IEA-15-240-RWT_AeroDyn15_blade.dat"
IEA_POLAR = "IEA-15-240-RWT/Airfoils/IEA-15-240-RWT_AeroDyn15_Polar_20.dat"
IEA_WINDIO = IEA / "windio" / "IEA-15-240-RWT.yaml"


@pytest.fixture
def iea_copy(tmp_path):
    """A copy of the bundled IEA 15-MW deck, to break."""
    dest = tmp_path / "iea"
    shutil.copytree(IEA, dest)
    return dest


def _edit_lines(path: Path, edit) -> None:
    lines = path.read_text(encoding="utf-8").split("\n")
    edit(lines)
    path.write_text("\n".join(lines), encoding="utf-8")


def _node_rows(lines: list[str]) -> list[int]:
    """Indices of the blade file's node rows (the lines after the two header lines)."""
    i0 = next(i for i, s in enumerate(lines) if "NumBlNds" in s)
    return list(range(i0 + 3, i0 + 3 + int(lines[i0].split()[0])))


def _set_field(lines: list[str], i: int, col: int, value: str) -> None:
    f = lines[i].split()
    f[col] = value
    lines[i] = "  ".join(f)


def test_every_source_goes_through_the_one_validator(monkeypatch):
    from bem_sheet.inputs import case as case_module
    from bem_sheet.inputs import design_args as design
    from bem_sheet.inputs import validate

    seen = []

    def spy(*args):
        seen.append(args[-1].count[0])
        return validate.validate_rotor(*args)

    monkeypatch.setattr(case_module, "validate_rotor", spy)
    monkeypatch.setattr(design, "validate_rotor", spy)
    for spec in ("swift_example1", "nrel5mw", IEA / IEA_DECK, IEA_WINDIO):
        bem_sheet.load_case(spec)
    bem_sheet.design_rotor(blades=3, tip_radius_m=40, design_tsr=7)
    assert [Path(s).name for s in seen] == ["swift_example1.toml", "nrel5mw_blade.csv",
                                            "IEA-15-240-RWT_AeroDyn15_blade.dat",
                                            "IEA-15-240-RWT.yaml", "design"]


def test_deck_numblnds_smaller_than_its_rows_is_refused(iea_copy, capsys):
    # reported: NumBlNds 10 of 50 rows integrated the 25 m blade to 121 m (Cp 0.093, not 0.401)
    _edit_lines(iea_copy / IEA_BLADE, lambda L: L.__setitem__(
        next(i for i, s in enumerate(L) if "NumBlNds" in s),
        next(s for s in L if "NumBlNds" in s).replace("50 ", "10 ", 1)))
    err = one_line_exit_2(capsys, ["solve", str(iea_copy / IEA_DECK)])
    assert "AeroDyn15_blade.dat" in err and "NumBlNds" in err and "50 node rows" in err


def test_deck_nodes_short_of_the_tip_are_refused(iea_copy, capsys):
    def cut(L: list[str]) -> None:  # a consistent count, but the nodes end at mid-span
        rows = _node_rows(L)
        i0 = rows[0] - 3
        L[i0] = L[i0].replace("50 ", "30 ", 1)
        del L[rows[30]:rows[-1] + 1]

    _edit_lines(iea_copy / IEA_BLADE, cut)
    err = one_line_exit_2(capsys, ["solve", str(iea_copy / IEA_DECK)])
    assert "AeroDyn15_blade.dat" in err and "BlSpn" in err and "short of the tip" in err


@pytest.mark.parametrize("col, value, word", [(4, "1e6", "BlTwist"), (5, "1e158", "BlChord")])
def test_deck_station_values_get_the_case_file_ranges(iea_copy, capsys, col, value, word):
    _edit_lines(iea_copy / IEA_BLADE, lambda L: _set_field(L, _node_rows(L)[20], col, value))
    err = one_line_exit_2(capsys, ["solve", str(iea_copy / IEA_DECK)])
    assert "AeroDyn15_blade.dat" in err and word in err and "line " in err


def test_deck_tip_radius_is_named_as_elastodyn_names_it(iea_copy, capsys):
    ed = iea_copy / "IEA-15-240-RWT-Monopile/IEA-15-240-RWT-Monopile_ElastoDyn.dat"
    _edit_lines(ed, lambda L: L.__setitem__(
        next(i for i, s in enumerate(L) if "TipRad" in s),
        "1e160                  TipRad      - The distance from the rotor apex to the blade tip"))
    err = one_line_exit_2(capsys, ["solve", str(iea_copy / IEA_DECK)])
    assert "ElastoDyn.dat" in err and ": TipRad: 1e+160" in err and "rotor." not in err


def test_deck_negative_drag_is_refused(iea_copy, capsys):
    # reported: CD = -5 in one AirfoilInfo row gave Cp -251
    def neg(L: list[str]) -> None:
        i = next(i for i, s in enumerate(L) if "NumAlf" in s) + 100
        _set_field(L, i, 2, "-5")

    _edit_lines(iea_copy / IEA_POLAR, neg)
    err = one_line_exit_2(capsys, ["solve", str(iea_copy / IEA_DECK)])
    assert "Polar_20.dat" in err and ": CD:" in err and ">= 0" in err


def test_blspn_error_prints_plain_numbers(iea_copy, capsys):
    _edit_lines(iea_copy / IEA_BLADE, lambda L: _set_field(L, _node_rows(L)[20], 0, "1.0"))
    err = one_line_exit_2(capsys, ["solve", str(iea_copy / IEA_DECK)])
    assert "BlSpn" in err and "1.0" in err and "np.float64" not in err


def test_a_tab_in_the_aerodyn_header_still_reads_as_a_deck(iea_copy):
    deck = iea_copy / IEA_DECK
    _edit_lines(deck, lambda L: L.__setitem__(0, L[0].replace(" ", "\t")))
    assert "\t" in deck.read_text(encoding="utf-8").split("\n")[0]
    case = bem_sheet.load_case(deck)
    ref = bem_sheet.load_case(IEA / IEA_DECK)
    assert case.blade.sections == ref.blade.sections and case.rotor.tip_radius_m == 120.97


def _windio(tmp_path: Path, line_no: int, old: str, new: str) -> Path:
    """The bundled windIO file with ``old`` replaced by ``new`` on its line ``line_no``."""
    lines = IEA_WINDIO.read_text(encoding="utf-8").split("\n")
    assert old in lines[line_no - 1], (line_no, lines[line_no - 1][:80])
    lines[line_no - 1] = lines[line_no - 1].replace(old, new, 1)
    out = tmp_path / "turbine.yaml"
    out.write_text("\n".join(lines), encoding="utf-8")
    return out


WINDIO_PROBES = [
    # (line, old, new, the key the message must name, reported result)
    (23, "values: [0.27217629557079365", "values: [1000000.0",
     "outer_shape_bem.twist.values[0]"),                                   # Cp -0.387
    (576, "[-3.14, 3.14]", "[-31.4, 31.4]", "airfoils[0] (circular).c_l.grid[0]"),  # Cp -0.545
    (19, "grid: [0.0,", "grid: [-0.5,", "outer_shape_bem.chord.grid[0]"),         # Cp 0.450
    (16, "grid: [0.0, 0.02,", "grid: [0.0, 3.0,", "airfoil_position.grid[1]"),    # Cp 0.335
    (580, "values: [0.35, 0.35]", "values: [-1, -1]", "airfoils[0] (circular).c_d.values[0]"),
    (397, "diameter: 7.94", "diameter: -10", "components.hub.diameter"),
    (398, "cone_angle: 0.06981317007977318", "cone_angle: 100", "components.hub.cone_angle"),
    (17, "labels: [circular,", "labels: [[a, b],", "airfoil_position.labels[0]"),  # TypeError
    (16, "grid: [0.0,", "grid: [abc,", "airfoil_position.grid[0]"),               # ValueError
    (574, "re: 3000000.0", "re: -5", "airfoils[0] (circular).re"),
    (954, "air_density: 1.225", "air_density: -1", "environment.air_density"),
    (941, "tsr: 9.0", "tsr: 1e9", "control.torque.tsr"),
    (8, "hub_height: 150.", "hub_height: -150.", "assembly.hub_height"),
]


@pytest.mark.parametrize("line_no, old, new, key", WINDIO_PROBES,
                         ids=[p[3].rsplit(".", 1)[-1] for p in WINDIO_PROBES])
def test_windio_values_are_checked_under_their_own_keys(tmp_path, capsys, line_no, old, new,
                                                        key):
    path = _windio(tmp_path, line_no, old, new)
    err = one_line_exit_2(capsys, ["solve", str(path)])
    assert "turbine.yaml" in err and key in err, err
    assert "rotor." not in err and "blade." not in err.replace("components.blade.", "")


def test_windio_file_is_parsed_once(monkeypatch):
    from bem_sheet.inputs import windio

    calls = []
    real = windio.load_yaml
    monkeypatch.setattr(windio, "load_yaml", lambda *a: calls.append(1) or real(*a))
    case = bem_sheet.load_case(IEA_WINDIO)
    assert len(calls) == 1 and case.blade.sections > 2


def test_windio_size_and_item_caps_refuse_before_parsing(tmp_path, capsys, monkeypatch):
    from bem_sheet.inputs import limits

    # reported: 1.4 MB (200 000 items) took 27 s and 294 MB; 6.2 MB was killed at 120 s
    def never(*a, **k):
        raise AssertionError("the file was parsed")

    monkeypatch.setattr(limits, "_yaml_loader", never)
    many = tmp_path / "many.yaml"
    many.write_text("a: [" + ", ".join(["0.1"] * 200_000) + "]\n", encoding="utf-8")
    err = one_line_exit_2(capsys, ["solve", str(many)])
    assert "many.yaml" in err and f"{limits.MAX_YAML_ITEMS:,}" in err
    big = tmp_path / "big.yaml"
    big.write_bytes(b"# " + b"x" * limits.MAX_WINDIO_BYTES + b"\n")
    err = one_line_exit_2(capsys, ["solve", str(big)])
    assert "big.yaml" in err and f"{limits.MAX_WINDIO_BYTES:,}" in err


def test_yaml_nodes_are_counted_while_composing(tmp_path, monkeypatch):
    from bem_sheet.inputs import limits

    monkeypatch.setattr(limits, "MAX_YAML_ITEMS", 50)
    with pytest.raises(InputError, match="more than 50 values"):
        limits.load_yaml("a:\n" + "".join(f"  k{i}: {i}\n" for i in range(30)), "x.yaml")
    assert limits.load_yaml("a: [1, 2]\n", "x.yaml") == {"a": [1, 2]}


@pytest.mark.parametrize("name, text, word", [
    ("deep.toml", "a = " + "[" * 5000 + "]" * 5000 + "\n", "nest deeper"),
    ("deep.yaml", "[" * 5000 + "]" * 5000 + "\n", "nest deeper"),
    ("dotted.toml", ".".join(["a"] * 300) + " = 1\n", "nests deeper"),
    ("indented.yaml", "".join(" " * i + "a:\n" for i in range(100)) + " " * 100 + "b: 1\n",
     "nest deeper"),
    ("digits.toml", "title = 'x'\na = " + "9" * 5000 + "\n", "5,000 digits"),
    ("digits.yaml", "a: " + "9" * 5000 + "\n", "5,000 digits"),
])
def test_nesting_and_number_size_caps(tmp_path, capsys, name, text, word):
    # reported: RecursionError, and "Exceeds the limit (4300 digits)", both exit 1
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    err = one_line_exit_2(capsys, ["solve", str(path)])
    assert name in err and word in err


def test_toml_strings_and_comments_are_not_counted(tmp_path):
    from bem_sheet.inputs.limits import MAX_NESTING_DEPTH, load_toml

    text = f'title = "{"[" * 500}"\n# {"{" * 500}\nx = """{"9" * 500}"""\n'
    assert load_toml(text, "t.toml")["title"] == "[" * 500
    ok = "a = " + "[" * MAX_NESTING_DEPTH + "]" * MAX_NESTING_DEPTH + "\n"
    assert load_toml(ok, "t.toml")["a"] is not None


def test_station_count_cap(tmp_path, capsys):
    from bem_sheet.inputs.limits import MAX_STATIONS

    # reported: a 20 000-row table made `workbook` run past 120 s
    rows = "\n".join(f"{1 + 60 * k / 20_000:.6f},3.0,5.0,DU40_A17" for k in range(20_000))
    (tmp_path / "blade.csv").write_text("r_m,chord_m,twist_deg,airfoil\n" + rows + "\n",
                                        encoding="utf-8")
    (tmp_path / "c.toml").write_text(
        "[rotor]\nblades = 3\ntip_radius_m = 63.0\nhub_radius_m = 1.5\n[blade]\n"
        'stations = "blade.csv"\n[operating]\nwind_speed_m_s = 8.0\nrotor_speed_rpm = 9.0\n',
        encoding="utf-8")
    err = one_line_exit_2(capsys, ["workbook", str(tmp_path / "c.toml"), "-o",
                                   str(tmp_path / "w.xlsx")])
    assert "blade.csv" in err and f"at most {MAX_STATIONS}" in err
    assert not (tmp_path / "w.xlsx").exists()


def test_overflowing_sizes_are_refused(tmp_path, capsys):
    # reported: tip 1e160 with chord 1e158: OverflowError (exit 1)
    text = EXAMPLE.replace("tip_radius_m = 38.5", "tip_radius_m = 1e160")
    (tmp_path / "big.toml").write_text(text.replace("chord_m = 1.5", "chord_m = 1e158"),
                                       encoding="utf-8")
    err = one_line_exit_2(capsys, ["solve", str(tmp_path / "big.toml")])
    assert "big.toml" in err and "rotor.tip_radius_m" in err and "1000" in err
    (tmp_path / "c.toml").write_text(EXAMPLE.replace("chord_m = 1.5", "chord_m = 1e158"),
                                     encoding="utf-8")
    err = one_line_exit_2(capsys, ["solve", str(tmp_path / "c.toml")])
    assert "blade.chord_m" in err


@pytest.mark.parametrize("rows", [
    ["-10,0.5,0", "0,0.6,0", "20,1.0,0"],            # C_D = 0: chord null in JSON
    ["-10,0,0.01", "0,0,0.01", "20,0,0.01"],         # C_L = 0
    ["-10,-0.5,0.01", "0,-0.6,0.01", "20,-1,0.01"],  # C_L < 0: negative chords
])
def test_design_polars_without_positive_lift_to_drag(tmp_path, capsys, rows):
    polar = tmp_path / "p.csv"
    polar.write_text("alpha_deg,cl,cd\n" + "\n".join(rows) + "\n", encoding="utf-8")
    err = one_line_exit_2(capsys, ["design", "--blades", "3", "--radius", "40", "--tsr", "7",
                                   "--airfoil", str(polar), "-o", str(tmp_path / "r.toml")])
    assert "p.csv" in err and "--airfoil" in err and "lift-to-drag" in err
    assert not (tmp_path / "r.toml").exists()


def test_design_radius_past_the_cap(capsys):
    err = one_line_exit_2(capsys, ["design", "--blades", "3", "--radius", "1e308", "--tsr", "7",
                                   "--format", "json"])
    assert "--radius" in err and "1000" in err


def test_polar_with_negative_drag_is_refused_in_a_csv(tmp_path):
    polar = tmp_path / "p.csv"
    polar.write_text("alpha_deg,cl,cd\n-10,0.5,0.01\n0,0.6,-0.01\n20,1.0,0.02\n",
                     encoding="utf-8")
    with pytest.raises(InputError, match=r"p\.csv: line 3: CD: -0\.01: C_D must be"):
        bem_sheet.load_polar(polar)


def test_a_controller_whose_power_is_negative_everywhere_is_refused(tmp_path, capsys):
    # reported: fine_pitch_deg = 89 gave AEP -176 608 MWh and capacity factor -4.03, exit 0
    text = (ROOT / "templates" / "nrel5mw.toml").read_text(encoding="utf-8")
    assert "fine_pitch_deg = 0.0" in text
    (tmp_path / "fp.toml").write_text(text.replace("fine_pitch_deg = 0.0", "fine_pitch_deg = 89"),
                                      encoding="utf-8")
    shutil.copy(ROOT / "templates" / "nrel5mw_blade.csv", tmp_path)
    err = one_line_exit_2(capsys, ["power-curve", str(tmp_path / "fp.toml"), "--mean-wind",
                                   "7.5"])
    assert "fp.toml" in err and "control" in err and "fine_pitch_deg" in err


def test_dmst_winds_outside_0_200_are_refused(tmp_path, capsys):
    # reported: rotor_speed_rpm = 1e9 or --x 0.000001 gave a wind of 7.5e7 m/s, 1.7e24 W
    text = (ROOT / "templates" / "sandia_5m.toml").read_text(encoding="utf-8")
    fast = tmp_path / "fast.toml"
    fast.write_text(text.replace("rotor_speed_rpm = 150.0", "rotor_speed_rpm = 1e9"),
                    encoding="utf-8")
    assert "1e9" in fast.read_text(encoding="utf-8")
    err = one_line_exit_2(capsys, ["vawt", str(fast), "--model", "dmst"])
    assert "fast.toml" in err and "vawt.rotor_speed_rpm" in err and "200 m/s" in err
    err = one_line_exit_2(capsys, ["vawt", "sandia_5m", "--model", "dmst", "--x", "0.000001"])
    assert "200" in err and "wind" in err
    odd = tmp_path / "odd.toml"
    odd.write_text(text.replace("streamtubes = 36", "streamtubes = 35"), encoding="utf-8")
    err = one_line_exit_2(capsys, ["vawt", str(odd), "--model", "dmst"])
    assert "odd.toml" in err and "dmst.streamtubes" in err


def test_cp_above_betz_is_an_internal_error_naming_the_case(capsys, monkeypatch):
    from dataclasses import replace

    import numpy as np

    from bem_sheet import api
    from bem_sheet.inputs import case as case_module
    from bem_sheet.model.airfoil import Polar

    # with a high-induction correction (the check's domain: momentum theory holds throughout)
    good = bem_sheet.load_case("swift_example1").with_overrides(high_induction="buhl")
    # a polar no reader accepts (C_D < 0) pushes the blade forward: Cp far above 16/27
    bad_polar = Polar("thrust", np.array([-180.0, 180.0]), np.array([1.0, 1.0]),
                      np.array([-1.0, -1.0]))
    bad = replace(good, blade=replace(good.blade, airfoils=(bad_polar,)))
    with pytest.raises(bem_sheet.errors.InternalError, match="swift_example1.*Betz"):
        bem_sheet.solve(bad)
    monkeypatch.setattr(case_module, "load_case", lambda p: bad)
    monkeypatch.setattr(api, "load_case", lambda p: bad)
    code = main(["solve", "swift_example1"])
    err = capsys.readouterr().err
    assert code == 1 and "Betz" in err and "Traceback" not in err


# --------------------------------------------------------------------------- grading


def test_xlsm_and_upper_case_submissions_needing_recalculation_are_graded(klass, tmp_path,
                                                                          monkeypatch):
    need_libreoffice()
    folder, manifest = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    fill_from_key(student_of(folder, "s01"), key_of(folder, "s01"), subs / "s01.xlsm",
                  manifest["students"]["s01"]["graded"])
    fill_from_key(student_of(folder, "s02"), key_of(folder, "s02"), subs / "S02.XLSX",
                  manifest["students"]["s02"]["graded"])
    # the student id '..' would name a folder above the temporary one
    fill_from_key(student_of(folder, "student"), key_of(folder, "student"), subs / "x.xlsx",
                  manifest["students"][".."]["graded"])
    private = tmp_path / "tmp"  # the temporary folders grading makes go here, and must go
    private.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(private))
    res = {r.student_id: r for r in grade(folder, subs, tmp_path / "g.xlsx")}
    for sid in ("s01", "s02", ".."):
        assert res[sid].status == "graded" and res[sid].score_pct == 100.0, res[sid]
        assert "recalculated with LibreOffice" in res[sid].note
    assert list(private.iterdir()) == []
    assert sorted(p.name for p in subs.iterdir()) == ["S02.XLSX", "s01.xlsm", "x.xlsx"]


def test_a_cell_at_xfd1048576_costs_nothing(klass, tmp_path):
    folder, manifest = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    wb = openpyxl.load_workbook(key_of(folder, "s01"))
    wb["BEM.Basic"]["XFD1048576"] = "=1+1"  # a formula with no saved value, far away
    wb.save(subs / "s01.xlsx")
    assert (subs / "s01.xlsx").stat().st_size < 200_000
    # only stored cells are looked at: the formulas of the key have values (openpyxl kept
    # none of them, so all count), the far cell is one of them
    n = unsaved_formulas(subs / "s01.xlsx")
    formulas = sum(c.data_type == "f" for ws in wb.worksheets for row in ws.iter_rows(max_row=400, max_col=40) for c in row)
    assert n == formulas + 1


def _bomb(path: Path, part_bytes: int, members: int = 1) -> Path:
    """A zip whose one sheet part expands to ``part_bytes`` of XML (compresses ~1000:1)."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("[Content_Types].xml", "<Types/>")
        chunk = b"<c r=\"A1\"><v>0</v></c>" * 4096
        with z.open("xl/worksheets/sheet1.xml", "w", force_zip64=True) as fh:
            written = 0
            while written < part_bytes:
                fh.write(chunk)
                written += len(chunk)
        for i in range(members - 1):
            z.writestr(f"xl/media/m{i}.bin", b"")
    return path


def test_archive_bombs_are_refused_before_parsing_and_grading_goes_on(klass, tmp_path,
                                                                       monkeypatch):
    folder, manifest = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    _bomb(subs / "s01.xlsx", MAX_PART_BYTES + 2**20)  # over the per-part limit
    _bomb(subs / "s02.xlsx", 4 * 2**20)  # under it, but expands far beyond the ratio limit
    _bomb(subs / "s03.xlsx", 1000, members=MAX_ARCHIVE_MEMBERS + 5)
    assert (subs / "s01.xlsx").stat().st_size < 1_000_000
    shutil.copy(key_of(folder, "student"), subs / "student.xlsx")
    parsed: list[str] = []
    real = openpyxl.load_workbook

    def counting(f, *a, **k):
        parsed.append(getattr(f, "name", str(f)))
        return real(f, *a, **k)

    monkeypatch.setattr(grading.openpyxl, "load_workbook", counting)
    res = {r.student_id: r for r in grade(folder, subs, tmp_path / "g.xlsx")}
    for sid, word in (("s01", "per part"), ("s02", "-fold"), ("s03", "parts")):
        assert res[sid].status == "refused" and word in res[sid].note, res[sid]
    assert res[".."].status == "graded" and res[".."].score_pct == 100.0
    # no bomb was parsed; the good submission and its key once each
    assert not [p for p in parsed if Path(p).name.startswith(("s01", "s02", "s03"))]
    assert sum(Path(p).name == "student.xlsx" for p in parsed) == 1
    assert "refused" in check_archive(subs / "s01.xlsx")


def test_duplicates_and_name_id_conflicts_follow_the_stated_rule(klass, tmp_path):
    folder, manifest = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    # s01: an empty copy sorts first, the real work is "s01 (1).xlsx"
    shutil.copy(student_of(folder, "s01"), subs / "s01.xlsx")
    shutil.copy(key_of(folder, "s01"), subs / "s01 (1).xlsx")
    # a file named for s02 holds s03's workbook
    shutil.copy(key_of(folder, "s03"), subs / "s02.xlsx")
    res = {r.student_id: r for r in grade(folder, subs, tmp_path / "g.xlsx")}
    assert res["s01"].status == "graded" and res["s01"].score_pct == 100.0
    assert res["s01"].file == "s01 (1).xlsx" and "duplicate: s01.xlsx" in res["s01"].note
    assert res["s03"].status == "graded" and res["s03"].score_pct == 100.0
    assert "named for student 's02'" in res["s03"].note
    assert res["s02"].status == "missing" and "holds the workbook of student 's03'" in res["s02"].note
    summary = pd.read_csv(tmp_path / "g.csv", keep_default_na=False)
    assert "duplicate for student 's01'" in " ".join(summary.note)


def test_missing_key_and_bad_manifests(klass, tmp_path, capsys):
    folder, manifest = klass
    copy = tmp_path / "copy"
    shutil.copytree(folder, copy)
    (copy / "keys" / "s01_key.xlsx").unlink()
    subs = tmp_path / "subs"
    subs.mkdir()
    shutil.copy(key_of(folder, "s01"), subs / "s01.xlsx")
    shutil.copy(key_of(folder, "s02"), subs / "s02.xlsx")
    res = {r.student_id: r for r in grade(copy, subs, tmp_path / "g.xlsx")}
    assert res["s01"].status == "no key" and "s01_key.xlsx" in res["s01"].note
    assert res["s02"].status == "graded" and res["s02"].score_pct == 100.0
    for text, word in [("{not json", "not valid JSON"), ("[]", "JSON object"),
                       ('{"sheet": "BEM.Basic", "students": {"a": {"key": "../../etc/passwd", '
                        '"graded": []}}}', "inside the assignment folder"),
                       ('{"sheet": "BEM.Basic", "students": {"a": {"key": "k.xlsx", '
                        '"graded": [{"cell": "=A1"}]}}}', "graded"),
                       ('{"sheet": "Nope", "students": {}}', "sheet")]:
        (copy / "manifest.json").write_text(text, encoding="utf-8")
        err = one_line_exit_2(capsys, ["grade", str(copy), str(subs), "-o",
                                       str(tmp_path / "h.xlsx")])
        assert word in err and "manifest.json" in err


def test_grade_never_clobbers_the_report_or_its_csv(klass, tmp_path, capsys):
    folder, _ = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    (tmp_path / "R.csv").write_text("precious", encoding="utf-8")
    err = one_line_exit_2(capsys, ["grade", str(folder), str(subs), "-o", str(tmp_path / "R.xlsx")])
    assert "R.csv" in err and "--force" in err
    assert (tmp_path / "R.csv").read_text() == "precious" and not (tmp_path / "R.xlsx").exists()
    assert main(["grade", str(folder), str(subs), "-o", str(tmp_path / "R.xlsx"), "--force"]) == 0
    assert (tmp_path / "R.csv").read_text() != "precious"


def test_sigterm_leaves_no_temporary_files(tmp_path):
    """A kill (SIGTERM) mid-write runs every clean-up: no hidden .X.tmp file stays."""
    script = (
        "import os, signal, sys\n"
        "from pathlib import Path\n"
        "from bem_sheet import cli\n"
        "from bem_sheet.inputs.fileio import atomic_path\n"
        "def job(args):\n"
        f"    with atomic_path(Path({str(tmp_path)!r}) / 'out.xlsx') as tmp:\n"
        "        tmp.write_text('half')\n"
        "        os.kill(os.getpid(), signal.SIGTERM)\n"
        "        signal.pause()\n"
        "    return 0\n"
        "cli.cmd_cases = job\n"
        "sys.exit(cli.main(['cases']))\n")
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 143, proc.stderr
    assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())


# --------------------------------------------------------------------------- no formulas


def test_neutralise_rule():
    for name in HOSTILE_NAMES:
        assert neutralise(name) == "'" + name
    assert neutralise("Ada") == "Ada" and neutralise(-2.5) == -2.5 and neutralise(3) == 3
    df = pd.DataFrame({"name": HOSTILE_NAMES + ["ok"], "x": [-1.0, 2, 3, 4, 5, 6, 7]})
    back = pd.read_csv(io.StringIO(frame_to_csv(df)), keep_default_na=False)
    assert back.x.dtype.kind == "f" and back.x.iloc[0] == -1.0
    assert all(v.startswith("'") for v in back.name.iloc[:-1]) and back.name.iloc[-1] == "ok"


def test_answers_and_grade_csvs_never_hold_a_live_formula(tmp_path):
    roster = tmp_path / "r.csv"
    with roster.open("w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["student_id", "name"])
        w.writerows([f"h{i}", n] for i, n in enumerate(HOSTILE_NAMES))
        w.writerow(["h9", "Ann\u0007Bell"])
    names = {s.student_id: s.name for s in read_roster(roster)}
    assert names["h4"] == "\t=1+1"  # the tab that hides the '=' is kept
    assert names["h9"] == "Ann\ufffdBell"  # the bell that openpyxl cannot store is replaced
    res = generate("swift_example1", roster, tmp_path / "o")
    assert (res.folder / "manifest.json").is_file()
    subs = tmp_path / "s"
    subs.mkdir()
    grade(res.folder, subs, tmp_path / "g.xlsx")
    for path in (res.folder / "answers.csv", tmp_path / "g.csv"):
        text = path.read_text(encoding="utf-8")
        df = pd.read_csv(path, keep_default_na=False, dtype=str)
        for col in df.columns:
            for v in df[col]:
                assert not v.startswith(("=", "+", "@", "\t", "\r")), (path.name, col, v)
                if v.startswith("-"):
                    float(v)  # a negative number, not text
        assert "'=HYPERLINK" in text and "'-2+3" in text and "'@SUM(1)" in text
    answers = pd.read_csv(res.folder / "answers.csv")
    assert answers.power_W.dtype.kind == "f"


def test_control_characters_in_a_title_are_cleaned_in_the_workbook(tmp_path):
    case = tmp_path / "c.toml"
    case.write_text(EXAMPLE.replace('title = "Swift Example 1 (GE 1.5 MW)"',
                                    'title = "bell\\u0007 =SUM(1)"'), encoding="utf-8")
    path = bem_sheet.write_workbook(case, tmp_path / "w.xlsx", sweep_points=5)
    c = openpyxl.load_workbook(path)["BEM.Basic"]["A1"]
    assert c.value == "bell\ufffd =SUM(1)" and c.data_type == "s"


# --------------------------------------------------------------------------- one line, exit 2


def test_case_file_encodings(tmp_path, capsys):
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + EXAMPLE.encode("utf-8"))
    assert bem_sheet.load_case(bom).rotor.blades == 3
    ansi = tmp_path / "ansi.toml"
    ansi.write_bytes(EXAMPLE.replace("Swift Example 1", "Swift \u00c9xample").encode("cp1252"))
    err = one_line_exit_2(capsys, ["solve", str(ansi)])
    assert "ansi.toml" in err and "not UTF-8" in err and "CSV UTF-8" in err


def test_stations_csv_encodings(tmp_path, capsys):
    shutil.copy(ROOT / "templates" / "nrel5mw.toml", tmp_path / "n.toml")
    text = (ROOT / "templates" / "nrel5mw_blade.csv").read_text(encoding="utf-8")
    csv_text = "# Jos\u00e9's copy\n" + text  # airfoil names resolve to the bundled tables
    (tmp_path / "nrel5mw_blade.csv").write_bytes(b"\xef\xbb\xbf" + csv_text.encode("utf-8"))
    assert bem_sheet.load_case(tmp_path / "n.toml").blade.sections == 17
    (tmp_path / "nrel5mw_blade.csv").write_bytes(csv_text.encode("cp1252"))
    err = one_line_exit_2(capsys, ["solve", str(tmp_path / "n.toml")])
    assert "nrel5mw_blade.csv" in err and "not UTF-8" in err


def test_json_output_never_holds_nan():
    text = to_json({"x": float("nan"), "y": [1.0, float("inf")], "z": {"w": -float("inf")}})
    assert json.loads(text) == {"x": None, "y": [1.0, None], "z": {"w": None}}


def test_a_full_disk_is_one_line(capsys):
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    err = one_line_exit_2(capsys, ["solve", "swift_example1", "-o", "/dev/full", "--force"])
    assert "/dev/full" in err and "No space left" in err


def test_cactus_block_with_nonpositive_reynolds(tmp_path, capsys):
    polar = tmp_path / "p.dat"
    polar.write_text("Reynolds Number: 0\n0 0 0.01 0\n5 0.5 0.01 0\n10 1 0.02 0\n",
                     encoding="utf-8")
    with pytest.raises(InputError, match=r"line 1.*finite number > 0"):
        bem_sheet.load_polar(polar)
    case = tmp_path / "c.toml"
    case.write_text(EXAMPLE.replace('airfoil = "nominal"', 'airfoil = "p.dat"'), encoding="utf-8")
    assert "p.dat" in one_line_exit_2(capsys, ["solve", str(case)])


@pytest.mark.parametrize("argv,word", [
    (["sweep", "swift_example1", "--tsr", "0:1e308:1e-308"], "too many points"),
    (["sweep", "swift_example1", "--tsr", "1:1e309:1"], "finite"),
    (["sweep", "swift_example1", "--tsr", "1:10:0.00001", "--pitch=-90:90:0.1"], "at most"),
    (["sweep", "swift_example1", "--tsr", "4:8:1", "--pitch", "95"], "[-90, 90]"),
    (["sweep", "swift_example1", "--tsr", "4:1000:100"], "tip speed ratio"),
    (["solve", "swift_example1", "--wind-speed", "1e-300"], "tip speed ratio"),
    (["solve", "swift_example1", "--wind-speed", "1e30"], "(0, 200]"),
    (["solve", "swift_example1", "--pitch", "-91"], "[-90, 90]"),
])
def test_bad_ranges_are_one_line(capsys, argv, word):
    assert word in one_line_exit_2(capsys, argv)


def test_grids_come_out_as_written(capsys):
    assert list(parse_range("4:8:2", "--tsr")) == [4.0, 6.0, 8.0]
    assert list(parse_range("0.1:0.3:0.1", "--x")) == [0.1, 0.2, 0.3]
    df = bem_sheet.sweep("swift_example1", tsr=parse_range("4:8:2", "--tsr"))
    assert list(df.tsr) == [4.0, 6.0, 8.0]


def test_error_messages_are_cut_to_a_sane_length(tmp_path, capsys):
    case = tmp_path / "c.toml"
    case.write_text(EXAMPLE.replace("[rotor]", "[rotor]\n" + "k" * 20000 + " = 1"),
                    encoding="utf-8")
    err = one_line_exit_2(capsys, ["solve", str(case)])
    assert len(err) < 800 and "more characters" in err


def test_internal_errors_exit_1_with_a_hint(capsys, monkeypatch):
    from bem_sheet import cli

    def broken(args):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(cli, "cmd_cases", broken)
    code = main(["cases"])
    err = capsys.readouterr().err.strip()
    assert code == 1 and "internal error" in err and "report" in err and "\n" not in err


# --------------------------------------------------------------------------- umask, no-clobber


@pytest.mark.parametrize("command", [
    ["solve", "swift_example1"], ["sweep", "swift_example1", "--tsr", "4:6:1"],
    ["vawt", "beans_base"]])
def test_outputs_never_clobber_without_force(tmp_path, capsys, command):
    out = tmp_path / "out.txt"
    out.write_text("old", encoding="utf-8")
    assert "--force" in one_line_exit_2(capsys, [*command, "-o", str(out)])
    assert out.read_text() == "old"
    assert main([*command, "-o", str(out), "--force"]) == 0 and out.read_text() != "old"


def test_outputs_respect_the_umask_and_keep_a_private_mode(tmp_path):
    old = os.umask(0o077)
    try:
        assert main(["solve", "swift_example1", "-o", str(tmp_path / "a.txt")]) == 0
        bem_sheet.write_workbook(None, tmp_path / "w.xlsx", sweep_points=5)
    finally:
        os.umask(old)
    for name in ("a.txt", "w.xlsx"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o600, name
    os.umask(0o022)
    try:
        private = tmp_path / "b.txt"
        private.write_text("x")
        private.chmod(0o600)
        assert main(["solve", "swift_example1", "-o", str(private), "--force"]) == 0
        assert stat.S_IMODE(private.stat().st_mode) == 0o600  # --force keeps 0600
        with atomic_path(tmp_path / "c.txt") as tmp:
            tmp.write_text("y")
        assert stat.S_IMODE((tmp_path / "c.txt").stat().st_mode) == 0o644
    finally:
        os.umask(old)


def test_submission_reader_reads_eight_bytes_for_the_type(tmp_path):
    big = tmp_path / "s.xlsx"
    big.write_bytes(b"GIF89a" + b"\0" * 2_000_000)
    sub = read_submission(big)
    assert sub.values is None and "not an .xlsx" in sub.problem
    ole = tmp_path / "o.xlsx"
    ole.write_bytes(b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + b"\0" * 100)
    assert "password-protected" in read_submission(ole).problem


def test_sigterm_handler_is_installed_only_for_the_run():
    before = signal.getsignal(signal.SIGTERM)
    assert main(["cases"]) == 0
    assert signal.getsignal(signal.SIGTERM) == before


# --- cli (issue 26.2) ---


def _cli_limited(argv: list[str], cwd: Path, memory_bytes: int = 1 << 30,
                 cpu_s: int = 60) -> subprocess.CompletedProcess:
    """The command line in a child held to ``memory_bytes`` of address space and ``cpu_s``
    of CPU time (setrlimit): a bomb fails the limit instead of the machine."""
    import resource

    def limits() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s))

    env = dict(os.environ, PYTHONPATH=str(ROOT), OPENBLAS_NUM_THREADS="1")
    return subprocess.run([sys.executable, "-m", "bem_sheet.cli", *argv], capture_output=True,
                          text=True, env=env, cwd=cwd, preexec_fn=limits, timeout=300)


@pytest.mark.parametrize("argv,words", [
    (["vawt", "sandia_5m", "--model", "dmst", "--x", "0.1:50:0.036", "--detail", "--format",
      "json", "-o", "d.json"], ["--format json", "499,320 rows", "50,000"]),
    (["vawt", "sandia_5m", "--model", "dmst", "--x", "0.1:50:0.036", "--detail"],
     ["--format table", "499,320 rows"]),
    (["vawt", "--x", "0.01:6.6:0.0000066", "--format", "json"], ["--x", "998,485", "10,000"]),
    (["sweep", "nrel5mw", "--tsr", "1:20:0.002", "--pitch", "-5:20:0.01"],
     ["--tsr x --pitch", "200,000"]),
])
def test_cli_bombs_are_refused_before_the_work_within_limits(tmp_path, argv, words):
    """The issue's memory and time bombs (2.5 GB / 38 s, 1.4 GB / 16 s): exit 2 with one line
    naming the flag, the count and the cap, under a 1 GB / 60 s CPU limit, nothing written."""
    proc = _cli_limited(argv, tmp_path)
    err = proc.stderr.strip()
    assert proc.returncode == 2 and "\n" not in err and err.startswith("bem-sheet: error:"), err
    assert all(w in err for w in words), err
    assert list(tmp_path.iterdir()) == []


def test_cli_negative_wind_is_one_line_not_usage(capsys):
    err = one_line_exit_2(capsys, ["power-curve", "nrel5mw", "--wind", "-5:25:1"])
    assert "usage" not in err and "--wind" in err and "-5" in err


@pytest.mark.parametrize("name", ["a\nb.csv", "x\r.csv", "\x1b[2Jx.csv"])
def test_cli_output_names_with_control_characters_are_refused(capsys, tmp_path, name):
    err = one_line_exit_2(capsys, ["sweep", "swift_example1", "--tsr", "4:6:1", "--format",
                                   "csv", "-o", str(tmp_path / name)])
    assert "control character" in err
    assert list(tmp_path.iterdir()) == []


def test_cli_cp_surface_refuses_an_xlsx_name(capsys, tmp_path):
    err = one_line_exit_2(capsys, ["cp-surface", "swift_example1", "--tsr", "4:6:1", "--pitch",
                                   "0", "-o", str(tmp_path / "x.xlsx")])
    assert "x.xlsx" in err and ".txt" in err
    assert list(tmp_path.iterdir()) == []


def test_cli_no_raw_numpy_warning_for_a_tiny_mean_wind(capsys):
    assert main(["power-curve", "nrel5mw", "--wind", "5:25:10", "--mean-wind", "1e-300"]) == 0
    err = capsys.readouterr().err
    assert "encountered" not in err and "overflow" not in err, err


# --- course (issue 26.2/26.4) ---


def test_a_formula_without_a_saved_value_counts_as_filled_and_the_complete_file_wins(
        klass, tmp_path):
    """The reproduction of issue 26: the blank handed-out s002.xlsx sat beside the complete
    s002_submission.xlsx (the key's formulas, saved by openpyxl: no saved values) and was
    graded, 0 %, "(0 graded cells filled)". Formulas without saved values count as filled,
    so the complete file is graded (recalculated by LibreOffice: 100 %)."""
    folder, manifest = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    graded = manifest["students"]["s02"]["graded"]
    shutil.copy(student_of(folder, "s02"), subs / "s02.xlsx")
    fill_from_key(student_of(folder, "s02"), key_of(folder, "s02"),
                  subs / "s02_submission.xlsx", graded)
    filled = read_submission(subs / "s02_submission.xlsx", "BEM.Basic",
                             [g["cell"] for g in graded])
    unsaved = [g["cell"] for g in graded if g["cell"] in filled.pending["BEM.Basic"]]
    assert len(unsaved) > len(graded) / 2  # formulas with no saved value ...
    assert all(filled.values.get("BEM.Basic", c) is None for c in unsaved)
    assert grading.answered_cells(filled, "BEM.Basic", graded) == len(graded)  # ... but filled
    blank = read_submission(subs / "s02.xlsx", "BEM.Basic", [g["cell"] for g in graded])
    assert grading.answered_cells(blank, "BEM.Basic", graded) == 0
    need_libreoffice()
    res = {r.student_id: r for r in grade(folder, subs, tmp_path / "g.xlsx")}
    r = res["s02"]
    assert r.file == "s02_submission.xlsx", r
    assert "duplicate: s02.xlsx (0 graded cells filled)" in r.note
    assert r.status == "graded" and r.score_pct == 100.0, r


BOMB = "=SUMPRODUCT(ROW(A1:A12000)*TRANSPOSE(ROW(A1:A12000)))"


def test_a_recalculation_bomb_is_refused_at_the_limits_and_the_class_goes_on(klass, tmp_path):
    """A 17 KB filled submission whose one extra cell asks LibreOffice for a 12000 x 12000
    array (gigabytes; 27 s and 2.39 GB without limits) is refused at LibreOffice's
    address-space limit, with the reason on that student's row; the others are graded,
    one of them recalculated by LibreOffice under the same limits."""
    need_libreoffice()
    folder, manifest = klass
    subs = tmp_path / "subs"
    subs.mkdir()

    def bomb(ws):
        ws["Z1"] = BOMB

    fill_from_key(student_of(folder, "s01"), key_of(folder, "s01"), subs / "s01.xlsx",
                  manifest["students"]["s01"]["graded"], edit=bomb)
    assert (subs / "s01.xlsx").stat().st_size < 40_000
    assert check_archive(subs / "s01.xlsx") == ""  # not an archive bomb: a formula one
    fill_from_key(student_of(folder, "s03"), key_of(folder, "s03"), subs / "s03.xlsx",
                  manifest["students"]["s03"]["graded"])
    shutil.copy(key_of(folder, "s02"), subs / "s02.xlsx")
    limits = grading.recalc_limits()
    assert limits.address_space_bytes <= 2**30 and limits.cpu_seconds <= 60
    res = {r.student_id: r for r in grade(folder, subs, tmp_path / "g.xlsx")}
    r = res["s01"]
    assert r.status == "refused" and "limit" in r.note and "LibreOffice" in r.note, r
    assert f"{limits.address_space_bytes / 2**20:.0f} MiB" in r.note
    assert res["s02"].status == "graded" and res["s02"].score_pct == 100.0
    assert res["s03"].status == "graded" and res["s03"].score_pct == 100.0
    assert "recalculated with LibreOffice" in res["s03"].note
    summary = pd.read_csv(tmp_path / "g.csv", keep_default_na=False)
    row = summary[summary.student_id == "s01"].iloc[0]
    assert row.status == "refused" and "limit" in row.note


def _fake_soffice(tmp_path: Path, body: str) -> str:
    """A stand-in for LibreOffice's launcher: a shell script that starts a child of its own
    (as the launcher starts soffice.bin) and then runs ``body``. Its cost is set by the script,
    not by how fast this machine starts LibreOffice."""
    exe = tmp_path / "soffice"
    exe.write_text("#!/bin/sh\nsleep 299.123 &\n" + body + "\n", encoding="utf-8")
    exe.chmod(0o755)
    return str(exe)


def test_libreoffice_stops_at_its_cpu_and_wall_clock_limits(tmp_path, monkeypatch):
    """The limits themselves, on a stand-in launcher: one that spins on the CPU meets the
    CPU-time limit and one that sleeps meets the wall-clock limit; each raises LimitExceeded
    naming the limit, and no process of the run is left behind. (Real LibreOffice against its
    memory limit: test_a_recalculation_bomb_is_refused_at_the_limits_and_the_class_goes_on
    above. A real run under
    a 1 s CPU limit passed on one machine and failed on a faster one, where LibreOffice needed
    less than 1 s: a limit's test must not depend on the machine's speed.)"""
    from bem_sheet.sheets import libreoffice
    from bem_sheet.sheets.libreoffice import LimitExceeded, Limits, recalculate

    src = tmp_path / "in" / "w.xlsx"
    src.parent.mkdir()
    src.write_bytes(b"not opened by the stand-in")
    spin = _fake_soffice(tmp_path / "in", "while :; do :; done")
    monkeypatch.setattr(libreoffice, "soffice_path", lambda: spin)
    with pytest.raises(LimitExceeded, match=r"CPU-time limit \(1 s\)"):
        recalculate([src], tmp_path / "cpu", limits=Limits(2**30, 1, 60.0))
    nap = tmp_path / "nap"
    nap.mkdir()
    sleeper = _fake_soffice(nap, "sleep 300")
    monkeypatch.setattr(libreoffice, "soffice_path", lambda: sleeper)
    with pytest.raises(LimitExceeded, match="did not finish within 0.5 s"):
        recalculate([src], tmp_path / "wall", limits=Limits(2**30, 60, 0.5))
    time.sleep(0.2)
    ps = subprocess.run(["ps", "-eo", "pid,stat,args"], capture_output=True,
                        text=True).stdout
    left = [line for line in ps.splitlines()
            if (str(tmp_path) in line or "sleep 299.123" in line) and " Z" not in line]
    assert not left, left  # the launcher, its spinning or sleeping body, and its child


# --- issue 34 (HOPT): control values, optimiser, caps of solve ---


def _nrel5mw_with(tmp_path: Path, old: str, new: str) -> str:
    """templates/nrel5mw.toml with one line changed, beside a copy of its station table."""
    from bem_sheet.resources import templates_dir

    text = (templates_dir() / "nrel5mw.toml").read_text(encoding="utf-8")
    assert old in text
    shutil.copy(templates_dir() / "nrel5mw_blade.csv", tmp_path / "nrel5mw_blade.csv")
    path = tmp_path / "c.toml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return str(path)


@pytest.mark.parametrize("pitch", ["90", "89.9999"])
def test_a_fine_pitch_at_feather_is_exit_2_naming_it(tmp_path, capsys, pitch):
    """Issue 34.5: fine_pitch_deg = 90 (in its documented range) was an IndexError: no pitch
    above it to scan. Now the curve is made (the rotor feathered: it never delivers power)
    and refused naming fine_pitch_deg and its value."""
    case = _nrel5mw_with(tmp_path, "fine_pitch_deg = 0.0", f"fine_pitch_deg = {pitch}")
    err = one_line_exit_2(capsys, ["power-curve", case, "--wind", "3:25:2"])
    assert f"fine_pitch_deg = {pitch}" in err and "never delivers power" in err, err
    assert "allowed:" in err


def test_assignment_with_a_fine_pitch_at_feather_is_exit_2(tmp_path, capsys):
    """... and the error names the bundled case by its name, not by the machine's install
    path (session 13 left "/.../templates/nrel5mw.toml" in the message)."""
    from bem_sheet.resources import templates_dir

    roster = tmp_path / "r.csv"
    roster.write_text("student_id,name\ns1,A\n", encoding="utf-8")
    err = one_line_exit_2(capsys, ["assignment", "nrel5mw", "--sheet", "power", "--roster",
                                   str(roster), "-o", str(tmp_path / "out"), "--vary",
                                   "control.fine_pitch_deg=90:90"])
    assert "fine_pitch_deg = 90" in err, err
    assert "bundled templates/nrel5mw.toml: " in err and str(templates_dir()) not in err, err


def test_errors_know_the_bundled_folders_as_resources_finds_them(tmp_path):
    from bem_sheet.errors import bundled_folders, bundled_name
    from bem_sheet.resources import airfoils_dir, templates_dir

    assert bundled_folders() == [templates_dir(), airfoils_dir()]
    assert bundled_name(airfoils_dir() / "s809.dat") == "bundled airfoils/s809.dat"
    mine = tmp_path / "templates" / "nrel5mw.toml"
    assert bundled_name(mine) == str(mine)  # a user's own folder of the same name


def test_peak_shaving_that_kills_the_power_names_its_key(tmp_path, capsys):
    """Issue 34.13: [control] peak_shaving = 1e-9 blamed fine_pitch_deg, rated_power_W and
    the rotor speeds; the thrust cap is what left no power."""
    case = _nrel5mw_with(tmp_path, "# no peak_shaving", "peak_shaving = 1e-9\n#")
    err = one_line_exit_2(capsys, ["power-curve", case, "--wind", "3:25:2"])
    assert "control.peak_shaving: 1e-09:" in err and "allowed:" in err, err
    assert "fine_pitch_deg" not in err


@pytest.mark.parametrize("rated", ["1e-30", "1.0"])
def test_a_rated_power_below_the_floor_is_refused_before_the_work(tmp_path, capsys,
                                                                  monkeypatch, rated):
    """Issue 34.18: rated_power_W = 1e-30 gave a capacity factor of -6.8e21. Below
    RATED_POWER_FLOOR_FRACTION x 1/2 rho A V_out^3 (1.19 W on the NREL 5-MW) it is refused,
    naming the floor, before any solve."""
    from bem_sheet.hawt import operating_points, rotor
    from bem_sheet.hawt.operating_points import RATED_POWER_FLOOR_FRACTION, rated_power_floor_W

    def never(*a, **k):
        raise AssertionError("solved")

    for module in (rotor, operating_points):
        monkeypatch.setattr(module, "point_loads", never)
    case = _nrel5mw_with(tmp_path, "rated_power_W = 5.0e6", f"rated_power_W = {rated}")
    loaded = bem_sheet.load_case(case)
    floor = rated_power_floor_W(loaded, loaded.control)
    rho, R = loaded.operating.air_density_kg_m3, loaded.rotor.swept_radius_m
    assert floor == pytest.approx(RATED_POWER_FLOOR_FRACTION * 0.5 * rho * 3.141592653589793
                                  * R ** 2 * 25.0 ** 3, rel=1e-12)
    err = one_line_exit_2(capsys, ["power-curve", case, "--mean-wind", "7.5"])
    assert f"control.rated_power_W: {float(rated)!r}:" in err and f"{floor:.3g} W" in err, err


def test_a_power_curve_of_negative_aep_is_refused(tmp_path, capsys):
    """Issue 34.18: fine_pitch_deg = -90 gave an AEP of -192,670 MWh and a capacity factor of
    -4.4, flagged only by motoring warnings: a negative AEP is refused, naming the
    controller's keys and values."""
    case = _nrel5mw_with(tmp_path, "fine_pitch_deg = 0.0", "fine_pitch_deg = -90")
    err = one_line_exit_2(capsys, ["power-curve", case, "--wind", "3:25:2", "--mean-wind",
                                   "7.5"])
    assert "fine_pitch_deg = -90" in err and "AEP" in err and "below zero" in err, err
    assert "allowed:" in err


def test_a_wind_from_behind_names_the_angles_and_the_allowed_range(capsys, monkeypatch):
    """Issue 34.14: solve nrel_phase6 --yaw -60 --tilt 45 --precone 45 said the wind must
    cross every element, naming no value and no range. The refusal comes before the solve."""
    from bem_sheet.hawt import rotor

    def never(*a, **k):
        raise AssertionError("solved")

    monkeypatch.setattr(rotor, "solve_bracket", never)
    monkeypatch.setattr(rotor, "solve_fixed_point", never)
    err = one_line_exit_2(capsys, ["solve", "nrel_phase6", "--yaw", "-60", "--tilt", "45",
                                   "--precone", "45"])
    for words in ("operating.yaw_deg = -60", "rotor.tilt_deg = 45", "rotor.precone_deg = 45",
                  "V_x is -", "allowed: yaw in [-60, 60] deg, tilt and precone in [-45, 45]",
                  "here 150 deg"):
        assert words in err, err


def _cp_optimum(max_chord_m: float):
    from bem_sheet.hawt.optimize import optimize_blade

    res = optimize_blade(bem_sheet.load_case("swift_example1_refined"), "cp",
                         max_chord_m=max_chord_m, control_points=4)
    return res, float(res.figures.set_index("rotor").loc["optimum", "cp"])


def test_a_chord_bound_far_from_active_does_not_break_the_search():
    """Issue 34.2: with --max-chord 1e6 (or 1e308) every chord constraint was scaled by
    chord / max_chord and SLSQP stopped at once ("Positive directional derivative",
    "Inequality constraints incompatible"; on Swift's blade +0.000 % against +5.86 % with a
    2 m bound). The rows are now scaled where they can bind: a looser bound is at least as
    good as a tighter one."""
    tight, cp_tight = _cp_optimum(2.0)
    for far in (1e6, 1e308):
        loose, cp_loose = _cp_optimum(far)
        assert loose.settings["outcome"] == "converged" and loose.success, loose.message
        assert cp_loose >= cp_tight - 1e-9, (far, cp_loose, cp_tight)
        assert loose.gain > 0.05
    assert tight.settings["outcome"] == "converged"


def test_the_chord_rows_are_scaled_by_the_blade_not_the_bound():
    from bem_sheet.hawt.optimize_problem import build_blade_problem

    case = bem_sheet.load_case("swift_example1_refined")
    probs = [build_blade_problem(case, "cp", None, None, mc, None, None, 1.0, None, 4, False,
                                 None, None, None, 50, 1e-7)[0] for mc in (2.0, 1e6, 1e308)]
    m = case.blade.sections
    A0, b0 = probs[0].linear_rows(), probs[0].linear_offset()
    for p in probs:
        assert p.chord_scale == 1.5  # the blade's largest chord, below every bound
        A, b = p.linear_rows(), p.linear_offset()
        assert np.array_equal(A[m:], A0[m:]) and np.array_equal(b[m:], b0[m:])
        assert np.allclose(A[:m], A0[:m] * 2.0 / p.max_chord) and np.all(b[:m] == 1.0)
        assert np.all(np.isfinite(A))


def _failing_minimize(real, fail_on: set[int]):
    """scipy's minimize, failing (exit mode 8, the point moved) on the calls in ``fail_on``."""
    from scipy.optimize import OptimizeResult

    calls = []

    def fake(fun, x0, **kw):
        calls.append(kw["options"]["maxiter"])
        if len(calls) in fail_on:
            return OptimizeResult(x=np.asarray(x0) * 1.01, status=8, success=False, nit=2,
                                  message="Positive directional derivative for linesearch")
        return real(fun, x0, **kw)

    return fake, calls


def test_a_failed_optimisation_is_never_written(capsys, tmp_path, monkeypatch):
    """Issue 34.2: a failed SLSQP run was written as the optimum with exit 0. Now: exit 2,
    SLSQP's message, nothing written (a failed run that gained is restarted from; here
    every run fails)."""
    import scipy.optimize

    fake, calls = _failing_minimize(scipy.optimize.minimize, {1, 2, 3, 4})
    monkeypatch.setattr(scipy.optimize, "minimize", fake)
    out = tmp_path / "x.toml"
    err = one_line_exit_2(capsys, ["optimize", "swift_example1_refined", "--objective", "cp",
                                   "--control-points", "3", "-o", str(out)])
    assert "SLSQP failed: Positive directional derivative for linesearch (SLSQP exit mode 8)" \
        in err and "none written" in err, err
    assert list(tmp_path.iterdir()) == [] and len(calls) >= 1


def test_a_failed_restart_is_discarded_and_the_converged_end_kept(monkeypatch):
    import scipy.optimize

    from bem_sheet.hawt.optimize import optimize_blade

    case = bem_sheet.load_case("swift_example1_refined")
    plain = optimize_blade(case, "cp", control_points=3, restarts=0)
    fake, calls = _failing_minimize(scipy.optimize.minimize, {2})
    monkeypatch.setattr(scipy.optimize, "minimize", fake)
    res = optimize_blade(case, "cp", control_points=3, restarts=1, restart_rtol=1e-12)
    assert len(calls) == 2 and res.settings["outcome"] == "converged" and res.success
    assert "discarded" in res.message
    assert np.array_equal(res.case.blade.chord_m, plain.case.blade.chord_m)


def test_max_iterations_counts_the_restarts_too(capsys, tmp_path, monkeypatch):
    """Issue 34.10: --max-iterations 1 ran 4 iterations (one a run, 3 restarts). It counts
    every run's iterations together."""
    import scipy.optimize

    fake, calls = _failing_minimize(scipy.optimize.minimize, set())
    monkeypatch.setattr(scipy.optimize, "minimize", fake)
    assert main(["optimize", "swift_example1_refined", "--objective", "cp", "--control-points",
                 "3", "--max-iterations", "2", "-o", str(tmp_path / "x.toml")]) == 0
    out = capsys.readouterr().out
    assert sum(calls) <= 2 and "after 2 iterations" in out and "not converged" in out, out


def test_optimiser_work_past_the_cap_is_refused_before_it_starts(capsys, tmp_path,
                                                                 monkeypatch):
    """Issue 34.10: --control-points 1000 on a 1000-station blade (0.67 GB, killed at 120 s)
    and --max-iterations 10000 were accepted. The work, iterations x (stations x sectors x
    operating points + SLSQP's subproblem), is capped before any evaluation."""
    from bem_sheet.hawt import optimize_problem as op

    def never(*a, **k):
        raise AssertionError("evaluated")

    for name in ("power_curve", "point_gradients", "optimal_tsr"):
        monkeypatch.setattr(op, name, never)
    case = bem_sheet.load_case("nrel5mw")
    per, _ = op.iteration_work(case, "aep", 6, False, 45)
    assert per == 17 * 4 * 45 + (51 + 45 + 12) * 144 / op.SUBPROBLEM_OPERATIONS_PER_UNIT
    fit = int(op.MAX_OPTIMIZE_WORK // per)
    err = one_line_exit_2(capsys, ["optimize", "nrel5mw", "--objective", "aep", "--mean-wind",
                                   "7.5", "--max-iterations", "10000", "-o",
                                   str(tmp_path / "x.toml")])
    assert "--max-iterations" in err and "10000" in err and f"at most {fit:,} iterations" \
        in err, err
    # a 1000-station blade with 1000 control points: one iteration is past the cap
    blade = tmp_path / "b.csv"
    blade.write_text("r_m,chord_m,twist_deg,airfoil\n" + "".join(
        f"{1 + 38.9 * i / 999:.6f},{3 - 2 * i / 999:.6f},{10 - 10 * i / 999:.6f},nominal\n"
        for i in range(1000)), encoding="utf-8")
    big = tmp_path / "big.toml"
    big.write_text('[rotor]\nblades = 3\ntip_radius_m = 40\n[blade]\nstations = "b.csv"\n'
                   '[operating]\nwind_speed_m_s = 10\nomega_rad_s = 1.75\n', encoding="utf-8")
    err = one_line_exit_2(capsys, ["optimize", str(big), "--objective", "cp",
                                   "--control-points", "1000", "-o", str(tmp_path / "x.toml")])
    assert "--control-points" in err and "1000" in err and "at most 2,200,000" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.csv", "big.toml"]


def test_the_evaluations_are_held_to_the_work_cap(capsys, tmp_path, monkeypatch):
    """A line search may evaluate more than once an iteration: the evaluations too are
    held to what the work cap leaves (check_work's second figure); past it the optimiser
    ends at its last iterate, written as not converged."""
    from bem_sheet.hawt import optimize_problem as op

    real = op.check_work
    monkeypatch.setattr(op, "check_work", lambda *a, **k: (real(*a, **k)[0], 4))
    assert main(["optimize", "swift_example1_refined", "--objective", "cp", "--control-points",
                 "3", "-o", str(tmp_path / "x.toml")]) == 0
    o = capsys.readouterr().out
    assert "stopped at the work cap (4 evaluations)" in o and "(4 evaluations)" in o, o
    assert "not converged: stopped at the work cap" in o
    text = (tmp_path / "x.toml").read_text(encoding="utf-8")
    assert "not converged: stopped at the work cap" in text


def test_without_max_iterations_the_optimiser_runs_what_fits(capsys, tmp_path, monkeypatch):
    from bem_sheet.hawt import optimize_problem as op

    case = bem_sheet.load_case("swift_example1_refined")
    per, _ = op.iteration_work(case, "cp", 3, False, 1)
    monkeypatch.setattr(op, "MAX_OPTIMIZE_WORK", int(5.5 * per))
    assert main(["optimize", "swift_example1_refined", "--objective", "cp", "--control-points",
                 "3", "-o", str(tmp_path / "x.toml")]) == 0
    o, err = capsys.readouterr()
    assert "at most 5 iterations fit the work cap" in err, err
    n = int(o.split(" after ")[1].split()[0])
    assert 1 <= n <= 5, o


def test_a_thrust_limit_nothing_meets_names_the_flag(capsys, tmp_path):
    """Issue 34.13: --max-thrust 1e-9 blamed the controller's keys and the bundled case's
    path (a trial blade of no power was refused mid-search). Trial blades are evaluated
    whatever they deliver; the end names --max-thrust and its limit."""
    err = one_line_exit_2(capsys, ["optimize", "swift_example1_refined", "--objective", "cp",
                                   "--max-thrust", "1e-9", "--control-points", "3",
                                   "--max-iterations", "5", "-o", str(tmp_path / "x.toml")])
    assert err.startswith("bem-sheet: error: --max-thrust:") and "limit 1e-09" in err, err
    assert "templates" not in err and list(tmp_path.iterdir()) == []


def test_a_trial_blade_of_no_power_is_an_answer_not_an_error():
    from bem_sheet.hawt.optimize_problem import build_blade_problem

    case = bem_sheet.load_case("nrel5mw_flat")
    prob, _ = build_blade_problem(case, "aep", 7.5, None, None, None, None, 1.0, None, 3,
                                  False, None, np.arange(3.0, 25.1, 4.0), None, 50, 1e-7)
    x = prob.join(np.full(3, 3.0), np.full(3, 88.0), prob.tsr0)  # feathered
    assert prob.point(x).value <= 0 and np.isfinite(prob.fun(x))


@pytest.mark.parametrize("argv, flag", [
    (["optimize", "nrel5mw", "--objective", "aep", "--mean-wind", "0"], "--mean-wind"),
    (["optimize", "nrel5mw", "--objective", "aep", "--mean-wind", "7.5", "--max-chord", "0"],
     "--max-chord"),
    (["optimize", "nrel5mw", "--objective", "aep", "--mean-wind", "7.5", "--weibull-k", "0.1"],
     "--weibull-k"),
    (["power-curve", "nrel5mw", "--wind", "3:25:5", "--mean-wind", "0"], "--mean-wind"),
    (["solve", "nrel5mw", "--yaw", "70"], "--yaw"),
    (["solve", "nrel5mw", "--wind-speed", "0"], "--wind-speed"),
    (["sweep", "nrel5mw", "--tsr", "3:5:1", "--tilt", "70"], "--tilt"),
])
def test_a_bad_flag_value_names_the_flag_typed(capsys, tmp_path, argv, flag):
    """Issue 34.16: --mean-wind 0 and --max-chord 0 named mean_wind_m_s and max_chord_m."""
    if argv[0] == "optimize":
        argv = [*argv, "-o", str(tmp_path / "x.toml")]
    err = one_line_exit_2(capsys, argv)
    assert err.startswith(f"bem-sheet: error: {flag}: "), err
    assert "must be" in err


@pytest.mark.parametrize("fmt", ["json", "table"])
def test_solve_applies_the_output_row_cap_before_the_work(capsys, tmp_path, monkeypatch, fmt):
    """Issue 34.8: solve of 1000 stations x 360 sectors wrote 360,000 Table 2 rows as JSON
    (3.8 GB, 45 s, a 426 MB file): sweep's 50,000-row cap now holds for solve's Table 2
    (stations x sectors), checked before the solve (here the cap lowered under the NREL
    5-MW's 17 stations x 4 sectors)."""
    from bem_sheet.cli import ranges
    from bem_sheet.hawt import rotor

    assert bem_sheet.load_case("nrel5mw").sectors == 4
    monkeypatch.setattr(ranges, "MAX_OUTPUT_ROWS", 67)
    calls = []
    real = rotor.solve_bracket
    monkeypatch.setattr(rotor, "solve_bracket", lambda *a, **k: calls.append(1)
                        or real(*a, **k))
    out = tmp_path / f"s.{fmt}"
    err = one_line_exit_2(capsys, ["solve", "nrel5mw", "--format", fmt, "-o", str(out)])
    assert "68 rows" in err and "17 stations x 4 sectors" in err and "at most 67" in err, err
    assert calls == [] and not out.exists()
    monkeypatch.setattr(ranges, "MAX_OUTPUT_ROWS", 68)
    assert main(["solve", "nrel5mw", "--format", fmt, "-o", str(out)]) == 0 and calls


@pytest.mark.parametrize("command, extra", [
    ("solve", []), ("sweep", ["--tsr", "3:5:1"]), ("power-curve", []),
    ("cp-surface", ["--tsr", "3:5:1", "--pitch", "0"]),
    ("optimize", ["--objective", "cp", "-o", "{tmp}/x.toml"]),
    ("assignment", ["--roster", "{tmp}/r.csv", "-o", "{tmp}/class"]),
])
def test_a_vawt_case_to_a_hawt_command_says_so(capsys, tmp_path, command, extra):
    """Issue 34.15: power-curve sandia_5m said "vawt: unknown key". Every HAWT-only command
    says it needs a HAWT case, that this is a VAWT case, and which commands take it."""
    from bem_sheet.resources import templates_dir

    case = tmp_path / "v.toml"
    case.write_text((templates_dir() / "sandia_5m.toml").read_text(encoding="utf-8"),
                    encoding="utf-8")
    (tmp_path / "r.csv").write_text("student_id,name\ns1,A\n", encoding="utf-8")
    err = one_line_exit_2(capsys, [command, str(case),
                                   *(a.format(tmp=tmp_path) for a in extra)])
    assert f"'bem-sheet {command}' needs a HAWT case" in err and "a VAWT case" in err, err
    assert "'bem-sheet vawt'" in err and "unknown key" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "v.toml"]


@pytest.mark.parametrize("model", ["beans", "dmst"])
def test_a_hawt_case_to_the_vawt_command_says_so(capsys, model):
    """The mirror of 34.15: 'vawt nrel5mw' said "rotor: unknown key"."""
    err = one_line_exit_2(capsys, ["vawt", "nrel5mw", "--model", model])
    assert "a HAWT case" in err and "the vawt command needs a VAWT case" in err, err
    assert "power-curve" in err and "unknown key" not in err


def test_the_api_says_a_vawt_case_is_not_a_hawt_case():
    from bem_sheet.inputs.case import NotAHawtCase

    with pytest.raises(NotAHawtCase, match="this needs a HAWT case"):
        bem_sheet.solve("sandia_5m")


@pytest.mark.parametrize("argv, words", [
    (["optimize", "d.toml", "--objective", "cp", "--control-points", "1000", "-o", "x.toml"],
     ["--control-points", "1000", "at most 2,200,000"]),
    (["solve", "big2.toml", "--format", "json", "-o", "big2.json"],
     ["--format json", "360,000 rows", "1,000 stations x 360 sectors", "at most 50,000"]),
    (["solve", "big2.toml"], ["--format table", "360,000 rows"]),
])
def test_issue_34_reproductions_exit_2_within_the_limits(tmp_path, argv, words):
    """Issue 34.8 and 34.10 as reported (d.toml: design --sections 1000; big2.toml: it with
    yaw 10 deg and 360 sectors): exit 2 with one line, under 1 GB and 60 s of CPU, nothing
    written (0.67 GB killed at 120 s; 3.8 GB, 45 s and a 426 MB file before)."""
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--sections",
                 "1000", "-o", str(tmp_path / "d.toml")]) == 0
    text = (tmp_path / "d.toml").read_text(encoding="utf-8")
    big = text.split("[design]")[0].replace("[operating]\n", "[operating]\nyaw_deg = 10.0\n")
    (tmp_path / "big2.toml").write_text(big.replace("[model]\n", "[model]\nsectors = 360\n"),
                                        encoding="utf-8")
    before = sorted(p.name for p in tmp_path.iterdir())
    proc = _cli_limited(argv, tmp_path)
    err = proc.stderr.strip()
    assert proc.returncode == 2 and "\n" not in err and err.startswith("bem-sheet: error:"), err
    assert all(w in err for w in words), err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


# --- integration review ---


def test_a_dotted_key_bomb_is_refused_before_parsing(tmp_path, monkeypatch):
    """A dotted key of 50 000 parts (100 KB) cost tomllib 14.7 GB and 72 s: the scan refuses
    it before tomllib sees it (tomllib.loads must not be called)."""
    import tomllib

    from bem_sheet.inputs import limits

    def never(*a, **k):
        raise AssertionError("parsed")

    monkeypatch.setattr(tomllib, "loads", never)
    text = "[extra]\n" + ".".join(["a"] * 50_000) + " = 1\n"
    with pytest.raises(InputError, match="dotted key nests deeper than 64"):
        limits.load_toml(text, tmp_path / "bomb.toml")


def test_a_copied_deck_case_loads_by_a_relative_path(tmp_path, monkeypatch):
    """templates/iea15mw.toml copied with its deck and named relatively: its polars were
    looked up with the folder prefixed twice (valid input refused)."""
    import shutil

    import bem_sheet
    from bem_sheet.resources import templates_dir

    shutil.copytree(templates_dir() / "iea15mw", tmp_path / "iea15mw")
    shutil.copy(templates_dir() / "iea15mw.toml", tmp_path / "iea15mw.toml")
    monkeypatch.chdir(tmp_path)
    got = bem_sheet.solve(bem_sheet.load_case("iea15mw.toml")).table3.cp.iloc[0]
    want = bem_sheet.solve(bem_sheet.load_case("iea15mw")).table3.cp.iloc[0]
    assert got == pytest.approx(want, rel=1e-12)


def test_work_past_the_caps_is_refused_before_it_starts(tmp_path):
    """Stations x points of a sweep, the rows of an unrolled sheet and a roster's size are
    capped: each is refused (InputError naming the counts) before any work or file."""
    import bem_sheet
    from bem_sheet.course.assignment import MAX_ROSTER_STUDENTS, read_roster
    from bem_sheet.hawt.rotor import MAX_ELEMENT_POINTS
    from bem_sheet.sheets.workbook import MAX_UNROLLED_ROWS, write_workbook

    case = bem_sheet.load_case("nrel5mw_flat")  # 17 elements
    n = MAX_ELEMENT_POINTS // 17 + 1
    with pytest.raises(InputError, match="element solves; at most"):
        bem_sheet.sweep(case, tsr=[2.0 + 10.0 * i / n for i in range(n // 2 + 1)], pitch_deg=[0.0, 1.0])
    big = tmp_path / "big.toml"
    big.write_text('[rotor]\nblades = 3\ntip_radius_m = 40\n[blade]\nsections = 400\n'
                   'chord_m = 1.5\nairfoil = "nominal"\n[operating]\nwind_speed_m_s = 8\n'
                   'omega_rad_s = 1.4\n', encoding="utf-8")
    with pytest.raises(InputError, match=f"at most {MAX_UNROLLED_ROWS:,}"):
        write_workbook(big, tmp_path / "w.xlsx", iteration="unrolled")
    assert not (tmp_path / "w.xlsx").exists()
    roster = tmp_path / "r.csv"
    roster.write_text("student_id,name\n" + "".join(f"s{i},S\n"
                                                    for i in range(MAX_ROSTER_STUDENTS + 1)))
    with pytest.raises(InputError, match="students; at most"):
        read_roster(roster)


# =========================================================================== issue 34, templates,
# workbooks and assignments (items 1, 3, 4, 7, 9, 11, 12, 17; issue 32 item 8). Each test builds
# its input on the fly and asserts through the caps (monkeypatched low), never through timings.


def roster(tmp_path: Path, text: str, name: str = "roster.csv") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def nothing_written(folder: Path) -> bool:
    return not folder.exists() or not any(folder.iterdir())


# --------------------------------------------------------------------------- item 1


@pytest.mark.parametrize("case,sheet,vary,uses", [
    ("swift_example1", "basic", "site.mean_wind_m_s=5:8", "operating.wind_speed_m_s"),
    ("nrel5mw", "refined", "control.rated_power_W=4e6:6e6", "operating.wind_speed_m_s"),
    ("nrel5mw", "power", "operating.wind_speed_m_s=5:8", "control.rated_power_W"),
])
def test_a_vary_key_the_sheet_never_uses_is_refused(tmp_path, capsys, case, sheet, vary, uses):
    r = roster(tmp_path, "student_id,name\na,A\nb,B\n")
    out = tmp_path / "o"
    err = one_line_exit_2(capsys, ["assignment", case, "--sheet", sheet, "--vary", vary,
                                   "--roster", str(r), "-o", str(out)])
    key = vary.split("=")[0]
    assert f"--vary: '{key}'" in err and f"the {sheet} sheet" in err and "never uses" in err
    assert "the keys it uses:" in err and uses.split(".")[1] in err
    assert nothing_written(out)


def test_a_roster_column_the_sheet_never_uses_is_refused(tmp_path, capsys):
    r = roster(tmp_path, "student_id,name,site.weibull_k\na,A,\nb,B,2.5\n")
    out = tmp_path / "o"
    err = one_line_exit_2(capsys, ["assignment", "swift_example1", "--roster", str(r), "-o",
                                   str(out)])
    assert "roster.csv: column site.weibull_k (line 3)" in err and "basic sheet" in err
    assert "the keys it uses: operating.wind_speed_m_s" in err
    assert nothing_written(out)


def test_the_keys_each_sheet_uses_change_its_graded_answers():
    """SHEET_KEYS is what the sheets read: a few keys it lists and a few it leaves out,
    checked on the graded cells of a two-section case (in and out of the list)."""
    import bem_sheet
    from bem_sheet.course.assignment import SHEET_KEYS, SHEETS, case_with
    from bem_sheet.sheets.workbook import build_workbook

    def graded(case, sheet):
        _, _, built = build_workbook(case, sheets=(sheet,), blank=True)
        _, writers, _ = build_workbook(case, sweep_points=2)
        kw = {w.title: w for w in writers}[SHEETS[sheet]]
        return [kw.cached.get(c, kw.ws[c].value) for c, _, _ in built[0].blanked]

    base = bem_sheet.load_case("nrel5mw")
    for sheet, key, value in [("basic", "operating.pitch_deg", 2.0),
                              ("basic", "control.rated_power_W", 4e6),
                              ("power", "operating.air_density_kg_m3", 1.1),
                              ("power", "operating.pitch_deg", 2.0)]:
        changed = graded(case_with(base, {key: value}, "x"), sheet) != graded(base, sheet)
        assert changed == (key in SHEET_KEYS[sheet]), (sheet, key)


# --------------------------------------------------------------------------- templates


def make_template(path: Path, *, sheets=(), cells=None, names=None, parts=None) -> Path:
    """A valid course template (a Cover sheet with the two named cells), plus ``sheets``
    (extra titles), ``cells`` ({(sheet, cell): value}), ``names`` ({name: text}, over the
    template's own) and ``parts`` ({zip part: bytes}, added to the archive)."""
    import zipfile

    import openpyxl
    from openpyxl.workbook.defined_name import DefinedName

    wb = openpyxl.Workbook()
    wb.active.title = "Cover"
    wb["Cover"]["A1"] = "Course cover"
    for title in sheets:
        wb.create_sheet(title)
    all_names = {"Cover_case_title": "'Cover'!$B$3", "Cover_generated": "'Cover'!$B$4",
                 **(names or {})}
    for name, text in all_names.items():
        wb.defined_names[name] = DefinedName(name, attr_text=text)
    for (sheet, ref), value in (cells or {}).items():
        wb[sheet][ref] = value
    wb.save(path)
    if parts:
        tmp = path.with_suffix(".tmp")
        with zipfile.ZipFile(path) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for item in zin.infolist():
                z.writestr(item, zin.read(item.filename))
            for name, data in parts.items():
                z.writestr(name, data)
        tmp.replace(path)
    return path


def workbook_refuses(capsys, tmp_path: Path, template: Path, *match: str,
                     case: str = "swift_example1") -> str:
    out = tmp_path / "w.xlsx"
    err = one_line_exit_2(capsys, ["workbook", case, "--template", str(template), "-o",
                                   str(out), "--sweep-points", "3"])
    assert "--template" in err and template.name in err
    for m in match:
        assert m in err, err
    assert not out.exists() and not list(tmp_path.glob("*.tmp*"))
    return err


def test_a_good_template_still_fills(tmp_path):
    import openpyxl

    t = make_template(tmp_path / "t.xlsx", sheets=["Notes"],
                      cells={("Notes", "A1"): "=SUM(1,2)", ("Notes", "A2"): '="a|b"'})
    assert main(["workbook", "swift_example1", "--template", str(t), "-o",
                 str(tmp_path / "w.xlsx"), "--sweep-points", "3"]) == 0
    wb = openpyxl.load_workbook(tmp_path / "w.xlsx")
    assert wb.sheetnames[:2] == ["Cover", "Notes"] and wb["Cover"]["B3"].value


# item 3: VAWT workbooks take the template


def test_a_vawt_workbook_takes_the_template(tmp_path, capsys):
    import openpyxl

    (tmp_path / "notanxlsx.xlsx").write_text("hello", encoding="utf-8")
    err = workbook_refuses(capsys, tmp_path, tmp_path / "notanxlsx.xlsx", "not an .xlsx",
                           case="sandia_5m")
    assert "notanxlsx.xlsx" in err
    t = make_template(tmp_path / "t.xlsx", sheets=["Notes"])
    assert main(["workbook", "sandia_5m", "--template", str(t), "-o",
                 str(tmp_path / "v.xlsx")]) == 0
    wb = openpyxl.load_workbook(tmp_path / "v.xlsx")
    assert wb.sheetnames[:2] == ["Cover", "Notes"] and "Beans VAWT" in wb.sheetnames
    assert wb["Cover"]["B4"].value.endswith("case sandia_5m")
    assert wb["Cover"]["B3"].value and wb.active.title == wb.sheetnames[2]
    capsys.readouterr()
    # a template sheet a VAWT workbook writes is refused as for a HAWT case
    t2 = make_template(tmp_path / "t2.xlsx", sheets=["vawt dmst"])
    workbook_refuses(capsys, tmp_path, t2, "vawt dmst (as VAWT DMST)", case="sandia_5m")


# item 4: sheet names compare without case


@pytest.mark.parametrize("title,ours", [("about", "About"), ("Cp-tsr", "Cp-TSR"),
                                        ("BEM.BASIC", "BEM.Basic")])
def test_a_template_sheet_named_like_ours_in_another_case_is_refused(tmp_path, capsys, title,
                                                                      ours):
    t = make_template(tmp_path / "t.xlsx", sheets=[title])
    workbook_refuses(capsys, tmp_path, t, f"{title} (as {ours})", "without letter case")


def test_a_sheet_renamed_for_a_clash_is_caught_after_the_build(tmp_path, monkeypatch):
    """A sheet bem_sheet writes that GENERATED_SHEETS does not list yet: openpyxl's rename
    (About1) is refused, naming the template's sheet."""
    from bem_sheet.errors import InputError
    from bem_sheet.sheets import template
    from bem_sheet.sheets.workbook import write_workbook

    monkeypatch.setattr(template, "GENERATED_SHEETS",
                        tuple(t for t in template.GENERATED_SHEETS if t != "About"))
    t = make_template(tmp_path / "t.xlsx", sheets=["ABOUT"])
    with pytest.raises(InputError, match="template's sheet 'ABOUT' has the name of a sheet"):
        write_workbook("swift_example1", tmp_path / "w.xlsx", template=t, sweep_points=3)
    assert not (tmp_path / "w.xlsx").exists()


# item 7: a defined name pointing at a missing sheet


@pytest.mark.parametrize("text,match", [
    ("'Nope'!$B$3", "points at the sheet 'Nope', which the template does not have"),
    ("#REF!", "points at no cell"),
    ("'Cover'!$B$0", "is not a cell reference"),
    ("'Cover'!XFE1", "is not a cell reference"),
])
def test_a_template_name_pointing_nowhere_is_a_clear_error(tmp_path, capsys, text, match):
    t = make_template(tmp_path / "t.xlsx", names={"Cover_case_title": text})
    err = workbook_refuses(capsys, tmp_path, t, match)
    assert "Cover_case_title" in err


def test_a_template_name_inside_a_merged_range_is_refused(tmp_path, capsys):
    import openpyxl

    t = make_template(tmp_path / "t.xlsx")
    wb = openpyxl.load_workbook(t)
    wb["Cover"].merge_cells("A3:B3")
    wb.save(t)
    workbook_refuses(capsys, tmp_path, t, "inside a merged range")


# item 11: a template zip bomb


def test_a_template_archive_bomb_is_refused_from_its_zip_directory(tmp_path, capsys,
                                                                   monkeypatch):
    from bem_sheet.errors import InputError
    from bem_sheet.sheets import template
    from bem_sheet.sheets.workbook import write_workbook

    # one part of 3 MiB of 'A' (a few kB compressed), over caps set low
    t = make_template(tmp_path / "bomb.xlsx", parts={"xl/worksheets/sheet9.xml": b"A" * 3 * 2**20})
    monkeypatch.setattr(archive, "MAX_PART_BYTES", 2**20)
    err = workbook_refuses(capsys, tmp_path, t, "refused: part 'xl/worksheets/sheet9.xml' "
                           "expands to 3 MiB (limit 1 MiB per part)")
    with pytest.raises(InputError, match="limit 1 MiB per part"):  # the API checks it too
        write_workbook("swift_example1", tmp_path / "a.xlsx", template=t)
    monkeypatch.setattr(archive, "MAX_PART_BYTES", 50 * 2**20)
    err = workbook_refuses(capsys, tmp_path, t, "expands", "-fold (limit 100)")
    assert "archive bombs" in err
    monkeypatch.setattr(archive, "MAX_COMPRESSION_RATIO", 1e9)
    # the API (no command line) has the template's own budget of XML to parse
    monkeypatch.setattr(template, "MAX_TEMPLATE_XML_BYTES", 2**20)
    err = workbook_refuses(capsys, tmp_path, t, "its XML expands to 3 MiB", "at most 1 MiB")
    with pytest.raises(InputError, match="its XML expands to 3 MiB"):
        write_workbook("swift_example1", tmp_path / "a.xlsx", template=t)


# item 17: formulas and parts that reach out of the workbook


@pytest.mark.parametrize("ref,value,match", [
    ("A1", '=WEBSERVICE("http://example.com/?"&B1)', "cell A1 holds the function WEBSERVICE"),
    ("B2", '=_xlfn.FILTERXML(A1,"//a")', "cell B2 holds the function FILTERXML"),
    ("C3", '=CALL("kernel32","WinExec","JCJ","calc",0)', "cell C3 holds the function CALL"),
    ("D4", '=register("x","y")', "cell D4 holds the function REGISTER"),
    ("E5", "=cmd|' /C calc'!A0", "cell E5 holds a DDE link"),
    ("F6", "='[other.xlsx]Sheet1'!A1", "cell F6 holds an external reference"),
    ("G7", "=[1]Sheet1!A1+1", "cell G7 holds an external reference"),
])
def test_a_template_formula_that_reaches_out_is_refused(tmp_path, capsys, ref, value, match):
    t = make_template(tmp_path / "t.xlsx", sheets=["Notes"], cells={("Notes", ref): value})
    workbook_refuses(capsys, tmp_path, t, "sheet 'Notes' " + match)


def test_template_names_validations_parts_and_sheet_names_are_checked(tmp_path, capsys):
    import openpyxl
    from openpyxl.worksheet.datavalidation import DataValidation

    t = make_template(tmp_path / "n.xlsx", names={"Feed": 'WEBSERVICE("http://x")'})
    workbook_refuses(capsys, tmp_path, t, "defined name Feed holds the function WEBSERVICE")
    t = make_template(tmp_path / "v.xlsx")
    wb = openpyxl.load_workbook(t)
    dv = DataValidation(type="list", formula1="cmd|'/C calc'!A0")
    dv.add("C5")
    wb["Cover"].add_data_validation(dv)
    wb.save(t)
    workbook_refuses(capsys, tmp_path, t, "sheet 'Cover' data validation C5 holds a DDE link")
    t = make_template(tmp_path / "m.xlsx", parts={"xl/vbaProject.bin": b"\0" * 64})
    workbook_refuses(capsys, tmp_path, t, "carries macros (VBA) (xl/vbaProject.bin)")
    t = make_template(tmp_path / "x.xlsx", parts={"xl/externalLinks/externalLink1.xml": b"<x/>"})
    workbook_refuses(capsys, tmp_path, t, "external links to other workbooks")
    t = make_template(tmp_path / "e.xlsx", sheets=["=evil"])
    workbook_refuses(capsys, tmp_path, t, "the sheet name '=evil' starts with a formula")


# --------------------------------------------------------------------------- item 9


def big_case(tmp_path: Path, sections: int, sectors: int) -> Path:
    """``design --blades 3 --radius 40 --tsr 7 --sections N`` without its [design] table,
    at 10 deg yaw with ``sectors`` sectors, Snel's stall delay, Pitt-Peters and Glauert's
    yawed momentum (issue 34's big.toml for N = 1000, 360 sectors)."""
    case = tmp_path / "big.toml"
    assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--sections",
                 str(sections), "-o", str(case), "-q"]) == 0
    text = case.read_text(encoding="utf-8").split("[design]")[0]
    text = text.replace("[operating]\n", "[operating]\nyaw_deg = 10.0\n")
    text = text.replace("[model]\n", f'[model]\nsectors = {sectors}\nstall_delay = "snel"\n'
                                     'skew_correction = "pitt-peters"\nskew_momentum = true\n')
    case.write_text(text, encoding="utf-8")
    return case


def test_a_workbook_past_the_table2_cap_is_refused_before_the_work(tmp_path, capsys,
                                                                   monkeypatch):
    from bem_sheet.sheets import workbook

    def no_work(*a, **k):
        raise AssertionError("the BEM sheets were started")

    case = big_case(tmp_path, 1000, 360)
    capsys.readouterr()
    monkeypatch.setattr(workbook, "_write_bem_sheets", no_work)
    out = tmp_path / "big.xlsx"
    err = one_line_exit_2(capsys, ["workbook", str(case), "-o", str(out)])
    assert ("big.toml: stations x sectors: BEM.Basic 1,000 stations x 1 sector x 21 columns + "
            "BEM.Refined 1,000 stations x 360 sectors x 76 columns = 27,381,000 cells") in err
    assert f"at most {workbook.MAX_TABLE2_CELLS:,}" in err and not out.exists()


def test_the_table2_cap_counts_the_columns_each_sheet_writes(tmp_path, monkeypatch):
    """The count is the sheets' own (stations x sectors x columns), exactly at the cap."""
    import bem_sheet
    from bem_sheet.errors import InputError
    from bem_sheet.sheets import workbook

    case = bem_sheet.load_case(big_case(tmp_path, 6, 4))
    _, _, built = workbook.build_workbook(case, sweep_points=2)
    cells = sum(b.n * len(b.cols) for b in built)
    assert cells == 6 * 21 + 6 * 4 * 76
    monkeypatch.setattr(workbook, "MAX_TABLE2_CELLS", cells)
    workbook.check_workbook_size(case)
    monkeypatch.setattr(workbook, "MAX_TABLE2_CELLS", cells - 1)
    with pytest.raises(InputError, match=f"= {cells:,} cells of Table 2; a workbook holds at "
                                         f"most {cells - 1:,}"):
        workbook.write_workbook(case, tmp_path / "w.xlsx")
    # only the sheets handed out count (a student's copy of BEM.Basic)
    workbook.check_workbook_size(case, sheets=("basic",))
    assert not (tmp_path / "w.xlsx").exists()


def test_the_cp_tsr_sweep_of_a_workbook_is_capped(tmp_path, capsys, monkeypatch):
    from bem_sheet.hawt import rotor

    monkeypatch.setattr(rotor, "MAX_ELEMENT_POINTS", 1000)
    out = tmp_path / "w.xlsx"
    err = one_line_exit_2(capsys, ["workbook", "swift_example1", "--sweep-points", "51", "-o",
                                   str(out)])
    assert "--sweep-points: 51: the Cp-TSR sheet's 51 points x 20 elements" in err
    assert "1,020 element solves; at most 1,000" in err and not out.exists()


def test_an_assignment_past_the_table2_cap_writes_nothing(tmp_path, capsys, monkeypatch):
    from bem_sheet.sheets import workbook

    monkeypatch.setattr(workbook, "MAX_TABLE2_CELLS", 1000)
    r = roster(tmp_path, "student_id,name,blade.sections\na,A,\nb,B,30\n")
    out = tmp_path / "o"
    err = one_line_exit_2(capsys, ["assignment", "swift_example1", "--roster", str(r), "-o",
                                   str(out)])
    assert "student 'b' (roster line 3)" in err and "30 stations x 1 sector" in err
    assert nothing_written(out)


# --------------------------------------------------------------------------- item 6


@pytest.mark.parametrize("rng", ["-1e308:1e308", "-1e20:1e20", "0:1e308"])
def test_vary_range_past_the_grid_cap_exits_2_naming_the_flag(tmp_path, capsys, rng):
    roster = tmp_path / "r.csv"
    roster.write_text("student_id,name\na,A\n", encoding="utf-8")
    code = main(["assignment", "swift_example1", "--roster", str(roster), "-o",
                 str(tmp_path / "o"), "--vary", f"operating.pitch_deg={rng}"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1
    assert "--vary" in err and "operating.pitch_deg=" in err
    assert "at most 100,000,000 per key" in err and "1e+07 wide" in err
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------- item 12


def _leftovers(parent: Path, name: str) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


@pytest.mark.parametrize("workers", [1, 2])
def test_an_interrupted_class_leaves_nothing_behind(tmp_path, monkeypatch, workers):
    """A KeyboardInterrupt (Ctrl-C) or an error in the middle of writing: no output folder,
    no half-written class beside it, no worker process left."""
    import multiprocessing as mp

    from bem_sheet.course import assignment

    real = assignment._write_one
    calls = []

    def stop_on_the_fifth(job, *a, **k):
        calls.append(job[0])
        if job[0] == "c04":
            raise KeyboardInterrupt if workers == 1 else InputError("stopped", key="test")
        return real(job, *a, **k)

    monkeypatch.setattr(assignment, "_write_one", stop_on_the_fifth)
    monkeypatch.setattr(assignment, "CHUNK_STUDENTS", 2)
    # workers forked (as from the single-threaded command line), so that they inherit the
    # patched writer: with another thread alive (pytest-xdist's) the pool would start them by
    # forkserver, which imports the module afresh and never stops
    monkeypatch.setattr(assignment.threading, "active_count", lambda: 1)
    before = set(mp.active_children())
    r = roster(tmp_path, "student_id,name\n" + "".join(f"c{i:02d},S{i}\n" for i in range(8)))
    with pytest.raises(KeyboardInterrupt if workers == 1 else InputError):
        generate("swift_example1", r, tmp_path / "o", workers=workers, seed=1,
                 vary=parse_vary(["operating.wind_speed_m_s=6:12"]))
    assert not (tmp_path / "o").exists() and _leftovers(tmp_path, "o") == []
    assert set(mp.active_children()) - before == set()
    # and the next run writes the class whole
    monkeypatch.setattr(assignment, "_write_one", real)
    res = generate("swift_example1", r, tmp_path / "o", workers=workers, seed=1,
                   vary=parse_vary(["operating.wind_speed_m_s=6:12"]))
    assert len(list((res.folder / "keys").iterdir())) == 8 and _leftovers(tmp_path, "o") == []


def _children(pid: int) -> set[int]:
    kids = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text()
        kids |= {int(x) for x in text.split()}
    return kids


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    return "State:\tZ" not in status


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads /proc (Linux)")
@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT", "SIGKILL"])
def test_a_signalled_class_ends_its_workers_and_leaves_nothing_half_written(tmp_path, sig):
    """The command run in a process of its own, signalled once its workers have written a
    key: the workers end with it (SIGTERM, SIGINT: terminated by the parent; SIGKILL: by
    the parent's death, PR_SET_PDEATHSIG). No output folder; after SIGKILL the staging
    folder stays, and the next run removes it."""
    import signal
    import subprocess
    import sys

    r = roster(tmp_path, "student_id,name\n" + "".join(f"c{i:03d},S{i}\n" for i in range(60)))
    root = Path(bem_sheet.__file__).resolve().parent.parent
    argv = [sys.executable, "-m", "bem_sheet.cli", "assignment", "swift_example1", "--roster",
            str(r), "-o", str(tmp_path / "o"), "--vary", "operating.wind_speed_m_s=6:12"]
    proc = subprocess.Popen(argv, cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    workers: set[int] = set()
    for _ in range(1200):  # until a worker has written a key (at most 10 min on a busy machine)
        if proc.poll() is not None:
            break
        workers |= _children(proc.pid)
        staged = list(tmp_path.glob(".o.partial-*/keys/*.xlsx"))
        if staged and len(workers) >= 2:
            break
        time.sleep(0.5)
    assert proc.poll() is None, proc.stderr.read().decode()
    proc.send_signal(getattr(signal, sig))
    code = proc.wait(120)
    err = proc.stderr.read().decode()
    assert code == {"SIGTERM": 143, "SIGINT": 130, "SIGKILL": -9}[sig], err
    for _ in range(100):
        if not any(_alive(w) for w in workers):
            break
        time.sleep(0.1)
    assert workers and not any(_alive(w) for w in workers)
    assert not (tmp_path / "o").exists()
    left = _leftovers(tmp_path, "o")
    assert left == ([] if sig != "SIGKILL" else [left[0]]) and all("partial" in n for n in left)
    if sig == "SIGKILL":  # the dead run's folder is removed by the next one
        r2 = tmp_path / "r2.csv"
        r2.write_text("student_id,name\na,A\n", encoding="utf-8")
        generate("swift_example1", r2, tmp_path / "o")
        assert _leftovers(tmp_path, "o") == []


def test_a_flag_that_would_be_ignored_is_refused(klass, tmp_path, capsys):
    """--assignment-name names an LMS gradebook's column and --show-expected shows keys in
    the marked workbooks: either alone (no --lms, no --return) would be silently ignored,
    so it is refused before anything is written, naming the flag it needs."""
    folder, _ = klass
    subs = tmp_path / "subs"
    subs.mkdir()
    report = tmp_path / "g.xlsx"
    for extra, needs in ((["--assignment-name", "HW 3"], "--lms canvas"),
                         (["--show-expected"], "--return DIR")):
        err = one_line_exit_2(capsys, ["grade", str(folder), str(subs), "-o",
                                       str(report), *extra])
        assert extra[0] in err and needs in err, err
        assert not report.exists()
    assert main(["grade", str(folder), str(subs), "-o", str(report), "--lms", "canvas",
                 "--assignment-name", "HW 3"]) == 0
