"""VAWT case files: one TOML file with a ``[vawt]`` table (and an optional ``[dmst]``), read
for Beans' closed-form model (:class:`bem_sheet.vawt.beans.DarrieusRotor`) or for the
double-multiple streamtube model (:class:`bem_sheet.vawt.dmst.DmstRotor`); see
templates/README.md. The two readers accept each other's keys (:mod:`bem_sheet.vawt.keys`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..model.values import boolean, choice, integer, number, text
from ..vawt.beans import DarrieusRotor, fit_airfoil
from ..vawt.dmst import (
    DEFAULT_KINEMATIC_VISCOSITY,
    DEFAULT_SLICES,
    DEFAULT_STREAMTUBES,
    DYNAMIC_STALL,
    HIGH_INDUCTION,
    SHAPES,
    DmstRotor,
    check_rotor,
)
from ..vawt.keys import DIMENSION_KEYS, DMST_KEYS, VAWT_KEYS
from .casefile import only_keys, read_toml, required, resolve_case_path, table
from .polars import load_airfoil, load_reynolds_polars, resolve_airfoil_path

# --------------------------------------------------------------------------- Beans' model


def chord_ratio_of(v: dict[str, Any], src: str) -> Any:
    """c/r from ``chord_ratio``, or from ``chord_m`` over ``equatorial_radius_m`` (a case
    in real dimensions, as the streamtube model reads it); one of the two, not both."""
    if "chord_ratio" in v and "chord_m" in v:
        raise InputError("give chord_m or chord_ratio, not both", source=src,
                         key="vawt.chord_m", show_value=False)
    if "chord_ratio" in v:
        number(v["chord_ratio"], src, "vawt.chord_ratio")  # from_planform checks the range
        return v["chord_ratio"]
    if "chord_m" not in v:
        raise InputError("missing key: give chord_ratio (c/r), or chord_m with "
                         "equatorial_radius_m", source=src, key="vawt.chord_ratio")
    chord = number(v["chord_m"], src, "vawt.chord_m", low=0.0, low_open=True)
    if "equatorial_radius_m" not in v:
        raise InputError("chord_m needs equatorial_radius_m (Beans' model uses c/r)",
                         source=src, key="vawt.equatorial_radius_m")
    radius = number(v["equatorial_radius_m"], src, "vawt.equatorial_radius_m", low=0.0,
                    low_open=True)
    return chord / radius


def load_vawt_case(path: str | Path) -> DarrieusRotor:
    """Read a VAWT case for Beans' closed-form model.

    Parameters
    ----------
    path : str or Path
        A TOML case file with a ``[vawt]`` table (``templates/README.md``), or a bundled
        case's name (``sandia_5m``).

    Returns
    -------
    DarrieusRotor
        The rotor of docs/theory.md section 4 (Beans 1987).

    Raises
    ------
    InputError
        A missing, unknown or out-of-range key.
    """
    p = resolve_case_path(path)
    data = read_toml(p)
    return vawt_from_dict(data, source=p)


def vawt_from_dict(data: dict[str, Any], source: str | Path | None = None) -> DarrieusRotor:
    """Validate a VAWT case given as a dictionary (the parsed TOML), with the validators the
    HAWT case reader uses; the model's own domain checks follow in ``from_planform``."""
    src = str(source) if source is not None else "case"
    only_keys(data, ("title", "vawt", "dmst"), src, "")
    if "vawt" not in data:
        raise InputError("missing table [vawt] (a Darrieus case)", source=src, key="vawt")
    v = table(data, "vawt", src)
    only_keys(v, (*VAWT_KEYS, *DIMENSION_KEYS), src, "vawt")
    only_keys(table(data, "dmst", src, required=False), DMST_KEYS, src, "dmst")
    if v.get("shape", "darrieus") == "straight":
        raise InputError("Beans' closed form is for the curved Darrieus blade; a straight "
                         "H-rotor runs with --model dmst", source=src, key="vawt.shape",
                         value="straight")
    for key in ("blades", "phi_m_deg"):
        required(v, key, src, "vawt")
    chord_ratio = chord_ratio_of(v, src)
    title = text(data.get("title", ""), src, "title")
    airfoil = None
    if "airfoil" in v:
        spec = v["airfoil"]
        if not isinstance(spec, str):
            raise InputError("must be an airfoil name or file (text)", source=src,
                             key="vawt.airfoil", value=spec)
        base = Path(source).parent if isinstance(source, Path) else None
        re_ = v.get("reynolds")
        if re_ is not None:
            re_ = number(re_, src, "vawt.reynolds", low=0.0, low_open=True)
        try:
            polar = load_airfoil(spec, base_dir=base, reynolds=re_)
        except InputError as exc:
            raise InputError(str(exc), source=src, key="vawt.airfoil", show_value=False) from None
        if not hasattr(polar, "alpha_deg"):
            raise InputError("the nominal airfoil is for HAWT cases; give a table or SL and CD",
                             source=src, key="vawt.airfoil", value=spec)
        fr = number(v.get("fit_range_deg", 6.0), src, "vawt.fit_range_deg", low=0.5, high=20.0)
        airfoil = fit_airfoil(polar, fr)
    for key in ("phi_m_deg", "height_ratio", "gamma", "lift_slope_per_rad",
                "drag_coefficient"):
        if key in v:
            number(v[key], src, f"vawt.{key}")  # the type; from_planform checks the range
    return DarrieusRotor.from_planform(
        v["blades"], chord_ratio, v["phi_m_deg"], height_ratio=v.get("height_ratio"),
        gamma=v.get("gamma"), lift_slope_per_rad=v.get("lift_slope_per_rad"),
        drag_coefficient=v.get("drag_coefficient"), airfoil=airfoil, title=title, source=src)


