"""One validator for every rotor, whatever it was read from.

Each reader (TOML case, station CSV, AeroDyn15 and ElastoDyn decks, windIO v1/v2, the
designed case; the polar readers for their tables) hands its assembled rotor and polars
here with an :class:`Origin` that says, for each value, which file it came from and under
which of that file's own keys or lines. A value out of range is one
:class:`~bem_sheet.errors.InputError` line naming that file and key, the value and the
range allowed. The ranges are physical (a chord is positive, a drag coefficient is not
negative, angles of attack lie within one turn); they are the same for every source.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.case import MAX_BLADES, MAX_TIP_RADIUS_M
from .limits import MAX_STATIONS

#: (file, key) of a value
Where = tuple[str, str]


@dataclass(frozen=True)
class Origin:
    """Where an assembled rotor's values came from, in the source's own terms.

    ``rotor`` maps a :class:`~bem_sheet.model.case.Rotor` field (``blades``,
    ``tip_radius_m``, ``hub_radius_m``) to (file, key); ``station(field, i)`` gives the
    (file, key) of station ``i``'s ``r_m``, ``chord_m``, ``twist_deg``, ``prebend_m`` or
    ``presweep_m``; ``count`` the (file, key) of the number of stations.
    """

    rotor: dict[str, Where]
    station: Callable[[str, int], Where]
    count: Where
    tip_reach: Where | None = None
    extra: dict[str, Any] = field(default_factory=dict)


def uniform_origin(src: str, keys: dict[str, str] | None = None) -> Origin:
    """The origin of a TOML case's rotor: every value under its ``[rotor]``/``[blade]`` key."""
    names = {"chord_m": "blade.chord_m", "twist_deg": "blade.twist_deg",
             "r_m": "blade.sections", "prebend_m": "rotor.prebend_tip_m",
             "presweep_m": "rotor.presweep_tip_m", **(keys or {})}
    return Origin({k: (src, f"rotor.{k}") for k in ("blades", "tip_radius_m", "hub_radius_m")},
                  lambda f, i: (src, names[f]), (src, "blade.sections"))


def _fail(where: Where, message: str, value: Any = None) -> InputError:
    src, key = where
    if value is not None:
        value = float(value) if isinstance(value, (float, np.floating)) else value
        return InputError(message, source=src, key=key, value=value)
    return InputError(message, source=src, key=key, show_value=False)


def _range(x: float, low: float, high: float, *, low_open: bool = False,
           high_open: bool = False) -> bool:
    if not math.isfinite(x):
        return False
    ok_lo = x > low if low_open else x >= low
    ok_hi = x < high if high_open else x <= high
    return ok_lo and ok_hi


def validate_rotor_scalars(blades: Any, tip: Any, hub: Any, origin: Origin) -> None:
    """The rotor's blade count, tip and hub radius (see :func:`validate_rotor`)."""
    rot = origin.rotor
    if isinstance(blades, bool) or not isinstance(blades, (int, float, np.integer)) \
            or not 1 <= blades <= MAX_BLADES or blades != int(blades):
        raise _fail(rot["blades"], f"must be a whole number in [1, {MAX_BLADES}]", blades)
    if isinstance(tip, bool) or not isinstance(tip, (int, float, np.number)) \
            or not _range(float(tip), 0.0, MAX_TIP_RADIUS_M, low_open=True):
        raise _fail(rot["tip_radius_m"], f"must be a number in (0, {MAX_TIP_RADIUS_M:g}] m",
                    tip)
    if isinstance(hub, bool) or not isinstance(hub, (int, float, np.number)) \
            or not _range(float(hub), 0.0, float(tip), high_open=True):
        raise _fail(rot["hub_radius_m"], f"must be a number in [0, {float(tip):g}) m (below "
                    "the tip radius)", hub)


