"""The element chain's partials in closed form, for the common case (docs/theory.md
section 10, eqs 10.1 and 10.13).

:func:`bem_sheet.hawt.element_chain.element_chain` evaluates Ning's residual R and the loads
per span before projection, q C_N and q C_in-plane, on forward-mode numbers through the
equations of :mod:`.element`. Where the case is *compact* (eq. 10.13: r and c enter only
through sigma' and F) and uses nothing but Prandtl's tip and hub loss, tangential induction,
a high-induction branch (none, Glauert, Buhl, Spera) and the polar's linear lookup (no skew,
no stall delay, no Viterna aspect-ratio seed), the same partials along the five seeds phi,
sigma', theta, lambda_r and F are assembled here in plain numpy arrays. This hand-fused copy
stays because benchmarks/bench_gradients.py shows it is needed (the full gradient of the
1000-point sweep within 2x the plain sweep; the forward-mode chain alone is above it). The
element equations themselves (F, C_N, C_T, k, k', a(k) and each branch's slope da/dk) come
from :mod:`.element`; what is written out here is their chain rule along the five seeds.
tests/test_gradient_speed_paths.py checks it against the forward-mode evaluation at random
points under every model switch (to 1e-12 of each derivative array's largest value; 3e-11
where k passes 1000, where both round at that level).

The equations, per element, s = sin phi, c = cos phi, alpha = phi (deg) - theta:

    C_N = C_L c + C_D s,  C_T = C_L s - C_D c                                  (5.6, 5.7)
    k = sigma' C_N / (4 F s^2),  k' = sigma' C_T / (4 F s c)                   (section 3)
    a = k / (1 + k) and 1/(1 - a) = 1 + k (momentum), or the branch a(k, F) past branch_k
    R = G - c (1 - k') / lambda_r,  G = s / (1 - a)  (phi > 0), s (1 - k)  (phi <= 0)
    a = k / (k - 1) (k > 1) or 0 (k <= 1) where phi < 0 (propeller brake, Ning 2014)
    a' = k' / (1 - k'),  q = (rho/2) V_x^2 [(1 - a)^2 + (lambda_r (1 + a'))^2] c B
    T_n = q C_N,  Q_n = q C_T

Each derivative row (one seed) is a sum of the derivatives along that seed of s, c, C_N,
C_T, k, k', F and lambda_r times coefficients common to every row (:func:`chain`). The
derivative in phi is the total one: F moves with phi (F_phi, :func:`loss_factor`), as the
forward-mode evaluation seeds it. The temporaries live in work arrays kept per thread
(:func:`work_arrays`; allocated afresh, arrays of this size cost page faults on every call).
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from .element import (
    BUHL_LINEAR_G3,
    HIGH_INDUCTION,
    brake_induction,
    brake_induction_slope,
    buhl_terms,
    inplane_force_coefficient,
    inplane_load_parameter,
    load_parameter,
    momentum_induction,
    momentum_induction_slope,
    normal_force_coefficient,
    prandtl_factor_and_slope,
)
from .kernel import sin_cos
from .workspace import Scratch, WorkViews

#: High-induction models with a closed-form branch derivative here.
MODELS = ("none", "glauert", "buhl", "spera")
_DEG_INV = 1.0 / (np.pi / 180.0)  # d alpha(deg) / d phi(rad), as dual's "degrees" rule
#: The five compact seeds in their order (element_chain.ElementSeeds with compact seeds).
SEEDS = ("phi", "sigma", "theta", "lam", "F")


def qualifies(case: Any, prims: list[str], ar_terms: Any) -> bool:
    """True where :func:`chain` gives the partials: the compact seeds only (phi, sigma',
    theta, lambda_r, F; eq. 10.13), no Pitt-Peters, stall delay, yawed momentum or Viterna
    aspect-ratio seed, and a high-induction model of :data:`MODELS`."""
    m = case.model
    return (prims == list(SEEDS) and ar_terms is None
            and m.skew_correction != "pitt-peters" and m.stall_delay == "none"
            and m.high_induction in MODELS)


_local = threading.local()


def work_arrays(n: int) -> tuple[Scratch, WorkViews]:
    """This thread's work arrays for :func:`chain` and :func:`loss_factor` (their own
    :class:`~.workspace.Scratch`, apart from the solver's): arrays allocated afresh on every
    call cost the operating system's page faults again each time. Also used by
    gradient_totals for its eq. 10.1 rows. About 60 arrays of a block's length (at most
    Scratch.MAX_KEPT elements; some 15 MB at 20,000) stay with the thread."""
    sc = getattr(_local, "scratch", None)
    if sc is None:
        sc = _local.scratch = Scratch()
    return sc, sc.at(n)


def _branch(hi: str, k: np.ndarray, F: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | None:
    """a on the high-induction branch ``hi`` at (k, F) and its partials (a, a_k, a_F; a_F
    None where a does not depend on F): the branch's own function and slope
    (element.HIGH_INDUCTION: the value is the solver's, the slope eq. 10.17's). None where
    Buhl's root is at an edge this path leaves to the forward-mode evaluation (g2 <= 0, or
    |g3| < 1e-6 where buhl_induction takes the linear form)."""
    model = HIGH_INDUCTION[hi]
    if hi == "buhl":
        _, _, g2, g3 = buhl_terms(k, F)
        if np.any(np.abs(g3) < BUHL_LINEAR_G3) or not np.all(g2 > 0.0):
            return None
    a = model.induction(k, F)
    a_k, a_F = model.slope(k, F, a)
    return a, a_k, a_F


def loss_factor(phi: np.ndarray, p: Any
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                           tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """sin phi, cos phi (kernel.sin_cos, as the solver evaluates them), F = F_tip F_hub
    (eq. 7.2: element.prandtl_factor of the exponents the kernel divides by |sin phi|) for
    the elements of ``p`` (an ElementProblem) at ``phi`` (rad), and F's partials in phi, r,
    R and R_hub: dF/df (element.prandtl_slope) times the exponent's partial, times the
    other factor. Returns (s, c, F, dF/dphi, (dF/dr, dF/dR, dF/dR_hub)); the arrays are
    this thread's work arrays (valid until the next call)."""
    sw, r = p.switches, p.r
    n = phi.size
    _, w = work_arrays(n)
    s, c = sin_cos(phi, w["fc_s"], w["fc_c"], w["fc_t"])
    abs_s = np.abs(s, out=w["fc_abs_s"])
    const = p.constants  # the exponents at |sin phi| = 1 (kernel.ElementProblem)
    both = const.get("loss_factors")
    parts = []
    if sw.tip_loss:  # f = (B/2)(R - r)/(r |sin phi|)
        num = both[0] if both is not None else const["tip_factor"]
        parts.append(("tip", np.divide(num, abs_s, out=w["fc_f_tip"])))
    if sw.hub_loss and p.hub_radius > 0:  # f = (B/2)(r - R_hub)/(R_hub |sin phi|)
        num = both[1] if both is not None else const["hub_factor"]
        parts.append(("hub", np.divide(num, abs_s, out=w["fc_f_hub"])))
    zero = w["fc_zero"]
    zero.fill(0.0)
    if not parts:
        F = w["fc_F"]
        F.fill(1.0)
        return s, c, F, zero, (zero, zero, zero)
    Fs, slopes = [], []
    for name, f in parts:
        Fi, gi = prandtl_factor_and_slope(f, w[f"fc_F_{name}"], w[f"fc_g_{name}"], w["fc_t"])
        Fs.append(Fi)
        slopes.append(gi)
    if len(Fs) == 2:
        F = np.multiply(Fs[0], Fs[1], out=w["fc_F"])
        slopes[0] *= Fs[1]  # times the other factor
        slopes[1] *= Fs[0]
    else:
        F = Fs[0]
    return s, c, F, *_exponent_partials(parts, slopes, r, abs_s, s, c, p, w)


