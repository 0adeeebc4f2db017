"""The ``Iteration (Basic)`` / ``Iteration (Refined)`` sheets of ``iteration="unrolled"``:
Swift's fixed-point iteration of a (and a'), relaxed, laid out step by step in plain
formulas; the last step feeds the a column of its BEM sheet."""

from __future__ import annotations

import numpy as np

from ..hawt.element import HIGH_INDUCTION
from ..hawt.rotor import FixedPointRun
from . import style
from .bem import SKEW_MOMENTUM_COLUMNS, BemSheet, column_format
from .bem_values import correction_helper_values, lookup_values, skew_momentum_values
from .cells import HEADER_FONT, NOTE_FONT, TITLE_FONT, SheetWriter
from .charts import column_letter


def write_iteration_sheet(self: BemSheet, run: FixedPointRun) -> None:
    """Lay out the sheet's ``steps`` fixed-point steps of ``run``: a block of n rows per
    step, the blocks one empty row apart (``self``: the BEM sheet whose a column the last
    step feeds).

    The empty row is load-bearing. Adjacent cells whose formulas are the same up to relative
    references form one shared "formula group" in LibreOffice; without the gap, a column such
    as ``a`` (``=a_next`` of the row n up) would be one group over every step, which depends
    on the ``a_next`` group, which depends on it again: a cycle between groups, though none
    between cells. LibreOffice's threaded group calculation, reached through the deep chain
    of steps, then meets a cell still running and reports a circular reference (Err:522,
    saved as #VALUE!) along one element's whole chain (seen on the yawed Phase VI, 100
    elements, 114 steps: element 1 from step 2 on). Split by the gap, every group lies in
    one step and depends only on its own and the previous step's groups."""
    wi = SheetWriter(self.wb, self.iter_title)
    self.iter_writer = wi
    m, nm = self.m, self.nm
    refined = m.refined
    helpers = [key for model in HIGH_INDUCTION.values() for key, _ in model.helpers]
    keys = ["step", "SN", "a", "ap", "phi", "F_tip", "F_hub", "F", "alpha", "alook", "row",
            "cl", "cd", "cn", "c_inplane",
            *[k for k, _ in SKEW_MOMENTUM_COLUMNS if k in self.cols], "k", "kp", *helpers,
            "a_new", "ap_new", "a_next", "ap_next"]
    if not refined:
        keys = [k for k in keys if k not in ("ap", "F_tip", "F_hub", "F", "k", "kp", "ap_new",
                                             "ap_next", *helpers)]
    col = {k: i + 1 for i, k in enumerate(keys)}
    wi.text(1, 1, f"Fixed-point iteration of {self.w.title}", TITLE_FONT)
    wi.text(2, 1, f"Swift's iteration of a, relaxed: a_next = a + w (a_new - a). {self.steps} "
                  f"steps from a = Initial_a; the last a_next feeds Table 2 of "
                  f"'{self.w.title}'.", NOTE_FONT)
    for k, c in col.items():
        wi.text(4, c, k, HEADER_FONT)
    b = m.case.blade
    n = self.n
    main = self.w.title
    relax = nm("Relaxation")
    final: list[tuple[str, str]] = []
    pitch = n + 1  # rows per step: n elements and the empty row that splits formula groups
    for j in range(self.steps):
        history = run.history
        a_j, ap_j = history[j, 0], history[j, 1]
        st = run.state(j)
        alook, rows = lookup_values(m, st)
        vals = {"phi": np.degrees(st.phi), "F_tip": st.F_tip, "F_hub": st.F_hub,
                "F": st.F, "alpha": st.alpha_deg, "alook": alook, "row": rows,
                "cl": st.cl, "cd": st.cd, "cn": st.cn, "c_inplane": st.c_inplane, "k": st.k,
                "kp": st.kp, "a_new": st.a_new, "ap_new": st.a_prime_new,
                "a_next": history[j + 1, 0], "ap_next": history[j + 1, 1],
                **correction_helper_values(st)}
        if self.skew_k:  # Glauert's yawed momentum: the axial k and Newton's steps
            vals.update(skew_momentum_values(m, st, self.chi0))
        for i in range(n):
            row = 5 + j * pitch + i
            ref = {k: f"{column_letter(c)}{row}" for k, c in col.items()}
            main_row = self.first + i
            # inputs from the main sheet
            ref["r"] = f"'{main}'!{column_letter(self.cols['r'])}{main_row}"
            ref["twist"] = f"'{main}'!{column_letter(self.cols['twist'])}{main_row}"
            ref["sigma"] = f"'{main}'!{column_letter(self.cols['sigma'])}{main_row}"
            for key in ("c_r", "sd_fl", "sd_gd"):  # stall delay: per-element constants
                if key in self.cols:
                    ref[key] = f"'{main}'!{column_letter(self.cols[key])}{main_row}"
            if self.geometry:
                ref["vx"] = f"'{main}'!{column_letter(self.cols['vx'])}{main_row}"
                ref["vy"] = f"'{main}'!{column_letter(self.cols['vy'])}{main_row}"
            wi.number(row, col["step"], j + 1)
            wi.number(row, col["SN"], i % self.n_el + 1)
            if j == 0:
                wi.formula(row, col["a"], nm("Initial_a"), a_j[i], fmt=style.INDUCTION)
                if refined:
                    wi.number(row, col["ap"], 0.0, fmt=style.INDUCTION)
            else:
                prev = 5 + (j - 1) * pitch + i
                wi.formula(row, col["a"], f"{column_letter(col['a_next'])}{prev}", a_j[i],
                           fmt=style.INDUCTION)
                if refined:
                    wi.formula(row, col["ap"], f"{column_letter(col['ap_next'])}{prev}", ap_j[i],
                               fmt=style.INDUCTION)
            formulas = self.formulas.element(ref, int(b.airfoil_index[i % self.n_el]))
            formulas["a_next"] = f"{ref['a']}+{relax}*({ref['a_new']}-{ref['a']})"
            if refined:
                formulas["ap_next"] = f"{ref['ap']}+{relax}*({ref['ap_new']}-{ref['ap']})"
            for k, text in formulas.items():
                if k in col:
                    fmt = style.INDUCTION if k in ("a_next", "ap_next") else column_format(k)
                    wi.formula(row, col[k], text, vals[k][i], fmt=fmt)
            if j == self.steps - 1:
                final.append((f"'{wi.title}'!{ref['a_next']}",
                              f"'{wi.title}'!{ref['ap_next']}" if refined else ""))
    self.iter_final = final
    wi.ws.freeze_panes = "C5"
    wi.title_rows = "4:4"
    # step, section number, a (and a') on every printed page
    wi.title_cols = "A:D" if refined else "A:C"
