"""Airfoil polars: lift and drag coefficients against angle of attack.

Two kinds of airfoil are supported:

* :class:`Polar` -- a table of (alpha, CL, CD[, CM]) looked up by **linear
  interpolation in alpha**, the same rule the workbook's INDEX/MATCH formulas use.
* :class:`NominalAirfoil` -- Swift's analytic "nominal" airfoil (Swift 2011, Section
  6; docs/theory.md section 2), optionally with the Viterna-Corrigan post-stall model.

The readers (:mod:`bem_sheet.inputs.polars`) read AeroDyn v13 ``.dat`` files, CACTUS
multi-Reynolds files (Sheldahl & Klimas tables) and plain CSV (``alpha_deg,cl,cd[,cm]``).

Post-stall convention (docs/theory.md section 2, as NREL's AirfoilPrep): between the
stall angle and 90 deg the Viterna-Corrigan curves; on the negative side the same
curves mirrored (CL odd, CD even about the table's first angle); past +-90 deg the
curves are reflected about +-90 deg with CL scaled by 0.7::

    CL(alpha) = -0.7 CL(180 - alpha),  CD(alpha) = CD(180 - alpha)     90 < alpha <= 180
    CL(alpha) = -0.7 CL(-180 - alpha), CD(alpha) = CD(-180 - alpha)  -180 <= alpha < -90

Both curves are continuous at the stall angle, at +-90 deg and at +-180 deg.

The lookup's equations (the lookup angle, the interpolation, the nominal lines; the steps
they share with the VAWT's tables are :mod:`.lookup`'s) each carry their spreadsheet
formula as the attribute ``formula`` (the cells' references, Excel text, -> the cell's
formula) and ``equation``, as :mod:`bem_sheet.hawt.element`'s do; :data:`AIRFOIL_EQUATIONS`
lists them.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..equations import equation_registry
from ..errors import InputError
from ..numerics.dual import Dual, value
from .lookup import clamp_to_table, is_full_circle, wrap_deg

NOMINAL_NAME = "nominal"

#: Lift scaling of the nominal airfoil: CL = 0.9 * 2 pi * alpha (Swift section 6).
NOMINAL_LIFT_SLOPE_PER_RAD = 0.9 * 2.0 * math.pi
#: Nominal profile drag: CD = 0.01 + 0.5 alpha^2 (alpha in rad).
NOMINAL_CD0 = 0.01
NOMINAL_CD2 = 0.5
#: Nominal stall angle, 15 deg (Swift rounds it to 0.26 rad; 15 deg exactly is used).
NOMINAL_STALL_DEG = 15.0
#: Lift scale for the reflected region past 90 deg (AirfoilPrep convention).
REFLECTED_LIFT_SCALE = 0.7
#: CD_max = VITERNA_CD_MAX_0 + VITERNA_CD_MAX_SLOPE AR up to AR = VITERNA_AR_CAP, then
#: VITERNA_CD_MAX_CAP (Eggleston & Stoddard eq. 2.106).
VITERNA_CD_MAX_0 = 1.11
VITERNA_CD_MAX_SLOPE = 0.018
VITERNA_AR_CAP = 50.0
VITERNA_CD_MAX_CAP = 2.01


#: The airfoil lookup's equations by name (each a function with ``formula`` and ``equation``).
AIRFOIL_EQUATIONS: dict[str, Callable[..., Any]] = {}
_equation = equation_registry(AIRFOIL_EQUATIONS)


class PolarWarning(UserWarning):
    """A quirk in an airfoil file that was repaired (e.g. an exact duplicate row)."""


# --------------------------------------------------------------------------- Viterna


def viterna_cd_max(aspect_ratio: float) -> float:
    """Maximum drag coefficient of the Viterna-Corrigan model.

    CD_max = 1.11 + 0.018 AR for AR <= 50, else 2.01 (Eggleston & Stoddard eq. 2.106;
    docs/theory.md section 2). ``aspect_ratio`` may be a forward-mode number
    (:mod:`bem_sheet.numerics.dual`): its derivative is then 0.018, or 0 above 50.
    """
    ar = float(value(aspect_ratio))
    if not (ar > 0 and math.isfinite(ar)):
        raise InputError("aspect ratio must be a finite number > 0", key="aspect_ratio",
                         value=ar)
    if ar <= VITERNA_AR_CAP:
        return VITERNA_CD_MAX_0 + VITERNA_CD_MAX_SLOPE * aspect_ratio
    return VITERNA_CD_MAX_CAP


def viterna_constants(alpha_stall_rad: float, cl_stall: float, cd_stall: float,
                      aspect_ratio: float) -> tuple[float, float, float]:
    """Return (CD_max, K_L, K_D) of the Viterna-Corrigan model (E&S eqs. 2.106-2.108).

    K_L = (CL_s - CD_max sin a_s cos a_s) sin a_s / cos^2 a_s,
    K_D = (CD_s - CD_max sin^2 a_s) / cos a_s.
    """
    cd_max = viterna_cd_max(aspect_ratio)
    s, c = math.sin(alpha_stall_rad), math.cos(alpha_stall_rad)
    k_l = (cl_stall - cd_max * s * c) * s / c**2
    k_d = (cd_stall - cd_max * s**2) / c
    return cd_max, k_l, k_d


def viterna_coefficients(alpha_rad: np.ndarray, cd_max: float, k_l: float,
                         k_d: float) -> tuple[np.ndarray, np.ndarray]:
    """Viterna-Corrigan CL and CD for alpha_s <= alpha <= 90 deg (alpha in rad).

    CL = CD_max/2 sin 2a + K_L cos^2 a / sin a;  CD = CD_max sin^2 a + K_D cos a.
    """
    s, c = np.sin(alpha_rad), np.cos(alpha_rad)
    with np.errstate(divide="ignore", invalid="ignore"):
        cl = 0.5 * cd_max * np.sin(2.0 * alpha_rad) + k_l * c**2 / s
    cd = cd_max * s**2 + k_d * c
    return cl, cd


def _table_angle_formula(x: str, table_alpha_deg: np.ndarray) -> str:
    if is_full_circle(table_alpha_deg):
        return wrap_deg.formula(x)
    # plain floats: numpy 2's repr (np.float64(-12.0)) is no formula
    return clamp_to_table.formula(x, repr(float(table_alpha_deg[0])), repr(float(table_alpha_deg[-1])))


@_equation(_table_angle_formula, "section 2")
def table_angle(alpha_deg: np.ndarray, table_alpha_deg: np.ndarray) -> np.ndarray:
    """The angle a table of angles ``table_alpha_deg`` (deg, increasing) is looked up at:
    alpha wrapped (:func:`~bem_sheet.model.lookup.wrap_deg`) for a full circle, else clamped
    to the table (:func:`~bem_sheet.model.lookup.clamp_to_table`). ``formula(x,
    table_alpha_deg)`` takes the table's angles."""
    alpha_deg = np.asarray(alpha_deg, dtype=float)
    if is_full_circle(table_alpha_deg):
        return wrap_deg(alpha_deg)
    return clamp_to_table(alpha_deg, table_alpha_deg[0], table_alpha_deg[-1])


