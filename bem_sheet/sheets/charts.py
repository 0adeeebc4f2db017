"""Native spreadsheet charts (openpyxl scatter charts with visible axes), and the column
letters the sheet writers put in their formulas."""

from __future__ import annotations

from typing import Any

from openpyxl.chart import Reference, ScatterChart, Series
from openpyxl.chart.data_source import NumFmt
from openpyxl.utils import get_column_letter


def column_letter(column: int) -> str:
    """The spreadsheet letters of the 1-based ``column`` (1 -> ``"A"``, 28 -> ``"AB"``)."""
    return get_column_letter(column)


def add_scatter_chart(ws: Any, title: str, x_title: str, y_title: str, x_col: int, r1: int,
                      r2: int, series: list[tuple[int, str]], anchor: str, *,
                      x_fmt: str = "General", y_fmt: str = "General") -> None:
    """Add to worksheet ``ws`` a scatter chart of the columns ``series`` (1-based column, legend
    label) against column ``x_col``, over the rows ``r1`` to ``r2``.

    Its axes' labels are in the number formats ``x_fmt``, ``y_fmt`` and sit at the low end of
    the other axis (never on the curves); style.finish moves the chart right of the sheet's
    cells, whatever ``anchor`` (a cell such as ``"H4"``) says.
    """
    chart = ScatterChart()
    chart.title = title
    chart.style = 13
    chart.x_axis.title = x_title
    chart.y_axis.title = y_title
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    chart.height, chart.width = 8, 15
    for axis, fmt in ((chart.x_axis, x_fmt), (chart.y_axis, y_fmt)):
        axis.numFmt = NumFmt(formatCode=fmt, sourceLinked=False)
        axis.tickLblPos = "low"
        axis.crosses = "min"
        axis.majorGridlines = None if axis is chart.x_axis else axis.majorGridlines
    xs = Reference(ws, min_col=x_col, min_row=r1, max_row=r2)
    for col, label in series:
        ys = Reference(ws, min_col=col, min_row=r1, max_row=r2)
        s = Series(ys, xs, title=label)
        s.marker.symbol = "none"
        s.smooth = False
        chart.series.append(s)
    ws.add_chart(chart, anchor)
