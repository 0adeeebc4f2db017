"""The input layer holds the reads of files: the ``cases`` command's templates go through the
capped TOML reader, the reports' reference data through :mod:`bem_sheet.inputs.reference_data`,
and the deprecation helper sits in the base layer (issue 31, item 2)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from bem_sheet.cli import main
from bem_sheet.errors import InputError
from bem_sheet.inputs import casefile

from .cli_errors import one_line_exit_2

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "bem_sheet"


# --------------------------------------------------------------------------- renamed_keywords


def test_renamed_keywords_lives_in_the_base_layer_and_the_old_path_warns():
    import bem_sheet.deprecation
    import bem_sheet.hawt.renamed

    with pytest.warns(DeprecationWarning, match="bem_sheet.deprecation.renamed_keywords"):
        old = bem_sheet.hawt.renamed.renamed_keywords
    assert old is bem_sheet.deprecation.renamed_keywords
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        bem_sheet.hawt.renamed.nope  # noqa: B018


def test_no_module_imports_the_old_path_of_renamed_keywords():
    """Only the forwarding module itself names bem_sheet.hawt.renamed."""
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert node.module not in ("renamed", "hawt.renamed", "bem_sheet.hawt.renamed"), \
                    f"{path.relative_to(ROOT)}:{node.lineno} imports the old path"


# --------------------------------------------------------------------------- the cases command


@pytest.fixture
def templates(tmp_path, monkeypatch):
    """An empty folder standing in for the bundled templates."""
    monkeypatch.setattr(casefile, "templates_dir", lambda: tmp_path)
    return tmp_path


def test_cases_reads_the_templates_through_the_capped_reader(templates, capsys):
    (templates / "one.toml").write_text('title = "One rotor"\n[rotor]\n', encoding="utf-8")
    (templates / "two.toml").write_text('[vawt]\n', encoding="utf-8")
    assert main(["cases"]) == 0
    assert capsys.readouterr().out.splitlines() == ["one  hawt  One rotor", "two  vawt  "]


@pytest.mark.parametrize(("text", "message"), [
    ("title = \n", "not valid TOML"),
    ("x = " + "[" * 200 + "]" * 200 + "\n", "nest deeper than 64 levels"),
    ("x = " + "9" * 5000 + "\n", "a number of 5,000 digits; at most 100 are read"),
])
def test_a_malformed_or_oversized_template_is_one_line_and_exit_2(templates, capsys, text,
                                                                  message):
    (templates / "bad.toml").write_text(text, encoding="utf-8")
    err = one_line_exit_2(capsys, ["cases"])
    assert "bad.toml" in err and message in err, err


def test_an_oversized_template_is_refused_before_it_is_read(templates, capsys):
    with open(templates / "huge.toml", "wb") as fh:  # sparse: 65 MiB of nothing on disk
        fh.truncate(65 * 1024 * 1024)
    err = one_line_exit_2(capsys, ["cases"])
    assert "huge.toml" in err and "68,157,440 bytes; at most 67,108,864 are read" in err, err


def test_a_template_that_is_not_utf8_names_the_file(templates, capsys):
    (templates / "latin.toml").write_bytes('title = "caf\xe9"\n'.encode("latin-1"))
    err = one_line_exit_2(capsys, ["cases"])
    assert "latin.toml" in err and "not UTF-8" in err, err


def test_the_summaries_are_the_templates(templates):
    (templates / "a.toml").write_text('title = 3\n', encoding="utf-8")
    assert casefile.bundled_case_summaries() == [("a", "hawt", "3")]
    (templates / "b.toml").write_text('= 1\n', encoding="utf-8")
    with pytest.raises(InputError, match="b.toml: not valid TOML"):
        casefile.bundled_case_summaries()


# --------------------------------------------------------------------------- reference data

#: Calls that read a file: a report or a command that makes one reads past the input layer.
FILE_READS = {"open", "read_text", "read_bytes", "loadtxt", "genfromtxt", "read_csv", "load",
              "loads", "reader", "DictReader"}
FILE_READ_MODULES = {"tomllib", "json", "csv", "zipfile"}


def file_reads(path: Path) -> list[str]:
    """The calls of ``path`` that read a file, and its imports of reading modules, as
    ``line: text``."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name in FILE_READS:
                found.append(f"{node.lineno}: {ast.unparse(node)[:80]}")
        elif isinstance(node, ast.Import):
            found += [f"{node.lineno}: import {a.name}" for a in node.names
                      if a.name in FILE_READ_MODULES]
        elif isinstance(node, ast.ImportFrom) and node.module in FILE_READ_MODULES:
            found.append(f"{node.lineno}: from {node.module} import ...")
    return found


@pytest.mark.parametrize("path", sorted((PACKAGE / "report").glob("*.py"))
                         + [PACKAGE / "cli" / "cases.py"], ids=lambda p: p.name)
