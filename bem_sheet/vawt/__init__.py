"""Vertical-axis (Darrieus) rotors: Beans' closed-form model (:mod:`.beans`) and the
double-multiple streamtube model (:mod:`.dmst`). Their case files are read by
:mod:`bem_sheet.inputs.vawt_case`."""

from .beans import (
    Airfoil2D,
    DarrieusRotor,
    cosine_integrals,
    fit_airfoil,
    gamma_from_height,
    height_from_gamma,
)
from .dmst import DmstResult, DmstRotor, dmst

__all__ = ["Airfoil2D", "DarrieusRotor", "DmstResult", "DmstRotor", "cosine_integrals", "dmst",
           "fit_airfoil", "gamma_from_height", "height_from_gamma"]
