"""Vertical-axis (Darrieus) rotors: Beans' closed-form model (:mod:`.beans`)."""

from .beans import (
    Airfoil2D,
    DarrieusRotor,
    cosine_integrals,
    fit_airfoil,
    gamma_from_height,
    height_from_gamma,
    load_vawt_case,
    vawt_from_dict,
)

__all__ = ["Airfoil2D", "DarrieusRotor", "cosine_integrals", "fit_airfoil", "gamma_from_height",
           "height_from_gamma", "load_vawt_case", "vawt_from_dict"]
