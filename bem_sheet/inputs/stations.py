"""Station tables: a blade as CSV rows ``r_m,chord_m,twist_deg,airfoil`` and optionally
``prebend_m``, ``presweep_m`` (docs/theory.md section 7; templates/README.md)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model.values import number
from .fileio import read_text
from .limits import MAX_STATIONS
from .openfast import TIP_NODE_RTOL

STATION_COLUMNS = ("r_m", "chord_m", "twist_deg", "airfoil")
#: Optional station columns (docs/theory.md section 7), after the four required ones.
STATION_GEOMETRY_COLUMNS = ("prebend_m", "presweep_m")


def read_stations(path: Path, hub: float, tip: float):
    """r (m), chord (m), twist (deg), airfoil names, the optional geometry columns (name ->
    array, m) and the line number of each station of the table at ``path``, stations within
    (``hub``, ``tip``) m; a station at the tip (within TIP_NODE_RTOL) is dropped."""
    text = read_text(path, "the station table")
    rows = [(i, line) for i, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise InputError("empty station table", source=path, show_value=False)
    if len(rows) - 1 > MAX_STATIONS:
        raise InputError(f"holds {len(rows) - 1:,} stations; at most {MAX_STATIONS} are read",
                         source=path, show_value=False)
    hline, header = rows[0]
    cols = [c.strip() for c in next(csv.reader([header]))]
    need = list(STATION_COLUMNS)
    extra = cols[4:]
    if (cols[:4] != need or len(set(extra)) != len(extra)
            or any(c not in STATION_GEOMETRY_COLUMNS for c in extra)):
        raise InputError(f"the header must be {','.join(need)}, then optionally "
                         f"{' and/or '.join(STATION_GEOMETRY_COLUMNS)}", source=path,
                         key=f"line {hline}", value=header)
    r, chord, twist, names, lines = [], [], [], [], []
    geo: dict[str, list[float]] = {c: [] for c in extra}
    for lineno, line in rows[1:]:
        fields = [f.strip() for f in next(csv.reader([line]))]
        where = f"line {lineno}"
        if len(fields) != len(cols):
            raise InputError(f"expected {len(cols)} fields: {','.join(cols)}", source=path,
                             key=where, value=line)
        ri = number(_parse_float(fields[0], path, f"{where}: r_m"), path, f"{where}: r_m",
                     low=hub, high=tip, low_open=True, high_open=True)
        ci = number(_parse_float(fields[1], path, f"{where}: chord_m"), path,
                     f"{where}: chord_m", low=0.0, low_open=True)
        ti = number(_parse_float(fields[2], path, f"{where}: twist_deg"), path,
                     f"{where}: twist_deg", low=-180.0, high=180.0)
        if r and ri <= r[-1]:
            raise InputError(f"radii must increase (previous station {r[-1]:g} m)", source=path,
                             key=f"{where}: r_m", value=ri)
        if not fields[3]:
            raise InputError("missing airfoil", source=path, key=f"{where}: airfoil")
        for c, text_value in zip(extra, fields[4:], strict=True):
            geo[c].append(number(_parse_float(text_value, path, f"{where}: {c}"), path,
                                 f"{where}: {c}", low=-tip, high=tip))
        r.append(ri)
        chord.append(ci)
        twist.append(ti)
        names.append(fields[3])
        lines.append(lineno)
    # a station at the tip (within TIP_NODE_RTOL) is the integration's end, zero load
    keep = [i for i, ri in enumerate(r) if ri < tip * (1.0 - TIP_NODE_RTOL)]
    if not keep:
        raise InputError("a station table needs at least one station", source=path,
                         show_value=False)
    return (np.array(r)[keep], np.array(chord)[keep], np.array(twist)[keep],
            [names[i] for i in keep], {c: np.array(v)[keep] for c, v in geo.items()},
            [lines[i] for i in keep])


def extrapolate_to_tip(r: np.ndarray, y: np.ndarray, tip: float) -> float:
    """The straight-line continuation of the last two stations' y to the tip radius (the
    tip value of prebend or presweep when the case does not give it); one station: its y."""
    if r.size < 2:
        return float(y[-1])
    return float(y[-1] + (y[-1] - y[-2]) * (tip - r[-1]) / (r[-1] - r[-2]))


def _parse_float(text: str, source: Path, key: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError("not a number", source=source, key=key, value=text) from None


__all__ = ["STATION_COLUMNS", "STATION_GEOMETRY_COLUMNS", "extrapolate_to_tip", "read_stations"]
