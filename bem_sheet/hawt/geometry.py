"""The wind a coned, tilted, yawed rotor's elements meet: shear, yaw and tilt (docs/theory.md
section 7; CCBlade's formulation, Ning 2014 and the CCBlade documentation). The stations'
coordinates (G1-G4), path length (G9) and swept radius (G10) are pure coordinate
transforms of the case, in :mod:`bem_sheet.model.geometry`.

The height of a station above the hub, at azimuth psi (0 = blade up) and shaft tilt
Theta, sets the sheared wind, a power law with exponent alpha at hub height H::

    h = (y_az sin psi + z_az cos psi) cos Theta - x_az sin Theta      (G5)
    V = V_hub (1 + h / H)^alpha                                       (G6)

The wind is rotated through yaw gamma, tilt, azimuth and cone into the blade frame, and
the rotation adds its own velocity::

    V_x = V [(cos gamma sin Theta cos psi + sin gamma sin psi) sin cone
             + cos gamma cos Theta cos cone] - Omega y_az sin cone    (G7)
    V_y = V (cos gamma sin Theta sin psi - sin gamma cos psi) + Omega z_az   (G8)

V_x (normal to the rotor plane of the element) replaces V and V_y replaces Omega r in
the element equations: tan phi = V_x (1 - a) / (V_y (1 + a')). The loads per unit length
are projected to the shaft, thrust N' cos(cone) and torque T' z_az, integrated over the
path length along the blade (G9) by the trapezoid rule from the hub (r = R_hub,
p = q = 0) to the tip, the loads zero at both ends, and averaged over the azimuth sectors.
As in CCBlade, the cone that projects the thrust is eq. G4 over the stations *with* the
hub and tip points, so it differs from the cone of the velocities (G4 over the stations
alone) at the first and last station. Cp, Ct and Cq are normalised with the swept radius (G10).

With every term zero, V_x = V, V_y = Omega r, cone = 0, z_az = r and s = r - R_hub:
the flat rotor of sections 1 to 3, to the last digit.
"""

from __future__ import annotations

import math

import numpy as np

from .renamed import renamed_keywords


def sector_azimuths(sectors: int) -> np.ndarray:
    """Azimuth of each sector (rad): 0, 2 pi / n, ... (blade up at 0)."""
    return 2.0 * np.pi * np.arange(sectors) / sectors


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s", azimuth="azimuth_rad",
                  hub_height="hub_height_m")
def wind_components(x_az: np.ndarray, y_az: np.ndarray, z_az: np.ndarray, cone: np.ndarray,
                    wind_speed_m_s: np.ndarray, omega_rad_s: np.ndarray,
                    azimuth_rad: np.ndarray, *, tilt_rad: float = 0.0, yaw_rad: float = 0.0,
                    hub_height_m: float | None = None,
                    shear_exponent: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Velocities normal (V_x) and tangential (V_y) to each element in m/s, eqs G5-G8.

    Station arrays (x_az, y_az, z_az in m, cone in rad) broadcast against the
    operating-point arrays (``wind_speed_m_s`` at hub height in m/s, ``omega_rad_s`` in
    rad/s) and ``azimuth_rad`` (rad); the caller shapes them, e.g. (points, sectors,
    stations). ``hub_height_m`` (m) is needed with a shear exponent.
    """
    wind_speed, omega, azimuth, hub_height = wind_speed_m_s, omega_rad_s, azimuth_rad, \
        hub_height_m
    sa, ca = np.sin(azimuth), np.cos(azimuth)
    st, ct = math.sin(tilt_rad), math.cos(tilt_rad)
    sy, cy = math.sin(yaw_rad), math.cos(yaw_rad)
    sc, cc = np.sin(cone), np.cos(cone)
    V = wind_speed
    if shear_exponent != 0.0:
        height = (y_az * sa + z_az * ca) * ct - x_az * st
        V = wind_speed * (1.0 + height / hub_height) ** shear_exponent
    if tilt_rad == 0.0 and yaw_rad == 0.0:
        vx = V * cc  # eq. G7 with gamma = Theta = 0 (the same number, fewer rounding steps)
        vy = np.zeros_like(vx)
    else:
        vx = V * ((cy * st * ca + sy * sa) * sc + cy * ct * cc)
        vy = V * (cy * st * sa - sy * ca)
    vx = vx - omega * y_az * sc
    vy = vy + omega * z_az
    return vx, vy
