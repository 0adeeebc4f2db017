from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Under CI the property tests run a fixed, reproducible set of examples.
settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


_OFFICE: list = []  # the LibreOffice this test process hands its conversions to


def pytest_configure(config):
    """Start one LibreOffice for this test process (each xdist worker, or a run without
    xdist; not xdist's controller, which runs no test) while the tests are collected."""
    from bem_sheet.sheets.libreoffice import soffice_path

    from .spreadsheet import OfficeServer

    controller = getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput")
    exe = soffice_path()
    if exe and not controller and not config.option.collectonly and OfficeServer.ENV not in os.environ:
        _OFFICE.append(OfficeServer(exe))


def pytest_unconfigure(config):  # noqa: ARG001
    while _OFFICE:
        _OFFICE.pop().stop()
        os.environ.pop("BEM_SHEET_LO_PROFILE", None)


@pytest.fixture(scope="session", autouse=True)
def one_libreoffice():
    """Conversions go to this process's LibreOffice once it is up; if it did not come up,
    each conversion starts its own, as without this fixture."""
    if _OFFICE:
        server = _OFFICE[0]
        if server.ready():
            os.environ[server.ENV] = str(server.profile)
        else:
            _OFFICE.pop().stop()
    yield


@pytest.fixture
def shared() -> Path:
    if not SHARED.is_dir():
        pytest.skip("../shared reference data not present")
    return SHARED


@pytest.fixture
def viterna_cases(tmp_path):
    """Two cases whose Viterna extension takes the blade's own aspect ratio (eq. 10.12):
    swift_example1 on its nominal airfoil, and on a table that stops at -12..20 deg."""
    from bem_sheet.inputs.case import load_case
    templates = Path(__file__).resolve().parents[1] / "templates"
    nominal = load_case("swift_example1").with_overrides(post_stall="viterna", tip_loss=True)
    rows = ["alpha_deg,cl,cd"] + [f"{a:g},{0.11 * a - 0.002 * max(a - 8, 0) ** 2 + 0.2:.6f},"
                                  f"{0.008 + 0.0004 * a * a:.6f}" for a in range(-12, 21)]
    (tmp_path / "short.csv").write_text("\n".join(rows) + "\n")
    toml = (templates / "swift_example1.toml").read_text().replace(
        'airfoil = "nominal"', 'airfoil = "short.csv"').replace(
        'post_stall = "none"', 'post_stall = "viterna"')
    (tmp_path / "short.toml").write_text(toml)
    return nominal, load_case(tmp_path / "short.toml")


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