def validate_rotor(blades: int, tip: float, hub: float, r: np.ndarray, chord: np.ndarray,
                   twist: np.ndarray, prebend: np.ndarray | None, presweep: np.ndarray | None,
                   origin: Origin) -> None:
    """Check an assembled rotor and blade against the physical ranges; the first value out
    of range raises, naming its file and key (see :class:`Origin`).

    Ranges: blades in [1, MAX_BLADES]; tip radius in (0, MAX_TIP_RADIUS_M] m; hub radius in
    [0, tip); 1 to MAX_STATIONS stations with radii rising strictly inside (hub, tip);
    chords in (0, MAX_TIP_RADIUS_M] m; twist in [-180, 180] deg; prebend and presweep within +-tip; for a
    deck (``origin.tip_reach``), the last node within 0.1 % of the span of the tip.
    """
    validate_rotor_scalars(blades, tip, hub, origin)
    n = int(np.size(r))
    if not 1 <= n <= MAX_STATIONS:
        raise _fail(origin.count, f"gives {n} blade stations; allowed: 1 to {MAX_STATIONS}")
    for i in range(n):
        if not _range(float(r[i]), hub, tip, low_open=True, high_open=True):
            raise _fail(origin.station("r_m", i), f"the radius must lie between the hub "
                        f"({hub:g} m) and the tip ({tip:g} m)", float(r[i]))
        if i and not r[i] > r[i - 1]:
            raise _fail(origin.station("r_m", i), f"radii must increase (previous station "
                        f"{float(r[i - 1]):g} m)", float(r[i]))
        if not _range(float(chord[i]), 0.0, MAX_TIP_RADIUS_M, low_open=True):
            raise _fail(origin.station("chord_m", i), "the chord must be in "
                        f"(0, {MAX_TIP_RADIUS_M:g}] m", float(chord[i]))
        if not _range(float(twist[i]), -180.0, 180.0):
            raise _fail(origin.station("twist_deg", i), "the twist must be in [-180, 180] deg",
                        float(twist[i]))
        for name, arr in (("prebend_m", prebend), ("presweep_m", presweep)):
            if arr is not None and not _range(float(arr[i]), -tip, tip):
                raise _fail(origin.station(name, i), f"must be in [-{tip:g}, {tip:g}] m",
                            float(arr[i]))
    if origin.tip_reach is not None and n:
        last = float(r[-1]) if "last_node_r_m" not in origin.extra else \
            float(origin.extra["last_node_r_m"])
        if last < tip - 1e-3 * (tip - hub):
            raise _fail(origin.tip_reach, f"the blade nodes stop at r = {last:.6g} m, short of "
                        f"the tip radius {tip:g} m: the last node must reach the tip (within "
                        "0.1 % of the span)")


def validate_polar(alpha_deg: np.ndarray, cl: np.ndarray, cd: np.ndarray,
                   where: Callable[[str, int], Where], *, reynolds: float | None = None,
                   reynolds_where: Where | None = None) -> None:
    """Check a polar table as read: angles finite, within [-180, 180] deg and rising; C_L
    finite; C_D finite and >= 0; Re > 0 when given. ``where(column, row)`` names a value
    (columns ``alpha``, ``cl``, ``cd``)."""
    a, l, d = (np.asarray(x, dtype=float) for x in (alpha_deg, cl, cd))
    for k in range(a.size):
        if not _range(float(a[k]), -180.0 - 1e-9, 180.0 + 1e-9):
            raise _fail(where("alpha", k), "the angle of attack must be in [-180, 180] deg",
                        float(a[k]))
        if k and not a[k] > a[k - 1]:
            raise _fail(where("alpha", k), "angles of attack must increase", float(a[k]))
        if not math.isfinite(float(l[k])):
            raise _fail(where("cl", k), "C_L must be a finite number", float(l[k]))
        if not (math.isfinite(float(d[k])) and d[k] >= 0.0):
            raise _fail(where("cd", k), "C_D must be a finite number >= 0 (drag never "
                        "pushes a blade forward)", float(d[k]))
    if reynolds is not None and not _range(float(reynolds), 0.0, math.inf, low_open=True):
        raise _fail(reynolds_where or where("re", 0), "the Reynolds number must be > 0",
                    reynolds)
