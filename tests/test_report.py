"""Comparison reports: they build, their figures are real PNGs, their numbers are the API's,
and the committed reports/ are current."""

from __future__ import annotations

import re
from html import escape as html_escape

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest

import bem_sheet
from bem_sheet.cli import main
from bem_sheet.errors import InputError
from bem_sheet.inputs.vawt_case import load_vawt_case
from bem_sheet.report import FIG_DPI, FIG_SIZE_IN, REPORTS, build, compare_cases, write_report, write_reports
from bem_sheet.report.document import NOISE_BOUND

from .conftest import ROOT

W, H = int(FIG_SIZE_IN[0] * FIG_DPI), int(FIG_SIZE_IN[1] * FIG_DPI)


# Every report is built once (the slowest part of this file) and written, as
# `bem-sheet report all -o DIR` writes it; the tests below read both. Under pytest-xdist the
# module's tests run on one worker (conftest.py), so the reports are built once per run.
pytestmark = pytest.mark.xdist_group("reports")


@pytest.fixture(scope="module")
def built():
    return {name: build(name) for name in REPORTS}


@pytest.fixture(scope="module")
def written(tmp_path_factory, built):
    out = tmp_path_factory.mktemp("reports")
    for rep in built.values():
        write_report(rep, out)
    return out


def test_write_reports_writes_what_build_and_write_report_write(tmp_path, written):
    """`report all` (write_reports) writes the same files as build + write_report (checked on
    the cheapest report to build again, nrel5mw: 0.4 s of CPU against hawt-vs-vawt's 1.7 s)."""
    paths = write_reports(["nrel5mw"], tmp_path)
    assert sorted(p.name for p in paths) == sorted(p.name for p in (written / "nrel5mw").iterdir())
    assert (tmp_path / "nrel5mw" / "findings.csv").read_text() == (
        written / "nrel5mw" / "findings.csv").read_text()


@pytest.mark.parametrize("name", list(REPORTS))
def test_each_report_builds_with_labelled_pngs_csvs_and_html(written, built, name):
    folder = written / name
    rep = built[name]
    assert rep.figures
    html = (folder / "index.html").read_text()
    assert "data:image/png;base64," in html and "<img" not in html.replace("<img alt", "")
    for f in rep.figures:
        ax = f.figure.axes[0]
        assert ax.get_xlabel() and ax.get_ylabel() and "(" in ax.get_xlabel()
        assert ax.get_legend() is not None and f.caption
        img = mpimg.imread(folder / f"{f.name}.png")
        assert img.shape[:2] == (H, W)
        assert img.std() > 0.01  # not blank
        data = pd.read_csv(folder / f"{f.name}.csv")
        assert len(data) > 0
    for finding in rep.findings:
        assert finding.passed, finding
        assert html_escape(finding.statement) in html


def test_report_numbers_equal_the_api(written):
    totals = pd.read_csv(written / "swift-example1" / "totals.csv")
    basic = bem_sheet.solve("swift_example1").table3.iloc[0]
    row = totals[totals.variant == "basic"].iloc[0]
    for col in ("thrust_N", "torque_Nm", "power_W", "cp", "ct"):
        assert row[col] == pytest.approx(basic[col], rel=1e-9)
    refined = bem_sheet.solve("swift_example1", post_stall="viterna", tangential_induction=True,
                              tip_loss=True, high_induction="buhl").table3.cp.iloc[0]
    assert totals.cp.iloc[-1] == pytest.approx(refined, rel=1e-9)
    nrel = pd.read_csv(written / "nrel5mw" / "cp_tsr.csv")
    api = bem_sheet.sweep("nrel5mw_flat", tsr=nrel.tsr.to_numpy())
    np.testing.assert_allclose(nrel.cp, api.cp, rtol=1e-9)
    sandia = pd.read_csv(written / "vawt-measured" / "agreement.csv").iloc[0]
    rot = load_vawt_case("sandia_5m")
    assert sandia.model_cp_max == pytest.approx(rot.max_point()[1], rel=1e-9)
    beans = pd.read_csv(written / "beans-paper" / "fig9_blade_angle_sweep.csv")
    r56 = load_vawt_case("beans_base").with_values(phi_m_deg=56.0)
    assert beans[np.isclose(beans.value, 56.0)].cp_max.iloc[0] == pytest.approx(
        r56.max_point()[1], rel=1e-9)
    html = (written / "nrel5mw" / "index.html").read_text()
    best = api.loc[api.cp.idxmax()]
    assert f"{best.cp:.4f}" in html


#: A number as the reports print it in text: "0.4858", "-2.32", "8.1e-10", "55".
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")


def printed_numbers(text: str) -> tuple[str, list[tuple[float, float]]]:
    """The text with each number replaced by "#", and each number with one unit of its last
    printed digit ("0.4858": 1e-4, "8.1e-10": 1e-11; an integer "55": 0, compared exactly)."""
    found = []
    for m in NUMBER.finditer(text):
        token = m.group()
        mantissa, _, exp = token.lower().partition("e")
        decimals = len(mantissa.partition(".")[2])
        unit = 0.0 if "." not in mantissa and not exp else 10.0 ** (int(exp or 0) - decimals)
        found.append((float(token), unit))
    return NUMBER.sub("#", text), found