def _exponent_partials(parts: list[tuple[str, np.ndarray]], slopes: list[np.ndarray],
                       r: np.ndarray, abs_s: np.ndarray, s: np.ndarray, c: np.ndarray, p: Any,
                       w: WorkViews) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """dF/dphi and (dF/dr, dF/dR, dF/dR_hub): each factor's dF/df (``slopes``, times the
    other factor) times its exponent's partial: f_phi = -f cot phi; at the tip
    f_r = -(B/2) R / (r^2 |s|), f_R = (B/2) / (r |s|); at the hub f_r = (B/2) / (R_hub |s|),
    f_Rhub = -(B/2) r / (R_hub^2 |s|)."""
    B, t, zero = p.blades, w["fc_t"], w["fc_zero"]
    cot = np.divide(c, s, out=w["fc_cot"])  # d|sin phi|/dphi / |sin phi|
    d_phi = w["fc_dF_phi"]
    d_phi.fill(0.0)
    d_r, d_tip, d_hub = w["fc_dF_r"], zero, zero
    d_r.fill(0.0)
    for (name, f), g in zip(parts, slopes, strict=True):
        np.multiply(f, cot, out=t)
        t *= g
        d_phi -= t  # f_phi = -f cot phi
        if name == "tip":
            d_tip = np.multiply(r, abs_s, out=w["fc_dF_tip"])
            np.divide(g, d_tip, out=d_tip)
            d_tip *= 0.5 * B
            np.divide(d_tip, r, out=t)
            t *= p.tip_radius
            d_r -= t
        else:
            h = p.hub_radius
            d_hub = np.divide(g, abs_s, out=w["fc_dF_hub"])
            d_hub *= 0.5 * B / h
            d_r += d_hub
            np.multiply(d_hub, r, out=d_hub)
            d_hub *= -1.0 / h
    return d_phi, (d_r, d_tip, d_hub)


