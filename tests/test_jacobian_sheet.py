"""The Jacobian sheet (docs/theory.md section 10.1): dCP/d(chord, twist) per station of
BEM.Refined in live formulas, checked against the engine's exact gradients
(bem_sheet.hawt.gradients.point_gradients, forward-mode dual numbers: a second method) after
LibreOffice and the `formulas` package recompute the workbook, and against the change of the
recomputed CP when a chord or a twist of Table 2 is changed."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import numpy as np
import openpyxl
import pytest

import bem_sheet
from bem_sheet.course.assignment import case_with
from bem_sheet.sheets.jacobian import HEAD, SHEET, not_covered
from bem_sheet.sheets.libreoffice import recalculate
from bem_sheet.sheets.workbook import build_workbook, refined_model, write_workbook

from . import spreadsheet
from .spreadsheet import (
    compare_recalculated,
    compare_with_formulas,
    need_formulas,
    need_libreoffice,
    values,
)

ROOT = Path(__file__).resolve().parents[1]
RTOL, ATOL = 1e-9, 1e-12
CHORD, TWIST = "dCP/dc_j (1/m) [10.23]", "dCP/dtwist_j (1/deg) [10.23]"


def heavily_loaded(high_induction: str):
    """Swift's refined Example 1 with a 4.5 m chord: a reaches 0.54-0.60, past every
    high-induction branch point."""
    case = bem_sheet.load_case("swift_example1_refined")
    return case_with(case, {"blade.chord_m": 4.5}, "test").with_overrides(
        high_induction=high_induction)


def short_polar_case(folder: Path, post_stall: str = "none", aspect_ratio: float | None = None):
    """Swift's Example 1 with tangential induction and tip loss, its airfoil a table that
    stops at -12 and 20 deg (as tests/test_gradients.py): without post-stall the lookup is
    clamped at the inner, stalled stations (slope 0 there), with Viterna it is extended."""
    alpha = np.arange(-12.0, 20.5, 1.0)
    rows = ["alpha_deg,cl,cd"] + [f"{a:g},{0.11 * a - 0.002 * max(a - 8, 0) ** 2 + 0.2:.6f},"
                                  f"{0.008 + 0.0004 * a * a:.6f}" for a in alpha]
    (folder / "short.csv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    toml = (ROOT / "templates" / "swift_example1.toml").read_text(encoding="utf-8")
    for old, new in (('airfoil = "nominal"', 'airfoil = "short.csv"'),
                     ('post_stall = "none"', f'post_stall = "{post_stall}"'),
                     ("tip_loss = false", "tip_loss = true"),
                     ("tangential_induction = false", "tangential_induction = true")):
        assert old in toml
        toml = toml.replace(old, new)
    if aspect_ratio is not None:
        toml = toml.replace("[model]", f"[model]\naspect_ratio = {aspect_ratio!r}")
    (folder / "short.toml").write_text(toml, encoding="utf-8")
    case = bem_sheet.load_case(folder / "short.toml")
    assert not case.blade.airfoils[0].full_circle
    return case


def case_of(name: str, folder: Path | None = None):
    if name.startswith("heavy-"):
        return heavily_loaded(name[6:])
    if name == "short-clamped":
        return short_polar_case(folder)
    if name == "short-viterna":
        return short_polar_case(folder, "viterna", aspect_ratio=20.0)
    if name == "buhl-degenerate":  # the tip element's g3 = 2Fk - (25/9 - 2F) about 1e-4
        return heavily_loaded("buhl").with_overrides(omega_rad_s=1.170189292544)
    if name == "designed":  # bem-sheet design's optimum: dCP/dc near 0 by cancellation
        from bem_sheet.cli import main
        out = folder / "rotor.toml"
        assert main(["design", "--blades", "3", "--radius", "40", "--tsr", "7", "--hub-radius",
                     "2", "--sections", "12", "--max-chord", "3.5", "--method",
                     "glauert-tiploss-drag", "-o", str(out), "--force"]) == 0
        return bem_sheet.load_case(out)
    return bem_sheet.load_case("swift_example1" if name == "default" else name)


def engine(case) -> dict[str, np.ndarray]:
    """The engine's dCP/dchord and dCP/dtwist per station at the refined sheet's point."""
    g = bem_sheet.solve(refined_model(case), derivatives=True).gradients["cp"]
    return {CHORD: np.asarray(g["chord_m"]), TWIST: np.asarray(g["twist_deg"])}


def header_columns(path: Path, sheet: str, row: int) -> dict[str, str]:
    """header text -> column letter of one header row."""
    ws = openpyxl.load_workbook(path, read_only=True)[sheet]
    cells = next(ws.iter_rows(min_row=row, max_row=row))
    return {c.value: c.column_letter for c in cells if isinstance(c.value, str)}


def column(cells, path: Path, header: str, n: int, sheet: str = SHEET,
           first: int = HEAD + 1) -> np.ndarray:
    col = header_columns(path, sheet, first - 1)[header]
    return np.array([cells[(sheet, f"{col}{first + i}")] for i in range(n)], dtype=float)


def assert_close(got: np.ndarray, want: np.ndarray, rtol: float = RTOL, atol: float = ATOL):
    bad = ~np.isclose(got, want, rtol=rtol, atol=atol)
    assert not bad.any(), (np.flatnonzero(bad), got[bad], want[bad])


def write(name: str, path: Path, **kw) -> Path:
    case = None if name == "default" else case_of(name, path.parent)
    return write_workbook(case, path, sweep_points=5, **kw)


# --------------------------------------------------------------------------- layout


def test_the_sheet_follows_bem_refined_and_references_its_rows(tmp_path):
    path = write("default", tmp_path / "ex1.xlsx")
    wb = openpyxl.load_workbook(path)
    names = wb.sheetnames
    assert names.index(SHEET) == names.index("BEM.Refined") + 1
    ws = wb[SHEET]
    heads = {ws.cell(HEAD, j).value: j for j in range(1, ws.max_column + 1)}
    n = bem_sheet.load_case("swift_example1").blade.sections
    # the converged row is referenced, not copied: phi, a, a', F, alpha, CL, CD, sigma', dr
    for head in ("phi (deg)", "a", "a'", "F = F_tip F_hub [7.2]", "alpha (deg)", "CL", "CD",
                 "sigma'", "dr (m): Table 3's weight"):
        for i in range(n):
            v = ws.cell(HEAD + 1 + i, heads[head]).value
            assert isinstance(v, str) and v.startswith("='BEM.Refined'!"), (head, v)
    # the rest is computed by formulas of this sheet (none of them a number)
    for j in range(1, ws.max_column + 1):
        for i in range(n):
            v = ws.cell(HEAD + 1 + i, j).value
            assert v is None or (isinstance(v, str) and v.startswith("=")), (j, i, v)
    # the sum row: dCP/dpitch = sum of dCP/dtwist_j, named
    col = openpyxl.utils.get_column_letter(heads[TWIST])
    assert ws.cell(HEAD + 1 + n, heads[TWIST]).value == f"=SUM({col}{HEAD + 1}:{col}{HEAD + n})"
    assert spreadsheet.name_cell(path, "Jac_dCP_dpitch") == (SHEET, f"{col}{HEAD + 1 + n}")
    about = {r[0].value: r[1].value for r in wb["About"].iter_rows() if r[0].value}
    assert about[SHEET].startswith("dCP/d(chord, twist) per station")
    # print setup as the other sheets: header row and key columns repeated, 10 pt or more
    assert ws.print_title_rows == f"${HEAD}:${HEAD}"
    assert ws.page_setup.orientation == "landscape"
    assert min(c.font.sz for row in ws.iter_rows() for c in row if c.value is not None) >= 10


def test_every_equation_the_headers_cite_is_in_docs_theory(tmp_path):
    from .test_docs import theory_labels

    path = write("default", tmp_path / "ex1.xlsx")
    ws = openpyxl.load_workbook(path)[SHEET]
    text = " ".join(c.value for row in ws.iter_rows() for c in row
                    if isinstance(c.value, str) and not c.value.startswith("="))
    cited = set(re.findall(r"\[(\d+\.\d+)\]", text))
    cited |= {x for a, b in re.findall(r"eqs (\d+\.\d+)-(\d+\.\d+)", text) for x in (a, b)}
    assert {"10.1", "10.7", "10.14", "10.19", "10.22", "10.23"} <= cited, cited
    assert cited <= theory_labels(), cited - theory_labels()
    assert "### 10.1 The Jacobian sheet" in (ROOT / "docs" / "theory.md").read_text("utf-8")


# --------------------------------------------------------------------------- values


COVERED = ["default", "swift_example1_refined", "nrel_phase6", "nrel5mw_flat", "iea15mw_flat",
           "heavy-none", "heavy-glauert", "heavy-buhl", "heavy-spera", "short-clamped",
           "short-viterna", "buhl-degenerate", "designed"]


@pytest.mark.parametrize("name", COVERED)
def test_cached_values_are_the_engines_gradients(tmp_path, name):
    """The cells' cached values (this module's numpy of eqs 10.14-10.23) against the dual
    numbers; the heavy cases put every station of a high-induction branch in use."""
    case = case_of(name, tmp_path)
    path = write(name, tmp_path / "w.xlsx")
    cells = values(path)
    n = case.blade.sections
    want = engine(case)
    for head in (CHORD, TWIST):
        assert_close(column(cells, path, head, n), want[head])
    if name == "buhl-degenerate":  # near Buhl's degenerate point (g1 - sqrt(g2) cancels:
        # the slopes of that form were 2e-6 off the engine here, 1e-3 at g3 = 3e-6)
        k, F = column(cells, path, "k", n)[-1], column(cells, path, "F = F_tip F_hub [7.2]", n)[-1]
        assert 1e-5 < abs(2 * F * k - (25 / 9 - 2 * F)) < 3e-4
    if name == "short-clamped":  # the stalled inner station reads the clamped table: slope 0
        assert column(cells, path, "dCL/dalpha (1/deg) [10.7]", n)[0] == 0.0
        assert column(cells, path, "dCL/dalpha (1/deg) [10.7]", n)[-1] > 0.05
    col = header_columns(path, SHEET, HEAD)["Branch of a(k) [10.17]"]
    used = {cells[(SHEET, f"{col}{HEAD + 1 + i}")] for i in range(n)}
    if name.startswith("heavy-") and name != "heavy-none":
        assert name[6:] in used, used
    else:
        assert used <= {"momentum", "buhl"}


@pytest.mark.parametrize("name", ["default", "heavy-buhl", "nrel5mw_flat"])
def test_intermediate_columns_cache_the_engines_forward_mode_pass(tmp_path, name):
    """The partial columns' cached values are element_chain.element_partials' (the engine's
    forward-mode pass through hawt/element.py, whose closed forms the cells write; issue 31)
    at the sheet's state, to the bit: no parallel recomputation. dAR/dc_j is
    model.case.default_aspect_ratio's on duals, lambda_r the solver's local_tsr."""
    from openpyxl import Workbook

    from bem_sheet.hawt.element_chain import element_partials
    from bem_sheet.hawt.gradient_polar import aspect_ratio_terms
    from bem_sheet.model.case import default_aspect_ratio
    from bem_sheet.numerics.dual import Dual
    from bem_sheet.sheets.jacobian import PARTIALS, JacobianSheet

    case = case_of(name, tmp_path)
    _, _, built = build_workbook(case, jacobian=True, sweep_points=5)
    ref = next(b for b in built if b.m.refined)
    sheet = JacobianSheet(Workbook(), ref)
    v = sheet.values()
    m, refined = ref.m, ref.m.case
    phi = np.radians(np.degrees(m.state.phi))
    terms = aspect_ratio_terms(refined) if sheet.aspect else None
    assert sheet.aspect == (name == "default")
    part = element_partials(m.problem, phi, refined.operating.air_density_kg_m3, terms)
    for key, (quantity, seed) in PARTIALS.items():
        if seed == "AR" and not sheet.aspect:
            assert key not in v
            continue
        np.testing.assert_array_equal(v[key], part[quantity][seed], err_msg=key)
    np.testing.assert_array_equal(v["lam"], m.problem.local_tsr)
    if sheet.aspect:
        n = refined.blade.sections
        ar = default_aspect_ratio(refined.rotor, refined.blade, r_m=m.problem.r,
                                  chord_m=Dual(m.problem.chord, np.eye(n)))
        np.testing.assert_array_equal(v["AR_c"], ar.d)


@pytest.mark.parametrize("iteration", ["unrolled", "circular"])
def test_every_iteration_mode_gives_the_engines_gradients(tmp_path, iteration):
    """The unrolled sheet's a is Swift's fixed point after its steps (and the circular
    workbook's refined sheet iterates unrolled): the derivatives there are the engine's."""
    path = write("default", tmp_path / "w.xlsx", iteration=iteration)
    cells = values(path)
    want = engine(case_of("default"))
    for head in (CHORD, TWIST):
        assert_close(column(cells, path, head, 10), want[head])


def test_the_default_case_needs_its_aspect_ratio_term(tmp_path):
    """Swift's Example 1 refined: the Viterna extension of the nominal airfoil takes the
    blade's own aspect ratio, and its inner station is stalled, so every chord moves its
    polar (eq. 10.22): without the term the sheet would miss the engine by 0.8 % there."""
    case = case_of("default")
    path = write("default", tmp_path / "ex1.xlsx")
    cells = values(path)
    n = case.blade.sections
    fixed = column(cells, path, "dCP/dc_j at fixed AR (1/m) [10.23]", n)
    term = column(cells, path, "dCP/dAR dAR/dc_j (1/m) [10.22]", n)
    want = engine(case)[CHORD]
    assert abs(term[0] / want[0]) > 0.005
    assert not np.allclose(fixed, want, rtol=1e-4)
    assert_close(fixed + term, want)
    # with the aspect ratio given (swift_example1_refined) the sheet has no such columns
    other = write("swift_example1_refined", tmp_path / "ref.xlsx")
    assert "dCP/dAR dAR/dc_j (1/m) [10.22]" not in header_columns(other, SHEET, HEAD)


LO_CASES = ["default", "nrel_phase6", "heavy-glauert", "heavy-buhl", "heavy-spera", "buhl-degenerate",
            "short-clamped"]


def test_libreoffice_recomputes_the_engines_gradients(tmp_path):
    """Every formula of the workbooks recomputed by LibreOffice equals its cached value
    (1e-9), and the Jacobian's dCP/dc_j, dCP/dtwist_j equal the engine's to 1e-9 relative
    (1e-12 absolute); the check lines hold (sum of dCP/dtwist_j = the engine's dCP/dpitch,
    CP from Q' = Table 3's CP, |R| at the solver's tolerance)."""
    need_libreoffice()
    paths = []
    for name in LO_CASES:
        (tmp_path / name).mkdir()
        paths.append(write(name, tmp_path / name / f"{name}.xlsx"))
    got = compare_recalculated(paths[0], tmp_path / "lo", also=paths[1:])
    for name, path, cells in zip(LO_CASES, paths, [got, *got.also], strict=True):
        case = case_of(name, path.parent)
        n = case.blade.sections
        want = engine(case)
        for head in (CHORD, TWIST):
            assert_close(column(cells, path, head, n), want[head])
        g = bem_sheet.solve(refined_model(case), derivatives=True).gradients["cp"]
        pitch = cells[spreadsheet.name_cell(path, "Jac_dCP_dpitch")]
        assert pitch == pytest.approx(g["pitch_deg"], rel=RTOL, abs=ATOL)
        cp = cells[spreadsheet.name_cell(path, "Ref_CP_rotor")]
        sheet, ref = spreadsheet.name_cell(path, "Jac_dCP_dpitch")
        row = int(re.sub(r"\D", "", ref)) + 2
        phi_col = header_columns(path, SHEET, HEAD)["phi (deg)"]
        assert cells[(SHEET, f"{phi_col}{row + 1}")] == pytest.approx(cp, rel=1e-12)
        assert abs(cells[(SHEET, f"{phi_col}{row + 3}")]) < 1e-12
    # the formulas recomputed, not cached: a wrong cached value is caught (tests/spreadsheet)


@pytest.mark.parametrize("name", ["nrel_phase6"])
def test_formulas_package_recomputes_the_engines_gradients(tmp_path, name):
    """(The default workbook, Jacobian sheet included, is recomputed by `formulas` in
    test_workbook.py::test_excel_semantics_engine_recomputes_every_formula, against the cached
    values that test_cached_values_are_the_engines_gradients holds to the engine.)"""
    need_formulas()
    case = case_of(name, tmp_path)
    path = write(name, tmp_path / "w.xlsx")
    got = compare_with_formulas(path)
    cells = {(SHEET, ref): v for (sheet, ref), v in got.items() if sheet == SHEET.upper()}
    n = case.blade.sections
    want = engine(case)
    for head in (CHORD, TWIST):
        assert_close(column(cells, path, head, n), want[head])


# --------------------------------------------------------------------------- first order


def _edit_cells(path: Path, out: Path, edits: dict[tuple[str, str], float]) -> Path:
    """Replace cells (formulas or numbers) by numbers in the file's XML, keeping every other
    cell and cached value, as a user typing into the cell."""
    parts = spreadsheet.sheet_parts(path)
    by_part: dict[str, dict[str, float]] = {}
    for (sheet, ref), v in edits.items():
        by_part.setdefault(parts[sheet], {})[ref] = v
    with zipfile.ZipFile(path) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename).decode("utf-8")
            for ref, v in by_part.get(item.filename, {}).items():
                m = re.search(rf'<c r="{ref}"([^>]*?)(?:/>|>(.*?)</c>)', data, re.S)
                assert m, ref
                attrs = re.sub(r'\s+t="[^"]*"', "", m.group(1))
                data = data[:m.start()] + f'<c r="{ref}"{attrs} t="n"><v>{v!r}</v></c>' + \
                    data[m.end():]
            zout.writestr(item, data.encode("utf-8"))
    return out


def test_a_changed_chord_or_twist_moves_the_recomputed_cp_as_the_sheet_predicts(tmp_path):
    """Swift's Example 1 with the unrolled iteration (the sheet re-converges by itself):
    station 1's chord (stalled: its aspect-ratio term is 0.8 %) and station 6's twist are
    changed by +-h in Table 2 and LibreOffice recomputes CP; the central difference
    (CP(+h) - CP(-h)) / 2h equals the sheet's own derivative to the difference's O(h^2).
    Changing the chord with the Airfoil sheet's aspect ratio set to the new blade's
    S^2/sum(c w) (the engine's model) gives the full dCP/dc_j; with it left as it is, the
    column at fixed aspect ratio."""
    need_libreoffice()
    case = bem_sheet.load_case("swift_example1")
    path = write("default", tmp_path / "ex1.xlsx", iteration="unrolled")
    cells = values(path)
    n, rot, b = case.blade.sections, case.rotor, case.blade
    t2 = header_columns(path, "BEM.Refined", 14)
    c_col, tw_col = t2["Chord c (m)"], t2["Twist (deg)"]
    ar_cell = spreadsheet.name_cell(path, "Aspect_ratio")
    cp_cell = spreadsheet.name_cell(path, "Ref_CP_rotor")
    j, k = 0, 5
    h_c, h_t = 1e-3, 1e-3
    S = rot.tip_radius_m - rot.hub_radius_m
    widths = np.diff(np.concatenate([[rot.hub_radius_m], (b.r_m[1:] + b.r_m[:-1]) / 2,
                                     [rot.tip_radius_m]]))
    edits = []
    for sign in (1, -1):
        chord = b.chord_m.copy()
        chord[j] += sign * h_c
        ar = S ** 2 / float(np.sum(chord * widths))
        edits.append({("BEM.Refined", f"{c_col}{15 + j}"): float(chord[j]), ar_cell: ar})
    for sign in (1, -1):
        edits.append({("BEM.Refined", f"{c_col}{15 + j}"): float(b.chord_m[j] + sign * h_c)})
    for sign in (1, -1):
        edits.append({("BEM.Refined", f"{tw_col}{15 + k}"): float(b.twist_deg[k] + sign * h_t)})
    files = [_edit_cells(path, tmp_path / f"e{i}.xlsx", e) for i, e in enumerate(edits)]
    out = [values(p) for p in recalculate(files, tmp_path / "lo")]
    cp = [o[cp_cell] for o in out]
    assert cp[0] != cells[cp_cell]  # the edit took: the sheet re-converged elsewhere
    full = column(cells, path, CHORD, n)[j]
    fixed = column(cells, path, "dCP/dc_j at fixed AR (1/m) [10.23]", n)[j]
    twist = column(cells, path, TWIST, n)[k]
    assert (cp[0] - cp[1]) / (2 * h_c) == pytest.approx(full, rel=2e-5)
    assert (cp[2] - cp[3]) / (2 * h_c) == pytest.approx(fixed, rel=2e-5)
    assert abs(full - fixed) > 0.005 * abs(full)  # the two predictions are told apart
    assert (cp[4] - cp[5]) / (2 * h_t) == pytest.approx(twist, rel=2e-5)


# --------------------------------------------------------------------------- coverage


@pytest.mark.parametrize("name, overrides, why", [
    ("nrel5mw", {}, "a rotor that is not flat"),
    ("swift_example1_refined", {"yaw_deg": 10.0}, "a rotor that is not flat"),
    ("nrel_phase6", {"stall_delay": "snel"}, "stall delay (snel)"),
    ("short", {"post_stall": "viterna"}, "Viterna extends a table with the blade's own aspect"),
])
def test_models_without_closed_form_cells_have_no_sheet_and_the_about_sheet_says_why(
        tmp_path, name, overrides, why):
    case = (short_polar_case(tmp_path) if name == "short"
            else bem_sheet.load_case(name)).with_overrides(**overrides)
    assert why in (not_covered(refined_model(case)) or "")
    path = write_workbook(case, tmp_path / "w.xlsx", sweep_points=5)
    wb = openpyxl.load_workbook(path, read_only=True)
    assert SHEET not in wb.sheetnames
    about = {r[0].value: r[1].value for r in wb["About"].iter_rows() if r[0].value}
    assert about[SHEET].startswith("not written: ") and why in about[SHEET]


def test_covered_models_have_the_sheet(tmp_path):
    """The other side: a flat table case with Viterna and a given aspect ratio, and the
    skewed-inflow switches on a flat rotor (chi_0 = 0, nothing changes), are covered."""
    for case in (bem_sheet.load_case("nrel_phase6").with_overrides(post_stall="viterna",
                                                                    aspect_ratio=12.0),
                 bem_sheet.load_case("swift_example1_refined").with_overrides(
                     skew_correction="pitt-peters", skew_momentum=True)):
        assert not_covered(refined_model(case)) is None
        wb, _, _ = build_workbook(case, jacobian=True)
        assert SHEET in wb.sheetnames


def test_student_and_assignment_workbooks_have_no_jacobian_sheet():
    case = bem_sheet.load_case("swift_example1")
    for kw in ({"blank": True, "sheets": ("refined",)}, {}, {"jacobian": True, "blank": True}):
        wb, _, _ = build_workbook(case, **kw)
        assert SHEET not in wb.sheetnames, kw
    wb, _, _ = build_workbook(case, jacobian=True)
    assert SHEET in wb.sheetnames


def test_cli_workbook_writes_the_sheet_unless_told_not_to(tmp_path, monkeypatch):
    from bem_sheet.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["-q", "workbook", "-o", "with.xlsx", "--sweep-points", "3"]) == 0
    assert main(["-q", "workbook", "-o", "without.xlsx", "--sweep-points", "3",
                 "--no-jacobian"]) == 0
    assert SHEET in openpyxl.load_workbook("with.xlsx", read_only=True).sheetnames
    assert SHEET not in openpyxl.load_workbook("without.xlsx", read_only=True).sheetnames


