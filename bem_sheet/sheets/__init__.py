"""Workbook sheets: the cell writer (formulas with cached values), charts, one module per sheet."""
