"""The optional tables of a HAWT case file: ``[control]`` (the controller), ``[design]``
(how a station blade was designed) and ``[site]`` (the wind site of the annual energy),
each validated key by key into its :mod:`bem_sheet.model.case` dataclass."""

from __future__ import annotations

from typing import Any

from ..errors import InputError
from ..model.case import (
    CONTROL_KEYS,
    DESIGN_METHODS,
    MAX_TIP_SPEED_RATIO,
    MAX_WIND_SPEED_M_S,
    Control,
    DesignSpec,
    Site,
)
from ..model.values import boolean, choice, number
from .casefile import only_keys, required


def check_design(t: dict[str, Any], src: str) -> DesignSpec:
    """Validate a ``[design]`` table."""
    only_keys(t, tuple(DesignSpec.__dataclass_fields__), src, "design")
    for key in ("method", "design_tsr", "cl_design", "alpha_design_deg", "cd_design"):
        required(t, key, src, "design")
    return DesignSpec(
        method=choice(t["method"], src, "design.method", DESIGN_METHODS),
        design_tsr=number(t["design_tsr"], src, "design.design_tsr", low=0.0,
                          high=MAX_TIP_SPEED_RATIO, low_open=True),
        cl_design=number(t["cl_design"], src, "design.cl_design", low=0.0, high=3.0,
                         low_open=True),
        alpha_design_deg=number(t["alpha_design_deg"], src, "design.alpha_design_deg",
                                low=-30.0, high=30.0),
        cd_design=number(t["cd_design"], src, "design.cd_design", low=0.0, high=1.0),
        pitch_deg=number(t.get("pitch_deg", 0.0), src, "design.pitch_deg", low=-90.0, high=90.0),
        max_chord_m=None if t.get("max_chord_m") is None else number(
            t["max_chord_m"], src, "design.max_chord_m", low=0.0, low_open=True),
    )


def _drivetrain_losses(t: dict[str, Any], src: str) -> tuple[float, float, float] | None:
    """``[control] drivetrain_losses = [c, l, q]``: each >= 0, c + l + q < 1 (eta at rated
    power > 0); not together with ``drivetrain_efficiency``."""
    v = t.get("drivetrain_losses")
    if v is None:
        return None
    key = "control.drivetrain_losses"
    if not isinstance(v, list) or len(v) != 3:
        raise InputError("must be a list of three numbers [c, l, q] (eta = 1 - (c/P + l + "
                         "q P), P the fraction of rated power)", source=src, key=key, value=v)
    if "drivetrain_efficiency" in t:
        raise InputError("give drivetrain_efficiency or drivetrain_losses, not both",
                         source=src, key=key, value=v)
    c, l, q = (number(x, src, f"{key}[{i}]", low=0.0, high=1.0) for i, x in enumerate(v))
    if c + l + q >= 1.0:
        raise InputError("c + l + q must be below 1 (the efficiency at rated power "
                         "1 - (c + l + q) must be positive)", source=src, key=key, value=v)
    return (c, l, q)


def check_control(t: dict[str, Any], src: str) -> Control:
    """Validate a ``[control]`` table: every key, its range, and the pairs that must agree."""
    only_keys(t, CONTROL_KEYS, src, "control")
    for key in ("rated_power_W", "cut_in_wind_m_s", "cut_out_wind_m_s", "min_rotor_speed_rpm",
                "max_rotor_speed_rpm"):
        required(t, key, src, "control")
    c = Control(
        rated_power_W=number(t["rated_power_W"], src, "control.rated_power_W", low=0.0,
                             low_open=True),
        cut_in_wind_m_s=number(t["cut_in_wind_m_s"], src, "control.cut_in_wind_m_s", low=0.0,
                               high=MAX_WIND_SPEED_M_S, low_open=True),
        cut_out_wind_m_s=number(t["cut_out_wind_m_s"], src, "control.cut_out_wind_m_s",
                                low=0.0, high=MAX_WIND_SPEED_M_S, low_open=True),
        min_rotor_speed_rpm=number(t["min_rotor_speed_rpm"], src, "control.min_rotor_speed_rpm",
                                   low=0.0, low_open=True),
        max_rotor_speed_rpm=number(t["max_rotor_speed_rpm"], src, "control.max_rotor_speed_rpm",
                                   low=0.0, low_open=True),
        optimal_tsr=None if t.get("optimal_tsr") is None else number(
            t["optimal_tsr"], src, "control.optimal_tsr", low=0.0, high=MAX_TIP_SPEED_RATIO,
            low_open=True),
        fine_pitch_deg=number(t.get("fine_pitch_deg", 0.0), src, "control.fine_pitch_deg",
                              low=-90.0, high=90.0),
        drivetrain_efficiency=number(t.get("drivetrain_efficiency", 1.0), src,
                                     "control.drivetrain_efficiency", low=0.0, high=1.0,
                                     low_open=True),
        drivetrain_losses=_drivetrain_losses(t, src),
        peak_shaving=None if t.get("peak_shaving") is None else number(
            t["peak_shaving"], src, "control.peak_shaving", low=0.0, high=1.0, low_open=True),
        fix_pitch_region_1_5=boolean(t.get("fix_pitch_region_1_5", False), src,
                                     "control.fix_pitch_region_1_5"),
    )
    if c.min_rotor_speed_rpm > c.max_rotor_speed_rpm:
        raise InputError(f"must not exceed control.max_rotor_speed_rpm ({c.max_rotor_speed_rpm:g})",
                         source=src, key="control.min_rotor_speed_rpm",
                         value=c.min_rotor_speed_rpm)
    if c.cut_in_wind_m_s >= c.cut_out_wind_m_s:
        raise InputError(f"must be below control.cut_out_wind_m_s ({c.cut_out_wind_m_s:g})",
                         source=src, key="control.cut_in_wind_m_s", value=c.cut_in_wind_m_s)
    return c


def check_site(t: dict[str, Any], src: str) -> Site:
    """Validate a ``[site]`` table (the ranges of :func:`bem_sheet.hawt.energy.aep`)."""
    only_keys(t, tuple(Site.__dataclass_fields__), src, "site")
    mean = t.get("mean_wind_m_s")
    return Site(
        mean_wind_m_s=None if mean is None else number(mean, src, "site.mean_wind_m_s",
                                                       low=0.0, high=100.0, low_open=True),
        weibull_k=number(t.get("weibull_k", 2.0), src, "site.weibull_k", low=0.5, high=10.0))


__all__ = ["check_control", "check_design", "check_site"]
