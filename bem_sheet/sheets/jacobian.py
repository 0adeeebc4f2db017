"""The Jacobian sheet: d CP / d(chord, twist) of every station of BEM.Refined, in live
formulas (docs/theory.md section 10.1, eqs 10.14-10.23).

Each row references its station's converged row of BEM.Refined (phi, alpha, C_L, C_D,
sigma', F, k, k', a, a', dr) and computes, as formulas: the slope of the polar where the
lookup is (eq. 10.7; the segment above a node, the refined sheet's MATCH row), the partials
of Ning's residual R(phi; c, theta) of kernel.residual in closed form (Prandtl's F(phi) and
the high-induction branch named in the sheet's switch cell included), the implicit step
d phi/dx = -R_x / R_phi (eq. 10.1), the partials of the element's torque per span and
dCP/dc_j (per m) and dCP/dtwist_j (per deg) with Table 3's integration weights (the dr
column). Where the Viterna extension of the nominal airfoil takes the blade's own aspect
ratio, the aspect ratio's dependence on every chord is added (eq. 10.12 in closed form).

The element equations' formulas (Prandtl's exponents and slope, C_N and C_in-plane, k, k' and
their slopes, the branch of a(k) and its slopes, Ning's residual and its partials, the torque
per span and its partials, lambda_r, dAR/dc_j) come from :mod:`bem_sheet.hawt.element`, the
entries the solver evaluates (:data:`~bem_sheet.hawt.element.EQUATIONS`) and the ones only
this sheet writes (:data:`~bem_sheet.hawt.element.JACOBIAN_EQUATIONS`); the element widths'
from :func:`bem_sheet.numerics.quadrature.element_widths`.

The sheet is written where every refinement the refined sheet uses has closed-form cells
(:func:`not_covered` says why not otherwise). Its cached values: the result columns dCP/dc_j
and dCP/dtwist_j (and their sums) are the engine's gradient pass
(bem_sheet.hawt.gradients.point_gradients); the partial columns (:data:`PARTIALS`) are the
engine's forward-mode pass through the element equations at the sheet's state
(bem_sheet.hawt.element_chain.element_partials, seeded in phi, theta, the chord and the
Viterna aspect ratio; tests/test_jacobian_partials.py holds each entry's closed form to it);
the polar's slopes are the engine's polar_duals (a table's segment; the nominal airfoil's
NominalAirfoil.coefficients on duals), the Viterna aspect-ratio slopes
hawt.gradient_polar.nominal_slopes (whose ``formula`` and ``aspect_formula`` are the cells'
text), dAR/dc_j model.case.default_aspect_ratio on forward-mode numbers, lambda_r the
solver's ElementProblem.local_tsr, and the rest hawt/element.py's functions (the same
entries as the formulas).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from openpyxl import Workbook

from ..errors import InputError
from ..hawt import element as el
from ..hawt.element_chain import element_partials
from ..hawt.gradient_polar import aspect_ratio_terms, nominal_slopes, polar_duals, segment_slopes
from ..hawt.rotor_coefficients import power_coefficient
from ..model.airfoil import VITERNA_CD_MAX_CAP, NominalAirfoil, Polar, viterna_cd_max
from ..model.case import Case, default_aspect_ratio
from ..model.geometry import swept_radius
from ..numerics.dual import Dual
from ..numerics.implicit import implicit_slope, total_slope
from ..numerics.quadrature import element_widths
from . import style
from .bem import column_format
from .bem_values import lookup_values
from .cells import HEADER_FONT, NOTE_COLUMN, NOTE_FONT, TITLE_FONT, WRAP, SheetWriter
from .charts import column_letter

if TYPE_CHECKING:
    from .bem import BemSheet

SHEET = "Jacobian"
#: The refined sheet the rows reference.
SOURCE = "BEM.Refined"
#: Rows: title, a line, the table's title, then its header row (the notes are below the
#: table: on the pages after the first only the key columns show, too narrow for them).
HEAD = 4
#: Derivatives in scientific notation, five significant digits.
DERIVATIVE = "0.0000E+00"
#: The defined name of the sheet's swept radius R cos(precone) (eq. G10), the radius every
#: CP on the sheet is normalised by (hawt.rotor_coefficients.power_coefficient), as the
#: engine's and BEM.Refined's CP are.
SWEPT_RADIUS = "Jac_R_swept"

#: (key, header) of the columns taken from BEM.Refined (formulas that reference it).
REFERENCED = [
    ("SN", "Sect. No. SN"),
    ("r", "r (m)"),
    ("c", "Chord c (m)"),
    ("phi", "phi (deg)"),
    ("alpha", "alpha (deg)"),
    ("cl", "CL"),
    ("cd", "CD"),
    ("cn", "CN [5.6]"),
    ("c_inplane", "CIN-PL [5.7]"),
    ("sigma", "sigma'"),
    ("F", "F = F_tip F_hub [7.2]"),
    ("k", "k"),
    ("kp", "k'"),
    ("a", "a"),
    ("ap", "a'"),
    ("a_new", "a_new [5.8]"),
    ("row", "Table row (MATCH)"),
    ("dr", "dr (m): Table 3's weight"),
]
#: (key, header, number format) of the computed columns, in order.
COMPUTED = [
    ("lam", "lambda_r = Omega r / U [2.7]", style.TSR),
    ("cl_a", "dCL/dalpha (1/deg) [10.7]", DERIVATIVE),
    ("cd_a", "dCD/dalpha (1/deg) [10.7]", DERIVATIVE),
    ("cn_a", "dCN/dalpha (1/deg) [10.14]", DERIVATIVE),
    ("c_inplane_a", "dCIN-PL/dalpha (1/deg) [10.14]", DERIVATIVE),
    ("F_phi", "dF/dphi (1/rad) [10.15]", DERIVATIVE),
    ("k_phi", "dk/dphi (1/rad) [10.16]", DERIVATIVE),
    ("kp_phi", "dk'/dphi (1/rad) [10.16]", DERIVATIVE),
    ("k_t", "dk/dtheta (1/deg) [10.16]", DERIVATIVE),
    ("kp_t", "dk'/dtheta (1/deg) [10.16]", DERIVATIVE),
    ("branch", "Branch of a(k) [10.17]", None),
    ("a_k", "da/dk on the branch [10.17]", DERIVATIVE),
    ("a_F", "da/dF on the branch [10.17]", DERIVATIVE),
    ("inv", "G/sin phi = 1/(1-a) [10.18]", style.RATIO),
    ("inv_k", "d(G/sin phi)/dk [10.18]", DERIVATIVE),
    ("inv_F", "d(G/sin phi)/dF [10.18]", DERIVATIVE),
    ("R", "Residual R(phi) [10.18]", style.SCIENTIFIC),
    ("R_phi", "dR/dphi (1/rad) [10.19]", DERIVATIVE),
    ("R_c", "dR/dc (1/m) [10.19]", DERIVATIVE),
    ("R_t", "dR/dtheta (1/deg) [10.19]", DERIVATIVE),
    ("phi_c", "dphi/dc = -R_c/R_phi (rad/m) [10.1]", DERIVATIVE),
    ("phi_t", "dphi/dtheta = -R_theta/R_phi (rad/deg) [10.1]", DERIVATIVE),
    ("qf", "q' = (B/2) rho c r (Omega r)^2 / (cos phi (1-k'))^2 (N) [10.20]", DERIVATIVE),
    ("Q", "Torque per span Q' = q' CIN-PL (N) [10.20]", DERIVATIVE),
    ("Q_phi", "dQ'/dphi (N/rad) [10.21]", DERIVATIVE),
    ("Q_c", "dQ'/dc at fixed phi (N/m) [10.21]", DERIVATIVE),
    ("Q_t", "dQ'/dtheta at fixed phi (N/deg) [10.21]", DERIVATIVE),
    ("dQ_c", "dQ'/dc = Q'_c + Q'_phi dphi/dc (N/m) [10.3]", DERIVATIVE),
    ("dQ_t", "dQ'/dtheta = Q'_theta + Q'_phi dphi/dtheta (N/deg) [10.3]", DERIVATIVE),
]
#: Columns of the aspect-ratio term (the nominal airfoil's Viterna extension with the
#: blade's own aspect ratio, eq. 10.12 / 10.22).
ASPECT = [
    ("cl_A", "dCL/dAR [10.22]", DERIVATIVE),
    ("cd_A", "dCD/dAR [10.22]", DERIVATIVE),
    ("k_A", "dk/dAR [10.22]", DERIVATIVE),
    ("kp_A", "dk'/dAR [10.22]", DERIVATIVE),
    ("R_A", "dR/dAR [10.22]", DERIVATIVE),
    ("Q_A", "dQ'/dAR at fixed phi (N) [10.22]", DERIVATIVE),
    ("cp_A", "Station's share of dCP/dAR [10.22]", DERIVATIVE),
    ("w_mid", "Midpoint width w_j (m) of AR = S^2/sum(c w)", style.LENGTH),
    ("cw", "c_j w_j (m^2)", DERIVATIVE),
    ("AR_c", "dAR/dc_j = -S^2 w_j/(sum c w)^2 (1/m) [10.22]", DERIVATIVE),
    ("cp_c0", "dCP/dc_j at fixed AR (1/m) [10.23]", DERIVATIVE),
    ("cp_cA", "dCP/dAR dAR/dc_j (1/m) [10.22]", DERIVATIVE),
]
RESULT = [
    ("cp_c", "dCP/dc_j (1/m) [10.23]", DERIVATIVE),
    ("cp_t", "dCP/dtwist_j (1/deg) [10.23]", DERIVATIVE),
]
#: column -> (quantity, seed) of hawt.element_chain.element_partials: the columns whose cached
#: values are the engine's forward-mode partials (the seed "value": the quantity itself).
PARTIALS = {
    "F_phi": ("F", "phi"), "k_phi": ("k", "phi"), "kp_phi": ("kp", "phi"),
    "k_t": ("k", "theta"), "kp_t": ("kp", "theta"),
    "R_phi": ("R", "phi"), "R_c": ("R", "chord"), "R_t": ("R", "theta"),
    "qf": ("qf", "value"), "Q": ("torque", "value"), "Q_phi": ("torque", "phi"),
    "Q_c": ("torque", "chord"), "Q_t": ("torque", "theta"),
    "k_A": ("k", "AR"), "kp_A": ("kp", "AR"), "R_A": ("R", "AR"), "Q_A": ("torque", "AR"),
}


def own_aspect_ratio(refined: Case) -> bool:
    """The Viterna extension takes the blade's own aspect ratio (span / mean chord), so that
    every chord moves the polar past stall (eq. 10.12): post-stall on, no model.aspect_ratio,
    AR at most 50 (above it CD_max is constant)."""
    m = refined.model
    return (m.post_stall == "viterna" and m.aspect_ratio is None
            and viterna_cd_max(refined.aspect_ratio) != VITERNA_CD_MAX_CAP)


def not_covered(refined: Case) -> str | None:
    """Why the Jacobian sheet cannot be written in closed-form cells for the refined model
    ``refined`` (None where it can): a rotor that is not flat (precone, tilt, yaw, shear,
    prebend, presweep) or has several azimuth sectors, rotational augmentation (stall
    delay), or a tabulated polar that the Viterna extension extends with the blade's own
    aspect ratio (its dependence on the chords is a difference of two extended tables, not
    a cell)."""
    m = refined.model
    # one line on the About sheet (docs/theory.md section 10.1 says more)
    if not refined.flat:
        return "a rotor that is not flat has no closed-form cells here"
    if refined.sectors != 1:
        return f"{refined.sectors} azimuth sectors have no closed-form cells here (one only)"
    if m.stall_delay != "none":
        return f"stall delay ({m.stall_delay}) has no closed-form cells here"
    if own_aspect_ratio(refined) and any(
            isinstance(af, Polar) and not af.full_circle for af in refined.blade.airfoils):
        return "Viterna extends a table with the blade's own aspect ratio"
    return None


def swept_radius_cell(ref: BemSheet) -> tuple[str, float]:
    """The swept radius R cos(precone) (m, eq. G10) of the refined sheet ``ref``, the radius
    the engine normalises CP, CT and CQ by (:func:`bem_sheet.model.geometry.swept_radius`):
    (its formula in ``ref``'s names, its value). On a flat refined sheet (no precone cell; the
    only sheet the Jacobian is written for, :func:`not_covered`) R cos 0 = R, the tip
    radius's cell."""
    rot, nm = ref.m.case.rotor, ref.nm
    value = swept_radius(rot.tip_radius_m, math.radians(rot.precone_deg))
    if ref.geometry:  # BEM.Refined's inputs hold the precone (its CP's normaliser, eq. G10)
        return swept_radius.formula(nm("R_tip"), nm("Precone_deg")), value
    return nm("R_tip"), value


