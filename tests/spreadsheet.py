"""Helpers: recalculate a workbook with LibreOffice and compare every formula cell."""

from __future__ import annotations

import math
import os
from pathlib import Path

import openpyxl
import pytest

from bem_sheet.sheets.libreoffice import recalculate, soffice_path


def need_libreoffice() -> None:
    """Skip without LibreOffice locally; under CI its absence is a failure."""
    if soffice_path() is None:
        if os.environ.get("CI"):
            pytest.fail("LibreOffice (soffice) is required under CI")
        pytest.skip("LibreOffice not installed")


def formula_cells(path: Path) -> dict[tuple[str, str], str]:
    wb = openpyxl.load_workbook(path)
    out = {}
    for ws in wb.worksheets:
        for row in ws.iter_rows():
            for c in row:
                if c.data_type == "f":
                    out[(ws.title, c.coordinate)] = str(c.value)
    return out


def values(path: Path) -> dict[tuple[str, str], object]:
    wb = openpyxl.load_workbook(path, data_only=True)
    return {(ws.title, c.coordinate): c.value for ws in wb.worksheets for row in ws.iter_rows()
            for c in row}


def close(a: object, b: object, rtol: float, atol: float) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=rtol, abs_tol=atol)
    return a == b


def compare_recalculated(path: Path, outdir: Path, rtol: float = 1e-9, atol: float = 1e-9,
                         expect: dict[tuple[str, str], float] | None = None) -> dict:
    """Recalculate ``path`` with LibreOffice; every formula's value must equal its cached value.

    Returns the recalculated values. ``expect`` adds cells whose recalculated value must
    equal a given number (the engine's).
    """
    formulas = formula_cells(path)
    assert formulas, "no formulas in the workbook"
    cached = values(path)
    out = recalculate([path], outdir)[0]
    recalc = values(out)
    bad = []
    for key, f in formulas.items():
        c, r = cached.get(key), recalc.get(key)
        if c is None:
            bad.append((key, f, "no cached value", r))
        elif not close(c, r, rtol, atol):
            bad.append((key, f, c, r))
    assert not bad, f"{len(bad)} of {len(formulas)} formula cells differ, e.g. {bad[:5]}"
    for key, v in (expect or {}).items():
        assert close(recalc[key], v, rtol, atol), (key, recalc[key], v)
    return recalc


def need_formulas():
    """The `formulas` package (Excel's function semantics in Python): a test extra."""
    try:
        import formulas  # noqa: F401
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("the formulas package is required under CI (pip install '.[test]')")
        pytest.skip("formulas not installed")


def recalculate_with_formulas(path: Path, circular: bool = False) -> dict[tuple[str, str], object]:
    """Every cell's value as the `formulas` package computes the workbook, by (SHEET, A1)
    with the sheet name upper-cased (as formulas names sheets)."""
    import formulas

    model = formulas.ExcelModel().loads(str(path))
    model = model.finish(circular=circular) if circular else model.finish()
    solution = model.calculate()
    out: dict[tuple[str, str], object] = {}
    for key, value in solution.items():
        if "]" not in key or "!" not in key:
            continue
        sheet, ref = key.rsplit("!", 1)
        sheet = sheet.strip("'").split("]", 1)[1]
        if not sheet or ":" in ref:
            continue
        v = getattr(value, "value", value)
        try:
            v = v[0, 0]
        except (TypeError, IndexError):
            pass
        if hasattr(v, "item"):
            v = v.item()
        out[(sheet.upper(), ref.replace("$", ""))] = v
    return out


def compare_with_formulas(path: Path, rtol: float = 1e-9, atol: float = 1e-9,
                          circular: bool = False) -> dict:
    """Recompute ``path`` with the `formulas` package (Excel's semantics); every formula's
    value must equal its cached value. Returns the computed values."""
    formulas_ = formula_cells(path)
    assert formulas_, "no formulas in the workbook"
    cached = values(path)
    got = recalculate_with_formulas(path, circular=circular)
    bad = []
    for (sheet, ref), f in formulas_.items():
        c = cached.get((sheet, ref))
        r = got.get((sheet.upper(), ref), "not computed")
        if isinstance(r, bool) or not isinstance(r, (int, float)):
            r = str(r) if not isinstance(r, bool) else r
        if c is None or not close(c, r, rtol, atol):
            bad.append(((sheet, ref), f[:60], c, r))
    assert not bad, f"{len(bad)} of {len(formulas_)} formula cells differ, e.g. {bad[:5]}"
    return got
