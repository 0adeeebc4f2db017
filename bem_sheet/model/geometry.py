"""Where a blade's stations are: coordinates in the azimuthal frame, local cone, path
length along the blade and the swept radius (docs/theory.md section 7; CCBlade's
formulation, Ning 2014 and the CCBlade documentation). Pure coordinate transforms of a
case's geometry; the flow they meet (shear, yaw, tilt: eqs G5-G8) is
:mod:`bem_sheet.hawt.geometry`.

Coordinates, per blade, in the azimuthal frame (x downwind along the shaft, z along the
undeflected blade, y completing the frame), for stations at blade-axis coordinate r with
prebend p (out of plane, positive downwind) and presweep s (in plane)::

    x_az = -r sin(beta) + p cos(beta)            (G1)
    z_az =  r cos(beta) + p sin(beta)            (G2)
    y_az =  s                                    (G3)

with beta the precone. The local cone angle of each station is the slope of (x_az, z_az)
along the blade, the mean of the two neighbouring chords' angles (one-sided at the ends)::

    cone_i = atan2(-(x_az,i+1 - x_az,i), z_az,i+1 - z_az,i)           (G4)

The loads are integrated over the path length along the blade::

    s_i = s_(i-1) + sqrt((r_i - r_(i-1))^2 + (p_i - p_(i-1))^2 + (q_i - q_(i-1))^2)   (G9)

(q the presweep). Cp, Ct and Cq are normalised with the disc of radius

    R_swept = R cos(beta)                                              (G10)

as the current CCBlade does (WISDEM 3.x, ccblade.py: "the most common [definition] across
commercial aeroelastic solvers"); Ning's 2014 code (docs/theory.md section 7)
added p_tip sin(beta). bem_sheet follows the current CCBlade so that the numbers compare.

Each equation is written once, for numpy arrays and for the forward-mode numbers of
:mod:`bem_sheet.numerics.dual` alike (any argument may be a
:class:`~bem_sheet.numerics.dual.Dual`): the solver evaluates these functions on floats, and
the gradients (:mod:`bem_sheet.hawt.gradient_geometry`, :mod:`bem_sheet.hawt.gradient_forward`)
differentiate the same functions on duals.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..equations import equation_registry
from ..numerics.dual import Dual, concatenate, cumsum, differences, sin_cos
from ..numerics.quadrature import element_widths, trapezoid_weights

#: The geometry's equations that carry a spreadsheet formula, by name.
GEOMETRY_EQUATIONS: dict[str, Any] = {}
_equation = equation_registry(GEOMETRY_EQUATIONS)

def azimuthal_coordinates(r: Any, prebend: Any, presweep: Any, precone_rad: Any
                          ) -> tuple[Any, Any, Any]:
    """(x_az, y_az, z_az) in m of stations at blade-axis coordinate ``r`` (m), eqs G1-G3.

    Parameters
    ----------
    r, prebend, presweep : array_like or Dual
        Blade-axis coordinate, prebend (out of plane, positive downwind) and presweep (in
        plane) of each station (m).
    precone_rad : float or Dual
        The precone beta (rad).

    Returns
    -------
    tuple
        x_az, y_az, z_az (m), each shaped as ``r``; arrays or duals as the inputs are.
    """
    sb, cb = sin_cos(precone_rad)
    x = -r * sb + prebend * cb  # G1
    z = r * cb + prebend * sb  # G2
    y = (presweep if isinstance(presweep, Dual) else np.asarray(presweep, dtype=float)) + 0.0 * r
    return x, y, z  # (G3: y = presweep)


def local_cone(x_az: Any, z_az: Any) -> Any:
    """Local cone angle (rad) of each station, eq. G4: the mean of the angles of the chords
    to its neighbours, one-sided at the first and last station (a single station: the
    precone alone cannot be recovered from one point, so give two or more).

    ``x_az``, ``z_az`` (m): 1-D arrays or duals (eqs G1-G2); the result is of their kind."""
    if x_az.size == 1:
        return np.zeros(1) + 0.0 * x_az
    seg = np.arctan2(-differences(x_az), differences(z_az))
    return concatenate([seg[:1], 0.5 * (seg[:-1] + seg[1:]), seg[-1:]])


def arc_length(r: Any, prebend: Any, presweep: Any) -> Any:
    """Path length along the blade (m) from the first point, eq. G9, of points at
    blade-axis coordinate ``r`` with ``prebend`` and ``presweep`` (m; arrays or duals)."""
    step = np.sqrt(differences(prebend) ** 2 + differences(presweep) ** 2
                   + differences(r) ** 2)
    return concatenate([0.0, cumsum(step)])


@_equation(lambda tip_radius, precone_deg: f"{tip_radius}*COS(RADIANS({precone_deg}))",
           "eq. G10")
def swept_radius(tip_radius: Any, precone_rad: Any) -> Any:
    """Radius of the disc that normalises Cp, Ct, Cq (m), eq. G10: R cos(beta), of the tip
    radius (m) and precone (rad), floats or duals. ``formula(tip_radius, precone_deg)`` takes
    the precone's cell in degrees (BEM.Refined's and the Jacobian sheet's CP)."""
    return tip_radius * sin_cos(precone_rad)[1]


