"""The cached values of a BEM sheet's Table 2 (openpyxl computes no formula: each formula
cell stores the number it evaluates to beside its text).

Every value is the engine's: the solved :class:`~bem_sheet.hawt.kernel.ElementState` (Swift's
Table 2 columns, evaluated by kernel.element_state in the workbook's order), the solver's
loads per span and integration weights, the station geometry, and the intermediate values
of the corrections from the functions the solver itself calls (hawt/corrections.py,
hawt/stall_delay.py, hawt/skew.py). The formulas are in :mod:`bem_sheet.sheets.bem_formulas`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..hawt import element as el
from ..hawt import skew, stall_delay
from ..hawt.corrections import SKEW_MOMENTUM_STEPS, skew_momentum_start, skew_momentum_step
from ..hawt.element import HIGH_INDUCTION
from ..hawt.geometry import sector_azimuths
from ..hawt.kernel import ElementProblem, ElementState
from ..hawt.rotor import solve
from ..model.airfoil import Polar
from ..model.case import Case
from ..model.lookup import bracket_index


@dataclass
class SheetModel:
    """What one BEM sheet shows: its case, solution and cell layout."""

    case: Case
    refined: bool
    prefix: str  # defined-name prefix: "" or "Ref_"
    problem: ElementProblem
    state: ElementState
    weights: np.ndarray
    #: with the Pitt-Peters correction: the state at (a_skew, a') whose loads the sheet
    #: sums (the engine's solution); ``state`` is then the uniform one the a column holds
    skewed: ElementState | None = None


def engine_skewed_state(model: SheetModel) -> ElementState:
    """The engine's Pitt-Peters solution of the sheet's case (docs/theory.md eqs 9.9-9.12):
    the uniform solution's a redistributed by skew.correct_solution and the chain evaluated
    at (a_skew, a'), the state whose loads the engine sums."""
    return solve(model.case).solution.state


def correction_helper_values(state: ElementState) -> dict[str, np.ndarray]:
    """Cached values of the high-induction corrections' helper cells (e.g. Glauert's Newton
    steps), computed by the same functions the solver uses."""
    out: dict[str, np.ndarray] = {}
    for model in HIGH_INDUCTION.values():
        if model.helper_values is not None:
            out.update(model.helper_values(state.k, state.F))
    return out


def lookup_values(model: SheetModel, state: ElementState | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Cached values of a table lookup's helper cells at ``state`` (default the sheet's):
    the angle looked up (deg; Polar.lookup_angle, the solver's wrap or clamp) and the row
    MATCH finds (the segment's lower node, 1-based, at most the last segment); zeros for
    the nominal airfoil's elements."""
    st = model.state if state is None else state
    n_el = model.case.blade.sections
    n = st.alpha_deg.size  # elements x azimuth sectors
    alook = np.zeros(n)
    rows = np.zeros(n)
    for i in range(n):
        af = model.problem.airfoils.airfoils[int(model.case.blade.airfoil_index[i % n_el])]
        if isinstance(af, Polar):
            x = float(af.lookup_angle(np.array([st.alpha_deg[i]]))[0])
            alook[i] = x
            rows[i] = bracket_index(np.array([x]), af.alpha_deg)[0] + 1  # MATCH's 1-based row
    return alook, rows


def geometry_values(model: SheetModel) -> dict[str, np.ndarray]:
    """Cached values of the geometry columns, from the solver's own geometry
    (Case.station_geometry, the problem's V_x and V_y; eqs G1-G8)."""
    c, p = model.case, model.problem
    g = c.station_geometry()
    n_sec, n_el = c.sectors, c.blade.sections
    zeros = np.zeros(n_el)
    b = c.blade
    return {
        "azimuth": np.repeat(np.degrees(sector_azimuths(n_sec)), n_el),
        "prebend": np.tile(zeros if b.prebend_m is None else b.prebend_m, n_sec),
        "presweep": np.tile(zeros if b.presweep_m is None else b.presweep_m, n_sec),
        "x_az": np.tile(g["x_az"], n_sec), "z_az": np.tile(g["z_az"], n_sec),
        "cone": np.tile(np.degrees(g["cone"]), n_sec),
        "cone_T": np.tile(np.degrees(g["thrust_cone"]), n_sec), "vx": p.vx, "vy": p.vy,
    }


def skew_momentum_values(model: SheetModel, state: ElementState, chi0: float
                         ) -> dict[str, np.ndarray]:
    """Cached values of the yawed-momentum columns at ``state``: the axial k from the
    state's loads (element.load_parameter, sigma' C_N / (4 F sin^2 phi)) and the Newton
    steps of
    corrections.effective_k (eqs 9.13-9.14), whose result is the state's k (k_eff).

    corrections.effective_k returns only its last step; the steps are taken here by its
    own start and step (corrections.skew_momentum_start, skew_momentum_step)."""
    k = el.load_parameter(model.problem.solidity, state.cn, state.F, np.sin(state.phi))
    t2 = math.tan(chi0) ** 2
    out = {"k_ax": k}
    with np.errstate(divide="ignore", invalid="ignore"):
        b = skew_momentum_start(k)
        for j in range(1, SKEW_MOMENTUM_STEPS + 1):
            b = skew_momentum_step(b, k, t2)
            out[f"skb_{j}"] = b
    return out


def pitt_peters_values(model: SheetModel, chi0: float) -> dict[str, np.ndarray]:
    """Cached values of the Pitt-Peters columns: cos psi_d and chi (eqs 9.10, 9.12, by
    hawt/skew.py), and the chain at a_skew, the engine's skewed state ``model.skewed``."""
    c, sk = model.case, model.skewed
    n_el = c.blade.sections
    sector = np.arange(model.problem.size) // n_el
    cos_psi = skew.cos_downwind_azimuth(sector_azimuths(c.sectors)[sector],
                                         c.operating.yaw_deg, c.rotor.tilt_deg)
    alook, rows = lookup_values(model, sk)
    return {"cos_psi_d": cos_psi,
            "chi": np.degrees(skew.wake_skew_angle(model.state.a, chi0)),
            "a_skew": sk.a, "phi_s": np.degrees(sk.phi), "alpha_s": sk.alpha_deg,
            "alook_s": alook, "row_s": rows, "cl_s": sk.cl, "cd_s": sk.cd, "cn_s": sk.cn,
            "c_inplane_s": sk.c_inplane, "vrel_s": sk.v_rel}


def stall_values(model: SheetModel, state: ElementState) -> dict[str, np.ndarray]:
    """Cached values of the stall-delay columns, from the engine's own functions
    (hawt/stall_delay.py: element_constants, factors, window, apply) at the sheet's
    state: the 3-D CL and CD they give are the engine's state.cl, state.cd."""
    p, case = model.problem, model.case
    if case.model.stall_delay == "none":
        return {}
    const = stall_delay.element_constants(case.model.stall_delay, p.airfoils, p.airfoil_index,
                                 p.chord, p.r, p.tip_radius, p.wind_speed, p.omega,
                                 p.twist_deg + p.pitch_deg)
    alpha = state.alpha_deg
    cl2d, cd2d = p.airfoils.coefficients(alpha, p.airfoil_index)
    cl2d, cd2d = np.array(cl2d, float), np.array(cd2d, float)
    cl3, cd3 = stall_delay.apply(cl2d.copy(), cd2d.copy(), alpha, const)
    a = stall_delay.wrap(alpha)
    return {
        "c_r": p.chord / p.r, "sd_fl": const["sd_fl"], "sd_gd": const["sd_gd"],
        "sd_w": stall_delay.window(a, const["sd_alpha0"], const["sd_alpha_max"]),
        "cl2d": cl2d, "cd2d": cd2d,
        "cl_lin": stall_delay.linear_lift_coefficient(const["sd_slope"], a, const["sd_alpha0"]),
        "d_cl": cl3 - cl2d, "d_cd": cd3 - cd2d,
    }


def element_values(model: SheetModel, state: ElementState | None = None
                   ) -> dict[str, np.ndarray]:
    """Cached values of the element chain's columns at ``state`` (default the sheet's),
    by column key: the state's Table 2 columns, the lookup helpers and the corrections'
    helper cells."""
    st = model.state if state is None else state
    alook, rows = lookup_values(model, st)
    return {
        "phi": np.degrees(st.phi), "vrel": st.v_rel, "alpha": st.alpha_deg,
        "cl": st.cl, "cd": st.cd, "cn": st.cn, "c_inplane": st.c_inplane,
        "a_new": st.a_new, "error": st.error, "F_tip": st.F_tip,
        "F_hub": st.F_hub, "F": st.F, "k": st.k, "kp": st.kp,
        "ap_new": st.a_prime_new, "error_p": st.error_prime,
        "alook": alook, "row": rows, "sigma": model.problem.solidity,
        **correction_helper_values(st),
    }
