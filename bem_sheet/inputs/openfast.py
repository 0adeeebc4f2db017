"""OpenFAST decks as bem_sheet cases: AeroDyn v15 (primary and blade files, AirfoilInfo v1
polars) and ElastoDyn.

What is read, and how it maps (AeroDyn v15 and ElastoDyn input-file documentation,
OpenFAST 3.x; sign conventions as docs/theory.md section 7 states them):

* AeroDyn primary: ``AirDens`` ("default": 1.225 kg/m^3, AeroDyn's documented default for
  air), ``TipLoss``, ``HubLoss``, ``TanInd`` onto ``[model]``; ``AFNames`` (``NumAFfiles``
  lines) and ``ADBlFile(1)``, relative to the primary file as OpenFAST resolves them.
  AeroDyn's BEMT uses Buhl's high-induction correction and the polars as given, so the case
  gets ``high_induction = "buhl"``, ``post_stall = "none"`` and, for CCBlade-comparable loads,
  ``integration = "trapezoid"``. What the deck asks for that the solver does not model
  (dynamic BEMT or OLAF wakes, unsteady aerodynamics, the skewed-wake correction, tower
  influence, drag left out of the induction, 2-D table interpolation) is a
  :class:`DeckWarning`.
* AeroDyn blade file: ``BlSpn`` (m from the blade root along the pitch axis, so
  r = HubRad + BlSpn), ``BlCrvAC`` (prebend, positive downwind), ``BlSwpAC`` (presweep),
  ``BlTwist`` (deg), ``BlChord`` (m), ``BlAFID`` (1-based into ``AFNames``). ``BlCrvAng`` is
  not used: the local cone follows from the prebend curve itself (eq. G4, as CCBlade).
  Nodes at r <= HubRad or r >= TipRad (1 - TIP_NODE_RTOL) (the root node at BlSpn = 0,
  a tip node) are the ends of the integration, where the loads are zero (trapezoid with
  zero end loads, as CCBlade); they are left out of the stations. The tip's prebend and
  presweep are a tip node's, else the straight-line continuation of the last two nodes
  to TipRad.
* ElastoDyn: ``NumBl``, ``TipRad``, ``HubRad``, ``PreCone(1)`` and ``ShftTilt`` (OpenFAST's
  signs are the opposite of CCBlade's: PreCone -4 deg is a precone of 4 deg, upwind;
  ShftTilt -6 deg a tilt of 6 deg), ``RotSpeed`` (rpm) and ``BlPitch(1)`` (deg) as the
  operating point, and the hub height TowerHt + Twr2Shft + OverHang sin(ShftTilt)
  (ElastoDyn's geometry) when those three are present.

AeroDyn and ElastoDyn hold no wind speed (InflowWind does): a deck loaded directly gets
``DECK_WIND_SPEED_M_S``; a case file naming the deck gives its own ``[operating]``.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .fileio import read_text
from .limits import MAX_STATIONS
from .validate import Origin

#: AeroDyn's documented default air density (kg/m^3) for ``AirDens = "default"``.
AERODYN_DEFAULT_AIR_DENSITY = 1.225
#: A blade node (or station) at r >= TipRad (1 - TIP_NODE_RTOL) is the tip: the
#: integration's end point, zero load (the IEA 15-MW deck's last node, 7e-5 m inside
#: TipRad, 5.8e-7 of it, is one); 1e-5 of the tip radius is 1.2 mm on the IEA 15-MW.
TIP_NODE_RTOL = 1e-5
#: Wind speed (m/s) given to a deck loaded on its own (the deck holds none).
DECK_WIND_SPEED_M_S = 8.0


class DeckWarning(UserWarning):
    """Something an OpenFAST deck asks for that bem_sheet does not model."""


_TOKEN = re.compile(r'\s*("[^"]*"|\'[^\']*\'|\S+)')


@dataclass
class ValueFile:
    """An OpenFAST input file of ``value  Label  - description`` lines."""

    path: Path
    lines: list[str]
    labels: dict[str, tuple[str, int]]  # lower-case label -> (value text, 0-based line)

    def has(self, label: str) -> bool:
        return label.lower() in self.labels

    def text(self, label: str) -> tuple[str, int]:
        try:
            return self.labels[label.lower()]
        except KeyError:
            raise InputError(f"missing {label} (is this the right OpenFAST file?)",
                             source=self.path, key=label, show_value=False) from None

    def number(self, label: str, *, low: float | None = None, high: float | None = None,
               default: float | None = None) -> float:
        value, i = self.text(label)
        if value.strip("\"'").lower() == "default" and default is not None:
            return default
        try:
            x = float(value)
        except ValueError:
            raise InputError(f"{label} must be a number", source=self.path, key=f"line {i + 1}",
                             value=value) from None
        if not math.isfinite(x) or (low is not None and x < low) or (high is not None and x > high):
            allowed = f"[{low if low is not None else '-inf'}, {high if high is not None else 'inf'}]"
            raise InputError(f"{label} must be a finite number in {allowed}", source=self.path,
                             key=f"line {i + 1}", value=value)
        return x

    def integer(self, label: str, low: int = 0, high: int = 10_000) -> int:
        x = self.number(label, low=low, high=high)
        if x != int(x):
            _, i = self.text(label)
            raise InputError(f"{label} must be a whole number", source=self.path,
                             key=f"line {i + 1}", value=x)
        return int(x)

    def flag(self, label: str) -> bool:
        value, i = self.text(label)
        v = value.strip("\"'").lower()
        if v in ("true", "t"):
            return True
        if v in ("false", "f"):
            return False
        raise InputError(f"{label} must be True or False", source=self.path,
                         key=f"line {i + 1}", value=value)

    def path_value(self, label: str) -> Path:
        """A file named by ``label``, relative to this file's folder (as OpenFAST)."""
        value, _ = self.text(label)
        return _relative(self.path, value)


