"""The public functions, taking a case as a :class:`~bem_sheet.model.case.Case`, a case file
or a bundled case's name.

The physics (:mod:`bem_sheet.hawt`, :mod:`bem_sheet.vawt`) works on validated cases only and
never reads a file; this module sits above the input layer (:mod:`bem_sheet.inputs`) and
turns a path or a name into a case (and an airfoil's name or file into an airfoil) before
it calls the physics (docs/architecture.md). Each function here is the physics function of
the same name (its docstring says what it computes) with that one difference.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from .hawt import control as _control
from .hawt import design as _design
from .hawt import gradients as _gradients
from .hawt import optimize as _optimize
from .hawt import rotor
from .hawt import surfaces as _surfaces
from .hawt.design import RotorDesign
from .inputs.case import load_case
from .inputs.design_args import check_design_args, check_designed_rotor
from .inputs.polars import load_airfoil
from .inputs.vawt_case import load_dmst_case
from .model.airfoil import NOMINAL_NAME
from .model.case import Case
from .vawt.dmst import DmstResult, DmstRotor
from .vawt.dmst import dmst as _vawt_dmst

__all__ = [
    "as_case", "cp_surface", "design_rotor", "dmst", "fixed_point", "optimal_tsr", "optimize_blade",
    "point_gradients", "power_curve", "rated_wind_speed", "solve", "sweep",
]

F = TypeVar("F", bound=Callable[..., Any])


def as_case(case: Case | str | Path) -> Case:
    """``case`` itself, or the case that a case file or a bundled case's name describes."""
    return case if isinstance(case, Case) else load_case(case)


def accepting_paths(func: F, references: str | None = None) -> F:
    """``func`` (whose first argument is a Case) taking a case file or a bundled name too.

    Its signature shows that first argument as ``Case | str | Path``; its docstring is
    ``func``'s, with the numpydoc section ``references`` (text under a ``References``
    heading) appended where ``func``'s has none.
    """

    @functools.wraps(func)
    def wrapper(case: Case | str | Path, *args: Any, **kwargs: Any) -> Any:
        return func(as_case(case), *args, **kwargs)

    sig = inspect.signature(func)
    first, *rest = sig.parameters.values()
    wrapper.__signature__ = sig.replace(  # type: ignore[attr-defined]
        parameters=[first.replace(annotation="Case | str | Path"), *rest])
    doc = inspect.cleandoc(func.__doc__ or "")
    if references and "\nReferences\n---" not in doc:
        wrapper.__doc__ = f"{doc}\n\nReferences\n----------\n{inspect.cleandoc(references)}\n"
    return wrapper  # type: ignore[return-value]


#: The literature of docs/theory.md's reference list that the BEM solve rests on.
_SWIFT = """.. [1] A. Swift, "Rotor aerodynamic modeling using blade element momentum (BEM)
   methods", Texas Tech University (2011), sections 2-5 and 7 (docs/theory.md sections 1-3)."""
_NING = """.. [2] S. A. Ning, "A simple solution method for the blade element momentum equations
   with guaranteed convergence", Wind Energy 17 (2014) 1327-1345 (docs/theory.md section 3)."""

solve = accepting_paths(rotor.solve)
sweep = accepting_paths(rotor.sweep)
fixed_point = accepting_paths(rotor.fixed_point)
power_curve = accepting_paths(_control.power_curve, """
    .. [1] J. Jonkman, S. Butterfield, W. Musial and G. Scott, "Definition of a 5-MW reference
       wind turbine for offshore system development", NREL/TP-500-38060 (2009), ch. 7 (the
       controller's regions; docs/theory.md section 6, eqs O1-O4).
    .. [2] T. Burton, N. Jenkins, D. Sharpe and E. Bossanyi, "Wind Energy Handbook", 2nd ed.,
       Wiley (2011), ch. 8 (variable-speed pitch-regulated operation).
    .. [3] S. A. Ning, "A simple solution method for the blade element momentum equations
       with guaranteed convergence", Wind Energy 17 (2014) 1327-1345 (each point's solve;
       the derivatives, docs/theory.md sections 6.1 and 10, eqs O8-O15).""")
optimal_tsr = accepting_paths(_control.optimal_tsr)
rated_wind_speed = accepting_paths(_control.rated_wind_speed)
cp_surface = accepting_paths(_surfaces.cp_surface, f"{_SWIFT}\n{_NING}")
optimize_blade = accepting_paths(_optimize.optimize_blade)
point_gradients = accepting_paths(_gradients.point_gradients)


