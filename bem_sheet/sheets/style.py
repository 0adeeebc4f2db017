"""One style for every sheet: number formats per quantity, fonts and fills, column widths,
wrapped headers, charts in empty space, printing.

Every sheet writes its cells through :class:`bem_sheet.sheets.cells.SheetWriter` with a
number format from this module (``ANGLE``, ``INDUCTION``, ``COEFFICIENT``, :func:`load`,
...); :func:`finish`, run by ``save_workbook`` on every sheet, then

* gives booleans the TRUE/FALSE format (LibreOffice shows a boolean formula as 1 otherwise),
* fits each column's width to its content (numbers as they are shown; headers wrap at
  word breaks), wraps the long notes over the empty cells beside them and sets the row
  heights that show every wrapped line,
* moves every chart to the right of the sheet's last used column (never over a cell),
* sets up printing (:mod:`bem_sheet.sheets.printing`): A4, landscape or portrait, at the
  scale with the fewest pages but never under 8 pt printed, never fitted to a page; a table
  wider than a page continues on the next page, its header rows and key columns repeated as
  print titles; a block of rows that would be cut starts the next page.

The limits of the estimate (character widths of Calibri/Carlito, line heights) are the
constants below; tests/test_print.py checks the printed result.
"""

from __future__ import annotations

import functools
import math
import re
import weakref
from pathlib import Path
from typing import Any

from openpyxl.drawing.spreadsheet_drawing import AnchorMarker, OneCellAnchor
from openpyxl.styles import Alignment, Font, PatternFill
from openpyxl.utils import get_column_letter

from .charts import moved_charts, place_fixed
from .printing import column_breaks, plan, span

# --------------------------------------------------------------------------- fonts and fills

#: Every cell in Arial 10 (LibreOffice without Arial draws it in Liberation Sans or DejaVu
#: Sans, the widest of them; the widths below are estimated for DejaVu Sans)
FONT_NAME = "Arial"
BODY_SIZE = 10
BODY_FONT = Font(name=FONT_NAME, size=BODY_SIZE)
HEADER_FONT = Font(name=FONT_NAME, size=BODY_SIZE, bold=True)
TITLE_FONT = Font(name=FONT_NAME, size=13, bold=True)
NOTE_FONT = Font(name=FONT_NAME, size=BODY_SIZE, italic=True, color="555555")
INPUT_FILL = PatternFill("solid", fgColor="FFF2CC")  # inputs: pale yellow
BLANK_FILL = PatternFill("solid", fgColor="DDEBF7")  # a student's cells to fill: pale blue
WRAP = Alignment(wrap_text=True, vertical="top")
#: text cells of a table: a small indent, so that they never touch a number on their left
TEXT = Alignment(horizontal="left", vertical="top", indent=1)

# --------------------------------------------------------------------------- number formats

ANGLE = "0.00"  # degrees
INDUCTION = "0.0000"  # a, a'
COEFFICIENT = "0.0000"  # Cp, Ct, Cq, C_L, C_D, C_N, ...
RATIO = "0.0000"  # other dimensionless numbers: F, sigma', k, r/R, weights, probabilities
TSR = "0.000"  # tip speed ratios
LENGTH = "0.000"  # m
SPEED = "0.000"  # m/s
ROTOR_SPEED = "0.00"  # rpm
INTEGER = "0"  # counts, section numbers, row indices
REYNOLDS = "#,##0"  # Re (an integer display)
SCIENTIFIC = "0.00E+00"  # residuals and errors
BOOLEAN = '"TRUE";"TRUE";"FALSE"'  # LibreOffice keeps booleans as numbers: show the words
LOG = "0.0000"  # natural logarithms

#: at most this many significant digits are shown in any cell (integers excepted)
MAX_DIGITS = 7