def _relative(base: Path, value: str) -> Path:
    name = value.strip().strip("\"'")
    p = Path(name)
    return p if p.is_absolute() else Path(os.path.normpath(base.parent / p))


def read_value_file(path: Path, what: str) -> ValueFile:
    """Parse the ``value Label`` lines of an OpenFAST file (comment lines skipped)."""
    text = read_text(path, what)
    lines = text.splitlines()
    labels: dict[str, tuple[str, int]] = {}
    for i, line in enumerate(lines):
        s = line.strip()
        if not s or s.startswith(("!", "#", "--", "==")):
            continue
        tokens = _TOKEN.findall(line)
        if len(tokens) >= 2:
            label = tokens[1].lower()
            if label not in labels and re.match(r"^[a-z][a-z0-9_()]*$", label):
                labels[label] = (tokens[0], i)
    return ValueFile(path, lines, labels)


def is_aerodyn_file(path: Path) -> bool:
    """True when ``path`` looks like an AeroDyn v15 primary input file: its first line is
    OpenFAST's header, e.g. ``------- AERODYN v15.03.* INPUT FILE ------``."""
    try:
        with open(path, "rb") as fh:
            first = fh.readline(400).decode("utf-8-sig", errors="replace").upper()
    except OSError:
        return False
    first = " ".join(first.split())  # tabs or runs of spaces between the words
    return "AERODYN" in first and "INPUT FILE" in first and "BLADE" not in first


@dataclass
class Deck:
    """What a deck defines, in bem_sheet's terms (see the module docstring)."""

    rotor: dict[str, Any]
    blade: dict[str, Any]  # r_m, chord_m, twist_deg, prebend_m, presweep_m, airfoil_files
    model: dict[str, Any]
    operating: dict[str, Any]
    notes: list[str]


def find_elastodyn(aerodyn: Path) -> Path:
    """The ElastoDyn file of a deck: the ``EDFile`` of a ``.fst`` beside the AeroDyn file
    that names it, else the only ``*ElastoDyn*.dat`` in its folder."""
    folder = aerodyn.parent
    for fst in sorted(folder.glob("*.fst")):
        f = read_value_file(fst, "the OpenFAST .fst file")
        if f.has("AeroFile") and f.path_value("AeroFile").resolve() == aerodyn.resolve() \
                and f.has("EDFile"):
            return f.path_value("EDFile")
    found = [p for p in sorted(folder.glob("*.dat")) if "elastodyn" in p.name.lower()
             and "blade" not in p.name.lower() and "tower" not in p.name.lower()]
    if len(found) == 1:
        return found[0]
    raise InputError("cannot tell which ElastoDyn file goes with this AeroDyn file (no .fst "
                     f"naming it, {len(found)} *ElastoDyn*.dat files beside it); write a case "
                     "file with [rotor] elastodyn = \"...\" and [blade] aerodyn = \"...\"",
                     source=aerodyn, show_value=False)


