"""The ROSCO performance file (``Cp_Ct_Cq.txt``): a Cp surface's power, thrust and torque
coefficient matrices against pitch and tip speed ratio, as the ROSCO toolbox reads and
writes it (``rosco.toolbox.utilities.write_rotor_performance``).

References
----------
.. [1] NREL ROSCO, ``rosco/toolbox/utilities.py`` (``write_rotor_performance``,
   ``load_from_txt``).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from .fileio import atomic_write_text, read_text


def coefficient_matrices(surface: pd.DataFrame
                         ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """A tidy Cp surface (:func:`bem_sheet.hawt.surfaces.cp_surface`) as (tsr, pitch_deg,
    {"cp", "ct", "cq": (TSRs, pitches) matrices}), each axis sorted."""
    tsr = np.unique(surface.tsr.to_numpy())
    pitch = np.unique(surface.pitch_deg.to_numpy())
    mats = {}
    for q in ("cp", "ct", "cq"):
        table = surface.pivot(index="tsr", columns="pitch_deg", values=q)
        mats[q] = table.loc[tsr, pitch].to_numpy()
    return tsr, pitch, mats


def write_rosco(surface: pd.DataFrame, path: str | Path, *, wind_speed_m_s: float | None = None,
                title: str = "bem_sheet", force: bool = False) -> Path:
    """Write a Cp surface as a ROSCO-style performance file (``Cp_Ct_Cq.txt``).

    Parameters
    ----------
    surface : pandas.DataFrame
        A Cp surface (:func:`bem_sheet.hawt.surfaces.cp_surface`).
    path : str or Path
        The file written (atomically; never replaced without ``force``).
    wind_speed_m_s : float, optional
        The wind speed written (m/s); default the surface's ``attrs["wind_speed_m_s"]``.
    title : str
        The turbine's name in the heading.
    force : bool
        Replace an existing file.

    Returns
    -------
    Path
        ``path``: the pitch vector (matrix columns, deg), the TSR vector (matrix rows), the
        wind speed (m/s), then the power, thrust and torque coefficient matrices.
    """
    tsr, pitch, mats = coefficient_matrices(surface)
    V = wind_speed_m_s if wind_speed_m_s is not None else surface.attrs.get("wind_speed_m_s", 0.0)

    def row(values: np.ndarray) -> str:
        return " ".join(f"{v:.10g}" for v in values)

    safe_title = re.sub(r"[\x00-\x1f]", " ", title)
    lines = [f"# ----- Rotor performance tables for the wind turbine: {safe_title} -----",
             "# ------------ Written by bem_sheet (blade-element momentum) ------------", "",
             f"# Pitch angle vector, {pitch.size} entries - x axis (matrix columns) (deg)",
             row(pitch),
             f"# TSR vector, {tsr.size} entries - y axis (matrix rows) (-)", row(tsr),
             "# Wind speed vector - z axis (m/s)", f"{V:.10g}", ""]
    for label, q in (("Power", "cp"), ("Thrust", "ct"), ("Torque", "cq")):
        lines += [f"# {label} coefficient", ""]
        lines += [row(r) for r in mats[q]]
        lines.append("")
    path = Path(path)
    atomic_write_text(path, "\n".join(lines), force=force)
    return path


def read_rosco(path: str | Path) -> dict[str, Any]:
    """Read a ROSCO-style ``Cp_Ct_Cq.txt``.

    Parameters
    ----------
    path : str or pathlib.Path
        A ROSCO-style Cp_Ct_Cq.txt (as :func:`write_rosco` writes it, or ROSCO's own).

    Returns
    -------
    dict
        {"pitch_deg" (deg), "tsr" (-), "wind_speed_m_s" (m/s), "cp", "ct", "cq"}: vectors,
        and matrices of shape (TSRs, pitches).

    Raises
    ------
    InputError
        A file that is not such a table (the line or block named).
    """
    path = Path(path)
    text = read_text(path, "the performance file")
    blocks: list[tuple[str, list[list[float]]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            blocks.append((s.lower(), []))
            continue
        if not blocks:
            raise InputError("numbers before the first '#' heading", source=path,
                             key=f"line {lineno}")
        try:
            blocks[-1][1].append([float(x) for x in s.split()])
        except ValueError:
            raise InputError("not a row of numbers", source=path, key=f"line {lineno}",
                             value=s[:80]) from None

    def find(word: str) -> list[list[float]]:
        for head, rows in blocks:
            if word in head and rows:
                return rows
        raise InputError(f"no '{word}' block", source=path, show_value=False)

    pitch = np.array(find("pitch angle vector")[0])
    tsr = np.array(find("tsr vector")[0])
    wind = np.array(find("wind speed vector")[0])
    out: dict[str, Any] = {"pitch_deg": pitch, "tsr": tsr, "wind_speed_m_s": wind}
    for word, q in (("power coefficient", "cp"), ("thrust coefficient", "ct"),
                    ("torque coefficient", "cq")):
        m = np.array(find(word), dtype=float)
        if m.shape != (tsr.size, pitch.size):
            raise InputError(f"the {word} matrix is {m.shape}, expected ({tsr.size}, "
                             f"{pitch.size})", source=path, show_value=False)
        out[q] = m
    return out
