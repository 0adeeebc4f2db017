"""Real turbine definitions as inputs: the OpenFAST AeroDyn15/ElastoDyn deck and the windIO
YAML of the IEA 15-MW (bundled in templates/iea15mw/), and what bad ones do."""

from __future__ import annotations

import copy
import dataclasses as dc
import math
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

import bem_sheet
from bem_sheet.cli import main
from bem_sheet.errors import InputError
from bem_sheet.inputs.case import case_from_windio
from bem_sheet.inputs.openfast import DeckWarning
from bem_sheet.resources import templates_dir

DECK = templates_dir() / "iea15mw"
AERODYN = DECK / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile_AeroDyn15.dat"
ELASTODYN = DECK / "IEA-15-240-RWT-Monopile" / "IEA-15-240-RWT-Monopile_ElastoDyn.dat"
BLADE = DECK / "IEA-15-240-RWT" / "IEA-15-240-RWT_AeroDyn15_blade.dat"
WINDIO = DECK / "windio" / "IEA-15-240-RWT.yaml"
SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "iea15mw"


def load_yaml(path: Path):
    """yaml.safe_load, with libyaml's parser where PyYAML has it: the same data, about 9x
    faster on the 220 kB windIO file."""
    return yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def dump_yaml(data) -> str:
    """yaml.safe_dump, with libyaml's emitter where PyYAML has it (the same text)."""
    return yaml.dump(data, Dumper=getattr(yaml, "CSafeDumper", yaml.SafeDumper))


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*args, **kwargs)


def test_the_bundled_deck_is_the_published_one():
    if not SHARED.is_dir():
        pytest.skip("../shared is not beside this checkout")
    for ours in DECK.rglob("*.dat"):
        theirs = SHARED / "openfast" / ours.relative_to(DECK)
        assert ours.read_bytes() == theirs.read_bytes(), ours
    assert WINDIO.read_bytes() == (SHARED / "windio" / WINDIO.name).read_bytes()


def test_deck_loads_with_every_field_mapped_and_the_unmodelled_named():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        case = bem_sheet.load_case(AERODYN)
    notes = " ".join(str(w.message) for w in caught if issubclass(w.category, DeckWarning))
    for what in ("AFAeroMod = 2", "SkewMod = 2", "tower influence"):
        assert what in notes
    rot, b, m = case.rotor, case.blade, case.model
    assert (rot.blades, rot.tip_radius_m, rot.hub_radius_m) == (3, 120.97, 3.97)
    assert (rot.precone_deg, rot.tilt_deg) == (4.0, 6.0)  # ElastoDyn -4 and -6
    # TowerHt 144.386 + Twr2Shft 4.349 + OverHang (-12.098) sin(-6 deg)
    assert rot.hub_height_m == pytest.approx(144.386 + 4.349459414248071
                                             + 12.097571763912535 * math.sin(math.radians(6)))
    assert rot.hub_height_m == pytest.approx(150.0, abs=0.01)
    assert case.operating.rotor_speed_rpm == pytest.approx(7.55)
    assert case.operating.air_density_kg_m3 == 1.225  # AirDens "default"
    assert m.tip_loss and m.hub_loss and m.tangential_induction and m.high_induction == "buhl"
    # 50 nodes; the root node (BlSpn 0, r = HubRad) and the tip node (BlSpn 116.99993,
    # 7e-5 m inside TipRad: within TIP_NODE_RTOL) are the integration's end points
    assert b.sections == 48 and b.r_m[0] == pytest.approx(3.97 + 2.387753704536792)
    rows = [line.split() for line in BLADE.read_text().splitlines()[6:56]]
    assert float(rows[-1][0]) == pytest.approx(116.99993) and b.r_m[-1] == pytest.approx(3.97 + float(rows[-2][0]))
    np.testing.assert_allclose(b.chord_m, [float(r[5]) for r in rows[1:-1]])
    np.testing.assert_allclose(b.twist_deg, [float(r[4]) for r in rows[1:-1]])
    np.testing.assert_allclose(b.prebend_m, [float(r[1]) for r in rows[1:-1]])
    np.testing.assert_allclose(b.presweep_m, [float(r[2]) for r in rows[1:-1]])
    assert (rot.prebend_tip_m, rot.presweep_tip_m) == (float(rows[-1][1]), float(rows[-1][2]))
    assert b.airfoil_names[0] == "IEA-15-240-RWT_AeroDyn15_Polar_01"
    assert len(b.airfoils) == 48
    # the case file naming the same deck gives the same rotor
    named = quiet(bem_sheet.load_case, "iea15mw")
    np.testing.assert_array_equal(named.blade.r_m, b.r_m)
    assert named.rotor == rot


