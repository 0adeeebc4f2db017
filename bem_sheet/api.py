"""The public functions, taking a case as a :class:`~bem_sheet.model.case.Case`, a case file
or a bundled case's name.

The physics (:mod:`bem_sheet.hawt`, :mod:`bem_sheet.vawt`) works on validated cases only and
never reads a file; this module sits above the input layer (:mod:`bem_sheet.inputs`) and
turns a path or a name into a case before it calls the physics (docs/architecture.md).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from .hawt import api as _rotor
from .hawt import design as _design
from .hawt import gradients as _gradients
from .hawt import operation as _operation
from .hawt import optimize as _optimize
from .inputs.case import load_case
from .inputs.vawt_case import load_dmst_case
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


def accepting_paths(func: F) -> F:
    """``func`` (whose first argument is a Case) taking a case file or a bundled name too."""

    @functools.wraps(func)
    def wrapper(case: Case | str | Path, *args: Any, **kwargs: Any) -> Any:
        return func(as_case(case), *args, **kwargs)

    return wrapper  # type: ignore[return-value]


solve = accepting_paths(_rotor.solve)
sweep = accepting_paths(_rotor.sweep)
fixed_point = accepting_paths(_rotor.fixed_point)
power_curve = accepting_paths(_operation.power_curve)
optimal_tsr = accepting_paths(_operation.optimal_tsr)
rated_wind_speed = accepting_paths(_operation.rated_wind_speed)
cp_surface = accepting_paths(_operation.cp_surface)
optimize_blade = accepting_paths(_optimize.optimize_blade)
point_gradients = accepting_paths(_gradients.point_gradients)
design_rotor = _design.design_rotor


def dmst(rotor: DmstRotor | str | Path, tsr: Any = None) -> DmstResult:
    """:func:`bem_sheet.vawt.dmst.dmst` of ``rotor``, a :class:`~bem_sheet.vawt.dmst.DmstRotor`,
    a VAWT case file or a bundled case's name (read by
    :func:`~bem_sheet.inputs.vawt_case.load_dmst_case`)."""
    if not isinstance(rotor, DmstRotor):
        rotor = load_dmst_case(rotor)
    return _vawt_dmst(rotor, tsr)