def keyed_polar(airfoils: Any, alpha_deg: np.ndarray, p: Any, flags: dict[str, bool],
                node_tol: float) -> tuple[np.ndarray, ...] | None:
    """(C_L, C_D, dC_L/dalpha, dC_D/dalpha per deg) where every airfoil is a full-circle
    table (AirfoilSet.keyed), from AirfoilSet.keyed_coefficients_and_slopes: the row the
    solver's lookup takes, the values as AirfoilSet.keyed_coefficients computes them and the
    slope of that segment (eq. 10.7), as gradient_polar.polar_duals gives them; sets flags["node"]
    where alpha is within ``node_tol`` deg of a table node. None where the set is not keyed
    (the caller then uses gradient_polar.polar_duals). The arrays are this thread's work
    arrays."""
    const = p.constants
    if not airfoils.keyed or "key_offset" not in const:
        return None
    _, w = work_arrays(alpha_deg.size)
    got = airfoils.keyed_coefficients_and_slopes(alpha_deg, const["key_offset"],
                                                 const["bucket_base"], node_tol, w)
    flags["node"] |= got.near_node
    return got.cl, got.cd, got.cl_slope_per_deg, got.cd_slope_per_deg


def _sum(out: np.ndarray, tmp: np.ndarray, *terms: Any) -> np.ndarray:
    """out = sum of a * b over the pairs (a, b) in ``terms``, skipping pairs with None."""
    first = True
    for a, b in terms:
        if a is None or b is None:
            continue
        if first:
            np.multiply(a, b, out=out)
            first = False
        else:
            out += np.multiply(a, b, out=tmp)
    if first:
        out.fill(0.0)
    return out


def _forces(w: WorkViews, s: np.ndarray, c: np.ndarray, cl: np.ndarray, cd: np.ndarray,
            cl_a: np.ndarray, cd_a: np.ndarray) -> dict[str, np.ndarray]:
    """C_N, C_T (eqs 5.6, 5.7) and their slopes in alpha (per deg, eq. 10.14), by the
    element's force coefficients applied to the polar's values and slopes."""
    t = w["fc_t1"]
    return {"cn": normal_force_coefficient(cl, cd, s, c, out=w["fc_cn"], work=t),
            "c_inplane": inplane_force_coefficient(cl, cd, s, c, out=w["fc_c_inplane"], work=t),
            "cn_a": normal_force_coefficient(cl_a, cd_a, s, c, out=w["fc_cn_a"], work=t),
            "c_inplane_a": inplane_force_coefficient(cl_a, cd_a, s, c, out=w["fc_c_inplane_a"], work=t)}