def design_rotor(*, blades: int, tip_radius_m: float, design_tsr: float,
                 airfoil: str = NOMINAL_NAME, sections: int = 20, hub_radius_m: float = 0.0,
                 method: str = "schmitz", cl_design: float | None = None,
                 alpha_design_deg: float | None = None, max_chord_m: float | None = None,
                 pitch_deg: float = 0.0, base_dir: Path | None = None) -> RotorDesign:
    """Design the ideal blade (chord, twist) by ``method``: :func:`bem_sheet.hawt.design.design_rotor`
    (docs/theory.md section 5) with the inputs checked first (each error keyed by its
    command-line option) and the designed rotor after.

    Parameters
    ----------
    airfoil : str
        A bundled airfoil's name, ``nominal``, or an airfoil file (relative to ``base_dir``,
        default the working folder).
    blades, tip_radius_m, design_tsr, sections, hub_radius_m, method, cl_design,
    alpha_design_deg, max_chord_m, pitch_deg
        As :func:`bem_sheet.hawt.design.design_rotor` (m, deg).

    Returns
    -------
    RotorDesign
        The station table and a case the solver runs.

    References
    ----------
    .. [1] J. F. Manwell, J. G. McGowan and A. L. Rogers, "Wind Energy Explained", 2nd ed.,
       Wiley (2009), secs. 3.7-3.8 (the betz and schmitz methods; docs/theory.md section 5).
    .. [2] M. O. L. Hansen, "Aerodynamics of Wind Turbines", 2nd ed., Earthscan (2008),
       ch. 6 (Glauert's optimum, eq. 6.33, and the design with tip loss and drag).
    .. [3] T. Burton, N. Jenkins, D. Sharpe and E. Bossanyi, "Wind Energy Handbook", 2nd ed.,
       Wiley (2011), sec. 3.7.
    """
    check_design_args(blades, tip_radius_m, design_tsr, sections, hub_radius_m, method,
                      cl_design, alpha_design_deg, max_chord_m, pitch_deg)
    af = load_airfoil(airfoil, base_dir=base_dir if base_dir is not None else Path.cwd())
    design = _design.design_rotor(
        blades=blades, tip_radius_m=tip_radius_m, design_tsr=design_tsr, airfoil=af,
        airfoil_name=airfoil, sections=sections, hub_radius_m=hub_radius_m, method=method,
        cl_design=cl_design, alpha_design_deg=alpha_design_deg, max_chord_m=max_chord_m,
        pitch_deg=pitch_deg)
    check_designed_rotor(design)
    return design


def dmst(rotor: DmstRotor | str | Path, tsr: Any = None) -> DmstResult:
    """The double-multiple streamtube model of a VAWT (docs/theory.md section 8).

    Parameters
    ----------
    rotor : DmstRotor or str or Path
        The rotor, a VAWT case file or a bundled case's name (read by
        :func:`~bem_sheet.inputs.vawt_case.load_dmst_case`).
    tsr : array_like of float, optional
        Equatorial tip speed ratios (-); default 1 to 10 by 0.25.

    Returns
    -------
    DmstResult
        ``curve`` (x, cp, ct, cq, converged, ...; ``cp`` and ``ct`` net of the struts, with
        ``strut_cp``, ``strut_ct`` and the blockage-corrected ``cp_blocked``, ``ct_blocked``,
        ``x_blocked``), ``tubes`` (one row per disc) and ``strut_elements``, as
        :func:`bem_sheet.vawt.dmst.dmst` gives them.

    References
    ----------
    .. [1] J. H. Strickland, "The Darrieus turbine: a performance prediction model using
       multiple streamtubes", SAND75-0431 (1975).
    .. [2] I. Paraschivoiu, "Double-multiple streamtube model for Darrieus wind turbines",
       NASA CP-2185 (1981); "Wind Turbine Design, with Emphasis on Darrieus Concept",
       Polytechnic International Press (2002), ch. 4 (docs/theory.md section 8, D1-D12).
    .. [3] D. E. Berg, "An improved double-multiple streamtube model for the Darrieus-type
       vertical axis wind turbine", Sandia National Laboratories (1983) (dynamic stall,
       S1-S5).
    .. [4] A. S. Bahaj, A. F. Molland, J. R. Chaplin and W. M. J. Batten, "Power and thrust
       measurements of marine current turbines under various hydrodynamic flow conditions
       in a cavitation tunnel and a towing tank", Renewable Energy 32 (2007) 407-426 (the
       blockage correction, section 8.5).
    """
    if not isinstance(rotor, DmstRotor):
        rotor = load_dmst_case(rotor)
    return _vawt_dmst(rotor, tsr)