def read_deck(aerodyn: Path, elastodyn: Path | None = None) -> Deck:
    """Read an AeroDyn v15 primary file, its blade file and ElastoDyn (found if not given)."""
    aerodyn = Path(aerodyn)
    if elastodyn is None:
        elastodyn = find_elastodyn(aerodyn)
    ad = read_value_file(aerodyn, "the AeroDyn file")
    ed = read_value_file(Path(elastodyn), "the ElastoDyn file")
    notes: list[str] = []

    # ---------------------------------------------------------------- ElastoDyn
    blades = ed.integer("NumBl", 1, 20)
    tip = ed.number("TipRad", low=0.0)
    hub = ed.number("HubRad", low=0.0)
    if not 0 <= hub < tip:
        _, i = ed.text("HubRad")
        raise InputError(f"HubRad must be in [0, TipRad = {tip:g}) m", source=ed.path,
                         key=f"line {i + 1}", value=hub)
    precone = -ed.number("PreCone(1)", low=-45.0, high=45.0)
    tilt = -ed.number("ShftTilt", low=-45.0, high=45.0)
    rotor: dict[str, Any] = {"blades": blades, "tip_radius_m": tip, "hub_radius_m": hub,
                             "precone_deg": precone, "tilt_deg": tilt}
    if all(ed.has(k) for k in ("TowerHt", "Twr2Shft", "OverHang")):
        rotor["hub_height_m"] = (ed.number("TowerHt") + ed.number("Twr2Shft")
                                 + ed.number("OverHang") * math.sin(math.radians(-tilt)))
    operating: dict[str, Any] = {}
    if ed.has("RotSpeed"):
        rpm = ed.number("RotSpeed", low=0.0)
        if rpm > 0:
            operating["rotor_speed_rpm"] = rpm
    if ed.has("BlPitch(1)"):
        operating["pitch_deg"] = ed.number("BlPitch(1)", low=-90.0, high=90.0)
    for k in ("PreCone(2)", "PreCone(3)"):
        if ed.has(k) and blades >= int(k[-2]) and ed.number(k) != -precone:
            notes.append(f"{ed.path.name}: {k} differs from PreCone(1); every blade takes "
                         "PreCone(1)")

    # ---------------------------------------------------------------- AeroDyn primary
    rho = ad.number("AirDens", low=0.0, default=AERODYN_DEFAULT_AIR_DENSITY)
    if rho <= 0:
        raise InputError("AirDens must be > 0", source=ad.path, key="AirDens", value=rho)
    operating["air_density_kg_m3"] = rho
    model: dict[str, Any] = {
        "tip_loss": ad.flag("TipLoss"), "hub_loss": ad.flag("HubLoss") and hub > 0,
        "tangential_induction": ad.flag("TanInd"), "high_induction": "buhl",
        "post_stall": "none", "integration": "trapezoid",
    }
    _unmodelled(ad, notes)
    n_af = ad.integer("NumAFfiles", 1, 1000)
    first, i0 = ad.text("AFNames")
    names = [(first, i0)]
    for k in range(1, n_af):
        j = i0 + k
        tokens = _TOKEN.findall(ad.lines[j]) if j < len(ad.lines) else []
        if not tokens or not tokens[0].startswith(("\"", "'")) and "." not in tokens[0]:
            raise InputError(f"NumAFfiles = {n_af} but AFNames has only {k} file names",
                             source=ad.path, key=f"line {j + 1}", show_value=False)
        names.append((tokens[0], j))
    af_files = [_relative(ad.path, text) for text, _ in names]
    for p, (text, j) in zip(af_files, names, strict=True):
        if not p.is_file():
            raise InputError("polar file not found (AFNames resolve relative to the AeroDyn "
                             "file)", source=ad.path, key=f"line {j + 1}: AFNames",
                             value=text.strip("\"'"))
    blade_path = ad.path_value("ADBlFile(1)")
    if not blade_path.is_file():
        raise InputError("blade file not found (relative to the AeroDyn file)", source=ad.path,
                         key="ADBlFile(1)", value=str(blade_path))
    blade = _read_blade_file(blade_path, hub, tip, n_af)
    blade["airfoil_files"] = [af_files[k - 1] for k in blade.pop("af_id")]
    lines, ed_line = blade.pop("lines"), (lambda label: ed.text(label)[1] + 1)
    columns = {"r_m": "BlSpn", "chord_m": "BlChord", "twist_deg": "BlTwist",
               "prebend_m": "BlCrvAC", "presweep_m": "BlSwpAC"}
    blade["origin"] = Origin(
        {"blades": (str(ed.path), f"line {ed_line('NumBl')}: NumBl"),
         "tip_radius_m": (str(ed.path), f"line {ed_line('TipRad')}: TipRad"),
         "hub_radius_m": (str(ed.path), f"line {ed_line('HubRad')}: HubRad")},
        lambda col, i: (str(blade_path), f"line {lines[i]}: {columns[col]}"),
        (str(blade_path), f"line {blade.pop('count_line')}: NumBlNds"),
        tip_reach=(str(blade_path), f"line {blade.pop('last_line')}: BlSpn"),
        extra={"last_node_r_m": blade.pop("last_node_r_m")})
    return Deck(rotor, blade, model, operating, notes)