def _load_parameters(w: WorkViews, v: dict[str, Any], sigma: np.ndarray, F: np.ndarray,
                     s: np.ndarray, c: np.ndarray, tangential: bool) -> None:
    """k and k' (element.load_parameter, inplane_load_parameter) and their partials in
    C_N (C_T), sigma' and F, into ``v``: dk/dC_N = sigma'/(4 F s^2), dk/dsigma' = C_N/(4 F s^2),
    dk/dF = -k/F (likewise k')."""
    k = v["k"] = load_parameter(sigma, v["cn"], F, s, out=w["fc_k"], work=w["fc_E"])
    E = w["fc_E"]  # 4 F s^2
    v["sE"] = np.divide(sigma, E, out=w["fc_sE"])
    v["k_sig"] = np.divide(v["cn"], E, out=w["fc_k_sig"])
    v["k_F"] = np.divide(k, F, out=w["fc_k_F"])
    np.negative(v["k_F"], out=v["k_F"])
    if tangential:
        kp = v["kp"] = inplane_load_parameter(sigma, v["c_inplane"], F, s, c, out=w["fc_kp"],
                                              work=w["fc_Ep"])
        Ep = w["fc_Ep"]  # 4 F s c
        v["sEp"] = np.divide(sigma, Ep, out=w["fc_sEp"])
        v["kp_sig"] = np.divide(v["c_inplane"], Ep, out=w["fc_kp_sig"])
        v["kp_F"] = np.divide(kp, F, out=w["fc_kp_F"])
        np.negative(v["kp_F"], out=v["kp_F"])
    else:
        v["sEp"] = v["kp_sig"] = v["kp_F"] = None
        v["kp"] = w["fc_kp"]
        v["kp"].fill(0.0)


def _induction_and_slopes(w: WorkViews, v: dict[str, Any], phi: np.ndarray, F: np.ndarray,
                          high_induction: str, flags: dict[str, bool]) -> bool:
    """a(k) and I = 1/(1 - a) of Ning's residual with their partials in k and F, into ``v``
    (momentum theory, the branch past its branch point, the brake's for phi < 0: section 3,
    eq. 10.17); and G = s I's coefficients G_s, G_k, G_F. False where an element sits at an
    edge only the forward-mode evaluation covers (:func:`_branch`)."""
    k, s = v["k"], v["s"]
    inv = v["inv"] = np.add(k, 1.0, out=w["fc_inv"])  # 1 / (1 - a)
    a = v["a"] = momentum_induction(k, out=w["fc_a"])
    a_k = v["a_k"] = momentum_induction_slope(k, out=w["fc_a_k"], work=w["fc_t1"])
    inv_k = w["fc_inv_k"]
    inv_k.fill(1.0)
    inv_F = a_F = None
    if high_induction != "none":
        bk = HIGH_INDUCTION[high_induction].branch_k
        m = k > bk
        flags["branch"] |= bool(np.any(k == bk))
        if m.any():
            got = _branch(high_induction, k[m], F[m])
            if got is None:
                return False
            ae, ae_k, ae_F = got
            b_inv = 1.0 / (1.0 - ae)
            inv[m] = b_inv
            a[m] = ae
            inv_k[m] = ae_k * (b_inv * b_inv)
            a_k[m] = ae_k
            if ae_F is not None:
                inv_F, a_F = w["fc_inv_F"], w["fc_a_F"]
                inv_F.fill(0.0)
                a_F.fill(0.0)
                inv_F[m] = ae_F * (b_inv * b_inv)
                a_F[m] = ae_F
    # G = s inv (phi > 0): G_s = inv, G_k = s inv_k, G_F = s inv_F
    v["G_s"], v["G_k"] = inv, np.multiply(s, inv_k, out=w["fc_G_k"])
    v["G_F"] = None if inv_F is None else np.multiply(s, inv_F, out=w["fc_G_F"])
    brake = phi <= 0
    if brake.any():  # propeller brake: G = s (1 - k); a = k/(k-1) (k > 1) or 0 where phi < 0
        v["G_s"] = np.where(brake, 1.0 - k, inv)
        np.copyto(v["G_k"], -s, where=brake)
        if v["G_F"] is not None:
            np.copyto(v["G_F"], 0.0, where=brake)
        neg = phi < 0
        kb = k[neg]
        a[neg] = brake_induction(kb)
        a_k[neg] = brake_induction_slope(kb)
        if a_F is not None:
            a_F[neg] = 0.0
    v["a_F"] = a_F
    return True


