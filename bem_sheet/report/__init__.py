"""Comparison reports: model against model and against measured data, as HTML, PNG and CSV.

:mod:`.document` holds the parts of a report and its output; :mod:`.catalog` the reports
themselves (``REPORTS``) and :func:`compare_cases` for your own cases.
"""

from .catalog import REPORTS, build, compare_cases, compare_spanwise, write_reports
from .document import (
    FIG_DPI,
    FIG_SIZE_IN,
    Finding,
    Report,
    ReportFigure,
    ReportTable,
    new_figure,
    render_html,
    write_report,
)

__all__ = ["FIG_DPI", "FIG_SIZE_IN", "REPORTS", "Finding", "Report", "ReportFigure", "ReportTable",
           "build", "compare_cases", "compare_spanwise", "new_figure", "render_html", "write_report",
           "write_reports"]
