"""Sanity checks of the physics' answers: a power coefficient past Betz's limit is a bug,
and a controller whose power curve never rises above zero is a mistake in its settings.
The physics (:mod:`bem_sheet.hawt`) calls them on its results."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError, InternalError
from .constants import BETZ_LIMIT


def check_betz(cp: Any, case_name: str) -> None:
    """An internal error when any power coefficient exceeds Betz's limit 16/27: the BEM's
    momentum balance cannot give one, so such a number is a bug, never an answer."""
    arr = np.asarray(cp, dtype=float)
    bad = np.isfinite(arr) & (arr > BETZ_LIMIT * (1.0 + 1e-9))
    if bad.any():
        raise InternalError(f"{case_name}: a power coefficient of {float(arr[bad][0]):.6g} "
                            f"exceeds Betz's limit 16/27 = {BETZ_LIMIT:.6f}; this is a bug")


def check_power_curve(power_W: Any, parked: Any, src: str, keys: str) -> None:
    """Refuse a controller whose power curve is negative or zero at every wind speed it
    operates at: the rotor never delivers power (fine pitch near feather, a rated power or
    rotor speeds the blade cannot reach). ``power_W`` the electrical power per bin,
    ``parked`` True where the turbine is parked; ``keys`` names the controller keys. A
    single running bin is not judged (one wind speed near cut-in may lose power)."""
    p = np.asarray(power_W, dtype=float)
    running = ~np.asarray(parked, dtype=bool)
    if running.sum() > 1 and not np.any(p[running] > 0):
        raise InputError(f"the power curve is negative or zero at every wind speed "
                         f"(largest {float(np.nanmax(p[running])):.6g} W): the rotor never "
                         f"delivers power with these settings; allowed: a controller whose "
                         f"curve is positive somewhere", source=src, key=keys,
                         show_value=False)


__all__ = ["check_betz", "check_power_curve"]
