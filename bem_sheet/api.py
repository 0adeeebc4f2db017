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
from .hawt import control as _control
from .hawt import design as _design
from .hawt import gradients as _gradients
from .hawt import optimize as _optimize
from .hawt import surfaces as _surfaces
from .inputs.case import Case, load_case

__all__ = [
    "as_case", "cp_surface", "design_rotor", "fixed_point", "optimal_tsr", "optimize_blade",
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
power_curve = accepting_paths(_control.power_curve)
optimal_tsr = accepting_paths(_control.optimal_tsr)
rated_wind_speed = accepting_paths(_control.rated_wind_speed)
cp_surface = accepting_paths(_surfaces.cp_surface)
optimize_blade = accepting_paths(_optimize.optimize_blade)
point_gradients = accepting_paths(_gradients.point_gradients)
design_rotor = _design.design_rotor
