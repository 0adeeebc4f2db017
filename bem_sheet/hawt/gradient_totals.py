"""From the element partials to the rotor totals' gradients (docs/theory.md eqs 10.1,
10.3-10.6, 10.10-10.13).

:class:`GradientRun` holds one point_gradients call: the case's seeds and geometry, and the
arrays the gradients accumulate in. :func:`finish_block` takes one block's element partials
(of Ning's residual R and the loads per span T_n, Q_n along the element inputs) through the
implicit-function step (eq. 10.1), back to the element's own inputs (c, r, R, R_hub, V_x,
V_y: eqs 10.11, 10.13), and sums them with the integration weights into the derivatives of
the totals in each scalar and station variable (eqs 10.3-10.6), in named steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.case import Case
from ..numerics.dual import Dual
from . import fastchain
from .element import local_solidity
from .element_chain import ElementSeeds
from .kernel import ElementProblem

#: d omega / d rpm (rad/s per rpm).
RPM_TO_RAD_S = math.pi / 30.0
#: The geometry seeds that are scalar variables (geometry_duals' names after the r colours).
GEOMETRY_SCALARS = ("precone_deg", "tilt_deg", "yaw_deg", "shear_exponent", "tip_radius_m",
                    "hub_radius_m")


@dataclass(eq=False)
class GradientRun:
    """One point_gradients call: its inputs and seeds, and the arrays it fills.

    ``gT``/``gQ``: d(thrust, torque)/d(scalar variable), (n,) each; ``sT``/``sQ``:
    d(thrust, torque)/d(station variable), (n, stations); ``spT``/``spQ``: the loads per
    span's own-station derivatives, (n, stations).
    """

    case: Case
    wind_speed: np.ndarray
    omega: np.ndarray
    pitch_deg: np.ndarray
    seeds: ElementSeeds
    geo: dict[str, Dual]
    geometry_names: list[str]
    rho: float
    flags: dict[str, bool]
    scalars: tuple[str, ...]
    stations: tuple[str, ...]
    mismatch: float = 0.0
    gT: dict[str, np.ndarray] = field(default_factory=dict)
    gQ: dict[str, np.ndarray] = field(default_factory=dict)
    sT: dict[str, np.ndarray] = field(default_factory=dict)
    sQ: dict[str, np.ndarray] = field(default_factory=dict)
    spT: dict[str, np.ndarray] = field(default_factory=dict)
    spQ: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n_op, n_st = self.wind_speed.size, self.n_st
        for v in self.scalars:
            self.gT[v], self.gQ[v] = np.empty(n_op), np.empty(n_op)
        for d in (self.sT, self.sQ, self.spT, self.spQ):
            for v in self.stations:
                d[v] = np.empty((n_op, n_st))

    @property
    def n_st(self) -> int:
        return self.case.blade.sections

    @property
    def n_sec(self) -> int:
        return self.case.sectors

    @property
    def lay(self) -> tuple[int, int]:
        """(sectors, stations): the elements of one operating point."""
        return (self.n_sec, self.n_st)

    @property
    def geometry_index(self) -> dict[str, int]:
        """Each geometry seed's number by name."""
        return {nm: i for i, nm in enumerate(self.geometry_names)}

    @property
    def colours(self) -> int:
        """How many radius colours the geometry seeds (eq. 10.6)."""
        return sum(1 for g in self.geometry_names if g.startswith("r") and g[1:].isdigit())

    def tile(self, a: np.ndarray, npts: int) -> np.ndarray:
        """A station or (sector, station) array for every element of ``npts`` points."""
        return np.tile(np.broadcast_to(a, self.lay).ravel(), npts)


