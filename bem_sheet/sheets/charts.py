"""Native spreadsheet charts (openpyxl scatter charts with visible axes)."""

from __future__ import annotations

from openpyxl.chart import Reference, ScatterChart, Series
from openpyxl.utils import get_column_letter


def _col(c: int) -> str:
    return get_column_letter(c)


def _scatter(ws, title: str, x_title: str, y_title: str, x_col: int, r1: int, r2: int,
             series: list[tuple[int, str]], anchor: str) -> None:
    chart = ScatterChart()
    chart.title = title
    chart.style = 13
    chart.x_axis.title = x_title
    chart.y_axis.title = y_title
    chart.x_axis.delete = False
    chart.y_axis.delete = False
    chart.height, chart.width = 8, 15
    xs = Reference(ws, min_col=x_col, min_row=r1, max_row=r2)
    for col, label in series:
        ys = Reference(ws, min_col=col, min_row=r1, max_row=r2)
        s = Series(ys, xs, title=label)
        s.marker.symbol = "none"
        s.smooth = False
        chart.series.append(s)
    ws.add_chart(chart, anchor)