def load(values: Any) -> str:
    """Forces (N), torques (N m), powers (W) and energies (MWh): a thousands separator and at
    most one decimal; a column with values of 10 million or more is shown in thousands (the
    cell keeps the SI value; the format appends " k"), so no more than 7 digits show."""
    big = _max_abs(values)
    if big < 1e6:
        return "#,##0.0"
    if big < 1e7:
        return "#,##0"
    return '#,##0.0," k"'


def significant(values: Any, digits: int = 6) -> str:
    """A fixed format showing about ``digits`` significant digits of the largest value."""
    big = _max_abs(values)
    whole = 1 if big < 1 else int(math.floor(math.log10(big))) + 1
    decimals = max(0, digits - whole)
    return "0" if decimals == 0 else "0." + "0" * decimals


def exact(value: Any) -> str:
    """An input's format: the fewest decimals (at most 6) that show the value as given, and
    never more than :data:`MAX_DIGITS` significant digits."""
    if isinstance(value, bool):
        return BOOLEAN
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        return "General"
    v = float(value)
    if 0 < abs(v) < 1e-3:
        return "0.000E+00"
    whole = 1 if abs(v) < 1 else int(math.floor(math.log10(abs(v)))) + 1
    top = max(0, min(6, MAX_DIGITS - whole)) if abs(v) >= 1 else 6
    for d in range(top + 1):
        if abs(round(v, d) - v) <= 1e-12 * max(1.0, abs(v)):
            break
    else:
        d = top
    if abs(v) < 1:  # 0.000123: the leading zeros do not count
        lead = 0 if v == 0 else -int(math.floor(math.log10(abs(v)))) - 1
        d = min(d, lead + MAX_DIGITS)
    sep = "#,##0" if abs(v) >= 1e4 else "0"
    return sep if d == 0 else sep + "." + "0" * d


def _max_abs(values: Any) -> float:
    try:
        vals = [abs(float(v)) for v in values]
    except TypeError:
        vals = [abs(float(values))]
    vals = [v for v in vals if math.isfinite(v)]
    return max(vals) if vals else 0.0


def formatted(value: Any, fmt: str | None) -> str:
    """The text a spreadsheet shows for ``value`` in number format ``fmt`` (the formats of
    this module; an estimate for others)."""
    if isinstance(value, bool):
        return "TRUE" if value else "FALSE"
    if not isinstance(value, (int, float)):
        return "" if value is None else str(value)
    fmt = fmt or "General"
    if fmt == "General":
        if float(value).is_integer():
            return str(int(value))
        return f"{value:.10g}"
    code = _format_code(fmt)
    if code is None:
        return f"{value:.10g}"
    if code == "bool":
        return "TRUE" if value else "FALSE"
    decimals, thousands, scientific, comma, suffix = code
    v = float(value) / 1000 ** thousands
    if scientific:
        return f"{v:.{decimals}E}" + suffix
    text = f"{v:,.{decimals}f}" if comma else f"{v:.{decimals}f}"
    return text + suffix


@functools.lru_cache(maxsize=256)
def _format_code(fmt: str) -> tuple[int, int, bool, bool, str] | str | None:
    """A number format's first section read once: "bool", None (not one this module
    writes) or (decimals, thousands scaling commas, scientific, separator, suffix)."""
    section = fmt.split(";")[0]
    if '"TRUE"' in section:
        return "bool"
    suffix = "".join(re.findall(r'"([^"]*)"', section))
    code = re.sub(r'"[^"]*"', "", section)
    m = re.match(r"^([#,0]*)(\.(0+))?(,*)(E\+0+)?$", code)
    if not m:
        return None
    return (len(m.group(3) or ""), len(m.group(4)), bool(m.group(5)), "," in m.group(1),
            suffix)


# --------------------------------------------------------------------------- machine paths

_ABS_PATH = re.compile(r"(?<![\w.)\]])(?:[A-Za-z]:)?[\\/](?:[^\\/\s,;()'\"<>]+[\\/])+"
                       r"[^\\/\s,;()'\"<>]+")