def test_the_reports_and_the_cases_command_read_no_file_themselves(path):
    assert file_reads(path) == [], f"{path.relative_to(ROOT)} reads a file past bem_sheet.inputs"


def test_the_reference_datasets_read(tmp_path):
    from bem_sheet.inputs import reference_data as rd

    tables = rd.nrel5mw_published_cp_ct()
    assert len(tables) == 2 and all(list(t.columns) == ["tsr", "cp", "ct"] for _, t in tables)
    for name in rd.PUBLISHED_POWER_CURVES:
        curve = rd.published_power_curve(name)
        assert list(curve.columns) == ["wind_speed_m_s", "electrical_power_W", "cp", "thrust_N",
                                       "ct"]
        assert curve.wind_speed_m_s.iloc[0] == 3.0  # the IEA file's 2.999999831, rounded
    assert list(rd.phase6_measured().columns) == list(rd.PHASE6_COLUMNS)
    assert list(rd.rvat_measured().columns) == list(rd.RVAT_COLUMNS)
    sandia = rd.sandia5m_measured()
    assert list(sandia.columns) == ["tsr", "cp"] and sandia.tsr.is_monotonic_increasing
    assert len(rd.ccblade_phase6()["power_W"]) == len(rd.phase6_measured())
    geo = rd.ccblade_geometry()
    assert {"iea15mw", "iea15mw_flat", "nrel5mw"} <= set(geo["cases"])


def reader(name: str):
    from bem_sheet.inputs import reference_data as rd

    return getattr(rd, name)


@pytest.mark.parametrize(("func", "suffix", "text", "message"), [
    ("phase6_measured", "csv", "wind_speed_m_s,rotor_power_W\n5,1\n",
     "lss_torque_Nm: missing column"),
    ("phase6_measured", "csv", "wind_speed_m_s,rotor_power_W,lss_torque_Nm,rpm,rho_kg_m3\n"
     "5,1,2,72,fast\n", "rho_kg_m3: 'fast': not a number"),
    ("phase6_measured", "csv", "wind_speed_m_s,rotor_power_W,lss_torque_Nm,rpm,rho_kg_m3\n",
     "has no rows"),
    ("phase6_measured", "csv", "", "not a readable CSV table"),
    ("rvat_measured", "csv", 'tsr,cp\n"1,2\n', "not a readable CSV table"),
    ("sandia5m_measured", "txt", "1.0 0.1\n2.0\n", "two columns of numbers"),
    ("sandia5m_measured", "txt", "1.0 0.1 0.3\n", "holds 1 rows of 3"),
    ("sandia5m_measured", "txt", "", "holds 0 rows"),
    ("nrel5mw_published_cp_ct", "csv", "# A\nTSR,Cp,Ct\n3,0.1,x\n# B\n3,0.1,0.2\n",
     "A: the table's rows must be three numbers"),
    ("nrel5mw_published_cp_ct", "csv", "# A\nTSR,Cp,Ct\n3,0.1,0.2\n", "holds 1 tables"),
    ("ccblade_phase6", "json", "{", "not valid JSON"),
    ("ccblade_phase6", "json", "[1]", "must be a JSON object"),
    ("ccblade_phase6", "json", '{"wind_speed_m_s": [5, 6]}', "rpm: missing key"),
    ("ccblade_phase6", "json", '{"wind_speed_m_s": [5, 6], "rpm": [72]}',
     "rpm: holds 1 values; 2 expected"),
    ("ccblade_phase6", "json", '{"wind_speed_m_s": [5, "6"]}', "must be a list of finite"),
    ("ccblade_geometry", "json", '{"tsr": [3], "cases": {"a": {"cp": [1]}}}',
     "cases.a.power_W: missing key"),
    ("ccblade_geometry", "json", '{"tsr": [3], "cases": []}', "cases: must be a table"),
    ("ccblade_geometry", "json", "[" * 100_000 + "]" * 100_000, "JSON"),
])
def test_a_malformed_reference_file_is_an_input_error_naming_it(tmp_path, func, suffix, text,
                                                                 message):
    path = tmp_path / f"bad.{suffix}"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match="bad") as info:
        reader(func)(path=path)
    assert message in str(info.value) and "\n" not in str(info.value), str(info.value)


def test_an_unknown_published_curve_names_the_ones_there_are():
    with pytest.raises(InputError, match="'vestas': no published power curve; there are: "
                                         "nrel5mw, iea15mw"):
        reader("published_power_curve")("vestas")


def test_a_missing_bundled_file_is_an_input_error(tmp_path, monkeypatch):
    from bem_sheet.inputs import reference_data as rd

    monkeypatch.setattr(rd, "data_dir", lambda: tmp_path)
    with pytest.raises(InputError, match="cannot read the UNH-RVAT runs"):
        rd.rvat_measured()
