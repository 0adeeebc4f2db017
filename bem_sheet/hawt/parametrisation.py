"""The blade's parametrisation for the optimiser (docs/theory.md section 11, eq. 11.1).

Chord c_k and twist theta_k at N control radii rho_k spread evenly from the first to the
last station, mapped to the stations by a cubic spline (scipy's ``CubicSpline``,
not-a-knot ends; a line for N = 2, a parabola for N = 3):

    chord(r_j) = sum_k M_jk c_k,   twist(r_j) = sum_k M_jk theta_k,

where M (stations x N) is the spline of the unit vectors, evaluated once: the spline is
linear in its values, so d stations / d controls = M exactly and the chain rule is
dF/dc = (dF/dchord) M (eq. 11.2). With N = stations, M is the identity.
:func:`blade_case` puts a blade (and optionally a tip speed ratio) into a case.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import InternalError
from ..model.case import Case


def control_radii(r_m: np.ndarray, n: int) -> np.ndarray:
    """N control radii (m) spread evenly from the first to the last station; with N equal
    to the station count, the stations themselves."""
    r_m = np.asarray(r_m, dtype=float)
    if n == r_m.size:
        return r_m.copy()
    return np.linspace(r_m[0], r_m[-1], n)


@renamed_keywords(r_ctrl="control_r_m")
def interpolation_matrix(control_r_m: np.ndarray, r_m: np.ndarray) -> np.ndarray:
    """M (stations x N): station values = M @ control values, for the not-a-knot cubic
    spline through the control radii (a line for N = 2, a parabola for N = 3), eq. 11.1.
    Built from the spline of each unit vector: exact because the spline is linear in its
    values."""
    from scipy.interpolate import CubicSpline

    r_ctrl = np.asarray(control_r_m, dtype=float)
    n = r_ctrl.size
    if n == np.size(r_m) and np.array_equal(r_ctrl, r_m):
        return np.eye(n)
    spline = CubicSpline(r_ctrl, np.eye(n), axis=0, bc_type="not-a-knot")
    return np.asarray(spline(np.asarray(r_m, dtype=float)))



def blade_case(case: Case, chord_m: np.ndarray, twist_deg: np.ndarray, tsr: float | None,
               objective: str) -> Case:
    """``case`` with the blade's chord and twist replaced (m, deg, one per station) and,
    with ``tsr``, the controller's optimal TSR (objective aep) or the rotor speed omega =
    lambda V / R (objective cp)."""
    chord = np.asarray(chord_m, dtype=float)
    twist = np.asarray(twist_deg, dtype=float)
    if not (np.all(np.isfinite(chord)) and np.all(chord > 0) and np.all(np.isfinite(twist))
            and np.all(np.abs(twist) <= 180.0)):
        raise InternalError("the optimiser stepped to a blade outside its bounds "
                            f"(chord {chord.min():.4g}..{chord.max():.4g} m, twist "
                            f"{twist.min():.4g}..{twist.max():.4g} deg)")
    out = replace(case, blade=replace(case.blade, chord_m=chord, twist_deg=twist))
    if "solver_airfoils" in case.__dict__:  # the same polars (aspect ratio held): reuse them
        out.__dict__["solver_airfoils"] = case.__dict__["solver_airfoils"]
    if tsr is not None:
        if objective == "aep":
            out = replace(out, control=replace(out.control, optimal_tsr=float(tsr)))
        else:
            op = out.operating
            out = replace(out, operating=replace(
                op, omega_rad_s=float(tsr) * op.wind_speed_m_s / out.rotor.tip_radius_m))
    return out


