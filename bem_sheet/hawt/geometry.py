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

Each equation is written once, for numpy arrays and for the forward-mode numbers of
:mod:`bem_sheet.numerics.dual` alike: the solver (:func:`bem_sheet.hawt.problem.build_problem`)
evaluates these functions on floats, and the gradients
(:func:`bem_sheet.hawt.gradient_geometry.geometry_duals`,
:func:`bem_sheet.hawt.gradient_forward.forward_gradients`) on duals seeded in the geometry.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..numerics.dual import is_dual, sin_cos


def sector_azimuths(sectors: int) -> np.ndarray:
    """Azimuth of each sector (rad): 0, 2 pi / n, ... (blade up at 0)."""
    return 2.0 * np.pi * np.arange(sectors) / sectors


def radial_wind_factor(azimuth_rad: Any, tilt_rad: Any, yaw_rad: Any) -> Any:
    """cos gamma sin Theta cos psi + sin gamma sin psi (-): eq. G7's factor of sin(cone), the
    wind's component along the undeflected blade per unit wind at azimuth psi (eq. 9.12's
    V_r / V), of the azimuth ``azimuth_rad``, tilt Theta and yaw gamma (rad; arrays or
    duals)."""
    sa, ca = np.sin(azimuth_rad), np.cos(azimuth_rad)
    st, _ = sin_cos(tilt_rad)
    sy, cy = sin_cos(yaw_rad)
    return cy * st * ca + sy * sa


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s", azimuth="azimuth_rad",
                  hub_height="hub_height_m")
def wind_components(x_az: Any, y_az: Any, z_az: Any, cone: Any, wind_speed_m_s: Any,
                    omega_rad_s: Any, azimuth_rad: Any, *, tilt_rad: Any = 0.0,
                    yaw_rad: Any = 0.0, hub_height_m: float | None = None,
                    shear_exponent: Any = 0.0) -> tuple[Any, Any]:
    """Velocities normal (V_x) and tangential (V_y) to each element in m/s, eqs G5-G8.

    Parameters
    ----------
    x_az, y_az, z_az : array_like or Dual
        The stations' coordinates (m), eqs G1-G3.
    cone : array_like or Dual
        The stations' local cone (rad), eq. G4.
    wind_speed_m_s, omega_rad_s : array_like or Dual
        The wind speed at hub height (m/s) and the rotor speed (rad/s).
    azimuth_rad : array_like
        The blade's azimuth (rad, 0 = blade up).
    tilt_rad, yaw_rad : float or Dual
        Shaft tilt Theta and yaw gamma (rad).
    hub_height_m : float, optional
        The hub height H (m), needed with a shear exponent.
    shear_exponent : float or Dual
        The power law's exponent alpha (-), eq. G6.

    Returns
    -------
    tuple
        (V_x, V_y) in m/s. The station arrays broadcast against the operating-point arrays
        and the azimuths; the caller shapes them, e.g. (points, sectors, stations). Arrays
        or duals, as the inputs are: the gradients differentiate this function on duals.
    """
    wind_speed, omega, azimuth = wind_speed_m_s, omega_rad_s, azimuth_rad
    sa, ca = np.sin(azimuth), np.cos(azimuth)
    st, ct = sin_cos(tilt_rad)
    sy, cy = sin_cos(yaw_rad)
    sc, cc = np.sin(cone), np.cos(cone)
    V = wind_speed
    if is_dual(shear_exponent) or shear_exponent != 0.0:
        if hub_height_m is None:
            raise ValueError("a shear exponent needs hub_height_m")
        height = (y_az * sa + z_az * ca) * ct - x_az * st  # G5
        V = wind_speed * (1.0 + height / hub_height_m) ** shear_exponent  # G6
    if not (is_dual(tilt_rad) or is_dual(yaw_rad)) and tilt_rad == 0.0 and yaw_rad == 0.0:
        vx = V * cc  # eq. G7 with gamma = Theta = 0 (the same number, fewer rounding steps)
        vy = 0.0 * vx if is_dual(vx) else np.zeros_like(vx)
    else:
        vx = V * (radial_wind_factor(azimuth, tilt_rad, yaw_rad) * sc + cy * ct * cc)  # G7
        vy = V * (cy * st * sa - sy * ca)  # G8
    vx = vx - omega * y_az * sc
    vy = vy + omega * z_az
    return vx, vy


def velocity_coefficients(x_az: Any, y_az: Any, z_az: Any, cone: Any, azimuth_rad: Any, *,
                          tilt_rad: Any = 0.0, yaw_rad: Any = 0.0,
                          hub_height_m: float | None = None, shear_exponent: Any = 0.0
                          ) -> tuple[Any, Any, Any, Any]:
    """(A, B, C, Z) with V_x = V A - Omega B and V_y = V C + Omega Z (eqs G7-G8, linear in the
    hub's wind speed V and the rotor speed Omega): :func:`wind_components` at unit wind
    without rotation (V_x = A, V_y = C) and at unit rotation without wind (V_x = -B,
    V_y = Z), exactly (the unit factors and the zero terms round nothing). Arguments as
    :func:`wind_components`'; A, C (-), B, Z (m); arrays or duals."""
    kw = {"tilt_rad": tilt_rad, "yaw_rad": yaw_rad, "hub_height_m": hub_height_m,
          "shear_exponent": shear_exponent}
    A, C = wind_components(x_az, y_az, z_az, cone, 1.0, 0.0, azimuth_rad, **kw)
    minus_B, Z = wind_components(x_az, y_az, z_az, cone, 0.0, 1.0, azimuth_rad, **kw)
    return A, -minus_B, C, Z
