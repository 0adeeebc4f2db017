"""The blade of a HAWT case: uniform sections (Swift eq. 5.2) or a station table from the
``[blade]`` table, or the stations of an OpenFAST deck or windIO file; each distinct
airfoil loaded once."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.airfoil import NOMINAL_NAME, Airfoil
from ..model.case import Blade, Rotor
from ..model.values import integer, number
from .casefile import only_keys, required
from .limits import MAX_STATIONS
from .openfast import Deck
from .polars import load_airfoil
from .stations import read_stations
from .validate import Origin, uniform_origin


def blade_from_table(t: dict[str, Any], src: str, base_dir: Path, rotor: Rotor
                     ) -> tuple[Blade, Origin]:
    """The blade of a ``[blade]`` table (uniform sections or ``stations``, a CSV file relative
    to ``base_dir``) and the origin of its values (for :func:`~.validate.validate_rotor`)."""
    hub, tip = rotor.hub_radius_m, rotor.tip_radius_m
    reynolds = t.get("reynolds")
    if reynolds is not None:
        reynolds = number(reynolds, src, "blade.reynolds", low=0.0, low_open=True)
    if "stations" in t:
        only_keys(t, ("stations", "reynolds"), src, "blade")
        spec = t["stations"]
        if not isinstance(spec, str):
            raise InputError("must be a CSV file name (text)", source=src, key="blade.stations",
                             value=spec)
        csv_path = (base_dir / spec) if not Path(spec).is_absolute() else Path(spec)
        r, chord, twist, names, geo, lines = read_stations(csv_path, hub, tip)
        airfoil_base = csv_path.parent
        layout, stations_file = "stations", str(csv_path)
        origin = Origin({k: (src, f"rotor.{k}") for k in ("blades", "tip_radius_m",
                                                          "hub_radius_m")},
                        lambda f, i: (str(csv_path), f"line {lines[i]}: {f}"),
                        (str(csv_path), "stations"))
    else:
        only_keys(t, ("sections", "chord_m", "twist_deg", "airfoil", "reynolds"), src, "blade")
        n = integer(required(t, "sections", src, "blade"), src, "blade.sections", low=1,
                    high=MAX_STATIONS)
        c = number(required(t, "chord_m", src, "blade"), src, "blade.chord_m", low=0.0, low_open=True)
        tw = number(t.get("twist_deg", 0.0), src, "blade.twist_deg", low=-180.0, high=180.0)
        af = t.get("airfoil", NOMINAL_NAME)
        if not isinstance(af, str) or not af:
            raise InputError("must be an airfoil name or file path (text)", source=src,
                             key="blade.airfoil", value=af)
        i = np.arange(1, n + 1)
        r = hub + (i - 0.5) * (tip - hub) / n  # Swift eq. 5.2 (shifted by the hub)
        chord = np.full(n, c)
        twist = np.full(n, tw)
        names = [af] * n
        airfoil_base = base_dir
        layout, stations_file = "uniform", None
        geo = {}
        origin = uniform_origin(src)
    loaded, index = load_airfoils(names, names, airfoil_base, reynolds,
                                   stations_file or src, layout)
    return Blade(r, chord, twist, tuple(names), tuple(loaded), index, layout, stations_file,
                 reynolds, geo.get("prebend_m"), geo.get("presweep_m")), origin


def load_airfoils(names: list[str], specs: list[str], base: Path, reynolds: float | None,
                   src: str, layout: str) -> tuple[list[Airfoil], np.ndarray]:
    """Each distinct airfoil loaded once; the index of each station's airfoil."""
    unique: dict[str, int] = {}
    loaded: list[Airfoil] = []
    index = np.empty(len(specs), dtype=np.intp)
    for j, spec in enumerate(specs):
        if spec not in unique:
            try:
                loaded.append(load_airfoil(spec, base_dir=base, reynolds=reynolds))
            except InputError as exc:
                if layout == "deck":  # the polar's own message names its file and line
                    raise
                raise InputError(str(exc), source=src,
                                 key="airfoil" if layout != "uniform" else "blade.airfoil",
                                 show_value=False) from None
            unique[spec] = len(loaded) - 1
        index[j] = unique[spec]
    return loaded, index


def blade_from_deck(deck: Deck, reynolds: float | None, straight: bool) -> Blade:
    """The blade of a deck or windIO file (``straight``: without its prebend and presweep)."""
    b = deck.blade
    if "polars" in b:  # a windIO file: the polars are already built, one per station
        loaded = []
        index = np.empty(len(b["polars"]), dtype=np.intp)
        seen: dict[int, int] = {}
        for j, pol in enumerate(b["polars"]):
            if id(pol) not in seen:
                seen[id(pol)] = len(loaded)
                loaded.append(pol)
            index[j] = seen[id(pol)]
        names = [pol.name for pol in b["polars"]]
    else:
        files = [str(p) for p in b["airfoil_files"]]
        names = [Path(f).stem for f in files]
        loaded, index = load_airfoils(names, files, Path(b["source"]).parent, reynolds,
                                       b["source"], "deck")
    return Blade(np.asarray(b["r_m"]), np.asarray(b["chord_m"]), np.asarray(b["twist_deg"]),
                 tuple(names), tuple(loaded), index, "stations", b["source"], reynolds,
                 None if straight else np.asarray(b["prebend_m"]),
                 None if straight else np.asarray(b["presweep_m"]))


__all__ = ["blade_from_deck", "blade_from_table", "load_airfoils"]