def _residual_and_load_coefficients(w: WorkViews, v: dict[str, Any], c: np.ndarray,
                                    lam: np.ndarray, vx: np.ndarray, chord: np.ndarray,
                                    blades: int, rho: float, tangential: bool) -> None:
    """The coefficients every derivative row shares, into ``v``: R's in c, k', lambda_r
    (H = c (1 - k')); the loads' q = (rho/2) V_x^2 ((1-a)^2 + Y^2) c B with
    Y = lambda_r (1 + a'), a' = k'/(1 - k'), and W's (half of d((1-a)^2 + Y^2)) in k, F, k'
    and lambda_r; T_n = q C_N, Q_n = q C_T."""
    t = w["fc_t1"]
    kp, a = v["kp"], v["a"]
    one_kp = np.subtract(1.0, kp, out=w["fc_one_kp"])
    h = np.multiply(c, one_kp, out=w["fc_h"])  # H = c (1 - k')
    il = np.divide(1.0, lam, out=w["fc_il"])
    v["R_c"] = np.multiply(one_kp, il, out=w["fc_R_c"])  # times -dc
    v["R_kp"] = np.multiply(c, il, out=w["fc_R_kp"]) if tangential else None
    R_lam = v["R_lam"] = np.multiply(h, il, out=w["fc_R_lam"])
    R_lam *= il
    Y1 = np.divide(1.0, one_kp, out=w["fc_Y1"])  # 1 + a'
    X = np.subtract(1.0, a, out=w["fc_X"])
    Y = np.multiply(lam, Y1, out=w["fc_Y"])
    hyp2 = _sum(w["fc_hyp2"], t, (X, X), (Y, Y))
    qd = v["qd"] = np.multiply(vx, vx, out=w["fc_qd"])
    qd *= hyp2
    qd *= chord
    qd *= 0.5 * rho * blades
    q2 = np.divide(qd, hyp2, out=w["fc_q2"])
    q2 *= 2.0
    W_k = v["W_k"] = np.multiply(X, v["a_k"], out=w["fc_W_k"])
    np.negative(W_k, out=W_k)
    v["W_F"] = None
    if v["a_F"] is not None:
        v["W_F"] = np.multiply(X, v["a_F"], out=w["fc_W_F"])
        np.negative(v["W_F"], out=v["W_F"])
    v["W_kp"] = None
    if tangential:  # d a' / d k' = (1 + a')^2; times lambda_r Y
        W_kp = v["W_kp"] = np.multiply(Y1, Y1, out=w["fc_W_kp"])
        W_kp *= lam
        W_kp *= Y
    v["W_lam"] = np.multiply(Y, Y1, out=w["fc_W_lam"])
    v["Tn"] = np.multiply(qd, v["cn"], out=w["fc_Tn"])
    v["Qn"] = np.multiply(qd, v["c_inplane"], out=w["fc_Qn"])
    v["qcn"] = np.multiply(q2, v["cn"], out=w["fc_qcn"])
    v["qct"] = np.multiply(q2, v["c_inplane"], out=w["fc_qct"])


