"""The vawt command's JSON contract and the Beans VAWT workbook sheet."""

from __future__ import annotations

import json

import pytest

from bem_sheet.cli import main
from bem_sheet.inputs.vawt_case import load_vawt_case
from bem_sheet.sheets.workbook import write_workbook

from .spreadsheet import compare_recalculated, need_libreoffice
from .test_workbook import _edit, name_cell


def test_cli_vawt_json_keys(capsys):
    assert main(["vawt", "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ["cp_max", "x_at_cp_max", "x_cut_in", "gamma", "area_r2", "beta", "delta", "K",
                "curve"]:
        assert key in out, key
    assert len(out["K"]) == 4
    assert set(out["curve"][0]) == {"x", "cp", "valid"}
    base = load_vawt_case("beans_base")
    assert out["cp_max"] == pytest.approx(base.max_point()[1], rel=1e-12)
    assert any(p["valid"] for p in out["curve"]) and not all(p["valid"] for p in out["curve"])


def test_cli_vawt_range_csv_azimuth_and_errors(tmp_path, capsys):
    assert main(["vawt", "sandia_5m", "--x", "2:6:0.5", "--format", "csv"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("x,cp,valid") and len(lines) == 10
    assert main(["vawt", "--azimuth", "4", "--format", "csv"]) == 0
    assert "cn_blade" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text("[vawt]\nblades = 7\nchord_ratio = 0.1\nphi_m_deg = 60.0\nheight_ratio = 1.0\n"
                   "lift_slope_per_rad = 6.0\ndrag_coefficient = 0.008\n")
    assert main(["vawt", str(bad)]) == 2
    assert "vawt.blades: 7" in capsys.readouterr().err
    assert main(["vawt", "--x", "1:20:1"]) == 2


def test_vawt_sheet_recalculates_and_switches_constants(tmp_path):
    need_libreoffice()
    path = write_workbook(None, tmp_path / "w.xlsx", sweep_points=5)
    base = load_vawt_case("beans_base")
    expect = {name_cell(path, "VAWT_Cp_max"): base.max_point()[1],
              name_cell(path, "VAWT_x_m"): base.max_point()[0],
              name_cell(path, "VAWT_x_0"): base.cut_in(),
              name_cell(path, "VAWT_area_r2"): base.area_r2}
    three = base.with_values(blades=3)
    edited = _edit(path, tmp_path / "m3.xlsx", {"VAWT_m": 3})
    got = compare_recalculated(path, tmp_path / "lo", expect=expect, also=[edited]).also[0]
    for i, k in enumerate(three.K):
        assert got[name_cell(path, f"VAWT_K_{i}")] == pytest.approx(k, rel=1e-9)
    assert got[name_cell(path, "VAWT_Cp_max")] == pytest.approx(three.max_point()[1], rel=1e-9)
    assert three.K[1] != pytest.approx(base.K[1] * 1.0, rel=1e-3)  # (55) differs from (54)


def test_vawt_case_workbook(tmp_path):
    need_libreoffice()
    path = write_workbook("sandia_5m", tmp_path / "s.xlsx")
    rot = load_vawt_case("sandia_5m")
    compare_recalculated(path, tmp_path / "lo",
                         expect={name_cell(path, "VAWT_Cp_max"): rot.max_point()[1]})


def test_sheet_takes_its_validity_region_from_the_model_without_a_cut_in(tmp_path):
    """No drag: Cp has no cut-in, the model's valid region runs from x_m to a = 1; the sheet's
    'valid' column, recomputed by LibreOffice, says the same for every row."""
    need_libreoffice()
    case = tmp_path / "nodrag.toml"
    case.write_text("title = \"no drag\"\n[vawt]\nblades = 2\nchord_ratio = 0.1\nphi_m_deg = 60.0\n"
                    "height_ratio = 1.0\nlift_slope_per_rad = 6.0\ndrag_coefficient = 0.0\n")
    rotor = load_vawt_case(case)
    assert rotor.cut_in() is None and rotor.valid_range() == (rotor.max_point()[0], rotor.x_limit())
    path = write_workbook(case, tmp_path / "v.xlsx")
    got = compare_recalculated(path, tmp_path / "lo")
    rows = [(got[("Beans VAWT", f"E{r}")], got[("Beans VAWT", f"G{r}")]) for r in range(5, 200)
            if isinstance(got.get(("Beans VAWT", f"E{r}")), float)]
    assert len(rows) > 20
    for x, valid in rows:
        assert bool(valid) == bool(rotor.is_valid(x)), x
    assert any(v for _, v in rows) and not all(v for _, v in rows)
    assert rotor.curve().valid.any()