def public_path(path: str | Path) -> str:
    """How a file is named in a cell: a bundled resource by its place in the package
    (``templates/nrel5mw.toml``, ``airfoils/DU25_A17.dat``), any other file by its name."""
    from ..resources import airfoils_dir, templates_dir

    p = Path(path)
    for folder in (templates_dir, airfoils_dir):
        try:
            base = folder().resolve()
            return f"{base.name}/{p.resolve().relative_to(base).as_posix()}"
        except (ValueError, OSError, FileNotFoundError):
            continue
    return p.name


def public_text(text: str) -> str:
    """``text`` with every absolute path in it replaced by :func:`public_path` of it."""
    if "/" not in text and "\\" not in text:
        return text
    return _ABS_PATH.sub(lambda m: public_path(m.group(0)), text)


# --------------------------------------------------------------------------- layout estimate

#: width, in column-width units (one digit of the body font: 6.35 pt for DejaVu Sans 10 in
#: LibreOffice's PDF), of one character of text; digits are one unit each
CHAR_REGULAR = 0.9
CHAR_BOLD = 0.95
#: line height over font size
LINE = 1.17
#: printable width of an A4 landscape page at the margins below, in column-width units
#: (297 mm - 2 x 12.7 mm = 770 pt; one unit 6.35 pt in LibreOffice)
PAGE_WIDTH_UNITS = 120.0
DEFAULT_ROW_PT = 13.0  # written as the sheets' default row height
MAX_WIDTH = 50.0
MIN_WIDTH = 6.0


def char_width(font: Font | None) -> float:
    """Width of one character of ``font`` (default: the body font) in column-width units."""
    size = (font.sz if font is not None and font.sz else BODY_SIZE) / BODY_SIZE
    bold = font is not None and font.b
    return (CHAR_BOLD if bold else CHAR_REGULAR) * size


def wrapped_lines(text: str, width_units: float, font: Font | None) -> int:
    """Lines a wrapped cell of ``width_units`` needs for ``text`` (greedy word wrap; a word
    longer than a line is broken)."""
    per_line = max(1.0, (width_units - 1.0) / char_width(font))
    lines = 0
    for para in str(text).split("\n"):
        n, used = 1, 0.0
        for word in para.split():
            wl = float(len(word))
            if wl > per_line:
                if used:
                    n += 1
                n += math.ceil(wl / per_line) - 1
                used = wl - (math.ceil(wl / per_line) - 1) * per_line
                continue
            need = wl if used == 0 else used + 1 + wl
            if need <= per_line:
                used = need
            else:
                n += 1
                used = wl
        lines += n
    return lines


def row_height_for(lines: int, font: Font | None) -> float:
    """Height (pt) of a row showing ``lines`` lines of ``font`` (default: the body font)."""
    size = font.sz if font is not None and font.sz else BODY_SIZE
    return math.ceil(lines * size * LINE + 3)


# --------------------------------------------------------------------------- finishing a sheet


#: The workbooks opened from an instructor's template (sheets.template.load_template): they
#: keep their own default font. A weak set, so a workbook is not kept alive by being in it.
TEMPLATE_WORKBOOKS: weakref.WeakSet = weakref.WeakSet()


def mark_template_workbook(wb: Any) -> None:
    """Record that ``wb`` came from an instructor's template (:data:`TEMPLATE_WORKBOOKS`)."""
    TEMPLATE_WORKBOOKS.add(wb)


def is_template_workbook(wb: Any) -> bool:
    """Whether ``wb`` came from an instructor's template (:func:`mark_template_workbook`)."""
    return wb in TEMPLATE_WORKBOOKS