def test_windio_gives_the_same_rotor_and_its_cp_gap_to_the_deck_is_the_stated_one():
    """At TSR 9, pitch 0: windIO 0.4749 against the deck's 0.4777 (48 stations: its tip
    node is the integration's end). Of the -0.0029, the polars (blended by thickness)
    and the stations make -0.0003 (the flat rotors differ by that); the deck's BlSwpAC
    presweep, which windIO's reference axis (y = 0) lacks, the rest."""
    deck = quiet(bem_sheet.load_case, "iea15mw")
    w = case_from_windio(WINDIO)
    assert (w.rotor.blades, w.rotor.hub_radius_m, w.rotor.tip_radius_m) == (3, 3.97, 120.97)
    assert w.rotor.precone_deg == pytest.approx(4.0) and w.rotor.tilt_deg == pytest.approx(6.0)
    assert w.rotor.hub_height_m == 150.0 and w.rotor.prebend_tip_m == -4.0
    # twist radians in the file: 0.272 rad at the root = 15.59 deg, as the deck
    assert w.blade.twist_deg[0] == pytest.approx(deck.blade.twist_deg[0], abs=0.02)

    def cp(c):
        return bem_sheet.sweep(c, tsr=[9.0], pitch_deg=0.0).cp.iloc[0]

    full = cp(w) - cp(deck)
    flat = cp(w.flattened()) - cp(deck.flattened())
    assert full == pytest.approx(-0.0029, abs=0.0003)
    assert flat == pytest.approx(-0.0003, abs=0.0002)
    deck_ns = dc.replace(deck, blade=dc.replace(deck.blade, presweep_m=None),
                         rotor=dc.replace(deck.rotor, presweep_tip_m=0.0))
    assert cp(w) - cp(deck_ns) == pytest.approx(flat, abs=0.0003)
    rules = {rule: cp(case_from_windio(WINDIO, polar_rule=rule))
             for rule in ("thickness", "span-linear", "nearest")}
    assert len({round(v, 6) for v in rules.values()}) == 3  # the rule matters, by < 0.001
    assert max(rules.values()) - min(rules.values()) < 0.001


def test_windio_v2_layout_reads_the_same_rotor(tmp_path):
    """A v2 file (windIO_version 2.0: outer_shape, degrees, airfoils with
    spanwise_position, polars in re_sets) written from the v1 file gives the same case."""
    d = load_yaml(WINDIO)
    v2 = copy.deepcopy(d)
    v2["windIO_version"] = "2.0"
    blade = v2["components"]["blade"]
    shape = blade.pop("outer_shape_bem")
    shape["twist"]["values"] = np.degrees(shape["twist"]["values"]).tolist()
    pos = shape.pop("airfoil_position")
    shape["airfoils"] = [{"name": n, "spanwise_position": s}
                         for s, n in zip(pos["grid"], pos["labels"], strict=True)]
    blade["outer_shape"] = shape
    v2["components"]["hub"]["cone_angle"] = math.degrees(d["components"]["hub"]["cone_angle"])
    uptilt = d["components"]["nacelle"]["drivetrain"]["uptilt"]
    v2["components"]["drivetrain"] = {"outer_shape": {"uptilt": math.degrees(uptilt)}}
    for af in v2["airfoils"]:
        for p in af["polars"]:
            sets = {}
            for k1, k2 in (("c_l", "cl"), ("c_d", "cd"), ("c_m", "cm")):
                g = np.degrees(p[k1]["grid"])
                g[0], g[-1] = -180.0, 180.0
                sets[k2] = {"grid": g.tolist(), "values": p.pop(k1)["values"]}
            p["re_sets"] = [{"re": p.pop("re"), **sets}]
    f = tmp_path / "v2.yaml"
    f.write_text(dump_yaml(v2))
    one, two = case_from_windio(WINDIO), case_from_windio(f)
    np.testing.assert_allclose(two.blade.twist_deg, one.blade.twist_deg, rtol=1e-12)
    assert two.rotor.precone_deg == pytest.approx(one.rotor.precone_deg, rel=1e-12)
    assert bem_sheet.solve(two).table3.cp.iloc[0] == pytest.approx(
        bem_sheet.solve(one).table3.cp.iloc[0], rel=1e-9)


