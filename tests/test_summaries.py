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


# --------------------------------------------------------------------------- names (issue 31)
# The renamed arguments and functions of this change, each old name still working with a
# DeprecationWarning that names the new one.


def test_rotor_coefficients_take_unit_suffixed_arguments_and_the_old_keywords_warn():
    import inspect
    import warnings

    from bem_sheet.hawt import rotor_coefficients as rc
    from bem_sheet.numerics.dual import Dual

    rho, R, V = 1.225, 40.0, 10.0
    for fn, load in ((rc.power_coefficient, "power"), (rc.thrust_coefficient, "thrust"),
                     (rc.torque_coefficient, "torque")):
        new = list(inspect.signature(fn).parameters)
        assert new[1:] == ["air_density_kg_m3", "radius_m", "wind_speed_m_s"]
        assert new[0] in ("power_W", "thrust_N", "torque_Nm")
        want = fn(2e5, rho, R, V)
        assert fn(**dict(zip(new, (2e5, rho, R, V), strict=True))) == want
        with pytest.warns(DeprecationWarning, match=new[0]):
            assert fn(**{load: 2e5, "rho": rho, "radius": R, "wind_speed": V}) == want
        assert rc.ROTOR_EQUATIONS[fn.__name__] is fn and callable(fn.formula)
        assert fn.formula("P", "rho", "R", "V").count("rho") == 1
        d = fn(Dual.seed(np.array([2e5]), 0, 1), rho, R, V)  # the forward-mode numbers
        np.testing.assert_allclose(d.d[0], want / 2e5, rtol=1e-15)
    assert list(inspect.signature(rc.wind_power).parameters) == \
        ["air_density_kg_m3", "radius_m", "wind_speed_m_s"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc.wind_power(rho, R, V)  # by position: no warning


def test_operating_arrays_and_blockage_correction_old_keywords_warn():
    from bem_sheet.hawt.gradients import operating_arrays
    from bem_sheet.vawt.blockage import blockage_correction, channel_disc

    with pytest.warns(DeprecationWarning, match="wind_speed_m_s"):
        v, om, p = operating_arrays(wind_speed=[8.0, 9.0], omega=[1.0, 1.1], pitch_deg=[0, 0],
                                    key="test")
    assert v.tolist() == [8.0, 9.0] and om.tolist() == [1.0, 1.1]
    args = (np.array([0.3]), np.array([0.8]), np.array([2.0]))
    want = blockage_correction(*args, wind_speed_m_s=np.array([1.0]), blockage_ratio=0.2)
    with pytest.warns(DeprecationWarning, match="blockage_ratio"):
        got = blockage_correction(*args, wind_speed=np.array([1.0]), blockage=0.2)
    assert got["cp_blocked"] == want["cp_blocked"]
    with pytest.warns(DeprecationWarning, match="blockage_ratio"):
        assert channel_disc(np.array([0.5]), blockage=0.2)["beta4"] == \
            channel_disc(np.array([0.5]), 0.2)["beta4"]


def test_vawt_area_coefficients_have_their_own_names_and_the_old_ones_warn():
    from bem_sheet.vawt import disc

    assert {"area_power_coefficient", "area_thrust_coefficient"} <= set(disc.DISC_EQUATIONS)
    assert not {"power_coefficient", "thrust_coefficient"} & set(disc.DISC_EQUATIONS)
    assert "power_coefficient" not in disc.__all__
    for old, new in disc.RENAMED.items():
        with pytest.warns(DeprecationWarning, match=new):
            assert getattr(disc, old) is getattr(disc, new)
    assert disc.area_power_coefficient(8.0, 1.0, 2.0, 2.0) == 1.0
    with pytest.warns(DeprecationWarning, match="area_m2"):
        assert disc.area_thrust_coefficient(thrust=4.0, density=1.0, v=2.0, area=2.0) == 1.0


def test_api_signatures_show_public_types():
    import inspect
    import typing

    sig = inspect.signature(bem_sheet.api.design_rotor)
    assert sig.return_annotation == "RotorDesign"
    assert typing.get_type_hints(bem_sheet.api.design_rotor)["return"] is bem_sheet.RotorDesign
    for name in ("solve", "sweep", "power_curve", "cp_surface", "optimize_blade",
                 "point_gradients"):
        first = next(iter(inspect.signature(getattr(bem_sheet.api, name)).parameters.values()))
        assert first.name == "case" and first.annotation == "Case | str | Path", name
    assert "_design." not in str(sig) and "_gradients." not in str(
        inspect.signature(bem_sheet.point_gradients))


def test_aep_and_dmst_summaries():  # PROPOSED (energy.py, vawt/dmst.py): not on this branch
    case = bem_sheet.load_case("nrel5mw")
    res = bem_sheet.aep(bem_sheet.power_curve(case), mean_wind_m_s=8.0)
    _check(res, ["AEP", " MWh", "capacity factor", "mean wind 8 m/s", "Weibull k 2"])
    d = bem_sheet.dmst("sandia_5m", [2.0, 4.0, 6.0])
    text = _check(d, ["3 tip speed ratios 2 to 6", "Cp max", "converged"])
    assert f"{d.curve.cp.max():.4f}" in text
