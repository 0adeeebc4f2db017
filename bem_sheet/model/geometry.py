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
"""

from __future__ import annotations

import math

import numpy as np


def azimuthal_coordinates(r: np.ndarray, prebend: np.ndarray, presweep: np.ndarray,
                          precone_rad: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x_az, y_az, z_az) in m of stations at blade-axis coordinate r (m), eqs G1-G3."""
    sb, cb = math.sin(precone_rad), math.cos(precone_rad)
    x = -r * sb + prebend * cb
    z = r * cb + prebend * sb
    return x, np.asarray(presweep, dtype=float) + 0.0 * r, z


def local_cone(x_az: np.ndarray, z_az: np.ndarray) -> np.ndarray:
    """Local cone angle (rad) of each station, eq. G4: the mean of the angles of the chords
    to its neighbours, one-sided at the first and last station (a single station: the
    precone alone cannot be recovered from one point, so give two or more)."""
    n = x_az.size
    if n == 1:
        return np.zeros(1)
    seg = np.arctan2(-np.diff(x_az), np.diff(z_az))
    cone = np.empty(n)
    cone[0] = seg[0]
    cone[-1] = seg[-1]
    cone[1:-1] = 0.5 * (seg[:-1] + seg[1:])
    return cone


def arc_length(r: np.ndarray, prebend: np.ndarray, presweep: np.ndarray) -> np.ndarray:
    """Path length along the blade (m) from the first point, eq. G9."""
    step = np.sqrt(np.diff(prebend) ** 2 + np.diff(presweep) ** 2 + np.diff(r) ** 2)
    return np.concatenate([[0.0], np.cumsum(step)])


def swept_radius(tip_radius: float, precone_rad: float) -> float:
    """Radius of the disc that normalises Cp, Ct, Cq (m), eq. G10: R cos(beta)."""
    return tip_radius * math.cos(precone_rad)


__all__ = ["arc_length", "azimuthal_coordinates", "local_cone", "swept_radius"]
