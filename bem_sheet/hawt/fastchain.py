"""The element chain's partials in closed form, for the common case (docs/theory.md
section 10, eqs 10.1 and 10.13).

:func:`bem_sheet.hawt.gradients._chain` evaluates Ning's residual R and the loads per span
before projection, q C_N and q C_in-plane, on dual numbers. Where the case is *compact*
(eq. 10.13: r and c enter only through sigma' and F) and uses nothing but Prandtl's tip and
hub loss, tangential induction, a high-induction branch (none, Glauert, Buhl, Spera) and a
polar looked up by :func:`bem_sheet.hawt.gradients._polar` (no skew, no stall delay, no
Viterna aspect-ratio seed), the same partials along the five seeds phi, sigma', theta,
lambda_r and F are written out here by hand in plain numpy arrays; the dual evaluation
stays for everything else and is the reference this one is tested against
(tests/test_gradient_speed_paths.py: agreement to 1e-12).

The equations (kernel._aero, kernel._residual_parts, gradients._chain), per element, s =
sin phi, c = cos phi, alpha = phi (deg) - theta:

    C_N = C_L c + C_D s,  C_T = C_L s - C_D c                                  (5.6, 5.7)
    k = sigma' C_N / (4 F s^2),  k' = sigma' C_T / (4 F s c)                   (section 3)
    a = k / (1 + k) and 1/(1 - a) = 1 + k (momentum), or the branch a(k, F) past branch_k
    R = G - c (1 - k') / lambda_r,  G = s / (1 - a)  (phi > 0), s (1 - k)  (phi <= 0)
    a = k / (k - 1) (k > 1) or 0 (k <= 1) where phi < 0 (propeller brake, Ning 2014)
    a' = k' / (1 - k'),  q = (rho/2) V_x^2 [(1 - a)^2 + (lambda_r (1 + a'))^2] c B
    T_n = q C_N,  Q_n = q C_T

and their derivatives along one direction (a prime) follow from those of s, c, C_N, C_T, k,
k', F and lambda_r (:func:`_along`). The derivative in phi is the total one: F moves with
phi (F_phi from gradients._loss_factor), as the dual evaluation seeds it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .corrections import HIGH_INDUCTION, SPERA_AC, glauert_induction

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


def _branch(hi: str, k: np.ndarray, F: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | None:
    """a on the high-induction branch ``hi`` at (k, F) and its partials (a, a_k, a_F; a_F
    None where a does not depend on F), as corrections.buhl_induction, spera_induction and
    gradients._glauert compute a; None where Buhl's form is at an edge its derivative does
    not cover (the quadratic's degenerate or clipped root: the caller then uses the dual
    evaluation)."""
    if hi == "buhl":  # a = (g1 - sqrt(g2)) / g3 (NREL/TP-500-36834)
        fk2 = 2.0 * F * k
        g1 = fk2 - (10.0 / 9.0 - F)
        g2 = fk2 - F * (4.0 / 3.0 - F)
        g3 = fk2 - (25.0 / 9.0 - 2.0 * F)
        if np.any(np.abs(g3) < 1e-6) or not np.all(g2 > 0.0):
            return None
        sq = np.sqrt(g2)
        a = (g1 - sq) / g3
        half = 0.5 / sq
        # g1_k = g2_k = g3_k = 2F; g1_F = 2k + 1, g2_F = 2k - 4/3 + 2F, g3_F = 2k + 2
        a_k = (2.0 * F * (1.0 - half) - a * (2.0 * F)) / g3
        a_F = ((2.0 * k + 1.0) - half * (2.0 * k - 4.0 / 3.0 + 2.0 * F)
               - a * (2.0 * k + 2.0)) / g3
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


def loss_factor(s: np.ndarray, c: np.ndarray, p: Any
                ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
    """F = F_tip F_hub (section 3) at sin phi = ``s``, cos phi = ``c`` for the elements of
    ``p`` (an ElementProblem) and F's partials in phi, r, R and R_hub, as
    gradients._loss_factor gives them (F_x = (2/pi) e^-f / sqrt(1 - e^-2f) f_x per factor,
    times the other factor, zero where the exponent f is capped at 50), with each exponential
    evaluated once. Returns (F, dF/dphi, (dF/dr, dF/dR, dF/dR_hub))."""
    sw, B, r = p.switches, p.blades, p.r
    abs_s = np.abs(s)
    parts = []
    if sw.tip_loss:  # f = (B/2)(R - r)/(r |sin phi|)
        parts.append(("tip", 0.5 * B * (p.tip_radius - r) / r / abs_s))
    if sw.hub_loss and p.hub_radius > 0:  # f = (B/2)(r - R_hub)/(R_hub |sin phi|)
        parts.append(("hub", 0.5 * B * (r - p.hub_radius) / p.hub_radius / abs_s))
    zero = np.zeros(s.shape)
    if not parts:
        return np.ones(s.shape), zero, (zero, zero, zero)
    Fs, slopes = [], []
    for _, f in parts:
        e = np.exp(-np.fmin(f, 50.0))  # corrections.prandtl_factor's steps
        Fs.append(np.arccos(e) * (2.0 / np.pi))
        slopes.append(np.where(f < 50.0, (2.0 / np.pi) * e / np.sqrt(1.0 - e * e), 0.0))
    F = Fs[0] if len(Fs) == 1 else Fs[0] * Fs[1]
    cot = c / s  # d|sin phi|/dphi / |sin phi|
    d_phi = zero
    d_r, d_tip, d_hub = zero, zero, zero
    for i, (name, f) in enumerate(parts):
        g = slopes[i] * Fs[1 - i] if len(Fs) == 2 else slopes[i]  # times the other factor
        d_phi = d_phi + g * (f * -cot)
        if name == "tip":
            d_r = d_r + g * (-0.5 * B * p.tip_radius / (r * r * abs_s))
            d_tip = g * (0.5 * B / (r * abs_s))
        else:
            h = p.hub_radius
            d_r = d_r + g * (0.5 * B / (h * abs_s))
            d_hub = g * (-0.5 * B * r / (h * h * abs_s))
    return F, d_phi, (d_r, d_tip, d_hub)


def chain(phi: np.ndarray, s: np.ndarray, c: np.ndarray, sigma: np.ndarray,
          theta: np.ndarray, lam: np.ndarray,
          vx: np.ndarray, chord: np.ndarray, F: np.ndarray, F_phi: np.ndarray,
          cl: np.ndarray, cd: np.ndarray, cl_a: np.ndarray, cd_a: np.ndarray,
          blades: int, rho: float, high_induction: str, tangential: bool,
          flags: dict[str, bool]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """R, T_n = q C_N, Q_n = q C_T at the roots ``phi`` (rad; s, c its sine and cosine) and
    their partials (5, N) along phi (total, F moving with it at F_phi), sigma', theta (deg),
    lambda_r and F, in that order (gradients' compact seeds). ``cl``, ``cd`` at alpha = phi (deg) - theta and
    their slopes ``cl_a``, ``cd_a`` per deg (gradients._polar); vx in m/s, chord in m, rho
    in kg/m^3. Returns (R_d, T_n, T_d, Q_n, Q_d), or None where an element sits at an edge
    only the dual evaluation covers."""
    N = phi.size
    cn = cl * c + cd * s  # 5.6
    ct = cl * s - cd * c  # 5.7
    cn_a = cl_a * c + cd_a * s  # d C_N / d alpha (per deg)
    ct_a = cl_a * s - cd_a * c
    E = 4.0 * F * s * s
    k = sigma * cn / E
    k_sig = cn / E
    if tangential:
        Ep = 4.0 * F * s * c
        kp = sigma * ct / Ep
        kp_sig = ct / Ep
    else:
        kp = kp_sig = np.zeros(N)
    # the momentum branch, then the empirical one past branch_k (gradients._chain)
    inv = 1.0 + k
    a = k / inv
    inv_k = np.ones(N)
    a_k = 1.0 / (inv * inv)
    inv_F = a_F = None
    if high_induction != "none":
        bk = HIGH_INDUCTION[high_induction].branch_k
        m = k > bk
        flags["branch"] |= bool(np.any(k == bk))
        if m.any():
            Fm = F[m]
            got = _branch(high_induction, k[m], Fm)
            if got is None:
                return None
            ae, ae_k, ae_F = got
            b_inv = 1.0 / (1.0 - ae)
            inv[m] = b_inv
            a[m] = ae
            inv_k[m] = ae_k * (b_inv * b_inv)
            a_k[m] = ae_k
            if ae_F is not None:
                inv_F = np.zeros(N)
                a_F = np.zeros(N)
                inv_F[m] = ae_F * (b_inv * b_inv)
                a_F[m] = ae_F
    brake = phi <= 0
    any_brake = bool(brake.any())
    if any_brake:
        neg = phi < 0
        kb = k[neg]
        a[neg] = np.where(kb > 1.0, kb / (kb - 1.0), 0.0)
        a_k[neg] = np.where(kb > 1.0, -1.0 / ((kb - 1.0) * (kb - 1.0)), 0.0)
        if a_F is not None:
            a_F[neg] = 0.0
    one_kp = 1.0 - kp
    h = c * one_kp
    # R = g - h / lam itself is 0 at the roots; only its partials are needed
    ap = kp / one_kp if tangential else np.zeros(N)
    ap_kp = 1.0 / (one_kp * one_kp) if tangential else None
    X = 1.0 - a
    Y = lam * (1.0 + ap)
    hyp2 = X * X + Y * Y
    hyp = np.sqrt(hyp2)
    v_rel = vx * hyp
    qd = 0.5 * rho * (v_rel * v_rel) * chord * blades
    q2 = 2.0 * qd / hyp2  # d q = q2 (X dX + Y dY)
    Tn, Qn = qd * cn, qd * ct

    def along(ds: Any, dc: Any, dcn: Any, dct: Any, dk: Any, dkp: Any, dF: Any,
              dlam: Any, out: int) -> None:
        """Row ``out`` of R_d, T_d, Q_d from the derivatives (None: zero) of s, c, C_N, C_T,
        k, k', F and lambda_r along one direction."""
        da = a_k * dk if dk is not None else None
        dinv = inv_k * dk if dk is not None else None
        if dF is not None and a_F is not None:
            da = a_F * dF if da is None else da + a_F * dF
            dinv = inv_F * dF if dinv is None else dinv + inv_F * dF
        # G
        dg = None
        if ds is not None:
            dg = ds * inv
        if dinv is not None:
            dg = s * dinv if dg is None else dg + s * dinv
        if any_brake:
            gb = None
            if ds is not None:
                gb = ds * (1.0 - k)
            if dk is not None:
                gb = -s * dk if gb is None else gb - s * dk
            if gb is not None or dg is not None:
                dg = np.where(brake, 0.0 if gb is None else gb, 0.0 if dg is None else dg)
        # H = c (1 - k')
        dh = None
        if dc is not None:
            dh = dc * one_kp
        if dkp is not None and tangential:
            dh = -c * dkp if dh is None else dh - c * dkp
        dR = np.zeros(N) if dg is None else dg
        if dh is not None:
            dR = dR - dh / lam
        if dlam is not None:
            dR = dR + h / (lam * lam)
        R_d[out] = dR
        # q through (1 - a) and lambda_r (1 + a')
        w = None
        if da is not None:
            w = -X * da
        dY = None
        if dkp is not None and tangential:
            dY = lam * (ap_kp * dkp)
        if dlam is not None:
            dY = (1.0 + ap) if dY is None else dY + (1.0 + ap)
        if dY is not None:
            w = Y * dY if w is None else w + Y * dY
        dq = q2 * w if w is not None else None
        for dst, coef, dcoef in ((T_d, cn, dcn), (Q_d, ct, dct)):
            if dq is None and dcoef is None:
                dst[out] = 0.0
            elif dq is None:
                dst[out] = qd * dcoef
            elif dcoef is None:
                dst[out] = dq * coef
            else:
                dst[out] = dq * coef + qd * dcoef

    R_d = np.empty((5, N))
    T_d = np.empty((5, N))
    Q_d = np.empty((5, N))
    # phi (total: F moves with phi)
    dcn = _DEG_INV * cn_a - ct
    dct = _DEG_INV * ct_a + cn
    k_F = -k / F
    dk = sigma * dcn / E - 2.0 * k * c / s + F_phi * k_F
    if tangential:
        kp_F = -kp / F
        dkp = sigma * dct / Ep - kp * (c / s - s / c) + F_phi * kp_F
    else:
        kp_F = dkp = None
    along(c, -s, dcn, dct, dk, dkp, F_phi, None, 0)
    along(None, None, None, None, k_sig, kp_sig, None, None, 1)  # sigma'
    along(None, None, -cn_a, -ct_a, -sigma * cn_a / E,  # theta (alpha = phi - theta)
          -sigma * ct_a / Ep if tangential else None, None, None, 2)
    along(None, None, None, None, None, None, None, 1.0, 3)  # lambda_r
    along(None, None, None, None, k_F, kp_F, 1.0, None, 4)  # F
    return R_d, Tn, T_d, Qn, Q_d
