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

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "bem_sheet"


def one_line_exit_2(capsys, argv: list[str]) -> str:
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, (code, err)
    assert err.startswith("bem-sheet: error:") and "\n" not in err and "Traceback" not in err, err
    return err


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