def test_a_template_with_its_own_jacobian_sheet_is_refused(tmp_path):
    """A course template holds only its own sheets: one named Jacobian would displace the
    generated sheet (it became "Jacobian1", before BEM.Basic)."""
    from bem_sheet.errors import InputError
    template = ROOT / "templates" / "course_template.xlsx"
    wb = openpyxl.load_workbook(template)
    wb.create_sheet(SHEET)
    wb.save(tmp_path / "t.xlsx")
    with pytest.raises(InputError, match="already has sheet.*Jacobian"):
        write_workbook(None, tmp_path / "w.xlsx", template=tmp_path / "t.xlsx")
    assert not (tmp_path / "w.xlsx").exists()


def test_several_sectors_on_a_flat_rotor_say_so():
    case = bem_sheet.load_case("swift_example1_refined").with_overrides(sectors=4)
    assert refined_model(case).flat
    assert "4 azimuth sectors" in not_covered(refined_model(case))


def _coned_refined_sheet(precone_deg: float = 5.0):
    """BEM.Refined of Swift's refined Example 1 with a precone (a rotor the Jacobian sheet
    refuses), as built by build_workbook."""
    from bem_sheet.sheets.workbook import build_workbook

    case = case_with(bem_sheet.load_case("swift_example1_refined"),
                     {"rotor.precone_deg": precone_deg}, "test")
    wb, _, built = build_workbook(case, sweep_points=3)
    return wb, next(b for b in built if b.m.refined)


