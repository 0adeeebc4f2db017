"""bem_sheet: blade-element momentum rotor aerodynamics written out as live Excel workbooks."""

__version__ = "0.1.0"

from .api import BETZ_LIMIT, BemResult, solve, sweep
from .case import Case, load_case
from .errors import BemSheetError, InputError
from .polar import NominalAirfoil, Polar, load_airfoil, load_polar
from .vawt import DarrieusRotor, load_vawt_case
from .workbook import write_workbook

__all__ = [
    "BETZ_LIMIT", "BemResult", "BemSheetError", "Case", "DarrieusRotor", "InputError",
    "NominalAirfoil", "Polar", "load_airfoil", "load_case", "load_polar", "load_vawt_case",
    "solve", "sweep", "write_workbook",
]

