"""The formula text of a BEM sheet's Table 2 (docs/theory.md sections 1-3, 7 and 9; Swift
2011 section 5): one element's chain phi ... a_new (and a' on the refined sheet), the loads,
the element width, the geometry of a rotor that is not flat, rotational augmentation, the
yawed momentum and the Pitt-Peters chain.

Only text is built here; no number is computed. The writer (:mod:`bem_sheet.sheets.bem`)
puts each formula in its cell beside the engine's value for it
(:mod:`bem_sheet.sheets.bem_values`). The cells of a formula are named by column key
(``ref["phi"]`` is the phi cell of the row); a key whose cell is empty in ``ref`` has its
formula written inline (the iteration sheet, the circular a cell).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..hawt import element as el
from ..hawt import skew, stall_delay
from ..hawt.corrections import SKEW_MOMENTUM_STEPS, skew_momentum_start, skew_momentum_step
from ..model.airfoil import NominalAirfoil, nominal_drag, nominal_lift, table_angle, table_value
from ..model.case import Case
from ..model.lookup import bracket_index
from .airfoil import AirfoilSheet, nominal_viterna_formulas
from .charts import column_letter

#: The Table 2 columns the Pitt-Peters chain evaluates again at a_skew.
PITT_PETERS_CHAIN = {"phi": "phi_s", "alpha": "alpha_s", "alook": "alook_s", "row": "row_s",
                     "cl": "cl_s", "cd": "cd_s", "cn": "cn_s", "c_inplane": "c_inplane_s"}


@dataclass(frozen=True)
class Table2Layout:
    """Where a BEM sheet's Table 2 cells are and which refinements it writes.

    ``cols``: the column number of each key; ``first``: the row of element 0; rows repeat
    per azimuth sector (sector-major, ``n_el`` elements each). ``prefix``: the defined-name
    prefix ("" or "Ref_"). ``airfoils``: the problem's airfoils by index;
    ``airfoil_sheet``: the Airfoil sheet that names their tables.
    """

    case: Case
    prefix: str
    refined: bool
    geometry: bool
    stall: bool
    skew_k: bool
    pitt: bool
    n_el: int
    cols: dict[str, int]
    first: int
    airfoils: tuple[Any, ...]
    airfoil_sheet: AirfoilSheet

    def nm(self, name: str) -> str:
        """The defined name ``name`` of this sheet (with its prefix)."""
        return self.prefix + name

    def cell(self, key: str, i: int) -> str:
        """The cell of column ``key`` in row i (element i % n_el of sector i // n_el)."""
        return f"{column_letter(self.cols[key])}{self.first + i}"


class Table2Formulas:
    """The formulas of a BEM sheet's Table 2 cells, given its :class:`Table2Layout`."""

    def __init__(self, layout: Table2Layout) -> None:
        self.layout = layout
        self.nm: Callable[[str], str] = layout.nm
        self.cell: Callable[[str, int], str] = layout.cell
        self.refined = layout.refined
        self.n_el = layout.n_el

    # ------------------------------------------------------------------ the element chain
    def element(self, ref: dict[str, str], airfoil_index: int) -> dict[str, str]:
        """The formulas of one element, given the cells of its inputs and intermediates:
        phi (5.3), F (7.2), alpha (5.5), the polar (section 6), C_N, C_in-plane (5.6,
        5.7), k, k' and a_new, a'_new (5.8, 7.1, section 3)."""
        nm, lay = self.nm, self.layout
        f: dict[str, str] = {}
        r, a = ref["r"], ref["a"]
        rad_phi = f"RADIANS({ref['phi']})"
        sin_phi, cos_phi = f"SIN({rad_phi})", f"COS({rad_phi})"
        if self.refined:
            # tan phi = V_x (1-a) / (V_y (1+a')): V_x, V_y of section 7, or U and Omega r
            vx, vy = ((ref["vx"], ref["vy"]) if lay.geometry
                      else (nm("U_inf"), f"{nm('Omega')}*{r}"))
            f["phi"] = el.inflow_angle.formula(vx, vy, a, ref["ap"])
            B = nm("N_blades")
            f_tip = el.tip_loss_exponent.formula(B, r, nm("R_tip"), sin_phi)
            f_hub = el.hub_loss_exponent.formula(B, r, nm("R_hub"), sin_phi)
            f["F_tip"] = f"IF({nm('Tip_loss')}=1,{el.prandtl_factor.formula(f_tip)},1)"
            f["F_hub"] = f"IF({nm('Hub_loss')}=1,{el.prandtl_factor.formula(f_hub)},1)"
            f["F"] = f"{ref['F_tip']}*{ref['F_hub']}"
        else:
            f["phi"] = el.basic_inflow_angle.formula(nm("U_inf"), a, nm("Omega"), r)
        f["alpha"] = el.angle_of_attack.formula(ref["phi"], nm("Pitch_deg"), ref["twist"])
        airfoil = lay.airfoils[airfoil_index]
        f.update(self.polar(ref, airfoil))
        if lay.stall:
            self._stall(f, ref, airfoil)
        f["cn"] = el.normal_force_coefficient.formula(ref["cl"], ref["cd"], sin_phi, cos_phi)
        f["c_inplane"] = el.inplane_force_coefficient.formula(ref["cl"], ref["cd"], sin_phi, cos_phi)
        if self.refined:
            s, F = ref["sigma"], ref["F"]
            f["k"] = el.load_parameter.formula(s, ref["cn"], F, sin_phi)
            if lay.skew_k:
                self._skew_momentum(f, ref)
            kp = el.inplane_load_parameter.formula(s, ref["c_inplane"], F, sin_phi, cos_phi)
            f["kp"] = f"IF({nm('Tangential')}=1,{kp},0)"
            # momentum theory, or past its branch point the correction named in the switch
            # cell (with its helper cells), or the propeller brake's branch
            f.update(el.axial_induction_formula(ref["phi"], ref["k"], F, nm("High_induction"),
                                                ref))
            f["ap_new"] = f"IF({nm('Tangential')}=1,{el.tangential_induction.formula(ref['kp'])},0)"
        else:
            # Swift's eq. 5.8; for phi < 0 (propeller brake) Ning's branch, as the solver
            f["a_new"] = el.basic_axial_induction_formula(ref["phi"], ref["sigma"], ref["cn"],
                                                          sin_phi)
        return f

    def polar(self, ref: dict[str, str], airfoil: Any) -> dict[str, str]:
        """C_L and C_D at the element's alpha (Swift section 6): the nominal airfoil's
        formulas (with Viterna past stall on the refined sheet), or a table's linear
        interpolation (INDEX/MATCH on the Airfoil sheet's named ranges)."""
        nm = self.nm
        f: dict[str, str] = {}
        x = ref["alpha"]
        if isinstance(airfoil, NominalAirfoil):
            lin_cl = nominal_lift.formula(f"RADIANS({x})", "Lift_slope")
            lin_cd = nominal_drag.formula(f"RADIANS({x})", "CD0_nominal", "CD2_nominal")
            if self.refined:
                v_cl, v_cd = nominal_viterna_formulas(x)
                f["cl"] = f'IF({nm("Post_stall")}="viterna",{v_cl},{lin_cl})'
                f["cd"] = f'IF({nm("Post_stall")}="viterna",{v_cd},{lin_cd})'
            else:
                f["cl"], f["cd"] = lin_cl, lin_cd
            return f
        # Polar.coefficients' lookup (model/airfoil.py): the angle wrapped or clamped, the
        # table's row, the linear interpolation on it
        t = self.layout.airfoil_sheet.table(airfoil)
        f["alook"] = table_angle.formula(x, airfoil.alpha_deg)
        xl, i = ref["alook"], ref["row"]
        f["row"] = bracket_index.formula(xl, f"{t.key}_alpha", t.count)
        for q in ("cl", "cd"):
            f[q] = table_value.formula(xl, i, f"{t.key}_alpha", f"{t.key}_{q}")
        return f

    def _stall(self, f: dict[str, str], ref: dict[str, str], airfoil: Any) -> None:
        """Rotational augmentation of the 2-D lookup in ``f`` (docs/theory.md eqs 9.1-9.8):
        f["cl"], f["cd"] become the 2-D values plus the increments; the intermediate
        quantities are cells where ``ref`` has them (Table 2) and inline otherwise (the
        iteration sheet, which takes c/r, f_L and g_D from Table 2)."""
        nm = self.nm

        def use(key: str, text: str) -> str:
            f[key] = text
            return ref[key] if ref.get(key) else f"({text})"

        key = self.layout.airfoil_sheet.stall_constants(airfoil)
        m, a0, cd0, amax = (f"{key}_SD_{q}" for q in ("m", "alpha0", "cd0", "alpha_max"))
        model = nm("Stall_delay")
        cr = use("c_r", f"{ref['c']}/{ref['r']}" if ref.get("c") else "")
        # f_L and g_D of the model in the switch cell (eqs 9.5-9.8), with Du & Selig's speed
        # ratio Lambda = Omega R / sqrt(V^2 + (Omega R)^2)
        args = (model, cr, f"{ref['r']}/{nm('R_tip')}",
                stall_delay.du_selig_speed_ratio.formula(nm("Omega"), nm("R_tip"), nm("U_inf")),
                f"{ref['twist']}+{nm('Pitch_deg')}")
        fl = use("sd_fl", stall_delay.factors.formula(*args)[0])
        gd = use("sd_gd", stall_delay.factors.formula(*args, f_l=fl)[1])
        w = use("sd_w", stall_delay.window.formula(ref["alpha"], a0, amax))
        x = f"({stall_delay.wrap.formula(ref['alpha'])})"  # alpha wrapped to [-180, 180)
        cl_lin = use("cl_lin", stall_delay.linear_lift_coefficient.formula(
            stall_delay.reference_slope.formula(model, m), x, a0))
        cl2d = use("cl2d", f["cl"])
        cd2d = use("cd2d", f["cd"])
        d_cl = use("d_cl", stall_delay.lift_increment.formula(fl, w, cl_lin, cl2d))
        d_cd = use("d_cd", stall_delay.drag_increment.formula(gd, w, cd2d, cd0))
        f["cl"] = f"{cl2d}+{d_cl}"
        f["cd"] = f"{cd2d}+{d_cd}"

    def _skew_momentum(self, f: dict[str, str], ref: dict[str, str]) -> None:
        """Glauert's momentum of a yawed rotor (docs/theory.md eqs 9.13-9.14, as
        corrections.effective_k): f["k"] (the axial k) moves to k_ax; Newton's steps on
        b = 1 - a (corrections.skew_momentum_step) from b = 1/(1 + k_ax)
        (corrections.skew_momentum_start); k = k_eff = 1/b - 1 where the switch is 1."""
        nm = self.nm
        k = ref["k_ax"]
        f["k_ax"] = f["k"]
        t2 = f"TAN(RADIANS({nm('Chi0_deg')}))^2"
        b = skew_momentum_start.formula(k)
        for j in range(1, SKEW_MOMENTUM_STEPS + 1):
            f[f"skb_{j}"] = skew_momentum_step.formula(b, k, t2)
            b = ref[f"skb_{j}"]
        f["k"] = (f"IFERROR(IF(AND({nm('Skew_momentum')}=1,{k}>-0.5,{b}>0,{b}<=10),1/{b}-1,{k}),"
                  f"{k})")

    def inline_a_new(self, i: int) -> str:
        """a_new of element i as one formula of its a cell and inputs (no intermediate cells)."""
        order = ["phi", "alpha", "alook", "row", "cl", "cd", "cn", "a_new"]
        ref = {k: "" for k in order}
        ref.update({key: self.cell(key, i) for key in ("a", "r", "twist", "sigma")})
        index = int(self.layout.case.blade.airfoil_index[i % self.n_el])
        for key in order:
            f = self.element(ref, index)
            if key in f:
                ref[key] = f"({f[key]})"
        return ref["a_new"]

    # ------------------------------------------------------------------ the row's other cells
    def row(self, i: int, ref: dict[str, str], airfoil_index: int) -> dict[str, str]:
        """Row i's element chain (:meth:`element`) with its error (5.9), V_rel (5.4) and the
        loads dT, dQ (5.10, 5.11): at a_skew with the Pitt-Peters correction (section
        9.6), projected to the shaft with the torque arm z_az on a rotor that is not flat
        (section 7)."""
        nm, lay = self.nm, self.layout
        formulas = self.element(ref, airfoil_index)
        formulas["error"] = f"{ref['a']}-{ref['a_new']}"
        v_axial = ref["vx"] if lay.geometry else nm("U_inf")
        formulas["vrel"] = el.relative_velocity.formula(v_axial, ref["a"],
                                                        f"SIN(RADIANS({ref['phi']}))")
        vrel, cn, c_inplane = ((ref["vrel_s"], ref["cn_s"], ref["c_inplane_s"]) if lay.pitt
                               else (ref["vrel"], ref["cn"], ref["c_inplane"]))
        B, rho = nm("N_blades"), nm("Rho_air")
        # projected to the shaft, torque arm z_az on a rotor that is not flat (section 7)
        arm = ref["z_az"] if lay.geometry else ref["r"]
        formulas["dT"] = el.thrust_per_span.formula(B, rho, vrel, ref["c"], ref["dr"], cn)
        formulas["dQ"] = el.torque_per_span.formula(B, rho, vrel, ref["c"], ref["dr"],
                                                    c_inplane, arm)
        if lay.geometry:
            formulas["dT"] += f"*COS(RADIANS({ref['cone_T']}))"
        if self.refined:
            formulas["error_p"] = f"{ref['ap']}-{ref['ap_new']}"
        return formulas

    def sigma(self, ref: dict[str, str]) -> str:
        """The local solidity sigma' = B c / (2 pi r)."""
        return el.local_solidity.formula(self.nm("N_blades"), ref["c"], ref["r"])

    def uniform_radius(self, ref: dict[str, str]) -> str:
        """A uniform blade's station radius (Swift eq. 5.2): the section's midpoint."""
        nm = self.nm
        return (f"{nm('R_hub')}+({ref['SN']}-0.5)*({nm('R_tip')}-{nm('R_hub')})/"
                f"{nm('N_sections')}")

    def width(self, i: int) -> str:
        """Row i's element width dr (Table 3's integration weight): midpoint or trapezoid
        rule on the radii, along the curved blade's path (eq. G9) where it has prebend or
        presweep, divided among the azimuth sectors."""
        nm, lay = self.nm, self.layout
        c = lay.case
        e, first = i % self.n_el, i - i % self.n_el
        n = self.n_el
        r = [self.cell("r", first + j) for j in range(n)]
        hub, tip = nm("R_hub"), nm("R_tip")
        per_sector = f"/{nm('Sectors')}" if lay.geometry and c.sectors > 1 else ""
        if lay.geometry and (c.blade.prebend_m is not None or c.blade.presweep_m is not None):
            # path length along the curved blade (eq. G9): the hub end at prebend 0
            pb = [self.cell("prebend", first + j) for j in range(n)]
            ps = [self.cell("presweep", first + j) for j in range(n)]

            def seg(j: int) -> str:  # length from station j to j + 1; -1 the hub, n the tip
                r0, p0, q0 = (hub, "0", "0") if j < 0 else (r[j], pb[j], ps[j])
                r1, p1, q1 = ((tip, nm("Prebend_tip"), nm("Presweep_tip")) if j + 1 >= n
                              else (r[j + 1], pb[j + 1], ps[j + 1]))
                return f"SQRT(({r1}-{r0})^2+({p1}-{p0})^2+({q1}-{q0})^2)"

            if c.model.integration == "trapezoid":
                return f"({seg(e - 1)}+{seg(e)})/2{per_sector}"
            left = seg(-1) if e == 0 else f"{seg(e - 1)}/2"
            right = seg(n - 1) if e == n - 1 else f"{seg(e)}/2"
            return f"({left}+{right}){per_sector}"
        if c.model.integration == "trapezoid":
            left = hub if e == 0 else r[e - 1]
            right = tip if e == n - 1 else r[e + 1]
            return f"({right}-{left})/2{per_sector}"
        if c.blade.layout == "uniform":
            return f"({tip}-{hub})/{nm('N_sections')}{per_sector}"
        left = hub if e == 0 else f"({r[e - 1]}+{r[e]})/2"
        right = tip if e == n - 1 else f"({r[e]}+{r[e + 1]})/2"
        return f"({right}-{left}){per_sector}" if per_sector else f"{right}-{left}"

    # ------------------------------------------------------------------ geometry (section 7)
    def geometry(self, i: int, ref: dict[str, str]) -> dict[str, str]:
        """Row i's x_az, z_az, local cone, thrust cone, V_x and V_y (eqs G1-G8)."""
        nm, c = self.nm, self.layout.case
        f: dict[str, str] = {}
        beta = f"RADIANS({nm('Precone_deg')})"
        r, pb = ref["r"], ref["prebend"]
        f["x_az"] = f"-{r}*SIN({beta})+{pb}*COS({beta})"
        f["z_az"] = f"{r}*COS({beta})+{pb}*SIN({beta})"
        e, first = i % self.n_el, i - i % self.n_el  # element, first row of its sector block

        def seg(j: int) -> str:  # angle of the chord from station j to j + 1 (rad), eq. G4
            x0, x1 = self.cell("x_az", first + j), self.cell("x_az", first + j + 1)
            z0, z1 = self.cell("z_az", first + j), self.cell("z_az", first + j + 1)
            return f"ATAN2({z1}-{z0},-({x1}-{x0}))"  # Excel's ATAN2(x, y) = atan(y / x)

        if self.n_el == 1:
            cone = "0"
        elif e == 0:
            cone = f"DEGREES({seg(0)})"
        elif e == self.n_el - 1:
            cone = f"DEGREES({seg(e - 1)})"
        else:
            cone = f"DEGREES(({seg(e - 1)}+{seg(e)})/2)"
        f["cone"] = cone
        # the cone projecting the thrust: the same with the hub and tip points (CCBlade)
        hub_x, hub_z = f"(-{nm('R_hub')}*SIN({beta}))", f"({nm('R_hub')}*COS({beta}))"
        tip_x = f"(-{nm('R_tip')}*SIN({beta})+{nm('Prebend_tip')}*COS({beta}))"
        tip_z = f"({nm('R_tip')}*COS({beta})+{nm('Prebend_tip')}*SIN({beta}))"
        x_e, z_e = ref["x_az"], ref["z_az"]
        left = (f"ATAN2({z_e}-{hub_z},-({x_e}-{hub_x}))" if e == 0 else seg(e - 1))
        right = (f"ATAN2({tip_z}-{z_e},-({tip_x}-{x_e}))" if e == self.n_el - 1 else seg(e))
        f["cone_T"] = f"DEGREES(({left}+{right})/2)"
        sc, cc = f"SIN(RADIANS({ref['cone']}))", f"COS(RADIANS({ref['cone']}))"
        V = nm("U_inf")
        if c.operating.shear_exponent != 0:
            az = f"RADIANS({ref['azimuth']})"
            tilt = f"RADIANS({nm('Tilt_deg')})"
            height = (f"(({ref['presweep']}*SIN({az})+{ref['z_az']}*COS({az}))*COS({tilt})"
                      f"-{ref['x_az']}*SIN({tilt}))")
            V = f"{V}*(1+{height}/{nm('Hub_height')})^{nm('Shear_exp')}"
        omega = nm("Omega")
        if c.azimuth_dependent:
            az = f"RADIANS({ref['azimuth']})"
            st, ct = f"SIN(RADIANS({nm('Tilt_deg')}))", f"COS(RADIANS({nm('Tilt_deg')}))"
            sy, cy = f"SIN(RADIANS({nm('Yaw_deg')}))", f"COS(RADIANS({nm('Yaw_deg')}))"
            f["vx"] = (f"({V})*(({cy}*{st}*COS({az})+{sy}*SIN({az}))*{sc}+{cy}*{ct}*{cc})"
                       f"-{omega}*{ref['presweep']}*{sc}")
            f["vy"] = f"({V})*({cy}*{st}*SIN({az})-{sy}*COS({az}))+{omega}*{ref['z_az']}"
        else:
            f["vx"] = f"({V})*{cc}-{omega}*{ref['presweep']}*{sc}"
            f["vy"] = f"{omega}*{ref['z_az']}"
        return f

    # ------------------------------------------------------------------ Pitt-Peters (9.6)
    def pitt_peters(self, ref: dict[str, str], airfoil_index: int) -> dict[str, str]:
        """A row's a_skew (eqs 9.10-9.12) and Table 2's chain at (a_skew, a'): its own
        phi ... CIN-PL cells, the stall delay's intermediate values (if any) inline."""
        nm = self.nm
        chi0 = f"RADIANS({nm('Chi0_deg')})"
        a_skew = skew.pitt_peters_induction.formula(
            ref["a"], f"{ref['r']}/{nm('R_tip')}", ref["cos_psi_d"], chi0,
            chi=f"RADIANS({ref['chi']})")
        f = {
            "cos_psi_d": skew.cos_downwind_azimuth.formula(ref["azimuth"], nm("Yaw_deg"),
                                                           nm("Tilt_deg"), nm("Chi0_deg")),
            "chi": f"DEGREES({skew.wake_skew_angle.formula(ref['a'], chi0)})",
            "a_skew": f'IF({nm("Skew_correction")}="pitt-peters",{a_skew},{ref["a"]})',
        }
        inline = ("sd_w", "cl_lin", "cl2d", "cd2d", "d_cl", "d_cd")
        ref_s = {k: v for k, v in ref.items() if k not in inline}
        ref_s["a"] = ref["a_skew"]
        for key, skewed_key in PITT_PETERS_CHAIN.items():
            ref_s[key] = ref[skewed_key]
        chain = self.element(ref_s, airfoil_index)
        for key, skewed_key in PITT_PETERS_CHAIN.items():
            if key in chain:
                f[skewed_key] = chain[key]
        f["vrel_s"] = el.relative_velocity.formula(ref["vx"], ref["a_skew"],
                                                   f"SIN(RADIANS({ref['phi_s']}))")
        return f
