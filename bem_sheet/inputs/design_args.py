"""The design command's inputs checked (:func:`bem_sheet.api.design_rotor`): the arguments
before the design, and the designed rotor after it (through the one validator,
:func:`~bem_sheet.inputs.validate.validate_rotor`), each error naming the command-line
option it came from.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.case import DESIGN_METHODS, MAX_TIP_SPEED_RATIO
from .validate import MAX_TIP_RADIUS_M, Origin, validate_rotor

if TYPE_CHECKING:
    from ..hawt.design import RotorDesign


@renamed_keywords(R="tip_radius_m", lam="design_tsr", hub="hub_radius_m", cl="cl_design",
                  alpha="alpha_design_deg", max_chord="max_chord_m", pitch="pitch_deg")
def check_design_args(blades: Any, tip_radius_m: Any, design_tsr: Any, sections: Any,
                      hub_radius_m: Any, method: Any, cl_design: Any, alpha_design_deg: Any,
                      max_chord_m: Any, pitch_deg: Any) -> None:
    """Refuse a design input out of range (one InputError, keyed by its command-line
    option): blades, tip radius (m), design tip speed ratio, sections, hub radius (m),
    method, design C_L and angle of attack (deg, both or neither), max chord (m), pitch
    (deg); the names of :func:`bem_sheet.api.design_rotor`."""
    R, lam, hub, cl = tip_radius_m, design_tsr, hub_radius_m, cl_design
    alpha, max_chord, pitch = alpha_design_deg, max_chord_m, pitch_deg
    def num(v: Any) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)

    if isinstance(blades, bool) or not isinstance(blades, int) or not 1 <= blades <= 20:
        raise InputError("must be a whole number in [1, 20]", key="--blades", value=blades)
    if not (num(R) and 0 < R <= MAX_TIP_RADIUS_M):
        raise InputError(f"must be a number in (0, {MAX_TIP_RADIUS_M:g}] (m)", key="--radius",
                         value=R)
    if not (num(lam) and 0 < lam <= MAX_TIP_SPEED_RATIO):
        raise InputError(f"must be a number in (0, {MAX_TIP_SPEED_RATIO:g}]", key="--tsr",
                         value=lam)
    if isinstance(sections, bool) or not isinstance(sections, int) or not 1 <= sections <= 1000:
        raise InputError("must be a whole number in [1, 1000]", key="--sections", value=sections)
    if not (num(hub) and 0 <= hub < R):
        raise InputError(f"must be a number in [0, {R:g}) m (below the tip radius)",
                         key="--hub-radius", value=hub)
    if method not in DESIGN_METHODS:
        raise InputError(f"must be one of: {', '.join(DESIGN_METHODS)}", key="--method", value=method)
    if (cl is None) != (alpha is None):
        raise InputError("give both --cl and --alpha, or neither (then the airfoil's maximum "
                         "CL/CD is used)", key="--cl", show_value=False)
    if cl is not None and not (num(cl) and 0 < cl <= 3):
        raise InputError("must be a number in (0, 3]", key="--cl", value=cl)
    if alpha is not None and not (num(alpha) and -30 <= alpha <= 30):
        raise InputError("must be a number in [-30, 30] deg", key="--alpha", value=alpha)
    if max_chord is not None and not (num(max_chord) and max_chord > 0):
        raise InputError("must be a number > 0 (m)", key="--max-chord", value=max_chord)
    if not (num(pitch) and -90 <= pitch <= 90):
        raise InputError("must be a number in [-90, 90] deg", key="--pitch", value=pitch)


def check_designed_rotor(design: RotorDesign) -> None:
    """The designed rotor through the one validator (its stations' chord and twist, the
    rotor's radii), each value's origin the design option it came from."""
    c = design.case
    blade = c.blade
    B, R, hub = c.rotor.blades, c.rotor.tip_radius_m, c.rotor.hub_radius_m
    keys = {"r_m": "--sections", "chord_m": "chord (from --cl, --airfoil, --tsr)",
            "twist_deg": "twist (from --alpha, --pitch, --tsr)", "prebend_m": "",
            "presweep_m": ""}
    validate_rotor(B, R, hub, blade.r_m, blade.chord_m, blade.twist_deg, None, None,
                   Origin({"blades": ("design", "--blades"), "tip_radius_m": ("design", "--radius"),
                           "hub_radius_m": ("design", "--hub-radius")},
                          lambda f, i: ("design", f"station {i + 1}: {keys[f]}"),
                          ("design", "--sections")))