def same_printed_text(a: str, b: str) -> bool:
    """Texts equal with numbers masked, and each number equal to the other's within one unit
    of the finer last printed digit (a value rounded on either side of a digit boundary differs by
    one unit there; anything more is a change of result)."""
    ma, na = printed_numbers(a)
    mb, nb = printed_numbers(b)
    if ma != mb or len(na) != len(nb):
        return False
    return all(abs(x - y) <= min(ux, uy) * (1 + 1e-9) + 1e-12 * max(abs(x), abs(y))
               for (x, ux), (y, uy) in zip(na, nb, strict=True))


def test_printed_numbers_compare_to_their_printed_precision():
    """The comparison must be able to fail: a changed word, a changed count, a number off by
    more than one unit in its last digit, a noise figure written as digits instead of a bound."""
    detail = "55 wind speeds, largest relative error below 1e-12; Cp max 0.4858 at TSR 7.70"
    assert same_printed_text(detail, detail)
    assert same_printed_text(detail, detail.replace("0.4858", "0.4857"))  # rounding flip
    assert same_printed_text("peak-to-peak 8.88e-16", "peak-to-peak 8.89e-16")
    for changed in (detail.replace("0.4858", "0.4856"), detail.replace("55", "54"),
                    detail.replace("below 1e-12", "4.3e-14"), detail.replace("below 1e-12", "below 1e-11"),
                    detail.replace("7.70", "7.80"), detail.replace("wind", "water"),
                    detail + ", 3 more"):
        assert not same_printed_text(detail, changed), changed
    assert printed_numbers("x_0 8.048 -> 7.361 (fig9, c/r 0.075)")[0] == "x_0 # -> # (fig9, c/r #)"


def test_noise_level_figures_are_written_as_bounds(written):
    """A figure at rounding-noise level (nonzero, below 1e-12) differs from machine to
    machine: the findings write it as a bound ("below 1e-12"), never as its digits."""
    for name in REPORTS:
        for text in pd.read_csv(written / name / "findings.csv").detail.astype(str):
            for m in NUMBER.finditer(text):
                v = abs(float(m.group()))
                if 0 < v < NOISE_BOUND:
                    assert text[:m.start()].endswith("below "), (name, text)


def test_committed_reports_are_current(written):
    """reports/ is regenerated by `bem-sheet report all -o reports`: compare the data, numbers
    to 1e-7 (relative; 1e-9 absolute), text with its numbers to their printed precision."""
    committed = ROOT / "reports"
    assert committed.is_dir(), "run: bem-sheet report all -o reports"
    for name in REPORTS:
        for fresh in sorted((written / name).glob("*.csv")):
            old = committed / name / fresh.name
            assert old.is_file(), f"{old} missing: regenerate the reports"
            a, b = pd.read_csv(fresh), pd.read_csv(old)
            assert list(a.columns) == list(b.columns) and len(a) == len(b), old
            for col in a.columns:
                if pd.api.types.is_numeric_dtype(a[col]) and pd.api.types.is_numeric_dtype(b[col]):
                    np.testing.assert_allclose(a[col], b[col], rtol=1e-7, atol=1e-9,
                                               err_msg=f"{old}:{col}")
                else:
                    sa, sb = a[col].fillna("").astype(str), b[col].fillna("").astype(str)
                    bad = [(x, y) for x, y in zip(sa, sb, strict=True) if not same_printed_text(x, y)]
                    assert not bad, f"{old}:{col}: fresh {bad[0][0]!r}, committed {bad[0][1]!r}"
        assert (committed / name / "index.html").is_file()


def test_compare_cases_api():
    data, fig = compare_cases(["swift_example1", "swift_example1"], tsr=[5.0, 8.0],
                              labels=["basic", "tip loss"], overrides=[{}, {"tip_loss": True}])
    assert set(data.label) == {"basic", "tip loss"} and len(data) == 4
    b = data[data.label == "basic"].cp.to_numpy()
    t = data[data.label == "tip loss"].cp.to_numpy()
    assert (t < b).all()
    assert fig.axes[0].get_legend() is not None
    with pytest.raises(InputError, match="same length"):
        compare_cases(["swift_example1"], tsr=[5.0], labels=["a", "b"])


def test_bad_report_names_and_output_folders(tmp_path, capsys):
    with pytest.raises(InputError, match="no such report"):
        write_reports(["nope"], tmp_path)
    assert main(["report", "nope", "-o", str(tmp_path)]) == 2
    assert "available: swift-example1" in capsys.readouterr().err
    f = tmp_path / "afile"
    f.write_text("x")
    assert main(["report", "nrel5mw", "-o", str(f)]) == 2
    assert "not a folder" in capsys.readouterr().err
    with pytest.raises(InputError, match="cannot create the output folder"):
        write_report(build("hawt-vs-vawt"), f / "sub")
    assert main(["report", "--list"]) == 0
    assert capsys.readouterr().out.split() == list(REPORTS)