def station_geometry(r: Any, prebend: Any, presweep: Any, precone_rad: Any, hub_radius: Any,
                     tip_radius: Any, prebend_tip: Any = 0.0, presweep_tip: Any = 0.0
                     ) -> dict[str, Any]:
    """The coordinates and cones of a blade's stations, eqs G1-G4.

    Parameters
    ----------
    r, prebend, presweep : array_like or Dual
        Each station's blade-axis coordinate, prebend and presweep (m).
    precone_rad : float or Dual
        The precone (rad).
    hub_radius, tip_radius : float or Dual
        The blade's end points on its axis (m), where the prebend and presweep are 0 (hub)
        and ``prebend_tip``, ``presweep_tip`` (tip, m).

    Returns
    -------
    dict
        ``x_az``, ``y_az``, ``z_az`` (m, G1-G3), ``cone`` (rad, G4 over the stations: the
        cone of the velocities) and ``thrust_cone`` (rad, G4 over the stations with the hub
        and tip points added, as CCBlade: the cone that projects the thrust).
    """
    x, y, z = azimuthal_coordinates(r, prebend, presweep, precone_rad)
    out = {"x_az": x, "y_az": y, "z_az": z, "cone": local_cone(x, z)}
    xf, _, zf = azimuthal_coordinates(concatenate([hub_radius, r, tip_radius]),
                                      concatenate([0.0, prebend, prebend_tip]),
                                      concatenate([0.0, presweep, presweep_tip]), precone_rad)
    out["thrust_cone"] = local_cone(xf, zf)[1:-1]
    return out


def span_weights(integration: str, r: Any, hub_radius: Any, tip_radius: Any,
                 prebend: Any = None, presweep: Any = None, prebend_tip: Any = 0.0,
                 presweep_tip: Any = 0.0) -> Any:
    """The stations' integration weights (m): the midpoint rule's element widths or the
    trapezoid rule's weights (``integration`` "midpoint" or "trapezoid",
    :mod:`bem_sheet.numerics.quadrature`), along the blade axis from ``hub_radius`` to
    ``tip_radius`` on a straight blade, along the path length (eq. G9) on a prebent or
    preswept one (``prebend``, ``presweep`` per station, None for none; the hub end at
    prebend 0, the tip at ``prebend_tip``, ``presweep_tip``, as CCBlade). Every length in
    m; arrays or duals."""
    weigh = trapezoid_weights if integration == "trapezoid" else element_widths
    if prebend is None and presweep is None:
        return weigh(r, hub_radius, tip_radius)
    zeros = np.zeros(np.shape(r))
    s = arc_length(concatenate([hub_radius, r, tip_radius]),
                   concatenate([0.0, zeros if prebend is None else prebend, prebend_tip]),
                   concatenate([0.0, zeros if presweep is None else presweep, presweep_tip]))
    return weigh(s[1:-1], 0.0, s[-1:] if isinstance(s, Dual) else float(s[-1]))


__all__ = ["arc_length", "azimuthal_coordinates", "local_cone", "span_weights",
           "station_geometry", "swept_radius"]
