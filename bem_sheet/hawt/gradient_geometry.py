"""The rotor geometry on forward-mode numbers, for the gradients (docs/theory.md eqs G1-G10,
10.6 and 10.10).

The station and sector quantities the element inputs follow from (the velocity factors of
eqs G7-G8, the integration weights, the thrust projection and the torque arm) as
:class:`~bem_sheet.numerics.dual.Dual` numbers over the geometry seeds: the radii in three
colours (a station's radius moves its own and its two neighbours' cone angles and weights,
so stations three apart never share an element: eq. 10.6), precone, tilt, yaw, shear, tip
and hub radius. No equation of the geometry is restated here: the functions of
:mod:`bem_sheet.model.geometry` and :mod:`.geometry` (written for arrays and duals alike) are
evaluated on the seeds.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from ..model.case import Case
from ..model.geometry import span_weights, station_geometry
from ..numerics.dual import Dual
from .geometry import radial_wind_factor, sector_azimuths, velocity_coefficients
from .skew import inflow_skew_cosine

_DEG = math.pi / 180.0
#: The station geometry's duals per case (a case is frozen; power curves and optimisers
#: differentiate the same case many times).
_GEOMETRY: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def cached_geometry(case: Case) -> tuple[dict[str, Dual], list[str], list[str]]:
    """:func:`geometry_duals` of ``case``, computed once per case."""
    cached = _GEOMETRY.get(case)
    if cached is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            cached = _GEOMETRY[case] = geometry_duals(case)
    return cached


def geometry_duals(case: Case) -> tuple[dict[str, Dual], list[str], list[str]]:
    """Station and sector quantities as duals over the geometry seeds (eqs G1-G10):
    r colours r0, r1, r2 (station j seeds colour j mod 3), precone, tilt, yaw, shear, tip and
    hub radius (all per deg / per m / per unit). Returns (quantities, seed names, notes).

    The quantities are the geometry's own functions (:func:`.model.geometry.station_geometry`,
    :func:`.model.geometry.span_weights`, :func:`.geometry.velocity_coefficients`,
    :func:`.geometry.radial_wind_factor`) evaluated on the seeds: ``A``, ``B``, ``C``, ``Z``
    (V_x = V A - Omega B, V_y = V C + Omega Z, eqs G5-G8) and ``npsi`` (eq. 9.12) per
    (sector, station), ``z`` (the torque's arm z_az), ``cos_tc`` (the thrust's projection)
    and ``w`` (the integration weights over the sectors, G9) per station, ``cchi`` = cos yaw
    cos tilt (eq. 9.9)."""
    b, rot, op = case.blade, case.rotor, case.operating
    n = b.sections
    nc = min(3, n)
    names = [f"r{m}" for m in range(nc)] + ["precone_deg", "tilt_deg", "yaw_deg",
                                             "shear_exponent", "tip_radius_m", "hub_radius_m"]
    K = len(names)
    ix = {nm: i for i, nm in enumerate(names)}
    dr = np.zeros((K, n))
    dr[np.arange(n) % 3, np.arange(n)] = 1.0
    r = Dual(b.r_m, dr)
    beta = Dual.seed(math.radians(rot.precone_deg), ix["precone_deg"], K, _DEG)
    tilt = Dual.seed(math.radians(rot.tilt_deg), ix["tilt_deg"], K, _DEG)
    yaw = Dual.seed(math.radians(op.yaw_deg), ix["yaw_deg"], K, _DEG)
    shear = Dual.seed(op.shear_exponent, ix["shear_exponent"], K)
    tip = Dual.seed(rot.tip_radius_m, ix["tip_radius_m"], K)
    hub = Dual.seed(rot.hub_radius_m, ix["hub_radius_m"], K)
    zeros = np.zeros(n)
    g = station_geometry(r, zeros if b.prebend_m is None else b.prebend_m,
                         zeros if b.presweep_m is None else b.presweep_m, beta, hub, tip,
                         rot.prebend_tip_m, rot.presweep_tip_m)  # G1-G4
    w = span_weights(case.model.integration, r, hub, tip, b.prebend_m, b.presweep_m,
                     rot.prebend_tip_m, rot.presweep_tip_m)  # along the arc length (G9)
    sec = case.sectors
    if sec > 1:
        w = w / sec
    sec_geo = geometry_sectors(case)
    az = sector_azimuths(sec_geo)[:, None]
    notes = []
    if rot.hub_height_m is None:
        shear = 0.0
        notes.append("shear_exponent: no rotor.hub_height_m, so no shear profile; its "
                     "derivative is given as 0")
    A, B, C, Z = velocity_coefficients(g["x_az"], g["y_az"], g["z_az"], g["cone"], az,
                                       tilt_rad=tilt, yaw_rad=yaw,
                                       hub_height_m=rot.hub_height_m, shear_exponent=shear)
    npsi = radial_wind_factor(az, tilt, yaw)  # (sec, 1): the radial wind's azimuth factor (9.12)
    out = {"A": A, "B": B + 0.0 * A, "C": C + 0.0 * A, "Z": Z + 0.0 * A, "npsi": npsi + 0.0 * A}
    if sec_geo != sec:
        out = {k: (v.sum(axis=0) / sec_geo).reshape(1, n) for k, v in out.items()}
    out.update({"z": g["z_az"], "cos_tc": np.cos(g["thrust_cone"]), "w": w,
                "cchi": inflow_skew_cosine(yaw, tilt)})
    return out, names, notes


def geometry_sectors(case: Case) -> int:
    """The sectors the geometry's derivatives are taken over: the case's, except that an
    axisymmetric rotor solved with one sector takes its derivatives in tilt, yaw and shear
    from the sector average it becomes when they leave zero (4 sectors, eq. 10.10)."""
    return 4 if case.sectors == 1 and case.model.sectors is None else case.sectors
