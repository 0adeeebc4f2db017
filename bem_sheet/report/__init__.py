"""Comparison reports: model against model and against measured data, as HTML, PNG and CSV.

Each report is a :class:`Report` of figures (matplotlib, each with its plotted data as a
DataFrame and a caption), tables and checked findings; :func:`write_report` writes a
self-contained HTML page (figures embedded), the figures as PNG and the plotted data as CSV.
The builders only present what the solver (:mod:`bem_sheet.api`) and the VAWT models
(:mod:`bem_sheet.vawt`) compute.

:mod:`.document` holds the parts of a report and its output; one module per report
(:mod:`.swift_example1`, :mod:`.nrel5mw`, ...) builds it; :mod:`.registry` names them
(``REPORTS``) and writes them; :mod:`.compare` holds :func:`compare_cases` and
:func:`compare_spanwise` for your own cases.
"""

from .compare import compare_cases, compare_spanwise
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
from .registry import REPORTS, build, write_reports

__all__ = ["FIG_DPI", "FIG_SIZE_IN", "REPORTS", "Finding", "Report", "ReportFigure", "ReportTable",
           "build", "compare_cases", "compare_spanwise", "new_figure", "render_html", "write_report",
           "write_reports"]
