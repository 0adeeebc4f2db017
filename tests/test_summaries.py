"""Results print as summaries (issue 31 item 4): ``repr`` is one short line naming the
headline values with their units, ``_repr_html_`` a small HTML table, as
:class:`bem_sheet.hawt.rotor.BemResult` does; neither falls back to the dataclass's
field-by-field repr (which prints every table and station array)."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import bem_sheet
from bem_sheet.hawt.design import RotorDesign
from bem_sheet.hawt.gradients import PointGradients
from bem_sheet.hawt.optimize import OptimizationResult

MAX_REPR = 400
MAX_HTML = 1200


def _dataclass_repr(obj: object) -> str:
    """The repr dataclasses would have given ``obj`` (every field)."""
    fields = ", ".join(f"{f.name}={getattr(obj, f.name)!r}" for f in dataclasses.fields(obj))
    return f"{type(obj).__qualname__}({fields})"


def _check(obj: object, words: list[str]) -> str:
    text = repr(obj)
    assert text != _dataclass_repr(obj), "repr fell back to the dataclass's field-by-field repr"
    assert type(obj).__repr__ is not object.__repr__
    assert "\n" not in text and len(text) < MAX_REPR, (len(text), text)
    assert text.startswith(type(obj).__name__ + "(")
    for w in words:
        assert w in text, (w, text)
    page = obj._repr_html_()
    assert page.startswith("<table>") and page.endswith("</table>"), page
    assert "<caption>" in page and page.count("<tr>") >= 4 and len(page) < MAX_HTML, page
    assert "<th>" in page and "<td>" in page
    return text


@pytest.fixture(scope="module")
def design() -> RotorDesign:
    return bem_sheet.design_rotor(blades=3, tip_radius_m=40.0, design_tsr=7.0, sections=20)


def test_rotor_design_summary(design):
    text = _check(design, ["'schmitz'", "3 blades", "tip radius 40 m", "design TSR 7",
                           "20 stations", "ideal CP"])
    cp = float(re.search(r"ideal CP ([0-9.]+)", text).group(1))
    assert cp == pytest.approx(float(bem_sheet.ideal_cp(7.0)[0]), abs=1e-4)
    s = design.summary()
    assert s["blades"] == 3 and s["tip_radius_m"] == 40.0 and s["design_tsr"] == 7.0
    assert "40 m" in design._repr_html_()


def test_point_gradients_summary():
    case = bem_sheet.load_case("swift_example1_refined")
    op = case.operating
    pg = bem_sheet.point_gradients(case, [op.wind_speed_m_s, 1.1 * op.wind_speed_m_s],
                                   [op.omega_rad_s] * 2, [op.pitch_deg] * 2)
    assert isinstance(pg, PointGradients)
    text = _check(pg, ["2 points", f"{case.blade.sections} stations", "outputs", "variables",
                       " W", "converged 2/2"])
    s = pg.summary()
    assert s["points"] == 2 and s["outputs"] == len(pg.gradients)
    assert s["power_min_W"] == pytest.approx(float(np.min(pg.values["power_W"])))
    assert f"{s['outputs']} outputs x {s['variables']} variables" in text


@pytest.fixture(scope="module")
def optimum() -> OptimizationResult:
    return bem_sheet.optimize_blade("swift_example1_refined", "cp", control_points=3,
                                    restarts=0, max_iterations=3)


def test_optimization_result_summary(optimum):
    text = _check(optimum, ["cp:", "->", "iterations", "evaluations",
                            f"success {optimum.success}"])
    s = optimum.summary()
    assert s["iterations"] == optimum.iterations and s["gain"] == pytest.approx(optimum.gain)
    assert f"{s['baseline']:.6g}" in text and f"{s['optimum']:.6g}" in text
