"""The one case writer: a case as a TOML case file and its station table (``<stem>_blade.csv``
beside it), which :func:`~bem_sheet.inputs.case.load_case` and every command read back.

:func:`write_case` writes any station-table case (the optimiser's, a loaded one);
:func:`write_design_case` a designed rotor, with its ``[design]`` table. Both go through
:func:`case_toml` and :func:`write_case_files`: never replacing a file without ``force``,
both files written atomically, every check made before either is written.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from ..errors import InputError, InternalError
from ..model.airfoil import NominalAirfoil, Polar
from ..resources import airfoils_dir
from .case import Case
from .fileio import atomic_write_text, case_file_paths, write_csv
from .polars import resolve_airfoil_path

if TYPE_CHECKING:
    from ..hawt.design import RotorDesign

#: The ``[model]`` keys a designed case writes (the design's model, nothing more).
DESIGN_MODEL_KEYS = ("tangential_induction", "tip_loss", "high_induction")


def airfoil_specs(case: Case) -> list[str]:
    """Each station's airfoil as a case file names it: a bundled name where the file is the
    bundled one, else the file's absolute path; ``nominal`` as it is.

    Raises
    ------
    InputError
        An airfoil that is not a file (a windIO file's blended polars).
    """
    b = case.blade
    if b.stations_file is not None and b.layout == "stations":
        base = Path(b.stations_file).parent
    else:
        base = case.path.parent if case.path is not None else Path.cwd()
    bundled = airfoils_dir().resolve()
    specs = []
    for j, name in enumerate(b.airfoil_names):
        af = b.airfoils[b.airfoil_index[j]]
        if isinstance(af, NominalAirfoil):
            specs.append("nominal")
            continue
        path = None
        source = getattr(af, "source", "") or ""
        for spec in (name, source, source.split(", AirfoilInfo table")[0],
                     source.split(" (")[0]):
            if not spec:
                continue
            try:
                path = resolve_airfoil_path(spec, base).resolve()
                break
            except InputError:
                continue
        if path is None:
            raise InputError("cannot write this case's airfoils into a case file (they are not "
                             "files: a windIO file's blended polars); optimise a case with a "
                             "station table or an OpenFAST deck", source=str(case.path or "case"),
                             key=f"station {j + 1}: airfoil", value=name)
        specs.append(path.name if path.parent == bundled else str(path))
    return specs


def shortest_float(x: float) -> str:
    """The shortest text that reads back as the same float (Python's repr)."""
    return repr(float(x))


def toml_string(s: str) -> str:
    """A TOML basic string: JSON's escapes (quotes, backslashes, control characters) are
    TOML's, and DEL, which JSON leaves as it is, as \\u007f."""
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_value(v: Any) -> str:
    """A case value as TOML: a bool, a string, a whole number, a list, or a finite float
    (its repr)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return toml_string(v)
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    x = float(v)
    if not math.isfinite(x):
        raise InternalError(f"a case value is not finite: {x}")
    return repr(x)


def case_toml(case: Case, stations_name: str, comments: Sequence[str] = (), *,
              model_keys: Sequence[str] | None = None,
              tables: Sequence[tuple[str, Sequence[tuple[str, Any]]]] = ()) -> str:
    """The TOML text of ``case`` with its blade in the station table ``stations_name``
    (beside the TOML file): every table the case holds, each value as the case has it.

    Parameters
    ----------
    case : Case
        The case.
    stations_name : str
        The station table's file name, as ``[blade] stations`` names it.
    comments : sequence of str
        Comment lines at the top (``# `` prefixed).
    model_keys : sequence of str, optional
        The ``[model]`` keys written (default: every key the case's model sets).
    tables : sequence of (name, [(key, value), ...])
        More tables, written last in the order given.
    """
    rot, op, m = case.rotor, case.operating, case.model
    lines = [f"# {c}" for c in comments]
    lines += [f"title = {toml_string(case.title)}", "", "[rotor]", f"blades = {rot.blades}",
              f"tip_radius_m = {toml_value(rot.tip_radius_m)}",
              f"hub_radius_m = {toml_value(rot.hub_radius_m)}"]
    for key in ("precone_deg", "tilt_deg", "prebend_tip_m", "presweep_tip_m"):
        if getattr(rot, key) != 0:
            lines.append(f"{key} = {toml_value(getattr(rot, key))}")
    if rot.hub_height_m is not None:
        lines.append(f"hub_height_m = {toml_value(rot.hub_height_m)}")
    lines += ["", "[blade]", f"stations = {toml_string(stations_name)}"]
    if case.blade.reynolds is not None:
        lines.append(f"reynolds = {toml_value(case.blade.reynolds)}")
    lines += ["", "[operating]", f"wind_speed_m_s = {toml_value(op.wind_speed_m_s)}",
              f"omega_rad_s = {toml_value(op.omega_rad_s)}",
              f"pitch_deg = {toml_value(op.pitch_deg)}",
              f"air_density_kg_m3 = {toml_value(op.air_density_kg_m3)}"]
    for key in ("yaw_deg", "shear_exponent"):
        if getattr(op, key) != 0:
            lines.append(f"{key} = {toml_value(getattr(op, key))}")
    lines += ["", "[model]"]
    model_items = m.__dict__.items() if model_keys is None else \
        ((key, getattr(m, key)) for key in model_keys)
    for key, value in model_items:
        if value is not None:
            lines.append(f"{key} = {toml_value(value)}")
    if case.control is not None:
        lines += ["", "[control]"]
        for key, value in case.control.__dict__.items():
            if value is None or (key == "drivetrain_efficiency"
                                 and case.control.drivetrain_losses is not None):
                continue
            lines.append(f"{key} = {toml_value(value)}")
    if case.site is not None:
        lines += ["", "[site]"]
        for key, value in case.site.__dict__.items():
            if value is not None:
                lines.append(f"{key} = {toml_value(value)}")
    for name, items in tables:
        lines += ["", f"[{name}]", *(f"{key} = {toml_value(value)}" for key, value in items)]
    return "\n".join(lines) + "\n"


def write_case_files(path: str | Path, toml_for: Callable[[str], str],
                     stations: Callable[[], pd.DataFrame], *, force: bool,
                     float_format: str | Callable[[float], str]) -> Path:
    """Write a case file (``path``, .toml) and its station table beside it: ``toml_for``
    (the table's file name) gives the TOML text, ``stations`` the table. Both paths are
    checked writable (never replaced without ``force``) and both texts made before either
    file is written atomically. Returns ``path``."""
    path, csv_path = case_file_paths(path, force=force)
    table = stations()
    text = toml_for(csv_path.name)
    write_csv(table, csv_path, force=force, float_format=float_format)
    atomic_write_text(path, text, force=force)
    return path


def write_case(case: Case, path: str | Path, *, force: bool = False,
               comments: tuple[str, ...] = ()) -> Path:
    """Write ``case`` as a case file (TOML) and its station table (``<stem>_blade.csv``)
    beside it, which ``load_case`` and every command read back to the same case. Never
    replaces a file without ``force``; both files are written atomically, the checks
    before either is written. Floats as the shortest text that reads back the same."""
    def stations() -> pd.DataFrame:
        b = case.blade
        table = pd.DataFrame({"r_m": b.r_m, "chord_m": b.chord_m, "twist_deg": b.twist_deg,
                              "airfoil": airfoil_specs(case)})
        if b.prebend_m is not None:
            table["prebend_m"] = b.prebend_m
        if b.presweep_m is not None:
            table["presweep_m"] = b.presweep_m
        return table

    return write_case_files(path, lambda name: case_toml(case, name, comments), stations,
                            force=force, float_format=shortest_float)


def write_design_case(design: RotorDesign, path: str | Path, *, force: bool = False) -> Path:
    """Write a designed rotor (:func:`bem_sheet.api.design_rotor`) as a case file (TOML, with
    its ``[design]`` table) and its station table (``<stem>_blade.csv``, 12 significant
    digits) beside it; ``bem-sheet solve`` and ``bem-sheet workbook`` then read it. Never
    clobbers without ``force``; both files are written atomically."""
    c = design.case
    af_spec = design.airfoil
    if isinstance(c.blade.airfoils[0], Polar) and Path(af_spec).is_file():
        af_spec = str(Path(af_spec).resolve())
    spec = c.design
    table = [("method", design.method), ("design_tsr", design.design_tsr),
             ("cl_design", design.cl_design), ("alpha_design_deg", design.alpha_design_deg),
             ("cd_design", spec.cd_design), ("pitch_deg", spec.pitch_deg),
             *([("max_chord_m", spec.max_chord_m)] if spec.max_chord_m else [])]

    def toml_for(name: str) -> str:
        comments = (f"Designed by bem_sheet ({design.method}); stations in {name}",
                    f"design C_L {design.cl_design:.6g} at alpha "
                    f"{design.alpha_design_deg:.6g} deg")
        return case_toml(c, name, comments, model_keys=DESIGN_MODEL_KEYS,
                         tables=[("design", table)])

    return write_case_files(
        path, toml_for,
        lambda: design.table[["r_m", "chord_m", "twist_deg"]].assign(airfoil=af_spec),
        force=force, float_format="%.12g")
