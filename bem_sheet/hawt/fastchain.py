"""The element chain's partials in closed form, for the common case (docs/theory.md
section 10, eqs 10.1 and 10.13).

:func:`bem_sheet.hawt.gradients._chain` evaluates Ning's residual R and the loads per span
before projection, q C_N and q C_in-plane, on dual numbers. Where the case is *compact*
(eq. 10.13: r and c enter only through sigma' and F) and uses nothing but Prandtl's tip and
hub loss, tangential induction, a high-induction branch (none, Glauert, Buhl, Spera) and the
polar's linear lookup (no skew, no stall delay, no Viterna aspect-ratio seed), the same
partials along the five seeds phi, sigma', theta, lambda_r and F are written out here by
hand in plain numpy arrays; the dual evaluation stays for everything else and is the
reference this one is tested against (tests/test_gradient_speed_paths.py: to 1e-12 of each
derivative array's largest value; 3e-11 where k passes 1000, where both round at that level).

The equations (kernel._aero, kernel._residual_parts, gradients._chain), per element, s =
sin phi, c = cos phi, alpha = phi (deg) - theta:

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
dual evaluation seeds it (gradients._aero). The temporaries live in work arrays kept per
thread (:func:`_work`): allocated afresh, 17,000-element arrays cost page faults on every
call, which made the chain five times slower.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np

from .corrections import HIGH_INDUCTION, SPERA_AC, buhl_induction, glauert_induction
from .kernel import sin_cos
from .workspace import Scratch, WorkViews

#: High-induction models with a closed-form branch derivative here.
MODELS = ("none", "glauert", "buhl", "spera")
_DEG_INV = 1.0 / (np.pi / 180.0)  # d alpha(deg) / d phi(rad), as dual's "degrees" rule


def qualifies(case: Any, prims: list[str], ar_terms: Any) -> bool:
    """True where :func:`chain` gives the partials: the compact seeds only (phi, sigma',
    theta, lambda_r, F; eq. 10.13), no Pitt-Peters, stall delay, yawed momentum or Viterna
    aspect-ratio seed, and a high-induction model of :data:`MODELS`."""
    m = case.model
    return (prims == ["phi", "sigma", "theta", "lam", "F"] and ar_terms is None
            and m.skew_correction != "pitt-peters" and m.stall_delay == "none"
            and m.high_induction in MODELS)


_local = threading.local()


def _work(n: int) -> tuple[Scratch, WorkViews]:
    """This thread's work arrays for :func:`chain` and :func:`loss_factor` (their own
    :class:`~.workspace.Scratch`, apart from the solver's): arrays allocated afresh on every
    call cost the operating system's page faults again each time (measured: 8.2 ms against
    1.1 ms for the chain of the 1000-point sweep, 17,000 elements). Also used by
    gradients.point_gradients for its eq. 10.1 rows. About 60 arrays of a block's length
    (at most Scratch.MAX_KEPT elements; some 15 MB at 20,000) stay with the thread."""
    sc = getattr(_local, "scratch", None)
    if sc is None:
        sc = _local.scratch = Scratch()
    return sc, sc.at(n)


def _branch(hi: str, k: np.ndarray, F: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | None:
    """a on the high-induction branch ``hi`` at (k, F) and its partials (a, a_k, a_F; a_F
    None where a does not depend on F). The value is the solver's (corrections.
    buhl_induction, spera_induction, glauert_induction). None where Buhl's root is at an
    edge the closed form does not cover (g2 <= 0, or |g3| < 1e-6 where buhl_induction takes
    the linear form): the caller then uses the dual evaluation.

    Buhl: a = (g1 - sqrt(g2)) / g3 with u = 2Fk, g1 = u - (10/9 - F),
    g2 = u - F(4/3 - F), g3 = u - (25/9 - 2F). Since g1^2 - g2 = g3 (u - 4/9) identically,
    a = (u - 4/9) / (g1 + sqrt(g2)), the form differentiated here: it keeps every digit
    where g3 -> 0 (there the first form divides a rounding error by g3, and its derivative
    by g3 again: a derivative of the first form can be wrong in its 8th digit at
    |g3| ~ 4e-5, which the dual evaluation, going through the first form, is)."""
    if hi == "buhl":
        fk2 = 2.0 * F * k
        g1 = fk2 - (10.0 / 9.0 - F)
        g2 = fk2 - F * (4.0 / 3.0 - F)
        g3 = fk2 - (25.0 / 9.0 - 2.0 * F)
        if np.any(np.abs(g3) < 1e-6) or not np.all(g2 > 0.0):
            return None
        a = buhl_induction(k, F)
        sq = np.sqrt(g2)
        D = g1 + sq
        half = 0.5 / sq
        a_s = (fk2 - 4.0 / 9.0) / D  # a in the stable form
        # d(u - 4/9) = 2F dk + 2k dF; dD = 2F (1 + half) dk + (2k + 1 + half g2_F) dF,
        # g2_F = 2k - 4/3 + 2F
        a_k = 2.0 * F * (1.0 - a_s * (1.0 + half)) / D
        a_F = (2.0 * k - a_s * ((2.0 * k + 1.0) + half * (2.0 * k - 4.0 / 3.0 + 2.0 * F))) / D
        return a, a_k, a_F
    if hi == "spera":  # a = (b - sqrt(disc)) / (2k) (Spera 1994)
        b = 2.0 * k + 1.0 - 2.0 * SPERA_AC
        disc = 4.0 * k * (1.0 - SPERA_AC) ** 2 + (1.0 - 2.0 * SPERA_AC) ** 2
        sq = np.sqrt(disc)
        a = (b - sq) / (2.0 * k)
        a_k = (2.0 - 2.0 * (1.0 - SPERA_AC) ** 2 / sq) / (2.0 * k) - a / k
        return a, a_k, None
    # Glauert: the converged cubic's db/dk (eq. 10.8), b = 1 - a
    a = glauert_induction(k)
    b = 1.0 - a
    kk = np.maximum(k, 0.5)
    db = np.where(k > 0.5, -4.0 * b * b / ((9.0 * b + 8.0 * (kk - 1.0)) * b + 3.0), 0.0)
    return a, -db, None


def loss_factor(phi: np.ndarray, p: Any
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                           tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """sin phi, cos phi (kernel.sin_cos, as the solver evaluates them), F = F_tip F_hub
    (section 3) for the elements of ``p`` (an ElementProblem) at ``phi`` (rad), and F's
    partials in phi, r, R and R_hub as gradients._loss_factor gives them
    (F_x = (2/pi) e^-f / sqrt(1 - e^-2f) f_x per factor, times the other factor, zero where
    the exponent f is capped at 50), each exponential evaluated once. Returns
    (s, c, F, dF/dphi, (dF/dr, dF/dR, dF/dR_hub)); the arrays are this thread's work arrays
    (valid until the next call)."""
    sw, B, r = p.switches, p.blades, p.r
    n = phi.size
    _, w = _work(n)
    s, c = sin_cos(phi, w["fc_s"], w["fc_c"], w["fc_t"])
    abs_s = np.abs(s, out=w["fc_abs_s"])
    const = p._const  # the exponents' numerators (kernel.ElementProblem)
    both = const.get("loss_factors")
    parts = []
    if sw.tip_loss:  # f = (B/2)(R - r)/(r |sin phi|)
        num = both[0] if both is not None else const["tip_factor"]
        f = np.divide(num, abs_s, out=w["fc_f_tip"])
        parts.append(("tip", f))
    if sw.hub_loss and p.hub_radius > 0:  # f = (B/2)(r - R_hub)/(R_hub |sin phi|)
        num = both[1] if both is not None else const["hub_factor"]
        f = np.divide(num, abs_s, out=w["fc_f_hub"])
        parts.append(("hub", f))
    zero = w["fc_zero"]
    zero.fill(0.0)
    if not parts:
        F = w["fc_F"]
        F.fill(1.0)
        return s, c, F, zero, (zero, zero, zero)
    Fs, slopes = [], []
    t = w["fc_t"]
    for name, f in parts:
        e = np.fmin(f, 50.0, out=w[f"fc_e_{name}"])  # corrections.prandtl_factor's steps
        np.negative(e, out=e)
        np.exp(e, out=e)
        Fi = np.arccos(e, out=w[f"fc_F_{name}"])
        Fi *= 2.0 / np.pi
        Fs.append(Fi)
        g = np.multiply(e, e, out=w[f"fc_g_{name}"])  # (2/pi) e / sqrt(1 - e^2), f < 50
        np.subtract(1.0, g, out=g)
        np.sqrt(g, out=g)
        np.divide(e, g, out=g)
        g *= 2.0 / np.pi
        np.copyto(g, 0.0, where=~(f < 50.0))
        slopes.append(g)
    if len(Fs) == 2:
        F = np.multiply(Fs[0], Fs[1], out=w["fc_F"])
        slopes[0] *= Fs[1]  # times the other factor
        slopes[1] *= Fs[0]
    else:
        F = Fs[0]
    cot = np.divide(c, s, out=w["fc_cot"])  # d|sin phi|/dphi / |sin phi|
    d_phi = w["fc_dF_phi"]
    d_phi.fill(0.0)
    d_r, d_tip, d_hub = w["fc_dF_r"], zero, zero
    d_r.fill(0.0)
    for (name, f), g in zip(parts, slopes, strict=True):
        np.multiply(f, cot, out=t)
        t *= g
        d_phi -= t  # f_phi = -f cot phi
        if name == "tip":  # f_r = -(B/2) R / (r^2 |s|), f_R = (B/2) / (r |s|)
            d_tip = np.multiply(r, abs_s, out=w["fc_dF_tip"])
            np.divide(g, d_tip, out=d_tip)
            d_tip *= 0.5 * B
            np.divide(d_tip, r, out=t)
            t *= p.tip_radius
            d_r -= t
        else:  # f_r = (B/2) / (R_hub |s|), f_Rhub = -(B/2) r / (R_hub^2 |s|)
            h = p.hub_radius
            d_hub = np.divide(g, abs_s, out=w["fc_dF_hub"])
            d_hub *= 0.5 * B / h
            d_r += d_hub
            np.multiply(d_hub, r, out=d_hub)
            d_hub *= -1.0 / h
    return s, c, F, d_phi, (d_r, d_tip, d_hub)


def keyed_polar(airfoils: Any, alpha_deg: np.ndarray, p: Any, flags: dict[str, bool],
                node_tol: float) -> tuple[np.ndarray, ...] | None:
    """(C_L, C_D, dC_L/dalpha, dC_D/dalpha per deg) where every airfoil is a full-circle
    table (AirfoilSet.keyed): the row the solver's lookup takes (AirfoilSet._locate, exactly
    numpy.searchsorted's), the values as AirfoilSet.keyed_coefficients computes them and the
    slope of that segment (eq. 10.7), as gradients._polar gives them; sets flags["node"]
    where alpha is within ``node_tol`` deg of a table node. None where the set is not keyed
    (the caller then uses gradients._polar). The arrays are this thread's work arrays."""
    const = p._const
    if not airfoils.keyed or "key_offset" not in const:
        return None
    n = alpha_deg.size
    _, w = _work(n)
    if n and -180.0 <= alpha_deg.min() and alpha_deg.max() < 180.0:
        wrapped = alpha_deg  # wrap_deg would return the same numbers
    else:
        from ..model.airfoil import wrap_deg
        wrapped = wrap_deg(alpha_deg)
    key = np.add(wrapped, const["key_offset"], out=w["fc_key"])
    i = airfoils._locate(wrapped, key, const["bucket_base"], w)
    t = w["fc_pt"]
    lo = airfoils._keys.take(i, out=w["fc_klo"], mode="wrap")
    frac = np.subtract(key, lo, out=w["fc_frac"])
    dk = airfoils._dk.take(i, out=w["fc_dk_"], mode="wrap")
    frac /= dk
    dcl = airfoils._dcl.take(i, out=w["fc_dcl"], mode="wrap")
    cl = np.multiply(dcl, frac, out=w["fc_cl"])
    cl += airfoils._cl.take(i, out=t, mode="wrap")
    dcd = airfoils._dcd.take(i, out=w["fc_dcd"], mode="wrap")
    cd = np.multiply(dcd, frac, out=w["fc_cd"])
    cd += airfoils._cd.take(i, out=t, mode="wrap")
    dcl /= dk  # the segment's slopes
    dcd /= dk
    np.subtract(key, lo, out=t)  # alpha near a node (gradients.NODE_TOL_DEG)
    near = np.abs(t, out=t) <= node_tol
    if not near.any():
        np.subtract(np.add(lo, dk, out=t), key, out=t)
        near = np.abs(t, out=t) <= node_tol
    flags["node"] |= bool(near.any())
    return cl, cd, dcl, dcd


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