class JacobianSheet:
    """The Jacobian sheet of one written BEM.Refined sheet (a :class:`~bem_sheet.sheets.bem.BemSheet`).

    Raises
    ------
    InputError
        Where the refined model has no closed-form cells here (:func:`not_covered`: a rotor
        that is not flat, several azimuth sectors, stall delay, a table Viterna extends with
        the blade's own aspect ratio), naming why.
    """

    def __init__(self, wb: Workbook, ref: BemSheet) -> None:
        why = not_covered(ref.m.case)
        if why is not None:
            raise InputError(f"the Jacobian sheet cannot be written: {why} (docs/theory.md "
                             "section 10.1; workbooks leave the sheet out and say why on "
                             "the About sheet)", key="Jacobian")
        self.wb = wb
        self.ref = ref
        self.case = ref.m.case
        self.radius = swept_radius_cell(ref)
        self.n = ref.n_el
        self.aspect = own_aspect_ratio(self.case) and any(
            isinstance(af, NominalAirfoil) for af in ref.m.problem.airfoils.airfoils)
        cols = REFERENCED + [(k, h) for k, h, _ in COMPUTED]
        fmts = {k: f for k, _, f in COMPUTED}
        if self.aspect:
            cols += [(k, h) for k, h, _ in ASPECT]
            fmts.update({k: f for k, _, f in ASPECT})
        cols += [(k, h) for k, h, _ in RESULT]
        fmts.update({k: f for k, _, f in RESULT})
        self.headers = dict(cols)
        self.cols = {k: i + 1 for i, (k, _) in enumerate(cols)}
        self.fmts = fmts
        self.first = HEAD + 1
        self.last = self.first + self.n - 1
        self.w = SheetWriter(wb, SHEET)

    def cell(self, key: str, i: int) -> str:
        return f"{column_letter(self.cols[key])}{self.first + i}"

    def span(self, key: str) -> str:
        c = column_letter(self.cols[key])
        return f"{c}{self.first}:{c}{self.last}"

    # ------------------------------------------------------------------ values
    def values(self) -> dict[str, np.ndarray]:
        """Every column's cached value at the sheet's state (eqs 10.14-10.23): the engine's
        forward-mode pass (element_chain.element_partials) for the partial columns,
        hawt/element.py's functions for the others, and the engine's gradient pass for
        dCP/dc_j and dCP/dtwist_j."""
        m, c = self.ref.m, self.case
        st, p = m.state, m.problem
        op, rot = c.operating, c.rotor
        mm = c.model
        n = self.n
        phi_deg = np.degrees(st.phi)
        ph = np.radians(phi_deg)
        s, co = np.sin(ph), np.cos(ph)
        r, ch = p.r, p.chord
        sigma = p.solidity
        F = st.F
        k, kp, cl, cd, cn, c_in = st.k, st.kp, st.cl, st.cd, st.cn, st.c_inplane
        a_new = st.a_new
        rho = op.air_density_kg_m3
        omega, U = op.omega_rad_s, op.wind_speed_m_s
        rows = lookup_values(m)[1]
        v: dict[str, np.ndarray] = {
            "SN": np.arange(1, n + 1, dtype=float), "r": r, "c": ch, "phi": phi_deg,
            "alpha": st.alpha_deg, "cl": cl, "cd": cd, "cn": cn, "c_inplane": c_in, "sigma": sigma,
            "F": F, "k": k, "kp": kp, "a": st.a, "ap": st.a_prime, "a_new": a_new,
            "row": rows, "dr": m.weights,
        }
        v["lam"] = p.local_tsr  # element.local_speed_ratio: V_y / V_x, Omega r / U here
        # the polar's slopes where the lookup is: the engine's pass (polar_duals, the
        # lookup's segment or the nominal airfoil's own definition on forward-mode numbers)
        index = np.asarray(c.blade.airfoil_index, dtype=int)
        flags = {"node": False, "clamped": False}
        cl_d, cd_d = polar_duals(p.airfoils, Dual.seed(st.alpha_deg, 0, 1), index, flags)
        cl_a, cd_a = cl_d.d[0], cd_d.d[0]
        cl_A, cd_A = np.zeros(n), np.zeros(n)
        for j, af in enumerate(p.airfoils.airfoils):  # the aspect ratio's (eq. 10.22)
            on = index == j
            if isinstance(af, NominalAirfoil) and on.any():
                cl_A[on], cd_A[on] = nominal_slopes(af, st.alpha_deg[on], aspect_ratio=True)[2:]
        v["cl_a"], v["cd_a"] = cl_a, cd_a
        v["cn_a"] = el.normal_force_coefficient(cl_a, cd_a, s, co)
        v["c_inplane_a"] = el.inplane_force_coefficient(cl_a, cd_a, s, co)
        # the partials along phi, theta, c (and AR): the engine's forward-mode pass through
        # element.py (element_chain.element_partials), whose closed forms the cells write
        part = element_partials(p, ph, rho, aspect_ratio_terms(c) if self.aspect else None)
        for key, (name, seed) in PARTIALS.items():
            if seed != "AR" or self.aspect:
                v[key] = part[name][seed]
        # I of Ning's residual and the branch each row is on: element.residual_inverse's
        inv, on_branch, _ = el.residual_inverse(k, F, st.phi, mm.high_induction)
        branch = el.residual_branch(st.phi, on_branch, mm.high_induction)
        v["branch"] = branch
        a_k, a_F = el.induction_slope(k, F, a_new, np.where(branch == "brake", -1.0, 1.0),
                                      mm.high_induction)
        v["a_k"], v["a_F"] = a_k, a_F
        mom = branch == "momentum"
        brake = branch == "brake"
        v["inv"] = inv
        v["inv_k"] = el.residual_inverse_k_slope(a_k, a_new, brake, mom)
        v["inv_F"] = el.residual_inverse_F_slope(a_F, a_new, brake, mom)
        v["R"] = el.ning_residual(s, co, v["inv"], kp, v["lam"])
        v["phi_c"] = implicit_slope(v["R_c"], v["R_phi"])
        v["phi_t"] = implicit_slope(v["R_t"], v["R_phi"])
        v["dQ_c"] = total_slope(v["Q_c"], v["Q_phi"], v["phi_c"])
        v["dQ_t"] = total_slope(v["Q_t"], v["Q_phi"], v["phi_t"])
        def cp_of(torque: np.ndarray) -> np.ndarray:  # CP of omega x the torque (eq. 5.15)
            return power_coefficient(omega * m.weights * torque, rho, self.radius[1], U)

        cp_c = cp_of(v["dQ_c"])
        v["cp_t"] = cp_of(v["dQ_t"])
        if self.aspect:
            v["cl_A"], v["cd_A"] = cl_A, cd_A
            v["cp_A"] = cp_of(total_slope(v["Q_A"], v["Q_phi"], implicit_slope(v["R_A"], v["R_phi"])))
            v["w_mid"] = element_widths(r, rot.hub_radius_m, rot.tip_radius_m)
            v["cw"] = ch * v["w_mid"]
            # dAR/dc_j: the default aspect ratio's own definition on forward-mode numbers
            v["AR_c"] = default_aspect_ratio(rot, c.blade, r_m=r,
                                             chord_m=Dual(ch, np.eye(n))).d
            v["cp_c0"] = cp_c
            v["cp_cA"] = np.sum(v["cp_A"]) * v["AR_c"]
            cp_c = cp_c + v["cp_cA"]
        # the result: the engine's gradient pass (point_gradients), as the cells compute it
        grad = _engine_gradients(self.ref)
        v["cp_c"], v["cp_t"] = grad["chord_m"], grad["twist_deg"]
        return v

    # ------------------------------------------------------------------ formulas
    def formulas(self, i: int) -> dict[str, str]:
        """The formulas of station i's row."""
        ref, src = self.ref, f"'{SOURCE}'!"
        nm = ref.nm
        X = {key: self.cell(key, i) for key in self.cols}
        f: dict[str, str] = {}
        for key, _ in REFERENCED:
            if key == "row" and not self._table(i):
                continue
            f[key] = f"{src}{ref.cell(key, i)}"
        rad = f"RADIANS({X['phi']})"
        S, C = f"SIN({rad})", f"COS({rad})"
        f["lam"] = el.local_speed_ratio.formula(f"{nm('Omega')}*{X['r']}", nm("U_inf"))
        f["cl_a"], f["cd_a"] = self._slope_formulas(i, X)
        f["cn_a"] = el.normal_force_coefficient.formula(X["cl_a"], X["cd_a"], S, C)
        f["c_inplane_a"] = el.inplane_force_coefficient.formula(X["cl_a"], X["cd_a"], S, C)
        B = nm("N_blades")
        f_tip = f"({el.tip_loss_exponent.formula(B, X['r'], nm('R_tip'), S)})"
        f_hub = f"({el.hub_loss_exponent.formula(B, X['r'], nm('R_hub'), S)})"
        ft, fh = f"{src}{ref.cell('F_tip', i)}", f"{src}{ref.cell('F_hub', i)}"
        f["F_phi"] = el.loss_factor_phi_slope.formula(f_tip, f_hub, ft, fh, S, C,
                                                      f"{nm('Tip_loss')}=1", f"{nm('Hub_loss')}=1")
        sg, F, k, kp = X["sigma"], X["F"], X["k"], X["kp"]
        tang = f"{nm('Tangential')}=1"
        cn, c_in, cn_a, c_in_a = X["cn"], X["c_inplane"], X["cn_a"], X["c_inplane_a"]
        f["k_phi"] = el.load_parameter_phi_slope.formula(sg, cn_a, c_in, F, S, C, k, X["F_phi"])
        f["kp_phi"] = el.inplane_load_parameter_phi_slope.formula(sg, c_in_a, cn, F, S, C, kp,
                                                                  X["F_phi"], tang)
        f["k_t"] = el.load_parameter_theta_slope.formula(sg, cn_a, F, S)
        f["kp_t"] = el.inplane_load_parameter_theta_slope.formula(sg, c_in_a, F, S, C, tang)
        f["branch"] = el.branch_formula(X["phi"], k, nm("High_induction"))
        b, a = X["branch"], X["a_new"]
        f["a_k"], f["a_F"] = el.induction_slope_formulas(b, k, F, a)
        f["inv"] = el.residual_inverse_formula(b, k, a)
        f["inv_k"] = el.residual_inverse_k_slope.formula(b, X["a_k"], a)
        f["inv_F"] = el.residual_inverse_F_slope.formula(b, X["a_F"], a)
        lam, inv, inv_k = X["lam"], X["inv"], X["inv_k"]
        f["R"] = el.ning_residual.formula(S, C, inv, kp, lam)
        f["R_phi"] = el.residual_phi_slope.formula(S, C, inv, inv_k, X["k_phi"], X["inv_F"],
                                                   X["F_phi"], kp, X["kp_phi"], lam)
        cc = X["c"]
        f["R_c"] = el.residual_chord_slope.formula(S, C, inv_k, k, kp, cc, lam)
        f["R_t"] = el.residual_theta_slope.formula(S, C, inv_k, X["k_t"], X["kp_t"], lam)
        f["phi_c"] = implicit_slope.formula(X["R_c"], X["R_phi"])
        f["phi_t"] = implicit_slope.formula(X["R_t"], X["R_phi"])
        rr = X["r"]
        f["qf"] = el.torque_load_factor.formula(B, nm("Rho_air"), cc, rr, nm("Omega"), C, kp)
        qf = X["qf"]
        f["Q"] = el.torque_of_load_factor.formula(qf, c_in)
        f["Q_phi"] = el.torque_phi_slope.formula(qf, c_in_a, cn, c_in, S, C, kp, X["kp_phi"])
        f["Q_c"] = el.torque_chord_slope.formula(qf, c_in, cc, kp)
        f["Q_t"] = el.torque_theta_slope.formula(qf, c_in_a, c_in, kp, X["kp_t"])
        f["dQ_c"] = total_slope.formula(X["Q_c"], X["Q_phi"], X["phi_c"])
        f["dQ_t"] = total_slope.formula(X["Q_t"], X["Q_phi"], X["phi_t"])
        def cp_of(torque: str) -> str:  # CP of Omega x the torque (eq. 5.15), swept radius
            return power_coefficient.formula(f"{nm('Omega')}*{X['dr']}*{torque}",
                                             nm("Rho_air"), SWEPT_RADIUS, nm("U_inf"))

        cp_c = cp_of(X["dQ_c"])
        f["cp_t"] = cp_of(X["dQ_t"])
        if self.aspect:
            f["cl_A"], f["cd_A"] = self._aspect_formulas(i, X)
            clA, cdA = X["cl_A"], X["cd_A"]
            # C_N, C_in-plane, k and k' move with AR through C_L and C_D alone (fixed phi)
            f["k_A"] = el.load_parameter_aspect_ratio_slope.formula(sg, clA, cdA, F, S, C)
            f["kp_A"] = el.inplane_load_parameter_aspect_ratio_slope.formula(sg, clA, cdA, F, S,
                                                                             C, tang)
            f["R_A"] = el.residual_aspect_ratio_slope.formula(S, C, inv_k, X["k_A"], X["kp_A"],
                                                              lam)
            f["Q_A"] = el.torque_aspect_ratio_slope.formula(qf, clA, cdA, S, C, c_in, kp,
                                                            X["kp_A"])
            phi_A = implicit_slope.formula(X["R_A"], X["R_phi"])
            f["cp_A"] = cp_of(f"({total_slope.formula(X['Q_A'], X['Q_phi'], f'({phi_A})')})")
            f["w_mid"] = element_widths.formula([self.cell("r", j) for j in range(self.n)], i,
                                                nm("R_hub"), nm("R_tip"))
            f["cw"] = f"{cc}*{X['w_mid']}"
            f["AR_c"] = el.aspect_ratio_chord_slope.formula(f"{nm('R_tip')}-{nm('R_hub')}",
                                                            X["w_mid"], self.span("cw"))
            f["cp_c0"] = cp_c
            f["cp_cA"] = f"{self.sum_cell('cp_A')}*{X['AR_c']}"
            f["cp_c"] = f"{X['cp_c0']}+{X['cp_cA']}"
        else:
            f["cp_c"] = cp_c
        return f

    def sum_cell(self, key: str) -> str:
        return f"${column_letter(self.cols[key])}${self.last + 1}"

    def _table(self, i: int) -> bool:
        af = self.ref.m.problem.airfoils.airfoils[int(self.case.blade.airfoil_index[i])]
        return isinstance(af, Polar)

    def _slope_formulas(self, i: int, X: dict[str, str]) -> tuple[str, str]:
        """dCL/dalpha and dCD/dalpha (per deg) where the lookup is (eq. 10.7)."""
        ref = self.ref
        af = ref.m.problem.airfoils.airfoils[int(self.case.blade.airfoil_index[i])]
        x = X["alpha"]
        if isinstance(af, Polar):  # clamped outside a table that is not a full circle
            look = None if af.full_circle else f"'{SOURCE}'!{ref.cell('alook', i)}"
            return segment_slopes.formula(ref.af.table(af).key, X["row"], x, look)
        return nominal_slopes.formula(x, ref.nm("Post_stall"))

    def _aspect_formulas(self, i: int, X: dict[str, str]) -> tuple[str, str]:
        """dCL/dAR and dCD/dAR of the nominal airfoil's Viterna extension (eq. 10.22)."""
        if self._table(i):
            return "0", "0"
        return nominal_slopes.aspect_formula(X["alpha"], self.ref.nm("Post_stall"))

    # ------------------------------------------------------------------ write
    def write(self) -> SheetWriter:
        w, ref = self.w, self.ref
        nm = ref.nm
        # short: a note in the key columns prints on every page, as narrow as they are
        notes = [
            f"Each row differentiates its station's converged row of {SOURCE}: "
            "dphi/dx = -R_x/R_phi (eq. 10.1), x = c or theta = twist + pitch, R Ning's "
            "residual (eq. 10.18).",
            "Q' uses V_rel = Omega r (1 + a')/cos phi, equal at the root (eq. 10.20).",
        ]
        if self.aspect:
            notes.append("AR = S^2/sum(c w) of the Viterna extension moves with every chord "
                         "(eq. 10.22); the Airfoil sheet's Aspect_ratio cell is an input.")
        w.text(1, 1, "Jacobian: dCP/d(chord, twist)", TITLE_FONT)
        w.text(2, 1, "Every number is a formula (docs/theory.md section 10.1, eqs 10.14-10.23); "
                     "notes below.", NOTE_FONT)
        w.text(HEAD - 1, 1, "Table J: one row per station of BEM.Refined", HEADER_FONT)
        for key, col in self.cols.items():
            w.text(HEAD, col, self.headers[key], HEADER_FONT).alignment = WRAP
        w.title_rows = f"{HEAD}:{HEAD}"
        w.title_cols = "A:C"  # section number, r and c on every printed page
        w.header_lines = 10  # its long formula headers wrap on up to 10 lines: fewer pages
        v = self.values()
        src_fmt = {k: column_format(k) for k, _ in REFERENCED}
        src_fmt.update({"SN": style.INTEGER, "row": style.INTEGER, "dr": style.LENGTH})
        for i in range(self.n):
            row = self.first + i
            for key, text in self.formulas(i).items():
                val = v[key][i]
                fmt = src_fmt.get(key) if key in src_fmt else self.fmts.get(key)
                if key == "branch":
                    w.formula(row, self.cols[key], text, str(val))
                else:
                    w.formula(row, self.cols[key], text, float(val), fmt=fmt)
        # the sum row and the check lines
        tot = self.last + 1
        w.text(tot, 1, "Sum", HEADER_FONT)
        sums = ["cp_c", "cp_t"] + (["cp_A", "cp_c0", "cp_cA"] if self.aspect else [])
        for key in sums:
            w.formula(tot, self.cols[key], f"SUM({self.span(key)})", float(np.sum(v[key])),
                      fmt=DERIVATIVE)
        names = {"cp_t": "Jac_dCP_dpitch", "cp_c": "Jac_dCP_dchord_sum"}
        if self.aspect:
            names["cp_A"] = "Jac_dCP_dAR"
        for key, name in names.items():
            w.name(name, tot, self.cols[key])
        c0 = tot + 2
        m = ref.m
        c = self.case
        op = c.operating
        cp_here = power_coefficient(op.omega_rad_s * float(np.sum(v["Q"] * m.weights)),
                                    op.air_density_kg_m3, self.radius[1], op.wind_speed_m_s)
        checks = [
            ("dCP/dpitch = sum dCP/dtwist_j [10.23]", f"SUM({self.span('cp_t')})",
             float(np.sum(v["cp_t"])), DERIVATIVE),
            ("CP from Q' dr [5.15]",
             power_coefficient.formula(
                 f"{nm('Omega')}*SUMPRODUCT({self.span('Q')},{self.span('dr')})",
                 nm("Rho_air"), SWEPT_RADIUS, nm("U_inf")), cp_here,
             style.COEFFICIENT),
            (f"CP, {SOURCE} [5.15]", nm("CP_rotor"), _cp(ref), style.COEFFICIENT),
            ("Largest |R| [10.18]",
             f"MAX(MAX({self.span('R')}),-MIN({self.span('R')}))",
             float(np.max(np.abs(v["R"]))), style.SCIENTIFIC),
            ("Swept radius R cos(precone) (m), CP's normaliser [G10]", *self.radius,
             style.LENGTH),
        ]
        for j, (label, formula, value, fmt) in enumerate(checks):
            w.text(c0 + j, 1, label, HEADER_FONT)
            w.formula(c0 + j, self.cols["phi"], formula, value, fmt=fmt)
        w.name(SWEPT_RADIUS, c0 + len(checks) - 1, self.cols["phi"])
        for j, text in enumerate(notes):  # right of the key columns (A:C): on page 1 only
            w.text(c0 + len(checks) + 1 + j, NOTE_COLUMN, text, NOTE_FONT)
        w.ws.freeze_panes = w.ws.cell(row=self.first, column=3)
        return w


