"""Readers of the bundled reference data the comparison reports compare against.

The files are in ``templates/data/`` (their sources and licences in its README.md): published
curves and tables of the NREL 5-MW and IEA 15-MW rotors, the NREL Phase VI and Sandia 5-m
measurements, the UNH-RVAT tow-tank runs, and CCBlade's recorded numbers. One function per
dataset; each returns its numbers under unit-suffixed names (``_m_s``, ``_W``, ``_N``;
ratios such as ``tsr``, ``cp`` and ``ct`` carry none) and takes an optional ``path`` for
another copy of the same file.

Each file is read through :func:`bem_sheet.inputs.fileio.read_text` (a regular UTF-8 file of
at most ``MAX_TEXT_BYTES``); a file that cannot be parsed, lacks a column or key, or holds a
value that is not a number is an :class:`~bem_sheet.errors.InputError` naming the file, the
column or key and what is expected.
"""

from __future__ import annotations

import io
import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from ..resources import templates_dir
from .fileio import read_text

#: The published power curves (NREL/turbine-models): case name -> file. Power [kW] is
#: electrical (rated 5 MW / 15 MW); Cp and Ct are aerodynamic.
PUBLISHED_POWER_CURVES = {"nrel5mw": "nrel5mw_published_power_curve.csv",
                          "iea15mw": "iea15mw_published_power_curve.csv"}
#: The published power curves' columns: the file's heading -> (name returned, scale to SI).
POWER_CURVE_COLUMNS = {"Wind Speed [m/s]": ("wind_speed_m_s", 1.0),
                       "Power [kW]": ("electrical_power_W", 1e3),
                       "Cp [-]": ("cp", 1.0),
                       "Thrust [kN]": ("thrust_N", 1e3),
                       "Ct [-]": ("ct", 1.0)}
#: The NREL Phase VI sequence S file's columns.
PHASE6_COLUMNS = ("wind_speed_m_s", "rotor_power_W", "lss_torque_Nm", "rpm", "rho_kg_m3")
#: The UNH-RVAT file's columns.
RVAT_COLUMNS = ("tow_speed_nominal_m_s", "tow_speed_m_s", "tsr", "cp", "cd", "cp_uncertainty",
                "cd_uncertainty")
#: The lists of CCBlade's Phase VI record, one value per measured point.
CCBLADE_PHASE6_KEYS = ("wind_speed_m_s", "rpm", "rho_kg_m3", "pitch_deg", "power_W", "thrust_N")
#: The lists of each case of CCBlade's geometry record, one value per tip speed ratio.
CCBLADE_GEOMETRY_KEYS = ("power_W", "thrust_N", "cp", "ct")


def data_dir() -> Path:
    """The folder of the bundled reference data (``templates/data``)."""
    return templates_dir() / "data"


def _path(path: str | Path | None, name: str) -> Path:
    return data_dir() / name if path is None else Path(path)


def _csv(path: Path, columns: tuple[str, ...] | list[str], what: str) -> pd.DataFrame:
    """A CSV table (``#`` lines are comments) holding at least one row and the numeric
    ``columns``."""
    text = read_text(path, what)
    try:
        df = pd.read_csv(io.StringIO(text), comment="#")
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError) as exc:
        raise InputError(f"{what} is not a readable CSV table: {' '.join(str(exc).split())}",
                         source=path) from None
    for col in columns:
        if col not in df.columns:
            raise InputError(f"missing column; the columns expected: {', '.join(columns)}",
                             source=path, key=col)
    if df.empty:
        raise InputError(f"{what} has no rows", source=path)
    for col in columns:
        if df[col].dtype.kind not in "iuf":
            bad = next((v for v in df[col] if not _is_number(v)), df[col].iloc[0])
            raise InputError("not a number", source=path, key=col, value=bad)
    return df


def _is_number(value: Any) -> bool:
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def _json(path: Path, what: str) -> dict[str, Any]:
    text = read_text(path, what)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{what} is not valid JSON: {exc.msg}", source=path,
                         key=f"line {exc.lineno}") from None
    except (RecursionError, ValueError) as exc:
        raise InputError(f"{what} is not readable JSON: {type(exc).__name__}",
                         source=path) from None
    if not isinstance(data, dict):
        raise InputError(f"{what} must be a JSON object", source=path, show_value=False)
    return data


