"""bem_sheet: blade-element momentum rotor aerodynamics written out as live Excel workbooks."""

from .api import BETZ_LIMIT, BemResult, solve, sweep
from .case import Case, load_case
from .errors import BemSheetError, InputError
from .polar import NominalAirfoil, Polar, load_airfoil, load_polar

__all__ = [
    "BETZ_LIMIT", "BemResult", "BemSheetError", "Case", "InputError", "NominalAirfoil",
    "Polar", "load_airfoil", "load_case", "load_polar", "solve", "sweep",
]
__version__ = "0.1.0"
