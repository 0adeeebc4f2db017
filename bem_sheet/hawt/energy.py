"""Energy: the Weibull wind distribution and the annual energy of a power curve by the bin
method of IEC 61400-12-1 (docs/theory.md section 6, eqs. O5 and O16).

References
----------
.. [1] IEC 61400-12-1:2017, "Wind energy generation systems - Part 12-1: Power performance
   measurements of electricity producing wind turbines", sec. 9.3 (annual energy production).
.. [2] J. F. Manwell, J. G. McGowan and A. L. Rogers, "Wind Energy Explained", 2nd ed.,
   Wiley (2009), sec. 2.4 (Weibull and Rayleigh statistics).

As in :mod:`bem_sheet.hawt.element`, the equations the Power curve sheet writes (the Weibull
scale and distribution, the first bin's wind speed, a bin's energy) are each one function
carrying its spreadsheet formula as ``formula`` (the cells' references, Excel text, -> the
cell's formula) and ``equation``; :data:`ENERGY_EQUATIONS` lists them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy.special import gamma as gamma_function

from ..deprecation import renamed_keywords
from ..equations import equation_registry
from ..errors import InputError

#: Hours in a year (IEC 61400-12-1: N_h = 8760 h).
HOURS_PER_YEAR = 8760.0
#: The bin below the curve's first wind speed: V_0 = V_1 - 0.5 m/s, P_0 = 0 (IEC 61400-12-1).
FIRST_BIN_OFFSET_M_S = 0.5

#: Every energy equation by name (each a function with ``formula`` and ``equation``).
ENERGY_EQUATIONS: dict[str, Callable[..., Any]] = {}
_equation = equation_registry(ENERGY_EQUATIONS)


@_equation(lambda mean_wind, k: f"{mean_wind}/EXP(GAMMALN(1+1/{k}))", "eq. O6")
def weibull_scale(mean_wind_m_s: float, weibull_k: float) -> float:
    """The Weibull scale A = V_ave / Gamma(1 + 1/k) (m/s) of the annual mean wind speed V_ave
    (m/s) and the shape k (-), eq. O6."""
    return mean_wind_m_s / gamma_function(1.0 + 1.0 / weibull_k)


@_equation(lambda v1: f"{v1}-{FIRST_BIN_OFFSET_M_S!r}", "eq. O5")
def first_bin_wind_speed(v1_m_s: Any) -> Any:
    """V_0 = V_1 - 0.5 m/s (m/s), the bin below the curve's first wind speed V_1 (m/s), where
    P_0 = 0 (IEC 61400-12-1; eq. O5)."""
    return v1_m_s - FIRST_BIN_OFFSET_M_S


@_equation(lambda f_lo, f_hi, p_lo, p_hi, hours:
           f"{hours}*(({f_hi}-{f_lo})*0.5*({p_lo}+{p_hi}))", "eq. O5")
def bin_energy_Wh(f_lo: Any, f_hi: Any, p_lo_W: Any, p_hi_W: Any,
                  hours: float = HOURS_PER_YEAR) -> Any:
    """A bin's energy N_h [F(V_i) - F(V_(i-1))] (P_(i-1) + P_i) / 2 (Wh), eq. O5: the
    distribution F (-) and the power P (W) at the bin's ends, N_h ``hours`` a year.
    ``formula(f_lo, f_hi, p_lo, p_hi, hours)``."""
    return hours * ((f_hi - f_lo) * 0.5 * (p_lo_W + p_hi_W))


def _weibull_cdf_formula(v: str, a: str, k: str) -> str:
    # Excel's unary minus binds tighter than ^: the power is bracketed before the sign
    return f"IF({v}>0,1-EXP(-(({v}/{a})^{k})),0)"


@_equation(_weibull_cdf_formula, "eq. O6")
@renamed_keywords(v="wind_speed_m_s", k="weibull_k", a_m_s="weibull_a_m_s")
def weibull_cdf(wind_speed_m_s: np.ndarray, *, mean_wind_m_s: float | None = None,
                weibull_k: float = 2.0, weibull_a_m_s: float | None = None) -> np.ndarray:
    """The Weibull distribution of the wind speed (IEC 61400-12-1; docs/theory.md eqs. O5-O6).

    Parameters
    ----------
    wind_speed_m_s : array_like
        The wind speeds V (m/s).
    mean_wind_m_s : float, optional
        The annual mean wind speed V_ave (m/s); or give the scale ``weibull_a_m_s``.
    weibull_k : float
        The shape k (-); 2 is Rayleigh.
    weibull_a_m_s : float, optional
        The scale A (m/s); default V_ave / Gamma(1 + 1/k).

    Returns
    -------
    ndarray
        F(V) = 1 - exp(-(V/A)^k); k = 2 is Rayleigh, F = 1 - exp(-(pi/4)(V/V_ave)^2).
        F = 0 for V <= 0. ``formula(v, a, k)`` takes the cells of V, A and k.
    """
    k = weibull_k
    A = weibull_a_m_s if weibull_a_m_s is not None else weibull_scale(mean_wind_m_s, k)
    v = np.asarray(wind_speed_m_s, dtype=float)
    return np.where(v > 0, 1.0 - np.exp(-(np.clip(v, 0.0, None) / A) ** k), 0.0)


def bin_wind_speeds(wind_speed_m_s: np.ndarray) -> np.ndarray:
    """The bins' wind speeds V_0, V_1, ..., V_N (m/s) of a curve's increasing wind speeds
    V_1..V_N (m/s): V_0 = :func:`first_bin_wind_speed` of V_1 (eq. O5)."""
    v = np.asarray(wind_speed_m_s, dtype=float)
    return np.concatenate([[first_bin_wind_speed(v[0])], v])


@dataclass(frozen=True)
class AepResult:
    """Annual energy production (IEC 61400-12-1 bin method, availability 100 %). Its repr is
    a summary (AEP, capacity factor, the wind); in a notebook a small table
    (``_repr_html_``)."""

    aep_MWh: float
    capacity_factor: float
    mean_wind_m_s: float
    weibull_k: float
    weibull_a_m_s: float
    bins: pd.DataFrame
    #: {"aep_MWh": {variable: d AEP / d variable}} (MWh per unit of the variable; an array
    #: per station for chord_m and twist_deg, a float for optimal_tsr and fine_pitch_deg)
    #: when the curve carries its gradients (power_curve(derivatives=True); eq. O16); None
    #: when it does not.
    gradients: dict[str, dict[str, Any]] | None = None

    def __repr__(self) -> str:
        return (f"AepResult(AEP {self.aep_MWh:.6g} MWh, capacity factor "
                f"{self.capacity_factor:.4f}, mean wind {self.mean_wind_m_s:.4g} m/s, Weibull "
                f"k {self.weibull_k:.4g}, A {self.weibull_a_m_s:.4g} m/s, {len(self.bins)} bins"
                f"{', with gradients' if self.gradients is not None else ''})")

    def _repr_html_(self) -> str:
        rows = [("AEP", f"{self.aep_MWh:.6g} MWh"),
                ("capacity factor", f"{self.capacity_factor:.4f}"),
                ("mean wind", f"{self.mean_wind_m_s:.4g} m/s"),
                ("Weibull k, A", f"{self.weibull_k:.4g}, {self.weibull_a_m_s:.4g} m/s"),
                ("bins", str(len(self.bins))),
                ("gradients", "yes" if self.gradients is not None else "no")]
        body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
        return f"<table><caption>AepResult (IEC 61400-12-1 bins)</caption>{body}</table>"


def aep(curve: pd.DataFrame, *, mean_wind_m_s: float | None = None, weibull_k: float = 2.0,
        weibull_a_m_s: float | None = None, rated_power_W: float | None = None,
        power_column: str = "electrical_power_W", allow_negative: bool = False) -> AepResult:
    """Annual energy of a power curve by the bin formula of IEC 61400-12-1 (docs/theory.md
    eq. O5; its derivatives eq. O16).

    Parameters
    ----------
    curve : pandas.DataFrame
        A power curve (:func:`~bem_sheet.hawt.control.power_curve`): columns wind_speed_m_s
        and ``power_column`` (W).
    mean_wind_m_s : float, optional
        The annual mean wind speed (m/s, in (0, 100]); or give ``weibull_a_m_s``.
    weibull_k : float
        The Weibull shape k (-, in [0.5, 10]); 2 is Rayleigh (eq. O6).
    weibull_a_m_s : float, optional
        The Weibull scale A (m/s).
    rated_power_W : float, optional
        The rated power (W) of the capacity factor; default the curve's
        ``attrs["rated_power_W"]``.
    power_column : str
        The column of power (W) integrated.
    allow_negative : bool
        Return an AEP below zero (the optimiser's trial blades) instead of refusing it.

    Returns
    -------
    AepResult
        AEP (MWh), capacity factor = AEP / (N_h x rated power), the Weibull parameters,
        the bins, and ``gradients``: the exact derivatives of the sum through the curve's
        (eq. O16) when the curve carries them.

    Notes
    -----
    AEP = N_h sum_{i=1..N} [F(V_i) - F(V_{i-1})] (P_{i-1} + P_i) / 2, N_h = 8760 h, over the
    curve's wind speeds V_1 < ... < V_N with, as the standard has it, V_0 = V_1 - 0.5 m/s
    and P_0 = 0; F is :func:`weibull_cdf`. Availability 100 %.

    References
    ----------
    .. [1] IEC 61400-12-1:2017, sec. 9.3.
    """
    if (mean_wind_m_s is None) == (weibull_a_m_s is None):
        raise InputError("give exactly one of mean_wind_m_s and weibull_a_m_s", key="aep")
    for name, value in (("mean_wind_m_s", mean_wind_m_s), ("weibull_a_m_s", weibull_a_m_s)):
        if value is not None and not (isinstance(value, (int, float)) and math.isfinite(value)
                                      and 0 < value <= 100):
            raise InputError("must be a number in (0, 100] m/s", key=name, value=value)
    if not (isinstance(weibull_k, (int, float)) and math.isfinite(weibull_k)
            and 0.5 <= weibull_k <= 10):
        raise InputError("must be a number in [0.5, 10]", key="weibull_k", value=weibull_k)
    if "wind_speed_m_s" not in curve or power_column not in curve:
        raise InputError(f"the curve needs columns wind_speed_m_s and {power_column}",
                         key="aep", show_value=False)
    order = np.argsort(curve["wind_speed_m_s"].to_numpy(), kind="stable")
    V = curve["wind_speed_m_s"].to_numpy(dtype=float)[order]
    P = curve[power_column].to_numpy(dtype=float)[order]
    if V.size == 0 or np.any(np.diff(V) <= 0) or not np.all(np.isfinite(P)):
        raise InputError("the curve's wind speeds must be distinct and its powers finite",
                         key="aep", show_value=False)
    A = weibull_a_m_s if weibull_a_m_s is not None else weibull_scale(mean_wind_m_s, weibull_k)
    v_all = bin_wind_speeds(V)
    p_all = np.concatenate([[0.0], P])
    F = weibull_cdf(v_all, weibull_k=weibull_k, weibull_a_m_s=A)
    energy_Wh = bin_energy_Wh(F[:-1], F[1:], p_all[:-1], p_all[1:])
    rated = rated_power_W if rated_power_W is not None else curve.attrs.get("rated_power_W")
    if rated is None or not rated > 0:
        raise InputError("the rated power is not known: give rated_power_W", key="aep")
    total = float(energy_Wh.sum())
    if total < 0 and not allow_negative:
        raise InputError(f"the power curve's AEP is {total / 1e6:.6g} MWh, below zero (mean "
                         f"wind {mean_wind_m_s if mean_wind_m_s is not None else A:g} m/s"
                         f"{'' if mean_wind_m_s is not None else ' Weibull scale'}): the "
                         "rotor uses more energy motoring than it delivers, not a turbine's "
                         "energy; allowed: a controller and site whose AEP is >= 0",
                         source=curve.attrs.get("source"),
                         key=curve.attrs.get("control_keys", power_column), show_value=False)
    bins = pd.DataFrame({"wind_speed_m_s": V, "probability": np.diff(F),
                         "mean_power_W": 0.5 * (p_all[:-1] + p_all[1:]),
                         "energy_MWh": energy_Wh / 1e6})
    mean = mean_wind_m_s if mean_wind_m_s is not None else A * gamma_function(1 + 1 / weibull_k)
    grads = _aep_gradients(curve, power_column, V, np.diff(F))
    return AepResult(total / 1e6, total / (HOURS_PER_YEAR * rated), float(mean),
                     float(weibull_k), float(A), bins, grads)


def _aep_gradients(curve: pd.DataFrame, power_column: str, V: np.ndarray,
                   probability: np.ndarray) -> dict[str, dict[str, Any]] | None:
    """d AEP / dx (MWh per unit of x) of the bin sum O5 through the curve's gradients
    (eq. O16): N_h/2 sum_i dF_i (dP_(i-1) + dP_i) / 1e6, i.e. each point's dP weighted by
    N_h (dF_i + dF_(i+1)) / 2 (dF_(N+1) = 0; P_0 = 0 does not move). ``V`` the curve's wind
    speeds sorted, ``probability`` dF_i of those bins. None when the curve has no
    gradients of ``power_column``."""
    grads = curve.attrs.get("gradients")
    if not isinstance(grads, dict) or power_column not in grads:
        return None
    at = np.asarray(curve.attrs.get("gradient_wind_speeds_m_s", ()), dtype=float)
    order = np.argsort(at, kind="stable")
    pos = np.searchsorted(at[order], V)
    found = pos < at.size
    found[found] = at[order][pos[found]] == V[found]
    if not found.all():
        raise InputError("the curve's gradients (attrs) are of other wind speeds than its "
                         "rows: make the curve again with power_curve(..., derivatives=True)",
                         key="aep", show_value=False)
    rows = order[pos]
    weight = HOURS_PER_YEAR * 0.5 * (probability + np.append(probability[1:], 0.0)) / 1e6
    out: dict[str, Any] = {}
    for var, g in grads[power_column].items():
        d = np.tensordot(weight, np.asarray(g, dtype=float)[rows], axes=1)
        out[var] = float(d) if np.ndim(d) == 0 else d
    return {"aep_MWh": out}
