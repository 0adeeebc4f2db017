"""The drivetrain between the rotor and the grid (docs/theory.md section 6): its efficiency,
the electrical power it delivers and that power's slope in the aerodynamic power (eq. O13).

A constant ``drivetrain_efficiency``, or WISDEM's drivetrain-loss model (``drivetrain_losses``
= (c, l, q): eta = 1 - (c/P + l + q P) in the power relative to rated; WISDEM
``rotor_power.compute_P_and_eff``).

References
----------
.. [1] NREL WISDEM, ``wisdem/rotorse/rotor_power.py`` (``compute_P_and_eff``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..model.case import Control

#: WISDEM's floor on the drivetrain efficiency of ``drivetrain_losses`` (rotor_power.py:
#: eff = max(eff, 1e-3)), where c/P exceeds 1 at small power.
MIN_EFFICIENCY = 1e-3


def drivetrain_efficiency(ctrl: Control, power_W: Any) -> np.ndarray:
    """The drivetrain efficiency at aerodynamic power ``power_W`` (W): the constant
    ``drivetrain_efficiency``, or with ``drivetrain_losses`` = (c, l, q) WISDEM's
    (rotor_power.compute_P_and_eff) eta = 1 - (c/P + l + q P), P = min(|P_aero|/P_rated, 1)
    (P_rated the rated power; |.| for a motoring rotor, and at most 1, as WISDEM's smoothed
    abs and min do, without the smoothing), at least :data:`MIN_EFFICIENCY`."""
    P = np.asarray(power_W, dtype=float)
    if ctrl.drivetrain_losses is None:
        return np.full(P.shape, ctrl.drivetrain_efficiency)
    c, l, q = ctrl.drivetrain_losses
    Pb = np.minimum(np.abs(P) / ctrl.rated_power_W, 1.0)
    with np.errstate(divide="ignore"):
        eta = 1.0 - (c / Pb + l + q * Pb)
    return np.maximum(eta, MIN_EFFICIENCY)


def electrical_power(ctrl: Control, power_W: Any) -> np.ndarray:
    """Electrical power (W) from aerodynamic power (W): eta P where the rotor generates
    (P >= 0), P / eta where it motors (P < 0: the generator draws P / eta from the grid to
    supply P at the shaft), eta from :func:`drivetrain_efficiency`."""
    P = np.asarray(power_W, dtype=float)
    eta = drivetrain_efficiency(ctrl, P)
    return np.where(P >= 0, eta * P, P / eta)


def at_rated(ctrl: Control) -> Control:
    """The controller with ``drivetrain_efficiency`` the efficiency at rated power (with
    ``drivetrain_losses``: 1 - (c + l + q), constant wherever P_aero >= P_rated, so in
    region 3 and at the rated wind speed) and no ``drivetrain_losses``."""
    if ctrl.drivetrain_losses is None:
        return ctrl
    return replace(ctrl, drivetrain_efficiency=1.0 - sum(ctrl.drivetrain_losses),
                   drivetrain_losses=None)


def electrical_power_slope(ctrl: Control, power_W: Any) -> np.ndarray:
    """d P_el / d P_aero of :func:`electrical_power` (eq. O13): eta for a constant
    efficiency (1/eta motoring); with ``drivetrain_losses`` (c, l, q), where
    eta = 1 - (c/p + l + q p), p = |P|/P_rated < 1 and eta above its floor:
    d(eta P)/dP = 1 - l - 2 q p generating, 1/eta + P eta'/eta^2 motoring (eta' = d eta/d|P|
    = (c/p^2 - q)/P_rated); eta itself where eta is constant (p >= 1, or at the floor)."""
    P = np.asarray(power_W, dtype=float)
    eta = drivetrain_efficiency(ctrl, P)
    if ctrl.drivetrain_losses is None:
        return np.where(P >= 0, eta, 1.0 / eta)
    c, _, q = ctrl.drivetrain_losses
    rated = ctrl.rated_power_W
    p = np.minimum(np.abs(P) / rated, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        raw = 1.0 - (c / p + ctrl.drivetrain_losses[1] + q * p)
        varies = (np.abs(P) < rated) & (raw > MIN_EFFICIENCY)
        d_eta = np.where(varies, (c / p ** 2 - q) / rated, 0.0)
        slope = np.where(P >= 0, eta + P * d_eta, 1.0 / eta + P * d_eta / eta ** 2)
    return np.where(np.isfinite(slope), slope, 0.0)