def _unmodelled(ad: ValueFile, notes: list[str]) -> None:
    name = ad.path.name

    def note(text: str) -> None:
        notes.append(f"{name}: {text}")

    def val(label: str) -> str | None:
        return ad.labels[label.lower()][0].strip("\"'").lower() if ad.has(label) else None

    wake = val("WakeMod")
    if wake == "0":
        note("WakeMod = 0 (no induction) asked for; bem_sheet solves the BEM (WakeMod = 1)")
    elif wake in ("2", "3"):
        note(f"WakeMod = {wake} ({'dynamic BEMT' if wake == '2' else 'OLAF free vortex wake'}) "
             "is not modelled; the steady BEM is solved")
    if val("AFAeroMod") not in (None, "1"):
        note("AFAeroMod = 2 (Beddoes-Leishman unsteady aerodynamics) is not modelled; the "
             "steady polars are used")
    if val("SkewMod") not in (None, "0", "1"):
        note(f"SkewMod = {val('SkewMod')} (skewed-wake correction) is not applied from the deck; "
             "in yaw and tilt the solver uses CCBlade's uncorrected BEM unless the case sets "
             "[model] skew_correction = \"pitt-peters\"")
    if val("TwrPotent") not in (None, "0") or val("TwrShadow") not in (None, "0") or \
            val("TwrAero") in ("true", "t"):
        note("tower influence (TwrPotent, TwrShadow, TwrAero) is not modelled")
    for label in ("AIDrag", "TIDrag"):
        if val(label) in ("false", "f"):
            note(f"{label} = False asked for; drag always enters the induction here")
    if val("AFTabMod") not in (None, "1"):
        note(f"AFTabMod = {val('AFTabMod')} (2-D table interpolation) is not modelled; one "
             "table per polar file is used")
    cols = [val(k) for k in ("InCol_Alfa", "InCol_Cl", "InCol_Cd")]
    if all(c is not None for c in cols) and cols != ["1", "2", "3"]:
        raise InputError("InCol_Alfa, InCol_Cl, InCol_Cd other than 1, 2, 3 are not supported",
                         source=ad.path, key="InCol_Alfa", value=",".join(cols))  # type: ignore[arg-type]


