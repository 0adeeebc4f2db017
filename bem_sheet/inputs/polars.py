"""Polar file readers: AeroDyn v13 ``.dat``, OpenFAST AirfoilInfo v1, CACTUS multi-Reynolds
files (Sheldahl & Klimas tables) and plain CSV (``alpha_deg,cl,cd[,cm]``), read into the
:class:`~bem_sheet.model.airfoil.Polar` of :mod:`bem_sheet.model.airfoil` and the
:class:`~bem_sheet.model.reynolds_polars.ReynoldsPolars` tables of
:mod:`bem_sheet.model.reynolds_polars`.
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model.airfoil import NOMINAL_NAME, Airfoil, NominalAirfoil, Polar, PolarWarning
from ..model.reynolds_polars import ReynoldsPolars
from ..resources import airfoils_dir
from .fileio import read_bytes
from .validate import validate_polar

# --------------------------------------------------------------------------- loading


def bundled_airfoils() -> list[str]:
    """Names of the airfoil tables shipped with bem_sheet (plus ``nominal``)."""
    names = sorted(p.stem for p in airfoils_dir().iterdir()
                   if p.suffix.lower() in (".dat", ".csv"))
    return [NOMINAL_NAME, *names]


def resolve_airfoil_path(spec: str, base_dir: Path | None = None) -> Path:
    """Find the file for an airfoil spec: a path (relative to ``base_dir``) or a bundled name."""
    candidates = []
    p = Path(spec)
    if p.is_absolute():
        candidates.append(p)
    else:
        if base_dir is not None:
            candidates.append(base_dir / p)
        bundled = airfoils_dir()
        candidates += [bundled / p, bundled / f"{spec}.dat", bundled / f"{spec}.csv"]
    for c in candidates:
        if c.is_file():
            return c
    raise InputError(
        f"no such airfoil file or bundled airfoil; bundled airfoils are: "
        f"{', '.join(bundled_airfoils())}", key="airfoil", value=spec)


def load_airfoil(spec: str, *, base_dir: Path | None = None,
                 reynolds: float | None = None) -> Airfoil:
    """Load an airfoil by name or by file.

    Parameters
    ----------
    spec : str
        ``nominal`` (Swift's analytic airfoil, docs/theory.md section 2), a bundled table's
        name (``airfoils/README.md``) or a polar file's path.
    base_dir : Path, optional
        The folder a relative path is read from (default: the working folder).
    reynolds : float, optional
        The Reynolds number (-) whose block of a multi-Reynolds CACTUS file is taken
        (nearest in log Re).

    Returns
    -------
    NominalAirfoil or Polar
        C_L and C_D against the angle of attack (deg).

    Raises
    ------
    InputError
        An unknown name, an unreadable file or a table out of range.
    """
    if spec == NOMINAL_NAME:
        return NominalAirfoil()
    return load_polar(resolve_airfoil_path(spec, base_dir), reynolds=reynolds)


def load_polar(path: str | Path, *, reynolds: float | None = None) -> Polar:
    """Load a tabulated polar, detecting its format.

    Parameters
    ----------
    path : str or Path
        An AeroDyn v13 or v15 (AirfoilInfo) table, a CACTUS file or a CSV of
        ``alpha_deg, cl, cd``.
    reynolds : float, optional
        The Reynolds number (-) whose block of a multi-Reynolds file is taken.

    Returns
    -------
    Polar
        The table: alpha (deg), C_L, C_D (-), linear between rows (docs/theory.md section 2).

    Raises
    ------
    InputError
        A malformed file, naming its line, or values out of range.
    """
    path = Path(path)
    # numbers are ASCII; a comment in another encoding must not stop the load
    text = read_bytes(path, "the airfoil file").decode("utf-8-sig", errors="replace")
    lines = text.splitlines()
    if path.suffix.lower() == ".csv":
        return _parse_csv(path, lines)
    if any(line.strip().lower().startswith("reynolds number:") for line in lines):
        return _parse_cactus(path, lines, reynolds)
    if any(_label(line) == "numtabs" for line in lines[:60]):
        return _parse_airfoilinfo(path, lines, reynolds)
    return _parse_aerodyn(path, lines)


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _field(value: str, kind: type, low: float, path: Path, lineno: int, why: str, *,
           open_low: bool = False) -> float:
    """A numeric field of an OpenFAST line, at least (or, ``open_low``, above) ``low``."""
    try:
        x = kind(value)
    except ValueError:
        x = None
    if x is None or not math.isfinite(x) or x < low or (open_low and x == low):
        raise InputError(why, source=path, key=f"line {lineno}", value=value)
    return float(x)


def _label(line: str) -> str | None:
    """The label of an OpenFAST input line ``value label [- or ! comment]`` (lower case)."""
    s = line.strip()
    if not s or s.startswith("!"):
        return None
    parts = s.split()
    return parts[1].lower() if len(parts) >= 2 else None


def _parse_airfoilinfo(path: Path, lines: list[str], reynolds: float | None) -> Polar:
    """OpenFAST AirfoilInfo v1 (AeroDyn 15): ``value label`` lines, ``!`` comments,
    ``NumTabs`` tables, each with ``Re`` (millions), ``Ctrl`` or ``UserProp``, ``InclUAdata``
    and the unsteady-aero block (skipped), then ``NumAlf`` rows ``alpha cl cd [cm ...]``;
    the ``NumCoords`` ``@"file"`` reference is not read. Several tables: the one nearest in
    log Re to ``reynolds`` (which must then be given)."""
    tables: list[tuple[float, int, list[tuple[int, list[float]]]]] = []
    n_tabs = None
    re_value: float | None = None
    i = 0
    while i < len(lines):
        lab = _label(lines[i])
        lineno = i + 1
        value = lines[i].split()[0] if lab else ""
        if lab == "numtabs":
            n_tabs = int(_field(value, int, 1, path, lineno, "NumTabs must be a whole number >= 1"))
        elif lab == "re":
            re_value = 1e6 * _field(value, float, 0.0, path, lineno,
                                    "Re (in millions) must be a finite number > 0", open_low=True)
        elif lab == "numalf":
            n_alf = int(_field(value, int, 2, path, lineno, "NumAlf must be a whole number >= 2"))
            rows: list[tuple[int, list[float]]] = []
            j = i + 1
            while len(rows) < n_alf and j < len(lines):
                s = lines[j].strip()
                if s and not s.startswith("!"):
                    fields = s.split()
                    if len(fields) < 3 or not all(_is_float(f) for f in fields[:3]):
                        break  # a labelled line: the table ended early
                    rows.append((j + 1, _floats(path, j + 1, fields[:4] if len(fields) >= 4
                                               else fields, (3, 4))))
                j += 1
            if len(rows) != n_alf:
                raise InputError(f"NumAlf says {n_alf} rows, found {len(rows)}", source=path,
                                 key=f"line {lineno}", show_value=False)
            if re_value is None:
                raise InputError("a table without its Re line", source=path,
                                 key=f"line {lineno}", show_value=False)
            tables.append((re_value, lineno, rows))
            re_value = None
            i = j
            continue
        i += 1
    if n_tabs is None or not tables:
        raise InputError("no NumTabs / NumAlf table found (an AirfoilInfo v1 file?)",
                         source=path, show_value=False)
    if len(tables) != n_tabs:
        raise InputError(f"NumTabs says {n_tabs} tables, found {len(tables)}", source=path,
                         show_value=False)
    if len(tables) == 1:
        re_value, lineno, rows = tables[0]
    elif reynolds is None:
        raise InputError(f"this file holds {len(tables)} tables; choose one with reynolds = ... "
                         f"(available: {', '.join(f'{t[0]:.3g}' for t in tables)})",
                         source=path, show_value=False)
    else:
        re_value, lineno, rows = min(tables, key=lambda t: abs(math.log(t[0] / reynolds)))
    source = f"{path}, AirfoilInfo table at line {lineno} (Re {re_value:.3g})"
    return _finish(path, path.stem, rows, re_value, source)


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _floats(path: Path, lineno: int, fields: list[str], ncols: tuple[int, ...]) -> list[float]:
    if len(fields) not in ncols:
        raise InputError(
            f"expected {' or '.join(map(str, ncols))} numbers (alpha, CL, CD[, CM]), "
            f"found {len(fields)}", source=path, key=f"line {lineno}", value=" ".join(fields))
    values = []
    for f in fields:
        try:
            v = float(f)
        except ValueError:
            raise InputError("not a number", source=path, key=f"line {lineno}", value=f) from None
        if not math.isfinite(v):
            raise InputError("NaN or infinite value in airfoil table", source=path,
                             key=f"line {lineno}", value=f)
        values.append(v)
    return values


def _finish(path: Path, name: str, rows: list[tuple[int, list[float]]], reynolds: float | None,
            source: str) -> Polar:
    """Validate parsed rows: drop exact duplicates, reject conflicts and disorder."""
    if len(rows) < 2:
        raise InputError(f"an airfoil table needs at least two rows, found {len(rows)}",
                         source=source or path, show_value=False)
    kept: list[tuple[int, list[float]]] = [rows[0]]
    notes: list[str] = []
    for lineno, vals in rows[1:]:
        prev_line, prev = kept[-1]
        if vals[0] == prev[0]:
            if vals[1:3] == prev[1:3] and (len(vals) < 4 or len(prev) < 4 or vals[3] == prev[3]):
                msg = (f"{path}: line {lineno}: alpha {vals[0]:g} deg repeats line {prev_line} "
                       f"exactly; the duplicate row was dropped")
                warnings.warn(msg, PolarWarning, stacklevel=3)
                notes.append(msg)
                continue
            raise InputError(
                f"alpha {vals[0]:g} deg appears twice with different coefficients "
                f"(line {prev_line}: {prev[1:]}, line {lineno}: {vals[1:]})",
                source=path, key=f"line {lineno}", show_value=False)
        if vals[0] < prev[0]:
            raise InputError(
                f"angles of attack must increase; {vals[0]:g} deg follows {prev[0]:g} deg "
                f"(line {prev_line})", source=path, key=f"line {lineno}", show_value=False)
        kept.append((lineno, vals))
    if len(kept) < 2:
        raise InputError("an airfoil table needs at least two distinct angles",
                         source=path, show_value=False)
    arr = [v for _, v in kept]
    alpha = np.array([v[0] for v in arr])
    cl = np.array([v[1] for v in arr])
    cd = np.array([v[2] for v in arr])
    cm = np.array([v[3] for v in arr]) if all(len(v) >= 4 for v in arr) else None
    if alpha[0] < -180.0 - 1e-9 or alpha[-1] > 180.0 + 1e-9:
        raise InputError(f"angles of attack must lie in [-180, 180] deg, the table spans "
                         f"{alpha[0]:g}..{alpha[-1]:g}", source=path, show_value=False)
    columns = {"alpha": "alpha", "cl": "CL", "cd": "CD"}
    validate_polar(alpha, cl, cd, lambda col, k: (str(path), f"line {kept[k][0]}: {columns[col]}"),
                   reynolds=reynolds, reynolds_where=(str(path), "Re"))
    return Polar(name, alpha, cl, cd, cm, reynolds, source, tuple(notes))


def _parse_aerodyn(path: Path, lines: list[str]) -> Polar:
    """AeroDyn v13: 13 header lines (line 4 the number of tables, line 5 Re in millions)."""
    if len(lines) < 15:
        raise InputError("too short for an AeroDyn v13 airfoil file (13 header lines, then "
                         "rows of alpha CL CD [CM])", source=path, show_value=False)
    try:
        ntables = int(float(lines[3].split()[0]))
        reynolds = float(lines[4].split()[0]) * 1e6
    except (ValueError, IndexError):
        raise InputError("line 4 must give the number of tables and line 5 the Reynolds "
                         "number in millions (AeroDyn v13 header)", source=path,
                         show_value=False) from None
    if ntables != 1:
        raise InputError(f"only single-table AeroDyn files are supported, this one has {ntables}",
                         source=path, key="line 4", show_value=False)
    rows = []
    for i, line in enumerate(lines[13:], start=14):
        fields = line.split()
        if not fields:
            continue
        if fields[0].upper().startswith("EOT"):
            break
        rows.append((i, _floats(path, i, fields, (3, 4))))
    return _finish(path, path.stem, rows, reynolds, str(path))


def _parse_cactus(path: Path, lines: list[str], reynolds: float | None) -> Polar:
    """CACTUS: blocks headed ``Reynolds Number: ...`` then ``AOA CL CD Cm25`` rows."""
    blocks: list[tuple[float, int, list[tuple[int, list[float]]]]] = []
    current: list[tuple[int, list[float]]] | None = None
    for i, line in enumerate(lines, start=1):
        s = line.strip()
        if s.lower().startswith("reynolds number:"):
            try:
                re_value = float(s.split(":", 1)[1])
                if not (math.isfinite(re_value) and re_value > 0):
                    raise ValueError
            except ValueError:
                raise InputError("bad Reynolds number: must be a finite number > 0", source=path,
                                 key=f"line {i}", value=s) from None
            current = []
            blocks.append((re_value, i, current))
            continue
        fields = s.split()
        if current is None or not fields or not _NUMBER.match(fields[0]):
            continue
        current.append((i, _floats(path, i, fields, (3, 4))))
    if not blocks:
        raise InputError("no 'Reynolds Number:' blocks found", source=path, show_value=False)
    available = [b[0] for b in blocks]
    if reynolds is None:
        if len(blocks) > 1:
            raise InputError(
                f"this file holds {len(blocks)} Reynolds-number blocks; choose one with "
                f"reynolds = ... (available: {', '.join(f'{r:.3g}' for r in available)})",
                source=path, show_value=False)
        chosen = blocks[0]
    else:
        if not (reynolds > 0 and math.isfinite(reynolds)):
            raise InputError("Reynolds number must be a finite number > 0", key="reynolds",
                             value=reynolds)
        chosen = min(blocks, key=lambda b: abs(math.log(b[0] / reynolds)))
    re_value, line_no, rows = chosen
    source = f"{path}, block 'Reynolds Number: {re_value:g}' at line {line_no}"
    if reynolds is not None:
        source += f" (nearest to the requested {reynolds:g})"
    return _finish(path, f"{path.stem}_Re{re_value:.3g}", rows, re_value, source)


def _parse_csv(path: Path, lines: list[str]) -> Polar:
    """CSV with a header ``alpha_deg,cl,cd[,cm]``; ``#`` lines are comments."""
    body = [(i, line) for i, line in enumerate(lines, start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not body:
        raise InputError("empty CSV airfoil file", source=path, show_value=False)
    header_line, header = body[0]
    cols = [c.strip().lower() for c in next(csv.reader([header]))]
    if cols[:3] != ["alpha_deg", "cl", "cd"] or len(cols) > 4 or (len(cols) == 4 and cols[3] != "cm"):
        raise InputError("the header must be alpha_deg,cl,cd[,cm]", source=path,
                         key=f"line {header_line}", value=header)
    rows = []
    for i, line in body[1:]:
        fields = [f.strip() for f in next(csv.reader([line]))]
        rows.append((i, _floats(path, i, fields, (len(cols),))))
    return _finish(path, path.stem, rows, None, str(path))


def _first_peak(alpha: np.ndarray, cl: np.ndarray) -> float:
    """The angle of the first local maximum of C_L (static stall), else of the maximum."""
    falls = np.flatnonzero(np.diff(cl) < 0)
    return float(alpha[falls[0]] if falls.size else alpha[np.argmax(cl)])


def load_reynolds_polars(path: str | Path) -> ReynoldsPolars:
    """Every block of a (CACTUS) multi-Reynolds file, or the one table of another format."""
    path = Path(path)
    text = read_bytes(path, "the airfoil file").decode("utf-8-sig", errors="replace")
    lines = text.splitlines()
    blocks = [float(s.split(":", 1)[1]) for s in (line.strip() for line in lines)
              if s.lower().startswith("reynolds number:") and _is_float(s.split(":", 1)[1])]
    polars = [load_polar(path, reynolds=r) for r in blocks] if blocks else [load_polar(path)]
    if not blocks:
        if polars[0].reynolds is None:
            raise InputError("the table gives no Reynolds number; the streamtube model needs "
                             "one (a CACTUS file with 'Reynolds Number:' blocks)", source=path,
                             show_value=False)
        blocks = [polars[0].reynolds]
    order = np.argsort(blocks)
    polars = [polars[k] for k in order]
    reynolds = np.array([blocks[k] for k in order])
    if np.any(np.diff(reynolds) <= 0):
        raise InputError("two blocks have the same Reynolds number", source=path,
                         show_value=False)
    alpha = np.unique(np.concatenate([p.alpha_deg for p in polars]))
    cl = np.array([np.interp(alpha, p.alpha_deg, p.cl) for p in polars])
    cd = np.array([np.interp(alpha, p.alpha_deg, p.cd) for p in polars])
    thickness = None
    for line in lines:
        s = line.strip().lower()
        if s.startswith("thickness to chord ratio") and _is_float(s.split(":")[-1]):
            thickness = float(s.split(":")[-1])
    window = (alpha > 0) & (alpha <= 40.0)
    if not window.any():
        raise InputError("the table has no angles in (0, 40] deg to find the stall angle",
                         source=path, show_value=False)
    stall = np.array([_first_peak(alpha[window], row[window]) for row in cl])
    return ReynoldsPolars(path.stem, reynolds, alpha, cl, cd, stall, thickness, str(path))