#: CPU seconds (the test's process and its children, LibreOffice included) of the tests that
#: take 5 s or more, measured on this machine (2026-12-17, 2 CPUs). Under pytest-xdist
#: (--dist loadgroup: every test its own unit of work, but the xdist_group modules
#: test_report.py and test_print.py, which xdist hands out first) the units go to whichever
#: worker is free in collection order: the longest first, so that the two workers end
#: together instead of one finishing a long test alone. A new slow test belongs here. (The
#: assignment tests' figures include their pool of student processes, which per-test
#: RUSAGE_CHILDREN misses: 82 s for the five, measured for the whole pytest process.)
SLOW = {
    # measured in session 15 (CPU of the test process and its waited children; the
    # LibreOffice server's share, not in that figure, estimated from the wall time at load)
    "test_tow_tank.py::test_rvat_sheet_struts_recalculate_in_both_engines": 60,
    "test_copies.py::test_an_honest_class_of_40_graded_from_its_files_flags_only_the_copy": 30,
    "test_marking.py::test_a_is_checked_against_the_students_own_a_new": 20,
    "test_tow_tank.py::test_featured_sheet_recalculates_in_both_engines": 20,
    "test_gnumeric.py::test_formulas_recomputes_every_student_sheet_and_key[key-power]": 21,
    "test_tow_tank.py::test_cylinder_strut_through_the_drag_crisis_recalculates_in_both_engines": 15,
    "test_gnumeric.py::test_formulas_recomputes_every_student_sheet_and_key[key-refined]": 9,
    "test_gnumeric.py::test_formulas_recomputes_every_student_sheet_and_key[key-basic]": 8,
    "test_copies.py::test_no_honest_submission_of_a_class_of_40_is_flagged": 8,
    "test_dmst.py::test_dmst_sheet_clamps_a_table_that_is_not_a_full_circle_as_the_engine_does": 8,
    "test_turbine_files.py::test_windio_gives_the_same_rotor_and_its_cp_gap_to_the_deck_is_the_"
    "stated_one": 6,
    "test_spreadsheet.py::test_the_running_libreoffice_recalculates_as_a_private_one": 6,
    "test_solver.py::test_random_rotors_root_or_flag_never_silent_nan": 5,
    # added with the session's merges (CPU seconds measured by their authors, under load)
    "test_gnumeric.py::test_gnumeric_recomputes_every_workbook_to_its_cached_values": 45,
    "test_workbook.py::test_unrolled_yawed_phase6_recalculates_to_engine": 120,
    "test_workbook.py::test_stall_delay_unrolled_sheet_recalculates_to_engine": 20,
    "test_workbook.py::test_skewed_unrolled_sheet_recalculates_to_engine": 15,
    "test_workbook.py::test_stall_delay_sheet_recalculates_to_engine": 10,
    "test_workbook.py::test_skewed_inflow_sheet_recalculates_to_engine": 10,
    "test_workbook.py::test_excel_semantics_engine_recomputes_the_geometry_sheet": 104,
    "test_workbook.py::test_excel_semantics_engine_recomputes_the_skewed_sheet": 68,
    "test_workbook.py::test_excel_semantics_engine_recomputes_the_stall_delay_sheet": 10,
    "test_workbook.py::test_changed_input_reconverges_to_engines_new_answer[nrel5mw-unrolled]": 33,
    "test_workbook.py::test_nrel5mw_tabulated_polars_recalculate_to_engine[unrolled]": 30,
    "test_workbook.py::test_excel_semantics_engine_recomputes_every_formula[nrel5mw-solver]": 30,
    "test_workbook.py::test_changed_input_reconverges_to_engines_new_answer[nrel5mw-circular]": 27,
    "test_workbook.py::test_editing_precone_reconverges_the_unrolled_geometry_sheet": 27,
    "test_workbook.py::test_nrel5mw_tabulated_polars_recalculate_to_engine[circular]": 25,
    "test_workbook.py::test_high_induction_switch_cell_moves_a_heavy_case_between_corrections": 22,
    "test_workbook.py::test_heavily_loaded_case_recalculates_with_every_high_induction_correction"
    "[buhl-unrolled]": 21,
    "test_assignment.py::test_a_class_generates_and_grades_in_one_command_each": 21,
    "test_assignment.py::test_forty_students_get_forty_different_graded_answer_sets[design-vary3]": 20,
    "test_dmst.py::test_dmst_sheet_recalculates_to_the_engine_in_both_engines": 19,
    "test_workbook.py::test_excel_semantics_engine_recomputes_every_formula[sandia_5m-solver]": 18,
    "test_workbook.py::test_wrong_cached_value_is_caught_by_the_check": 15,
    "test_workbook.py::test_excel_semantics_engine_recomputes_every_formula[None-solver]": 14,
    "test_design.py::test_design_sheet_in_the_excel_semantics_engine": 14,
    "test_assignment.py::test_forty_students_get_forty_different_graded_answer_sets[power-vary2]": 15,
    "test_assignment.py::test_forty_students_get_forty_different_graded_answer_sets[refined-vary1]": 13,
    "test_assignment.py::test_forty_students_get_forty_different_graded_answer_sets[basic-vary0]": 13,
    "test_workbook.py::test_excel_semantics_engine_recomputes_every_formula[heavy-glauert-solver]": 14,
    "test_docs.py::test_the_tutorial_runs_as_written": 13,
    "test_workbook.py::test_heavily_loaded_case_recalculates_with_every_high_induction_correction"
    "[glauert-unrolled]": 12,
    "test_design.py::test_changing_the_design_tsr_reshapes_the_blade_and_its_cp": 11,
    "test_workbook.py::test_refined_switch_cells_drive_the_formulas": 10,
    "test_operation.py::test_power_curve_sheet_recalculates_and_follows_the_mean_wind": 10,
    "test_workbook.py::test_geometry_sheet_recalculates_to_engine[iea15mw-overrides0]": 10,
    "test_workbook.py::test_heavily_loaded_case_recalculates_with_every_high_induction_correction"
    "[spera-unrolled]": 9,
    "test_assignment.py::test_grading_perfect_planted_mistake_and_problem_files": 9,
    "test_hostile.py::test_a_recalculation_bomb_is_refused_at_the_limits_and_the_class_goes_on": 9,
    "test_hostile.py::test_xlsm_and_upper_case_submissions_needing_recalculation_are_graded": 8,
    "test_operation.py::test_power_assignment_hands_out_the_aep_cells_and_grades_them": 8,
    "test_design.py::test_design_assignment_grades_phi_chord_and_twist": 6,
    "test_turbine_files.py::test_windio_duplicate_airfoil_and_formula_like_name": 6,
    "test_workbook.py::test_default_workbook_recalculates_to_engine[unrolled]": 5,
    "test_assignment.py::test_generate_layout_values_and_safety": 5,
    "test_jacobian_sheet.py::test_formulas_package_recomputes_the_engines_gradients": 17,
    "test_jacobian_sheet.py::test_a_changed_chord_or_twist_moves_the_recomputed_cp_as_the_sheet_predicts": 9,
    "test_jacobian_sheet.py::test_libreoffice_recomputes_the_engines_gradients": 5,
}


def pytest_collection_modifyitems(config, items):  # noqa: ARG001
    """The slow tests first, longest first; the rest as collected (a stable sort)."""
    def seconds(item) -> float:
        nodeid = item.nodeid.removeprefix("tests/")
        return SLOW.get(nodeid, SLOW.get(nodeid.split("[", 1)[0], 0))

    items[:] = sorted(items, key=lambda item: -seconds(item))
