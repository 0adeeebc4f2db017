"""Physical constants and unit conversions the models share, each defined once."""

from __future__ import annotations

import math

#: Betz's limit on the power coefficient of an open rotor, 16/27 (Swift eq. 3.8;
#: docs/theory.md section 1): the most power momentum theory lets a disc take from the wind.
BETZ_LIMIT = 16.0 / 27.0

#: Rotor speed conversion: omega (rad/s) = rpm x RPM_TO_RAD_S, with RPM_TO_RAD_S = pi / 30
#: (one turn is 2 pi rad, one minute 60 s).
RPM_TO_RAD_S = math.pi / 30.0

__all__ = ["BETZ_LIMIT", "RPM_TO_RAD_S"]
