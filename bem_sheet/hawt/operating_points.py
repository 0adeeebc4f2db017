"""Operating points under the controller (docs/theory.md section 6): the controller's table
of a case, its rotor-speed schedule, the rotor totals at a batch of operating points, and
the element roots a root find over pitch or wind speed keeps for its warm starts.

Every number comes from the one solver core (:func:`bem_sheet.hawt.rotor.point_loads`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import InputError
from ..model.case import Case, Control
from ..model.constants import RAD_S_TO_RPM
from ..numerics.roots import warm_brackets
from .rotor import point_loads, rotor_totals
from .rotor_coefficients import wind_power

#: The rotor totals a power-curve point carries (:func:`point_totals`).
TOTAL_KEYS = ("power_W", "thrust_N", "torque_Nm", "cp", "ct", "cq", "converged")


#: The smallest rated power, as a fraction of the power of the wind through the rotor disc
#: at the cut-out wind speed (1/2 rho A V_out^3): the rotor's loads are sums whose
#: floating-point rounding is about 1e-15 of that power (1e-7 W on the NREL 5-MW), so a
#: rated power below 1e-8 of it is held in region 3 to no digit at all (a rated power of
#: 1e-30 W gave a capacity factor of -6.8e21).
RATED_POWER_FLOOR_FRACTION = 1e-8


def rated_power_floor_W(case: Case, ctrl: Control) -> float:
    """The smallest rated power (W) the case's rotor is solved for: RATED_POWER_FLOOR_FRACTION
    x 1/2 rho A V_out^3 (A the swept disc, V_out the cut-out wind speed)."""
    return RATED_POWER_FLOOR_FRACTION * wind_power(case.operating.air_density_kg_m3,
                                                   case.rotor.swept_radius_m,
                                                   ctrl.cut_out_wind_m_s)


def require_control(case: Case) -> Control:
    """The case's controller (its ``[control]`` table); an InputError when it has none, or
    when its rated power is below :func:`rated_power_floor_W`."""
    if case.control is None:
        raise InputError("the case has no [control] table (rated_power_W, cut_in_wind_m_s, "
                         "cut_out_wind_m_s, min_rotor_speed_rpm, max_rotor_speed_rpm); see "
                         "templates/README.md", source=case.path or "case", key="control")
    floor = rated_power_floor_W(case, case.control)
    if not case.control.rated_power_W >= floor:
        raise InputError(f"below the floor of {floor:.3g} W, {RATED_POWER_FLOOR_FRACTION:g} "
                         f"of the wind's power through the rotor disc at the cut-out wind "
                         f"speed (1/2 rho A V_out^3): a smaller power is lost in the rounding "
                         f"of the rotor's loads; allowed: rated_power_W >= {floor:.3g} W",
                         source=case.path or "case", key="control.rated_power_W",
                         value=case.control.rated_power_W)
    return case.control


@renamed_keywords(optimal="optimal_tsr")
def speed_schedule_rpm(ctrl: Control, optimal_tsr: float, tip_radius_m: float,
                       wind_speed_m_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The controller's rotor speed at each wind speed (docs/theory.md section 6, region 2).

    Parameters
    ----------
    ctrl : Control
        The controller (its rotor-speed limits, rpm).
    optimal_tsr : float
        The tip speed ratio of region 2, lambda (-).
    tip_radius_m : float
        The tip radius R (m).
    wind_speed_m_s : array_like
        The wind speeds V (m/s).

    Returns
    -------
    wanted, scheduled : ndarray
        lambda V / R in rpm, and that clipped to [min, max] rpm (in rpm, so that the limits
        come out exactly as given).
    """
    wanted = optimal_tsr * np.asarray(wind_speed_m_s, dtype=float) / tip_radius_m * RAD_S_TO_RPM
    return wanted, np.clip(wanted, ctrl.min_rotor_speed_rpm, ctrl.max_rotor_speed_rpm)


