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