def _table_value_formula(x: str, row: str, axis: str, values: str) -> str:
    return (f"INDEX({values},{row})+({x}-INDEX({axis},{row}))*(INDEX({values},{row}+1)"
            f"-INDEX({values},{row}))/(INDEX({axis},{row}+1)-INDEX({axis},{row}))")


@_equation(_table_value_formula, "section 2")
def table_value(x: np.ndarray, axis: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` interpolated linearly in the increasing ``axis`` at x (numpy.interp; the
    sheet's INDEX on the row of :func:`~bem_sheet.model.lookup.bracket_index`: ``formula(x,
    row, axis, values)``)."""
    return np.interp(x, axis, values)


@_equation(lambda alpha_rad, slope: f"{slope}*{alpha_rad}", "section 2")
def nominal_lift(alpha_rad: Any, slope_per_rad: Any = NOMINAL_LIFT_SLOPE_PER_RAD) -> Any:
    """Swift's nominal C_L = 0.9 (2 pi) alpha (-) before stall, alpha in rad (section 2)."""
    return slope_per_rad * alpha_rad


@_equation(lambda alpha_rad, cd0, cd2: f"{cd0}+{cd2}*{alpha_rad}^2", "section 2")
def nominal_drag(alpha_rad: Any, cd0: Any = NOMINAL_CD0, cd2: Any = NOMINAL_CD2) -> Any:
    """Swift's nominal C_D = 0.01 + 0.5 alpha^2 (-) before stall, alpha in rad (section 2)."""
    return cd0 + cd2 * alpha_rad**2


# --------------------------------------------------------------------------- airfoils


@dataclass(frozen=True)
class NominalAirfoil:
    """Swift's nominal airfoil (Swift 2011 section 6; docs/theory.md section 2).

    Pre-stall (alpha in rad): CL = 0.9 * 2 pi * alpha, CD = 0.01 + 0.5 alpha^2, for any
    alpha when ``post_stall`` is False (Swift's basic spreadsheet). With
    ``post_stall`` True the Viterna-Corrigan model is used past the 15 deg stall
    angle, with the module's convention for negative angles and angles past 90 deg.
    """

    post_stall: bool = False
    aspect_ratio: float | None = None
    name: str = NOMINAL_NAME

    def __post_init__(self) -> None:
        if self.post_stall:
            if self.aspect_ratio is None:
                raise InputError("the Viterna post-stall model needs an aspect ratio",
                                 key="aspect_ratio")
            viterna_cd_max(self.aspect_ratio)  # validates

    @property
    def stall_rad(self) -> float:
        return math.radians(NOMINAL_STALL_DEG)

    @property
    def cl_stall(self) -> float:
        """CL at stall, 0.9 * 2 pi * alpha_s (= 1.480 for 15 deg)."""
        return NOMINAL_LIFT_SLOPE_PER_RAD * self.stall_rad

    @property
    def cd_stall(self) -> float:
        """CD at stall, 0.01 + 0.5 alpha_s^2 (= 0.0443 for 15 deg)."""
        return NOMINAL_CD0 + NOMINAL_CD2 * self.stall_rad**2

    def viterna(self, aspect_ratio: float | Dual | None = None) -> tuple[float, float, float]:
        """(CD_max, K_L, K_D) fitted at the nominal stall point, with the airfoil's aspect
        ratio or ``aspect_ratio`` (a number or a forward-mode number, whose derivatives
        the constants then carry: eq. 10.12)."""
        if aspect_ratio is None:
            aspect_ratio = self.aspect_ratio
        if aspect_ratio is None:
            raise InputError("the Viterna post-stall model needs an aspect ratio",
                             key="aspect_ratio")
        return viterna_constants(self.stall_rad, self.cl_stall, self.cd_stall, aspect_ratio)

    def coefficients(self, alpha_deg: np.ndarray, aspect_ratio: float | Dual | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Return (CL, CD) at ``alpha_deg`` (deg, any shape).

        The one definition of the nominal airfoil: it runs on numpy arrays and on the
        forward-mode numbers of :mod:`bem_sheet.numerics` (``alpha_deg`` a Dual or Jet; the
        derivative passes and the Jacobian sheet's slopes, eqs 10.7 and 10.22, evaluate it
        so). ``aspect_ratio`` replaces the airfoil's own in the Viterna constants (it may be
        a forward-mode number: the derivative in the aspect ratio, eq. 10.12).
        """
        if not isinstance(alpha_deg, Dual):
            alpha_deg = np.asarray(alpha_deg, dtype=float)
        if not self.post_stall:
            a = np.radians(alpha_deg)
            return nominal_lift(a), nominal_drag(a)
        wrapped = wrap_deg(alpha_deg)
        # |wrapped| as sign * wrapped: the same value, and on forward-mode numbers the slope
        # of the positive side at alpha = 0 (np.absolute's derivative there is sign(0) = 0)
        sign = np.where(value(wrapped) < 0, -1.0, 1.0)
        mag = sign * wrapped
        reflected = value(mag) > 90.0
        base = np.where(reflected, 180.0 - mag, mag)  # in [0, 90]
        cl_b, cd_b = self._first_quadrant(np.radians(base), aspect_ratio)
        cl = sign * np.where(reflected, -REFLECTED_LIFT_SCALE * cl_b, cl_b)
        return cl, cd_b

    def _first_quadrant(self, a: np.ndarray, aspect_ratio: float | Dual | None = None
                        ) -> tuple[np.ndarray, np.ndarray]:
        cd_max, k_l, k_d = self.viterna(aspect_ratio)
        stalled = value(a) > self.stall_rad
        cl_v, cd_v = viterna_coefficients(np.where(stalled, a, 1.0), cd_max, k_l, k_d)
        cl = np.where(stalled, cl_v, nominal_lift(a))
        cd = np.where(stalled, cd_v, nominal_drag(a))
        return cl, cd

    def describe(self) -> str:
        if self.post_stall:
            return (f"nominal airfoil (Swift section 6), Viterna-Corrigan post-stall past "
                    f"{NOMINAL_STALL_DEG:g} deg, aspect ratio {self.aspect_ratio:.4g}")
        return "nominal airfoil (Swift section 6), linear lift, no stall"


@dataclass(frozen=True, eq=False)
class Polar:
    """A tabulated airfoil polar, looked up by linear interpolation in alpha.

    Attributes
    ----------
    name: short name (file stem or bundled name).
    alpha_deg, cl, cd: strictly increasing angles (deg) and the coefficients there.
    cm: pitching moment coefficients, or None.
    reynolds: Reynolds number of the table, if known.
    source: where the table came from (file, and Reynolds block for CACTUS files).
    notes: repairs made while loading and extensions applied.
    """

    name: str
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray | None = None
    reynolds: float | None = None
    source: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def full_circle(self) -> bool:
        """True when the table spans -180..180 deg."""
        return is_full_circle(self.alpha_deg)

    def lookup_angle(self, alpha_deg: np.ndarray) -> np.ndarray:
        """The angle actually looked up: wrapped for full-circle tables, else clamped
        (:func:`table_angle`)."""
        return table_angle(alpha_deg, self.alpha_deg)

    def in_range(self, alpha_deg: np.ndarray) -> np.ndarray:
        """True where ``alpha_deg`` lies inside the table (always, for full circles)."""
        alpha_deg = np.asarray(alpha_deg, dtype=float)
        if self.full_circle:
            return np.ones(alpha_deg.shape, dtype=bool)
        return (alpha_deg >= self.alpha_deg[0]) & (alpha_deg <= self.alpha_deg[-1])

    def coefficients(self, alpha_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Return (CL, CD) at ``alpha_deg`` by linear interpolation."""
        a = self.lookup_angle(alpha_deg)
        return table_value(a, self.alpha_deg, self.cl), table_value(a, self.alpha_deg, self.cd)

    def describe(self) -> str:
        text = f"{self.name}: {len(self.alpha_deg)} rows, {self.alpha_deg[0]:g}..{self.alpha_deg[-1]:g} deg"
        if self.reynolds:
            text += f", Re {self.reynolds:.3g}"
        if self.source:
            text += f" ({self.source})"
        return text

    def viterna_extended(self, aspect_ratio: float, step_deg: float = 1.0) -> Polar:
        """Extend a table that stops short of +-180 deg with the Viterna-Corrigan model.

        The positive curve is fitted at the table's last angle, the negative (mirrored)
        curve at its first angle, so the extension is continuous with the table; past
        +-90 deg the module's reflection convention applies. Full-circle tables are
        returned unchanged (they are already extended, e.g. the NREL 5MW polars).
        """
        if self.full_circle:
            return self
        lo, hi = float(self.alpha_deg[0]), float(self.alpha_deg[-1])
        if not (0.0 < hi < 90.0) or not (-90.0 < lo < 0.0):
            raise InputError(
                f"Viterna extension needs a table whose first angle is in (-90, 0) deg and "
                f"last angle in (0, 90) deg; this one spans {lo:g}..{hi:g} deg",
                source=self.source or self.name, show_value=False)
        cl_hi, cd_hi = float(self.cl[-1]), float(self.cd[-1])
        cl_lo, cd_lo = float(self.cl[0]), float(self.cd[0])
        pos = viterna_constants(math.radians(hi), cl_hi, cd_hi, aspect_ratio)
        neg = viterna_constants(math.radians(-lo), -cl_lo, cd_lo, aspect_ratio)

        def first_half(a_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """Coefficients for -90 <= a <= 90 from the table and the two fits."""
            cl_t, cd_t = np.interp(a_deg, self.alpha_deg, self.cl), np.interp(
                a_deg, self.alpha_deg, self.cd)
            cl_p, cd_p = viterna_coefficients(np.radians(np.where(a_deg > hi, a_deg, 45.0)), *pos)
            cl_n, cd_n = viterna_coefficients(np.radians(np.where(a_deg < lo, -a_deg, 45.0)), *neg)
            cl = np.where(a_deg > hi, cl_p, np.where(a_deg < lo, -cl_n, cl_t))
            cd = np.where(a_deg > hi, cd_p, np.where(a_deg < lo, cd_n, cd_t))
            return cl, cd

        grid = np.arange(-180.0, 180.0 + step_deg / 2, step_deg)
        alpha = np.unique(np.concatenate([grid, self.alpha_deg]))
        inner = np.where(alpha > 90.0, 180.0 - alpha, np.where(alpha < -90.0, -180.0 - alpha, alpha))
        cl_b, cd_b = first_half(inner)
        reflected = np.abs(alpha) > 90.0
        cl = np.where(reflected, -REFLECTED_LIFT_SCALE * cl_b, cl_b)
        note = (f"Viterna-Corrigan extension, aspect ratio {aspect_ratio:.4g}, fitted at "
                f"{lo:g} and {hi:g} deg")
        return Polar(self.name, alpha, cl, cd_b, None, self.reynolds, self.source,
                     self.notes + (note,))


Airfoil = Polar | NominalAirfoil


# --------------------------------------------------------------------------- Reynolds sets


#: The lookup's work arrays that are not floats: name -> dtype (the solver's work arrays,
#: :data:`bem_sheet.hawt.workspace.WORK_ARRAYS`, give them the same types).
LOOKUP_DTYPES: dict[str, type] = {"af_bucket": np.intp, "af_row": np.intp, "af_up": bool}


class LookupArrays(dict):
    """Name -> a new work array of length ``m`` (dtype :data:`LOOKUP_DTYPES`, else float)
    on every lookup: the temporaries of :meth:`AirfoilSet.keyed_coefficients` when the
    caller keeps none (the same arrays as ``WorkViews(None, m)`` of the solver's workspace)."""

    def __init__(self, m: int) -> None:
        super().__init__()
        self.size = m

    def __missing__(self, name: str) -> np.ndarray:
        return np.empty(self.size, LOOKUP_DTYPES.get(name, float))


class KeyedPolar(NamedTuple):
    """C_L and C_D of a keyed lookup with the slopes of the table segments they lie on
    (:meth:`AirfoilSet.keyed_coefficients_and_slopes`; docs/theory.md eq. 10.7)."""

    #: Lift and drag coefficients (-), as :meth:`AirfoilSet.keyed_coefficients` gives them.
    cl: np.ndarray
    cd: np.ndarray
    #: dC_L/dalpha and dC_D/dalpha (per deg) of the linear segment each angle lies on.
    cl_slope_per_deg: np.ndarray
    cd_slope_per_deg: np.ndarray
    #: True when some angle lies within the node tolerance of a table angle.
    near_node: bool


class SegmentSlopes(NamedTuple):
    """The slopes of the table segments at a set of angles (:meth:`AirfoilSet.segment_slopes`;
    docs/theory.md eq. 10.7)."""

    #: dC_L/dalpha and dC_D/dalpha (per deg); 0 outside a clamped table and on analytic airfoils.
    cl_per_deg: np.ndarray
    cd_per_deg: np.ndarray
    #: True when some angle inside a table lies within the node tolerance of a table angle.
    near_node: bool
    #: True when some angle lies outside a table that is not a full circle (clamped there).
    clamped: bool


class AirfoilSet:
    """Several airfoils evaluated in one vectorized call.

    Elements carry an integer index into ``airfoils``. Tabulated polars are stacked
    into one table (each shifted by a multiple of 1000 deg), so a single
    ``numpy.interp`` looks up every element at once; nominal airfoils are evaluated
    in closed form.
    """

    _OFFSET = 1000.0

    def __init__(self, airfoils: list[Airfoil]) -> None:
        self.airfoils = list(airfoils)
        keys, cls, cds, lo, hi, full = [], [], [], [], [], []
        self._tab = np.zeros(len(self.airfoils), dtype=bool)
        for k, af in enumerate(self.airfoils):
            if isinstance(af, Polar):
                self._tab[k] = True
                keys.append(af.alpha_deg + k * self._OFFSET)
                cls.append(af.cl)
                cds.append(af.cd)
                lo.append(af.alpha_deg[0])
                hi.append(af.alpha_deg[-1])
                full.append(af.full_circle)
            else:
                lo.append(-np.inf)
                hi.append(np.inf)
                full.append(False)
        self._keys = np.concatenate(keys) if keys else np.zeros(0)
        self._cl = np.concatenate(cls) if cls else np.zeros(0)
        self._cd = np.concatenate(cds) if cds else np.zeros(0)
        self._lo = np.array(lo)
        self._hi = np.array(hi)
        self._full = np.array(full)
        self._nominal = tuple((k, af) for k, af in enumerate(self.airfoils)
                              if isinstance(af, NominalAirfoil))
        self._all_full_tables = bool(self._tab.all() and self._full.all())
        if self._keys.size >= 2:
            self._dk = np.diff(self._keys)
            self._dcl = np.diff(self._cl)
            self._dcd = np.diff(self._cd)
        if self._all_full_tables and self._keys.size >= 2:
            self._build_buckets()

    #: Width of the search buckets of :meth:`_locate` (deg).
    _BUCKET_DEG = 0.25

    def _build_buckets(self) -> None:
        """A uniform index over each airfoil's [-180, 180) deg: bucket b of airfoil k starts
        at the table row of the last angle at or below -180 + b h (less a margin far above
        rounding), so a lookup needs one gather and a few forward steps, not a binary
        search. :meth:`_locate` then returns exactly numpy.searchsorted's row."""
        h = self._BUCKET_DEG
        per = int(math.ceil(360.0 / h)) + 2
        k = np.arange(len(self.airfoils))[:, None] * self._OFFSET
        edges = (k - 180.0 + h * np.arange(per)[None, :]).ravel()
        margin = 1e-9
        last = self._keys.size - 2
        start = np.clip(np.searchsorted(self._keys, edges - margin, side="right") - 1, 0, last)
        end = np.clip(np.searchsorted(self._keys, edges + h + margin, side="right") - 1, 0, last)
        self._bucket_start = start.astype(np.intp)
        self._bucket_steps = int((end - start).max())
        self._bucket_per = per
        self._keys_padded = np.concatenate([self._keys, [np.inf]])

    @property
    def nominal_airfoils(self) -> tuple[tuple[int, NominalAirfoil], ...]:
        """The set's analytic (nominal) airfoils as (index, airfoil) pairs, in index order:
        the rows :meth:`coefficients` evaluates in closed form, not from the stacked table."""
        return self._nominal

    @property
    def keyed(self) -> bool:
        """True when every airfoil is a full-circle table: then :meth:`keyed_coefficients`
        looks every element up at once."""
        return self._all_full_tables

    def key_offsets(self, index: np.ndarray) -> np.ndarray:
        """The per-element shift into the stacked table (for :meth:`keyed_coefficients`)."""
        return np.asarray(index) * self._OFFSET

    def bucket_bases(self, index: np.ndarray) -> np.ndarray:
        """The per-element first bucket of its airfoil (for :meth:`keyed_coefficients`)."""
        return np.asarray(index, dtype=np.intp) * self._bucket_per

    def keyed_coefficients(self, alpha_deg: np.ndarray, offsets: np.ndarray,
                           bases: np.ndarray, scratch: Mapping[str, np.ndarray] | None = None
                           ) -> tuple[np.ndarray, np.ndarray]:
        """(CL, CD) when :attr:`keyed`, with ``offsets`` = :meth:`key_offsets` and ``bases``
        = :meth:`bucket_bases` of the elements' airfoil index (the solver computes them once
        per problem). ``scratch`` (name -> work array of alpha's length, a
        :class:`bem_sheet.hawt.workspace.WorkViews`) supplies the temporaries and the results
        when given, the caller then holding ``np.errstate(invalid="ignore")`` (nan angles);
        without it they are new arrays (:class:`LookupArrays`)."""
        if scratch is None:
            with np.errstate(invalid="ignore"):
                return self.keyed_coefficients(alpha_deg, offsets, bases,
                                               LookupArrays(alpha_deg.size))
        w = scratch
        key, i = self._keyed_rows(alpha_deg, offsets, bases, w)
        # linear interpolation of CL and CD between rows i and i + 1
        x = w["af_x"]
        frac = self._keys.take(i, out=w["af_frac"], mode="wrap")
        np.subtract(key, frac, out=frac)
        frac /= self._dk.take(i, out=x, mode="wrap")
        cl = self._dcl.take(i, out=w["af_cl"], mode="wrap")
        cl *= frac
        cl += self._cl.take(i, out=x, mode="wrap")
        cd = self._dcd.take(i, out=w["af_cd"], mode="wrap")
        cd *= frac
        cd += self._cd.take(i, out=x, mode="wrap")
        return cl, cd

    def keyed_coefficients_and_slopes(self, alpha_deg: np.ndarray, offsets: np.ndarray,
                                      bases: np.ndarray, node_tol_deg: float,
                                      scratch: Mapping[str, np.ndarray] | None = None
                                      ) -> KeyedPolar:
        """(C_L, C_D) as :meth:`keyed_coefficients` computes them (the same row, the same
        numbers), with the slopes of that row's segment, dC/dalpha = (C_{i+1} - C_i) /
        (alpha_{i+1} - alpha_i) per deg (docs/theory.md eq. 10.7: at a node the segment above,
        the row the lookup takes), and whether an angle lies within ``node_tol_deg`` (deg) of
        a table node, where the derivative from the other side differs.

        Only when :attr:`keyed`; ``offsets``, ``bases`` and ``scratch`` as for
        :meth:`keyed_coefficients` (the arrays returned are scratch's ``af_cl``, ``af_cd``,
        ``af_cl_slope`` and ``af_cd_slope``).
        """
        if scratch is None:
            with np.errstate(invalid="ignore"):
                return self.keyed_coefficients_and_slopes(alpha_deg, offsets, bases, node_tol_deg,
                                                          LookupArrays(alpha_deg.size))
        w = scratch
        key, i = self._keyed_rows(alpha_deg, offsets, bases, w)
        t = w["af_x"]
        start = self._keys.take(i, out=w["af_start"], mode="wrap")
        frac = np.subtract(key, start, out=w["af_frac"])
        width = self._dk.take(i, out=w["af_width"], mode="wrap")
        frac /= width
        cl_slope = self._dcl.take(i, out=w["af_cl_slope"], mode="wrap")
        cl = np.multiply(cl_slope, frac, out=w["af_cl"])
        cl += self._cl.take(i, out=t, mode="wrap")
        cd_slope = self._dcd.take(i, out=w["af_cd_slope"], mode="wrap")
        cd = np.multiply(cd_slope, frac, out=w["af_cd"])
        cd += self._cd.take(i, out=t, mode="wrap")
        cl_slope /= width  # the segment's rise over its width
        cd_slope /= width
        np.subtract(key, start, out=t)  # near the segment's lower node, else its upper one
        near = np.abs(t, out=t) <= node_tol_deg
        if not near.any():
            np.subtract(np.add(start, width, out=t), key, out=t)
            near = np.abs(t, out=t) <= node_tol_deg
        return KeyedPolar(cl, cd, cl_slope, cd_slope, bool(near.any()))

    def segment_slopes(self, alpha_deg: np.ndarray, index: np.ndarray,
                       node_tol_deg: float) -> SegmentSlopes:
        """dC_L/dalpha and dC_D/dalpha (per deg) of the tables' linear segments at
        ``alpha_deg`` (deg) for the elements' airfoil ``index`` (same shape), the segment
        chosen as :meth:`coefficients` chooses it (at a node the one above; docs/theory.md
        eq. 10.7); 0 outside a clamped table and on the nominal airfoils' rows. Also whether
        an angle inside a table lies within ``node_tol_deg`` (deg) of a node, and whether one
        lies outside a clamped table."""
        a = np.asarray(alpha_deg)
        s_cl = np.zeros(a.shape)
        s_cd = np.zeros(a.shape)
        near_node = clamped = False
        tab = self._tab[index]
        if tab.any():
            aa, idx = a[tab], index[tab]
            full = self._full[idx]
            lo, hi = self._lo[idx], self._hi[idx]
            look = np.where(full, wrap_deg(aa), np.clip(aa, lo, hi))
            key = look + idx * self._OFFSET
            keys = self._keys
            i = np.clip(np.searchsorted(keys, key, side="right") - 1, 0, keys.size - 2)
            dk = keys[i + 1] - keys[i]
            out = ~full & ((aa < lo) | (aa > hi))
            s_cl[tab] = np.where(out, 0.0, (self._cl[i + 1] - self._cl[i]) / dk)
            s_cd[tab] = np.where(out, 0.0, (self._cd[i + 1] - self._cd[i]) / dk)
            near = (np.abs(key - keys[i]) <= node_tol_deg) | (np.abs(keys[i + 1] - key) <= node_tol_deg)
            near_node = bool(np.any(near & ~out))
            clamped = bool(np.any(out))
        return SegmentSlopes(s_cl, s_cd, near_node, clamped)

    def _keyed_rows(self, alpha_deg: np.ndarray, offsets: np.ndarray, bases: np.ndarray,
                    w: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """The stacked-table key of each angle (scratch ``af_key``) and its row
        (:meth:`_locate`), the angles wrapped to [-180, 180) deg where needed."""
        if alpha_deg.size and -180.0 <= alpha_deg.min() and alpha_deg.max() < 180.0:
            wrapped = alpha_deg  # wrap_deg would return the same numbers
        else:
            wrapped = wrap_deg(alpha_deg)
        key = np.add(wrapped, offsets, out=w["af_key"])
        return key, self._locate(wrapped, key, bases, w)

    def _locate(self, wrapped: np.ndarray, key: np.ndarray, bases: np.ndarray,
                scratch: Mapping[str, np.ndarray] | None = None) -> np.ndarray:
        """The table row of each key: numpy.searchsorted(keys, key, "right") - 1 clipped to
        [0, n - 2], found through the bucket index (:meth:`_build_buckets`)."""
        w = scratch if scratch is not None else LookupArrays(key.size)
        b = w["af_bucket"]
        x = w["af_x"]
        np.add(wrapped, 180.0, out=x)
        x *= 1.0 / self._BUCKET_DEG
        if scratch is None:
            with np.errstate(invalid="ignore"):  # nan (alpha nan): any bucket; its row: nan
                np.copyto(b, x, casting="unsafe")  # truncation toward zero, as astype(intp)
        else:  # the solver's inner loop, which holds np.errstate itself
            np.copyto(b, x, casting="unsafe")
        np.maximum(b, 0, out=b)
        np.minimum(b, self._bucket_per - 1, out=b)
        b += bases
        i = self._bucket_start.take(b, out=w["af_row"], mode="wrap")
        kp = self._keys_padded
        up = w["af_up"]
        nxt = b  # reused: the bucket numbers are no longer needed
        for _ in range(self._bucket_steps):
            np.add(i, 1, out=nxt)
            np.less_equal(kp.take(nxt, out=x, mode="wrap"), key, out=up)
            i += up
        np.minimum(i, self._keys.size - 2, out=i)
        return i

    def _lookup(self, key: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Linear interpolation of CL and CD in the stacked table, one search for both."""
        i = np.clip(np.searchsorted(self._keys, key, side="right") - 1, 0, self._keys.size - 2)
        w = (key - self._keys[i]) / self._dk[i]
        return self._cl[i] + w * self._dcl[i], self._cd[i] + w * self._dcd[i]

    def coefficients(self, alpha_deg: np.ndarray, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(CL, CD) for each element; ``alpha_deg`` and ``index`` broadcast together."""
        alpha_deg, index = np.broadcast_arrays(np.asarray(alpha_deg, float), np.asarray(index))
        if self._all_full_tables:  # the common case: one interpolation for every element
            return self.keyed_coefficients(alpha_deg, self.key_offsets(index),
                                           self.bucket_bases(index))
        if len(self._nominal) == len(self.airfoils) == 1:
            return self._nominal[0][1].coefficients(alpha_deg)
        cl = np.empty(alpha_deg.shape)
        cd = np.empty(alpha_deg.shape)
        tab = self._tab[index]
        if tab.any():
            a = alpha_deg[tab]
            idx = index[tab]
            a = np.where(self._full[idx], wrap_deg(a), np.clip(a, self._lo[idx], self._hi[idx]))
            cl[tab], cd[tab] = self._lookup(a + idx * self._OFFSET)
        for k, af in self._nominal:
            m = index == k
            if m.any():
                cl[m], cd[m] = af.coefficients(alpha_deg[m])
        return cl, cd

    def breakpoints_deg(self) -> np.ndarray:
        """The tables' angles of attack (deg), one row per airfoil, nan-padded (a nominal
        airfoil's row is all nan): where CL and CD, interpolated linearly, have kinks."""
        bp = self.__dict__.get("_breakpoints")
        if bp is None:
            rows = [af.alpha_deg if isinstance(af, Polar) else np.zeros(0)
                    for af in self.airfoils]
            bp = np.full((len(rows), max(1, max(r.size for r in rows))), np.nan)
            for k, row in enumerate(rows):
                bp[k, :row.size] = row
            self._breakpoints = bp
        return bp

    def in_range(self, alpha_deg: np.ndarray, index: np.ndarray) -> np.ndarray:
        """False where a table is clamped because alpha lies outside it."""
        alpha_deg, index = np.broadcast_arrays(np.asarray(alpha_deg, float), np.asarray(index))
        full = self._full[index]
        return full | ((alpha_deg >= self._lo[index]) & (alpha_deg <= self._hi[index]))
