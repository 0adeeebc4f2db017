"""Names that say one thing (issue 31 item 4): Table 2's in-plane coefficient is
``c_inplane`` (Swift eq. 5.7), its old name ``ct`` still reads it with a DeprecationWarning
for one minor version, and Table 3's ``ct`` (the thrust coefficient, eq. 5.16) is untouched;
a result prints as a summary."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import bem_sheet


@pytest.fixture(scope="module")
def result():
    return bem_sheet.solve("swift_example1")


def test_table2_in_plane_coefficient_is_c_inplane_and_ct_still_reads_it(result):
    t2 = result.table2
    assert "c_inplane" in t2.columns and "ct" not in t2.columns
    with pytest.warns(DeprecationWarning, match="c_inplane"):
        old = t2["ct"]
    with pytest.warns(DeprecationWarning, match="c_inplane"):
        attr = t2.ct
    with pytest.warns(DeprecationWarning, match="c_inplane"):
        picked = t2[["section", "ct"]]
    np.testing.assert_array_equal(old.to_numpy(), t2["c_inplane"].to_numpy())
    np.testing.assert_array_equal(attr.to_numpy(), t2["c_inplane"].to_numpy())
    assert list(picked.columns) == ["section", "ct"]
    assert result.to_dict()["table2"][0]["ct"] == result.to_dict()["table2"][0]["c_inplane"]


def test_table3_ct_is_the_thrust_coefficient_without_a_warning(result):
    t3 = result.table3
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ct = float(t3["ct"].iloc[0])
        assert float(t3.ct.iloc[0]) == ct
    op, rot = result.case.operating, result.case.rotor
    thrust = float(t3["thrust_N"].iloc[0])
    dyn = 0.5 * op.air_density_kg_m3 * op.wind_speed_m_s ** 2 * np.pi * rot.swept_radius_m ** 2
    assert ct == pytest.approx(thrust / dyn, rel=1e-12)  # eq. 5.16


def test_result_prints_a_summary(result):
    text = repr(result)
    assert len(text) < 300 and "Swift Example 1" in text
    for word in ("power", "thrust", "CP", "CT", "converged"):
        assert word in text
    html = result._repr_html_()
    assert html.startswith("<table>") and "CP" in html and "converged" in html
