"""What a case is: its dataclasses (rotor, blade, operating point, model switches, control,
design and site), the names of the models a case may choose, and the ranges its values
must lie in.

A :class:`Case` is validated when it is made: the input layer (:mod:`bem_sheet.inputs`)
builds one from a file with the checks here and in :mod:`bem_sheet.model.values`, and
:meth:`Case.with_overrides` runs the same checks on the values it replaces. The physics
(:mod:`bem_sheet.hawt`, :mod:`bem_sheet.vawt`) takes a Case and never reads a file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..deprecation import moved_names
from ..errors import InputError
from ..numerics.quadrature import element_widths
from .airfoil import Airfoil, AirfoilSet, NominalAirfoil, Polar
from .constants import RPM_TO_RAD_S
from .geometry import station_geometry, swept_radius
from .values import boolean, choice, integer, number

#: Names of the HAWT high-induction corrections a case may ask for (``[model]
#: high_induction``); their equations are the table :data:`bem_sheet.hawt.element.HIGH_INDUCTION`,
#: keyed by these names (tests/test_element.py checks the two agree). The old name of this
#: tuple, ``HIGH_INDUCTION``, still resolves with a DeprecationWarning.
HIGH_INDUCTION_MODELS = ("none", "glauert", "buhl", "spera")
POST_STALL = ("none", "viterna")
ROOT_CHOICES = ("tightest", "ning")  # hawt.solvers.solve_bracket: which root where several
#: Names of the stall-delay models (``[model] stall_delay``, docs/theory.md section 9; their
#: equations are :mod:`bem_sheet.hawt.stall_delay`).
STALL_DELAY = ("none", "snel", "du-selig", "chaviaropoulos-hansen")
SKEW_CORRECTION = ("none", "pitt-peters")
INTEGRATION = ("midpoint", "trapezoid")
SOLVERS = ("bracket", "fixed-point")
#: Swift's starting guess for the axial induction factor (Swift section 5.2).
SWIFT_INITIAL_A = 0.333

#: Largest wind speed (m/s) and tip speed ratio a case may ask for: past them the BEM
#: equations still have roots, but no rotor operates there (a wind speed of 1e-300 m/s gives
#: a = 1e15 in the propeller-brake branch and a CP of 1e21).
MAX_WIND_SPEED_M_S = 200.0
MAX_TIP_SPEED_RATIO = 200.0
#: Largest tip radius (m) any rotor may have (the largest built are near 140 m); past it
#: the loads (rho V^2 R^2 ...) leave floating point long before the physics ends.
MAX_TIP_RADIUS_M = 1000.0
#: Most blades a rotor may have.
MAX_BLADES = 20




@dataclass(frozen=True)
class Rotor:
    """Rotor geometry: blade count B and radii (m), and where the rotor is not flat
    (docs/theory.md section 7): precone and shaft tilt (deg, CCBlade's signs: positive
    precone cones the blades upwind, x_az = -r sin(precone); positive tilt is the usual
    upward tilt of an upwind rotor; ElastoDyn's PreCone and ShftTilt have the opposite signs), the
    hub height (m, for shear), and the prebend and presweep of the tip (m; the stations
    carry their own)."""

    blades: int
    tip_radius_m: float
    hub_radius_m: float = 0.0
    precone_deg: float = 0.0
    tilt_deg: float = 0.0
    hub_height_m: float | None = None
    prebend_tip_m: float = 0.0
    presweep_tip_m: float = 0.0

    @property
    def swept_radius_m(self) -> float:
        """R cos(precone) (eq. G10): the radius of the disc that normalises Cp, Ct and Cq
        (the current CCBlade's convention; R when there is no precone)."""
        return swept_radius(self.tip_radius_m, math.radians(self.precone_deg))


@dataclass(frozen=True, eq=False)
class Blade:
    """The blade as blade elements (one per Table 2 row).

    ``r_m`` are element centres (uniform sections: r_i = R_hub + (i - 1/2)(R - R_hub)/n,
    Swift eq. 5.2) or the stations of a table; ``airfoil_index`` points into
    ``airfoils`` (one entry per distinct airfoil, as loaded, before post-stall).
    """

    r_m: np.ndarray
    chord_m: np.ndarray
    twist_deg: np.ndarray
    airfoil_names: tuple[str, ...]
    airfoils: tuple[Airfoil, ...]
    airfoil_index: np.ndarray
    layout: str  # "uniform" or "stations"
    stations_file: str | None = None
    reynolds: float | None = None
    prebend_m: np.ndarray | None = None
    """Out-of-plane offset of each station (m, positive downwind), None: straight."""
    presweep_m: np.ndarray | None = None
    """In-plane offset of each station (m), None: straight."""

    @property
    def sections(self) -> int:
        return int(self.r_m.size)

    @property
    def uniform_chord_m(self) -> float | None:
        """The chord when the blade is uniform, else None."""
        return float(self.chord_m[0]) if self.layout == "uniform" else None


@dataclass(frozen=True)
class Operating:
    """Operating point: wind speed V (m/s), rotor speed omega (rad/s), pitch (deg), rho."""

    wind_speed_m_s: float
    omega_rad_s: float
    pitch_deg: float = 0.0
    air_density_kg_m3: float = 1.225
    yaw_deg: float = 0.0
    shear_exponent: float = 0.0

    @property
    def rotor_speed_rpm(self) -> float:
        """The rotor speed in rpm: omega / RPM_TO_RAD_S."""
        return self.omega_rad_s / RPM_TO_RAD_S


@dataclass(frozen=True)
class Model:
    """Model switches and solver settings (all off = Swift's basic spreadsheet)."""

    tangential_induction: bool = False
    tip_loss: bool = False
    hub_loss: bool = False
    high_induction: str = "none"
    post_stall: str = "none"
    aspect_ratio: float | None = None
    integration: str = "midpoint"
    solver: str = "bracket"
    initial_a: float = SWIFT_INITIAL_A
    relaxation: float = 1.0
    max_iterations: int = 500
    tolerance: float = 1e-10
    sectors: int | None = None
    stall_delay: str = "none"  # STALL_DELAY (docs/theory.md section 9)
    skew_correction: str = "none"  # none | pitt-peters (docs/theory.md section 9)
    skew_momentum: bool = False  # Glauert's momentum balance of a yawed rotor
    root_choice: str = "tightest"  # tightest | ning (solvers.solve_bracket, theory.md 9.8)


@dataclass(frozen=True)
class Control:
    """The turbine's controller (the optional ``[control]`` table): variable speed below
    rated, pitch to feather above (docs/theory.md section 6). Powers in W, speeds in m/s and
    rpm, pitch in deg. ``rated_power_W`` is the electrical power held in region 3
    (aerodynamic power x ``drivetrain_efficiency``; with the default efficiency 1 the two
    are the same). ``optimal_tsr`` None: the TSR of maximum Cp at fine pitch, found."""

    rated_power_W: float
    cut_in_wind_m_s: float
    cut_out_wind_m_s: float
    min_rotor_speed_rpm: float
    max_rotor_speed_rpm: float
    optimal_tsr: float | None = None
    fine_pitch_deg: float = 0.0
    drivetrain_efficiency: float = 1.0
    #: WISDEM's drivetrain losses (c, l, q): eta = 1 - (c/P + l + q P), P the fraction of
    #: rated power; None: the constant ``drivetrain_efficiency``.
    drivetrain_losses: tuple[float, float, float] | None = None
    #: ROSCO's PS_Percent: thrust capped at this fraction of the unconstrained peak thrust
    #: by pitching; None: no peak shaving.
    peak_shaving: float | None = None
    #: WISDEM's fix_pitch_regI12: region 1.5 held at fine pitch (as Jonkman's NREL 5-MW
    #: controller) instead of the pitch of most power.
    fix_pitch_region_1_5: bool = False


CONTROL_KEYS = tuple(Control.__dataclass_fields__)

DESIGN_METHODS = ("betz", "schmitz", "glauert-tiploss-drag")


@dataclass(frozen=True)
class DesignSpec:
    """How a station blade was designed (the optional ``[design]`` table that ``bem-sheet
    design`` writes): the workbook then adds a live Design sheet. Angles in deg."""

    method: str
    design_tsr: float
    cl_design: float
    alpha_design_deg: float
    cd_design: float
    pitch_deg: float = 0.0
    max_chord_m: float | None = None


@dataclass(frozen=True)
class Site:
    """The wind site of the annual energy (the optional ``[site]`` table): the annual mean
    wind speed (m/s, None: not given) and the Weibull shape k (2 = Rayleigh) of the IEC
    61400-12-1 bin method (docs/theory.md section 6)."""

    mean_wind_m_s: float | None = None
    weibull_k: float = 2.0


@dataclass(frozen=True, eq=False)
class Case:
    """A validated case: title, rotor, blade, operating point and model (and the optional
    controller, design and site). The readers of :mod:`bem_sheet.inputs` make one from a
    file (``bem_sheet.load_case``); :meth:`with_overrides` makes a validated copy."""

    title: str
    rotor: Rotor
    blade: Blade
    operating: Operating
    model: Model
    path: Path | None = None
    raw: dict[str, Any] = field(default_factory=dict)
    control: Control | None = None
    design: DesignSpec | None = None
    site: Site | None = None

    @property
    def tip_speed_ratio(self) -> float:
        """lambda = omega R / V (Swift eq. 2.7)."""
        return self.operating.omega_rad_s * self.rotor.tip_radius_m / self.operating.wind_speed_m_s

    @property
    def flat(self) -> bool:
        """True when the rotor is Swift's flat disc: no precone, tilt, prebend, presweep,
        yaw or shear (docs/theory.md section 7 then reduces to sections 1-3 exactly)."""
        rot, b, op = self.rotor, self.blade, self.operating
        return (rot.precone_deg == 0 and rot.tilt_deg == 0 and op.yaw_deg == 0
                and op.shear_exponent == 0 and b.prebend_m is None and b.presweep_m is None)

    @property
    def azimuth_dependent(self) -> bool:
        """True when the flow differs around the rotor (tilt, yaw or shear)."""
        op = self.operating
        return self.rotor.tilt_deg != 0 or op.yaw_deg != 0 or op.shear_exponent != 0

    @property
    def sectors(self) -> int:
        """Azimuth sectors the solver averages over: ``model.sectors`` if given, else 4
        when tilt, yaw or shear make the flow depend on azimuth (as CCBlade), else 1."""
        if self.model.sectors is not None:
            return self.model.sectors
        return 4 if self.azimuth_dependent else 1

    def flattened(self) -> Case:
        """The same rotor without precone, tilt, prebend, presweep, yaw or shear."""
        return replace(
            self,
            rotor=replace(self.rotor, precone_deg=0.0, tilt_deg=0.0, prebend_tip_m=0.0,
                          presweep_tip_m=0.0),
            blade=replace(self.blade, prebend_m=None, presweep_m=None),
            operating=replace(self.operating, yaw_deg=0.0, shear_exponent=0.0),
            model=replace(self.model, sectors=None))

    def station_geometry(self) -> dict[str, np.ndarray]:
        """x_az, y_az, z_az (m), local cone (rad) and the cone projecting the thrust (rad)
        of every station (eqs G1-G4; :func:`.geometry.station_geometry`)."""
        b, rot = self.blade, self.rotor
        zeros = np.zeros(b.sections)
        return station_geometry(b.r_m, zeros if b.prebend_m is None else b.prebend_m,
                                zeros if b.presweep_m is None else b.presweep_m,
                                math.radians(rot.precone_deg), rot.hub_radius_m,
                                rot.tip_radius_m, rot.prebend_tip_m, rot.presweep_tip_m)

    @property
    def aspect_ratio(self) -> float:
        """The Viterna aspect ratio: the model's, else blade span / mean chord."""
        if self.model.aspect_ratio is not None:
            return self.model.aspect_ratio
        return default_aspect_ratio(self.rotor, self.blade)

    def effective_airfoils(self) -> list[Airfoil]:
        """The airfoils as the solver uses them, with the post-stall model applied."""
        out: list[Airfoil] = []
        for af in self.blade.airfoils:
            if self.model.post_stall == "viterna":
                if isinstance(af, NominalAirfoil):
                    af = NominalAirfoil(post_stall=True, aspect_ratio=self.aspect_ratio)
                elif isinstance(af, Polar):
                    af = af.viterna_extended(self.aspect_ratio)
            out.append(af)
        return out

    @cached_property
    def solver_airfoils(self) -> AirfoilSet:
        """:meth:`effective_airfoils` stacked for the solver's one-call lookup, built once
        per case (a case is frozen; every solve of it reads the same tables)."""
        return AirfoilSet(self.effective_airfoils())

    def with_overrides(self, **overrides: Any) -> Case:
        """A copy with operating-point or model values replaced (validated).

        Keys: any field of :class:`Operating` or :class:`Model`, ``rotor_speed_rpm``,
        ``title``, and the rotor's ``precone_deg``, ``tilt_deg``, ``hub_height_m``.
        """
        op: dict[str, Any] = {}
        model: dict[str, Any] = {}
        rot: dict[str, Any] = {}
        title = self.title
        src = "override"
        for key, value in overrides.items():
            if value is None:
                continue
            if key == "rotor_speed_rpm":
                op["omega_rad_s"] = number(value, src, key, low=0.0, low_open=True) * RPM_TO_RAD_S
            elif key in Operating.__dataclass_fields__:
                op[key] = value
            elif key in Model.__dataclass_fields__:
                model[key] = value
            elif key == "title":
                title = str(value)
            elif key in ROTOR_OVERRIDES:
                rot[key] = value
            else:
                allowed = sorted([*Operating.__dataclass_fields__, *Model.__dataclass_fields__,
                                  *ROTOR_OVERRIDES, "rotor_speed_rpm", "title"])
                raise InputError(f"unknown override; allowed: {', '.join(allowed)}", key=key,
                                 value=value)
        rotor = self.rotor
        if rot:
            rotor = replace(rotor, **check_rotor_geometry({**rotor.__dict__, **rot}, src))
        operating = check_operating({**self.operating.__dict__, **op}, src, rotor)
        new_model = check_model({**self.model.__dict__, **model}, src, rotor)
        out = replace(self, title=title, rotor=rotor, operating=operating, model=new_model)
        check_geometry_together(out, src)
        return out


#: Rotor fields :meth:`Case.with_overrides` accepts.
ROTOR_OVERRIDES = ("precone_deg", "tilt_deg", "hub_height_m")
#: The rotor's geometry keys of docs/theory.md section 7.
GEOMETRY_KEYS = ("precone_deg", "tilt_deg", "hub_height_m", "prebend_tip_m", "presweep_tip_m")


def check_rotor_geometry(t: dict[str, Any], src: str) -> dict[str, Any]:
    """The rotor's geometry keys (section 7), validated; absent keys take their defaults."""
    tip = float(t["tip_radius_m"])
    out: dict[str, Any] = {
        "precone_deg": number(t.get("precone_deg", 0.0), src, "rotor.precone_deg", low=-45.0,
                              high=45.0),
        "tilt_deg": number(t.get("tilt_deg", 0.0), src, "rotor.tilt_deg", low=-45.0, high=45.0),
        "hub_height_m": None if t.get("hub_height_m") is None else number(
            t["hub_height_m"], src, "rotor.hub_height_m", low=0.0, low_open=True),
    }
    for key in ("prebend_tip_m", "presweep_tip_m"):
        out[key] = number(t.get(key, 0.0), src, f"rotor.{key}", low=-tip, high=tip)
    return out


def check_geometry_together(case: Case, src: str) -> None:
    """Shear needs a hub height that keeps the whole rotor above the ground."""
    op, rot = case.operating, case.rotor
    if op.shear_exponent == 0:
        return
    if rot.hub_height_m is None:
        raise InputError("a shear exponent needs rotor.hub_height_m", source=src,
                         key="operating.shear_exponent", value=op.shear_exponent)
    g = case.station_geometry()
    reach = float(np.max(np.hypot(np.hypot(g["x_az"], g["y_az"]), g["z_az"])))
    reach = max(reach, rot.tip_radius_m)
    if rot.hub_height_m <= reach:
        raise InputError(f"must exceed the rotor's reach from the hub ({reach:g} m) for the "
                         f"shear profile (1 + h/H)^alpha", source=src, key="rotor.hub_height_m",
                         value=rot.hub_height_m)


def default_aspect_ratio(rotor: Rotor | None = None, blade: Blade | None = None, *,
                         r_m: Any = None, chord_m: Any = None, hub_radius_m: Any = None,
                         tip_radius_m: Any = None) -> Any:
    """The Viterna extension's default aspect ratio AR = span / mean chord (-), span S =
    R - R_hub, the mean chord by the element widths w (numerics.quadrature.element_widths):
    AR = S sum(w) / sum(c w) = S^2 / sum(c w) (docs/theory.md eqs 10.12, 10.22).

    Parameters
    ----------
    rotor : Rotor, optional
        Gives R (``tip_radius_m``) and R_hub (``hub_radius_m``) where they are not passed.
    blade : Blade, optional
        Gives the station radii r (``r_m``) and chords c (``chord_m``) where they are not
        passed.
    r_m, chord_m : array_like or forward-mode number, optional
        Station radii and chords (m).
    hub_radius_m, tip_radius_m : float or forward-mode number, optional
        R_hub and R (m).

    Returns
    -------
    float or forward-mode number
        AR: a float of a rotor and a blade; a :class:`~bem_sheet.numerics.dual.Dual` where
        any input is one (its derivatives those of the same operations: the Jacobian
        sheet's and the gradient pass's dAR/dc_j, dAR/dr_j, dAR/dR, dAR/dR_hub).
        ``default_aspect_ratio.formula(span, chord, width)`` is its spreadsheet text of
        the cell ``span`` (S) and the ranges ``chord`` and ``width`` (c_j, w_j).
    """
    hub = rotor.hub_radius_m if hub_radius_m is None else hub_radius_m
    tip = rotor.tip_radius_m if tip_radius_m is None else tip_radius_m
    r = blade.r_m if r_m is None else r_m
    chord = blade.chord_m if chord_m is None else chord_m
    span = tip - hub
    widths = element_widths(r, hub, tip)
    mean_chord = (chord * widths).sum() / widths.sum()
    if isinstance(mean_chord, np.floating):  # arrays: a float, as before
        mean_chord = float(mean_chord)
    return span / mean_chord


default_aspect_ratio.formula = (  # type: ignore[attr-defined]
    lambda span, chord, width: f"{span}/(SUMPRODUCT({chord},{width})/SUM({width}))")


def check_tip_speed_ratio(tsr: Any, src: str, key: str) -> None:
    """Raise when a tip speed ratio (one or many) is outside (0, MAX_TIP_SPEED_RATIO]."""
    arr = np.atleast_1d(np.asarray(tsr, dtype=float))
    bad = ~(np.isfinite(arr) & (arr > 0) & (arr <= MAX_TIP_SPEED_RATIO))
    if bad.any():
        raise InputError(f"gives a tip speed ratio omega R / V of {float(arr[bad][0]):.6g}; "
                         f"allowed: (0, {MAX_TIP_SPEED_RATIO:g}]", source=src, key=key,
                         show_value=False)


def check_operating(v: dict[str, Any], src: str, rotor: Rotor | None = None) -> Operating:
    """The :class:`Operating` point of values ``v`` (``wind_speed_m_s``, ``omega_rad_s`` and the
    optional fields), each in its range, and with ``rotor`` the tip speed ratio too."""
    op = Operating(
        wind_speed_m_s=number(v["wind_speed_m_s"], src, "operating.wind_speed_m_s", low=0.0,
                               high=MAX_WIND_SPEED_M_S, low_open=True),
        omega_rad_s=number(v["omega_rad_s"], src, "operating.omega_rad_s", low=0.0,
                            low_open=True),
        pitch_deg=number(v.get("pitch_deg", 0.0), src, "operating.pitch_deg", low=-90.0,
                          high=90.0),
        air_density_kg_m3=number(v.get("air_density_kg_m3", 1.225), src,
                                  "operating.air_density_kg_m3", low=0.0, low_open=True),
        yaw_deg=number(v.get("yaw_deg", 0.0), src, "operating.yaw_deg", low=-60.0, high=60.0),
        shear_exponent=number(v.get("shear_exponent", 0.0), src, "operating.shear_exponent",
                              low=-1.0, high=1.0),
    )
    if rotor is not None:
        check_tip_speed_ratio(op.omega_rad_s * rotor.tip_radius_m / op.wind_speed_m_s, src,
                              "operating.wind_speed_m_s and omega_rad_s")
    return op


def check_model(v: dict[str, Any], src: str, rotor: Rotor) -> Model:
    """The :class:`Model` of values ``v`` (every field of Model), each switch one of its
    names and each setting in its range; hub loss needs a hub."""
    m = Model(
        tangential_induction=boolean(v["tangential_induction"], src, "model.tangential_induction"),
        tip_loss=boolean(v["tip_loss"], src, "model.tip_loss"),
        hub_loss=boolean(v["hub_loss"], src, "model.hub_loss"),
        high_induction=choice(v["high_induction"], src, "model.high_induction",
                              HIGH_INDUCTION_MODELS),
        post_stall=choice(v["post_stall"], src, "model.post_stall", POST_STALL),
        aspect_ratio=None if v["aspect_ratio"] is None else number(
            v["aspect_ratio"], src, "model.aspect_ratio", low=0.0, low_open=True),
        integration=choice(v["integration"], src, "model.integration", INTEGRATION),
        solver=choice(v["solver"], src, "model.solver", SOLVERS),
        initial_a=number(v["initial_a"], src, "model.initial_a", low=-1.0, high=1.0,
                          high_open=True),
        relaxation=number(v["relaxation"], src, "model.relaxation", low=0.0, high=1.0,
                           low_open=True),
        max_iterations=integer(v["max_iterations"], src, "model.max_iterations", low=1,
                                high=100000),
        tolerance=number(v["tolerance"], src, "model.tolerance", low=0.0, low_open=True),
        sectors=None if v.get("sectors") is None else integer(v["sectors"], src, "model.sectors",
                                                              low=1, high=360),
        stall_delay=choice(v.get("stall_delay", "none"), src, "model.stall_delay", STALL_DELAY),
        skew_correction=choice(v.get("skew_correction", "none"), src, "model.skew_correction",
                               SKEW_CORRECTION),
        skew_momentum=boolean(v.get("skew_momentum", False), src, "model.skew_momentum"),
        root_choice=choice(v.get("root_choice", "tightest"), src, "model.root_choice",
                           ROOT_CHOICES),
    )
    if m.hub_loss and rotor.hub_radius_m <= 0:
        raise InputError("hub loss needs rotor.hub_radius_m > 0", source=src,
                         key="model.hub_loss", value=True)
    return m


__all__ = [
    "CONTROL_KEYS", "DESIGN_METHODS", "GEOMETRY_KEYS", "HIGH_INDUCTION_MODELS", "INTEGRATION",
    "MAX_BLADES", "MAX_TIP_RADIUS_M", "MAX_TIP_SPEED_RATIO", "MAX_WIND_SPEED_M_S", "POST_STALL",
    "ROOT_CHOICES", "ROTOR_OVERRIDES", "SKEW_CORRECTION", "SOLVERS", "STALL_DELAY",
    "SWIFT_INITIAL_A", "Blade", "Case", "Control", "DesignSpec", "Model", "Operating", "Rotor",
    "Site", "check_geometry_together", "check_model", "check_operating", "check_rotor_geometry",
    "check_tip_speed_ratio", "default_aspect_ratio",
]

__getattr__ = moved_names(__name__, {"HIGH_INDUCTION": "bem_sheet.model.case:HIGH_INDUCTION_MODELS"})