def _read_blade_file(path: Path, hub: float, tip: float, n_af: int) -> dict[str, Any]:
    f = read_value_file(path, "the AeroDyn blade file")
    n = f.integer("NumBlNds", 2, MAX_STATIONS)
    _, i0 = f.text("NumBlNds")
    rows: list[tuple[int, list[float]]] = []
    j = i0 + 1
    while j < len(f.lines) and len(rows) < n:
        tokens = f.lines[j].split()
        if tokens and _all_numbers(tokens):
            rows.append((j, [float(t) for t in tokens]))
        elif rows:
            break
        j += 1
    if len(rows) < n:
        raise InputError(f"NumBlNds = {n} but {len(rows)} node rows follow", source=path,
                         key=f"line {j + 1}", show_value=False)
    more = 0  # node rows past NumBlNds: the count does not match the table
    while j + more < len(f.lines) and (tokens := f.lines[j + more].split()) \
            and _all_numbers(tokens) and more <= MAX_STATIONS:
        more += 1
    if more:
        raise InputError(f"NumBlNds = {n} but {'more than ' if more > MAX_STATIONS else ''}"
                         f"{n + min(more, MAX_STATIONS)} node rows follow; NumBlNds must "
                         "count every row", source=path, key=f"line {i0 + 1}: NumBlNds",
                         show_value=False)
    cols = {"BlSpn": 0, "BlCrvAC": 1, "BlSwpAC": 2, "BlTwist": 4, "BlChord": 5, "BlAFID": 6}
    data = np.full((n, 7), np.nan)
    for k, (lineno, values) in enumerate(rows):
        if len(values) < 7:
            raise InputError("a blade node needs 7 columns: BlSpn BlCrvAC BlSwpAC BlCrvAng "
                             "BlTwist BlChord BlAFID", source=path, key=f"line {lineno + 1}",
                             value=f.lines[lineno].strip())
        if not all(math.isfinite(v) for v in values[:7]):
            raise InputError("not a finite number", source=path, key=f"line {lineno + 1}",
                             value=f.lines[lineno].strip())
        data[k] = values[:7]
        af = values[cols["BlAFID"]]
        if af != int(af) or not 1 <= af <= n_af:
            raise InputError(f"BlAFID must be a whole number in [1, NumAFfiles = {n_af}]",
                             source=path, key=f"line {lineno + 1}: BlAFID", value=af)
        if values[cols["BlChord"]] <= 0 and hub < hub + values[0] < tip:
            raise InputError("BlChord must be > 0", source=path, key=f"line {lineno + 1}: BlChord",
                             value=values[cols["BlChord"]])
    r = hub + data[:, 0]
    if np.any(np.diff(r) <= 0):
        k = int(np.flatnonzero(np.diff(r) <= 0)[0]) + 1
        raise InputError("BlSpn must increase", source=path, key=f"line {rows[k][0] + 1}: BlSpn",
                         value=float(data[k, 0]))
    tip_end = tip * (1.0 - TIP_NODE_RTOL)  # nodes from here on are the tip
    inside = (r > hub) & (r < tip_end)
    beyond = r > tip * (1.0 + 1e-9)
    if beyond.any():
        raise InputError(f"{int(beyond.sum())} blade node(s) lie beyond the tip: HubRad + BlSpn "
                         f"reaches {float(r.max()):.6g} m, ElastoDyn's TipRad is {tip:g} m",
                         source=path, key=f"line {rows[int(np.flatnonzero(beyond)[0])][0] + 1}: "
                         "BlSpn", show_value=False)
    if inside.sum() < 2:
        raise InputError("fewer than two blade nodes lie between the hub and the tip radius",
                         source=path, show_value=False)
    tip_node = np.flatnonzero(r >= tip_end)
    ri = r[inside]

    def at_tip(col: int) -> float:
        # a node at (or past) the tip radius gives the tip value; else the straight-line
        # continuation of the last two nodes to TipRad
        if tip_node.size:
            return float(data[int(tip_node[0]), col])
        y = data[inside, col]
        return float(y[-1] + (y[-1] - y[-2]) * (tip - ri[-1]) / (ri[-1] - ri[-2]))

    return {
        "r_m": ri, "chord_m": data[inside, 5], "twist_deg": data[inside, 4],
        "prebend_m": data[inside, 1], "presweep_m": data[inside, 2],
        "prebend_tip_m": at_tip(1), "presweep_tip_m": at_tip(2),
        "af_id": data[inside, 6].astype(int).tolist(),
        "source": str(path),
        "lines": [rows[k][0] + 1 for k in np.flatnonzero(inside)],
        "last_line": rows[-1][0] + 1, "count_line": i0 + 1, "last_node_r_m": float(r[-1]),
    }


def _all_numbers(tokens: list[str]) -> bool:
    try:
        [float(t) for t in tokens]
    except ValueError:
        return False
    return True


def warn_notes(notes: list[str]) -> None:
    """Emit the deck's notes as :class:`DeckWarning` s."""
    for text in notes:
        warnings.warn(DeckWarning(text), stacklevel=3)