def _implicit_rows(Rd: np.ndarray, Td: np.ndarray, Qd: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """d phi / d x = -R_x / R_phi (eq. 10.1) and the loads' total derivatives
    dL/dx = L_x + L_phi d phi/dx (eq. 10.3) along each seed after phi (rows 1:), into work
    arrays kept per thread (consumed within the block)."""
    work, n_rows = fastchain.work_arrays(Rd.shape[1])[0], (Rd.shape[0] - 1, Rd.shape[1])
    with np.errstate(divide="ignore", invalid="ignore"):
        dphi = np.divide(Rd[1:], Rd[0], out=work("g_dphi", n_rows[1], rows=n_rows[0]))
        np.negative(dphi, out=dphi)  # eq. 10.1
        DT = np.multiply(Td[0], dphi, out=work("g_DT", n_rows[1], rows=n_rows[0]))
        DT += Td[1:]  # eq. 10.3
        DQ = np.multiply(Qd[0], dphi, out=work("g_DQ", n_rows[1], rows=n_rows[0]))
        DQ += Qd[1:]
    return DT, DQ


@dataclass(eq=False)
class _Block:
    """One block of operating points (``sl``) on its way from element partials to totals:
    ``DTd``/``DQd`` d(T_n, Q_n)/d(element input) per (point, element), ``tn``/``qn`` the
    loads as they enter the derivatives (0 where an element is left out)."""

    run: GradientRun
    sl: slice
    problem: ElementProblem
    DTd: dict[str, np.ndarray]
    DQd: dict[str, np.ndarray]
    tn: np.ndarray
    qn: np.ndarray
    vel_cache: dict[int, tuple[Any, Any]] = field(default_factory=dict)
    WT: Dual = field(init=False)
    WQ: Dual = field(init=False)
    dense: dict[str, np.ndarray] = field(init=False)
    """The geometry's derivatives along its seeds, (seeds, elements of a point) for A, B, C,
    Z (eqs G7-G8), (seeds, stations) for the weights WT, WQ, cos_tc and z."""

    def __post_init__(self) -> None:
        geo = self.run.geo  # the thrust and torque weights w cos(cone_T) and w z
        self.WT, self.WQ = geo["w"] * geo["cos_tc"], geo["w"] * geo["z"]
        n_g = len(self.run.geometry_names)
        self.dense = {q: geo[q].d.reshape(n_g, -1) for q in ("A", "B", "C", "Z")}
        self.dense.update(WT=self.WT.d, WQ=self.WQ.d, cos_tc=geo["cos_tc"].d, z=geo["z"].d)

    @property
    def npts(self) -> int:
        return self.sl.stop - self.sl.start

    def d_prim(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """d(T_n, Q_n)/d(element input ``name``) per (point, element); zeros where it is
        not seeded."""
        if name in self.DTd:
            return self.DTd[name], self.DQd[name]
        zero = np.zeros((self.npts, self.run.n_st * self.run.n_sec))
        return zero, zero

    def per_el(self, a: np.ndarray) -> np.ndarray:
        """A station or (sector, station) array -> one entry per element of a point."""
        return np.broadcast_to(a, self.run.lay).reshape(-1)

    def by_station(self, c: np.ndarray) -> np.ndarray:
        """(points, elements) -> (points, stations), summed over the sectors."""
        npts, n_sec, n_st = self.npts, self.run.n_sec, self.run.n_st
        if n_sec == 1:
            return c.reshape(npts, n_st)
        return c.reshape(npts, n_sec, n_st).sum(axis=1)

    def sums(self, name: str, wt_: Any, wq_: Any) -> tuple[Any, Any]:
        """sum over each point's elements of w_T dT_n/dx, w_Q dQ_n/dx for the element
        input ``name`` (0 where it is not seeded): (npts,) each."""
        if name not in self.DTd:
            return 0.0, 0.0
        return self.DTd[name] @ wt_, self.DQd[name] @ wq_

    def speeds(self) -> tuple[np.ndarray, np.ndarray]:
        """(V, omega) of the block's points as (npts, 1) columns."""
        return self.run.wind_speed[self.sl][:, None], self.run.omega[self.sl][:, None]

    def vel(self, k: int) -> tuple[Any, Any]:
        """d V_x, d V_y per element along geometry seed k (None where zero):
        d V_x = V dA - omega dB, d V_y = V dC + omega dZ (eqs G7-G8)."""
        if k not in self.vel_cache:
            Ad, Bd, Cd, Zd = (self.dense[q] for q in ("A", "B", "C", "Z"))
            Vc, Oc = self.speeds()
            dvx = Vc * Ad[k] - Oc * Bd[k] if Ad[k].any() or Bd[k].any() else None
            dvy = Vc * Cd[k] + Oc * Zd[k] if Cd[k].any() or Zd[k].any() else None
            self.vel_cache[k] = (dvx, dvy)
        return self.vel_cache[k]

    def through_v(self, k: int, ft: np.ndarray, fq: np.ndarray, wt_: Any, wq_: Any
                  ) -> tuple[np.ndarray, np.ndarray]:
        """``ft``, ``fq`` plus the loads' change through V_x and V_y along geometry seed k."""
        dvx, dvy = self.vel(k)
        tvx, qvx = self.d_prim("vx")
        tvy, qvy = self.d_prim("vy")
        if dvx is not None:
            ft = ft + wt_ * (tvx * dvx)
            fq = fq + wq_ * (qvx * dvx)
        if dvy is not None:
            ft = ft + wt_ * (tvy * dvy)
            fq = fq + wq_ * (qvy * dvy)
        return ft, fq

    def weights(self) -> tuple[Dual, Dual]:
        """The thrust and torque weights w cos(cone_T) and w z (duals over the geometry
        seeds, one per station or (sector, station))."""
        return self.WT, self.WQ


def _element_inputs(run: GradientRun, problem: ElementProblem, npts: int, DT: np.ndarray,
                    DQ: np.ndarray, Tl: np.ndarray, Ql: np.ndarray, dF_el: Any
                    ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """The loads' derivatives per (point, element) in the element's own inputs: the seeds
    as they are, sigma' and F back to c, r, R and R_hub (eq. 10.13), lambda_r back to V_x
    and V_y (eq. 10.11)."""
    n_el = run.n_st * run.n_sec
    sh = (npts, n_el)
    pix = run.seeds.index
    DTd = {nm: DT[i - 1].reshape(sh) for nm, i in pix.items() if i}
    DQd = {nm: DQ[i - 1].reshape(sh) for nm, i in pix.items() if i}
    if run.seeds.compact:  # sigma' and F back to c, r, R and R_hub (eq. 10.13)
        dFr, dFt, dFh = (d.reshape(sh) for d in dF_el)
        r2, c2 = problem.r.reshape(sh), problem.chord.reshape(sh)
        ds_dc = local_solidity(problem.blades, 1.0, r2)  # sigma' = B c / (2 pi r)
        sig2 = problem.solidity.reshape(sh)
        for D, L in ((DTd, Tl.reshape(sh)), (DQd, Ql.reshape(sh))):
            ds, dF = D.pop("sigma"), D.pop("F")
            D["chord"] = ds * ds_dc + np.divide(L, c2, out=np.zeros(sh), where=c2 != 0)
            D["r"] = -ds * sig2 / r2 + dF * dFr
            D["tip"] = dF * dFt
            D["hub"] = dF * dFh
    # back to V_x and V_y (eq. 10.11): L = V_x^2 G(lambda_r), lambda_r = V_y / V_x
    lam2, vx2 = problem.local_tsr.reshape(sh), problem.vx.reshape(sh)
    for D, L in ((DTd, Tl.reshape(sh)), (DQd, Ql.reshape(sh))):
        vx_d = np.multiply(lam2, D["lam"])
        np.subtract(2.0 * L, vx_d, out=vx_d)
        vx_d /= vx2
        D["vx"] = vx_d
        D["vy"] = D["lam"] / vx2
    return DTd, DQd


def _scalar_operating(b: _Block, wt: np.ndarray, wq: np.ndarray) -> None:
    """d(totals)/d(pitch, wind speed, rotor speed): sums over each point's elements as
    matrix-vector products (eqs 10.3-10.4; V_x = V A - omega B, V_y = V C + omega Z)."""
    run, sl, geo = b.run, b.sl, b.run.geo
    gT, gQ = run.gT, run.gQ
    gT["pitch_deg"][sl], gQ["pitch_deg"][sl] = b.sums("theta", wt, wq)
    A_e, B_e, C_e, Z_e = (b.per_el(geo[k].v) for k in ("A", "B", "C", "Z"))
    ax, ay = b.sums("vx", wt * A_e, wq * A_e)
    cx, cy_ = b.sums("vy", wt * C_e, wq * C_e)
    twi, qwi = b.sums("wind", wt, wq)  # Du & Selig's speed ratio (zero otherwise)
    gT["wind_speed_m_s"][sl] = ax + cx + twi
    gQ["wind_speed_m_s"][sl] = ay + cy_ + qwi
    zx, zy = b.sums("vy", wt * Z_e, wq * Z_e)
    bx, by = b.sums("vx", wt * B_e, wq * B_e)
    tom, qom = b.sums("omega", wt, wq)
    gT["rotor_speed_rpm"][sl] = (zx - bx + tom) * RPM_TO_RAD_S
    gQ["rotor_speed_rpm"][sl] = (zy - by + qom) * RPM_TO_RAD_S


def _scalar_geometry(b: _Block, wt: np.ndarray, wq: np.ndarray) -> None:
    """d(totals)/d(geometry scalars): through the weights, projection and arm, and V_x, V_y
    (:meth:`_Block.vel`), every seed at once; then the element inputs the scalars move
    directly (R, R_hub through F; tilt and yaw through the skew models, eqs 9.9-9.12)."""
    run, sl, geo = b.run, b.sl, b.run.geo
    gi, lay = run.geometry_index, run.lay
    Ad, Bd, Cd, Zd = (b.dense[k] for k in ("A", "B", "C", "Z"))
    tvx, qvx = b.d_prim("vx")
    tvy, qvy = b.d_prim("vy")
    Vc, Oc = b.speeds()
    ks = [gi[g] for g in GEOMETRY_SCALARS]
    WTd, WQd = b.dense["WT"], b.dense["WQ"]
    GT_s = b.tn @ np.broadcast_to(WTd[ks][:, None, :], (len(ks),) + lay).reshape(len(ks), -1).T
    GQ_s = b.qn @ np.broadcast_to(WQd[ks][:, None, :], (len(ks),) + lay).reshape(len(ks), -1).T
    for M_t, M_q, dA, speed in ((wt * tvx, wq * qvx, Ad, Vc), (wt * tvx, wq * qvx, -Bd, Oc),
                                (wt * tvy, wq * qvy, Cd, Vc), (wt * tvy, wq * qvy, Zd, Oc)):
        dk = dA[ks]
        if dk.any():
            GT_s = GT_s + speed * (M_t @ dk.T)
            GQ_s = GQ_s + speed * (M_q @ dk.T)
    seeds, cchi = run.seeds, geo["cchi"]
    for j, g in enumerate(GEOMETRY_SCALARS):
        ct_, cq_ = GT_s[:, j], GQ_s[:, j]
        if g in ("tip_radius_m", "hub_radius_m"):
            tp, qp = b.sums("tip" if g == "tip_radius_m" else "hub", wt, wq)
            ct_, cq_ = ct_ + tp, cq_ + qp
        if g in ("tilt_deg", "yaw_deg"):
            k = gi[g]
            if seeds.use_t2:  # t2 = tan^2 chi0 = 1/cos^2 chi0 - 1 (9.9)
                dt2 = -2.0 / cchi.v ** 3 * cchi.d[k]
                tp, qp = b.sums("t2", wt, wq)
                ct_, cq_ = ct_ + tp * dt2, cq_ + qp * dt2
            if seeds.pitt is not None:
                dn = b.per_el(geo["npsi"].d[k])
                tp, qp = b.sums("npsi", wt * dn, wq * dn)
                ct_, cq_ = ct_ + tp, cq_ + qp
                if seeds.pitt["chi0"] > 0:
                    dchi = -cchi.d[k] / math.sqrt(1.0 - float(cchi.v) ** 2)
                    tp, qp = b.sums("chi0", wt, wq)
                    ct_, cq_ = ct_ + tp * dchi, cq_ + qp * dchi
        run.gT[g][sl], run.gQ[g][sl] = ct_, cq_


def _chord_and_twist(b: _Block, wt: np.ndarray, wq: np.ndarray) -> None:
    """d(totals, loads per span)/d(chord_j, twist_j): element-local."""
    run, sl, geo, n_sec = b.run, b.sl, b.run.geo, b.run.n_sec
    tc, qc = b.d_prim("chord")
    tth, qth = b.d_prim("theta")
    run.sT["chord_m"][sl], run.sQ["chord_m"][sl] = b.by_station(wt * tc), b.by_station(wq * qc)
    run.sT["twist_deg"][sl] = b.by_station(wt * tth)
    run.sQ["twist_deg"][sl] = b.by_station(wq * qth)
    cos_e, z_e = b.per_el(geo["cos_tc"].v), b.per_el(geo["z"].v)
    run.spT["chord_m"][sl] = b.by_station(cos_e * tc) / n_sec
    run.spQ["chord_m"][sl] = b.by_station(z_e * qc) / n_sec
    run.spT["twist_deg"][sl] = b.by_station(cos_e * tth) / n_sec
    run.spQ["twist_deg"][sl] = b.by_station(z_e * qth) / n_sec


def _radius(b: _Block, wt: np.ndarray, wq: np.ndarray) -> None:
    """d(totals, loads per span)/d(r_j) from the three radius colours (eq. 10.6): a station's
    radius moves its own elements and, through the cone angles and weights, its two
    neighbours'."""
    run, sl, geo = b.run, b.sl, b.run.geo
    npts, n_st, n_sec, nc = b.npts, run.n_st, run.n_sec, run.colours
    gi = run.geometry_index
    WTd, WQd, cosd, zd = (b.dense[q] for q in ("WT", "WQ", "cos_tc", "z"))
    tr, qr = b.d_prim("r")
    cos_e, z_e = b.per_el(geo["cos_tc"].v), b.per_el(geo["z"].v)
    st_idx = np.arange(n_st)
    GT = np.zeros((nc, npts, n_st + 2))
    GQ = np.zeros((nc, npts, n_st + 2))
    ST = np.zeros((nc, npts, n_st))
    SQ = np.zeros((nc, npts, n_st))
    for mcol in range(nc):
        k = gi[f"r{mcol}"]
        mask = b.per_el((st_idx % 3 == mcol).astype(float))
        # through V_x, V_y and the weights, projection and arm
        ct_, cq_ = b.through_v(k, b.tn * b.per_el(WTd[k]), b.qn * b.per_el(WQd[k]), wt, wq)
        GT[mcol, :, 1:-1] = b.by_station(ct_ + wt * tr * mask)
        GQ[mcol, :, 1:-1] = b.by_station(cq_ + wq * qr * mask)
        # span loads: the own station's derivative (its colour)
        ft, fq = b.through_v(k, tr * mask * cos_e + b.tn * b.per_el(cosd[k]),
                             qr * mask * z_e + b.qn * b.per_el(zd[k]), cos_e, z_e)
        ST[mcol] = b.by_station(ft) / n_sec
        SQ[mcol] = b.by_station(fq) / n_sec
    cm = st_idx % 3
    run.sT["r_m"][sl] = (GT[cm, :, st_idx] + GT[cm, :, st_idx + 1] + GT[cm, :, st_idx + 2]).T
    run.sQ["r_m"][sl] = (GQ[cm, :, st_idx] + GQ[cm, :, st_idx + 1] + GQ[cm, :, st_idx + 2]).T
    run.spT["r_m"][sl] = ST[cm, :, st_idx].T
    run.spQ["r_m"][sl] = SQ[cm, :, st_idx].T


def _aspect_ratio(b: _Block, wt: np.ndarray, wq: np.ndarray) -> None:
    """The blade's own aspect ratio (eq. 10.12): every station's chord and radius, and the
    tip and hub radius, move the Viterna extension of every element."""
    run, sl, geo = b.run, b.sl, b.run.geo
    ar_terms, n_sec = run.seeds.ar_terms, run.n_sec
    cos_e, z_e = b.per_el(geo["cos_tc"].v), b.per_el(geo["z"].v)
    tA, qA = b.d_prim("AR")
    gA_t, gA_q = (wt * tA).sum(axis=1)[:, None], (wq * qA).sum(axis=1)[:, None]
    sA_t, sA_q = b.by_station(cos_e * tA) / n_sec, b.by_station(z_e * qA) / n_sec
    for v, key in (("chord_m", "dc"), ("r_m", "dr")):
        run.sT[v][sl] += gA_t * ar_terms[key]
        run.sQ[v][sl] += gA_q * ar_terms[key]
        run.spT[v][sl] += sA_t * ar_terms[key]
        run.spQ[v][sl] += sA_q * ar_terms[key]
    for v, key in (("tip_radius_m", "dtip"), ("hub_radius_m", "dhub")):
        run.gT[v][sl] += gA_t[:, 0] * ar_terms[key]
        run.gQ[v][sl] += gA_q[:, 0] * ar_terms[key]


def finish_block(run: GradientRun, sl: slice, problem: ElementProblem, conv_el: np.ndarray,
                 t_span: np.ndarray, q_span: np.ndarray, partials: tuple) -> None:
    """Eqs 10.1, 10.3-10.6 for the operating points ``sl`` from their element partials
    ``partials`` = (Rd, Tv, Td, Qv, Qd, dF_el): Rd, Td, Qd (seeds, elements) the partials
    of R, T_n, Q_n along the seeds (values Tv, Qv), dF_el F's partials in r, R, R_hub
    (compact seeds); ``t_span``, ``q_span`` the solver's loads per span (a check:
    :attr:`GradientRun.mismatch`) and ``conv_el`` which elements converged."""
    Rd, Tv, Td, Qv, Qd, dF_el = partials
    npts = sl.stop - sl.start
    DT, DQ = _implicit_rows(Rd, Td, Qd)
    ok = np.isfinite(DT).all(axis=0) & np.isfinite(DQ).all(axis=0) & conv_el
    if not ok.all():
        run.flags["unconverged"] = True
        DT[:, ~ok] = 0.0
        DQ[:, ~ok] = 0.0
    # the loads as they enter the derivatives (the explicit c, V_x and weight terms): an
    # element left out has none of them either
    Tl, Ql = (Tv, Qv) if ok.all() else (np.where(ok, Tv, 0.0), np.where(ok, Qv, 0.0))
    geo = run.geo
    scale_t = max(float(np.abs(t_span).max()), 1e-300)
    scale_q = max(float(np.abs(q_span).max()), 1e-300)
    run.mismatch = max(
        run.mismatch,
        float(np.max(np.abs(Tv * run.tile(geo["cos_tc"].v, npts) - t_span)[conv_el],
                     initial=0.0)) / scale_t,
        float(np.max(np.abs(Qv * run.tile(geo["z"].v, npts) - q_span)[conv_el],
                     initial=0.0)) / scale_q)
    DTd, DQd = _element_inputs(run, problem, npts, DT, DQ, Tl, Ql, dF_el)
    sh = (npts, run.n_st * run.n_sec)
    b = _Block(run, sl, problem, DTd, DQd, Tl.reshape(sh), Ql.reshape(sh))
    WT, WQ = b.weights()
    wt, wq = b.per_el(WT.v), b.per_el(WQ.v)
    _scalar_operating(b, wt, wq)
    _scalar_geometry(b, wt, wq)
    _chord_and_twist(b, wt, wq)
    _radius(b, wt, wq)
    if run.seeds.ar_terms is not None:
        _aspect_ratio(b, wt, wq)
