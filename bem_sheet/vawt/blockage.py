"""Tank and tunnel blockage: the streamtube model's open-flow result expressed at the
blockage ratio B = A / C of a tank or tunnel (A the rotor's frontal area, C the channel's
cross-section; docs/theory.md section 8.5).

The correction is the momentum (actuator disc in a channel) correction of Barnsley &
Wellicome (1990), as used for tidal turbines in tow tanks and flumes by Bahaj, Molland,
Chaplin & Batten (2007, Renewable Energy 32, 407-426, section 3.2). With the channel speed
U_T, the flow through the disc u_t = alpha_2 U_T, the wake of the disc u_1 = alpha_4 U_T
and the bypass flow u_3 = beta_4 U_T, continuity, Bernoulli along the core and the bypass
and the channel's momentum give (no free-surface deformation)

    beta_4 = [(1 - alpha_4) + sqrt(B (1 - alpha_4)^2 + alpha_4^2 (1 - B)^2)] / (1 - B)   (B1)
    C_T,T = beta_4^2 - alpha_4^2,   alpha_2 = alpha_4 (beta_4 - 1) / (B (beta_4 - alpha_4))  (B2)

and the open-flow speed U_F giving the same disc velocity and thrust (Bahaj et al. eq. 9)

    U_F / U_T = alpha_2 + C_T,T / (4 alpha_2)                                          (B3)

with C_T,F = C_T,T (U_T/U_F)^2, C_P,F = C_P,T (U_T/U_F)^3, lambda_F = lambda_T U_T/U_F (the
same rotor speed). Here the direction is the reverse of a tank test's: the model gives the
open-flow C_T,F, B1-B3 are solved (bisection in alpha_4 on the light-loading branch, where
the open-flow wake 2 u_t - U_F >= 0) for the alpha_4 whose C_T,T (U_T/U_F)^2 equals it, and
the result is stated at the tank: C_P,T = C_P,F (U_F/U_T)^3, C_T,T, lambda_T = lambda_F
U_F/U_T, at the channel speed U_T = U_F / (U_F/U_T). Past the branch's end (C_T,F >= 1,
where the actuator disc has no open-flow wake) the end's ratio is used and the point is
flagged (``blockage_in_range`` false).
"""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords

#: The largest blockage ratio accepted.
MAX_BLOCKAGE = 0.5
CORRECTION = ("Barnsley & Wellicome (1990) momentum correction for blockage, as Bahaj et "
              "al. (2007)")


@renamed_keywords(blockage="blockage_ratio")
def channel_disc(alpha4: np.ndarray, blockage_ratio: float) -> dict[str, np.ndarray]:
    """B1-B3 at the wake velocity ratios ``alpha4`` = u_1 / U_T (0 < alpha4 < 1) and the
    blockage ratio ``blockage_ratio`` = A / C (-; the former keyword ``blockage`` still works,
    with a DeprecationWarning)."""
    a4 = np.asarray(alpha4, dtype=float)
    B = float(blockage_ratio)
    b4 = ((1.0 - a4) + np.sqrt(B * (1.0 - a4) ** 2 + a4 ** 2 * (1.0 - B) ** 2)) / (1.0 - B)
    ct_t = b4 * b4 - a4 * a4
    a2 = a4 * (b4 - 1.0) / (B * (b4 - a4))
    ratio = a2 + ct_t / (4.0 * a2)  # U_F / U_T
    return {"beta4": b4, "ct_tank": ct_t, "alpha2": a2, "speed_ratio": ratio,
            "ct_open": ct_t / (ratio * ratio)}


def _bisect(f, lo: np.ndarray, hi: np.ndarray, iterations: int = 100) -> np.ndarray:
    """The root of f (f(lo) > 0 > f(hi)) by bisection, elementwise."""
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        pos = f(mid) > 0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    return 0.5 * (lo + hi)


@renamed_keywords(wind_speed="wind_speed_m_s", blockage="blockage_ratio")
def blockage_correction(cp: np.ndarray, ct: np.ndarray, x: np.ndarray,
                        wind_speed_m_s: np.ndarray, blockage_ratio: float
                        ) -> dict[str, np.ndarray]:
    """The open-flow result expressed at a tank's or tunnel's blockage ratio (B1-B3,
    docs/theory.md section 8.5).

    Parameters
    ----------
    cp, ct : array_like
        The open-flow power and thrust coefficients C_P,F and C_T,F (-).
    x : array_like
        The open-flow tip speed ratio lambda_F (-).
    wind_speed_m_s : array_like
        The open-flow free stream U_F (m/s).
    blockage_ratio : float
        B = A / C (-), in [0, :data:`MAX_BLOCKAGE`].

    Returns
    -------
    dict of str to numpy.ndarray
        ``cp_blocked``, ``ct_blocked``, ``x_blocked`` (C_P,T, C_T,T, lambda_T, -),
        ``wind_speed_blocked_m_s`` (the channel speed U_T, m/s) and ``blockage_in_range``
        (False past the light-loading branch's end, C_T,F >= 1). With ``blockage_ratio`` 0
        they are the inputs themselves.

    Notes
    -----
    The former keywords ``wind_speed`` and ``blockage`` still work for one minor version,
    with a DeprecationWarning.

    References
    ----------
    .. [1] M. J. Barnsley and J. F. Wellicome, "Final report on the 2nd phase of development
       and testing of a horizontal axis wind turbine test rig for the investigation of stall
       regulation aerodynamics", ETSU Agreement E.5A/CON5103/1746 (1990).
    .. [2] A. S. Bahaj, A. F. Molland, J. R. Chaplin and W. M. J. Batten, "Power and thrust
       measurements of marine current turbines under various hydrodynamic flow conditions in
       a cavitation tunnel and a towing tank", Renewable Energy 32 (2007) 407-426, sec. 3.2.
    """
    cp, ct, x, v = (np.asarray(q, dtype=float) for q in (cp, ct, x, wind_speed_m_s))
    blockage = blockage_ratio
    if blockage == 0:
        return {"cp_blocked": cp.copy(), "ct_blocked": ct.copy(), "x_blocked": x.copy(),
                "wind_speed_blocked_m_s": np.broadcast_to(v, x.shape).astype(float),
                "blockage_in_range": np.ones(x.shape, dtype=bool)}
    B = float(blockage)
    one = np.ones(x.shape)
    # the end of the light-loading branch: the open-flow wake 2 alpha_2 - U_F/U_T = 0
    a4_end = _bisect(lambda a: channel_disc(a, B)["speed_ratio"]
                     - 2.0 * channel_disc(a, B)["alpha2"], 1e-9 * one, (1.0 - 1e-9) * one)
    target = np.clip(ct, 0.0, None)
    in_range = (target < 1.0) & np.isfinite(target)
    a4 = _bisect(lambda a: channel_disc(a, B)["ct_open"] - target, a4_end.copy(),
                 (1.0 - 1e-12) * one)
    a4 = np.where(in_range, a4, a4_end)
    a4 = np.where(target <= 0.0, 1.0 - 1e-12, a4)
    ratio = channel_disc(a4, B)["speed_ratio"]
    ratio = np.where(target <= 0.0, 1.0, ratio)
    return {"cp_blocked": cp * ratio ** 3, "ct_blocked": ct * ratio ** 2, "x_blocked": x * ratio,
            "wind_speed_blocked_m_s": v / ratio, "blockage_in_range": in_range}


__all__ = ["CORRECTION", "MAX_BLOCKAGE", "blockage_correction", "channel_disc"]
