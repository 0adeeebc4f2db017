"""The rotor geometry on forward-mode numbers, for the gradients (docs/theory.md eqs G1-G10,
10.6 and 10.10).

The station and sector quantities the element inputs follow from (the velocity factors of
eqs G7-G8, the integration weights, the thrust projection and the torque arm) as
:class:`~bem_sheet.numerics.dual.Dual` numbers over the geometry seeds: the radii in three
colours (a station's radius moves its own and its two neighbours' cone angles and weights,
so stations three apart never share an element: eq. 10.6), precone, tilt, yaw, shear, tip
and hub radius.
"""

from __future__ import annotations

import math
import weakref
from typing import Any

import numpy as np

from ..model.case import Case
from ..numerics.dual import Dual, concatenate, cumsum
from .geometry import sector_azimuths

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


def _local_cone(x: Dual, z: Dual) -> Dual:
    """Eq. G4 on duals (geometry.local_cone)."""
    n = x.size
    if n == 1:
        return Dual.const(np.zeros(1), x.seeds)
    seg = np.arctan2(-(x[1:] - x[:-1]), z[1:] - z[:-1])
    return concatenate([seg[:1], 0.5 * (seg[:-1] + seg[1:]), seg[-1:]])


def integration_weights_dual(kind: str, x: Dual, hub: Any, tip: Any) -> Dual:
    """The integration weights on forward-mode numbers: ``kind`` "trapezoid"
    (case.trapezoid_weights) or the element widths (case.element_widths), of the stations
    ``x`` between ``hub`` and ``tip`` (m)."""
    k = x.seeds
    hub = hub if isinstance(hub, Dual) else Dual.const(np.atleast_1d(hub), k)
    tip = tip if isinstance(tip, Dual) else Dual.const(np.atleast_1d(tip), k)
    hub, tip = hub.reshape(1), tip.reshape(1)
    if kind == "trapezoid":
        xx = concatenate([hub, x, tip])
        return 0.5 * (xx[2:] - xx[:-2])
    edges = concatenate([hub, 0.5 * (x[1:] + x[:-1]), tip])
    return edges[1:] - edges[:-1]


def geometry_duals(case: Case) -> tuple[dict[str, Dual], list[str], list[str]]:
    """Station and sector quantities as duals over the geometry seeds (eqs G1-G10):
    r colours r0, r1, r2 (station j seeds colour j mod 3), precone, tilt, yaw, shear, tip and
    hub radius (all per deg / per m / per unit). Returns (quantities, seed names, notes)."""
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
    pb = zeros if b.prebend_m is None else np.asarray(b.prebend_m, float)
    ps = zeros if b.presweep_m is None else np.asarray(b.presweep_m, float)
    sb, cb = np.sin(beta), np.cos(beta)
    x = -r * sb + pb * cb  # G1
    z = r * cb + pb * sb  # G2
    y = Dual.const(ps, K)  # G3
    cone = _local_cone(x, z)  # G4
    hub1, tip1 = hub.reshape(1), tip.reshape(1)
    xf = concatenate([-hub1 * sb, x, -tip1 * sb + rot.prebend_tip_m * cb])
    zf = concatenate([hub1 * cb, z, tip1 * cb + rot.prebend_tip_m * sb])
    thrust_cone = _local_cone(xf, zf)[1:-1]
    kind = case.model.integration
    if b.prebend_m is None and b.presweep_m is None:
        w = integration_weights_dual(kind, r, hub, tip)
    else:  # along the arc length (G9)
        rr = concatenate([hub1, r, tip1])
        pp = np.concatenate([[0.0], pb, [rot.prebend_tip_m]])
        qq = np.concatenate([[0.0], ps, [rot.presweep_tip_m]])
        step = np.sqrt(np.diff(pp) ** 2 + np.diff(qq) ** 2 + (rr[1:] - rr[:-1]) ** 2)
        s = concatenate([Dual.const(np.zeros(1), K), cumsum(step)])
        w = integration_weights_dual(kind, s[1:-1], 0.0, s[-1:])
    sec = case.sectors
    if sec > 1:
        w = w / sec
    # an axisymmetric rotor is solved with one sector; its derivatives in tilt, yaw and shear
    # are those of the sector average it becomes when they leave zero (4 sectors, eq. 10.10)
    sec_geo = 4 if sec == 1 and case.model.sectors is None else sec
    az = sector_azimuths(sec_geo)[:, None]
    sa, ca = np.sin(az), np.cos(az)
    st, ct = np.sin(tilt), np.cos(tilt)
    sy, cy = np.sin(yaw), np.cos(yaw)
    sc, cc = np.sin(cone), np.cos(cone)
    notes = []
    if rot.hub_height_m is not None:
        h = (y * sa + z * ca) * ct - x * st  # G5
        S = (1.0 + h / rot.hub_height_m) ** shear  # G6 (as a factor of V_hub)
    else:
        S = Dual.const(np.ones((sec, n)), K)
        notes.append("shear_exponent: no rotor.hub_height_m, so no shear profile; its "
                     "derivative is given as 0")
    npsi = cy * st * ca + sy * sa  # (sec, 1): the radial wind's azimuth factor (9.12)
    A = S * (npsi * sc + cy * ct * cc)  # G7: V_x = V A - omega B
    Bq = y * sc
    C = S * (cy * st * sa - sy * ca)  # G8: V_y = V C + omega z
    out = {"A": A, "B": Bq + 0.0 * A, "C": C + 0.0 * A, "Z": z + 0.0 * A, "npsi": npsi + 0.0 * A}
    if sec_geo != sec:
        out = {k: (v.sum(axis=0) / sec_geo).reshape(1, n) for k, v in out.items()}
    out.update({"z": z, "cos_tc": np.cos(thrust_cone), "w": w, "cchi": cy * ct})
    return out, names, notes


