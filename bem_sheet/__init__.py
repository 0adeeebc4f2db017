"""bem_sheet: blade-element momentum rotor aerodynamics written out as live Excel workbooks.

Layout: ``hawt`` (airfoil lookup, corrections, element kernel, solvers, case files, the
pandas API), ``vawt`` (Beans' closed-form Darrieus model and the double-multiple
streamtube model), ``sheets`` (the cell writer,
charts and one module per workbook sheet), ``course`` (assignments and grading),
``report`` (comparison reports); bundled data through :mod:`bem_sheet.resources`.

The public names below are imported on first use (PEP 562 module ``__getattr__``), so that
``import bem_sheet`` and the command line's ``--help`` do not load scipy, pandas, openpyxl
and matplotlib; ``from bem_sheet import solve`` and ``bem_sheet.solve`` work as before.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__ as __version__
from .errors import BemSheetError, InputError

#: Public name -> the module (relative to this package) that defines it.
_LAZY: dict[str, str] = {
    "NominalAirfoil": ".hawt.airfoil", "Polar": ".hawt.airfoil", "load_airfoil": ".inputs.polars",
    "load_polar": ".inputs.polars",
    "BETZ_LIMIT": ".hawt.api", "BemResult": ".hawt.api", "solve": ".api",
    "sweep": ".api",
    "Case": ".inputs.case", "Control": ".inputs.case", "load_case": ".inputs.case",
    "RotorDesign": ".hawt.design", "design_rotor": ".api", "ideal_cp": ".hawt.design",
    "aep": ".hawt.energy", "cp_surface": ".api",
    "power_curve": ".api", "read_rosco": ".inputs.rosco",
    "write_rosco": ".inputs.rosco",
    "optimize_blade": ".api", "point_gradients": ".api",
    "write_workbook": ".sheets.workbook",
    "DarrieusRotor": ".vawt", "DmstRotor": ".vawt", "dmst": ".vawt", "load_dmst_case": ".vawt",
    "load_vawt_case": ".vawt",
}

#: Sub-packages reachable as attributes (``bem_sheet.hawt``) without an explicit import.
_SUBMODULES = ("api", "casefile", "cli", "course", "errors", "fileio", "hawt", "inputs", "progress", "report",
               "resources", "sheets", "vawt")

__all__ = [
    "BETZ_LIMIT", "BemResult", "BemSheetError", "Case", "Control", "DarrieusRotor", "DmstRotor",
    "InputError", "dmst", "load_dmst_case",
    "NominalAirfoil", "Polar", "RotorDesign", "aep", "cp_surface", "design_rotor", "ideal_cp",
    "load_airfoil", "load_case", "load_polar", "load_vawt_case", "optimize_blade",
    "point_gradients", "power_curve", "read_rosco",
    "solve", "sweep", "write_rosco", "write_workbook",
]


def __getattr__(name: str) -> Any:
    """Import a public name (or a sub-package) on first access and keep it."""
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name], __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__) | set(_SUBMODULES))


if TYPE_CHECKING:  # for type checkers and IDEs: the names as eager imports
    from .api import cp_surface, power_curve
    from .hawt.airfoil import NominalAirfoil, Polar
    from .hawt.api import BETZ_LIMIT, BemResult, solve, sweep
    from .hawt.design import RotorDesign, design_rotor, ideal_cp
    from .hawt.energy import aep
    from .hawt.gradients import point_gradients
    from .hawt.optimize import optimize_blade
    from .inputs.case import Case, Control, load_case
    from .inputs.polars import load_airfoil, load_polar
    from .inputs.rosco import read_rosco, write_rosco
    from .sheets.workbook import write_workbook
    from .vawt import DarrieusRotor, DmstRotor, dmst, load_dmst_case, load_vawt_case