def body_font(wb: Any) -> None:
    """Make Arial 10 the workbook's default font (every cell without a font of its own)."""
    from openpyxl.utils.indexed_list import IndexedList

    if is_template_workbook(wb):
        return  # an instructor's template keeps its font; style.finish sets ours per cell
    if wb._fonts and wb._fonts[0] == BODY_FONT:
        return
    fonts = list(wb._fonts)
    fonts[0] = BODY_FONT
    wb._fonts = IndexedList(fonts)


class _Looks:
    """Each cell's font, alignment and number format read from the workbook's style tables
    by their ids (openpyxl's style proxies cost microseconds per access, and the layout pass
    reads thousands of cells), and each restyling memoised per (change, old alignment id):
    the tables end up with the same entries in the same order as when every cell is set
    through openpyxl, so the saved file is the same."""

    __slots__ = ("wb", "widths", "sizes", "formats", "changed")

    def __init__(self, wb: Any) -> None:
        self.wb = wb
        self.widths: dict[int, float] = {}
        self.sizes: dict[int, float] = {}
        self.formats: dict[int, str] = {}
        self.changed: dict[tuple[str, int], int] = {}

    @staticmethod
    def ids(c: Any) -> Any:
        """The cell's style array (created as openpyxl's style getters do)."""
        st = c._style
        if not st:
            from openpyxl.styles.cell_style import StyleArray

            st = c._style = StyleArray()
        return st

    def font(self, c: Any) -> Font:
        return self.wb._fonts[self.ids(c).fontId]

    def alignment(self, c: Any) -> Alignment:
        return self.wb._alignments[self.ids(c).alignmentId]

    def size(self, c: Any) -> float:
        i = self.ids(c).fontId
        sz = self.sizes.get(i)
        if sz is None:
            font = self.wb._fonts[i]
            sz = self.sizes[i] = font.sz if font.sz else BODY_SIZE
        return sz

    def number_format(self, c: Any) -> str:
        return self.format_of(self.ids(c).numFmtId)

    def format_of(self, i: int) -> str:
        """The number format of id ``i`` (as openpyxl's ``cell.number_format`` reads it)."""
        fmt = self.formats.get(i)
        if fmt is None:
            from openpyxl.styles.numbers import BUILTIN_FORMATS, BUILTIN_FORMATS_MAX_SIZE

            fmt = self.formats[i] = (BUILTIN_FORMATS.get(i, "General")
                                     if i < BUILTIN_FORMATS_MAX_SIZE
                                     else self.wb._number_formats[i - BUILTIN_FORMATS_MAX_SIZE])
        return fmt

    def width_of(self, i: int) -> float:
        """:func:`char_width` of the font of id ``i``."""
        cw = self.widths.get(i)
        if cw is None:
            cw = self.widths[i] = char_width(self.wb._fonts[i])
        return cw

    def restyle(self, c: Any, change: str, make: Any) -> None:
        """``c.alignment = make(old alignment)``, through openpyxl once per old alignment."""
        key = (change, self.ids(c).alignmentId)
        new = self.changed.get(key)
        if new is None:
            c.alignment = make(self.alignment(c))
            self.changed[key] = c._style.alignmentId
        else:
            c._style.alignmentId = new


def _used_cells(ws: Any) -> tuple[list, list[str]]:
    """The sheet's cells holding a value, row by row, and their references. Every row from
    1 to the last gets a cell in column A, as ``ws.iter_rows()`` would create (an empty row
    is written as ``<row r="k"/>``, the sheet's dimension starts at A1): the file is the one
    a pass over ``iter_rows()`` gives, without creating every empty cell of the rectangle."""
    store = ws._cells
    if store:
        for r in range(1, max(store)[0] + 1):
            if (r, 1) not in store:
                ws.cell(row=r, column=1)
    cells = [c for _, c in sorted(store.items()) if c._value is not None]
    for c in cells:
        if not c._style:  # as openpyxl's style getters do: the layout pass reads them all
            from openpyxl.styles.cell_style import StyleArray

            c._style = StyleArray()
    refs = [f"{get_column_letter(c.column)}{c.row}" for c in cells]
    return cells, refs