def _rows(sc: Scratch, w: WorkViews, v: dict[str, Any], F_phi: np.ndarray, tangential: bool
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The derivative rows of R, T_n and Q_n along phi (total), sigma', theta, lambda_r and
    F, from the coefficients in ``v`` (:func:`chain`'s sums)."""
    N = v["k"].size
    t, t2 = w["fc_t1"], w["fc_t2"]
    s, c, k, kp = v["s"], v["c"], v["k"], v["kp"]
    G_s, G_k, G_F, R_c, R_kp = v["G_s"], v["G_k"], v["G_F"], v["R_c"], v["R_kp"]
    W_k, W_F, W_kp = v["W_k"], v["W_F"], v["W_kp"]
    sE, sEp, k_F, kp_F = v["sE"], v["sEp"], v["k_F"], v["kp_F"]
    cn_a, c_inplane_a = v["cn_a"], v["c_inplane_a"]
    R_d = sc("fc_R_d", N, rows=5)
    T_d = sc("fc_T_d", N, rows=5)
    Q_d = sc("fc_Q_d", N, rows=5)
    dW = w["fc_dW"]

    def loads(row: int, dcn: Any, dct: Any) -> None:
        """Rows ``row`` of T_d, Q_d from dW and the force coefficients' derivatives."""
        _sum(T_d[row], t, (v["qcn"], dW), (v["qd"], dcn))
        _sum(Q_d[row], t, (v["qct"], dW), (v["qd"], dct))

    # phi (total)
    dcn = np.multiply(cn_a, _DEG_INV, out=w["fc_dcn"])
    dcn -= v["c_inplane"]
    dct = np.multiply(c_inplane_a, _DEG_INV, out=w["fc_dct"])
    dct += v["cn"]
    cot = np.divide(c, s, out=w["fc_cot"])
    dk = _sum(w["fc_dk"], t2, (sE, dcn), (k_F, F_phi))
    dk -= 2.0 * np.multiply(k, cot, out=t)  # k ~ 1/s^2
    dkp = None
    if tangential:  # k' ~ 1/(s c)
        dkp = _sum(w["fc_dkp"], t2, (sEp, dct), (kp_F, F_phi))
        tan = np.divide(s, c, out=t2)
        tan -= cot
        dkp += np.multiply(kp, tan, out=t)
    _sum(R_d[0], t2, (G_s, c), (G_k, dk), (G_F, F_phi), (R_c, s), (R_kp, dkp))
    _sum(dW, t2, (W_k, dk), (W_F, F_phi), (W_kp, dkp))
    loads(0, dcn, dct)
    # sigma'
    _sum(R_d[1], t, (G_k, v["k_sig"]), (R_kp, v["kp_sig"]))
    _sum(dW, t, (W_k, v["k_sig"]), (W_kp, v["kp_sig"]))
    loads(1, None, None)
    # theta: alpha = phi - theta, so d C_N = -cn_a, d k = -sE cn_a, d k' = -sEp c_inplane_a
    dk = np.multiply(sE, cn_a, out=w["fc_dk"])
    np.negative(dk, out=dk)
    if tangential:
        dkp = np.multiply(sEp, c_inplane_a, out=w["fc_dkp"])
        np.negative(dkp, out=dkp)
    dcn = np.negative(cn_a, out=w["fc_dcn"])
    dct = np.negative(c_inplane_a, out=w["fc_dct"])
    _sum(R_d[2], t, (G_k, dk), (R_kp, dkp))
    _sum(dW, t, (W_k, dk), (W_kp, dkp))
    loads(2, dcn, dct)
    # lambda_r
    R_d[3] = v["R_lam"]
    np.copyto(dW, v["W_lam"])
    loads(3, None, None)
    # F
    _sum(R_d[4], t, (G_k, k_F), (R_kp, kp_F))
    if G_F is not None:
        R_d[4] += G_F
    _sum(dW, t, (W_k, k_F), (W_kp, kp_F))
    if W_F is not None:
        dW += W_F
    loads(4, None, None)
    return R_d, T_d, Q_d


def chain(phi: np.ndarray, s: np.ndarray, c: np.ndarray, sigma: np.ndarray,
          lam: np.ndarray, vx: np.ndarray, chord: np.ndarray, F: np.ndarray,
          F_phi: np.ndarray, cl: np.ndarray, cd: np.ndarray, cl_a: np.ndarray,
          cd_a: np.ndarray, blades: int, rho: float, high_induction: str, tangential: bool,
          flags: dict[str, bool]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Ning's residual's partials and T_n = q C_N, Q_n = q C_T with theirs at the roots
    ``phi`` (rad; s, c its sine and cosine), along phi (the total derivative: F moves with
    phi at F_phi), sigma', theta (deg), lambda_r and F, in that order (:data:`SEEDS`).
    ``cl``, ``cd`` at alpha = phi (deg) - theta and their slopes ``cl_a``, ``cd_a`` per deg
    (gradient_polar.polar_duals); vx in m/s, chord in m, rho in kg/m^3. Returns
    (R_d, T_n, T_d, Q_n, Q_d), R_d, T_d, Q_d of shape (5, N), in this thread's work arrays
    (valid until the next call); None where an element sits at an edge only the
    forward-mode evaluation covers (:func:`_branch`).

    Each row is a sum of the derivatives along that direction of s, c, C_N, C_T, k, k', F
    and lambda_r times coefficients common to every row:

        dR = G_s ds + G_k dk + G_F dF - (1 - k') dc / lambda_r + c dk' / lambda_r
             + H dlambda_r / lambda_r^2                         (G_s = 1/(1-a) or 1 - k)
        dW = -(1 - a)(a_k dk + a_F dF) + Y (lambda_r a'_k' dk' + (1 + a') dlambda_r)
        dT_n = 2 q C_N dW / ((1-a)^2 + Y^2) + q dC_N,  Y = lambda_r (1 + a')
    """
    sc, w = work_arrays(phi.size)
    v: dict[str, Any] = {"s": s, "c": c, **_forces(w, s, c, cl, cd, cl_a, cd_a)}
    _load_parameters(w, v, sigma, F, s, c, tangential)
    if not _induction_and_slopes(w, v, phi, F, high_induction, flags):
        return None
    _residual_and_load_coefficients(w, v, c, lam, vx, chord, blades, rho, tangential)
    R_d, T_d, Q_d = _rows(sc, w, v, F_phi, tangential)
    return R_d, v["Tn"], T_d, v["Qn"], Q_d