def point_totals(case: Case, wind_speed_m_s: np.ndarray, omega_rad_s: np.ndarray,
                 pitch_deg: np.ndarray, progress: Callable[[int, int], None] | None = None, *,
                 phi_brackets: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                 phi_out: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """The rotor totals (:data:`TOTAL_KEYS`) at the operating points (wind speed m/s, rotor
    speed rad/s, pitch deg): one BEM solve of them all
    (:func:`~bem_sheet.hawt.rotor.point_loads`, its ``phi_brackets`` (rad) and ``phi_out``
    passed on)."""
    V, omega, pitch = wind_speed_m_s, omega_rad_s, pitch_deg
    thrust, torque, bad = point_loads(case, V, omega, pitch, progress=progress,
                                      phi_brackets=phi_brackets, phi_out=phi_out)
    tot = rotor_totals(case, V, omega, thrust, torque, converged=bad == 0)
    tot["converged"] = bad == 0
    return tot


class RootHistory:
    """The element roots (phi, rad) each problem of a root find over an operating
    parameter (pitch or wind speed) has been solved at, by parameter value: for the next
    solve of a problem, the roots at the nearest values either side of it give each
    element's brackets (numerics.roots.warm_brackets). With n_el = 0 it keeps nothing and
    gives no brackets."""

    #: Values recorded per problem before the arrays grow (the steps and the iterations).
    COLUMNS = 16

    def __init__(self, n: int, n_el: int, columns: int = COLUMNS) -> None:
        self.x = np.full((n, columns), np.nan)
        self.phi = np.full((n, columns, n_el), np.nan)
        self.used = np.zeros(n, dtype=int)

    def add(self, sel: np.ndarray, x: np.ndarray, phi: np.ndarray) -> None:
        """Record ``phi`` (len(sel), n_el) at ``x`` for the problems ``sel`` (distinct)."""
        if sel.size == 0 or self.phi.shape[2] == 0:
            return
        col = self.used[sel]
        if col.max() >= self.x.shape[1]:
            grow = self.x.shape[1]
            self.x = np.concatenate([self.x, np.full((self.x.shape[0], grow), np.nan)], axis=1)
            self.phi = np.concatenate([self.phi, np.full(
                (self.x.shape[0], grow, self.phi.shape[2]), np.nan)], axis=1)
        self.x[sel, col] = x
        self.phi[sel, col] = phi
        self.used[sel] += 1

    def brackets(self, sel: np.ndarray, x: np.ndarray
                 ) -> list[tuple[np.ndarray, np.ndarray]] | None:
        """Per-element brackets at ``x`` for the problems ``sel`` (numerics.roots.warm_brackets;
        flattened problem-major, nan where there is no recorded value on one side); None
        when nothing is kept."""
        if self.phi.shape[2] == 0:
            return None
        X = self.x[sel]
        rows = np.arange(sel.size)
        xx = x[:, None]
        below = np.where(X <= xx, X, -np.inf)  # nan compares False: left out
        above = np.where(X >= xx, X, np.inf)
        jb, ja = below.argmax(axis=1), above.argmin(axis=1)
        ok = np.isfinite(below[rows, jb]) & np.isfinite(above[rows, ja])
        far = np.abs(X - xx)  # the third point: the nearest other recorded value
        far[rows, jb] = np.inf
        far[rows, ja] = np.inf
        far[~np.isfinite(far)] = np.inf
        jc = far.argmin(axis=1)
        third = np.isfinite(far[rows, jc])
        if not third.any():
            jc = None
        out = warm_brackets(xx, X[rows, jb][:, None], self.phi[sel, jb], X[rows, ja][:, None],
                            self.phi[sel, ja],
                            None if jc is None else X[rows, jc][:, None],
                            None if jc is None else self.phi[sel, jc])
        flat = []
        for k, (lo, hi) in enumerate(out):
            bad = ~ok if k == len(out) - 1 else ~(ok & third)
            lo[bad] = np.nan
            hi[bad] = np.nan
            flat.append((lo.ravel(), hi.ravel()))
        return flat