def finish(w: Any) -> None:
    """Apply the common style to the sheet of writer ``w`` (see the module docstring).
    Idempotent: a workbook saved twice gets the same layout."""
    ws = w.ws
    looks = _Looks(ws.parent)
    aligns = ws.parent._alignments
    cells, refs = _used_cells(ws)
    filled = {(c.row, c.column) for c in cells}
    caps = getattr(w, "max_widths", {})
    autowrapped = getattr(w, "autowrapped", ())
    # text with nothing to its right may run on over the empty cells (a heading)
    spans: set[str] = set(getattr(w, "spans", set())) | {
        ref for c, ref in zip(cells, refs, strict=True)
        if c.data_type == "s" and not aligns[c._style.alignmentId].wrap_text
        and (c.row, c.column + 1) not in filled and (c.row, c.column - 1) not in filled
        and c.column not in caps and ref not in autowrapped}
    if is_template_workbook(ws.parent):
        for c in cells:
            if c.font == ws.parent._fonts[0]:
                c.font = BODY_FONT
    cached = w.cached
    for c, ref in zip(cells, refs, strict=True):
        kind = c.data_type
        if isinstance(c._value, bool) or (kind == "f" and isinstance(cached.get(ref), bool)):
            c.number_format = BOOLEAN
        elif kind == "s":
            if ref not in spans and not aligns[c._style.alignmentId].wrap_text:
                looks.restyle(c, "text", lambda a: TEXT)
        elif aligns[c._style.alignmentId].vertical != "top":
            # a number beside a wrapped label stands on the label's first line
            looks.restyle(c, "top", lambda a: Alignment(horizontal=a.horizontal,
                                                         vertical="top"))
    widths = _fit_widths(w, cells, refs, spans, looks)
    for col, width in widths.items():
        ws.column_dimensions[get_column_letter(col)].width = width
    wrapped = set()
    for c, ref in zip(cells, refs, strict=True):
        if (c.data_type == "s" and ref not in spans and not aligns[c._style.alignmentId].wrap_text
                and len(str(c._value)) * looks.width_of(c._style.fontId) + 2.5
                > _width(widths, c.column)):
            looks.restyle(c, "wrap", lambda a: Alignment(wrap_text=True, vertical="top",
                                                          indent=1))
            wrapped.add(ref)
    if wrapped:
        w.autowrapped = set(getattr(w, "autowrapped", set())) | wrapped
    w.page_cols = _column_pages(w, widths, cells)
    if not w.page_cols:
        w.title_cols = None  # one page wide: no key columns to repeat (nor to fit notes in)
    _wrap_spans(w, cells, refs, spans, widths)
    _row_heights(w, cells, refs, widths, looks)
    # a row of the body font without a height of its own (LibreOffice's 0.45 cm; openpyxl
    # would write 15 pt)
    w.ws.sheet_format.defaultRowHeight = DEFAULT_ROW_PT
    layout = _print_layout(w, widths, cells, looks)
    _page_setup(w, layout)
    _paginate(w, widths, cells, layout)


def _shown(w: Any, c: Any, ref: str, fmt: str | None) -> str:
    if c.data_type == "f":
        return formatted(w.cached.get(ref), fmt)
    if c.data_type == "s":
        return str(c._value)
    return formatted(c._value, fmt)