def _engine_gradients(ref: BemSheet) -> dict[str, np.ndarray]:
    """dCP/dc_j (1/m) and dCP/dtwist_j (1/deg) of the refined sheet's case at its operating
    point, by the engine's gradient pass (hawt.gradients.point_gradients; docs/theory.md
    section 10), by station."""
    from ..hawt.gradients import point_gradients

    op = ref.m.case.operating
    g = point_gradients(ref.m.case, op.wind_speed_m_s, op.omega_rad_s, op.pitch_deg)
    return {key: g.gradients["cp"][key][0] for key in ("chord_m", "twist_deg")}


def _cp(ref: BemSheet) -> float:
    """Table 3's CP of the refined sheet (its cached value)."""
    from ..hawt.rotor import rotor_totals

    m = ref.m
    op = m.case.operating
    t, q = ref.loads_per_span()
    tot = rotor_totals(m.case, op.wind_speed_m_s, op.omega_rad_s, float(np.sum(t * m.weights)),
                       float(np.sum(q * m.weights)), converged=False)
    return float(tot["cp"])


def write_jacobian_sheet(wb: Workbook, refined_sheet: BemSheet) -> SheetWriter:
    """Write the Jacobian sheet of the written BEM.Refined sheet ``refined_sheet``
    (docs/theory.md section 10.1); the caller checks :func:`not_covered` first."""
    return JacobianSheet(wb, refined_sheet).write()
