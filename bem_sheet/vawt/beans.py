"""Beans' closed-form aerodynamics of multi-blade Darrieus rotors (Beans 1987).

J. Wind Eng. Ind. Aerodyn. 25 (1987) 131-150, restated and checked in docs/theory.md
section 4. Constant airfoil coefficients (lift slope SL, profile drag CD), small
angles, a circular-arc-plus-straight-line blade, and a single streamtube with an
interference factor a = B cos(phi) (eqs 29-30, 35).

Symbols (all lengths divided by the equatorial radius r): m blades, c/r chord ratio,
phi_m maximum blade angle, gamma = r_c/r (arc radius), h/r semi-height, x = omega r / V.

Region of validity: from the tip speed ratio of maximum Cp (x_m) to cut-in (x_0,
Cp = 0 with x > x_m). Below x_m the real airfoil stalls (about x < 4), which the
model ignores (Beans section 2, assumption 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ..errors import InputError
from ..model.values import number

MAX_BLADES = 6


# --------------------------------------------------------------------------- pure functions


def gamma_from_height(phi_m: float, height_ratio: float) -> float:
    """gamma = ((h/r) sin phi_m - cos phi_m)/(1 - cos phi_m) (-), from eq. (4).

    Parameters
    ----------
    phi_m : float
        The blade's largest angle to the axis, phi_m (rad).
    height_ratio : float
        The rotor's height over its equatorial radius, h/r (-).

    Returns
    -------
    float
        gamma = r_c / r (-), the centre of the blade's arc over the equatorial radius.
    References
    ----------
    .. [1] E. W. Beans, "Approximate aerodynamic analysis for multi-blade Darrieus wind
       turbines", J. Wind Eng. Ind. Aerodyn. 25 (1987) 131-150, eq. (4); docs/theory.md
       section 4.
    """
    return (height_ratio * math.sin(phi_m) - math.cos(phi_m)) / (1.0 - math.cos(phi_m))


def height_from_gamma(phi_m: float, gamma: float) -> float:
    """h/r = (gamma + (1 - gamma) cos phi_m)/sin phi_m (-), eq. (4).

    Parameters
    ----------
    phi_m : float
        The blade's largest angle to the axis, phi_m (rad).
    gamma : float
        r_c / r (-), the centre of the blade's arc over the equatorial radius.

    Returns
    -------
    float
        The height over the equatorial radius, h/r (-).
    References
    ----------
    .. [1] E. W. Beans, "Approximate aerodynamic analysis for multi-blade Darrieus wind
       turbines", J. Wind Eng. Ind. Aerodyn. 25 (1987) 131-150, eq. (4); docs/theory.md
       section 4.
    """
    return (gamma + (1.0 - gamma) * math.cos(phi_m)) / math.sin(phi_m)


def cosine_integrals(phi_m: float, n: int) -> np.ndarray:
    """C_i = integral_0^phi_m cos^i phi dphi for i = 0..n (eq. 36), by the recursion
    C_i = cos^(i-1) phi_m sin phi_m / i + (i-1)/i C_(i-2).

    Parameters
    ----------
    phi_m : float
        The upper limit phi_m (rad).
    n : int
        The highest power.

    Returns
    -------
    numpy.ndarray
        C_0 .. C_n (-; C_0 = phi_m in rad).
    References
    ----------
    .. [1] E. W. Beans, "Approximate aerodynamic analysis for multi-blade Darrieus wind
       turbines", J. Wind Eng. Ind. Aerodyn. 25 (1987) 131-150, eq. (36); docs/theory.md
       section 4.
    """
    C = np.zeros(n + 1)
    C[0] = phi_m
    if n >= 1:
        C[1] = math.sin(phi_m)
    for i in range(2, n + 1):
        C[i] = math.cos(phi_m) ** (i - 1) * math.sin(phi_m) / i + (i - 1) / i * C[i - 2]
    return C


@dataclass(frozen=True)
class Airfoil2D:
    """Airfoil constants of the model: lift slope SL (1/rad) and profile drag CD."""

    lift_slope_per_rad: float
    drag_coefficient: float
    source: str = "given"


def fit_airfoil(polar, fit_range_deg: float = 6.0) -> Airfoil2D:
    """Fit SL and CD from a tabulated polar over its linear range |alpha| <= ``fit_range_deg``.

    SL is the least-squares slope of CL against alpha (rad) through the table rows in
    the range; CD is the table's drag at zero angle of attack (profile drag).

    Parameters
    ----------
    polar : Polar
        The tabulated airfoil (alpha in deg).
    fit_range_deg : float, optional
        The half-width of the linear range fitted (deg), in [0.5, 20].

    Returns
    -------
    Airfoil2D
        The lift slope SL (per rad) and the drag CD at alpha = 0 (-), with where they came
        from.

    Raises
    ------
    InputError
        A range outside [0.5, 20] deg, or fewer than 3 table rows within it.
    References
    ----------
    .. [1] E. W. Beans, "Approximate aerodynamic analysis for multi-blade Darrieus wind
       turbines", J. Wind Eng. Ind. Aerodyn. 25 (1987) 131-150 (the airfoil's lift slope
       and drag); docs/theory.md section 4.
    """
    if not (0.5 <= fit_range_deg <= 20.0):
        raise InputError("must be a number in [0.5, 20] deg", key="fit_range_deg",
                         value=fit_range_deg)
    a = np.asarray(polar.alpha_deg)
    m = np.abs(a) <= fit_range_deg + 1e-9
    if m.sum() < 3:
        raise InputError(f"the table has fewer than 3 rows within +-{fit_range_deg:g} deg to fit",
                         source=polar.source or polar.name, show_value=False)
    slope, intercept = np.polyfit(np.radians(a[m]), np.asarray(polar.cl)[m], 1)
    cd0 = float(np.interp(0.0, a, polar.cd))
    src = (f"fitted from {polar.name}"
           + (f" (Re {polar.reynolds:.3g})" if polar.reynolds else "")
           + f": CL slope by least squares over {int(m.sum())} rows with |alpha| <= "
           f"{fit_range_deg:g} deg (intercept {intercept:.2g}), CD at alpha = 0")
    return Airfoil2D(float(slope), cd0, src)


@dataclass(frozen=True)
class DarrieusRotor:
    """A Darrieus rotor in Beans' model.

    Build with :meth:`from_planform`. All quantities are dimensionless (radii divided
    by the equatorial radius r). Equation numbers are Beans (1987).
    """

    blades: int
    chord_ratio: float
    phi_m: float  # rad
    gamma: float
    height_ratio: float
    airfoil: Airfoil2D
    title: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_planform(cls, blades: int, chord_ratio: float, phi_m_deg: float, *,
                      height_ratio: float | None = None, gamma: float | None = None,
                      lift_slope_per_rad: float | None = None,
                      drag_coefficient: float | None = None, airfoil: Airfoil2D | None = None,
                      title: str = "", source: str = "") -> DarrieusRotor:
        """Validate the inputs and build the rotor; give exactly one of h/r and gamma."""
        src = source or None
        if isinstance(blades, bool) or not isinstance(blades, (int, np.integer)) or \
                not (1 <= blades <= MAX_BLADES):
            raise InputError(f"the number of blades must be a whole number in [1, {MAX_BLADES}]",
                             source=src, key="vawt.blades", value=blades)
        _positive(chord_ratio, src, "vawt.chord_ratio")
        if not (isinstance(phi_m_deg, (int, float)) and 0.0 < phi_m_deg <= 90.0):
            raise InputError("the maximum blade angle must be in (0, 90] deg", source=src,
                             key="vawt.phi_m_deg", value=phi_m_deg)
        phi_m = math.radians(phi_m_deg)
        if (height_ratio is None) == (gamma is None):
            raise InputError("give exactly one of height_ratio (h/r) and gamma (r_c/r)",
                             source=src, key="vawt.height_ratio")
        if height_ratio is not None:
            _positive(height_ratio, src, "vawt.height_ratio")
            if phi_m_deg == 90.0:
                g = 1.0
                if abs(height_ratio - 1.0) > 1e-12:
                    raise InputError("with phi_m = 90 deg the blade is a circular arc: h/r must "
                                     "be 1", source=src, key="vawt.height_ratio",
                                     value=height_ratio)
            else:
                g = gamma_from_height(phi_m, height_ratio)
            if not (-1e-12 <= g <= 1.0 + 1e-12):
                lo = 1.0 / math.tan(phi_m)
                hi = 1.0 / math.sin(phi_m)
                raise InputError(
                    f"h/r is incompatible with phi_m = {phi_m_deg:g} deg: it gives gamma = "
                    f"{g:.4g}, outside [0, 1]; h/r must be in [{lo:.4g}, {hi:.4g}] "
                    f"(cot phi_m .. 1/sin phi_m)", source=src, key="vawt.height_ratio",
                    value=height_ratio)
            g = min(max(g, 0.0), 1.0)
            h = float(height_ratio)
        else:
            if not (isinstance(gamma, (int, float)) and 0.0 <= gamma <= 1.0):
                raise InputError("gamma = r_c/r must be in [0, 1]", source=src, key="vawt.gamma",
                                 value=gamma)
            g = float(gamma)
            h = height_from_gamma(phi_m, g)
        if airfoil is None:
            if lift_slope_per_rad is None or drag_coefficient is None:
                raise InputError("give lift_slope_per_rad and drag_coefficient, or an airfoil",
                                 source=src, key="vawt.lift_slope_per_rad")
            airfoil = Airfoil2D(float(lift_slope_per_rad), float(drag_coefficient))
        elif lift_slope_per_rad is not None or drag_coefficient is not None:
            airfoil = Airfoil2D(
                float(lift_slope_per_rad if lift_slope_per_rad is not None
                      else airfoil.lift_slope_per_rad),
                float(drag_coefficient if drag_coefficient is not None
                      else airfoil.drag_coefficient),
                airfoil.source + " (with given values overriding the fit)")
        _positive(airfoil.lift_slope_per_rad, src, "vawt.lift_slope_per_rad")
        if not (math.isfinite(airfoil.drag_coefficient) and 0.0 <= airfoil.drag_coefficient < 1.0):
            raise InputError("the profile drag coefficient must be in [0, 1)", source=src,
                             key="vawt.drag_coefficient", value=airfoil.drag_coefficient)
        return cls(int(blades), float(chord_ratio), phi_m, g, h, airfoil, title)

    def with_values(self, **kw: Any) -> DarrieusRotor:
        """A copy with planform or airfoil values changed (validated)."""
        args = dict(blades=self.blades, chord_ratio=self.chord_ratio,
                    phi_m_deg=math.degrees(self.phi_m), height_ratio=self.height_ratio,
                    gamma=None, lift_slope_per_rad=self.airfoil.lift_slope_per_rad,
                    drag_coefficient=self.airfoil.drag_coefficient, title=self.title)
        if "gamma" in kw:
            args["height_ratio"] = None
        args.update(kw)
        return DarrieusRotor.from_planform(args.pop("blades"), args.pop("chord_ratio"),
                                           args.pop("phi_m_deg"), **args)

    # ------------------------------------------------------------------ geometry
    @property
    def phi_m_deg(self) -> float:
        return math.degrees(self.phi_m)

    @property
    def rm_r(self) -> float:
        """r_m/r = 1 - gamma (1 - cos phi_m), eq. (2)."""
        return 1.0 - self.gamma * (1.0 - math.cos(self.phi_m))

    @property
    def bs_r(self) -> float:
        """Straight-section length b_s/r = (r_m/r)/sin phi_m, eq. (5)."""
        return self.rm_r / math.sin(self.phi_m)

    @property
    def area_r2(self) -> float:
        """Swept area A/r^2 = 2[gamma^2 phi_m + gamma (1-gamma) sin phi_m + (h/r)(r_m/r)], eq. (6)."""
        g = self.gamma
        return 2.0 * (g * g * self.phi_m + g * (1.0 - g) * math.sin(self.phi_m)
                      + self.height_ratio * self.rm_r)

    # ------------------------------------------------------------------ blade parameters
    @property
    def c_alpha(self) -> float:
        """C_alpha = SL + CD."""
        return self.airfoil.lift_slope_per_rad + self.airfoil.drag_coefficient

    @property
    def delta(self) -> float:
        """Drag parameter delta = CD / C_alpha."""
        return self.airfoil.drag_coefficient / self.c_alpha

    @property
    def beta(self) -> float:
        """beta = m C_alpha (c/r) / 8, eq. (28)."""
        return self.blades * self.c_alpha * self.chord_ratio / 8.0

    # ------------------------------------------------------------------ integrals
    @property
    def C(self) -> np.ndarray:
        """C_0..C_5 (eq. 36)."""
        return cosine_integrals(self.phi_m, 5)

    @property
    def J(self) -> np.ndarray:
        """J_i = (1 - gamma) C_i + gamma C_(i+1), i = 0..4 (eq. 37)."""
        C = self.C
        return (1.0 - self.gamma) * C[:5] + self.gamma * C[1:6]

    @property
    def S(self) -> np.ndarray:
        """S_i = (r_m/r)^2 cos^i phi_m / (2 sin phi_m), i = 0..4 (eq. 44, with the square:
        docs/theory.md section 4)."""
        i = np.arange(5)
        return self.rm_r ** 2 * math.cos(self.phi_m) ** i / (2.0 * math.sin(self.phi_m))

    @property
    def I3(self) -> float:
        """I_3 = integral (r'/r)^3 dphi = (1-g)^2 J_0 + 2 g (1-g) J_1 + g^2 J_2 (eq. 45)."""
        g, J = self.gamma, self.J
        return (1 - g) ** 2 * J[0] + 2 * g * (1 - g) * J[1] + g * g * J[2]

    @property
    def T(self) -> np.ndarray:
        """T_i = gamma J_i + S_i."""
        return self.gamma * self.J + self.S

    @property
    def K(self) -> np.ndarray:
        """K_0..K_3 of eq. (53): (54) for m = 1, 2; (55) for m >= 3."""
        T, d = self.T, self.delta
        K0 = ((1 - d) * T[2] - d * T[0]) / 2.0
        if self.blades <= 2:
            K1 = (3 * (1 - d) * T[3] - d * T[1]) / 4.0
            K2 = (5 * (1 - d) * T[4] - d * T[2]) / 16.0
        else:
            K1 = ((1 - d) * T[3] - d * T[1]) / 2.0
            K2 = ((1 - d) * T[4] - d * T[2]) / 8.0
        K3 = self.gamma * self.I3 + self.S[0] / 2.0 * self.rm_r ** 2
        return np.array([K0, K1, K2, K3])

    # ------------------------------------------------------------------ performance
    def interference_factor(self, x: Any, theta: Any = 0.0, phi: Any = 0.0) -> np.ndarray:
        """a = beta x cos phi cos^2 theta (m = 1, 2; eq. 29) or beta x cos phi / 2 (eq. 30)."""
        return self.B(x, theta) * np.cos(phi)

    def B(self, x: Any, theta: Any = 0.0) -> np.ndarray:
        """Combined blade parameter B (eq. 35a, 35b)."""
        x = np.asarray(x, dtype=float)
        if self.blades <= 2:
            return self.beta * x * np.cos(theta) ** 2
        return self.beta * x / 2.0 + 0.0 * np.asarray(theta)

    def max_interference(self, x: Any) -> np.ndarray:
        """The largest a on the rotor at tip speed ratio x (phi = 0, theta = 0)."""
        return np.asarray(self.B(x, 0.0))

    def x_limit(self) -> float:
        """Tip speed ratio at which a reaches 1 somewhere on the rotor."""
        return (1.0 if self.blades <= 2 else 2.0) / self.beta

    def check_x(self, x: np.ndarray, key: str = "x") -> None:
        x = np.asarray(x, dtype=float)
        if np.any(~np.isfinite(x)) or np.any(x < 0):
            raise InputError("tip speed ratios must be finite and >= 0", key=key,
                             value=float(np.nanmin(x)) if x.size else None)
        if x.size and np.max(self.max_interference(x)) >= 1.0:
            raise InputError(
                f"the interference factor a reaches 1 at x = {self.x_limit():.4g} for this rotor "
                f"(a = beta x cos phi{' cos^2 theta' if self.blades <= 2 else ' / 2'}); "
                f"tip speed ratios must stay below it", key=key, value=float(np.max(x)))

    def cp(self, x: Any) -> np.ndarray:
        """Average power coefficient, eq. (53):
        Cp = [16 beta x/(A/r^2)] [K_0 - K_1 (beta x) + K_2 (beta x)^2 - K_3 delta x^2]."""
        x = np.asarray(x, dtype=float)
        K, b, d = self.K, self.beta, self.delta
        bx = b * x
        return 16.0 * bx / self.area_r2 * (K[0] - K[1] * bx + K[2] * bx ** 2 - K[3] * d * x ** 2)

    @property
    def _c3(self) -> float:
        K = self.K
        return K[2] * self.beta ** 2 - K[3] * self.delta

    def max_point(self) -> tuple[float, float] | None:
        """(x_m, Cp_max): the local maximum of eq. (53), or None if Cp is never positive.

        dCp/dx = 0 is K_0 - 2 K_1 beta x + 3 c_3 x^2 = 0 (c_3 = K_2 beta^2 - K_3 delta); the
        maximum is the root x_m = 2 K_0 / (2 K_1 beta + sqrt(D)), D = 4 K_1^2 beta^2 -
        12 c_3 K_0, the form that stays accurate as c_3 -> 0 (small c/r)."""
        K, b, c3 = self.K, self.beta, self._c3
        if K[0] <= 0 or K[1] <= 0:
            return None
        D = 4 * K[1] ** 2 * b * b - 12 * c3 * K[0]
        if D < 0:
            return None
        x_m = 2 * K[0] / (2 * K[1] * b + math.sqrt(D))
        cp = float(self.cp(x_m))
        if not cp > 0:
            return None
        return float(x_m), cp

    def cut_in(self) -> float | None:
        """x_0: Cp = 0 with x > x_m, the root of K_0 - K_1 beta x + c_3 x^2 = 0 past the maximum,
        x_0 = 2 K_0 / (K_1 beta + sqrt(K_1^2 beta^2 - 4 c_3 K_0)); None if Cp never returns to 0."""
        K, b, c3 = self.K, self.beta, self._c3
        if self.max_point() is None:
            return None
        D = K[1] ** 2 * b * b - 4 * c3 * K[0]
        if D < 0:
            return None
        return float(2 * K[0] / (K[1] * b + math.sqrt(D)))

    # ------------------------------------------------------------------ azimuthal forms
    def normal_force(self, x: Any, theta: Any) -> np.ndarray:
        """Lead-blade normal force coefficient C_N,theta, eqs (32)-(34) (positive outward
        as printed in Beans' Figs 11-12: (16/m) beta cos theta (n_c + n_s)/(A/r^2))."""
        x, theta = np.broadcast_arrays(np.asarray(x, float), np.asarray(theta, float))
        B = self.B(x, theta)
        g, C, J = self.gamma, self.C, self.J
        s = np.sin(theta)
        cm = math.cos(self.phi_m)
        n_c = g * (x * (J[2] - B * J[3]) - s * (C[2] - 2 * B * C[3] + B * B * C[4]))
        n_s = (self.rm_r * cm ** 2 / math.sin(self.phi_m) * (1 - B * cm)
               * (x / 2 * self.rm_r - s * (1 - B * cm)))
        return 16.0 / self.blades * self.beta * np.cos(theta) * (n_c + n_s) / self.area_r2

    def blade_cp(self, x: Any, theta: Any) -> np.ndarray:
        """Single (lead) blade power coefficient Cp_1,theta, eqs (39)-(43)."""
        x, theta = np.broadcast_arrays(np.asarray(x, float), np.asarray(theta, float))
        return self._blade_cp_with_B(x, theta, self.B(x, theta))

    def rotor_cp_azimuth(self, x: Any, theta: Any) -> np.ndarray:
        """Rotor power coefficient at azimuth theta: the sum over the m blades, each lagging
        by 2 pi (i - 1)/m (the interference factor is the lead blade's, eqs 29-30)."""
        x, theta = np.broadcast_arrays(np.asarray(x, float), np.asarray(theta, float))
        total = np.zeros(x.shape)
        B = self.B(x, theta)
        for i in range(self.blades):
            total = total + self._blade_cp_with_B(x, theta + 2 * np.pi * i / self.blades, B)
        return total

    def _blade_cp_with_B(self, x: np.ndarray, theta: np.ndarray, B: np.ndarray) -> np.ndarray:
        """Eqs (39)-(43) for a blade at azimuth theta with the given B."""
        g, J, d = self.gamma, self.J, self.delta
        c2, s = np.cos(theta) ** 2, np.sin(theta)
        s2 = s * s
        cm = math.cos(self.phi_m)
        rm, S0 = self.rm_r, self.S[0]
        p_c = g * ((1 - d) * c2 * (J[2] - 2 * J[3] * B + J[4] * B * B)
                   - d * s2 * (J[0] - 2 * J[1] * B + J[2] * B * B) - d * x * x * self.I3)
        p_c1 = 2 * d * x * g * s * ((1 - g) * (J[0] - B * J[1]) + g * (J[1] - B * J[2]))
        p_s = (((1 - d) * c2 * cm ** 2 - d * s2) * (1 - B * cm) ** 2 - d * x * x / 2 * rm ** 2) * S0
        p_s1 = 4 * d / 3 * x * s * rm * (1 - B * cm) * S0
        return 16.0 / self.blades * self.beta * x * (p_c + p_s + p_c1 + p_s1) / self.area_r2

    # ------------------------------------------------------------------ tables
    def default_x(self, step: float = 0.1) -> np.ndarray:
        """A tip-speed-ratio grid from 0 to past cut-in (below the a = 1 limit)."""
        x0 = self.cut_in()
        top = min((x0 if x0 else 10.0) * 1.15, 0.98 * self.x_limit())
        return np.round(np.arange(0.0, top + step / 2, step), 10)

    def valid_range(self) -> tuple[float, float] | None:
        """The model's region of validity in x: from x_m (maximum Cp; below it the real
        airfoil stalls) to the cut-in x_0, or, where Cp has no cut-in, to the x at which the
        interference factor a reaches 1. None when there is no maximum."""
        mp = self.max_point()
        if mp is None:
            return None
        x0 = self.cut_in()
        return mp[0], (x0 if x0 is not None else self.x_limit())

    def is_valid(self, x: Any) -> np.ndarray:
        """True where x lies in :meth:`valid_range` (the sheet's 'valid' column)."""
        x = np.asarray(x, dtype=float)
        rng = self.valid_range()
        if rng is None:
            return np.zeros(x.shape, dtype=bool)
        return (x >= rng[0]) & (x <= rng[1])

    def curve(self, x: Any | None = None) -> pd.DataFrame:
        """Cp against x, with the model's region of validity marked (:meth:`valid_range`)."""
        x = self.default_x() if x is None else np.atleast_1d(np.asarray(x, dtype=float))
        self.check_x(x)
        mp, x0 = self.max_point(), self.cut_in()
        valid = self.is_valid(x)
        region = np.where(valid, "valid", np.where(
            (mp is not None) & (x < (mp[0] if mp else np.inf)), "below x_m (airfoil stalls)",
            "past cut-in x_0" if x0 is not None else ("past a = 1" if mp else "no power")))
        return pd.DataFrame({"x": x, "cp": self.cp(x), "valid": valid, "region": region,
                             "a_max": self.max_interference(x)})

    def azimuthal(self, x: float, theta_deg: Any | None = None) -> pd.DataFrame:
        """Lead-blade C_N and Cp, and rotor Cp, against azimuth at tip speed ratio x."""
        self.check_x(np.array([x]))
        th = np.arange(0.0, 360.1, 5.0) if theta_deg is None else np.asarray(theta_deg, float)
        t = np.radians(th)
        valid = bool(self.is_valid(x))
        return pd.DataFrame({
            "theta_deg": th,
            "cn_blade": self.normal_force(x, t),
            "cp_blade": self.blade_cp(x, t),
            "cp_rotor": self.rotor_cp_azimuth(x, t),
            "a_at_equator": self.B(x, t),
            "x": x,
            "valid": valid,
        })

    def summary(self) -> dict[str, Any]:
        """The numbers a report or the JSON output gives: planform, constants, x_m, Cp_max, x_0."""
        mp, x0 = self.max_point(), self.cut_in()
        return {
            "title": self.title,
            "blades": self.blades,
            "chord_ratio": self.chord_ratio,
            "phi_m_deg": self.phi_m_deg,
            "height_ratio": self.height_ratio,
            "gamma": self.gamma,
            "rm_r": self.rm_r,
            "bs_r": self.bs_r,
            "area_r2": self.area_r2,
            "lift_slope_per_rad": self.airfoil.lift_slope_per_rad,
            "drag_coefficient": self.airfoil.drag_coefficient,
            "airfoil_source": self.airfoil.source,
            "c_alpha": self.c_alpha,
            "delta": self.delta,
            "beta": self.beta,
            "C": self.C.tolist(),
            "J": self.J.tolist(),
            "S": self.S.tolist(),
            "I3": self.I3,
            "K": self.K.tolist(),
            "constants": "eq. 54 (m = 1, 2)" if self.blades <= 2 else "eq. 55 (m >= 3)",
            "cp_max": mp[1] if mp else None,
            "x_at_cp_max": mp[0] if mp else None,
            "x_cut_in": x0,
            "x_limit_a_equals_1": self.x_limit(),
        }


def _positive(v: Any, src: str | None, key: str) -> None:
    number(v, src, key, low=0.0, low_open=True)


__all__ = ["Airfoil2D", "DarrieusRotor", "cosine_integrals", "fit_airfoil", "gamma_from_height",
           "height_from_gamma"]