def _fit_widths(w: Any, cells: list, refs: list[str], spans: set[str],
                looks: _Looks) -> dict[int, float]:
    caps: dict[int, float] = getattr(w, "max_widths", {})
    need: dict[int, float] = {}
    merged = {str(r).split(":")[0] for r in w.ws.merged_cells.ranges}
    autowrapped = getattr(w, "autowrapped", ())
    aligns, cached = looks.wb._alignments, w.cached
    header_lines = getattr(w, "header_lines", 7)
    formats, font_widths = looks.formats, looks.widths
    for c, ref in zip(cells, refs, strict=True):
        if ref in spans or ref in merged:
            continue
        st, kind = c._style, c.data_type
        if kind == "s":
            text = str(c._value)
        else:  # as _shown
            fmt = formats.get(st.numFmtId) or looks.format_of(st.numFmtId)
            text = formatted(cached.get(ref) if kind == "f" else c._value, fmt)
        cw = font_widths.get(st.fontId) or looks.width_of(st.fontId)
        if aligns[st.alignmentId].wrap_text and ref not in autowrapped:
            longest = max((len(t) for t in text.split()), default=0)
            # at most about 3 lines, or 7 (the writer's header_lines) for a long header (a
            # formula), at most 24 wide
            target = max(longest * cw + 2.5, min(len(text) * cw / 3 + 2.5, 15.0),
                         min(len(text) * cw / header_lines + 2.5, 24.0))
        elif kind == "s":
            target = len(text) * cw + 2.5
        else:
            target = len(text) * max(cw, 1.0) + 1.5
        need[c.column] = max(need.get(c.column, MIN_WIDTH), target)
    for col, cap in caps.items():
        if col in need:
            need[col] = min(need[col], cap)
    return {col: round(min(v, MAX_WIDTH if col not in caps else caps[col]), 1)
            for col, v in need.items()}


def _width(widths: dict[int, float], col: int) -> float:
    return widths.get(col, 8.43)


def _wrap_spans(w: Any, cells: list, refs: list[str], spans: set[str],
                widths: dict[int, float]) -> None:
    """A note or title longer than its cell is merged over the empty cells to its right (up
    to a page width) and wrapped."""
    ws = w.ws
    filled = {(c.row, c.column) for c in cells}
    merged = {str(r) for r in ws.merged_cells.ranges}
    limit_col = max((c.column for c in cells), default=1)
    breaks = set(getattr(w, "page_cols", []))  # last column of each printed page
    keys = span(getattr(w, "title_cols", None))
    key_width = sum(_width(widths, k) for k in range(keys[0], keys[1] + 1)) if keys else 0.0
    for c, ref in zip(cells, refs, strict=True):
        if ref not in spans:
            continue
        if keys and c.column <= keys[1]:
            # on the pages after the first only the key columns show: a note in them stays
            # inside them
            room = key_width
        elif keys:
            room = PAGE_WIDTH_UNITS - 6 - key_width  # right of them: page 1's width
        else:
            room = PAGE_WIDTH_UNITS - 6
        text = str(c.value)
        need = len(text) * char_width(c.font) + 1
        total, last = _width(widths, c.column), c.column
        while total < min(need, room) and last + 1 <= max(limit_col, c.column + 12):
            nxt = last + 1
            if (c.row, nxt) in filled or total + _width(widths, nxt) > room or last in breaks:
                break
            total += _width(widths, nxt)
            last = nxt
        if need <= total and last == c.column:
            continue  # fits its own cell
        if last > c.column:
            rng = f"{ref}:{get_column_letter(last)}{c.row}"
            if rng not in merged:
                ws.merge_cells(rng)
        c.alignment = Alignment(wrap_text=True, vertical="top")
        w.span_widths = getattr(w, "span_widths", {})
        w.span_widths[ref] = total


def _row_heights(w: Any, cells: list, refs: list[str], widths: dict[int, float],
                 looks: _Looks) -> None:
    span_widths = getattr(w, "span_widths", {})
    rows: dict[int, float] = {}
    aligns = looks.wb._alignments
    for c, ref in zip(cells, refs, strict=True):
        if not aligns[c._style.alignmentId].wrap_text:
            size = looks.size(c)
            if size > BODY_SIZE:
                rows[c.row] = max(rows.get(c.row, 0.0), row_height_for(1, looks.font(c)))
            continue
        width = span_widths.get(ref, _width(widths, c.column))
        font = looks.font(c)
        h = row_height_for(wrapped_lines(_shown(w, c, ref, looks.number_format(c)), width, font),
                           font)
        rows[c.row] = max(rows.get(c.row, 0.0), h)
    for r, h in rows.items():
        w.ws.row_dimensions[r].height = max(h, DEFAULT_ROW_PT)