def _copy_deck(tmp_path: Path) -> Path:
    dst = tmp_path / "deck"
    shutil.copytree(DECK, dst)
    return dst


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def _set_column(path: Path, lineno: int, col: int, value: str) -> None:
    """Replace column ``col`` (0-based) of line ``lineno`` (1-based) of a table file."""
    lines = path.read_text().splitlines()
    cols = lines[lineno - 1].split()
    cols[col] = value
    lines[lineno - 1] = "  ".join(cols)
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("kind", ["numalf", "missing_polar", "afid", "nan", "not_windio",
                                  "windio_nan", "yaml_syntax", "numbl", "beyond_tip",
                                  "windio_text"])
def test_bad_turbine_files_exit_2_naming_file_and_line(tmp_path, capsys, kind):
    deck = _copy_deck(tmp_path)
    ad = deck / AERODYN.relative_to(DECK)
    polar = deck / "IEA-15-240-RWT" / "Airfoils" / "IEA-15-240-RWT_AeroDyn15_Polar_07.dat"
    blade = deck / BLADE.relative_to(DECK)
    target, expect = ad, None
    if kind == "numalf":  # NumAlf says more rows than follow
        text = polar.read_text().splitlines()
        polar.write_text("\n".join(text[:-20]) + "\n")
        expect = "Polar_07"
    elif kind == "missing_polar":
        polar.unlink()
        expect = "Polar_07"
    elif kind == "afid":
        _set_column(blade, 11, 6, "51")
        expect = "line 11: BlAFID"
    elif kind == "nan":
        _set_column(blade, 13, 5, "NaN")
        expect = "line 13"
    elif kind == "numbl":
        ed = deck / ELASTODYN.relative_to(DECK)
        _edit(ed, "3                      NumBl", "three                  NumBl")
        expect = "NumBl"
    elif kind == "beyond_tip":
        ed = deck / ELASTODYN.relative_to(DECK)
        _edit(ed, "120.97                 TipRad", "100.0                  TipRad")
        expect = "beyond the tip"
    elif kind == "not_windio":
        target = tmp_path / "x.yaml"
        target.write_text("name: a shopping list\nitems: [eggs, milk]\n")
        expect = "not a windIO turbine file"
    elif kind == "windio_nan":
        target = tmp_path / "w.yaml"
        target.write_text(WINDIO.read_text().replace("5.208839941579524", ".nan", 1))
        expect = "chord"
    elif kind == "windio_text":
        target = tmp_path / "w.yaml"
        target.write_text(WINDIO.read_text().replace("hub_height: 150.", "hub_height: tall", 1))
        expect = "assembly.hub_height"
    elif kind == "yaml_syntax":
        target = tmp_path / "w.yaml"
        target.write_text("assembly: {number_of_blades: 3\ncomponents: [\n")
        expect = "not valid YAML"
    if kind in ("numalf", "missing_polar", "afid", "nan", "numbl", "windio_nan", "beyond_tip",
                "windio_text"):
        with pytest.raises(InputError):
            quiet(bem_sheet.load_case, target)
    code = quiet(main, ["solve", str(target), "--format", "json"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert expect in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) <= 6


def test_deck_case_file_errors(tmp_path):
    (tmp_path / "c.toml").write_text(
        '[rotor]\nelastodyn = "nowhere.dat"\n[blade]\naerodyn = "x.dat"\n'
        '[operating]\nwind_speed_m_s = 8\nrotor_speed_rpm = 6\n')
    with pytest.raises(InputError, match="no such file"):
        bem_sheet.load_case(tmp_path / "c.toml")
    (tmp_path / "c.toml").write_text(
        f'[rotor]\nelastodyn = "{ELASTODYN}"\nblades = 2\n[blade]\naerodyn = "{AERODYN}"\n'
        '[operating]\nwind_speed_m_s = 8\nrotor_speed_rpm = 6\n')
    with pytest.raises(InputError, match="rotor"):
        quiet(bem_sheet.load_case, tmp_path / "c.toml")


def test_bundled_iea_cases_run_through_sweep_power_curve_and_cases(capsys):
    assert main(["cases"]) == 0
    listed = capsys.readouterr().out
    for name in ("iea15mw", "iea15mw_flat", "iea15mw_windio", "nrel5mw_flat"):
        assert name in listed
    case = quiet(bem_sheet.load_case, "iea15mw")
    df = bem_sheet.sweep(case, tsr=np.arange(3.0, 12.01, 1.0))
    assert df.converged.all() and 0.46 < df.cp.max() < 0.50
    curve = quiet(bem_sheet.power_curve, "iea15mw", np.arange(4.0, 25.01, 3.0))
    assert curve.converged.all()
    assert curve.electrical_power_W.max() == pytest.approx(15e6, rel=1e-6)
    assert 9.5 < curve.attrs["rated_wind_speed_m_s"] < 11.5


def test_yaml_alias_bomb_and_oversized_or_special_files_are_refused(tmp_path, monkeypatch):
    lines = ['a0: &a0 [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]']
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 10) + "]")
    lines += ["assembly: {number_of_blades: 3}", "components: {blade: {outer_shape_bem: *a8}}"]
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="alias"):
        case_from_windio(bomb)
    import bem_sheet.inputs.fileio as fileio

    monkeypatch.setattr(fileio, "MAX_TEXT_BYTES", 1000)
    big = tmp_path / "big.yaml"
    big.write_text("#" * 2000)
    with pytest.raises(InputError, match="at most 1,000"):
        case_from_windio(big)
    with pytest.raises(InputError, match="not a regular file"):
        fileio.read_text(Path("/dev/zero"), "the case file")
    with pytest.raises(InputError, match="not a regular file"):
        bem_sheet.load_polar("/dev/zero")


def test_windio_duplicate_airfoil_and_formula_like_name(tmp_path):
    import openpyxl

    d = load_yaml(WINDIO)
    dup = copy.deepcopy(d)
    dup["airfoils"].append(copy.deepcopy(dup["airfoils"][1]))
    f = tmp_path / "dup.yaml"
    f.write_text(dump_yaml(dup))
    with pytest.raises(InputError, match="two airfoils have this name"):
        case_from_windio(f)
    d["name"] = '=HYPERLINK("http://x","y")'
    g = tmp_path / "eq.yaml"
    g.write_text(dump_yaml(d))
    case = case_from_windio(g)
    assert case.title.startswith("=")
    path = bem_sheet.write_workbook(case.flattened(), tmp_path / "w.xlsx", sweep_points=3)
    wb = openpyxl.load_workbook(path)
    cells = [c for ws in wb.worksheets for row in ws.iter_rows() for c in row
             if isinstance(c.value, str) and "HYPERLINK" in c.value]
    assert cells and all(c.data_type == "s" for c in cells)