def chain(phi: np.ndarray, s: np.ndarray, c: np.ndarray, sigma: np.ndarray,
          lam: np.ndarray, vx: np.ndarray, chord: np.ndarray, F: np.ndarray,
          F_phi: np.ndarray, cl: np.ndarray, cd: np.ndarray, cl_a: np.ndarray,
          cd_a: np.ndarray, blades: int, rho: float, high_induction: str, tangential: bool,
          flags: dict[str, bool]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Ning's residual's partials and T_n = q C_N, Q_n = q C_T with theirs at the roots
    ``phi`` (rad; s, c its sine and cosine), along phi (the total derivative: F moves with
    phi at F_phi), sigma', theta (deg), lambda_r and F, in that order (gradients' compact
    seeds). ``cl``, ``cd`` at alpha = phi (deg) - theta and their slopes ``cl_a``, ``cd_a``
    per deg (gradients._polar); vx in m/s, chord in m, rho in kg/m^3. Returns
    (R_d, T_n, T_d, Q_n, Q_d), R_d, T_d, Q_d of shape (5, N), in this thread's work arrays
    (valid until the next call); None where an element sits at an edge only the dual
    evaluation covers (:func:`_branch`).

    Each row is a sum of the derivatives along that direction of s, c, C_N, C_T, k, k', F
    and lambda_r times coefficients common to every row:

        dR = G_s ds + G_k dk + G_F dF - (1 - k') dc / lambda_r + c dk' / lambda_r
             + H dlambda_r / lambda_r^2                         (G_s = 1/(1-a) or 1 - k)
        dW = -(1 - a)(a_k dk + a_F dF) + Y (lambda_r a'_k' dk' + (1 + a') dlambda_r)
        dT_n = 2 q C_N dW / ((1-a)^2 + Y^2) + q dC_N,  Y = lambda_r (1 + a')
    """
    N = phi.size
    sc, w = _work(N)
    t, t2 = w["fc_t1"], w["fc_t2"]
    cn = _sum(w["fc_cn"], t, (cl, c), (cd, s))  # 5.6
    ct = np.multiply(cl, s, out=w["fc_ct"])  # 5.7
    ct -= np.multiply(cd, c, out=t)
    cn_a = _sum(w["fc_cn_a"], t, (cl_a, c), (cd_a, s))  # d C_N / d alpha (per deg)
    ct_a = np.multiply(cl_a, s, out=w["fc_ct_a"])
    ct_a -= np.multiply(cd_a, c, out=t)
    E = np.multiply(F, s, out=w["fc_E"])
    E *= 4.0  # 4 F s
    Ep = np.multiply(E, c, out=w["fc_Ep"])  # 4 F s c
    E *= s  # 4 F s^2
    sE = np.divide(sigma, E, out=w["fc_sE"])  # d k / d C_N
    k_sig = np.divide(cn, E, out=w["fc_k_sig"])
    k = np.multiply(sigma, k_sig, out=w["fc_k"])  # k = sigma' C_N / (4 F s^2)
    k_F = np.divide(k, F, out=w["fc_k_F"])
    np.negative(k_F, out=k_F)
    if tangential:
        sEp = np.divide(sigma, Ep, out=w["fc_sEp"])
        kp_sig = np.divide(ct, Ep, out=w["fc_kp_sig"])
        kp = np.multiply(sigma, kp_sig, out=w["fc_kp"])  # k' = sigma' C_T / (4 F s c)
        kp_F = np.divide(kp, F, out=w["fc_kp_F"])
        np.negative(kp_F, out=kp_F)
    else:
        sEp = kp_sig = kp_F = None
        kp = w["fc_kp"]
        kp.fill(0.0)
    # the momentum branch, then the empirical one past branch_k (gradients._chain)
    inv = np.add(k, 1.0, out=w["fc_inv"])  # 1 / (1 - a)
    a = np.divide(k, inv, out=w["fc_a"])
    a_k = np.multiply(inv, inv, out=w["fc_a_k"])
    np.divide(1.0, a_k, out=a_k)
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
                return None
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
    G_s, G_k = inv, np.multiply(s, inv_k, out=w["fc_G_k"])
    G_F = None if inv_F is None else np.multiply(s, inv_F, out=w["fc_G_F"])
    brake = phi <= 0
    if brake.any():  # propeller brake: G = s (1 - k); a = k/(k-1) (k > 1) or 0 where phi < 0
        G_s = np.where(brake, 1.0 - k, inv)
        np.copyto(G_k, -s, where=brake)
        if G_F is not None:
            np.copyto(G_F, 0.0, where=brake)
        neg = phi < 0
        kb = k[neg]
        a[neg] = np.where(kb > 1.0, kb / (kb - 1.0), 0.0)
        a_k[neg] = np.where(kb > 1.0, -1.0 / ((kb - 1.0) * (kb - 1.0)), 0.0)
        if a_F is not None:
            a_F[neg] = 0.0
    one_kp = np.subtract(1.0, kp, out=w["fc_one_kp"])
    h = np.multiply(c, one_kp, out=w["fc_h"])  # H = c (1 - k')
    il = np.divide(1.0, lam, out=w["fc_il"])
    R_c = np.multiply(one_kp, il, out=w["fc_R_c"])  # times -dc
    R_kp = np.multiply(c, il, out=w["fc_R_kp"]) if tangential else None
    R_lam = np.multiply(h, il, out=w["fc_R_lam"])
    R_lam *= il
    # a' = k'/(1 - k'); Y = lambda_r (1 + a'); q = (rho/2) V_x^2 ((1-a)^2 + Y^2) c B
    Y1 = np.divide(1.0, one_kp, out=w["fc_Y1"])  # 1 + a'
    X = np.subtract(1.0, a, out=w["fc_X"])
    Y = np.multiply(lam, Y1, out=w["fc_Y"])
    hyp2 = _sum(w["fc_hyp2"], t, (X, X), (Y, Y))
    qd = np.multiply(vx, vx, out=w["fc_qd"])
    qd *= hyp2
    qd *= chord
    qd *= 0.5 * rho * blades
    q2 = np.divide(qd, hyp2, out=w["fc_q2"])
    q2 *= 2.0
    W_k = np.multiply(X, a_k, out=w["fc_W_k"])
    np.negative(W_k, out=W_k)
    W_F = None
    if a_F is not None:
        W_F = np.multiply(X, a_F, out=w["fc_W_F"])
        np.negative(W_F, out=W_F)
    W_kp = None
    if tangential:  # d a' / d k' = (1 + a')^2; times lambda_r Y
        W_kp = np.multiply(Y1, Y1, out=w["fc_W_kp"])
        W_kp *= lam
        W_kp *= Y
    W_lam = np.multiply(Y, Y1, out=w["fc_W_lam"])
    Tn = np.multiply(qd, cn, out=w["fc_Tn"])
    Qn = np.multiply(qd, ct, out=w["fc_Qn"])
    qcn = np.multiply(q2, cn, out=w["fc_qcn"])
    qct = np.multiply(q2, ct, out=w["fc_qct"])
    R_d = sc("fc_R_d", N, rows=5)
    T_d = sc("fc_T_d", N, rows=5)
    Q_d = sc("fc_Q_d", N, rows=5)
    dW = w["fc_dW"]

    def loads(row: int, dcn: Any, dct: Any) -> None:
        """Rows ``row`` of T_d, Q_d from dW and the force coefficients' derivatives."""
        _sum(T_d[row], t, (qcn, dW), (qd, dcn))
        _sum(Q_d[row], t, (qct, dW), (qd, dct))

    # phi (total)
    dcn = np.multiply(cn_a, _DEG_INV, out=w["fc_dcn"])
    dcn -= ct
    dct = np.multiply(ct_a, _DEG_INV, out=w["fc_dct"])
    dct += cn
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
    _sum(R_d[1], t, (G_k, k_sig), (R_kp, kp_sig))
    _sum(dW, t, (W_k, k_sig), (W_kp, kp_sig))
    loads(1, None, None)
    # theta: alpha = phi - theta, so d C_N = -cn_a, d k = -sE cn_a, d k' = -sEp ct_a
    dk = np.multiply(sE, cn_a, out=w["fc_dk"])
    np.negative(dk, out=dk)
    if tangential:
        dkp = np.multiply(sEp, ct_a, out=w["fc_dkp"])
        np.negative(dkp, out=dkp)
    dcn = np.negative(cn_a, out=w["fc_dcn"])
    dct = np.negative(ct_a, out=w["fc_dct"])
    _sum(R_d[2], t, (G_k, dk), (R_kp, dkp))
    _sum(dW, t, (W_k, dk), (W_kp, dkp))
    loads(2, dcn, dct)
    # lambda_r
    R_d[3] = R_lam
    np.copyto(dW, W_lam)
    loads(3, None, None)
    # F
    _sum(R_d[4], t, (G_k, k_F), (R_kp, kp_F))
    if G_F is not None:
        R_d[4] += G_F
    _sum(dW, t, (W_k, k_F), (W_kp, kp_F))
    if W_F is not None:
        dW += W_F
    loads(4, None, None)
    return R_d, Tn, T_d, Qn, Q_d