CHART_WIDTH_CM = 12.5
CHART_HEIGHT_CM = 7.5
CHART_GAP_PT = 14.0
CHART_CLEAR_EMU = 4 * 12700  # 4 pt between a chart and the edge of its page




def _column_pages(w: Any, widths: dict[int, float], cells: list) -> list[int]:
    """The last column of each printed page but the last at 100 % landscape (where the
    notes stop): :func:`bem_sheet.sheets.printing.column_breaks`."""
    last_col = max((c.column for c in cells), default=1)
    return column_breaks(lambda k: _width(widths, k), last_col,
                         span(getattr(w, "title_cols", None)), PAGE_WIDTH_UNITS * 0.97)


def _print_layout(w: Any, widths: dict[int, float], cells: list, looks: _Looks) -> Any:
    """The orientation, scale, breaks and print titles with the fewest printed pages
    (:func:`bem_sheet.sheets.printing.plan`)."""
    ws = w.ws
    shown = {(c.row, c.column) for c in cells}
    shown |= {key for key, c in ws._cells.items()  # a shaded cell left for a student to fill
              if c._style is not None and (c._style.fillId or c._style.borderId)}
    rows = sorted({r for r, _ in shown})
    blocks: list[tuple[int, int]] = []
    for r in rows:
        if blocks and r == blocks[-1][1] + 1:
            blocks[-1] = (blocks[-1][0], r)
        else:
            blocks.append((r, r))
    title = span(getattr(w, "title_rows", None))
    last_row = max((r for r, _ in shown), default=1)
    table = (title[0], getattr(w, "table_end", None) or last_row) if title else None
    default_h = ws.sheet_format.defaultRowHeight or 15.0

    def height(r: int) -> float:
        d = ws.row_dimensions.get(r)
        return d.height if d is not None and d.height else default_h

    charts = len(moved_charts(w))
    slot = math.ceil(CHART_WIDTH_CM / 2.54 * 72 / 6.35 / 8.43)
    chart_units = (min(charts, 2) * slot) * 8.43
    smallest = min((looks.size(c) for c in cells), default=BODY_SIZE)
    def width(k: int) -> float:  # as written: fitted (widths) or set by the sheet's writer
        d = ws.column_dimensions.get(get_column_letter(k))
        return d.width if d is not None and d.width else _width(widths, k)

    return plan(sorted(shown), width, height,
                getattr(w, "title_rows", None), getattr(w, "title_cols", None), charts,
                smallest, blocks, table, chart_units)