# --------------------------------------------------------------------------- the streamtube model


def load_dmst_case(path: str | Path) -> DmstRotor:
    """Read a VAWT case for the double-multiple streamtube model.

    Parameters
    ----------
    path : str or Path
        A TOML case file: the ``[vawt]`` table with real dimensions (m, rpm, an airfoil
        table) and the optional ``[dmst]`` table (``templates/README.md``), or a bundled
        case's name (``sandia_5m``).

    Returns
    -------
    DmstRotor
        The rotor of docs/theory.md section 8 (Paraschivoiu 2002; Strickland 1975).

    Raises
    ------
    InputError
        A missing, unknown or out-of-range key.
    """
    p = resolve_case_path(path)
    return dmst_from_dict(read_toml(p), source=p)


def dmst_from_dict(data: dict[str, Any], source: str | Path | None = None) -> DmstRotor:
    """Validate a VAWT case for the streamtube model given as a dictionary (the parsed TOML)."""
    src = str(source) if source is not None else "case"
    only_keys(data, ("title", "vawt", "dmst"), src, "")
    v = table(data, "vawt", src)
    only_keys(v, (*VAWT_KEYS, *DIMENSION_KEYS), src, "vawt")
    d = table(data, "dmst", src, required=False)
    only_keys(d, DMST_KEYS, src, "dmst")
    shape = choice(v.get("shape", "darrieus"), src, "vawt.shape", SHAPES)
    for key in ("blades", "equatorial_radius_m", "rotor_speed_rpm", "airfoil"):
        if key not in v:
            raise InputError("the streamtube model needs it (real dimensions and an airfoil "
                             "table)", source=src, key=f"vawt.{key}")
    blades = integer(v["blades"], src, "vawt.blades", low=1, high=6)
    R = number(v["equatorial_radius_m"], src, "vawt.equatorial_radius_m", low=0.0, low_open=True)
    if ("chord_m" in v) == ("chord_ratio" in v) and "chord_m" in v:
        raise InputError("give chord_m or chord_ratio, not both", source=src, key="vawt.chord_m",
                         show_value=False)
    if "chord_m" in v:
        chord = number(v["chord_m"], src, "vawt.chord_m", low=0.0, low_open=True)
    elif "chord_ratio" in v:
        chord = number(v["chord_ratio"], src, "vawt.chord_ratio", low=0.0, low_open=True) * R
    else:
        raise InputError("missing key: give chord_m or chord_ratio", source=src,
                         key="vawt.chord_m")
    rpm = number(v["rotor_speed_rpm"], src, "vawt.rotor_speed_rpm", low=0.0, low_open=True)
    rho = number(v.get("air_density_kg_m3", 1.225), src, "vawt.air_density_kg_m3", low=0.0,
                 low_open=True)
    nu = number(v.get("kinematic_viscosity_m2_s", DEFAULT_KINEMATIC_VISCOSITY), src,
                "vawt.kinematic_viscosity_m2_s", low=0.0, low_open=True)
    spec = v["airfoil"]
    if not isinstance(spec, str) or not spec:
        raise InputError("must be an airfoil table name or file (text)", source=src,
                         key="vawt.airfoil", value=spec)
    base = Path(source).parent if isinstance(source, Path) else None
    try:
        polars = load_reynolds_polars(resolve_airfoil_path(spec, base))
    except InputError as exc:
        raise InputError(str(exc), source=src, key="vawt.airfoil", show_value=False) from None
    if shape == "straight":
        h = number(v.get("height_ratio", 1.0), src, "vawt.height_ratio", low=0.0, low_open=True)
        phi_m, gam = 0.0, 0.0
    else:
        beans = DarrieusRotor.from_planform(
            blades, chord / R, number(v.get("phi_m_deg", 90.0), src, "vawt.phi_m_deg"),
            height_ratio=v.get("height_ratio"), gamma=v.get("gamma"),
            lift_slope_per_rad=6.0, drag_coefficient=0.0, source=src)
        h, phi_m, gam = beans.height_ratio, math.degrees(beans.phi_m), beans.gamma
    rot = DmstRotor(
        blades=blades, radius_m=R, chord_m=chord, height_ratio=h, rotor_speed_rpm=rpm,
        polars=polars, shape=shape, phi_m_deg=phi_m, gamma=gam, air_density_kg_m3=rho,
        kinematic_viscosity_m2_s=nu,
        slices=integer(d.get("slices", DEFAULT_SLICES), src, "dmst.slices", low=1, high=500),
        streamtubes=integer(d.get("streamtubes", DEFAULT_STREAMTUBES), src, "dmst.streamtubes",
                            low=2, high=1440),
        dynamic_stall=choice(d.get("dynamic_stall", "none"), src, "dmst.dynamic_stall",
                             DYNAMIC_STALL),
        high_induction=choice(d.get("high_induction", "glauert"), src, "dmst.high_induction",
                              HIGH_INDUCTION),
        reynolds_clamp=boolean(d.get("reynolds_clamp", True), src, "dmst.reynolds_clamp"),
        thickness_ratio=polars.thickness, title=str(data.get("title", "")))
    if rot.dynamic_stall == "gormont-berg" and polars.thickness is None:
        raise InputError("Gormont's model needs the airfoil's thickness ratio (a 'Thickness "
                         "to Chord Ratio' line in the table)", source=src,
                         key="dmst.dynamic_stall", value=rot.dynamic_stall)
    check_rotor(rot, src)
    return rot


__all__ = ["chord_ratio_of", "dmst_from_dict", "load_dmst_case", "load_vawt_case",
           "vawt_from_dict"]
