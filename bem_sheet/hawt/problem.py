"""The element problem of a case and the rotor totals: the pieces the pandas API
(:mod:`bem_sheet.hawt.rotor`, which re-exports them) and the gradients
(:mod:`bem_sheet.hawt.gradients`) share, kept here so that neither imports the other.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.case import Case
from ..model.checks import check_betz
from ..model.geometry import span_weights
from .element import section_loads_per_span
from .geometry import sector_azimuths, wind_components
from .kernel import ElementProblem, Switches
from .rotor_coefficients import power_coefficient, thrust_coefficient, torque_coefficient
from .skew import inflow_skew

#: Elements solved per chunk (point_loads): about 20,000 keeps each array near 160 kB.
CHUNK_ELEMENTS = 20_000


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s")
def build_problem(case: Case, wind_speed_m_s: np.ndarray, omega_rad_s: np.ndarray,
                  pitch_deg: np.ndarray) -> ElementProblem:
    """The elements of ``case`` at each operating point (and azimuth sector), flattened
    point-major, then sector, then element: one array entry per (point, sector, element).
    ``wind_speed_m_s`` (m/s), ``omega_rad_s`` (rad/s) and ``pitch_deg`` (deg): one per point."""
    wind_speed = np.atleast_1d(np.asarray(wind_speed_m_s, dtype=float))
    omega = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    pitch_deg = np.atleast_1d(np.asarray(pitch_deg, dtype=float))
    n_op = wind_speed.size
    b = case.blade
    n_el = b.sections
    n_sec = case.sectors

    def per_element(x: np.ndarray) -> np.ndarray:
        return np.tile(x, n_op * n_sec)

    def per_point(x: np.ndarray) -> np.ndarray:
        return np.repeat(x, n_sec * n_el)

    if case.flat and n_sec == 1:
        vx = per_point(wind_speed)
        vy = per_point(omega) * per_element(b.r_m)
    else:
        vx, vy = element_velocities(case, wind_speed, omega)
    m = case.model
    switches = Switches(m.tangential_induction, m.tip_loss, m.hub_loss, m.high_induction,
                        m.stall_delay, inflow_skew(case.operating.yaw_deg, case.rotor.tilt_deg)
                        if m.skew_momentum else 0.0, m.root_choice)
    return ElementProblem(
        r=per_element(b.r_m), chord=per_element(b.chord_m), twist_deg=per_element(b.twist_deg),
        airfoil_index=per_element(b.airfoil_index), pitch_deg=per_point(pitch_deg),
        wind_speed=per_point(wind_speed), omega=per_point(omega), blades=case.rotor.blades,
        tip_radius=case.rotor.tip_radius_m, hub_radius=case.rotor.hub_radius_m,
        airfoils=case.solver_airfoils, switches=switches, vx=vx, vy=vy)


@renamed_keywords(wind_speed="wind_speed_m_s", omega="omega_rad_s")
def element_velocities(case: Case, wind_speed_m_s: np.ndarray,
                       omega_rad_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """V_x and V_y (m/s) of every (point, sector, element), eqs G5-G8, flattened, at the
    points' wind speeds ``wind_speed_m_s`` (m/s, at hub height) and rotor speeds
    ``omega_rad_s`` (rad/s)."""
    wind_speed, omega = wind_speed_m_s, omega_rad_s
    g = case.station_geometry()
    rot, op = case.rotor, case.operating
    az = sector_azimuths(case.sectors)[None, :, None]
    vx, vy = wind_components(
        g["x_az"][None, None, :], g["y_az"][None, None, :], g["z_az"][None, None, :],
        g["cone"][None, None, :], wind_speed[:, None, None], omega[:, None, None], az,
        tilt_rad=math.radians(rot.tilt_deg), yaw_rad=math.radians(op.yaw_deg),
        hub_height_m=rot.hub_height_m, shear_exponent=op.shear_exponent)
    shape = (wind_speed.size, az.size, case.blade.sections)
    vx = np.broadcast_to(vx, shape)
    if not np.all(vx > 0):
        _refuse_crossflow(case, vx, np.degrees(az.ravel()), np.degrees(g["cone"]))
    return vx.ravel(), np.broadcast_to(vy, shape).ravel()


def _refuse_crossflow(case: Case, vx: np.ndarray, azimuth_deg: np.ndarray,
                      cone_deg: np.ndarray) -> None:
    """The InputError of a wind that reaches an element from behind (V_x <= 0, ``vx`` of
    (point, sector, element)): the angles with their values, where V_x is least, and what
    is allowed."""
    rot, op = case.rotor, case.operating
    i, k, j = np.unravel_index(int(np.argmin(vx)), vx.shape)
    cone = float(np.max(np.abs(cone_deg)))
    total = abs(op.yaw_deg) + abs(rot.tilt_deg) + cone
    raise InputError(
        f"operating.yaw_deg = {op.yaw_deg:g}, rotor.tilt_deg = {rot.tilt_deg:g}, "
        f"rotor.precone_deg = {rot.precone_deg:g} (the blade's largest cone {cone:.4g} deg): "
        f"the wind must cross every element from upstream (V_x > 0), but V_x is "
        f"{float(vx[i, k, j]):.4g} m/s at r = {case.blade.r_m[j]:.4g} m, azimuth "
        f"{float(azimuth_deg[k]):.4g} deg; allowed: yaw in [-60, 60] deg, tilt and precone in "
        f"[-45, 45] deg that together keep V_x > 0 (|yaw| + |tilt| + |cone| below 90 deg "
        f"always does; here {total:.4g} deg)", key="geometry", show_value=False)


@renamed_keywords(ct="c_inplane")
def element_loads_per_span(case: Case, v_rel: np.ndarray, cn: np.ndarray,
                           c_inplane: np.ndarray, chord: np.ndarray, r: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray]:
    """Thrust and torque per unit span (arc length) of flattened elements: eqs 5.10 and
    5.11 without dr, projected to the shaft on a coned or curved blade (section 7), from
    the relative velocity, C_N and C_in-plane (``c_inplane``, once ``ct``: the old keyword
    still works, with a DeprecationWarning, for one minor version)."""
    rot, rho = case.rotor, case.operating.air_density_kg_m3
    if case.flat:
        return section_loads_per_span(v_rel, cn, c_inplane, chord, r, rot.blades, rho)
    g = case.station_geometry()
    reps = r.size // case.blade.sections
    return section_loads_per_span(v_rel, cn, c_inplane, chord, np.tile(g["z_az"], reps),
                                  rot.blades, rho, np.tile(np.cos(g["thrust_cone"]), reps))


def integration_weights(case: Case) -> np.ndarray:
    """Per-element span weights (m): midpoint widths dr or trapezoid weights, along the
    arc length of a curved blade (eq. G9; the hub end at prebend 0, the tip at the rotor's
    prebend_tip_m and presweep_tip_m, as CCBlade), divided by the number of sectors."""
    b, rot = case.blade, case.rotor
    w = span_weights(case.model.integration, b.r_m, rot.hub_radius_m, rot.tip_radius_m,
                     b.prebend_m, b.presweep_m, rot.prebend_tip_m, rot.presweep_tip_m)
    return w / case.sectors if case.sectors > 1 else w


@renamed_keywords(V="wind_speed_m_s", omega="omega_rad_s", thrust="thrust_N",
                  torque="torque_Nm")
def rotor_totals(case: Case, wind_speed_m_s: Any, omega_rad_s: Any, thrust_N: Any,
                 torque_Nm: Any, converged: Any = True) -> dict[str, Any]:
    """T, Q, P = omega Q (5.14), CP (2.1), CT (2.2), CQ = CP/lambda (:mod:`.rotor_coefficients`),
    normalised with the swept radius R cos(precone) (eq. G10; R when there is no precone), from each point's
    wind speed (m/s), rotor speed (rad/s), thrust (N) and torque (N m).

    ``converged`` (bool, or one per point): the points whose every element converged. There,
    with a high-induction correction, a CP above Betz's limit is a bug (an internal error); a
    point with unconverged elements is flagged instead, its CP only the best estimate."""
    V, omega, thrust, torque = wind_speed_m_s, omega_rad_s, thrust_N, torque_Nm
    R = case.rotor.swept_radius_m
    rho = case.operating.air_density_kg_m3
    power = omega * torque
    cp = power_coefficient(power, rho, R, V)
    # Betz's limit binds the momentum balance. Sheared flow is normalised by the hub's speed;
    # without a high-induction correction the balance past a = 1/2 (the turbulent wake state)
    # is outside momentum theory, where the uncorrected model's CP is its own answer (a
    # 4.5 m chord on Swift's rotor at TSR 13: 778), not a bug.
    if case.operating.shear_exponent == 0 and case.model.high_induction != "none":
        check_betz(np.where(np.asarray(converged, dtype=bool), cp, np.nan),
                   str(case.path or case.title or "the case"))
    return {
        "thrust_N": thrust,
        "torque_Nm": torque,
        "power_W": power,
        "cp": cp,
        "ct": thrust_coefficient(thrust, rho, R, V),
        "cq": torque_coefficient(torque, rho, R, V),
    }