def _paginate(w: Any, widths: dict[int, float], cells: list, layout: Any) -> None:
    """The layout's column and row page breaks, and the charts: below the last row when the
    layout puts them there (:func:`_charts_below`), else right of the last used column,
    starting a page of their own, two across and two down per page (by their offset from
    row 1, so none reaches a page break), further charts on the pages to the right.
    LibreOffice breaks the other rows itself (it fits the row heights to the text)."""
    from openpyxl.drawing.xdr import XDRPositiveSize2D
    from openpyxl.utils.units import cm_to_EMU
    from openpyxl.worksheet.pagebreak import Break, ColBreak, RowBreak

    ws = w.ws
    last_col = max((c.column for c in cells), default=1)
    col_breaks = list(layout.col_breaks)
    charts = moved_charts(w)
    if charts and layout.charts_below:
        _charts_below(w, charts, max((c.row for c in cells), default=1))
    elif charts:
        chart_col = last_col + 2
        slot = math.ceil(CHART_WIDTH_CM / 2.54 * 72 / 6.35 / 8.43)  # columns of 8.43 per chart
        pages = math.ceil(len(charts) / 4)
        for k in range(chart_col, chart_col + pages * (2 * slot + 1) + 1):
            ws.column_dimensions[get_column_letter(k)].width = 8.43
        step = cm_to_EMU(CHART_HEIGHT_CM) + int(CHART_GAP_PT * 12700)
        for k, chart in enumerate(charts):
            page, pos = divmod(k, 4)
            down, across = divmod(pos, 2)
            first = chart_col + page * (2 * slot + 1)
            if across == 0 and down == 0:
                col_breaks.append(first - 1)
            anchor = OneCellAnchor()
            # clear of the page's left edge: LibreOffice prints the page to the left of a
            # chart that touches its edge, even with nothing else on it (measured)
            anchor._from = AnchorMarker(col=first - 1 + across * slot, colOff=CHART_CLEAR_EMU,
                                        row=0, rowOff=down * step + CHART_CLEAR_EMU)
            chart.width, chart.height = CHART_WIDTH_CM, CHART_HEIGHT_CM
            anchor.ext = XDRPositiveSize2D(cm_to_EMU(chart.width), cm_to_EMU(chart.height))
            chart.anchor = anchor
    place_fixed(w)
    ws.col_breaks = ColBreak()
    for k in sorted(set(col_breaks)):
        ws.col_breaks.append(Break(id=k))
    ws.row_breaks = RowBreak()
    for k in layout.row_breaks:
        ws.row_breaks.append(Break(id=k))




def _charts_below(w: Any, charts: list, last_row: int) -> None:
    """The charts one empty row below the last row, two across, on the last page down."""
    from openpyxl.drawing.xdr import XDRPositiveSize2D
    from openpyxl.utils.units import cm_to_EMU

    ws = w.ws
    # the second chart's column: the first whose left edge clears the first chart
    clear = (CHART_WIDTH_CM / 2.54 * 72 + CHART_GAP_PT) / 6.35
    left, col = 0.0, 1
    while left < clear:
        d = ws.column_dimensions.get(get_column_letter(col))
        left += d.width if d is not None and d.width else 8.43
        col += 1
    step = cm_to_EMU(CHART_HEIGHT_CM) + int(CHART_GAP_PT * 12700)
    for k, chart in enumerate(charts):
        down, across = divmod(k, 2)
        anchor = OneCellAnchor()
        anchor._from = AnchorMarker(col=0 if across == 0 else col - 1, row=last_row + 1,
                                    rowOff=down * step)
        chart.width, chart.height = CHART_WIDTH_CM, CHART_HEIGHT_CM
        anchor.ext = XDRPositiveSize2D(cm_to_EMU(chart.width), cm_to_EMU(chart.height))
        chart.anchor = anchor


def _page_setup(w: Any, layout: Any) -> None:
    """A4 in the layout's orientation and scale (never below 8 pt printed, never fitted to
    a page). Print titles: the writer's ``title_rows`` (the table header) where its table
    continues on a page below, and ``title_cols`` (the key columns)."""
    ws = w.ws
    ws.page_setup.orientation = layout.orientation
    ws.page_setup.paperSize = ws.PAPERSIZE_A4
    ws.page_setup.scale = layout.scale
    ws.page_setup.fitToWidth = None
    ws.page_setup.fitToHeight = None
    ws.sheet_properties.pageSetUpPr.fitToPage = False
    ws.page_setup.pageOrder = "overThenDown"
    ws.print_options.horizontalCentered = False
    ws.page_margins.left = ws.page_margins.right = 0.5
    ws.page_margins.top = ws.page_margins.bottom = 0.6
    if layout.title_rows:
        ws.print_title_rows = layout.title_rows
    else:
        ws._print_rows = None  # (openpyxl's setter ignores None)
    if getattr(w, "title_cols", None):
        ws.print_title_cols = w.title_cols