def _numbers(data: dict[str, Any], key: str, path: Path, length: int | None = None,
             where: str = "") -> list[float]:
    """``data[key]``: a list of numbers (of ``length`` values when given)."""
    full = f"{where}{key}"
    if key not in data:
        raise InputError("missing key", source=path, key=full)
    values = data[key]
    if not isinstance(values, list) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in values):
        raise InputError("must be a list of finite numbers", source=path, key=full,
                         show_value=False)
    if length is not None and len(values) != length:
        raise InputError(f"holds {len(values)} values; {length} expected", source=path,
                         key=full, show_value=False)
    return values


def nrel5mw_published_cp_ct(path: str | Path | None = None) -> list[tuple[str, pd.DataFrame]]:
    """The two published NREL 5-MW Cp and Ct tables at pitch 0, each after its ``# `` header
    line in ``nrel5mw_published_cp_ct_vs_tsr.csv``.

    Returns
    -------
    list of (str, pandas.DataFrame)
        Each table's header (its source) and its rows: tsr (tip speed ratio, -), cp (-),
        ct (-).
    """
    path = _path(path, "nrel5mw_published_cp_ct_vs_tsr.csv")
    text = read_text(path, "the published Cp, Ct table")
    out = []
    for block in text.split("# ")[1:]:
        lines = block.strip().splitlines()
        head = lines[0].strip()
        rows = [ln.split(",") for ln in lines[1:] if ln and not ln.startswith("TSR")]
        try:
            values = np.array(rows, dtype=float)
        except ValueError:
            raise InputError("the table's rows must be three numbers tsr, cp, ct", source=path,
                             key=head, show_value=False) from None
        if values.ndim != 2 or values.shape[1] != 3 or values.shape[0] == 0:
            raise InputError("the table's rows must be three numbers tsr, cp, ct", source=path,
                             key=head, show_value=False)
        out.append((head, pd.DataFrame(values, columns=["tsr", "cp", "ct"])))
    if len(out) != 2:
        raise InputError(f"holds {len(out)} tables, each after a '# ' header line; 2 expected",
                         source=path)
    return out


def published_power_curve(case_name: str, path: str | Path | None = None) -> pd.DataFrame:
    """The published power curve of ``case_name`` (a key of :data:`PUBLISHED_POWER_CURVES`).

    Returns
    -------
    pandas.DataFrame
        wind_speed_m_s (m/s), electrical_power_W (W), cp (-), thrust_N (N), ct (-). The
        files' wind speeds carry single-precision noise (2.999999831 for the IEA 15-MW's
        cut-in 3 m/s): they are rounded to 1e-6 m/s, so that cut-in is cut-in.
    """
    if case_name not in PUBLISHED_POWER_CURVES:
        raise InputError(f"no published power curve; there are: "
                         f"{', '.join(PUBLISHED_POWER_CURVES)}", key="case", value=case_name)
    path = _path(path, PUBLISHED_POWER_CURVES[case_name])
    df = _csv(path, list(POWER_CURVE_COLUMNS), "the published power curve")
    out = {name: df[col].to_numpy(float) * scale for col, (name, scale) in POWER_CURVE_COLUMNS.items()}
    out["wind_speed_m_s"] = np.round(out["wind_speed_m_s"], 6)
    return pd.DataFrame(out)


def phase6_measured(path: str | Path | None = None) -> pd.DataFrame:
    """The NREL Phase VI measured sequence S (``nrel_phase6_measured_S_power.csv``).

    Returns
    -------
    pandas.DataFrame
        wind_speed_m_s (m/s), rotor_power_W (low-speed-shaft power, W), lss_torque_Nm (N m),
        rpm (rotor speed, rpm), rho_kg_m3 (air density, kg/m^3): one row per point.
    """
    path = _path(path, "nrel_phase6_measured_S_power.csv")
    return _csv(path, PHASE6_COLUMNS, "the Phase VI measurements")