def test_cp_is_normalised_by_the_swept_radius_as_the_engine_does(tmp_path):
    """Every CP on the sheet (dCP/dc_j, dCP/dtwist_j, dCP/dAR, the check CP) divides by the
    sheet's swept-radius cell Jac_R_swept, R cos(precone) (eq. G10, model.geometry.swept_radius),
    not by the tip radius: on a flat rotor R cos 0 = R_tip; on a coned BEM.Refined the cell's
    formula and value are the refined sheet's own CP normaliser and the engine's."""
    import math

    from bem_sheet.model.geometry import swept_radius
    from bem_sheet.sheets.jacobian import SWEPT_RADIUS, swept_radius_cell

    for name in ("nrel_phase6", "default"):  # the default case has the dCP/dAR column
        path = write(name, tmp_path / f"{name}.xlsx")
        formulas, cached = spreadsheet.read_cells(path)
        cps = [f for (s, _), f in formulas.items() if s == SHEET and "*PI()*" in f]
        assert cps and all(f"PI()*{SWEPT_RADIUS}^2" in f for f in cps), name
        assert not any("R_tip^2" in f for f in cps), name
        sheet, ref = spreadsheet.name_cell(path, SWEPT_RADIUS)
        case = refined_model(case_of(name, tmp_path))
        assert cached[(sheet, ref)] == swept_radius(case.rotor.tip_radius_m, 0.0)
        assert formulas[(sheet, ref)] == "=Ref_R_tip"
    wb, coned = _coned_refined_sheet(5.0)
    text, value = swept_radius_cell(coned)
    tip = coned.m.case.rotor.tip_radius_m
    assert value == swept_radius(tip, math.radians(5.0)) and value < tip
    assert "Ref_Precone_deg" in text
    (title, cell), = list(wb.defined_names["Ref_CP_rotor"].destinations)
    assert f"({text})^2" in wb[title][cell.replace("$", "")].value  # BEM.Refined's own CP
    op = coned.m.case.operating
    res = bem_sheet.solve(coned.m.case).summary()  # the engine's CP is on the same radius
    from bem_sheet.hawt.rotor_coefficients import power_coefficient

    assert np.isclose(power_coefficient(res["power_W"], op.air_density_kg_m3, value,
                                        op.wind_speed_m_s), res["cp"], rtol=1e-12)


def test_a_coned_rotor_is_refused_with_a_clear_error():
    """The sheet is written for flat rotors only (not_covered); asked for a coned one it
    raises, naming why, rather than writing cells of the flat rotor's equations."""
    from bem_sheet.errors import InputError
    from bem_sheet.sheets.jacobian import write_jacobian_sheet

    wb, coned = _coned_refined_sheet(5.0)
    with pytest.raises(InputError, match="Jacobian sheet cannot be written: a rotor that is "
                                         "not flat"):
        write_jacobian_sheet(wb, coned)
    assert SHEET not in wb.sheetnames