def ccblade_phase6(path: str | Path | None = None) -> dict[str, Any]:
    """CCBlade's numbers for the case ``nrel_phase6`` at the measured points of sequence S
    (``ccblade_phase6.json``, recorded by benchmarks/bench_phase6.py).

    Returns
    -------
    dict
        ``source`` (text) and the lists of :data:`CCBLADE_PHASE6_KEYS`, one value per point:
        wind_speed_m_s (m/s), rpm, rho_kg_m3 (kg/m^3), pitch_deg (deg), power_W (W),
        thrust_N (N).
    """
    path = _path(path, "ccblade_phase6.json")
    data = _json(path, "CCBlade's Phase VI record")
    n = len(_numbers(data, CCBLADE_PHASE6_KEYS[0], path))
    for key in CCBLADE_PHASE6_KEYS[1:]:
        _numbers(data, key, path, n)
    return data


def ccblade_geometry(path: str | Path | None = None) -> dict[str, Any]:
    """CCBlade's numbers for the NREL 5-MW and IEA 15-MW rotors with and without their
    geometry (``ccblade_geometry.json``, recorded by benchmarks/bench_geometry.py).

    Returns
    -------
    dict
        ``tsr`` (the tip speed ratios, -) and ``cases``: case name -> ``base`` (the bundled
        case), ``overrides`` and the lists of :data:`CCBLADE_GEOMETRY_KEYS`, one value per
        tip speed ratio: power_W (W), thrust_N (N), cp (-), ct (-).
    """
    path = _path(path, "ccblade_geometry.json")
    data = _json(path, "CCBlade's geometry record")
    n = len(_numbers(data, "tsr", path))
    cases = data.get("cases")
    if not isinstance(cases, dict) or not cases:
        raise InputError("must be a table of cases", source=path, key="cases", show_value=False)
    for name, case in cases.items():
        if not isinstance(case, dict):
            raise InputError("must be a table", source=path, key=f"cases.{name}",
                             show_value=False)
        for key in CCBLADE_GEOMETRY_KEYS:
            _numbers(case, key, path, n, where=f"cases.{name}.")
    return data


def sandia5m_measured(path: str | Path | None = None) -> pd.DataFrame:
    """The Sandia 5-m Darrieus's measured Cp (3 blades, 150 rpm, digitized;
    ``sandia5m_3blade_cp_vs_tsr.txt``: two columns separated by white space).

    Returns
    -------
    pandas.DataFrame
        tsr (tip speed ratio, -) and cp (aerodynamic rotor Cp, -), in increasing tsr.
    """
    path = _path(path, "sandia5m_3blade_cp_vs_tsr.txt")
    text = read_text(path, "the Sandia 5-m measurements")
    try:
        with warnings.catch_warnings():  # an empty file: refused below, by its shape
            warnings.simplefilter("ignore", UserWarning)
            arr = np.loadtxt(io.StringIO(text), ndmin=2)
    except ValueError as exc:
        raise InputError(f"must be two columns of numbers, tsr and cp: "
                         f"{' '.join(str(exc).split())}", source=path) from None
    if arr.shape[0] == 0 or arr.shape[1] != 2:
        raise InputError(f"must be two columns of numbers, tsr and cp; it holds "
                         f"{arr.shape[0]} rows of {arr.shape[1]}", source=path)
    return pd.DataFrame({"tsr": arr[:, 0], "cp": arr[:, 1]}).sort_values("tsr",
                                                                         ignore_index=True)


def rvat_measured(path: str | Path | None = None) -> pd.DataFrame:
    """The UNH-RVAT tow-tank runs (``unh_rvat_measured_perf.csv``, Bachant & Wosnik 2016).

    Returns
    -------
    pandas.DataFrame
        One row per run: tow_speed_nominal_m_s and tow_speed_m_s (m/s; the measured speed
        may be NaN), tsr (-), cp (-), cd (rotor drag coefficient, -), cp_uncertainty and
        cd_uncertainty (-).
    """
    path = _path(path, "unh_rvat_measured_perf.csv")
    return _csv(path, RVAT_COLUMNS, "the UNH-RVAT runs")


__all__ = ["PUBLISHED_POWER_CURVES", "ccblade_geometry", "ccblade_phase6", "data_dir",
           "nrel5mw_published_cp_ct", "phase6_measured", "published_power_curve",
           "rvat_measured", "sandia5m_measured"]
